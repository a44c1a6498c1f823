"""The domain of Tables 1 and 3, the environments of Tables 2 and 4 / Sect. 6.2, the encoding."""

import numpy as np
import pytest

from playmates.domain import (
    PHYSICAL_SETTINGS,
    STUDY_PERCENTAGES,
    DomainError,
    Interaction,
    physical_domain,
    physical_environment,
    study_domain,
    study_environment,
)


def test_study_domain_has_24_objects_24_actions_and_both_distance_readings():
    per_action, shared = study_domain(), study_domain(shared_distance=True)
    for d in (per_action, shared):
        assert (d.n_objects, d.n_actions) == (24, 24)
        assert len({o.id for o in d.objects}) == 24
        assert len({str(a) for a in d.actions}) == 24
    # 9 object values + action type 2 + (3 + 4) per action, or one shared distance of 3
    assert per_action.n_values == 9 + 2 + 2 * (3 + 4) == 25
    assert shared.n_values == 9 + 2 + 3 + 4 + 4 == 22
    assert "grasp.distance" in [a.name for a in per_action.attributes]
    assert "distance" in [a.name for a in shared.attributes]


def test_physical_domain_has_4_spheres_and_18_actions():
    d = physical_domain()
    assert sorted(o.id for o in d.objects) == ["large-green", "large-pink", "small-green",
                                              "small-pink"]
    assert d.n_actions == 18
    assert "shape" not in [a.name for a in d.attributes]


@pytest.mark.parametrize("percent, count", list(zip(STUDY_PERCENTAGES, (18, 12, 6, 4, 2, 1))))
def test_tables_2_and_4_counts(percent, count):
    assert study_environment(percent, "25%").object_truth.sum() == count
    assert study_environment("25%", percent).action_truth.sum() == count


def test_table_2_and_4_rules_pick_the_described_members():
    env = study_environment("~4%", "~4%")
    d = env.domain
    assert env.sounds("small-green-cube", "grasp width=very-small distance=close")
    assert not env.sounds("small-green-sphere", "grasp width=very-small distance=close")
    assert not env.sounds("small-green-cube", "poke speed=very-fast distance=close")
    assert env.truth.sum() == 1
    e17 = study_environment("~17%", "~17%")
    assert e17.sounds("medium-green-cube", "poke speed=very-fast distance=middle")
    assert not e17.sounds("large-green-cube", "poke speed=very-fast distance=middle")
    assert not e17.sounds("medium-green-cube", "poke speed=very-fast distance=far")
    assert d.n_objects * d.n_actions == env.truth.size


def test_physical_settings_of_sect_6_2():
    counts = {s: (physical_environment(s).object_truth.sum(),
                  physical_environment(s).action_truth.sum()) for s in PHYSICAL_SETTINGS}
    assert counts == {"act50-obj50": (2, 9), "act50-obj25": (1, 9), "act3-obj50": (2, 1),
                      "act3-obj25": (1, 1)}
    env = physical_environment("act3-obj25")
    assert env.sounds("small-green", "grasp width=small distance=close")
    assert not env.sounds("small-pink", "grasp width=small distance=close")


def test_encoding_is_one_hot_with_per_action_distance():
    d = study_domain()
    x = d.encode("small-green-cube", "poke speed=fast distance=close")
    assert set(np.unique(x)) == {0.0, 1.0} and x.sum() == 6
    for attr, value in (("colour", "green"), ("size", "small"), ("shape", "cube"),
                        ("action_type", "poke"), ("poke.speed", "fast"), ("poke.distance", "close")):
        assert x[d.slot(attr, value)] == 1.0
    # a poke says nothing about the grasp's parameters
    assert x[[d.slot("grasp.distance", v) for v in ("far", "middle", "close")]].sum() == 0
    assert x[[d.slot("grasp.width", v) for v in d.attribute("grasp.width").values]].sum() == 0


def test_shared_distance_encoding_uses_one_slot_for_both_actions():
    d = study_domain(shared_distance=True)
    g = d.encode("small-green-cube", "grasp width=small distance=close")
    p = d.encode("small-green-cube", "poke speed=fast distance=close")
    assert g[d.slot("distance", "close")] == p[d.slot("distance", "close")] == 1.0
    assert g.sum() == p.sum() == 6


def test_pairs_x_is_object_major_encoding_of_every_pair():
    d = study_domain()
    assert d.pairs_x.shape == (576, 25)
    o, a = 5, 17
    assert np.array_equal(d.pairs_x[o * 24 + a], d.encode(o, a))


def test_action_strings_round_trip_and_put_distance_last():
    d = physical_domain()
    a = d.parse_action("poke distance=close speed=fast")
    assert str(a) == "poke speed=fast distance=close"
    assert all(d.parse_action(str(x)) == x for x in d.actions)


@pytest.mark.parametrize("bad, words", [
    ("poke speed=ludicrous distance=close", "no action"),
    ("poke speed", "not key=value"),
    ("", "empty action"),
])
def test_bad_actions_are_named(bad, words):
    with pytest.raises(DomainError, match=words):
        physical_domain().parse_action(bad)


def test_bad_object_and_percentages_are_named():
    with pytest.raises(DomainError, match="no object 'huge-green'"):
        physical_domain().object_index("huge-green")
    with pytest.raises(DomainError, match="choose one of"):
        study_environment("33%", "25%")
    with pytest.raises(DomainError, match="noise"):
        study_environment(noise=1.5)


def test_outcome_noise_flips_the_stated_fraction_and_always_draws():
    env = study_environment("25%", "25%", noise=0.2)
    rng = np.random.default_rng(3)
    flips = [env.outcome("small-green-cube", "poke speed=very-fast distance=far", rng) is False
             for _ in range(4000)]
    assert abs(np.mean(flips) - 0.2) < 0.02
    quiet = env.with_noise(0.0)
    r1, r2 = np.random.default_rng(1), np.random.default_rng(1)
    quiet.outcome(0, 0, r1)
    r2.random()
    assert r1.random() == r2.random()  # one draw per outcome, noise or not


def test_interaction_is_a_frozen_record():
    i = Interaction("small-green", "poke speed=fast distance=close", True, "partner")
    with pytest.raises(AttributeError):
        i.sound = False  # type: ignore[misc]
    d = physical_domain()
    assert d.interaction_indices(i) == (d.object_index("small-green"),
                                        d.action_index("poke speed=fast distance=close"))
