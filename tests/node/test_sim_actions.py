"""Actions through the real dynamixel node on the virtual servos; outcomes heard by the real sound detector.

Processes: the bridge (``playmates sim``), the dynamixel node on Jimmy's servo pty, the
sound_detector on Jimmy's audio; the test speaks only ArmAction and listens to ArmStatus,
sound_events and (to check the classification) the ground truth. Nothing tells the world which
action was intended: it measures what the servos did.
"""

from __future__ import annotations

import time

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from support.processes import TopicListener, TopicPublisher, start_node, start_playmates, wait_until

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
OUTCOMES = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
DONE, FAILED = 2, 3


def test_fast_poke_rattles_slow_poke_does_not_and_grasps_are_classified_by_width(tmp_path):
    link = tmp_path / "jimmy" / "ttyDXL"
    with start_playmates("sim", "--robots", "jimmy", "--setting", "fast-poke", "--rtf", "2", "--no-camera",
                         "--place", "jimmy=small-green:close", "--link-dir", str(tmp_path)) as sim:
        sim.wait_for_line("jimmy: servo port", timeout=45)
        with start_node("dynamixel", "-r", "__ns:=/jimmy", "-p", "robot:=jimmy", "-p", f"port:={link}",
                        "-p", "use_sim_time:=true"), \
             start_node("sound_detector", "-r", "__ns:=/jimmy", "-p", "use_sim_time:=true"), \
             TopicListener("/jimmy/arm/status", "playmates_msgs/msg/ArmStatus", RELIABLE) as status, \
             TopicListener("/jimmy/sound_events", "playmates_msgs/msg/SoundEvent", RELIABLE) as sounds, \
             TopicListener("/sim/ground_truth/outcomes", "playmates_msgs/msg/GroundTruthOutcome", OUTCOMES) as truth, \
             TopicPublisher("/jimmy/arm/action", "playmates_msgs/msg/ArmAction", RELIABLE) as action:
            status.wait_for_publishers(1, timeout=30)
            sounds.wait_for_publishers(1, timeout=30)
            action.wait_for_subscribers(1, timeout=30)

            def spin():
                for listener in (status, sounds, truth):
                    listener.spin_for(0.03)

            def act(request_id: int, primitive: str, parameter: str, settle: float = 1.5):
                action.publish(action.type(id=request_id, primitive=primitive, parameter=parameter))

                def finished():
                    spin()
                    return [s for s in status.messages if s.id == request_id and s.state in (DONE, FAILED)]

                end = wait_until(finished, timeout=30, what=f"{primitive} {parameter} to finish")[0]
                assert end.state == DONE, end.reason
                # Let the last audio blocks reach the detector (an event is reported when it ends).
                until = time.monotonic() + settle
                while time.monotonic() < until:
                    spin()
                return [o for o in truth.messages if o.action_type == primitive][-1:]
            (fast,) = act(1, "poke", "fast")
            assert (fast.object_id, fast.action, fast.sound) == ("small-green", "poke speed=fast distance=close", True)
            wait_until(lambda: spin() or sounds.messages, timeout=10, what="the rattle's sound event")
            assert len(sounds.messages) == 1
            event = sounds.messages[0]
            onset = event.header.stamp.sec + event.header.stamp.nanosec * 1e-9
            contact = fast.header.stamp.sec + fast.header.stamp.nanosec * 1e-9
            assert abs(onset - contact) < 0.1  # sim time: heard when the arm struck
            assert 2500 <= event.pitch <= 7000

            (slow,) = act(2, "poke", "slow")
            assert (slow.action, slow.sound) == ("poke speed=slow distance=close", False)
            assert len(sounds.messages) == 1  # silence: in this setting only fast pokes sound

            # Every width is checked in tests/unit/test_sim_world.py; here the two ends, end to end.
            for request_id, width in ((3, "small"), (4, "large")):
                (grasp,) = act(request_id, "grasp", width, settle=0.3 if width == "small" else 1.5)
                assert grasp.action == f"grasp width={width} distance=close"
                assert abs(grasp.measured_width - {"small": 0.04, "medium": 0.09, "large": 0.14}[width]) < 0.01
            assert len(sounds.messages) == 1
    assert "SOUND" in sim.output  # the bridge logs each outcome
