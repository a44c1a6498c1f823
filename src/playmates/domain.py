"""The learning domain: objects, actions, their one-hot encoding and the environments.

A :class:`Domain` is the space the robots learn in (Sect. 3.1, 3.3, 3.4 of Cakmak et al.):
object *features* with their values (Table 1), two *action types* with their *parameters*
(Table 3), the enumeration of every object and every action, and the one-hot input of the
classifier. The saliency vector of the attention mechanism (Sect. 3.5) uses the same layout as
the encoding: one slot per feature value and per action parameter value, the action type
included, so that "the values of an interaction" is one boolean mask for both.

An :class:`Environment` says which objects are sound-makers and which actions produce a sound
on a sound-maker (Tables 2 and 4, the four settings of Sect. 6.2); it is data, not code, so the
same rule dictionaries as the simulated world's setting files (sim_bridge/worlds/) describe it.

Distance: Table 3 lists a *Distance* parameter under each action, and Sect. 5.4 explains the
results by the action space being "two independent smaller subspaces corresponding to each
action". The default is therefore one distance parameter **per action** (``grasp.distance``
and ``poke.distance``; 16 action values, 25 inputs in the simulation study). The other reading,
one distance shared by both actions (13 action values, 22 inputs; the attribute is then named
``distance``), is available with ``shared_distance=True``.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from playmates.errors import PlaymatesError

__all__ = [
    "DomainError",
    "Attribute",
    "ObjectSpec",
    "ActionSpec",
    "Interaction",
    "Domain",
    "Environment",
    "study_domain",
    "physical_domain",
    "study_environment",
    "physical_environment",
    "environment_from_rules",
    "as_interaction",
    "iter_pairs",
    "STUDY_OBJECT_RULES",
    "STUDY_ACTION_RULES",
    "STUDY_PERCENTAGES",
    "PHYSICAL_SETTINGS",
]


class DomainError(PlaymatesError):
    """A domain, environment, strategy, partner or learner was given something it cannot use."""


@dataclass(frozen=True)
class Attribute:
    """One saliency attribute: an object feature, the action type, or an action parameter.

    ``name`` is the attribute as it appears in Saliency messages (``colour``, ``action_type``,
    ``poke.speed``); ``key`` is how it is written in action strings and rule files (``speed``).
    """

    name: str
    values: tuple[str, ...]
    key: str


@dataclass(frozen=True)
class ObjectSpec:
    """An object of the layout: its id and its feature values (feature name -> value)."""

    id: str
    features: tuple[tuple[str, str], ...]

    def feature(self, name: str) -> str:
        """Return the value of feature ``name`` (e.g. ``colour`` -> ``green``)."""
        return dict(self.features)[name]


@dataclass(frozen=True)
class ActionSpec:
    """An action: its type and its parameter values (key -> value), e.g. poke speed=fast."""

    action_type: str
    parameters: tuple[tuple[str, str], ...]

    def __str__(self) -> str:
        # Architecture contract: "poke speed=fast distance=close", distance last.
        items = sorted(self.parameters, key=lambda kv: (kv[0] == "distance", kv[0]))
        return " ".join([self.action_type, *(f"{k}={v}" for k, v in items)])

    def parameter(self, key: str) -> str:
        """Return the value of parameter ``key`` (``speed``, ``width``, ``distance``)."""
        return dict(self.parameters)[key]


@dataclass(frozen=True)
class Interaction:
    """One context-action-outcome record (Sect. 3.4).

    ``object`` is an object id (``small-green``), ``action`` an action string
    (``poke speed=fast distance=close``), ``sound`` what the sound detector heard, ``who``
    ``"self"`` for the learner's own interaction or ``"partner"`` for an observed one.
    """

    object: str
    action: str
    sound: bool
    who: str = "self"


def _object_id(features: Mapping[str, str], order: Sequence[str]) -> str:
    # Architecture contract: <size>-<colour>[-<shape>]; other features follow in domain order.
    first = [n for n in ("size", "colour") if n in features]
    rest = [n for n in order if n not in first]
    return "-".join(features[n] for n in first + rest)


class Domain:
    """Object features, action types and parameters, their enumeration and encoding.

    Args:
        name: a label (``study`` or ``physical``).
        features: object features in order, as (name, values).
        actions: action types in order, each with its parameters as (key, values).
        shared_distance: one ``distance`` parameter for both action types instead of one per
            action (see the module docstring for why per-action is the default).
    """

    def __init__(
        self,
        name: str,
        features: Sequence[tuple[str, Sequence[str]]],
        actions: Sequence[tuple[str, Sequence[tuple[str, Sequence[str]]]]],
        shared_distance: bool = False,
    ) -> None:
        if not features or not actions:
            raise DomainError(f"domain {name!r} needs at least one feature and one action type")
        self.name = name
        self.shared_distance = bool(shared_distance)
        self.features: tuple[Attribute, ...] = tuple(
            Attribute(f, tuple(v), f) for f, v in features
        )
        self.action_types: tuple[str, ...] = tuple(a for a, _ in actions)
        type_attr = Attribute("action_type", self.action_types, "action_type")
        params: dict[str, tuple[Attribute, ...]] = {}
        shared: dict[str, Attribute] = {}
        action_attrs: list[Attribute] = [type_attr]
        for atype, plist in actions:
            attrs = []
            for key, values in plist:
                if self.shared_distance and key == "distance":
                    if key not in shared:
                        shared[key] = Attribute("distance", tuple(values), "distance")
                        action_attrs.append(shared[key])
                    elif shared[key].values != tuple(values):
                        raise DomainError(
                            f"shared distance needs the same distance values for every action; "
                            f"{atype} has {tuple(values)}, not {shared[key].values}"
                        )
                    attrs.append(shared[key])
                else:
                    attr = Attribute(f"{atype}.{key}", tuple(values), key)
                    action_attrs.append(attr)
                    attrs.append(attr)
            params[atype] = tuple(attrs)
        self.parameters: dict[str, tuple[Attribute, ...]] = params
        self.action_type_attribute = type_attr
        #: every saliency attribute in slot order: features, action type, action parameters
        self.attributes: tuple[Attribute, ...] = self.features + tuple(action_attrs)
        self._offset: dict[str, int] = {}
        pos = 0
        for attr in self.attributes:
            if len(set(attr.values)) != len(attr.values):
                raise DomainError(f"attribute {attr.name!r} lists a value twice: {attr.values}")
            self._offset[attr.name] = pos
            pos += len(attr.values)
        self.n_values = pos
        self.n_object_values = sum(len(a.values) for a in self.features)
        #: attribute index of every value slot
        self.value_attribute = np.repeat(
            np.arange(len(self.attributes)), [len(a.values) for a in self.attributes]
        )
        self.object_mask = np.zeros(self.n_values, bool)
        self.object_mask[: self.n_object_values] = True
        self.action_mask = ~self.object_mask
        #: per action type: the value slots of its parameters including the action type
        self.action_type_mask = np.zeros((len(self.action_types), self.n_values), bool)
        for t, atype in enumerate(self.action_types):
            for attr in (type_attr, *params[atype]):
                self.action_type_mask[t, self._slice(attr)] = True

        self.objects: tuple[ObjectSpec, ...] = tuple(
            ObjectSpec(_object_id(dict(zip([f.name for f in self.features], combo)),
                                  [f.name for f in self.features]),
                       tuple(zip([f.name for f in self.features], combo)))
            for combo in itertools.product(*(f.values for f in self.features))
        )
        acts = []
        for atype in self.action_types:
            for combo in itertools.product(*(a.values for a in params[atype])):
                acts.append(ActionSpec(atype, tuple(zip([a.key for a in params[atype]], combo))))
        self.actions: tuple[ActionSpec, ...] = tuple(acts)
        self._object_index = {o.id: i for i, o in enumerate(self.objects)}
        self._action_index = {self._action_key(a): i for i, a in enumerate(self.actions)}
        #: (n_objects, n_features) global value slot of each object's feature values
        self.object_slots = np.array(
            [[self.slot(f, v) for f, v in o.features] for o in self.objects], dtype=np.intp
        )
        #: one-hot rows of the objects and of the actions (the halves of the encoding)
        self.object_onehot = np.zeros((len(self.objects), self.n_values))
        for i, row in enumerate(self.object_slots):
            self.object_onehot[i, row] = 1.0
        self.action_onehot = np.zeros((len(self.actions), self.n_values))
        self.action_type_of = np.zeros(len(self.actions), dtype=np.intp)
        for i, a in enumerate(self.actions):
            t = self.action_types.index(a.action_type)
            self.action_type_of[i] = t
            self.action_onehot[i, self.slot("action_type", a.action_type)] = 1.0
            for attr, (_, v) in zip(params[a.action_type], a.parameters):
                self.action_onehot[i, self.slot(attr.name, v)] = 1.0
        # Per action type, the action index from its parameter value positions (row-major).
        self.action_table: list[np.ndarray] = []
        start = 0
        for atype in self.action_types:
            shape = tuple(len(a.values) for a in params[atype])
            n = int(np.prod(shape))
            self.action_table.append(np.arange(start, start + n).reshape(shape))
            start += n
        #: the encoding of every (object, action) pair, object-major: row o * n_actions + a
        self.pairs_x = (
            self.object_onehot[:, None, :] + self.action_onehot[None, :, :]
        ).reshape(-1, self.n_values)

    # -- names and slots -------------------------------------------------------------------
    def _slice(self, attr: Attribute) -> slice:
        start = self._offset[attr.name]
        return slice(start, start + len(attr.values))

    def attribute(self, name: str) -> Attribute:
        """Return the attribute called ``name`` (``colour``, ``action_type``, ``poke.speed``)."""
        for attr in self.attributes:
            if attr.name == name:
                return attr
        raise DomainError(
            f"domain {self.name!r} has no attribute {name!r}; it has "
            f"{', '.join(a.name for a in self.attributes)}"
        )

    def slot(self, attribute: str, value: str) -> int:
        """Return the index of ``attribute=value`` in saliency vectors and encodings."""
        attr = self.attribute(attribute)
        try:
            return self._offset[attr.name] + attr.values.index(value)
        except ValueError:
            raise DomainError(
                f"attribute {attribute!r} has no value {value!r}; it has {', '.join(attr.values)}"
            ) from None

    def slot_name(self, index: int) -> tuple[str, str]:
        """Return (attribute, value) of slot ``index``."""
        attr = self.attributes[int(self.value_attribute[index])]
        return attr.name, attr.values[index - self._offset[attr.name]]

    @property
    def n_objects(self) -> int:
        return len(self.objects)

    @property
    def n_actions(self) -> int:
        return len(self.actions)

    # -- objects and actions ---------------------------------------------------------------
    def object_index(self, obj: str | ObjectSpec | Mapping[str, str]) -> int:
        """Return the index of an object given by id, spec or feature mapping."""
        if isinstance(obj, ObjectSpec):
            obj = obj.id
        if isinstance(obj, Mapping):
            missing = [f.name for f in self.features if f.name not in obj]
            if missing:
                raise DomainError(f"object features {dict(obj)} lack {', '.join(missing)}")
            obj = _object_id({f.name: obj[f.name] for f in self.features},
                             [f.name for f in self.features])
        try:
            return self._object_index[obj]
        except KeyError:
            raise DomainError(
                f"domain {self.name!r} has no object {obj!r}; ids look like "
                f"{self.objects[0].id!r}"
            ) from None

    def object(self, obj: str | int | Mapping[str, str]) -> ObjectSpec:
        """Return the object spec for an id, index or feature mapping."""
        if isinstance(obj, (int, np.integer)):
            return self.objects[int(obj)]
        return self.objects[self.object_index(obj)]

    def _action_key(self, action: ActionSpec) -> tuple:
        return (action.action_type, tuple(sorted(action.parameters)))

    def parse_action(self, text: str) -> ActionSpec:
        """Parse ``"poke speed=fast distance=close"`` into an action of this domain."""
        parts = str(text).split()
        if not parts:
            raise DomainError("empty action string; expected e.g. 'poke speed=fast distance=close'")
        params = []
        for item in parts[1:]:
            key, sep, value = item.partition("=")
            if not sep:
                raise DomainError(f"action {text!r}: {item!r} is not key=value")
            params.append((key, value))
        return self.actions[self.action_index(ActionSpec(parts[0], tuple(params)))]

    def action_index(self, action: str | ActionSpec) -> int:
        """Return the index of an action given as string or spec."""
        if isinstance(action, str):
            action = self.parse_action(action)
        try:
            return self._action_index[self._action_key(action)]
        except KeyError:
            raise DomainError(
                f"domain {self.name!r} has no action {str(action)!r}; actions look like "
                f"{str(self.actions[0])!r}"
            ) from None

    def action(self, action: str | int) -> ActionSpec:
        """Return the action spec for a string or index."""
        if isinstance(action, (int, np.integer)):
            return self.actions[int(action)]
        return self.actions[self.action_index(action)]

    # -- encoding --------------------------------------------------------------------------
    def encode(self, obj: str | int | ObjectSpec, action: str | int | ActionSpec) -> np.ndarray:
        """Return the one-hot input of Sect. 3.4 for one object-action pair."""
        o = obj if isinstance(obj, (int, np.integer)) else self.object_index(obj)
        a = action if isinstance(action, (int, np.integer)) else self.action_index(action)
        return self.object_onehot[o] + self.action_onehot[a]

    def encode_indices(self, objects: np.ndarray, actions: np.ndarray) -> np.ndarray:
        """Return the one-hot inputs of index arrays (any shape; a trailing axis is added)."""
        return self.object_onehot[objects] + self.action_onehot[actions]

    def interaction_indices(self, interaction: Interaction) -> tuple[int, int]:
        """Return (object index, action index) of an interaction."""
        return self.object_index(interaction.object), self.action_index(interaction.action)

    def __repr__(self) -> str:
        return (f"Domain({self.name!r}, {self.n_objects} objects, {self.n_actions} actions, "
                f"{self.n_values} values, shared_distance={self.shared_distance})")


# -- the two domains of the paper ----------------------------------------------------------
_STUDY_FEATURES = (
    ("colour", ("pink", "blue", "green", "orange")),
    ("size", ("small", "medium", "large")),
    ("shape", ("cube", "sphere")),
)
_DISTANCES = ("far", "middle", "close")
_STUDY_ACTIONS = (
    ("grasp", (("distance", _DISTANCES), ("width", ("very-large", "large", "small", "very-small")))),
    ("poke", (("distance", _DISTANCES), ("speed", ("very-fast", "fast", "slow", "very-slow")))),
)
_PHYSICAL_FEATURES = (("colour", ("green", "pink")), ("size", ("small", "large")))
_PHYSICAL_ACTIONS = (
    ("poke", (("speed", ("slow", "medium", "fast")), ("distance", _DISTANCES))),
    ("grasp", (("width", ("small", "medium", "large")), ("distance", _DISTANCES))),
)


def study_domain(shared_distance: bool = False) -> Domain:
    """The simulation study's domain: Tables 1 and 3 (24 objects x 24 actions)."""
    return Domain("study", _STUDY_FEATURES, _STUDY_ACTIONS, shared_distance)


def physical_domain(shared_distance: bool = False) -> Domain:
    """The physical experiment's domain (Sect. 6.1): 4 spheres x 18 actions, no shape."""
    return Domain("physical", _PHYSICAL_FEATURES, _PHYSICAL_ACTIONS, shared_distance)


# -- environments --------------------------------------------------------------------------
def _matches(condition: Mapping[str, Any], values: Mapping[str, str]) -> bool:
    for key, want in condition.items():
        have = values.get(key)
        if isinstance(want, Mapping):
            if set(want) != {"not"}:
                raise DomainError(f"rule {dict(condition)}: only {{not: value}} is understood")
            nots = want["not"] if isinstance(want["not"], (list, tuple)) else [want["not"]]
            if have is None or have in nots:
                return False
        elif isinstance(want, (list, tuple)):
            if have not in want:
                return False
        elif have != want:
            return False
    return True


def _rule_list(rule: Any) -> list[Mapping[str, Any]] | None:
    if rule == "all":
        return None
    if isinstance(rule, Mapping):
        return [rule]
    if isinstance(rule, (list, tuple)):
        return list(rule)
    raise DomainError(f"a rule is 'all', a mapping or a list of mappings, not {rule!r}")


@dataclass
class Environment:
    """Which objects make a sound, and which actions produce it on them.

    ``sound_makers`` and ``sounding_actions`` are rules in the same form as the simulated
    world's setting files: ``"all"``, or a list of conditions (any may hold), each a mapping of
    feature / parameter key to a value, a list of values, or ``{not: value}``; object
    conditions may also name ``id``, action conditions ``action_type``. An interaction sounds
    when its object is a sound-maker and its action a sound-producing one. ``noise`` is the
    probability that the perceived outcome is the opposite of the true one (Sect. 7.3).
    """

    name: str
    domain: Domain
    sound_makers: Any
    sounding_actions: Any
    description: str = ""
    noise: float = 0.0
    objects_percent: str = ""
    actions_percent: str = ""
    object_truth: np.ndarray = field(init=False, repr=False)
    action_truth: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not 0.0 <= float(self.noise) <= 1.0:
            raise DomainError(f"environment {self.name!r}: noise {self.noise} is not in [0, 1]")
        orules, arules = _rule_list(self.sound_makers), _rule_list(self.sounding_actions)
        self.object_truth = np.array([
            orules is None or any(_matches(r, {"id": o.id, **dict(o.features)}) for r in orules)
            for o in self.domain.objects
        ])
        self.action_truth = np.array([
            arules is None
            or any(_matches(r, {"action_type": a.action_type, **dict(a.parameters)}) for r in arules)
            for a in self.domain.actions
        ])
        #: (n_objects, n_actions) ground truth of every pair, noise-free
        self.truth = self.object_truth[:, None] & self.action_truth[None, :]
        if not self.truth.any():
            raise DomainError(f"environment {self.name!r}: no object-action pair makes a sound")

    def sounds(self, obj: str | int | ObjectSpec, action: str | int | ActionSpec) -> bool:
        """The true outcome: does ``action`` on ``obj`` make a sound (no noise)?"""
        o = obj if isinstance(obj, (int, np.integer)) else self.domain.object_index(obj)
        a = action if isinstance(action, (int, np.integer)) else self.domain.action_index(action)
        return bool(self.truth[o, a])

    def outcome(self, obj: str | int | ObjectSpec, action: str | int | ActionSpec,
                rng: np.random.Generator) -> bool:
        """The perceived outcome: the true one, flipped with probability ``noise``.

        Always draws one number from ``rng``, noise or not, so that runs with and without
        noise consume the same random stream.
        """
        flip = rng.random() < self.noise
        return self.sounds(obj, action) != bool(flip)

    def with_noise(self, noise: float) -> Environment:
        """A copy of this environment with outcome noise ``noise``."""
        return Environment(self.name, self.domain, self.sound_makers, self.sounding_actions,
                           self.description, noise, self.objects_percent, self.actions_percent)

    @property
    def sound_maker_fraction(self) -> float:
        return float(self.object_truth.mean())

    @property
    def sounding_action_fraction(self) -> float:
        return float(self.action_truth.mean())


#: Table 2: percentage -> (description, sound-maker rule)
STUDY_OBJECT_RULES: dict[str, tuple[str, Any]] = {
    "75%": ("All objects with color other than green", [{"colour": {"not": "green"}}]),
    "50%": ("All green and orange objects", [{"colour": ["green", "orange"]}]),
    "25%": ("All green objects", [{"colour": "green"}]),
    "~17%": ("All green objects that are not large", [{"colour": "green", "size": {"not": "large"}}]),
    "~8%": ("All small and green objects", [{"colour": "green", "size": "small"}]),
    "~4%": ("Only the small, green, cube-shaped object",
            [{"colour": "green", "size": "small", "shape": "cube"}]),
}
#: Table 4: percentage -> (description, sound-producing action rule)
STUDY_ACTION_RULES: dict[str, tuple[str, Any]] = {
    "75%": ("Both actions, except when width is very-large, or speed is very-slow",
            [{"action_type": "grasp", "width": {"not": "very-large"}},
             {"action_type": "poke", "speed": {"not": "very-slow"}}]),
    "50%": ("Both actions, when width is very-small, small, or speed is very-fast, fast",
            [{"action_type": "grasp", "width": ["very-small", "small"]},
             {"action_type": "poke", "speed": ["very-fast", "fast"]}]),
    "25%": ("Both actions, when width is very-small, or speed is very-fast",
            [{"action_type": "grasp", "width": "very-small"},
             {"action_type": "poke", "speed": "very-fast"}]),
    "~17%": ("Both actions, when distance is not far, and width is very-small, or speed is very-fast",
             [{"action_type": "grasp", "width": "very-small", "distance": {"not": "far"}},
              {"action_type": "poke", "speed": "very-fast", "distance": {"not": "far"}}]),
    "~8%": ("Both actions, when distance is close, and width is very-small, or speed is very-fast",
            [{"action_type": "grasp", "width": "very-small", "distance": "close"},
             {"action_type": "poke", "speed": "very-fast", "distance": "close"}]),
    "~4%": ("Only grasp, when distance is close, and width is very-small",
            [{"action_type": "grasp", "width": "very-small", "distance": "close"}]),
}
#: the six percentages of Tables 2 and 4, frequent to rare
STUDY_PERCENTAGES: tuple[str, ...] = tuple(STUDY_OBJECT_RULES)


def study_environment(objects: str = "25%", actions: str = "25%", noise: float = 0.0,
                      domain: Domain | None = None) -> Environment:
    """A simulation study environment from a Table 2 and a Table 4 percentage.

    The sweeps of the paper hold the other space at 25%: the object sweep is
    ``study_environment(p, "25%")``, the action sweep ``study_environment("25%", p)``.
    Percentages are written as in the tables (``"~17%"``; ``"17%"`` is accepted too).
    """
    def norm(p: str, table: Mapping[str, Any], what: str) -> str:
        p = str(p).strip()
        if not p.endswith("%"):
            p += "%"
        for key in table:
            if key.lstrip("~") == p.lstrip("~"):
                return key
        raise DomainError(f"no {what} environment {p!r}; choose one of {', '.join(table)}")

    o, a = norm(objects, STUDY_OBJECT_RULES, "sound-maker"), norm(actions, STUDY_ACTION_RULES, "action")
    domain = domain or study_domain()
    return Environment(
        f"objects {o}, actions {a}", domain, STUDY_OBJECT_RULES[o][1], STUDY_ACTION_RULES[a][1],
        f"{STUDY_OBJECT_RULES[o][0]}; {STUDY_ACTION_RULES[a][0]}", noise, o, a,
    )


#: Sect. 6.2: setting name -> (description, sound-maker rule, sound-producing action rule).
#: The paper does not name the grasp of the ~3% case; like sim_bridge/worlds/act3-*.yaml we
#: take the narrowest grasp from the closest distance.
PHYSICAL_SETTINGS: dict[str, tuple[str, Any, Any]] = {
    "act50-obj50": ("Act.: 50%, Obj.: 50%: small objects; poke always sounds",
                    [{"size": "small"}], [{"action_type": "poke"}]),
    "act50-obj25": ("Act.: 50%, Obj.: 25%: the small green object; poke always sounds",
                    [{"id": "small-green"}], [{"action_type": "poke"}]),
    "act3-obj50": ("Act.: 3%, Obj.: 50%: small objects; only grasp width=small distance=close",
                   [{"size": "small"}],
                   [{"action_type": "grasp", "width": "small", "distance": "close"}]),
    "act3-obj25": ("Act.: 3%, Obj.: 25%: the small green object; only grasp width=small "
                   "distance=close", [{"id": "small-green"}],
                   [{"action_type": "grasp", "width": "small", "distance": "close"}]),
}


def physical_environment(setting: str, noise: float = 0.0,
                         domain: Domain | None = None) -> Environment:
    """One of the four settings of Sect. 6.2 (``act50-obj50``, ``act3-obj25``, ...)."""
    if setting not in PHYSICAL_SETTINGS:
        raise DomainError(
            f"no physical setting {setting!r}; choose one of {', '.join(PHYSICAL_SETTINGS)}")
    desc, objs, acts = PHYSICAL_SETTINGS[setting]
    domain = domain or physical_domain()
    pct_a, pct_o = setting.split("-")
    return Environment(setting, domain, objs, acts, desc, noise,
                       pct_o.removeprefix("obj") + "%", pct_a.removeprefix("act") + "%")


def environment_from_rules(name: str, domain: Domain, rules: Mapping[str, Any],
                           noise: float = 0.0) -> Environment:
    """An environment from a setting file's mapping (keys ``sound_makers``, ``sounding_actions``)."""
    try:
        return Environment(name, domain, rules["sound_makers"], rules["sounding_actions"],
                           str(rules.get("description", "")), noise)
    except KeyError as exc:
        raise DomainError(f"setting {name!r} lacks {exc.args[0]!r}") from None


def as_interaction(domain: Domain, obj: int, action: int, sound: bool,
                   who: str = "self") -> Interaction:
    """Build an :class:`Interaction` from indices."""
    return Interaction(domain.objects[int(obj)].id, str(domain.actions[int(action)]),
                       bool(sound), who)


def iter_pairs(domain: Domain) -> Iterable[tuple[ObjectSpec, ActionSpec]]:
    """Every (object, action) pair, object-major (the order of ``Domain.pairs_x``)."""
    for o in domain.objects:
        for a in domain.actions:
            yield o, a
