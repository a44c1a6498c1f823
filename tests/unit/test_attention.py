"""Saliencies and the "most salient" selection of Sect. 3.5, with random tie-breaking."""

import numpy as np
import pytest

from playmates.attention import Saliencies, argmax_random_ties, selection_draws
from playmates.domain import DomainError, physical_domain, study_domain


def _sal(domain, **values):
    """Saliencies at 0.1 except the given attribute__value entries."""
    s = Saliencies(domain, np.full(domain.n_values, 0.1))
    for key, v in values.items():
        attr, value = key.split("__")
        s.set(attr.replace("_", ".") if attr.startswith(("poke_", "grasp_")) else attr,
              value.replace("_", "-"), v)
    return s


def test_fig2_example_picks_green_large_sphere():
    d = study_domain()
    s = _sal(d, colour__pink=0.0, colour__blue=0.48, colour__green=0.56, colour__orange=0.51,
             size__large=0.7, shape__sphere=0.6)
    obj, _ = s.select(np.random.default_rng(0))
    assert obj.id == "large-green-sphere"


def test_action_type_first_then_its_own_parameters():
    d = study_domain()
    # The poke's parameters are very salient, but grasp wins the action type.
    s = _sal(d, action_type__grasp=0.9, action_type__poke=0.3, poke_speed__very_fast=1.0,
             poke_distance__close=1.0, grasp_width__small=0.5, grasp_distance__middle=0.4)
    _, action = s.select(np.random.default_rng(0))
    assert str(action) == "grasp width=small distance=middle"


def test_layout_restricts_to_existing_objects_and_picks_the_closest():
    d = physical_domain()
    s = _sal(d, colour__green=0.9, colour__pink=0.2, size__small=0.8, size__large=0.7)
    rng = np.random.default_rng(0)
    assert s.select(rng)[0].id == "small-green"
    # Without the small green one, large-green (0.9 + 0.7) beats small-pink (0.2 + 0.8).
    assert s.select(rng, layout=["large-green", "small-pink", "large-pink"])[0].id == "large-green"
    with pytest.raises(DomainError, match="no objects"):
        s.select(rng, layout=[])


def test_exact_ties_are_broken_uniformly():
    d = physical_domain()
    s = Saliencies(d, np.full(d.n_values, 0.5))  # everything tied
    rng = np.random.default_rng(7)
    picks = [s.select_indices(rng) for _ in range(4000)]
    objs = np.bincount([o for o, _ in picks], minlength=4) / 4000
    acts = np.bincount([a for _, a in picks], minlength=18) / 4000
    assert np.abs(objs - 0.25).max() < 0.03
    assert np.abs(acts - 1 / 18).max() < 0.02


def test_argmax_random_ties_never_picks_a_non_maximum():
    rng = np.random.default_rng(1)
    scores = np.array([[0.3, 0.7, 0.7, 0.1]] * 500)
    picks = argmax_random_ties(scores, rng.random(scores.shape))
    assert set(picks) == {1, 2}
    assert 0.4 < np.mean(picks == 1) < 0.6


def test_selection_consumes_a_fixed_count_of_draws():
    d = study_domain()
    s = Saliencies(d)
    r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
    s.select(r1, layout=["small-pink-cube"])
    r2.random(selection_draws(d))
    assert r1.random() == r2.random()


def test_bounds_and_bad_values():
    d = physical_domain()
    s = Saliencies(d)
    s.set("colour", "green", 1.7)
    assert s.get("colour", "green") == 1.0
    with pytest.raises(DomainError, match="in \\[0, 1\\]"):
        Saliencies(d, np.full(d.n_values, 2.0))
    with pytest.raises(DomainError, match="need 18 values"):
        Saliencies(d, [0.5, 0.5])
    with pytest.raises(DomainError, match="no attribute 'shape'"):
        s.get("shape", "cube")


def test_triples_name_every_slot_for_the_saliencies_message():
    d = physical_domain()
    s = Saliencies(d)
    s.randomize(np.random.default_rng(2))
    triples = s.triples()
    assert len(triples) == d.n_values
    assert ("colour", "green") == triples[0][:2]
    names = {t[0] for t in triples}
    assert names == {"colour", "size", "action_type", "poke.speed", "poke.distance",
                     "grasp.width", "grasp.distance"}
    assert all(0.0 <= t[2] <= 1.0 for t in triples)
