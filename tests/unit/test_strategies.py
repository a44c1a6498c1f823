"""Every saliency update rule of Table 6, against hand-computed saliencies."""

import numpy as np
import pytest

from playmates.attention import Saliencies
from playmates.domain import DomainError, Interaction, study_domain
from playmates.strategies import SOCIAL, STRATEGIES, TABLE6, Strategy, update_draws

D = study_domain()
OWN_OBJ, OWN_ACT = "small-green-cube", "poke speed=fast distance=close"
PARTNER_OBJ, PARTNER_ACT = "large-blue-sphere", "grasp width=small distance=far"


class Draws:
    """A stand-in for a Generator whose random(n) returns chosen numbers."""

    def __init__(self, rand=0.42, subset=None):
        self.rand, self.subset = rand, subset

    def random(self, n):
        assert n == update_draws(D)
        u = np.full(n, self.rand)
        if self.subset is not None:
            u[D.n_values:] = self.subset
        return u


def start():
    return Saliencies(D, np.full(D.n_values, 0.5))


def slots(obj, action):
    return set(np.flatnonzero(D.encode(obj, action)))


def expected_reinforce(base, obj, action, side, up=0.2, down=-0.1, other_action_too=False):
    """Hand rule: chosen values +up, other values of the same attributes +down."""
    d = D
    out = base.copy()
    chosen = slots(obj, action)
    atype = d.parse_action(action).action_type
    for i in range(d.n_values):
        attr, _ = d.slot_name(i)
        is_obj = i < d.n_object_values
        if side == "object" and not is_obj:
            continue
        if side == "action":
            if is_obj:
                continue
            if attr != "action_type" and not attr.startswith(atype + "."):
                continue  # the other action's parameters are not touched
        out[i] = base[i] + (up if i in chosen else down)
    return np.clip(out, 0, 1)


def run(name, own_sound=True, partner_sound=True, variant="table6", rng=None, base=None):
    s = start() if base is None else Saliencies(D, base.copy())
    own = Interaction(OWN_OBJ, OWN_ACT, own_sound)
    partner = Interaction(PARTNER_OBJ, PARTNER_ACT, partner_sound, "partner")
    Strategy(name, variant).update(s, rng or Draws(), own=own, partner=partner)
    return s.values


def obj_part(v):
    return v[: D.n_object_values]


def act_part(v):
    return v[D.n_object_values:]


def test_random_sets_every_value_to_rand():
    assert np.all(run("random") == 0.42)


def test_goal_directed_after_sound_reinforces_the_whole_interaction():
    v = run("goal-directed", own_sound=True)
    base = np.full(D.n_values, 0.5)
    exp = expected_reinforce(base, OWN_OBJ, OWN_ACT, "object")
    exp = expected_reinforce(exp, OWN_OBJ, OWN_ACT, "action")
    assert np.allclose(v, exp)
    # spot checks in numbers: green 0.7, pink 0.4; poke 0.7, grasp 0.4; grasp width untouched
    assert v[D.slot("colour", "green")] == pytest.approx(0.7)
    assert v[D.slot("colour", "pink")] == pytest.approx(0.4)
    assert v[D.slot("action_type", "grasp")] == pytest.approx(0.4)
    assert v[D.slot("poke.speed", "fast")] == pytest.approx(0.7)
    assert v[D.slot("poke.speed", "slow")] == pytest.approx(0.4)
    assert v[D.slot("grasp.width", "small")] == 0.5
    assert v[D.slot("grasp.distance", "close")] == 0.5


def test_goal_directed_after_silence_randomizes_everything():
    assert np.all(run("goal-directed", own_sound=False) == 0.42)


def test_novelty_prefers_what_was_not_just_used():
    v = run("novelty")
    assert v[D.slot("colour", "green")] == pytest.approx(0.4)
    assert v[D.slot("colour", "pink")] == pytest.approx(0.7)
    assert v[D.slot("action_type", "poke")] == pytest.approx(0.4)
    assert v[D.slot("action_type", "grasp")] == pytest.approx(0.7)
    assert v[D.slot("poke.distance", "close")] == pytest.approx(0.4)
    assert v[D.slot("poke.distance", "far")] == pytest.approx(0.7)
    assert v[D.slot("grasp.width", "large")] == 0.5  # the other action: unchanged
    exp = expected_reinforce(np.full(D.n_values, 0.5), OWN_OBJ, OWN_ACT, "object", -0.1, 0.2)
    exp = expected_reinforce(exp, OWN_OBJ, OWN_ACT, "action", -0.1, 0.2)
    assert np.allclose(v, exp)


def test_novelty_ignores_sound():
    assert np.array_equal(run("novelty", own_sound=True), run("novelty", own_sound=False))


def reinforced_by_partner(side):
    return expected_reinforce(np.full(D.n_values, 0.5), PARTNER_OBJ, PARTNER_ACT, side)


@pytest.mark.parametrize("partner_sound", [True, False])
def test_stimulus_enhancement_follows_the_partners_object_and_randomizes_actions(partner_sound):
    v = run("stimulus-enhancement", partner_sound=partner_sound)
    assert np.allclose(obj_part(v), obj_part(reinforced_by_partner("object")))
    assert v[D.slot("colour", "blue")] == pytest.approx(0.7)
    assert np.all(act_part(v) == 0.42)


def test_emulation_follows_the_object_only_after_a_sound():
    v = run("emulation", partner_sound=True)
    assert np.allclose(obj_part(v), obj_part(reinforced_by_partner("object")))
    assert np.all(act_part(v) == 0.42)
    assert np.all(run("emulation", partner_sound=False) == 0.42)


@pytest.mark.parametrize("partner_sound", [True, False])
def test_blind_mimicking_copies_the_action_and_randomizes_objects(partner_sound):
    v = run("blind-mimicking", partner_sound=partner_sound)
    assert np.all(obj_part(v) == 0.42)
    assert np.allclose(act_part(v), act_part(reinforced_by_partner("action")))
    assert v[D.slot("grasp.width", "small")] == pytest.approx(0.7)
    assert v[D.slot("poke.speed", "fast")] == 0.5  # the poke's parameters: unchanged


def test_goal_mimicking_copies_the_action_only_after_a_sound():
    v = run("goal-mimicking", partner_sound=True)
    assert np.all(obj_part(v) == 0.42)
    assert np.allclose(act_part(v), act_part(reinforced_by_partner("action")))
    assert np.all(run("goal-mimicking", partner_sound=False) == 0.42)


def test_blind_imitation_copies_object_and_action():
    v = run("blind-imitation", partner_sound=False)
    exp = expected_reinforce(reinforced_by_partner("object"), PARTNER_OBJ, PARTNER_ACT, "action")
    assert np.allclose(v, exp)


def test_goal_imitation_copies_after_sound_and_randomizes_after_silence():
    v = run("goal-imitation", partner_sound=True)
    exp = expected_reinforce(reinforced_by_partner("object"), PARTNER_OBJ, PARTNER_ACT, "action")
    assert np.allclose(v, exp)
    assert np.all(run("goal-imitation", partner_sound=False) == 0.42)


@pytest.mark.parametrize("name", ["emulation", "goal-mimicking", "goal-imitation"])
def test_text_variant_ignores_silent_demonstrations(name):
    v = run(name, partner_sound=False, variant="text")
    obj_rule, act_rule = TABLE6[name]
    if obj_rule == "goal-partner":
        assert np.all(obj_part(v) == 0.5)  # unchanged instead of random
    else:
        assert np.all(obj_part(v) == 0.42)
    if act_rule == "goal-partner":
        assert np.all(act_part(v) == 0.5)
    # after a sound the text reading is Table 6's
    assert np.array_equal(run(name, partner_sound=True, variant="text"),
                          run(name, partner_sound=True))


def test_text_variant_goal_directed_updates_a_random_subset_of_attributes():
    n_attr = len(D.attributes)
    names = [a.name for a in D.attributes]
    subset = np.ones(n_attr)  # >= 0.5: not taken
    for keep in ("colour", "shape", "action_type", "poke.speed"):
        subset[names.index(keep)] = 0.1  # < 0.5: taken
    v = run("goal-directed", own_sound=True, variant="text", rng=Draws(subset=subset))
    assert v[D.slot("colour", "green")] == pytest.approx(0.7)
    assert v[D.slot("colour", "pink")] == pytest.approx(0.4)
    assert v[D.slot("shape", "cube")] == pytest.approx(0.7)
    # attributes outside the subset are randomized, so the next object shares only some values
    assert np.all(v[[D.slot("size", x) for x in ("small", "medium", "large")]] == 0.42)
    assert v[D.slot("action_type", "poke")] == pytest.approx(0.7)
    assert v[D.slot("poke.speed", "fast")] == pytest.approx(0.7)
    assert np.all(v[[D.slot("poke.distance", x) for x in ("far", "middle", "close")]] == 0.42)
    # the grasp was not used: its parameters keep their saliency, as in Table 6
    assert np.all(v[[D.slot("grasp.width", x) for x in D.attribute("grasp.width").values]] == 0.5)
    # silence: still random, as in Table 6
    assert np.all(run("goal-directed", own_sound=False, variant="text") == 0.42)


def test_bounds_are_enforced_after_every_update():
    base = np.full(D.n_values, 0.5)
    base[D.slot("colour", "blue")] = 0.95
    base[D.slot("colour", "pink")] = 0.05
    v = run("stimulus-enhancement", base=base)
    assert v[D.slot("colour", "blue")] == 1.0
    assert v[D.slot("colour", "pink")] == 0.0


def test_social_strategies_need_the_partner_and_others_their_own_interaction():
    s = start()
    rng = np.random.default_rng(0)
    with pytest.raises(DomainError, match="partner's interaction"):
        Strategy("emulation").update(s, rng, own=Interaction(OWN_OBJ, OWN_ACT, True))
    with pytest.raises(DomainError, match="own previous interaction"):
        Strategy("novelty").update(s, rng)
    with pytest.raises(DomainError, match="unknown strategy"):
        Strategy("telepathy")
    with pytest.raises(DomainError, match="unknown variant"):
        Strategy("random", "creative")
    assert {s for s in STRATEGIES if Strategy(s).social} == set(SOCIAL)


def test_every_update_consumes_the_same_draws():
    for name in STRATEGIES:
        r1, r2 = np.random.default_rng(4), np.random.default_rng(4)
        own = Interaction(OWN_OBJ, OWN_ACT, False)
        partner = Interaction(PARTNER_OBJ, PARTNER_ACT, True, "partner")
        Strategy(name).update(start(), r1, own=own, partner=partner)
        r2.random(update_draws(D))
        assert r1.random() == r2.random(), name


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(STRATEGIES), variant=st.sampled_from(["table6", "text"]),
       seed=st.integers(0, 2**32 - 1), own_sound=st.booleans(), partner_sound=st.booleans(),
       o=st.integers(0, 23), a=st.integers(0, 23), po=st.integers(0, 23), pa=st.integers(0, 23))
def test_any_update_stays_in_bounds_and_leaves_the_unused_action_alone(
        name, variant, seed, own_sound, partner_sound, o, a, po, pa):
    rng = np.random.default_rng(seed)
    s = Saliencies(D, rng.random(D.n_values))
    before = s.values.copy()
    own = Interaction(D.objects[o].id, str(D.actions[a]), own_sound)
    partner = Interaction(D.objects[po].id, str(D.actions[pa]), partner_sound, "partner")
    Strategy(name, variant).update(s, rng, own=own, partner=partner)
    assert np.all((s.values >= 0) & (s.values <= 1))
    obj_rule, act_rule = TABLE6[name]
    used = D.actions[a if act_rule.endswith("-own") else pa].action_type
    other = [t for t in D.action_types if t != used][0]
    untouched = [D.slot(attr.name, v) for attr in D.parameters[other] for v in attr.values]
    if act_rule in ("follow-partner", "novelty-own") or (
            act_rule == "goal-own" and own_sound) or (
            act_rule == "goal-partner" and (partner_sound or variant == "text")):
        assert np.array_equal(s.values[untouched], before[untouched])
