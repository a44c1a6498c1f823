"""A behaviour node killed mid-session resumes from its session file: nothing lost or counted twice."""

from __future__ import annotations

import json

import pytest
from behaviour_rig import PLAYGROUND, Pair, Rig, learner_role, make_rig, partner_role, settings, world_sounds

from playmates.behaviour import BehaviourError
from playmates.behaviour.fsm import Behaviour
from playmates.behaviour.persistence import SessionStore
from playmates.behaviour.signals import InteractionOut, TurnOut

SEED = 13


def poke_sounds(cmd):
    return [0.6] if cmd.primitive == "poke" else []


def essence(record: dict) -> tuple:
    return (record["sequence"], record["object_id"], record["action_type"],
            tuple(sorted(record["parameters"].items())), record["sound"])


def test_store_round_trips_atomically(tmp_path):
    store = SessionStore(tmp_path / "s" / "jimmy.json")
    assert store.load() is None
    store.save({"sequence": 3, "level": float("nan")})
    store.save({"sequence": 4})
    assert store.load()["sequence"] == 4
    assert [p.name for p in (tmp_path / "s").iterdir()] == ["jimmy.json"]  # no temporary left


def test_damaged_session_file_is_kept_aside_and_named(tmp_path):
    path = tmp_path / "jimmy.json"
    path.write_text('{"format": "playmates-behaviour-session/1", "sequ')  # torn by hand
    with pytest.raises(BehaviourError, match="damaged.*moved it to"):
        SessionStore(path).load()
    assert (tmp_path / "jimmy.json.corrupt").read_text().endswith('"sequ')
    assert not path.exists()


def test_session_file_of_another_robot_or_strategy_is_refused(tmp_path):
    path = tmp_path / "session.json"
    rig = make_rig(learner_role("novelty"), state_file=path, budget=1)
    rig.start()
    rig.run_until(lambda: rig.fsm.state == "done")
    other = Behaviour(settings(budget=1), learner_role("random"), PLAYGROUND, SessionStore(path))
    with pytest.raises(BehaviourError, match="label 'novelty', not 'random'"):
        other.start(0.0)


def run_reference(tmp_path, budget=3):
    rig = make_rig(learner_role("goal-directed", seed=SEED), state_file=tmp_path / "ref.json", budget=budget)
    rig.sounds = poke_sounds
    rig.start()
    rig.run_until(lambda: rig.fsm.state == "done")
    return rig


def restart(old: Rig, path, role) -> Rig:
    """Kill: drop the machine; start a new one on the same file where the robot now stands."""
    fsm = Behaviour(old.fsm.settings, role, PLAYGROUND, SessionStore(path))
    new = Rig(fsm, now=old.now + 2.0, pose=old.pose)
    new.sounds = old.sounds
    new.start()
    return new


@pytest.mark.parametrize("kill_when", ["approach", "act", "observe_outcome", "return_after_outcome", "update"])
def test_killed_learner_resumes_and_the_session_matches_an_uninterrupted_one(tmp_path, kill_when):
    reference = run_reference(tmp_path)
    path = tmp_path / "jimmy.json"
    first = make_rig(learner_role("goal-directed", seed=SEED), state_file=path, budget=3)
    first.sounds = poke_sounds
    first.start()

    def at_kill_point():
        fsm = first.fsm
        if fsm.completed < 1:
            return False
        if kill_when == "return_after_outcome":
            return fsm.state == "return" and fsm.pending_update is not None and fsm.completed == 2
        if kill_when == "update":
            return fsm.completed == 2 and fsm.pending_update is None and fsm.state == "observe"
        return fsm.state == kill_when and fsm.completed == 1

    first.run_until(at_kill_point)
    second = restart(first, path, learner_role("goal-directed", seed=SEED))
    assert second.states()[0] == "return"  # first home, from wherever it was killed
    second.run_until(lambda: second.fsm.state == "done", limit=200)

    published = [o.record for rig in (first, second) for o in rig.outputs if isinstance(o, InteractionOut)]
    by_sequence: dict[int, set] = {}
    for record in published:
        by_sequence.setdefault(record["sequence"], set()).add(essence(record))
    # Every sequence once, 1..3, and a record sent by both lives is the same record.
    assert sorted(by_sequence) == [1, 2, 3] and all(len(v) == 1 for v in by_sequence.values())
    assert [next(iter(by_sequence[s])) for s in (1, 2, 3)] == [essence(r) for r in reference.records()]
    assert second.fsm.completed == 3
    assert second.fsm.role.values.values.tolist() == reference.fsm.role.values.values.tolist()
    saved = json.loads(path.read_text())
    assert saved["completed"] == 3 and saved["sequence"] == 3


def test_unacknowledged_records_survive_a_restart_and_are_sent_again(tmp_path):
    path = tmp_path / "jimmy.json"
    first = make_rig(learner_role(), state_file=path, budget=2)
    first.start()
    first.run_until(lambda: first.fsm.completed == 2)
    first.feed(first.fsm.on_ack("jimmy", 1, first.now))
    second = restart(first, path, learner_role())
    resent = [o.record["sequence"] for o in second.outputs if isinstance(o, InteractionOut)]
    assert resent == [2]  # 1 was acknowledged before the kill; 2 was not


def partner_history(partner: Rig):
    """What transient-local durability hands a restarted learner: the partner's turns and records."""
    turns = [o.turn for o in partner.outputs if isinstance(o, TurnOut)]
    records = [o.record for o in partner.outputs if isinstance(o, InteractionOut)]
    return turns[-10:], records[-100:]


@pytest.mark.parametrize("who", ["learner", "partner"])
def test_social_session_survives_a_restart_of_either_robot(tmp_path, who):
    def learner_rig():
        return make_rig(learner_role("stimulus-enhancement", seed=SEED), "jimmy",
                        state_file=tmp_path / "jimmy.json", budget=3, partner="jenny")

    def partner_rig():
        return make_rig(partner_role("goal-only"), "jenny", state_file=tmp_path / "jenny.json",
                        budget=3, partner="jimmy")

    p = Pair(learner_rig(), partner_rig())
    for rig in (p.learner, p.partner):
        rig.sounds = world_sounds("act50-obj50")(rig)
    p.start()
    victim = p.learner if who == "learner" else p.partner
    # Kill while the other robot is acting (learner) / in the middle of a demonstration (partner).
    if who == "learner":
        p.run_until(lambda: p.partner.fsm.state == "act" and p.partner.fsm.completed == 1)
    else:
        p.run_until(lambda: p.partner.fsm.state == "approach" and p.partner.fsm.completed == 1)
    dead_outputs = list(victim.outputs)
    p.dead = victim
    role = learner_role("stimulus-enhancement", seed=SEED) if who == "learner" else partner_role("goal-only")
    for _ in range(100):  # 5 s dead: the other side's messages to it are lost
        (p.partner if who == "learner" else p.learner).step()
    reborn = restart(victim, victim.fsm.store.path, role)
    reborn.sounds = world_sounds("act50-obj50")(reborn)
    reborn.now = (p.partner if who == "learner" else p.learner).now
    if who == "learner":
        p.learner = reborn
        turns, records = partner_history(p.partner)
        for record in records:
            reborn.feed(reborn.fsm.on_partner_interaction(record, reborn.now))
        for turn in turns:
            reborn.feed(reborn.fsm.on_turn(turn, reborn.now))
    else:
        p.partner = reborn
        for turn in [o.turn for o in p.learner.outputs if isinstance(o, TurnOut)][-10:]:
            reborn.feed(reborn.fsm.on_turn(turn, reborn.now))
    p.__post_init__()  # re-wire the link to the new process
    p.run_until(p.finished, limit=600)
    assert p.learner.fsm.state == "done" and p.partner.fsm.state == "done"

    def distinct(outputs, robot):
        seen: dict[int, set] = {}
        for o in outputs:
            if isinstance(o, InteractionOut) and o.record["robot"] == robot:
                seen.setdefault(o.record["sequence"], set()).add(essence(o.record))
        return seen

    assert victim.outputs == dead_outputs  # the killed machine really did nothing more
    old = dead_outputs
    for robot, outputs in (("jimmy", (old if who == "learner" else []) + p.learner.outputs),
                           ("jenny", (old if who == "partner" else []) + p.partner.outputs)):
        seen = distinct(outputs, robot)
        assert sorted(seen) == [1, 2, 3] and all(len(v) == 1 for v in seen.values()), (robot, seen)
    # The learner observed each of the three demonstrations exactly once.
    assert p.learner.fsm.last_partner_sequence == 3
    reports = [r for r in (dead_outputs if who == "learner" else []) + p.learner.outputs
               if type(r).__name__ == "SaliencyReport"]
    assert len(reports) == 3
