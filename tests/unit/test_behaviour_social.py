"""Social exploration: the learner acts, the partner demonstrates, the learner observes, in turns."""

from __future__ import annotations

import random

import numpy as np
import pytest
from behaviour_rig import IDS, Pair, learner_role, make_rig, partner_role, world_sounds

from playmates.attention import Saliencies
from playmates.behaviour.adapters import interaction_of
from playmates.behaviour.signals import Turn, TurnOut
from playmates.domain import physical_domain
from playmates.strategies import Strategy


def pair(strategy: str = "stimulus-enhancement", budget: int = 3, setting: str = "act50-obj50",
         channel=None, seed: int = 5, hand_over: str = "outcome") -> Pair:
    learner = make_rig(learner_role(strategy, seed=seed), "jimmy", budget=budget, partner="jenny",
                       hand_over=hand_over)
    partner = make_rig(partner_role("goal-only", setting), "jenny", budget=budget, partner="jimmy",
                       hand_over=hand_over)
    for rig in (learner, partner):
        rig.sounds = world_sounds(setting)(rig)
    p = Pair(learner, partner) if channel is None else Pair(learner, partner, channel)
    p.start()
    return p


def overlaps(a: list[tuple[float, float]], b: list[tuple[float, float]], step: float = 0.05) -> bool:
    # The pair steps one robot after the other, so a hand-over reaches the second robot with the
    # time of its previous step: allow that one step.
    return any(s1 < e2 - step - 1e-9 and s2 < e1 - step - 1e-9 for s1, e1 in a for s2, e2 in b)


def core_replay(strategy: str, seed: int, learner_records: list[dict], partner_records: list[dict]):
    """The learner's saliencies after each observation, from the learning core called directly."""
    domain = physical_domain()
    rng = np.random.default_rng(seed)
    sal = Saliencies(domain)
    core = Strategy(strategy)
    core.initialize(sal, rng)
    out = []
    for own, demo in zip(learner_records, partner_records, strict=True):
        obj, action = sal.select(rng, IDS)
        assert obj.id == own["object_id"]
        core.update(sal, rng, partner=interaction_of(demo, "partner"))
        out.append({(a, v): s for a, v, s in sal.triples()})
    return out


@pytest.mark.parametrize("strategy", ["stimulus-enhancement", "blind-mimicking"])
def test_robots_take_turns_and_the_learner_updates_from_each_demonstration(strategy):
    p = pair(strategy)
    p.run_until(p.finished)
    learner, partner = p.learner, p.partner
    assert learner.fsm.state == "done" and partner.fsm.state == "done"
    mine, theirs = learner.records(), partner.records()
    assert [r["sequence"] for r in mine] == [1, 2, 3] and [r["sequence"] for r in theirs] == [1, 2, 3]
    # Strict alternation: learner acts, partner demonstrates, learner acts, ...
    stamps = sorted([(r["stamp"], "jimmy") for r in mine] + [(r["stamp"], "jenny") for r in theirs])
    assert [who for _, who in stamps] == ["jimmy", "jenny"] * 3
    # From looking to the decided outcome they never overlap in time, so their sounds cannot mix;
    # one drives home while the other sets off (the turn passes when the outcome is decided).
    assert not overlaps(learner.active_intervals("return"), partner.active_intervals("return"))
    assert overlaps(learner.active_intervals(), partner.active_intervals())
    assert all(r["demonstration"] == "goal" and r["sound"] for r in theirs)
    # The learner's saliencies follow the strategy applied to the partner's records.
    reports = learner.saliency_reports()
    assert [r.update_source for r in reports] == ["partner"] * 3
    expected = core_replay(strategy, 5, mine, theirs)
    for report, want in zip(reports, expected, strict=True):
        assert {(a, v): s for a, v, s in report.objects + report.actions} == want
    # Turn numbers: learner 1, 3, 5 and the final 7; partner 2, 4, 6.
    sent = {(o.turn.robot, o.turn.turn, o.turn.next_robot) for rig in (learner, partner)
            for o in rig.outputs if isinstance(o, TurnOut)}
    assert sent == {("jimmy", 1, "jenny"), ("jenny", 2, "jimmy"), ("jimmy", 3, "jenny"), ("jenny", 4, "jimmy"),
                    ("jimmy", 5, "jenny"), ("jenny", 6, "jimmy"), ("jimmy", 7, "")}


def test_handing_over_at_home_keeps_one_robot_moving_at_a_time_and_takes_longer():
    early, late = pair(budget=3), pair(budget=3, hand_over="home")
    for p in (early, late):
        p.run_until(p.finished)
        assert [r["sequence"] for r in p.learner.records()] == [1, 2, 3]
        assert [r["sequence"] for r in p.partner.records()] == [1, 2, 3]
    assert not overlaps(late.learner.active_intervals(), late.partner.active_intervals())
    # The same choices in the same order; only the waiting differs.
    assert [(r["object_id"], r["action_type"], r["parameters"]) for r in early.learner.records()] == \
        [(r["object_id"], r["action_type"], r["parameters"]) for r in late.learner.records()]
    assert early.learner.now < late.learner.now - 3 * 2.0  # each of the 6 returns overlaps the other's approach


def test_a_turn_that_comes_back_during_the_return_is_not_handed_over_twice():
    learner = make_rig(learner_role("stimulus-enhancement", seed=5), "jimmy", budget=2, partner="jenny")
    learner.sounds = world_sounds("act50-obj50")(learner)
    learner.start()
    learner.run_until(lambda: learner.fsm.state == "return" and learner.fsm.completed == 1)
    handed = [o.turn for o in learner.outputs if isinstance(o, TurnOut)]
    assert [(t.turn, t.next_robot) for t in handed] == [(1, "jenny")]  # passed on with the outcome
    # A quick partner: its demonstration and the turn back arrive while the learner drives home.
    demo = {"robot": "jenny", "sequence": 1, "object_id": "small-pink", "context": {"colour": "pink", "size": "small"},
            "action_type": "poke", "parameters": {"speed": "fast", "distance": "close"}, "sound": True,
            "sound_level": 0.5, "strategy": "goal-only", "demonstration": "goal", "stamp": learner.now}
    learner.feed(learner.fsm.on_partner_interaction(demo, learner.now))
    learner.feed(learner.fsm.on_turn(Turn("jenny", "jimmy", 2, 1), learner.now))
    assert learner.fsm.state == "return"
    learner.run_until(lambda: learner.fsm.completed == 2 and learner.fsm.state == "return")
    states = learner.states()
    first_home = states.index("update")
    assert states[first_home:first_home + 4] == ["update", "observe_partner", "update", "observe"]
    assert [r.update_source for r in learner.saliency_reports()] == ["partner"]  # the demonstration, once
    sent = sorted({(o.turn.turn, o.turn.next_robot) for o in learner.outputs if isinstance(o, TurnOut)})
    assert sent == [(1, "jenny"), (3, "jenny")]  # turn 2 came back once; nothing handed twice


def test_lost_and_duplicated_turns_and_records_still_give_every_round_once():
    rng = random.Random(3)

    def channel(kind, msg):
        r = rng.random()
        return 0 if r < 0.4 else 2 if r < 0.6 else 1  # 40 % lost, 20 % duplicated

    p = pair("stimulus-enhancement", budget=4, channel=channel)
    p.run_until(p.finished, limit=600)
    lost = sum(1 for kind, _, copies in p.log if kind == "turn" and copies == 0)
    doubled = sum(1 for kind, _, copies in p.log if kind == "turn" and copies == 2)
    assert lost >= 3 and doubled >= 1  # the run really exercised both
    learner, partner = p.learner, p.partner
    assert learner.fsm.state == "done"
    assert [r["sequence"] for r in learner.records()] == [1, 2, 3, 4]
    assert [r["sequence"] for r in partner.records()] == [1, 2, 3, 4]
    assert len(partner.arm_commands()) == 4 and len(learner.arm_commands()) == 4
    assert not overlaps(learner.active_intervals("return"), partner.active_intervals("return"))
    sources = [r.update_source for r in learner.saliency_reports()]
    assert sources == ["partner"] * 4
    assert learner.fsm.last_partner_sequence == 4


def test_a_silent_partner_is_reported_retried_and_then_aborts_the_session():
    learner = make_rig(learner_role("stimulus-enhancement"), "jimmy", budget=2, partner="jenny", max_retries=1)
    learner.start()
    learner.run_until(lambda: learner.fsm.state == "failed", limit=200)
    silent = [r for r in learner.reports() if r.failure]
    assert [r.failure for r in silent] == ["partner_silent", "partner_silent"]
    assert "retry 1/1" in silent[0].detail and "gave up" in silent[1].detail
    assert len(learner.records()) == 1  # its own interaction stands; nothing invented
    resent = [o for o in learner.outputs if isinstance(o, TurnOut)]
    assert len(resent) > 10 and {o.turn.turn for o in resent} == {1}  # kept offering turn 1


def test_a_demonstration_whose_record_never_arrives_is_observation_missing_and_the_session_goes_on():
    p = pair("stimulus-enhancement", budget=2, channel=lambda kind, msg: 0 if kind == "record" else 1)
    p.run_until(p.finished, limit=300)
    learner = p.learner
    assert learner.fsm.state == "done"
    assert learner.failures() == ["observation_missing", "observation_missing"]
    assert learner.saliency_reports() == []  # nothing observed, nothing updated
    assert [r["sequence"] for r in learner.records()] == [1, 2]
