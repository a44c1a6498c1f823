"""The behaviour machine through whole interactions and every named failure, on scripted events."""

from __future__ import annotations

import math

import numpy as np
import pytest
from behaviour_rig import IDS, PLAYGROUND, learner_role, make_rig, partner_role, world_sounds

from playmates.attention import Saliencies
from playmates.behaviour import BehaviourError
from playmates.behaviour.adapters import LearnerRole, interaction_of
from playmates.behaviour.fsm import FAILURES, Behaviour, Settings, Timeouts
from playmates.behaviour.navigation import to_odom
from playmates.behaviour.roles import Choice
from playmates.behaviour.signals import InteractionOut, StateReport, Turn, TurnOut, Velocity
from playmates.domain import physical_domain, physical_environment
from playmates.strategies import Strategy

CYCLE = ["observe", "approach", "act", "observe_outcome", "return", "update"]


def finished(rig):
    return lambda: rig.fsm.state in ("done", "failed")


def test_one_learner_interaction_goes_through_every_state_and_acts_at_the_nominal_distance():
    rig = make_rig(learner_role("goal-directed"), budget=1)
    at_act = {}
    original = rig._arm

    def arm(cmd):
        # Where the robot stands when it acts: the chosen object straight ahead, at the distance.
        place = PLAYGROUND.place(rig.fsm.attempt.choice.object_id)
        ox, oy = to_odom(rig.fsm.home, place.x, place.y)
        at_act.update(distance=math.hypot(ox - rig.pose.x, oy - rig.pose.y) - 0.09, choice=rig.fsm.attempt.choice)
        original(cmd)

    rig._arm = arm
    rig.sounds = lambda cmd: [0.8]
    rig.start()
    rig.run_until(finished(rig))

    assert rig.states() == ["return", *CYCLE, "done"]
    assert rig.failures() == []
    choice = at_act["choice"]
    nominal = {"close": 0.10, "middle": 0.17, "far": 0.24}[choice.distance]
    assert abs(at_act["distance"] - nominal) <= 0.016
    [cmd] = rig.arm_commands()
    assert (cmd.primitive, cmd.parameter) == (choice.action_type, choice.primitive_parameter)
    [record] = rig.records()
    place = PLAYGROUND.place(choice.object_id)
    assert record["sequence"] == 1 and record["robot"] == "jimmy"
    assert record["object_id"] == choice.object_id
    assert record["context"] == {"colour": place.features["colour"], "size": place.features["size"]}
    assert record["action_type"] == choice.action_type and record["parameters"] == dict(choice.parameters)
    assert record["sound"] is True and record["sound_level"] == -20.0
    assert record["strategy"] == "goal-directed" and record["demonstration"] == ""
    # Back home, wheels stopped.
    assert math.hypot(rig.pose.x, rig.pose.y) < 0.03
    assert rig.velocity == Velocity(0.0, 0.0)


@pytest.mark.parametrize("strategy", ["goal-directed", "novelty", "random"])
def test_saliency_updates_follow_the_strategy_as_the_learning_core_computes_them(strategy):
    seed = 21
    rig = make_rig(learner_role(strategy, seed=seed), budget=4)
    rig.sounds = lambda cmd: [0.5] if cmd.primitive == "poke" else []
    rig.start()
    rig.run_until(finished(rig))
    records = rig.records()
    assert [r["sequence"] for r in records] == [1, 2, 3, 4]

    # The same run with the core called directly: initialise, select, update, in this order.
    domain = physical_domain()
    rng = np.random.default_rng(seed)
    sal = Saliencies(domain)
    core = Strategy(strategy)
    core.initialize(sal, rng)
    reports = rig.saliency_reports()
    assert len(reports) == 4 and all(r.update_source == "self" for r in reports)
    for record, report in zip(records, reports, strict=True):
        obj, action = sal.select(rng, IDS)
        assert (obj.id, str(action)) == (record["object_id"], str(domain.parse_action(
            " ".join([record["action_type"], *(f"{k}={v}" for k, v in record["parameters"].items())]))))
        core.update(sal, rng, own=interaction_of(record, "self"))
        published = {(a, v): s for a, v, s in report.objects + report.actions}
        assert published == {(a, v): s for a, v, s in sal.triples()}


def test_outcome_counts_only_onsets_inside_the_window_after_the_action_started():
    rig = make_rig(learner_role("random"), budget=3, outcome_window=2.0)
    script = iter([[-0.5], [2.6], [1.9]])  # before the action, after the window, inside it
    rig.sounds = lambda cmd: next(script)
    rig.start()
    rig.run_until(finished(rig))
    assert [r["sound"] for r in rig.records()] == [False, False, True]


def test_one_partner_interaction_demonstrates_by_its_policy_in_its_turn():
    rig = make_rig(partner_role("goal-only", "act50-obj50"), robot="jenny", budget=2, partner="jimmy",
                   turn_resend=1.0)
    rig.sounds = world_sounds("act50-obj50")(rig)
    rig.start()
    rig.run_until(lambda: rig.fsm.state == "wait_turn")
    for _ in range(40):
        rig.step()
    assert rig.arm_commands() == []  # never acts out of turn
    rig.feed(rig.fsm.on_turn(Turn("jimmy", "jenny", 1, 1), rig.now))
    rig.run_until(lambda: rig.fsm.state == "wait_turn")
    assert rig.states() == ["return", "wait_turn", *CYCLE, "wait_turn"]
    [record] = rig.records()
    env = physical_environment("act50-obj50")
    action = " ".join([record["action_type"], *(f"{k}={v}" for k, v in record["parameters"].items())])
    assert record["demonstration"] == "goal" and record["strategy"] == "goal-only"
    assert env.sounds(record["object_id"], action) and record["sound"] is True
    handed = [o.turn for o in rig.outputs if isinstance(o, TurnOut)]
    assert handed[0] == Turn("jenny", "jimmy", 2, 1)
    for _ in range(50):  # unanswered: resent, same turn number
        rig.step()
    assert len([o for o in rig.outputs if isinstance(o, TurnOut)]) >= 3
    assert {o.turn for o in rig.outputs if isinstance(o, TurnOut)} == {Turn("jenny", "jimmy", 2, 1)}
    # A resend of the turn it already took changes nothing.
    rig.feed(rig.fsm.on_turn(Turn("jimmy", "jenny", 1, 1), rig.now))
    assert rig.fsm.state == "wait_turn" and len(rig.arm_commands()) == 1


def test_partner_needs_the_other_robots_name():
    with pytest.raises(BehaviourError, match="partner"):
        make_rig(partner_role(), robot="jenny", budget=1)


def test_non_social_learner_with_a_social_strategy_is_refused():
    with pytest.raises(BehaviourError, match="'partner'"):
        make_rig(learner_role("stimulus-enhancement"), budget=1)


# ---- failures -----------------------------------------------------------------------------
def test_camera_silent_is_object_not_seen_then_skipped_then_aborted():
    rig = make_rig(learner_role(), budget=1, max_retries=1, max_skips=1)
    rig.camera = "off"
    rig.start()
    rig.run_until(finished(rig), limit=60)
    assert rig.fsm.state == "failed"
    assert set(rig.failures()) == {"object_not_seen"}
    reports = [r for r in rig.reports() if r.failure]
    assert "no BlobArray arrived" in reports[0].detail
    assert "skipped" in reports[0].detail  # no choice was made yet: nothing to retry
    assert "skipped in a row" in reports[-1].detail
    assert rig.records() == [] and rig.fsm.completed == 0


def test_wrong_object_in_front_is_object_mismatch_retried_then_skipped_not_counted():
    rig = make_rig(learner_role(), budget=1, max_retries=1, max_skips=0)
    rig.start()
    rig.run_until(lambda: rig.fsm.state == "approach")
    rig.camera = "swap"  # from here on the blob in front has the other colour
    rig.run_until(finished(rig))
    reports = [r for r in rig.reports() if r.failure]
    assert [r.failure for r in reports] == ["object_mismatch", "object_mismatch"]
    assert "retry 1/1 of the same interaction" in reports[0].detail
    assert reports[0].target_object == reports[1].target_object  # the retry kept the choice
    assert "skipped in a row" in reports[1].detail and rig.fsm.state == "failed"
    assert rig.arm_commands() == [] and rig.records() == []


def test_arm_failure_is_retried_and_the_retry_counts_once():
    rig = make_rig(learner_role(), budget=1)
    rig.arm = "failed"
    rig.start()
    rig.run_until(lambda: "action_failed" in rig.failures())
    rig.arm = "done"
    rig.run_until(finished(rig))
    assert rig.fsm.state == "done" and rig.failures() == ["action_failed"]
    failed = next(r for r in rig.reports() if r.failure)
    assert "servo 2 overload" in failed.detail
    first, second = rig.arm_commands()
    assert (first.primitive, first.parameter) == (second.primitive, second.parameter) and first.id != second.id
    assert [r["sequence"] for r in rig.records()] == [1] and rig.fsm.completed == 1


def test_silent_arm_is_arm_no_answer_and_a_late_status_of_the_old_action_is_ignored():
    rig = make_rig(learner_role(), budget=1, max_retries=1)
    rig.arm = "silent"
    rig.start()
    rig.run_until(lambda: "arm_no_answer" in rig.failures(), limit=60)
    assert "no ArmStatus at all" in next(r for r in rig.reports() if r.failure).detail
    rig.arm = "done"
    old = rig.arm_commands()[0].id
    rig.run_until(lambda: rig.fsm.state == "act")
    from playmates.behaviour.signals import ArmStatus
    rig.feed(rig.fsm.on_arm_status(ArmStatus(old, "done"), rig.now))  # stale: must not count
    assert rig.fsm.state == "act"
    rig.run_until(finished(rig))
    assert rig.fsm.state == "done" and [r["sequence"] for r in rig.records()] == [1]


def test_lost_odometry_is_navigation_timeout():
    rig = make_rig(learner_role(), budget=1, max_retries=0, max_skips=0)
    rig.start()
    rig.run_until(lambda: rig.fsm.state == "approach")
    rig.odometry = False
    rig.run_until(finished(rig), limit=200)
    assert rig.failures()[0] == "navigation_timeout"
    assert rig.fsm.state == "failed" and rig.records() == []


def test_an_estimate_far_from_the_known_place_is_distance_unreached_and_not_driven_into():
    rig = make_rig(learner_role(), budget=1, max_retries=0, max_skips=1)
    rig.fixed_distance = 0.5  # the detector's estimate does not follow the robot
    rig.start()
    rig.run_until(finished(rig), limit=200)
    assert rig.failures() == ["distance_unreached", "distance_unreached"]
    first = next(r for r in rig.reports() if r.failure)
    assert "not trusted" in first.detail and first.state == "return"  # skipped, went home
    assert rig.arm_commands() == [] and rig.fsm.state == "failed"
    assert rig.pose.x < 0.6  # never drove into the row of objects at x = 0.8


def test_after_a_skip_the_robot_waits_at_home_longer_each_time_before_the_next_look():
    # A fault that lasts a moment must not use up max_skips at once: 1 s at home after the first
    # skip, 2 s after the second, then the session is given up.
    def waits(pause: float) -> list[float]:
        rig = make_rig(learner_role(), budget=1, max_retries=0, max_skips=2, skip_pause=pause)
        rig.fixed_distance = 0.5  # every attempt is distance_unreached, and skipped
        rig.start()
        rig.run_until(finished(rig), limit=300)
        assert rig.failures() == ["distance_unreached"] * 3 and rig.fsm.state == "failed"
        timed = [(t, o) for t, o in zip(rig.times, rig.outputs) if isinstance(o, StateReport)]
        home = [t for t, o in timed if o.state == "return" and o.failure]
        looks = [t for t, o in timed if o.state == "observe" and o.previous_state == "return"]
        return [min(t for t in looks if t > h) - h for h in home[:2]]  # the drive home (+ the pause)

    drive, paused = waits(0.0), waits(1.0)
    assert [round(b - a, 6) for a, b in zip(drive, paused)] == [1.0, 2.0], (drive, paused)


def test_an_estimate_that_keeps_missing_the_tolerance_is_distance_unreached():
    # far: measured in the image all the way (nearer ones finish the last stretch on odometry)
    far = Choice("small-pink", "grasp", {"width": "small", "distance": "far"})
    rig = make_rig(FixedChoice(far), budget=1, max_retries=0, max_skips=0)
    rig.start()
    rig.run_until(lambda: rig.fsm.state == "approach")
    rig.fixed_distance = 0.24 + 0.03  # always 3 cm too far, wherever the robot stands
    rig.run_until(finished(rig), limit=200)
    assert rig.failures() == ["distance_unreached"]
    assert "after 4 adjustments" in next(r for r in rig.reports() if r.failure).detail


def test_empty_frames_are_object_not_seen_with_the_reason():
    rig = make_rig(learner_role(), budget=1, max_retries=0, max_skips=0)
    rig.camera = "empty"
    rig.start()
    rig.run_until(finished(rig), limit=60)
    assert rig.failures() == ["object_not_seen"]
    assert "every frame" in next(r for r in rig.reports() if r.failure).detail


def test_every_named_failure_is_published_on_the_state_topic():
    # The names the machine can report are the ones documented for BehaviourState.failure.
    assert set(FAILURES) == {"object_not_seen", "object_mismatch", "action_failed", "arm_no_answer",
                             "navigation_timeout", "distance_unreached", "partner_silent",
                             "observation_missing"}


# ---- records and acknowledgements -----------------------------------------------------------
def test_unacknowledged_records_are_republished_until_the_learner_acknowledges():
    rig = make_rig(learner_role(), budget=1, ack_resend=1.0)
    rig.start()
    rig.run_until(finished(rig))
    for _ in range(60):  # 3 s
        rig.step()
    sent = [o for o in rig.outputs if isinstance(o, InteractionOut)]
    assert len(sent) >= 4 and {o.record["sequence"] for o in sent} == {1}
    rig.feed(rig.fsm.on_ack("jenny", 1, rig.now))  # another robot's ack changes nothing
    assert rig.fsm.unacked
    rig.feed(rig.fsm.on_ack("jimmy", 1, rig.now))
    before = len(rig.outputs)
    for _ in range(60):
        rig.step()
    assert not any(isinstance(o, InteractionOut) for o in rig.outputs[before:])


def test_a_record_the_learner_refused_for_good_is_not_resent_and_is_named(caplog):
    rig = make_rig(learner_role(), budget=1, ack_resend=1.0)
    rig.start()
    rig.run_until(finished(rig))
    rig.feed(rig.fsm.on_ack("jimmy", 1, rig.now, True, "'sound' must be true or false"))
    assert not rig.fsm.unacked
    before = len(rig.outputs)
    for _ in range(60):  # 3 s, three resend periods
        rig.step()
    assert not any(isinstance(o, InteractionOut) for o in rig.outputs[before:])
    assert "the learner refused interaction #1 for good ('sound' must be true or false); it is not resent" \
        in caplog.text


def test_bad_settings_are_named():
    role = learner_role()
    with pytest.raises(BehaviourError, match="budget"):
        Behaviour(Settings(robot="jimmy", budget=0), role, PLAYGROUND)
    with pytest.raises(BehaviourError, match="no home for robot 'bob'"):
        Behaviour(Settings(robot="bob"), role, PLAYGROUND)
    with pytest.raises(BehaviourError, match="outcome_window"):
        Behaviour(Settings(robot="jimmy", outcome_window=-1.0), role, PLAYGROUND)


def test_lost_odometry_on_the_way_home_is_retried_then_aborts_but_keeps_the_record():
    rig = make_rig(learner_role(), budget=2, max_retries=1, timeouts=Timeouts(return_home=5.0))
    rig.start()
    rig.run_until(lambda: rig.fsm.state == "return" and rig.fsm.completed == 1)
    rig.odometry = False
    rig.run_until(finished(rig), limit=60)
    failures = [r for r in rig.reports() if r.failure]
    assert [r.failure for r in failures] == ["navigation_timeout", "navigation_timeout"]
    assert "return home" in failures[0].detail and "retry 1/1" in failures[0].detail
    assert rig.fsm.state == "failed" and "gave up" in failures[1].detail
    # The interaction happened and was recorded before the way home failed: it is not lost.
    assert [r["sequence"] for r in rig.records()] == [1] and rig.fsm.unacked


def test_a_slow_action_keeps_the_window_open_until_the_arm_is_done():
    rig = make_rig(learner_role("random"), budget=1, outcome_window=2.0)
    rig.arm_delay = 5.0  # the arm reports DONE 5 s after the action started
    rig.sounds = lambda cmd: [4.5]  # the strike comes late, but before DONE
    rig.start()
    rig.run_until(finished(rig))
    assert [r["sound"] for r in rig.records()] == [True]


class FixedChoice(LearnerRole):
    """A learner whose every choice is given (to put the robot at a particular distance)."""

    def __init__(self, choice: Choice) -> None:
        super().__init__(Strategy("random"), physical_domain(), IDS, 0)
        self.fixed = choice

    def choose(self) -> Choice:
        return self.fixed


def test_neck_looks_down_to_adjust_and_the_last_centimetres_go_by_odometry():
    choice = Choice("large-pink", "poke", {"speed": "fast", "distance": "close"})
    rig = make_rig(FixedChoice(choice), budget=2, observe_neck=0.3, approach_neck=0.7)
    rig.camera_model = True  # from home the objects are in view only with the neck at 0.3
    distances = []
    original = rig._arm

    def arm(cmd):
        if cmd.primitive == "poke":
            place = PLAYGROUND.place("large-pink")
            ox, oy = to_odom(rig.fsm.home, place.x, place.y)
            distances.append(math.hypot(ox - rig.pose.x, oy - rig.pose.y) - 0.09)
        original(cmd)

    rig._arm = arm
    rig.start()
    rig.run_until(finished(rig))
    assert rig.fsm.state == "done" and rig.failures() == []
    necks = [(c.primitive, c.angle) for c in rig.arm_commands()]
    # Looks at the playground, looks down to adjust, pokes; the poke ends in the home pose.
    assert necks == [("neck", 0.3), ("neck", 0.7), ("poke", 0.0)] * 2
    acts = [r for r in rig.reports() if r.state == "act"]
    # Too close to stay in the image: the final stretch is driven on the last measurement.
    assert all("by odometry" in r.detail for r in acts)
    assert [r["context"] for r in rig.records()] == [{"colour": "pink", "size": "large"}] * 2
    assert all(abs(d - 0.10) <= 0.016 for d in distances), distances


def test_late_frames_are_judged_by_when_the_image_was_taken_not_when_it_arrived():
    # middle: measured once in the image, the last stretch on odometry, so one stale measurement
    # (an image from before the neck turned down, ranged with the new angle) would stick.
    choice = Choice("small-green", "grasp", {"width": "small", "distance": "middle"})
    rig = make_rig(FixedChoice(choice), budget=1, observe_neck=0.3, approach_neck=0.7)
    rig.frame_lag = 0.8  # longer than the settle time: an arrival-time check would use stale views
    distances = []
    original = rig._arm

    def arm(cmd):
        if cmd.primitive == "grasp":
            place = PLAYGROUND.place("small-green")
            ox, oy = to_odom(rig.fsm.home, place.x, place.y)
            distances.append(math.hypot(ox - rig.pose.x, oy - rig.pose.y) - 0.09)
        original(cmd)

    rig._arm = arm
    rig.start()
    rig.run_until(finished(rig))
    assert rig.fsm.state == "done" and rig.failures() == []
    assert abs(distances[0] - 0.17) <= 0.016, distances
