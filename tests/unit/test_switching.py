"""Strategy switching: the fast path equals the per-interaction one, the cues are read right, and
Table 6 itself stays what it was."""

from __future__ import annotations

import numpy as np
import pytest

from playmates.attention import Saliencies
from playmates.domain import DomainError, Interaction, physical_domain, study_domain
from playmates.experiments.core import Condition, run_condition, simulate
from playmates.experiments.reference import run_episode
from playmates.strategies import STRATEGIES, Strategy, update_batch, update_draws
from playmates.switching import (
    STALE_CYCLE,
    STALE_WINDOW,
    SWITCHERS,
    UNINFORMED,
    SwitchingStrategy,
    SwitchState,
    make_strategy,
    split_label,
    strategy_label,
    update_rows,
)

CASES = [
    ("25%", "25%", "focused-objects", "table6", "study"),
    ("75%", "~8%", "different-goal", "text", "study"),
    (None, None, "goal-only", "table6", "physical"),
]


@pytest.mark.parametrize("name", list(SWITCHERS))
@pytest.mark.parametrize("objs,acts,partner,variant,domain", CASES)
def test_fast_path_equals_the_per_interaction_switcher(name, objs, acts, partner, variant, domain):
    kw = {"domain": "physical", "setting": "act3-obj25", "checkpoints": (8,)} if domain == "physical" \
        else {"objects": objs, "actions": acts, "checkpoints": (6, 28)}
    cond = Condition(name, partner=partner, variant=variant, **kw)
    fast = run_condition(cond, 3, range(5))
    horizon = max(cond.checkpoints)
    for r in range(5):
        ref = run_episode(cond, 3, r, engine="libsvm")
        for m, values in ref["svm"].items():
            assert np.array_equal(fast.metrics["svm"][m][:, r], values), (m, r)
        # The strategy that chose each interaction, one repetition at a time.
        chose = [STRATEGIES.index(s) for s in ref["chose"]["strategy"][:horizon]]
        episode = simulate(cond, 3, range(r, r + 1))
        assert chose == [STRATEGIES.index(UNINFORMED)] + episode["choice"][0, : horizon - 1].tolist()
    counts = fast.extra["choices"]
    assert counts.shape == (horizon, len(STRATEGIES)) and (counts.sum(axis=1) == 5).all()


def final_choices(name: str, objs: str, acts: str, partner: str) -> dict[str, float]:
    episode = simulate(Condition(name, objs, acts, partner=partner), 11, range(200))
    last = np.bincount(episode["choice"][:, -1], minlength=len(STRATEGIES)) / 200
    return {s: float(last[i]) for i, s in enumerate(STRATEGIES) if last[i]}


@pytest.mark.parametrize("objs,acts,partner,mechanism", [
    ("25%", "25%", "same-goal", "blind-imitation"),
    ("~8%", "25%", "focused-objects", "stimulus-enhancement"),
    ("25%", "~17%", "focused-actions", "blind-mimicking"),
    ("25%", "~4%", "different-goal", "goal-imitation"),
])
def test_the_partner_switcher_recognises_the_kind_of_partner(objs, acts, partner, mechanism):
    share = final_choices("switch-partner", objs, acts, partner)
    assert share.get(mechanism, 0.0) >= 0.8, share


@pytest.mark.parametrize("objs,acts,partner,followed", [
    ("~8%", "25%", "focused-objects", "stimulus-enhancement"),  # objects only
    ("25%", "~8%", "focused-actions", "blind-mimicking"),  # actions only
    ("25%", "~4%", "same-goal", "blind-imitation"),  # both
])
def test_the_sides_switcher_follows_the_side_the_partner_gets_right(objs, acts, partner, followed):
    assert final_choices("switch-sides", objs, acts, partner).get(followed, 0.0) >= 0.8


def test_the_sides_switcher_leaves_the_objects_of_a_partner_who_mostly_shows_silent_ones():
    # Different goal, 75% sound-makers: 60% of the demonstrations are on the other 25%.
    share = final_choices("switch-sides", "75%", "25%", "different-goal")
    assert share.get("blind-mimicking", 0) + share.get("novelty", 0) >= 0.8, share


def silent(domain, i: int, who: str) -> Interaction:
    return Interaction(domain.objects[i % domain.n_objects].id, str(domain.actions[i % domain.n_actions]),
                       False, who)


def test_the_stale_switcher_moves_on_after_a_run_of_predicted_outcomes():
    domain = study_domain()
    sw = SwitchingStrategy("switch-stale", domain)
    sal, rng = Saliencies(domain), np.random.default_rng(0)
    sw.initialize(sal, rng)
    chosen = [sw.update(sal, rng, own=silent(domain, i, "self"), partner=silent(domain, 7 * i, "partner"))
              for i in range(2 * STALE_WINDOW)]
    # Silence is what the model expects: the strategy goes stale every STALE_WINDOW interactions.
    assert chosen == [STALE_CYCLE[0]] * (STALE_WINDOW - 1) + [STALE_CYCLE[1]] * STALE_WINDOW \
        + [STALE_CYCLE[2]]
    # An outcome it did not predict (a sound) keeps the current strategy for another window.
    sw2 = SwitchingStrategy("switch-stale", domain)
    sw2.initialize(sal, rng)
    seq = [silent(domain, i, "self") for i in range(STALE_WINDOW)]
    seq[STALE_WINDOW - 2] = Interaction(seq[STALE_WINDOW - 2].object, seq[STALE_WINDOW - 2].action, True)
    chosen = [sw2.update(sal, rng, own=o, partner=silent(domain, 5, "partner")) for o in seq]
    assert chosen == [STALE_CYCLE[0]] * STALE_WINDOW


def test_update_rows_is_table6_row_by_row():
    domain = study_domain()
    rng = np.random.default_rng(4)
    sal = rng.random((6, domain.n_values))
    u = rng.random((6, update_draws(domain)))
    own = (rng.integers(0, 24, 6), rng.integers(0, 24, 6), rng.random(6) < 0.5)
    partner = (rng.integers(0, 24, 6), rng.integers(0, 24, 6), rng.random(6) < 0.5)
    choice = np.array([0, 3, 7, 7, 1, 8])
    new = update_rows(sal, domain, choice, u, own, partner, "text")
    for r, k in enumerate(choice):
        one = update_batch(sal[r:r + 1], domain, STRATEGIES[k], u[r:r + 1],
                           tuple(x[r:r + 1] for x in own), tuple(x[r:r + 1] for x in partner), "text")
        assert np.array_equal(new[r], one[0])


def test_a_switcher_draws_what_a_fixed_strategy_draws():
    domain = physical_domain()
    a, b = np.random.default_rng(8), np.random.default_rng(8)
    sal_a, sal_b = Saliencies(domain), Saliencies(domain)
    sw = SwitchingStrategy("switch-sides", domain)
    sw.initialize(sal_a, a)
    sal_b.randomize(b)
    own, seen = silent(domain, 1, "self"), Interaction("small-green", "poke speed=fast distance=close", True, "partner")
    chosen = sw.update(sal_a, a, own=own, partner=seen)
    Strategy(chosen).update(sal_b, b, own=own, partner=seen)
    # The same numbers drawn and the very update of the strategy it chose.
    assert a.bit_generator.state == b.bit_generator.state
    assert np.array_equal(sal_a.values, sal_b.values)


def test_switcher_state_round_trips_and_continues_identically():
    domain = study_domain()
    steps = [(silent(domain, 3 * i, "self"),
              Interaction(domain.objects[i].id, str(domain.actions[2 * i]), i % 3 == 0, "partner"))
             for i in range(10)]
    one, sal_one, rng_one = SwitchingStrategy("switch-partner", domain), Saliencies(domain), np.random.default_rng(5)
    one.initialize(sal_one, rng_one)
    for own, seen in steps[:5]:
        one.update(sal_one, rng_one, own=own, partner=seen)
    two = SwitchingStrategy("switch-partner", domain)
    two.restore_json(one.state_json())
    sal_two, rng_two = sal_one.copy(), np.random.default_rng(5)
    rng_two.bit_generator.state = rng_one.bit_generator.state
    for own, seen in steps[5:]:
        assert one.update(sal_one, rng_one, own=own, partner=seen) == two.update(sal_two, rng_two, own=own, partner=seen)
    assert np.array_equal(sal_one.values, sal_two.values)


def test_names_labels_and_bad_input_are_explained():
    domain = study_domain()
    assert isinstance(make_strategy("novelty", domain), Strategy)
    assert make_strategy("switch-sides", domain).social
    with pytest.raises(DomainError, match="switch-sides"):
        make_strategy("switch-everything", domain)
    with pytest.raises(DomainError, match="needs a partner"):
        Condition("switch-partner")
    assert split_label(strategy_label("switch-sides", "novelty")) == ("switch-sides", "novelty")
    assert split_label("emulation") == (None, "emulation")
    state = SwitchingStrategy("switch-sides", domain).state_json()
    with pytest.raises(DomainError, match="not of switch-stale"):
        SwitchingStrategy("switch-stale", domain).restore_json(state)
    with pytest.raises(DomainError, match="physical domain needs 19: it was saved for another"):
        SwitchState.from_json(state["model"], physical_domain())
    small = SwitchingStrategy("switch-sides", physical_domain()).state_json()["model"]
    bad = dict(small, n=1, obj=[[30]], act=[[0]], sound=[[False]], demo=[[False]])
    with pytest.raises(DomainError, match="does not belong to the physical domain"):
        SwitchState.from_json(bad, physical_domain())
