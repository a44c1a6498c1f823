"""Partner behaviours of Table 7 and the goal-only partner of Sect. 6.2."""

import numpy as np
import pytest

from playmates.domain import DomainError, physical_environment, study_environment
from playmates.partner import DEMONSTRATIONS, PARTNERS, PartnerBehaviour

N = 6000


def _draw(name, env, seed=11):
    partner = PartnerBehaviour(name)
    rng = np.random.default_rng(seed)
    return [partner.demonstrate_indices(env, rng) for _ in range(N)]


@pytest.mark.parametrize("name", ["same-goal", "different-goal", "focused-objects",
                                  "focused-actions", "goal-only"])
def test_demonstration_mix_matches_table_7(name):
    env = study_environment("~17%", "25%")
    draws = _draw(name, env)
    freq = np.array([sum(k == t for k, _, _ in draws) for t in DEMONSTRATIONS]) / N
    # 3 standard errors of a proportion at N = 6000 are below 0.02
    assert np.abs(freq - np.array(PARTNERS[name])).max() < 0.02, freq


def test_each_demonstration_type_shows_what_sect_5_2_says():
    env = study_environment("25%", "~17%")
    for kind, o, a in _draw("different-goal", env)[:2000]:
        maker, producing = env.object_truth[o], env.action_truth[a]
        assert {"goal": (True, True), "action": (False, True), "object": (True, False),
                "negative": (False, False)}[kind] == (maker, producing)
        assert env.sounds(o, a) == (kind == "goal")


def test_objects_and_actions_are_uniform_within_a_type():
    env = study_environment("50%", "25%")  # 12 sound-makers
    objs = [o for k, o, _ in _draw("goal-only", env)]
    counts = np.bincount(objs, minlength=24)[env.object_truth]
    assert len(counts) == 12 and np.abs(counts / N - 1 / 12).max() < 0.015


def test_layout_limits_the_partner_to_existing_objects():
    env = physical_environment("act50-obj50")
    partner = PartnerBehaviour("same-goal")
    rng = np.random.default_rng(0)
    layout = ["small-green", "large-pink"]
    for _ in range(200):
        _, obj, _ = partner.demonstrate(env, rng, layout)
        assert obj.id in layout


def test_focused_partner_per_sweep_and_bad_mixes():
    assert PartnerBehaviour.focused("objects").name == "focused-objects"
    with pytest.raises(DomainError, match="sweep"):
        PartnerBehaviour.focused("both")
    with pytest.raises(DomainError, match="summing to 1"):
        PartnerBehaviour("odd", [0.5, 0.5, 0.5, 0.0])
    with pytest.raises(DomainError, match="unknown partner"):
        PartnerBehaviour("teacher")
    custom = PartnerBehaviour("mine", {"goal": 0.5, "negative": 0.5})
    assert custom.mix.tolist() == [0.5, 0.0, 0.0, 0.5]


def test_impossible_demonstration_types_are_refused():
    # Every object makes sound in this setting: a negative demonstration cannot be given.
    from playmates.domain import Environment, physical_domain

    env = Environment("all", physical_domain(), "all", [{"action_type": "poke"}])
    with pytest.raises(DomainError, match="no object-action pair of that type"):
        PartnerBehaviour("different-goal").demonstrate(env, np.random.default_rng(0))
