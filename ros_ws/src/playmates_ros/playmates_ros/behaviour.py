"""behaviour: the exploration state machine of Sect. 3 on one robot, as a ROS 2 node.

Parameters become a playmates.behaviour.fsm.Behaviour (with the learner's strategy or the
partner's demonstration policy from the learning core); each subscription hands its message to
the machine, a timer ticks it, and whatever it returns is published. All the logic is in
playmates.behaviour (docs/behaviour.md); this file only converts messages.

    python -m playmates_ros.behaviour --ros-args -r __ns:=/jimmy -p robot:=jimmy \
        -p role:=learner -p strategy:=stimulus-enhancement -p partner:=jenny -p budget:=8 \
        -p state_file:=/var/lib/playmates/jimmy-behaviour.json
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import yaml
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from playmates_msgs.msg import (
    ArmAction,
    BehaviourState,
    BlobArray,
    Interaction,
    InteractionAck,
)
from playmates_msgs.msg import ArmStatus as ArmStatusMsg
from playmates_msgs.msg import Saliencies as SalienciesMsg
from playmates_msgs.msg import Saliency as SaliencyMsg
from playmates_msgs.msg import SoundEvent as SoundEventMsg
from playmates_msgs.msg import Turn as TurnMsg
from rclpy.node import Node

from playmates.behaviour import BehaviourError
from playmates.behaviour.adapters import LearnerRole, PartnerRole
from playmates.behaviour.fsm import NOMINAL_DISTANCES, Behaviour, Settings, Timeouts
from playmates.behaviour.localisation import Geometry, Localisation
from playmates.behaviour.navigation import Limits, Standoff
from playmates.behaviour.persistence import SessionStore
from playmates.behaviour.places import ROOT, load_playground
from playmates.behaviour.signals import (
    ArmCommand,
    ArmStatus,
    Blob,
    BlobFrame,
    InteractionOut,
    Pose2D,
    SaliencyReport,
    SoundEvent,
    StateReport,
    Turn,
    TurnOut,
    Velocity,
)
from playmates.domain import (
    PHYSICAL_SETTINGS,
    DomainError,
    environment_from_rules,
    physical_domain,
    physical_environment,
    study_domain,
)
from playmates.partner import PARTNERS, PartnerBehaviour
from playmates.perception import PerceptionError
from playmates.perception.camera import load_camera
from playmates.strategies import STRATEGIES
from playmates.switching import SWITCHERS, make_strategy
from playmates_ros.logs import core_logs_to
from playmates_ros.qos import EVENTS, MODEL, RECORDS, SENSOR, STATE
from playmates_ros.records import msg_from_record, record_from_msg
from playmates_ros.spin import run

ARM_STATES = {ArmStatusMsg.STARTED: "started", ArmStatusMsg.DONE: "done", ArmStatusMsg.FAILED: "failed"}


def seconds(stamp: Any) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def yaw_of(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def read_hardware(path: Path) -> tuple[dict[str, float], float | None, float | None]:
    """Nominal distances, base_front and the home neck angle from hw/<robot>.yaml."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise BehaviourError(f"cannot read the hardware file {path}: {exc}") from exc
    distances = dict(NOMINAL_DISTANCES)
    raw = (data.get("actions") or {}).get("distance")
    if raw is not None:
        if not isinstance(raw, dict) or not all(isinstance(v, (int, float)) for v in raw.values()):
            raise BehaviourError(f"{path}: actions.distance must map close/middle/far to metres")
        distances = {str(k): float(v) for k, v in raw.items()}
    base_front = (data.get("geometry") or {}).get("base_front")
    neck = ((data.get("poses") or {}).get("home") or {}).get("neck_tilt")
    return distances, None if base_front is None else float(base_front), None if neck is None else float(neck)


def _angle(value: float) -> float | None:
    """A neck angle parameter; NaN leaves the neck where it is."""
    value = float(value)
    return None if math.isnan(value) else value


class BehaviourNode(Node):
    """One robot's exploration: observe, approach, act, observe outcome, return, update."""

    def __init__(self) -> None:
        super().__init__("behaviour")
        p = self.declare_parameter
        robot = p("robot", self.get_namespace().strip("/")).value
        role_name = p("role", "learner").value
        strategy = p("strategy", "random").value
        partner_behaviour = p("partner_behaviour", "goal-only").value
        environment = p("environment", "").value
        partner = p("partner", "").value
        first = p("first", "").value
        budget = p("budget", 8).value
        layout = p("layout", "playground").value
        hardware = p("hardware", "").value
        domain_name = p("domain", "physical").value
        seed = p("seed", 0).value
        state_file = p("state_file", "").value
        fresh = p("fresh", False).value
        tick_rate = p("tick_rate", 20.0).value
        localise = p("localise", True).value
        camera_file = p("camera_file", "").value
        timeouts = Timeouts(
            observe=p("observe_timeout", 5.0).value, approach=p("approach_timeout", 60.0).value,
            act=p("act_timeout", 20.0).value, return_home=p("return_timeout", 60.0).value,
            partner=p("partner_timeout", 300.0).value, observation=p("observation_timeout", 15.0).value,
        )
        core_logs_to(self, "playmates.behaviour")  # before the session file is read: it says what it resumed
        try:
            self.robot = robot
            if not robot:
                raise BehaviourError("set parameter 'robot' (or run the node in the robot's namespace)")
            playground = load_playground(layout)
            hw_path = Path(hardware) if hardware else ROOT / "hw" / f"{robot}.yaml"
            distances, base_front, home_neck = dict(NOMINAL_DISTANCES), None, None
            if hw_path.exists():
                distances, base_front, home_neck = read_hardware(hw_path)
            elif hardware:
                raise BehaviourError(f"hardware file {hw_path} does not exist; fix parameter 'hardware'")
            else:
                self.get_logger().warning(f"no {hw_path}: using the nominal distances of docs/architecture.md")
            domain = {"physical": physical_domain, "study": study_domain}.get(domain_name)
            if domain is None:
                raise BehaviourError(f"domain must be 'physical' or 'study', not {domain_name!r}")
            ids = [place.id for place in playground.places]
            role = self._role(role_name, strategy, partner_behaviour, environment, domain(), ids, seed)
            localisation = None
            if localise:
                # Blob distances and bearings are measured as the blob detector's camera model says.
                camera = load_camera(camera_file or None)
                tilt = home_neck if home_neck is not None else camera.neck_default
                localisation = Localisation(geometry=Geometry.from_camera(camera, tilt))
            settings = Settings(
                robot=robot, budget=budget, partner=partner, first=first, distances=distances,
                outcome_window=p("outcome_window", 4.0).value, outcome_grace=p("outcome_grace", 0.5).value,
                max_retries=p("max_retries", 2).value, max_skips=p("max_skips", 3).value,
                skip_pause=p("skip_pause", 1.0).value,
                observe_neck=_angle(p("observe_neck", home_neck if home_neck is not None else math.nan).value),
                approach_neck=_angle(p("approach_neck", 0.7).value),
                turn_resend=p("turn_resend", 1.0).value, ack_resend=p("ack_resend", 2.0).value,
                hand_over=p("hand_over", "outcome").value,
                timeouts=timeouts,
                limits=Limits(max_linear=p("max_linear", 0.15).value, max_angular=p("max_angular", 1.0).value),
                standoff=Standoff(base_front=base_front) if base_front is not None else Standoff(),
                localisation=localisation,
            )
            if not state_file:
                state_dir = os.environ.get("PLAYMATES_STATE_DIR") or Path.home() / ".local/state/playmates"
                state_file = str(Path(state_dir) / f"{robot}-behaviour.json")
            store = SessionStore(state_file)
            if fresh:
                store.clear()
            self.fsm = Behaviour(settings, role, playground, store)
            # Read now, not in the first tick: a damaged or foreign session file stops the node
            # before it spins (one line, status 2: not respawned into a fresh session behind the
            # user's back).
            self.fsm.load()
        except (BehaviourError, DomainError, PerceptionError) as exc:
            raise SystemExit(f"behaviour: {exc}") from None
        self.role = role

        self.cmd_vel = self.create_publisher(Twist, "cmd_vel", EVENTS)
        self.arm = self.create_publisher(ArmAction, "arm/action", EVENTS)
        self.state_pub = self.create_publisher(BehaviourState, "behaviour/state", STATE)
        self.saliency_pub = self.create_publisher(SalienciesMsg, "saliencies", MODEL)
        self.interactions = self.create_publisher(Interaction, "interactions", RECORDS)
        self.turn_pub = self.create_publisher(TurnMsg, "/turn", STATE)

        self.create_subscription(BlobArray, "blobs", self.on_blobs, SENSOR)
        self.create_subscription(Odometry, "odom", self.on_odom, SENSOR)
        self.create_subscription(ArmStatusMsg, "arm/status", self.on_arm_status, EVENTS)
        self.create_subscription(SoundEventMsg, "sound_events", self.on_sound, EVENTS)
        self.create_subscription(Interaction, "partner/observation", self.on_partner, RECORDS)
        self.create_subscription(InteractionAck, "interactions/ack", self.on_ack, RECORDS)
        self.create_subscription(TurnMsg, "/turn", self.on_turn, STATE)

        self.started = False
        # The first interaction waits for the robot's senses: a blob frame (the camera and the
        # detector are up) and odometry (the servos answer). Started without them, the first
        # look would fail as object_not_seen while the detector is still loading.
        self._waiting_for = {"blobs": True, "odom": True}
        self._waiting_since: float | None = None
        self._early: list[tuple[str, Any]] = []  # events before the session is loaded
        self.create_timer(1.0 / tick_rate, self.on_tick)
        self.get_logger().info(
            f"{robot}: {role.kind} ({role.label}), budget {budget}, partner {partner or 'none'}, "
            f"session file {state_file}")

    # ---- set-up --------------------------------------------------------------------------
    @staticmethod
    def _role(kind: str, strategy: str, partner_behaviour: str, environment: str, domain: Any,
              ids: list[str], seed: int) -> LearnerRole | PartnerRole:
        if kind == "learner":
            if strategy not in STRATEGIES and strategy not in SWITCHERS:
                raise BehaviourError(f"strategy {strategy!r} is not one of {', '.join((*STRATEGIES, *SWITCHERS))}")
            return LearnerRole(make_strategy(strategy, domain), domain, ids, seed)
        if kind == "partner":
            if partner_behaviour not in PARTNERS:
                raise BehaviourError(
                    f"partner_behaviour {partner_behaviour!r} is not one of {', '.join(PARTNERS)}")
            if not environment:
                raise BehaviourError(
                    "the partner's demonstration policy needs 'environment': a setting name "
                    f"({', '.join(PHYSICAL_SETTINGS)}) or a setting file; it is the scripted teacher's "
                    "knowledge of what sounds (the learner never gets it)")
            if environment in PHYSICAL_SETTINGS:
                env = physical_environment(environment, domain=domain)
            else:
                path = Path(environment)
                if not path.exists():
                    path = ROOT / "sim_bridge" / "worlds" / f"{environment}.yaml"
                try:
                    rules = yaml.safe_load(path.read_text(encoding="utf-8"))
                except (OSError, yaml.YAMLError) as exc:
                    raise BehaviourError(f"cannot read the environment {environment!r} ({path}): {exc}") from exc
                env = environment_from_rules(path.stem, domain, rules)
            return PartnerRole(PartnerBehaviour(partner_behaviour), env, ids, seed)
        raise BehaviourError(f"role must be 'learner' or 'partner', not {kind!r}")

    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ---- inputs --------------------------------------------------------------------------
    def on_odom(self, msg: Any) -> None:
        self._waiting_for["odom"] = False
        pose = msg.pose.pose
        self.publish(self.fsm.on_odom(Pose2D(pose.position.x, pose.position.y, yaw_of(pose.orientation)), self.now()))

    def on_blobs(self, msg: Any) -> None:
        frame = BlobFrame(seconds(msg.header.stamp), tuple(
            Blob(b.colour, b.size_class, float(b.bearing), float(b.distance)) for b in msg.blobs))
        self._waiting_for["blobs"] = False
        self.feed("on_blobs", frame)

    def on_arm_status(self, msg: Any) -> None:
        state = ARM_STATES.get(msg.state)
        if state is None:
            self.get_logger().warning(f"ArmStatus {msg.id} has unknown state {msg.state}; ignored")
            return
        self.feed("on_arm_status", ArmStatus(int(msg.id), state, msg.reason))

    def on_sound(self, msg: Any) -> None:
        self.feed("on_sound", SoundEvent(seconds(msg.header.stamp), float(msg.duration), float(msg.level)))

    def on_partner(self, msg: Any) -> None:
        self.feed("on_partner_interaction", record_from_msg(msg))

    def on_turn(self, msg: Any) -> None:
        self.feed("on_turn", Turn(msg.robot, msg.next_robot, int(msg.turn), int(msg.last_sequence)))

    def on_ack(self, msg: Any) -> None:
        if not self.started:
            self._early.append(("ack", msg))
            return
        self.publish(self.fsm.on_ack(msg.robot, int(msg.sequence), self.now(), bool(msg.rejected), msg.reason))

    def feed(self, method: str, event: Any) -> None:
        if not self.started:
            self._early.append((method, event))
            return
        try:
            self.publish(getattr(self.fsm, method)(event, self.now()))
        except BehaviourError as exc:
            self.get_logger().error(f"{method}: {exc}")

    def on_tick(self) -> None:
        now = self.now()
        if not self.started:
            if now <= 0.0:
                return  # sim time not running yet
            missing = [name for name, waiting in self._waiting_for.items() if waiting]
            if missing:
                if self._waiting_since is None or now - self._waiting_since >= 10.0:
                    self._waiting_since = now
                    self.get_logger().info(
                        f"waiting for {' and '.join(self.resolve_topic_name(n) for n in missing)} before the "
                        "first interaction (are the blob detector and the dynamixel node running?)")
                return
            self.started = True
            self.publish(self.fsm.start(now))
            early, self._early = self._early, []
            for method, event in early:
                if method == "ack":
                    self.publish(self.fsm.on_ack(event.robot, int(event.sequence), now, bool(event.rejected),
                                                 event.reason))
                elif method != "on_blobs":  # a frame from before the start is not fresh
                    self.feed(method, event)
        self.publish(self.fsm.tick(now))

    # ---- outputs -------------------------------------------------------------------------
    def publish(self, outputs: list[Any]) -> None:
        for out in outputs:
            if isinstance(out, Velocity):
                twist = Twist()
                twist.linear.x, twist.angular.z = float(out.linear), float(out.angular)
                self.cmd_vel.publish(twist)
            elif isinstance(out, ArmCommand):
                msg = ArmAction(id=out.id, primitive=out.primitive, parameter=out.parameter, angle=float(out.angle))
                msg.header.stamp = self.get_clock().now().to_msg()
                self.arm.publish(msg)
            elif isinstance(out, StateReport):
                msg = BehaviourState(
                    robot=self.robot, role=self.role.kind, state=out.state, previous_state=out.previous_state,
                    interaction=out.interaction, budget=out.budget, target_object=out.target_object,
                    target_action=out.target_action, failure=out.failure, detail=out.detail)
                msg.header.stamp = self.get_clock().now().to_msg()
                self.state_pub.publish(msg)
            elif isinstance(out, SaliencyReport):
                msg = SalienciesMsg(
                    robot=self.robot, strategy=getattr(self.role, "current", self.role.label), interaction=out.interaction,
                    update_source=out.update_source,
                    objects=[SaliencyMsg(attribute=a, value=v, saliency=s) for a, v, s in out.objects],
                    actions=[SaliencyMsg(attribute=a, value=v, saliency=s) for a, v, s in out.actions])
                msg.header.stamp = self.get_clock().now().to_msg()
                self.saliency_pub.publish(msg)
            elif isinstance(out, InteractionOut):
                self.interactions.publish(msg_from_record(out.record))
            elif isinstance(out, TurnOut):
                t = out.turn
                msg = TurnMsg(robot=t.robot, next_robot=t.next_robot, turn=t.turn, last_sequence=t.last_sequence)
                msg.header.stamp = self.get_clock().now().to_msg()
                self.turn_pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    return run(BehaviourNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
