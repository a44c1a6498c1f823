"""Social partner behaviours: demonstration preferences (Sect. 5.2, Table 7).

A demonstration is one of four types, by what it shows the learner:

- ``goal``: a sound-producing action on a sound-maker (it makes a sound),
- ``action``: a sound-producing action on an object that is not a sound-maker,
- ``object``: an action that does not produce sound, on a sound-maker,
- ``negative``: an action that does not produce sound, on an object that is not a sound-maker.

A :class:`PartnerBehaviour` is a mix of these types (Table 7); each interaction it draws a type,
then an object and an action uniformly among those that make that type in the environment.
The focused-demonstration partner shows objects in the object sweep and actions in the action
sweep (Fig. 8; Table 7's "80/0%" columns). The partner of the physical experiment (Sect. 6.2)
always demonstrates the goal.

Every demonstration consumes :data:`PARTNER_DRAWS` uniform numbers (type, object, action).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from playmates.domain import ActionSpec, DomainError, Environment, ObjectSpec

__all__ = ["DEMONSTRATIONS", "PARTNERS", "PARTNER_DRAWS", "PartnerBehaviour", "Pools",
           "choose_batch"]

DEMONSTRATIONS: tuple[str, ...] = ("goal", "action", "object", "negative")
PARTNER_DRAWS = 3

#: Table 7 (and Sect. 6.2's goal-only partner): name -> mix over DEMONSTRATIONS
PARTNERS: dict[str, tuple[float, float, float, float]] = {
    "same-goal": (0.6, 0.2, 0.2, 0.0),
    "different-goal": (0.2, 0.2, 0.2, 0.4),
    "focused-objects": (0.2, 0.0, 0.8, 0.0),
    "focused-actions": (0.2, 0.8, 0.0, 0.0),
    "goal-only": (1.0, 0.0, 0.0, 0.0),
}

LABELS = {"same-goal": "same goal", "different-goal": "different goal",
          "focused-objects": "focused demonstration (objects)",
          "focused-actions": "focused demonstration (actions)", "goal-only": "goal only"}


@dataclass(frozen=True)
class Pools:
    """Per demonstration type, the object and action indices that make it, in index order."""

    objects: tuple[np.ndarray, ...]
    actions: tuple[np.ndarray, ...]

    @classmethod
    def of(cls, env: Environment, present: np.ndarray | None = None) -> Pools:
        om = env.object_truth if present is None else env.object_truth & present
        onm = ~env.object_truth if present is None else ~env.object_truth & present
        am, anm = env.action_truth, ~env.action_truth
        objs = (np.flatnonzero(om), np.flatnonzero(onm), np.flatnonzero(om), np.flatnonzero(onm))
        acts = (np.flatnonzero(am), np.flatnonzero(am), np.flatnonzero(anm), np.flatnonzero(anm))
        return cls(objs, acts)


def choose_batch(cumulative: np.ndarray, pools: Pools, u: np.ndarray) -> tuple[np.ndarray, ...]:
    """Draw demonstrations for a batch: ``u`` (..., 3) -> (type, object, action) indices."""
    kind = np.searchsorted(cumulative, u[..., 0], side="right")
    kind = np.minimum(kind, len(DEMONSTRATIONS) - 1)
    obj = np.zeros(kind.shape, dtype=np.intp)
    act = np.zeros(kind.shape, dtype=np.intp)
    for k in range(len(DEMONSTRATIONS)):
        po, pa = pools.objects[k], pools.actions[k]
        if len(po) == 0 or len(pa) == 0:
            continue
        io = np.minimum((u[..., 1] * len(po)).astype(np.intp), len(po) - 1)
        ia = np.minimum((u[..., 2] * len(pa)).astype(np.intp), len(pa) - 1)
        obj = np.where(kind == k, po[io], obj)
        act = np.where(kind == k, pa[ia], act)
    return kind, obj, act


class PartnerBehaviour:
    """A social partner that demonstrates with the preferences of Table 7.

    Args:
        name: a key of :data:`PARTNERS`, or any label when ``mix`` is given.
        mix: probabilities of (goal, action, object, negative) demonstrations.
    """

    def __init__(self, name: str, mix: Iterable[float] | Mapping[str, float] | None = None) -> None:
        if mix is None:
            if name not in PARTNERS:
                raise DomainError(
                    f"unknown partner behaviour {name!r}; choose one of {', '.join(PARTNERS)}")
            mix = PARTNERS[name]
        if isinstance(mix, Mapping):
            unknown = set(mix) - set(DEMONSTRATIONS)
            if unknown:
                raise DomainError(f"partner {name!r}: unknown demonstration types {unknown}")
            mix = [float(mix.get(k, 0.0)) for k in DEMONSTRATIONS]
        probs = np.array(list(mix), dtype=float)
        if probs.shape != (4,) or (probs < 0).any() or abs(probs.sum() - 1.0) > 1e-9:
            raise DomainError(
                f"partner {name!r}: the mix must be 4 non-negative probabilities of "
                f"{DEMONSTRATIONS} summing to 1, got {list(mix)}")
        self.name = name
        self.mix = probs
        self.cumulative = np.cumsum(probs)
        self.cumulative[-1] = 1.0
        self._cached: tuple | None = None  # (key, environment, pools) of the last call

    @classmethod
    def focused(cls, sweep: str) -> PartnerBehaviour:
        """The focused-demonstration partner of the ``objects`` or ``actions`` sweep (Fig. 8)."""
        if sweep not in ("objects", "actions"):
            raise DomainError(f"sweep is 'objects' or 'actions', not {sweep!r}")
        return cls(f"focused-{sweep}")

    def check(self, env: Environment, present: np.ndarray | None = None) -> Pools:
        """The pools of ``env``; raises if a type this partner uses is impossible there."""
        pools = Pools.of(env, present)
        for k, p in enumerate(self.mix):
            if p > 0 and (len(pools.objects[k]) == 0 or len(pools.actions[k]) == 0):
                raise DomainError(
                    f"partner {self.name!r} gives {DEMONSTRATIONS[k]} demonstrations, but "
                    f"environment {env.name!r} has no object-action pair of that type")
        return pools

    def demonstrate_indices(self, env: Environment, rng: np.random.Generator,
                            layout: Iterable[str | ObjectSpec] | None = None) -> tuple[str, int, int]:
        """(demonstration type, object index, action index) of the next demonstration."""
        present = None
        if layout is not None:
            present = np.zeros(env.domain.n_objects, bool)
            for o in layout:
                present[env.domain.object_index(o)] = True
        key = (id(env), None if present is None else present.tobytes())
        if self._cached is None or self._cached[0] != key or self._cached[1] is not env:
            self._cached = (key, env, self.check(env, present))
        pools = self._cached[2]
        kind, obj, act = choose_batch(self.cumulative, pools, rng.random(PARTNER_DRAWS))
        return DEMONSTRATIONS[int(kind)], int(obj), int(act)

    def demonstrate(self, env: Environment, rng: np.random.Generator,
                    layout: Iterable[str | ObjectSpec] | None = None
                    ) -> tuple[str, ObjectSpec, ActionSpec]:
        """(demonstration type, object, action) of the next demonstration in ``env``."""
        kind, o, a = self.demonstrate_indices(env, rng, layout)
        return kind, env.domain.objects[o], env.domain.actions[a]

    def __repr__(self) -> str:
        return f"PartnerBehaviour({self.name!r}, mix={self.mix.tolist()})"
