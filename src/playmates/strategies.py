"""Exploration strategies: the saliency update rules of Table 6 (Cakmak et al.).

Table 6 is the specification and is written here once, as data (:data:`TABLE6`: per strategy
one rule for the object saliencies and one for the action saliencies), with one function
(:func:`update_batch`) that applies a rule to a batch of saliency vectors. The per-interaction
:class:`Strategy` (for the behaviour node) and the experiment runner (200 repetitions at once)
both call it, so the two cannot drift apart.

The rules (``+0.2`` / ``-0.1``, then the bounds [0, 1] enforced):

- ``random``: every value <- rand(0, 1).
- ``goal-own`` (goal-directed): if the learner's previous interaction made a sound, the
  values of that interaction +0.2 and the other values of the same attributes -0.1 (for
  actions: only the parameters of the action used, the action type included); else random.
- ``novelty-own`` (novelty-based): the values of the previous interaction -0.1, the other
  values of the same attributes +0.2; always.
- ``follow-partner`` (stimulus enhancement; blind mimicking / imitation): like goal-own's
  reinforcement, with the partner's observed interaction, always.
- ``goal-partner`` (emulation; goal-based mimicking / imitation): that reinforcement if the
  partner's interaction made a sound; else random.

Two places where the text reads differently from Table 6 are variants (``variant="text"``;
the default ``"table6"`` is Table 6 literally):

- goal-directed, Sect. 4.1: "updating a random subset of the attributes of an object that made
  sound", so that "the robot will interact with objects that have common attributes, rather
  than exactly the same object". After a sound each attribute (and each action attribute)
  takes part in the reinforcement with probability 1/2; the others are randomized (left
  unchanged they would keep the sounding interaction's values on top and repeat it, which is
  what the subset is meant to avoid).
- goal-based social strategies after a silent demonstration, Sect. 5.3.5 and 8: they "only pay
  attention to the social partner's useful demonstrations" and "ignore demonstrations unrelated
  to the target learning goal", so a silent demonstration leaves the saliencies unchanged
  instead of randomizing them.

Every update consumes :func:`update_draws` uniform numbers, used or not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from playmates.attention import Saliencies, enforce_bounds
from playmates.domain import Domain, DomainError, Interaction

__all__ = [
    "RULES",
    "TABLE6",
    "STRATEGIES",
    "NON_SOCIAL",
    "SOCIAL",
    "VARIANTS",
    "UP",
    "DOWN",
    "Strategy",
    "update_batch",
    "update_draws",
]

UP = 0.2
DOWN = 0.1

#: the update rules a side (object or action saliencies) can follow
RULES = ("random", "goal-own", "novelty-own", "follow-partner", "goal-partner")

#: Table 6: strategy -> (object rule, action rule)
TABLE6: dict[str, tuple[str, str]] = {
    "random": ("random", "random"),
    "goal-directed": ("goal-own", "goal-own"),
    "novelty": ("novelty-own", "novelty-own"),
    "stimulus-enhancement": ("follow-partner", "random"),
    "emulation": ("goal-partner", "random"),
    "blind-mimicking": ("random", "follow-partner"),
    "goal-mimicking": ("random", "goal-partner"),
    "blind-imitation": ("follow-partner", "follow-partner"),
    "goal-imitation": ("goal-partner", "goal-partner"),
}
STRATEGIES: tuple[str, ...] = tuple(TABLE6)
NON_SOCIAL: tuple[str, ...] = ("random", "goal-directed", "novelty")
SOCIAL: tuple[str, ...] = tuple(s for s in STRATEGIES if s not in NON_SOCIAL)
#: "table6": Table 6 literally; "text": the two readings of the text described above
VARIANTS: tuple[str, ...] = ("table6", "text")

#: the names the paper's figures use
LABELS: dict[str, str] = {
    "random": "Random", "goal-directed": "Goal-directed", "novelty": "Novelty-based",
    "stimulus-enhancement": "Stim. Enh.", "emulation": "Emulation",
    "blind-mimicking": "B. Mimicking", "goal-mimicking": "G. Mimicking",
    "blind-imitation": "B. Imitation", "goal-imitation": "G. Imitation",
    "systematic": "Systematic",
}


def update_draws(domain: Domain) -> int:
    """Uniform numbers one update consumes: one per value (randomize), one per attribute (subset)."""
    return domain.n_values + len(domain.attributes)


def _check_variant(variant: str) -> None:
    if variant not in VARIANTS:
        raise DomainError(f"unknown variant {variant!r}; choose one of {', '.join(VARIANTS)}")


def _shift(sal: np.ndarray, domain: Domain, side: np.ndarray, obj: np.ndarray, act: np.ndarray,
           chosen_delta: float, other_delta: float, subset: np.ndarray | None) -> np.ndarray:
    """The reinforcement (or novelty) step on one side for the interactions (obj, act)."""
    chosen = (domain.object_onehot[obj] + domain.action_onehot[act]) > 0
    # Same attribute, other value: for objects every feature, for actions the parameters of
    # the action used (Table 6: "for all p of a_prev"), the action type included.
    in_slot = domain.object_mask | domain.action_type_mask[domain.action_type_of[act]]
    affected = in_slot & side
    if subset is not None:
        affected = affected & subset
    delta = np.where(chosen, chosen_delta, other_delta)
    return np.where(affected, sal + delta, sal)


def update_batch(
    sal: np.ndarray,
    domain: Domain,
    strategy: str,
    u: np.ndarray,
    own: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    partner: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    variant: str = "table6",
) -> np.ndarray:
    """Apply ``strategy``'s Table 6 rules to saliencies ``sal`` (shape (R, n_values)).

    ``own`` / ``partner`` are (object index, action index, sound) arrays of shape (R,): the
    learner's previous interaction and the partner's observed one. ``u`` holds
    :func:`update_draws` uniform numbers per row. Returns the new saliencies, bounded.
    """
    _check_variant(variant)
    try:
        rules = TABLE6[strategy]
    except KeyError:
        raise DomainError(
            f"unknown strategy {strategy!r}; choose one of {', '.join(STRATEGIES)}") from None
    n = domain.n_values
    rand = u[..., :n]
    subset = None
    if variant == "text" and strategy == "goal-directed":
        take = u[..., n:] < 0.5
        subset = np.take_along_axis(
            take, np.broadcast_to(domain.value_attribute, sal.shape), axis=-1)
    new = sal
    for side, rule in ((domain.object_mask, rules[0]), (domain.action_mask, rules[1])):
        if rule == "random":
            new = np.where(side, rand, new)
            continue
        source = own if rule.endswith("-own") else partner
        if source is None:
            who = "own previous interaction" if rule.endswith("-own") else "partner's interaction"
            raise DomainError(f"strategy {strategy!r} needs the learner's {who} to update")
        obj, act, sound = (np.asarray(x) for x in source)
        if rule == "novelty-own":
            new = _shift(new, domain, side, obj, act, -DOWN, UP, None)
            continue
        reinforced = _shift(new, domain, side, obj, act, UP, -DOWN, subset)
        if subset is not None:
            # The attributes left out of the subset are randomized: left unchanged, they would
            # keep the sounding object's values on top and re-select the very same object.
            in_slot = domain.object_mask | domain.action_type_mask[domain.action_type_of[act]]
            reinforced = np.where(side & in_slot & ~subset, rand, reinforced)
        if rule == "follow-partner":
            new = reinforced
            continue
        # goal-own / goal-partner: only a sound counts as the goal.
        if rule == "goal-partner" and variant == "text":
            otherwise = new
        else:
            otherwise = np.where(side, rand, new)
        new = np.where(np.asarray(sound, bool)[..., None], reinforced, otherwise)
    return enforce_bounds(np.array(new, dtype=float))


@dataclass(frozen=True)
class Strategy:
    """An exploration strategy for one learner, one interaction at a time.

    Args:
        name: one of :data:`STRATEGIES` (``novelty``, ``goal-imitation``, ...).
        variant: ``table6`` (default) or ``text`` (see the module docstring).
    """

    name: str
    variant: str = "table6"

    def __post_init__(self) -> None:
        if self.name not in TABLE6:
            raise DomainError(
                f"unknown strategy {self.name!r}; choose one of {', '.join(STRATEGIES)}")
        _check_variant(self.variant)

    @property
    def social(self) -> bool:
        """True when the strategy learns from the partner's interactions."""
        return self.name in SOCIAL

    @property
    def rules(self) -> tuple[str, str]:
        """(object rule, action rule) from Table 6."""
        return TABLE6[self.name]

    def initialize(self, saliencies: Saliencies, rng: np.random.Generator) -> None:
        """The random initialization every run starts from."""
        saliencies.randomize(rng)

    def update(self, saliencies: Saliencies, rng: np.random.Generator,
               own: Interaction | None = None, partner: Interaction | None = None) -> None:
        """Update ``saliencies`` after the learner's interaction ``own`` and, in social
        exploration, after observing the partner's interaction ``partner``.

        Non-social strategies read ``own``, social ones ``partner``; the other may be None.
        Consumes :func:`update_draws` numbers from ``rng``.
        """
        d = saliencies.domain

        def idx(inter: Interaction | None) -> tuple[np.ndarray, ...] | None:
            if inter is None:
                return None
            o, a = d.interaction_indices(inter)
            return np.array([o]), np.array([a]), np.array([bool(inter.sound)])

        u = rng.random(update_draws(d))
        new = update_batch(saliencies.values[None, :], d, self.name, u[None, :],
                           idx(own), idx(partner), self.variant)
        saliencies.values = new[0]
