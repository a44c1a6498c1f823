"""What was physically executed, in the paper's words, and whether the environment makes it sound.

The world never learns the intended action: it measures what the servos and wheels did (the
distance from the object when the arm reached it, the peak angular speed of the poking
shoulder, the gap between the hands at the end of a grasp's closing sweep) and puts each
measurement into the bin of the nearest nominal value of hw/<robot>.yaml ``actions:`` (bin
edges halfway between neighbouring nominal values, the outermost bins open-ended). The
environment rule of a setting then says whether a sound-maker sounds for that executed action.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from playmates_sim import SimError

#: docs/architecture.md "Physical values of the action parameters": the shared defaults.
DEFAULT_NOMINALS: dict[str, dict[str, float]] = {
    "distance": {"close": 0.10, "middle": 0.17, "far": 0.24},
    "speed": {"slow": 1.0, "medium": 3.0, "fast": 6.0},
    "width": {"small": 0.04, "medium": 0.09, "large": 0.14},
}

#: Which parameters each action type has (Table 3); distance is shared.
ACTION_PARAMETERS = {"poke": ("distance", "speed"), "grasp": ("distance", "width")}


@dataclass(frozen=True)
class Bins:
    """Nominal values of one parameter and the halfway edges between them."""

    name: str
    values: tuple[str, ...]  # ordered by increasing nominal
    nominals: tuple[float, ...]
    edges: tuple[float, ...] = field(init=False)

    def __post_init__(self) -> None:
        if len(self.values) != len(self.nominals) or not self.values:
            raise SimError(f"action parameter {self.name}: needs at least one value with a nominal")
        if any(b <= a for a, b in zip(self.nominals, self.nominals[1:])):
            raise SimError(
                f"action parameter {self.name}: nominal values {dict(zip(self.values, self.nominals))} "
                "must be distinct"
            )
        edges = tuple((a + b) / 2.0 for a, b in zip(self.nominals, self.nominals[1:]))
        object.__setattr__(self, "edges", edges)

    @classmethod
    def from_mapping(cls, name: str, mapping: Mapping[str, float]) -> Bins:
        items = sorted(((float(v), str(k)) for k, v in mapping.items()))
        return cls(name, tuple(k for _, k in items), tuple(v for v, _ in items))

    def classify(self, measured: float) -> str:
        """The value whose bin holds ``measured`` (edges belong to the upper bin)."""
        return self.values[bisect.bisect_right(self.edges, measured)]

    def nominal(self, value: str) -> float:
        try:
            return self.nominals[self.values.index(value)]
        except ValueError:
            raise SimError(
                f"{value!r} is not a {self.name} value; use one of {', '.join(self.values)}"
            ) from None


@dataclass(frozen=True)
class ActionTable:
    """The bins of distance, poke speed and grasp width."""

    distance: Bins
    speed: Bins
    width: Bins

    @classmethod
    def from_nominals(cls, nominals: Mapping[str, Mapping[str, float]], source: str = "") -> ActionTable:
        bins = {}
        for name in ("distance", "speed", "width"):
            if name not in nominals or not nominals[name]:
                raise SimError(f"{source or 'action table'}: no nominal values for {name}")
            for value, number in nominals[name].items():
                if isinstance(number, bool) or not isinstance(number, (int, float)):
                    raise SimError(f"{source}: {name}.{value} must be a number, got {number!r}")
            bins[name] = Bins.from_mapping(name, nominals[name])
        return cls(**bins)

    @classmethod
    def default(cls) -> ActionTable:
        return cls.from_nominals(DEFAULT_NOMINALS, "docs/architecture.md")

    def values(self, name: str) -> tuple[str, ...]:
        return getattr(self, name).values


@dataclass(frozen=True)
class ExecutedAction:
    """An action as the world measured it, with its classification into parameter values."""

    action_type: str  # "poke" or "grasp"
    distance_m: float  # object centre to the front of the robot base at contact
    measure: float  # poke: peak shoulder speed (rad/s); grasp: final hand gap (m)
    arm: str = ""  # poke: "left" or "right"; grasp: ""

    def parameters(self, table: ActionTable) -> dict[str, str]:
        """Classify into the paper's parameter values, e.g. {distance: close, speed: fast}."""
        params = {"distance": table.distance.classify(self.distance_m)}
        if self.action_type == "poke":
            params["speed"] = table.speed.classify(self.measure)
        elif self.action_type == "grasp":
            params["width"] = table.width.classify(self.measure)
        else:
            raise SimError(f"executed action type {self.action_type!r} is neither poke nor grasp")
        return params


# --- Environment rules -------------------------------------------------------------------------


@dataclass(frozen=True)
class Condition:
    """A conjunction of attribute tests: each key must equal one of a set, or none of a set."""

    include: Mapping[str, frozenset[str]]
    exclude: Mapping[str, frozenset[str]]

    def matches(self, facts: Mapping[str, str]) -> bool:
        for key, allowed in self.include.items():
            if facts.get(key) not in allowed:
                return False
        for key, banned in self.exclude.items():
            if key not in facts or facts[key] in banned:
                return False
        return True

    def keys(self) -> set[str]:
        return set(self.include) | set(self.exclude)

    def values(self) -> Iterable[tuple[str, str]]:
        for key, vals in (*self.include.items(), *self.exclude.items()):
            for v in vals:
                yield key, v


def _values(raw: Any, where: str) -> frozenset[str]:
    if isinstance(raw, str):
        return frozenset([raw])
    if isinstance(raw, list) and raw and all(isinstance(v, str) for v in raw):
        return frozenset(raw)
    raise SimError(f"{where} must be a value or a list of values, got {raw!r}")


def parse_condition(raw: Any, where: str) -> Condition:
    """``{colour: green, size: {not: large}}`` -> Condition; lists mean "any of"."""
    if not isinstance(raw, dict) or not raw:
        raise SimError(f"{where} must be a mapping such as {{colour: green, size: {{not: large}}}}")
    include: dict[str, frozenset[str]] = {}
    exclude: dict[str, frozenset[str]] = {}
    for key, value in raw.items():
        if isinstance(value, dict):
            if set(value) != {"not"}:
                raise SimError(f"{where}.{key}: the only operator is 'not', got {sorted(value)}")
            exclude[str(key)] = _values(value["not"], f"{where}.{key}.not")
        else:
            include[str(key)] = _values(value, f"{where}.{key}")
    return Condition(include, exclude)


@dataclass(frozen=True)
class Rule:
    """Any-of a list of conditions; ``always``/``never`` short-cut the test."""

    conditions: tuple[Condition, ...]
    always: bool = False

    def matches(self, facts: Mapping[str, str]) -> bool:
        return self.always or any(c.matches(facts) for c in self.conditions)

    @classmethod
    def parse(cls, raw: Any, where: str) -> Rule:
        if raw == "all":
            return cls((), always=True)
        if raw == "none" or raw == []:
            return cls(())
        if isinstance(raw, dict):
            raw = [raw]
        if not isinstance(raw, list):
            raise SimError(f"{where} must be 'all', 'none', a condition or a list of conditions")
        return cls(tuple(parse_condition(c, f"{where}[{i}]") for i, c in enumerate(raw)))


@dataclass(frozen=True)
class Environment:
    """The hidden truth of a setting: which objects make a sound and which executed actions sound."""

    sound_makers: frozenset[str]
    sounding_actions: Rule
    table: ActionTable

    def is_sound_maker(self, object_id: str) -> bool:
        return object_id in self.sound_makers

    def sounds(self, object_id: str, action_type: str, parameters: Mapping[str, str]) -> bool:
        """The environment's rule: a sound-maker struck by a sound-producing action sounds."""
        if object_id not in self.sound_makers:
            return False
        return self.sounding_actions.matches({"action_type": action_type, **parameters})

    def all_actions(self) -> list[tuple[str, dict[str, str]]]:
        """Every (action_type, parameters) pair of the table, for ground truth and tests."""
        out = []
        for action_type, (_, second) in ACTION_PARAMETERS.items():
            for distance in self.table.distance.values:
                for value in self.table.values(second):
                    out.append((action_type, {"distance": distance, second: value}))
        return out
