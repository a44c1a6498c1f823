"""A switching learner in the behaviour machine: it takes turns like a social strategy, updates by
the strategy it chose after each demonstration, names that strategy in every record, and resumes
from its session file."""

from __future__ import annotations

import numpy as np
import pytest
from behaviour_rig import IDS, Pair, Rig, learner_role, make_rig, partner_role, world_sounds

from playmates.attention import Saliencies
from playmates.behaviour.adapters import interaction_of
from playmates.behaviour.fsm import Behaviour
from playmates.behaviour.persistence import SessionStore
from playmates.behaviour.signals import InteractionOut, TurnOut
from playmates.domain import physical_domain
from playmates.strategies import STRATEGIES
from playmates.switching import SWITCHERS, UNINFORMED, SwitchingStrategy, split_label

SETTING = "act50-obj25"


def pair(name: str, budget: int, seed: int = 5, state_dir=None) -> Pair:
    files = {} if state_dir is None else {"jimmy": state_dir / "jimmy.json", "jenny": state_dir / "jenny.json"}
    learner = make_rig(learner_role(name, seed=seed), "jimmy", budget=budget, partner="jenny",
                       state_file=files.get("jimmy"))
    partner = make_rig(partner_role("same-goal", SETTING), "jenny", budget=budget, partner="jimmy",
                       state_file=files.get("jenny"))
    for rig in (learner, partner):
        rig.sounds = world_sounds(SETTING)(rig)
    p = Pair(learner, partner)
    p.start()
    return p


def core_replay(name: str, seed: int, own: list[dict], demos: list[dict]):
    """The switcher called directly on the same interactions: choices and saliencies per step."""
    domain = physical_domain()
    rng = np.random.default_rng(seed)
    sal = Saliencies(domain)
    core = SwitchingStrategy(name, domain)
    core.initialize(sal, rng)
    chosen, values = [UNINFORMED], []
    for mine, demo in zip(own, demos, strict=True):
        obj, _ = sal.select(rng, IDS)
        assert obj.id == mine["object_id"]
        chosen.append(core.update(sal, rng, own=interaction_of(mine, "self"),
                                  partner=interaction_of(demo, "partner")))
        values.append({(a, v): s for a, v, s in sal.triples()})
    return chosen, values


@pytest.mark.parametrize("name", list(SWITCHERS))
def test_a_switcher_names_its_choice_in_every_record_and_updates_as_the_core_does(name):
    p = pair(name, budget=5)
    p.run_until(p.finished)
    assert p.learner.fsm.state == "done" and p.partner.fsm.state == "done"
    mine, theirs = p.learner.records(), p.partner.records()
    assert [r["sequence"] for r in mine] == [1, 2, 3, 4, 5]
    labels = [split_label(r["strategy"]) for r in mine]
    assert all(switcher == name and strategy in STRATEGIES for switcher, strategy in labels)
    assert theirs[0]["strategy"] == "same-goal"  # the partner's records keep its behaviour
    chosen, values = core_replay(name, 5, mine, theirs)
    # Interaction t + 1 is chosen by the strategy picked after step t; the first by the uninformed one.
    assert [s for _, s in labels] == chosen[:5]
    reports = p.learner.saliency_reports()
    assert [r.update_source for r in reports] == ["partner"] * 5
    for report, want in zip(reports, values, strict=True):
        assert {(a, v): s for a, v, s in report.objects + report.actions} == want


def test_the_role_reports_what_chooses_next_and_keeps_its_configured_label():
    role = learner_role("switch-sides", seed=3)
    assert role.label == "switch-sides" and role.social and role.switching
    assert role.current == f"switch-sides:{UNINFORMED}"
    assert role.choose().strategy == role.current
    fixed = learner_role("novelty")
    assert not fixed.switching and fixed.current == "novelty" and fixed.choose().strategy == "novelty"


def restart(old: Rig, role) -> Rig:
    fsm = Behaviour(old.fsm.settings, role, old.fsm.playground, SessionStore(old.fsm.store.path))
    new = Rig(fsm, now=old.now + 2.0, pose=old.pose)
    new.sounds = old.sounds
    new.start()
    return new


@pytest.mark.parametrize("name", ["switch-stale", "switch-sides"])
def test_a_killed_switching_learner_resumes_with_its_switcher_state(tmp_path, name):
    reference = pair(name, budget=4, seed=9)
    reference.run_until(reference.finished)
    want = [(r["object_id"], r["action_type"], tuple(sorted(r["parameters"].items())), r["strategy"])
            for r in reference.learner.records()]

    p = pair(name, budget=4, seed=9, state_dir=tmp_path)
    p.run_until(lambda: p.partner.fsm.state == "act" and p.partner.fsm.completed == 2)
    dead = p.learner
    p.dead = dead
    for _ in range(100):  # 5 s dead: what the partner sends it is lost
        p.partner.step()
    reborn = restart(dead, learner_role(name, seed=9))
    reborn.sounds = world_sounds(SETTING)(reborn)
    reborn.now = p.partner.now
    p.learner = reborn
    # What transient-local durability hands a restarted node: the partner's records and turns.
    for record in [o.record for o in p.partner.outputs if isinstance(o, InteractionOut)]:
        reborn.feed(reborn.fsm.on_partner_interaction(record, reborn.now))
    for turn in [o.turn for o in p.partner.outputs if isinstance(o, TurnOut)][-10:]:
        reborn.feed(reborn.fsm.on_turn(turn, reborn.now))
    p.__post_init__()
    p.run_until(p.finished, limit=600)
    seen: dict[int, tuple] = {}
    for o in dead.outputs + reborn.outputs:
        if isinstance(o, InteractionOut) and o.record["robot"] == "jimmy":
            r = o.record
            seen.setdefault(r["sequence"], (r["object_id"], r["action_type"],
                                            tuple(sorted(r["parameters"].items())), r["strategy"]))
    assert [seen[k] for k in sorted(seen)] == want
    assert reborn.fsm.role.values.values.tolist() == reference.learner.fsm.role.values.values.tolist()
    # Everything the switcher perceived before the kill came back from the session file.
    assert reborn.fsm.role.strategy.state_json() == reference.learner.fsm.role.strategy.state_json()
