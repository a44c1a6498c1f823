"""Strategy switching (Sect. 8): learners that pick a Table 6 strategy before every update.

The paper ends with its open problem: "appropriately switching between strategies. A naive
approach is to adopt a new strategy when the current one ceases to be informative. A more
sophisticated approach might look for social or environmental cues that indicate what kind of
social partner is present". A *switcher* here is a chooser on top of Table 6: after each step
(the learner's own interaction, then the partner's demonstration) it picks one of
:data:`playmates.strategies.STRATEGIES`, and that strategy's Table 6 rule, unchanged
(:func:`playmates.strategies.update_batch`), updates the saliencies. The strategy picked after
interaction t therefore chose interaction t + 1; the first interaction comes from the random
initialization every strategy shares, and is labelled with the switcher's choice before any
evidence. Switchers read only what the learner perceives (its own interactions and the
partner's demonstrations, each with the outcome heard), never the environment's rule.

The switchers (:data:`SWITCHERS`):

- ``switch-stale`` (the paper's naive approach): keep a strategy while it is informative; it
  has stopped being informative when the learner's sound model predicted the outcome of each of
  the last :data:`STALE_WINDOW` own interactions it chose (no prediction error), and the
  learner then moves on in the cycle blind imitation, stimulus enhancement, blind mimicking,
  novelty.
- ``switch-partner`` (the paper's "what kind of social partner is present"): a posterior over
  the partner behaviours of Table 7 (and the goal-only partner of Sect. 6.2) from what the
  demonstrations have produced, and the mechanism the paper finds suited to that partner
  (Sects. 5.3, 8): blind imitation for a same-goal (or goal-only) partner, stimulus
  enhancement for one focused on objects, blind mimicking for one focused on actions,
  goal-based imitation for a different-goal partner; blind imitation until one kind has a
  posterior above 1/2.
- ``switch-sides`` (this project's): treats the object and the action side apart. A side is
  followed (the partner's values reinforced, Table 6's ``follow-partner`` rule) when the values
  the partner demonstrates there are estimated at least as likely to make a sound as a random
  value, or when the partner appears focused on that side (posterior above 1/2), and is never
  followed when the partner appears focused on the other side. The four outcomes are the four
  mechanisms of :data:`MECHANISMS`: novelty (neither side), stimulus enhancement (objects),
  blind mimicking (actions), blind imitation (both).

Both cue-based switchers rest on one *sound model* of everything perceived: the paper's
affordance is "a sound-maker struck by a sound-producing action" (Sect. 3.3), so
P(sound | object, action) = sigma(f(object)) * sigma(g(action)), f and g linear in the one-hot
object features and action values. It is fitted by EM (the latent variables: is the object a
sound-maker, is the action sound-producing) with a few gradient steps per M-step and an L2
penalty, warm-started from the previous fit. It gives each demonstration a posterior over the
four demonstration types of Table 7 (goal, action, object, negative), from which the partner
kinds are weighed (likelihood: the product over demonstrations of sum_k mix_h(k) r_t(k)), and
it estimates, per side, how likely the demonstrated values and a random value are to make a
sound.

Every switcher works on a batch of repetitions (the experiment runner moves 200 at once) and
on one (:class:`SwitchingStrategy`, for the behaviour node), with the same code; the arithmetic
is elementwise or reduces one repetition's row at a time, never a matrix product whose rounding
could depend on the batch size, so both give bit-identical choices (tested). Switchers draw no
random numbers: a step consumes exactly what a fixed social strategy's step does.

Written by hand: the EM of a product of two logistic factors, batched over repetitions with
batch-independent rounding, is no library's (scikit-learn fits one model per call and would
cost a fit per repetition per step).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.special import expit

from playmates.attention import Saliencies
from playmates.domain import Domain, DomainError, Interaction
from playmates.partner import DEMONSTRATIONS, PARTNERS
from playmates.strategies import (
    SOCIAL,
    STRATEGIES,
    VARIANTS,
    Strategy,
    update_batch,
    update_draws,
)

__all__ = [
    "SWITCHERS",
    "SWITCHER_CHOICES",
    "LABELS",
    "MECHANISMS",
    "STALE_CYCLE",
    "STALE_WINDOW",
    "UNINFORMED",
    "KIND_MECHANISM",
    "SoundModel",
    "SwitchState",
    "Switcher",
    "make_switcher",
    "update_rows",
    "SwitchingStrategy",
    "is_switcher",
    "make_strategy",
    "strategy_label",
    "split_label",
]

#: the switchers and what they do (see the module docstring)
SWITCHERS: dict[str, str] = {
    "switch-stale": "adopt the next strategy when the current one stops being informative "
                    "(its last own interactions all predicted)",
    "switch-partner": "infer the partner's kind (Table 7) from its demonstrations and use the "
                      "mechanism suited to it",
    "switch-sides": "follow the partner on each side (objects, actions) whose demonstrated "
                    "values beat a random value",
}
#: the names the figures use
LABELS: dict[str, str] = {"switch-stale": "Switch: when stale", "switch-partner": "Switch: partner kind",
                          "switch-sides": "Switch: by sides"}
#: which side(s) are followed -> the Table 6 strategy that does it: (objects?, actions?)
MECHANISMS: dict[tuple[bool, bool], str] = {
    (False, False): "novelty", (True, False): "stimulus-enhancement",
    (False, True): "blind-mimicking", (True, True): "blind-imitation",
}
STALE_CYCLE: tuple[str, ...] = ("blind-imitation", "stimulus-enhancement", "blind-mimicking",
                                "novelty")
#: own interactions without a prediction error after which a strategy counts as uninformative
STALE_WINDOW = 4
#: Sects. 5.3 and 8: the mechanism suited to each kind of partner
KIND_MECHANISM: dict[str, str] = {
    "same-goal": "blind-imitation", "goal-only": "blind-imitation",
    "focused-objects": "stimulus-enhancement", "focused-actions": "blind-mimicking",
    "different-goal": "goal-imitation",
}
#: the strategies each switcher may pick (which readings of Table 6 can change its results)
SWITCHER_CHOICES: dict[str, tuple[str, ...]] = {
    "switch-stale": STALE_CYCLE,
    "switch-partner": tuple(dict.fromkeys(KIND_MECHANISM.values())),
    "switch-sides": tuple(MECHANISMS.values()),
}
#: the switcher picks this before any evidence (labels the first interaction)
UNINFORMED = "blind-imitation"
KINDS: tuple[str, ...] = tuple(PARTNERS)
CONFIDENT = 0.5  # posterior of a partner kind above which it is believed
KIND_SLACK = 0.05  # mixes are blurred by this much, so that no kind is ever ruled out for good
_INDEX = {s: i for i, s in enumerate(STRATEGIES)}
_GOAL, _ACTION, _OBJECT, _NEGATIVE = (DEMONSTRATIONS.index(k)
                                      for k in ("goal", "action", "object", "negative"))


def is_switcher(name: str) -> bool:
    return name in SWITCHERS


def strategy_label(switcher: str | None, strategy: str) -> str:
    """What an interaction record's ``strategy`` says: ``switch-sides:blind-imitation``, or the
    fixed strategy's name."""
    return f"{switcher}:{strategy}" if switcher else strategy


def split_label(label: str) -> tuple[str | None, str]:
    """(switcher or None, Table 6 strategy) of a record's ``strategy`` field."""
    head, sep, tail = str(label).partition(":")
    return (head, tail) if sep else (None, head)


@dataclass
class SwitchState:
    """What a batch of R learners has perceived, and what their switchers keep.

    ``obj``, ``act``, ``sound``, ``demo`` (R, capacity): every perceived interaction in order
    (``demo``: the partner's); ``n`` of them are filled. ``w`` (R, n_values + 1): the sound
    model's weights per value slot (the last column is a pad for actions with fewer
    parameters, always 0); ``b_obj``, ``b_act`` (R,): its two intercepts. ``extra``: the
    switcher's own arrays.
    """

    obj: np.ndarray
    act: np.ndarray
    sound: np.ndarray
    demo: np.ndarray
    w: np.ndarray
    b_obj: np.ndarray
    b_act: np.ndarray
    n: int = 0
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    @classmethod
    def empty(cls, domain: Domain, reps: int, capacity: int) -> SwitchState:
        shape = (reps, max(1, capacity))
        return cls(np.zeros(shape, np.intp), np.zeros(shape, np.intp), np.zeros(shape, bool),
                   np.zeros(shape, bool), np.zeros((reps, domain.n_values + 1)), np.zeros(reps),
                   np.zeros(reps))

    @property
    def reps(self) -> int:
        return self.obj.shape[0]

    def add(self, obj: np.ndarray, act: np.ndarray, sound: np.ndarray, demo: bool) -> None:
        if self.n == self.obj.shape[1]:  # the behaviour node's sessions have no fixed length
            for name in ("obj", "act", "sound", "demo"):
                old = getattr(self, name)
                setattr(self, name, np.concatenate([old, np.zeros_like(old)], axis=1))
        i = self.n
        self.obj[:, i], self.act[:, i], self.sound[:, i] = obj, act, sound
        self.demo[:, i] = demo
        self.n += 1

    def to_json(self) -> dict[str, Any]:
        n = self.n
        return {"n": n, "obj": self.obj[:, :n].tolist(), "act": self.act[:, :n].tolist(),
                "sound": self.sound[:, :n].tolist(), "demo": self.demo[:, :n].tolist(),
                "w": self.w.tolist(), "b_obj": self.b_obj.tolist(), "b_act": self.b_act.tolist(),
                "extra": {k: v.tolist() for k, v in self.extra.items()}}

    @classmethod
    def from_json(cls, data: Mapping[str, Any], domain: Domain) -> SwitchState:
        try:
            if len(data["w"][0]) != domain.n_values + 1:
                raise DomainError(f"switcher state has {len(data['w'][0])} weights, the "
                                  f"{domain.name} domain needs {domain.n_values + 1}: it was saved "
                                  "for another domain")
            n = int(data["n"])
            st = cls.empty(domain, 1, max(n, 1))
            for name, dtype in (("obj", np.intp), ("act", np.intp), ("sound", bool), ("demo", bool)):
                arr = np.array(data[name], dtype=dtype).reshape(1, n)
                getattr(st, name)[:, :n] = arr
            st.n = n
            st.w = np.array(data["w"], float).reshape(1, domain.n_values + 1)
            st.b_obj = np.array(data["b_obj"], float).reshape(1)
            st.b_act = np.array(data["b_act"], float).reshape(1)
            st.extra = {k: np.array(v) for k, v in data.get("extra", {}).items()}
        except (KeyError, TypeError, ValueError) as exc:
            raise DomainError(f"switcher state: missing or malformed {exc}") from exc
        if (st.obj[:, :n] >= domain.n_objects).any() or (st.act[:, :n] >= domain.n_actions).any():
            raise DomainError(f"switcher state does not belong to the {domain.name} domain")
        return st


class SoundModel:
    """P(sound | o, a) = sigma(f(o)) sigma(g(a)), fitted by EM on every perceived interaction."""

    def __init__(self, domain: Domain, penalty: float = 0.1, em_iterations: int = 8,
                 gradient_steps: int = 1, rate: float = 2.0) -> None:
        self.domain = domain
        self.penalty, self.em_iterations = penalty, em_iterations
        self.gradient_steps, self.rate = gradient_steps, rate
        v = domain.n_values
        self.object_slots = domain.object_slots
        rows = [np.flatnonzero(domain.action_onehot[a]) for a in range(domain.n_actions)]
        width = max(len(r) for r in rows)
        self.action_slots = np.full((domain.n_actions, width), v, dtype=np.intp)  # v: the pad
        for a, r in enumerate(rows):
            self.action_slots[a, : len(r)] = r
        # Objects' then actions' slots, padded to one width (adding the pad's 0 changes nothing).
        width = max(self.object_slots.shape[1], width)
        self.slots = np.full((domain.n_objects + domain.n_actions, width), v, dtype=np.intp)
        self.slots[: domain.n_objects, : self.object_slots.shape[1]] = self.object_slots
        self.slots[domain.n_objects:, : self.action_slots.shape[1]] = self.action_slots
        self._mixes = [(1.0 - KIND_SLACK) * np.array(PARTNERS[k]) + KIND_SLACK / 4 for k in KINDS]
        self._gather = self.slots.ravel()  # every item's slots in a row
        self._spread = np.repeat(np.arange(len(self.slots)), self.slots.shape[1])  # their items

    def _logits(self, w: np.ndarray, b_obj: np.ndarray, b_act: np.ndarray) -> np.ndarray:
        """(R, objects + actions): f(o) then g(a). Slot sums run along one short contiguous
        axis and the intercept comes last, the same rounding at any batch size."""
        d = self.domain
        total = w[:, self._gather].reshape(w.shape[0], -1, self.slots.shape[1]).sum(axis=2)
        total[:, : d.n_objects] += b_obj[:, None]
        total[:, d.n_objects:] += b_act[:, None]
        return total

    def soundness(self, st: SwitchState) -> np.ndarray:
        """(R, objects + actions): estimated P(sound-maker) of each object, then P(sound-producing)
        of each action."""
        return expit(self._logits(st.w, st.b_obj, st.b_act))

    def object_soundness(self, st: SwitchState) -> np.ndarray:
        """(R, n_objects): estimated probability that each object is a sound-maker."""
        return self.soundness(st)[:, : self.domain.n_objects]

    def action_soundness(self, st: SwitchState) -> np.ndarray:
        """(R, n_actions): estimated probability that each action is sound-producing."""
        return self.soundness(st)[:, self.domain.n_objects:]

    def fit(self, st: SwitchState) -> None:
        """Refit the weights on everything perceived so far (warm start).

        Sums run through ``np.bincount``, which adds in the order given, so a repetition's
        numbers never depend on how many repetitions share the batch.
        """
        n = st.n
        if n == 0:
            return
        reps, width = st.reps, st.w.shape[1]
        n_obj = self.domain.n_objects
        items, per = self.slots.shape
        rows = np.arange(reps)[:, None]
        sound = np.concatenate([st.sound[:, :n]] * 2, axis=1)
        # Per repetition, the item (object, or n_obj + action) of each interaction's two halves.
        item = np.concatenate([st.obj[:, :n], n_obj + st.act[:, :n]], axis=1)
        item_bins = (rows * items + item).ravel()
        seen = np.bincount(item_bins, minlength=reps * items).reshape(reps, items)
        slot_bins = (rows * width + self._gather[None]).ravel()
        step = self.rate / n
        w, b_obj, b_act = st.w.copy(), st.b_obj.copy(), st.b_act.copy()
        for _ in range(self.em_iterations):
            for g in range(self.gradient_steps):
                prob = expit(self._logits(w, b_obj, b_act))
                if g == 0:  # E-step: E[sound-maker] of each object, E[sound-producing] of each action
                    both = prob[rows, item]
                    p, q = both[:, :n], both[:, n:]
                    pq = p * q
                    silent = np.maximum(1.0 - pq, 1e-12)
                    expect = np.where(sound, 1.0, np.concatenate([p - pq, q - pq], axis=1)
                                      / np.concatenate([silent, silent], axis=1))
                    per_item = np.bincount(item_bins, weights=expect.ravel(),
                                           minlength=reps * items).reshape(reps, items)
                residual = per_item - seen * prob  # sum over interactions of (E - P), per item
                grad = np.bincount(slot_bins, weights=residual[:, self._spread].ravel(),
                                   minlength=reps * width).reshape(reps, width)
                w = w + step * (grad - self.penalty * w)
                w[:, -1] = 0.0
                b_obj = b_obj + step * (residual[:, :n_obj].sum(axis=1) - self.penalty * b_obj)
                b_act = b_act + step * (residual[:, n_obj:].sum(axis=1) - self.penalty * b_act)
        st.w, st.b_obj, st.b_act = w, b_obj, b_act

    def evidence(self, st: SwitchState) -> tuple[np.ndarray, ...]:
        """(soundness, p, q, demo): :meth:`soundness`, and over the perceived interactions the
        P(sound-maker) of each object, P(sound-producing) of each action and which were the
        partner's demonstrations."""
        n, n_obj = st.n, self.domain.n_objects
        rows = np.arange(st.reps)[:, None]
        sound = self.soundness(st)
        return (sound, sound[rows, st.obj[:, :n]], sound[rows, n_obj + st.act[:, :n]],
                np.ascontiguousarray(st.demo[:, :n]))

    def sides(self, st: SwitchState, evidence: tuple | None = None) -> tuple[np.ndarray, ...]:
        """Per repetition: (demonstrated objects, any object, demonstrated actions, any action),
        the mean estimated probability of being a sound-maker / sound-producing."""
        sound, p, q, demo = evidence or self.evidence(st)
        n_obj = self.domain.n_objects
        count = np.maximum(demo.sum(axis=1), 1)
        return ((p * demo).sum(axis=1) / count, sound[:, :n_obj].mean(axis=1),
                (q * demo).sum(axis=1) / count, sound[:, n_obj:].mean(axis=1))

    def kinds(self, st: SwitchState, evidence: tuple | None = None) -> np.ndarray:
        """(R, len(KINDS)): posterior over the partner behaviours from the demonstrations."""
        _, p, q, demo = evidence or self.evidence(st)
        sound = np.ascontiguousarray(st.sound[:, : st.n])
        silent = np.maximum(1.0 - p * q, 1e-12)
        types = [np.zeros_like(p)] * 4
        types[_GOAL] = sound * 1.0
        types[_ACTION] = np.where(sound, 0.0, (1.0 - p) * q / silent)
        types[_OBJECT] = np.where(sound, 0.0, p * (1.0 - q) / silent)
        types[_NEGATIVE] = np.where(sound, 0.0, (1.0 - p) * (1.0 - q) / silent)
        out = np.zeros((st.reps, len(KINDS)))
        for h, mix in enumerate(self._mixes):
            lik = types[0] * mix[0]
            for k in range(1, 4):
                lik = lik + types[k] * mix[k]
            out[:, h] = np.where(demo, np.log(lik), 0.0).sum(axis=1)
        out = np.exp(out - out.max(axis=1, keepdims=True))
        return out / out.sum(axis=1, keepdims=True)


class Switcher:
    """A chooser of Table 6 strategies for a batch of learners (see the module docstring)."""

    name = ""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.model = SoundModel(domain)

    def start(self, reps: int, capacity: int = 56) -> SwitchState:
        """A fresh state for ``reps`` learners (``capacity``: perceived interactions expected)."""
        return SwitchState.empty(self.domain, reps, capacity)

    def observe_own(self, st: SwitchState, obj: np.ndarray, act: np.ndarray,
                    sound: np.ndarray) -> None:
        st.add(obj, act, sound, False)

    def observe_partner(self, st: SwitchState, obj: np.ndarray, act: np.ndarray,
                        sound: np.ndarray) -> None:
        st.add(obj, act, sound, True)

    def choose(self, st: SwitchState) -> np.ndarray:
        """Refit and return each learner's strategy (indices into STRATEGIES)."""
        raise NotImplementedError


class StaleSwitcher(Switcher):
    name = "switch-stale"

    def start(self, reps: int, capacity: int = 56) -> SwitchState:
        st = super().start(reps, capacity)
        st.extra = {"current": np.zeros(reps, np.intp), "run": np.zeros(reps, np.intp)}
        return st

    def observe_own(self, st: SwitchState, obj: np.ndarray, act: np.ndarray,
                    sound: np.ndarray) -> None:
        rows = np.arange(st.reps)
        est = self.model.soundness(st)
        predicted = est[rows, obj] * est[rows, self.domain.n_objects + act] > 0.5
        # run: own interactions in a row, under the current strategy, whose outcome was predicted
        st.extra["run"] = np.where(predicted == np.asarray(sound, bool), st.extra["run"] + 1, 0)
        super().observe_own(st, obj, act, sound)

    def choose(self, st: SwitchState) -> np.ndarray:
        self.model.fit(st)
        stale = st.extra["run"] >= STALE_WINDOW
        st.extra["current"] = np.where(stale, (st.extra["current"] + 1) % len(STALE_CYCLE),
                                       st.extra["current"])
        st.extra["run"] = np.where(stale, 0, st.extra["run"])
        return np.array([_INDEX[s] for s in STALE_CYCLE])[st.extra["current"]]


class PartnerSwitcher(Switcher):
    name = "switch-partner"

    def choose(self, st: SwitchState) -> np.ndarray:
        self.model.fit(st)
        post = self.model.kinds(st)
        table = np.array([_INDEX[KIND_MECHANISM[k]] for k in KINDS])
        believed = post.max(axis=1) > CONFIDENT
        return np.where(believed, table[post.argmax(axis=1)], _INDEX[UNINFORMED])


class SidesSwitcher(Switcher):
    name = "switch-sides"

    def choose(self, st: SwitchState) -> np.ndarray:
        self.model.fit(st)
        evidence = self.model.evidence(st)
        demo_obj, any_obj, demo_act, any_act = self.model.sides(st, evidence)
        post = self.model.kinds(st, evidence)
        on_objects = post[:, KINDS.index("focused-objects")] > CONFIDENT
        on_actions = post[:, KINDS.index("focused-actions")] > CONFIDENT
        objects = ((demo_obj >= any_obj) | on_objects) & ~on_actions
        actions = ((demo_act >= any_act) | on_actions) & ~on_objects
        table = np.array([[_INDEX[MECHANISMS[(o, a)]] for a in (False, True)]
                          for o in (False, True)])
        return table[objects.astype(np.intp), actions.astype(np.intp)]


_CLASSES: dict[str, type[Switcher]] = {c.name: c for c in (StaleSwitcher, PartnerSwitcher,
                                                             SidesSwitcher)}


def make_switcher(name: str, domain: Domain) -> Switcher:
    """The switcher called ``name`` (a key of :data:`SWITCHERS`) for ``domain``."""
    try:
        return _CLASSES[name](domain)
    except KeyError:
        raise DomainError(f"unknown switcher {name!r}; choose one of {', '.join(SWITCHERS)}") from None


def make_strategy(name: str, domain: Domain, variant: str = "table6"
                  ) -> Strategy | SwitchingStrategy:
    """A learner's strategy by name: a fixed one of Table 6 or a switcher (one interaction at
    a time). The error names every choice."""
    if name in SWITCHERS:
        return SwitchingStrategy(name, domain, variant)
    if name not in STRATEGIES:
        raise DomainError(f"unknown strategy {name!r}; choose one of "
                          f"{', '.join(STRATEGIES + tuple(SWITCHERS))}")
    return Strategy(name, variant)


def update_rows(sal: np.ndarray, domain: Domain, choice: np.ndarray, u: np.ndarray,
                own: tuple[np.ndarray, ...], partner: tuple[np.ndarray, ...] | None,
                variant: str = "table6") -> np.ndarray:
    """Apply to each row of ``sal`` the Table 6 rule of its chosen strategy (``choice``:
    indices into STRATEGIES), through :func:`playmates.strategies.update_batch`."""
    new = np.array(sal, dtype=float, copy=True)

    def pick(side, rows):
        return None if side is None else tuple(np.asarray(x)[rows] for x in side)

    for k in np.unique(choice):
        rows = np.flatnonzero(choice == k)
        new[rows] = update_batch(sal[rows], domain, STRATEGIES[int(k)], u[rows], pick(own, rows),
                                 pick(partner, rows), variant)
    return new


class SwitchingStrategy:
    """A switcher for one learner, one interaction at a time (the face of
    :class:`playmates.strategies.Strategy`, for the behaviour node and the reference loop).

    Args:
        name: one of :data:`SWITCHERS`.
        domain: the domain the learner explores.
        variant: the reading of Table 6 the chosen strategies follow.
    """

    social = True

    def __init__(self, name: str, domain: Domain, variant: str = "table6") -> None:
        if variant not in VARIANTS:
            raise DomainError(f"unknown variant {variant!r}; choose one of {', '.join(VARIANTS)}")
        self.name, self.variant, self.domain = name, variant, domain
        self.switcher = make_switcher(name, domain)
        self.state = self.switcher.start(1)
        self.current = UNINFORMED
        self.last_own: Interaction | None = None
        self._seen_own = False

    def initialize(self, saliencies: Saliencies, rng: np.random.Generator) -> None:
        """The random initialization every run starts from."""
        saliencies.randomize(rng)

    def _idx(self, inter: Interaction) -> tuple[np.ndarray, ...]:
        o, a = self.domain.interaction_indices(inter)
        return np.array([o]), np.array([a]), np.array([bool(inter.sound)])

    def observe_own(self, own: Interaction) -> None:
        """Take in the learner's own interaction (the behaviour node does, on its outcome)."""
        self.switcher.observe_own(self.state, *self._idx(own))
        self.last_own = own

    def update(self, saliencies: Saliencies, rng: np.random.Generator,
               own: Interaction | None = None, partner: Interaction | None = None) -> str:
        """Take in ``own`` (unless already given to :meth:`observe_own`) and ``partner``, choose
        a strategy and update ``saliencies`` by its Table 6 rule; returns the strategy chosen.

        Consumes :func:`playmates.strategies.update_draws` numbers from ``rng``. A non-social
        choice before any own interaction (the partner went first) leaves the saliencies as they
        are: there is nothing of its own to learn from yet.
        """
        if own is not None:
            self.observe_own(own)
        if partner is not None:
            self.switcher.observe_partner(self.state, *self._idx(partner))
        choice = int(self.switcher.choose(self.state)[0])
        self.current = STRATEGIES[choice]
        u = rng.random(update_draws(self.domain))
        mine = self.last_own
        if mine is None and self.current not in SOCIAL:
            return self.current
        if partner is None and self.current in SOCIAL:
            raise DomainError(f"{self.name} chose {self.current}, which needs the partner's "
                              "interaction to update")
        new = update_rows(saliencies.values[None, :], self.domain, np.array([choice]), u[None, :],
                          None if mine is None else self._idx(mine),
                          None if partner is None else self._idx(partner), self.variant)
        saliencies.values = new[0]
        return self.current

    @property
    def label(self) -> str:
        """The record label of the next interaction: ``<switcher>:<strategy>``."""
        return strategy_label(self.name, self.current)

    def state_json(self) -> dict[str, Any]:
        return {"switcher": self.name, "current": self.current, "model": self.state.to_json(),
                "last_own": None if self.last_own is None else
                [self.last_own.object, self.last_own.action, self.last_own.sound]}

    def restore_json(self, data: Mapping[str, Any]) -> None:
        if data.get("switcher") != self.name or data.get("current") not in STRATEGIES:
            raise DomainError(f"switcher state is not of {self.name}: {data.get('switcher')!r}, "
                              f"{data.get('current')!r}")
        self.state = SwitchState.from_json(data["model"], self.domain)
        self.current = str(data["current"])
        last = data.get("last_own")
        self.last_own = None if last is None else Interaction(str(last[0]), str(last[1]),
                                                              bool(last[2]), "self")

