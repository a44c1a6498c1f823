"""The behaviour node as a real process over DDS: one learner interaction, acknowledgement, restart.

The test process plays the robot's other nodes by script, over the real topics: it integrates
cmd_vel into odometry, reports the blobs the camera would see from that pose (what the blob
detector publishes), answers arm actions with STARTED/DONE and reports a sound onset during the
poke, as the sound detector would.
"""

from __future__ import annotations

import json
import math
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from playmates.behaviour.navigation import to_odom
from playmates.behaviour.places import load_playground
from playmates.perception.camera import load_camera
from playmates.tools.interfaces import get_message
from support.processes import start_node

LATCHED = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# What the blob detector measures from (hw/camera.yaml): distance from mounting.base_front, bearing
# from the optical centre (the behaviour re-localises from the blobs with the same model).
CAMERA = load_camera()
CAMERA_X = float(CAMERA.camera_position(0.3)[0])


class ScriptedRobot:
    """Odometry, camera blobs, arm and sound detector of /jimmy, driven by the node's commands."""

    def __init__(self, robot: str = "jimmy") -> None:
        self.robot = robot
        self.context = Context()
        rclpy.init(args=[], context=self.context)
        self.node = Node("scripted_robot", namespace=f"/{robot}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        n = self.node
        self.Odometry = get_message("nav_msgs/msg/Odometry")
        self.BlobArray = get_message("playmates_msgs/msg/BlobArray")
        self.Blob = get_message("playmates_msgs/msg/Blob")
        self.ArmStatus = get_message("playmates_msgs/msg/ArmStatus")
        self.SoundEvent = get_message("playmates_msgs/msg/SoundEvent")
        self.odom = n.create_publisher(self.Odometry, "odom", qos_profile_sensor_data)
        self.blobs = n.create_publisher(self.BlobArray, "blobs", qos_profile_sensor_data)
        self.status = n.create_publisher(self.ArmStatus, "arm/status", RELIABLE)
        self.sound = n.create_publisher(self.SoundEvent, "sound_events", RELIABLE)
        self.ack = n.create_publisher(get_message("playmates_msgs/msg/InteractionAck"), "interactions/ack", LATCHED)
        self.states, self.records, self.saliencies, self.actions, self.necks = [], [], [], [], []
        n.create_subscription(get_message("geometry_msgs/msg/Twist"), "cmd_vel", self.on_cmd_vel, RELIABLE)
        n.create_subscription(get_message("playmates_msgs/msg/ArmAction"), "arm/action", self.on_action, RELIABLE)
        n.create_subscription(get_message("playmates_msgs/msg/BehaviourState"), "behaviour/state",
                              self.states.append, QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                                                             durability=DurabilityPolicy.TRANSIENT_LOCAL))
        n.create_subscription(get_message("playmates_msgs/msg/Interaction"), "interactions", self.records.append, LATCHED)
        n.create_subscription(get_message("playmates_msgs/msg/Saliencies"), "saliencies", self.saliencies.append,
                              QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                         durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.x = self.y = self.yaw = 0.0
        self.v = self.w = 0.0
        self.pending: list[tuple[float, object, str]] = []
        self.playground = load_playground()
        self.home = self.playground.home(robot)
        self.last = time.monotonic()
        self.next_frame = 0.0

    def on_cmd_vel(self, msg) -> None:
        self.v, self.w = msg.linear.x, msg.angular.z

    def on_action(self, msg) -> None:
        if msg.primitive in ("poke", "grasp"):
            self.actions.append(msg)
        else:
            self.necks.append(msg)
        now = time.monotonic()
        self.pending.append((now + 0.1, self._status(msg, self.ArmStatus.STARTED), "status"))
        self.pending.append((now + 0.6, self._status(msg, self.ArmStatus.DONE), "status"))
        if msg.primitive == "poke":
            event = self.SoundEvent(duration=0.2, pitch=3000.0, level=-18.0, snr=20.0)
            event.header.stamp = self.node.get_clock().now().to_msg()  # onset: now, at the strike
            self.pending.append((now + 0.4, event, "sound"))

    def _status(self, action, state):
        msg = self.ArmStatus(id=action.id, primitive=action.primitive, parameter=action.parameter, state=state)
        msg.header.stamp = self.node.get_clock().now().to_msg()
        return msg

    def step(self, spin: float = 0.01) -> None:
        self.executor.spin_once(timeout_sec=spin)
        now = time.monotonic()
        dt, self.last = now - self.last, now
        self.yaw += self.w * dt
        self.x += self.v * dt * math.cos(self.yaw)
        self.y += self.v * dt * math.sin(self.yaw)
        odom = self.Odometry()
        odom.header.stamp = self.node.get_clock().now().to_msg()
        odom.pose.pose.position.x, odom.pose.pose.position.y = self.x, self.y
        odom.pose.pose.orientation.z, odom.pose.pose.orientation.w = math.sin(self.yaw / 2), math.cos(self.yaw / 2)
        self.odom.publish(odom)
        if now >= self.next_frame:
            self.next_frame = now + 0.1
            self.blobs.publish(self.frame())
        for item in [p for p in self.pending if p[0] <= now]:
            self.pending.remove(item)
            (self.status if item[2] == "status" else self.sound).publish(item[1])

    def frame(self):
        msg = self.BlobArray(neck_angle=0.3)
        msg.header.stamp = self.node.get_clock().now().to_msg()
        for place in self.playground.places:
            ox, oy = to_odom(self.home, place.x, place.y)  # odometry starts at the robot's home
            dx, dy = ox - self.x, oy - self.y
            rx = math.cos(-self.yaw) * dx - math.sin(-self.yaw) * dy
            ry = math.sin(-self.yaw) * dx + math.cos(-self.yaw) * dy
            bearing = math.atan2(ry, rx - CAMERA_X)
            if rx > CAMERA_X and abs(bearing) < 0.7:
                msg.blobs.append(self.Blob(colour=place.features["colour"], size_class=place.features["size"],
                                           bearing=bearing, distance=rx - CAMERA.base_front, area=400))
        return msg

    def run_until(self, predicate, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out after {timeout} s waiting for {what}; states "
                                     f"{[(s.state, s.failure) for s in self.states][-10:]}")
            self.step()

    def close(self) -> None:
        self.node.destroy_node()
        self.executor.shutdown(timeout_sec=1.0)
        self.context.try_shutdown()


def test_one_learner_interaction_over_dds_then_acknowledged_then_resumed_after_a_kill(tmp_path):
    state_file = tmp_path / "jimmy-behaviour.json"
    args = ("-r", "__ns:=/jimmy", "-p", "robot:=jimmy", "-p", "role:=learner", "-p", "strategy:=goal-directed",
            "-p", "budget:=1", "-p", "seed:=3", "-p", f"state_file:={state_file}", "-p", "outcome_window:=2.0",
            "-p", "ack_resend:=0.5", "-p", "max_linear:=0.3", "-p", "max_angular:=2.0")
    robot = ScriptedRobot()
    try:
        with start_node("behaviour", *args, name="behaviour") as node:
            robot.run_until(lambda: any(s.state == "done" for s in robot.states), 60, "the interaction")
            names = [s.state for s in robot.states]
            assert names[names.index("observe"):] == ["observe", "approach", "act", "observe_outcome", "return",
                                                      "update", "done"], names
            assert all(s.failure == "" for s in robot.states)
            [action] = robot.actions
            # From hw/jimmy.yaml: the home pose's neck to look over the playground, then down.
            assert [(m.primitive, round(m.angle, 3)) for m in robot.necks] == [("neck", 0.3), ("neck", 0.7)]
            robot.run_until(lambda: robot.records, 5, "the interaction record")
            record = robot.records[0]
            assert (record.robot, record.sequence, record.action_type) == ("jimmy", 1, action.primitive)
            assert record.sound == (action.primitive == "poke")
            assert record.strategy == "goal-directed"
            params = {kv.key: kv.value for kv in record.parameters}
            assert action.parameter in params.values() and params["distance"] in ("close", "middle", "far")
            assert {kv.key for kv in record.context} == {"colour", "size"}
            robot.run_until(lambda: robot.saliencies, 5, "saliencies")
            sal = robot.saliencies[-1]
            assert sal.update_source == "self" and sal.interaction == 1
            assert {s.attribute for s in sal.objects} == {"colour", "size"}
            assert all(0.0 <= s.saliency <= 1.0 for s in sal.objects + sal.actions)
            assert math.hypot(robot.x, robot.y) < 0.05  # back home
            # Unacknowledged: resent. Acknowledged: the resends stop.
            robot.run_until(lambda: len(robot.records) >= 3, 5, "resends of the unacknowledged record")
            robot.ack.publish(get_message("playmates_msgs/msg/InteractionAck")(robot="jimmy", sequence=1))
            robot.run_until(lambda: json.loads(state_file.read_text())["unacked"] == [], 5, "the ack to be saved")
            count = len(robot.records)
            end = time.monotonic() + 1.5
            robot.run_until(lambda: time.monotonic() > end, 3, "quiet")
            assert len(robot.records) == count
            node.proc.kill()  # no clean shutdown
            node.proc.wait(5)
        saved = json.loads(state_file.read_text())
        assert saved["completed"] == 1 and saved["sequence"] == 1
        robot.states.clear()
        with start_node("behaviour", *args, name="behaviour-again") as again:
            robot.run_until(lambda: any(s.state == "done" for s in robot.states), 20, "the resumed session")
            assert robot.states[-1].interaction == 1
            assert len(robot.actions) == 1  # the finished interaction was not done again
            assert again.count_lines("resumed session: 1 interactions done") == 1
    finally:
        robot.close()


def test_bad_parameters_stop_the_node_with_a_message_naming_the_fix(tmp_path):
    cases = [
        (("-p", "role:=partner", "-p", "partner:=jimmy"), "needs 'environment'"),
        (("-p", "strategy:=curiosity"), "strategy 'curiosity' is not one of"),
        (("-p", "strategy:=emulation"), "set parameter 'partner'"),
    ]
    for extra, message in cases:
        with start_node("behaviour", "-r", "__ns:=/jenny", "-p", f"state_file:={tmp_path / 's.json'}", *extra,
                        name="behaviour-bad") as node:
            assert node.wait_exit(15) != 0
            assert message in node.output, node.output


def test_learner_and_partner_nodes_take_turns_over_dds_through_the_relays(tmp_path):
    """Two behaviour nodes and two relays: Jimmy acts, Jenny demonstrates, Jimmy observes it."""
    jimmy, jenny = ScriptedRobot("jimmy"), ScriptedRobot("jenny")
    common = ("-p", "budget:=1", "-p", "outcome_window:=1.0", "-p", "outcome_grace:=0.2", "-p", "max_linear:=0.4",
              "-p", "max_angular:=2.5", "-p", "turn_resend:=0.5")
    turns: list = []
    jimmy.node.create_subscription(get_message("playmates_msgs/msg/Turn"), "/turn", turns.append,
                                   QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                                              durability=DurabilityPolicy.TRANSIENT_LOCAL))
    try:
        with start_node("behaviour", "-r", "__ns:=/jimmy", "-p", "role:=learner", "-p", "strategy:=blind-mimicking",
                        "-p", "partner:=jenny", "-p", f"state_file:={tmp_path / 'jimmy.json'}", *common,
                        name="behaviour-jimmy"), \
             start_node("behaviour", "-r", "__ns:=/jenny", "-p", "role:=partner", "-p", "partner:=jimmy",
                        "-p", "partner_behaviour:=goal-only", "-p", "environment:=act50-obj50",
                        "-p", f"state_file:={tmp_path / 'jenny.json'}", *common, name="behaviour-jenny"), \
             start_node("partner_relay", "-r", "__ns:=/jimmy", "-p", "partner:=jenny", name="relay-jimmy"):
            def both_done():
                return (any(s.state == "done" for s in jimmy.states)
                        and any(s.state == "done" for s in jenny.states))

            deadline = time.monotonic() + 90
            while not both_done():
                assert time.monotonic() < deadline, (
                    f"jimmy {[(s.state, s.failure) for s in jimmy.states][-6:]}, "
                    f"jenny {[(s.state, s.failure) for s in jenny.states][-6:]}")
                jimmy.step(0.005)
                jenny.step(0.005)
            assert len(jimmy.actions) == 1 and len(jenny.actions) == 1
            # Jenny set off only after Jimmy's outcome was decided (the turn passes on with it).
            jimmy_decided = next(s for s in jimmy.states if s.state == "return" and s.previous_state == "observe_outcome")
            jenny_sets_off = next(s for s in jenny.states if s.state == "observe" and s.previous_state == "wait_turn")
            assert seconds(jenny_sets_off.header.stamp) >= seconds(jimmy_decided.header.stamp)
            [demo] = jenny.records[:1]
            assert demo.demonstration == "goal" and demo.sound is (demo.action_type == "poke")
            observed = [s for s in jimmy.saliencies if s.update_source == "partner"]
            assert observed, "Jimmy published no saliencies updated from Jenny's demonstration"
            sent = sorted({(t.turn, t.robot, t.next_robot) for t in turns})
            assert sent == [(1, "jimmy", "jenny"), (2, "jenny", "jimmy"), (3, "jimmy", "")]
    finally:
        jimmy.close()
        jenny.close()


def seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


@pytest.mark.graph
def test_one_learner_interaction_on_simulated_hardware_matches_what_the_world_measured(tmp_path):
    """The whole robot: sim bridge (camera, microphone, servos on a pty), dynamixel node, blob and
    sound detectors, behaviour node on sim time. The record must say what the world measured.

    """
    from support.processes import TopicListener, start_playmates

    with start_playmates("sim", "--robots", "jimmy", "--rtf", "1", "--link-dir", str(tmp_path),
                         "--setting", "act50-obj50") as sim:
        sim.wait_for_line("jimmy: servo port", timeout=30)
        with start_node("dynamixel", "-r", "__ns:=/jimmy", "-p", "robot:=jimmy",
                        "-p", f"port:={tmp_path / 'jimmy' / 'ttyDXL'}", name="dynamixel") as dxl, \
             start_node("blob_detector", "-r", "__ns:=/jimmy", name="blob_detector"), \
             start_node("sound_detector", "-r", "__ns:=/jimmy", name="sound_detector"), \
             TopicListener("/jimmy/behaviour/state", "playmates_msgs/msg/BehaviourState", LATCHED) as states, \
             TopicListener("/jimmy/interactions", "playmates_msgs/msg/Interaction", LATCHED) as records, \
             TopicListener("/sim/ground_truth/outcomes", "playmates_msgs/msg/GroundTruthOutcome", LATCHED) as truth:
            dxl.wait_for_line("servos answering", timeout=30)
            # seed 4: the random learner's first choice is small-green, poke speed=fast distance=middle,
            # which sounds in act50-obj50 (small objects are sound-makers, every poke sounds).
            with start_node("behaviour", "-r", "__ns:=/jimmy", "-p", "robot:=jimmy", "-p", "use_sim_time:=true",
                            "-p", "strategy:=random", "-p", "budget:=1", "-p", "seed:=4",
                            "-p", f"state_file:={tmp_path / 'jimmy.json'}", name="behaviour") as behaviour:
                deadline = time.monotonic() + 120
                while not any(s.state in ("done", "failed") for s in states.messages):
                    assert time.monotonic() < deadline, behaviour.output[-3000:]
                    for listener in (states, records, truth):
                        listener.spin_for(0.02)
                story = "\n".join([f"{s.state} {s.failure} {s.detail}" for s in states.messages]
                                  + dxl.lines[-10:] + sim.lines[-10:])
                assert states.messages[-1].state == "done", story
                truth.spin_for(0.5)
                records.spin_for(0.2)
    record = records.messages[0]
    measured = [t for t in truth.messages if t.robot == "jimmy"]
    assert len(measured) == 1, f"the world measured {len(measured)} actions of jimmy:\n{story}"
    [measured] = measured
    params = {kv.key: kv.value for kv in record.parameters}
    assert (record.object_id, record.action_type) == (measured.object_id, measured.action_type) == ("small-green", "poke")
    assert params == {kv.key: kv.value for kv in measured.parameters} == {"speed": "fast", "distance": "middle"}
    assert abs(measured.measured_distance - 0.17) < 0.035  # inside the world's middle bin
    assert record.sound is True and measured.sound is True  # heard by the detector, as the world made it
    assert {kv.key: kv.value for kv in record.context} == {"colour": "green", "size": "small"}
