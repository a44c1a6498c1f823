"""The attention mechanism: saliencies and "most salient" selection (Sect. 3.5).

Every feature value and every action parameter value (the action type included) has a
saliency in [0, 1]. The robot interacts with the most salient object and performs the most
salient action: the action type with the higher saliency, with the most salient value of each
of that action's parameters.

Objects: when every combination of feature values exists (the simulation study) this is the
most salient value of each feature. A real layout has only some objects, so the rule used
everywhere is "the existing object whose feature-value saliencies have the largest sum", which
picks exactly the per-feature maxima when that object exists and otherwise the closest
(the paper's "large-red-square does not exist, so small-red-square" example, Sect. 5.3.3).

Exact ties are broken uniformly at random. The functions here work on a leading batch axis so
that the experiment runner can move 200 repetitions at once with the very code the robots run
one interaction at a time; each selection consumes a fixed count of uniform numbers
(:func:`selection_draws`) so that both paths read the same random stream.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from playmates.domain import ActionSpec, Domain, DomainError, ObjectSpec

__all__ = [
    "Saliencies",
    "argmax_random_ties",
    "object_scores",
    "select_objects",
    "select_actions",
    "selection_draws",
    "enforce_bounds",
]


def selection_draws(domain: Domain) -> int:
    """Uniform numbers one selection consumes: one tie key per object and per action value."""
    return domain.n_objects + domain.n_values - domain.n_object_values


def enforce_bounds(values: np.ndarray) -> np.ndarray:
    """Clip saliencies to [0, 1] (Table 6: bounds asserted after every update); reject NaN."""
    if np.isnan(values).any():
        raise DomainError("a saliency became NaN; an update rule was given a bad value")
    return np.clip(values, 0.0, 1.0, out=values)


def argmax_random_ties(scores: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Index of the maximum along the last axis; exact ties go to the largest ``key``.

    With ``keys`` uniform in [0, 1) this picks uniformly among the tied maxima.
    """
    best = scores.max(axis=-1, keepdims=True)
    return np.argmax(np.where(scores == best, keys, -1.0), axis=-1)


def object_scores(sal: np.ndarray, domain: Domain) -> np.ndarray:
    """(..., n_objects) sum of each object's feature-value saliencies, features in order.

    The sum is built feature by feature (not with a matrix product) so that its rounding is
    the same whatever the batch size.
    """
    slots = domain.object_slots
    total = sal[..., slots[:, 0]]
    for j in range(1, slots.shape[1]):
        total = total + sal[..., slots[:, j]]
    return total


def select_objects(sal: np.ndarray, domain: Domain, keys: np.ndarray,
                   present: np.ndarray | None = None) -> np.ndarray:
    """Index of the most salient existing object per batch row.

    ``keys``: (..., n_objects) tie keys; ``present``: boolean mask of the layout's objects
    (all when None).
    """
    scores = object_scores(sal, domain)
    if present is not None:
        scores = np.where(present, scores, -np.inf)
    return argmax_random_ties(scores, keys)


def select_actions(sal: np.ndarray, domain: Domain, keys: np.ndarray) -> np.ndarray:
    """Index of the most salient action per batch row.

    ``keys``: (..., n_action_values) tie keys, laid out like the action part of the
    saliency vector.
    """
    off = domain.n_object_values
    act = sal[..., off:]

    def pick(attr_name: str) -> np.ndarray:
        s = domain._slice(domain.attribute(attr_name))
        sl = slice(s.start - off, s.stop - off)
        return argmax_random_ties(act[..., sl], keys[..., sl])

    atype = pick("action_type")
    result = np.zeros(atype.shape, dtype=np.intp)
    for t, name in enumerate(domain.action_types):
        idx = tuple(pick(attr.name) for attr in domain.parameters[name])
        result = np.where(atype == t, domain.action_table[t][idx], result)
    return result


class Saliencies:
    """The saliency of every feature value and action parameter value of a domain.

    The per-interaction face of the attention mechanism, for the behaviour node: randomize,
    select, read and export. Strategies (playmates.strategies) update ``values`` in place.

    Args:
        domain: the domain whose slots these saliencies cover.
        values: initial values (length ``domain.n_values``); all 0.5 when omitted.
    """

    def __init__(self, domain: Domain, values: Sequence[float] | np.ndarray | None = None) -> None:
        self.domain = domain
        if values is None:
            self.values = np.full(domain.n_values, 0.5)
        else:
            arr = np.array(values, dtype=float)
            if arr.shape != (domain.n_values,):
                raise DomainError(
                    f"saliencies need {domain.n_values} values for domain {domain.name!r}, "
                    f"got shape {arr.shape}")
            if (arr < 0).any() or (arr > 1).any() or np.isnan(arr).any():
                raise DomainError("saliencies must lie in [0, 1]")
            self.values = arr

    def randomize(self, rng: np.random.Generator) -> None:
        """Set every saliency to rand(0, 1): the random initialization of every run."""
        self.values = rng.random(self.domain.n_values)

    def get(self, attribute: str, value: str) -> float:
        """The saliency of ``attribute=value`` (e.g. ``colour``, ``green``)."""
        return float(self.values[self.domain.slot(attribute, value)])

    def set(self, attribute: str, value: str, saliency: float) -> None:
        """Set one saliency (bounded to [0, 1])."""
        self.values[self.domain.slot(attribute, value)] = float(saliency)
        enforce_bounds(self.values)

    def triples(self) -> list[tuple[str, str, float]]:
        """(attribute, value, saliency) for every slot: the content of a Saliencies message."""
        return [(*self.domain.slot_name(i), float(v)) for i, v in enumerate(self.values)]

    def _present(self, layout: Iterable[str | ObjectSpec] | None) -> np.ndarray | None:
        if layout is None:
            return None
        present = np.zeros(self.domain.n_objects, bool)
        for obj in layout:
            present[self.domain.object_index(obj)] = True
        if not present.any():
            raise DomainError("the layout has no objects to choose from")
        return present

    def select_indices(self, rng: np.random.Generator,
                       layout: Iterable[str | ObjectSpec] | None = None) -> tuple[int, int]:
        """(object index, action index) of the most salient object of ``layout`` and action.

        Consumes :func:`selection_draws` numbers from ``rng`` whatever the layout.
        """
        d = self.domain
        keys = rng.random(selection_draws(d))
        o = select_objects(self.values, d, keys[: d.n_objects], self._present(layout))
        a = select_actions(self.values, d, keys[d.n_objects:])
        return int(o), int(a)

    def select(self, rng: np.random.Generator,
               layout: Iterable[str | ObjectSpec] | None = None) -> tuple[ObjectSpec, ActionSpec]:
        """The most salient object among ``layout`` (default: every object) and action."""
        o, a = self.select_indices(rng, layout)
        return self.domain.objects[o], self.domain.actions[a]

    def copy(self) -> Saliencies:
        return Saliencies(self.domain, self.values.copy())

    def __repr__(self) -> str:
        return f"Saliencies({self.domain.name!r}, {np.round(self.values, 3).tolist()})"
