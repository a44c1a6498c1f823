"""A scripted bench for the behaviour machine: events in, outputs out, time stepped by hand.

The machine takes time as an input, so these tests step a clock and feed it the events a robot
would get: odometry integrated from the velocities it commands, blob frames computed from the
playground geometry (what the blob detector reports: bearing, distance from the base front),
arm statuses and sound events by script. Failures are injected by changing the script.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from playmates.behaviour.adapters import LearnerRole, PartnerRole
from playmates.behaviour.fsm import Behaviour, Settings, Timeouts
from playmates.behaviour.navigation import Standoff, to_odom
from playmates.behaviour.persistence import SessionStore
from playmates.behaviour.places import load_playground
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
    TurnOut,
    Velocity,
)
from playmates.domain import physical_domain, physical_environment
from playmates.partner import PartnerBehaviour
from playmates.switching import make_strategy

PLAYGROUND = load_playground()
IDS = [p.id for p in PLAYGROUND.places]
BASE_FRONT = 0.09


def learner_role(strategy: str = "goal-directed", seed: int = 7) -> LearnerRole:
    """A learner by a Table 6 strategy or a switcher (playmates.switching)."""
    domain = physical_domain()
    return LearnerRole(make_strategy(strategy, domain), domain, IDS, seed)


def partner_role(behaviour: str = "goal-only", setting: str = "act50-obj50", seed: int = 11) -> PartnerRole:
    return PartnerRole(PartnerBehaviour(behaviour), physical_environment(setting), IDS, seed)


def settings(robot: str = "jimmy", **kw) -> Settings:
    kw.setdefault("budget", 2)
    kw.setdefault("timeouts", Timeouts(partner=30.0))
    kw.setdefault("standoff", Standoff(base_front=BASE_FRONT))
    return Settings(robot=robot, **kw)


@dataclass
class Rig:
    """One robot's behaviour machine in a scripted world."""

    fsm: Behaviour
    now: float = 0.0
    pose: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    velocity: Velocity = field(default_factory=lambda: Velocity(0.0, 0.0))
    arm: str = "done"  # done | failed | silent | started-only
    arm_delay: float = 1.0
    camera: str = "ok"  # ok | off | empty | swap (every blob reported with the wrong colour)
    distance_bias: float = 0.0  # the blob detector's distance error, m
    fixed_distance: float | None = None  # a detector stuck on one distance estimate
    sounds: Callable[[ArmCommand], list[float]] = lambda cmd: []  # onsets after the action starts
    odometry: bool = True
    neck: float = 0.3  # joint angle, hw/<robot>.yaml convention (REP 103): + looks down
    camera_model: bool = False  # True: only objects inside the vertical field of view are seen
    frame_lag: float = 0.0  # s from taking an image to its blobs arriving (a loaded pipeline)
    _history: list = field(default_factory=list)  # (time, pose, neck) for lagged frames
    outputs: list = field(default_factory=list)
    times: list = field(default_factory=list)  # the time of each output
    partner_feed: Callable[[object], None] | None = None  # where TurnOut/InteractionOut go
    _arm_queue: list = field(default_factory=list)
    _sound_queue: list = field(default_factory=list)
    _next_frame: float = 0.0

    # ---- helpers ----
    def feed(self, outs: list) -> None:
        for out in outs:
            self.outputs.append(out)
            self.times.append(self.now)
            if isinstance(out, Velocity):
                self.velocity = out
            elif isinstance(out, ArmCommand):
                self._arm(out)
            elif self.partner_feed is not None and isinstance(out, (TurnOut, InteractionOut)):
                self.partner_feed(out)

    def _arm(self, cmd: ArmCommand) -> None:
        if self.arm == "silent":
            return
        if cmd.primitive == "neck":
            self._arm_queue.append((self.now + 0.3, ArmStatus(cmd.id, "done")))
            self.neck = cmd.angle  # (frames during the move are the machine's problem: it ignores them)
            return
        self._arm_queue.append((self.now + 0.1, ArmStatus(cmd.id, "started")))
        if self.arm == "done":
            self._arm_queue.append((self.now + self.arm_delay, ArmStatus(cmd.id, "done")))
        elif self.arm == "failed":
            self._arm_queue.append((self.now + self.arm_delay, ArmStatus(cmd.id, "failed", "servo 2 overload")))
        for onset in self.sounds(cmd):
            # The detector reports an onset a little after it happened.
            self._sound_queue.append((self.now + onset + 0.3, SoundEvent(self.now + onset, 0.2, -20.0)))

    def frame(self) -> BlobFrame:
        """The blobs of the image taken ``frame_lag`` ago, stamped with when it was taken."""
        taken = self.now - self.frame_lag
        pose, neck = self.pose, self.neck
        for t, p, n in reversed(self._history):
            if t <= taken:
                pose, neck = p, n
                break
        if self.camera == "empty":
            return BlobFrame(taken, ())
        home = self.fsm.home
        blobs = []
        for place in PLAYGROUND.places:
            ox, oy = to_odom(home, place.x, place.y)
            dx, dy = ox - pose.x, oy - pose.y
            c, s = math.cos(-pose.yaw), math.sin(-pose.yaw)
            rx, ry = c * dx - s * dy, s * dx + c * dy
            bearing = math.atan2(ry, rx)
            if rx <= 0 or abs(bearing) > 0.7:
                continue
            if self.camera_model:
                # hw/camera.yaml: camera ~0.33 m up, 0.055 m ahead of the base centre, +-23.4 deg
                # vertically around the tilt (+ looks down); the sphere centre is 0.03-0.06 m up.
                depression = math.atan2(0.33 - 0.03, rx - 0.055)
                if abs(depression - neck) > math.radians(23.4):
                    continue
            colour = place.features["colour"]
            if self.camera == "swap":
                colour = "pink" if colour == "green" else "green"
            distance = rx - BASE_FRONT + self.distance_bias
            # The detector ranges with the neck angle it has now; an image taken at another
            # angle is then mis-ranged (about 6 cm for 0.4 rad, as seen on the simulated robot).
            distance += (self.neck - neck) * 0.15
            if self.fixed_distance is not None:
                distance = self.fixed_distance
            blobs.append(Blob(colour, place.features["size"], bearing, distance))
        return BlobFrame(taken, tuple(blobs))

    def start(self) -> None:
        self.feed(self.fsm.start(self.now))

    def step(self, dt: float = 0.05) -> None:
        self.now = round(self.now + dt, 6)
        v, w = self.velocity.linear, self.velocity.angular
        yaw = self.pose.yaw + w * dt
        self.pose = Pose2D(self.pose.x + v * dt * math.cos(yaw), self.pose.y + v * dt * math.sin(yaw), yaw)
        self._history.append((self.now, self.pose, self.neck))
        del self._history[:-200]
        if self.odometry:
            self.feed(self.fsm.on_odom(self.pose, self.now))
        if self.camera != "off" and self.now >= self._next_frame:
            self._next_frame = self.now + 0.1
            self.feed(self.fsm.on_blobs(self.frame(), self.now))
        for queue, handler in ((self._arm_queue, self.fsm.on_arm_status), (self._sound_queue, self.fsm.on_sound)):
            due = [item for item in queue if item[0] <= self.now]
            for item in due:
                queue.remove(item)
                self.feed(handler(item[1], self.now))
        self.feed(self.fsm.tick(self.now))

    def run_until(self, predicate: Callable[[], bool], limit: float = 120.0, dt: float = 0.05) -> None:
        end = self.now + limit
        while not predicate():
            if self.now > end:
                raise AssertionError(f"not reached within {limit} s; states: {self.states()[-12:]}")
            self.step(dt)

    # ---- reading the outputs ----
    def reports(self) -> list[StateReport]:
        return [o for o in self.outputs if isinstance(o, StateReport)]

    def active_intervals(self, until: str = "update") -> list[tuple[float, float]]:
        """(start, end) of each stretch from 'observe' to the next ``until``.

        ``until="update"``: moving and acting, the way home included; ``until="return"``: from
        looking to the decided outcome, the part in which a sound belongs to this robot.
        """
        spans, start = [], None
        for t, out in zip(self.times, self.outputs):
            if isinstance(out, StateReport):
                if out.state == "observe" and start is None:
                    start = t
                elif start is not None and out.state == until and (
                        until != "update" or out.previous_state == "return"):
                    spans.append((start, t))
                    start = None
        return spans

    def states(self) -> list[str]:
        return [r.state for r in self.reports()]

    def failures(self) -> list[str]:
        return [r.failure for r in self.reports() if r.failure]

    def records(self) -> list[dict]:
        """Every distinct record published (resends collapsed), by sequence."""
        seen: dict[int, dict] = {}
        for o in self.outputs:
            if isinstance(o, InteractionOut):
                seen.setdefault(o.record["sequence"], o.record)
        return [seen[k] for k in sorted(seen)]

    def saliency_reports(self) -> list[SaliencyReport]:
        return [o for o in self.outputs if isinstance(o, SaliencyReport)]

    def arm_commands(self) -> list[ArmCommand]:
        return [o for o in self.outputs if isinstance(o, ArmCommand)]


def make_rig(role, robot: str = "jimmy", state_file: Path | None = None, **kw) -> Rig:
    store = SessionStore(state_file) if state_file is not None else None
    return Rig(Behaviour(settings(robot, **kw), role, PLAYGROUND, store))


def world_sounds(setting: str) -> Callable[[Rig], Callable[[ArmCommand], list[float]]]:
    """A scripted world: the action sounds (onset 0.8 s after it starts) when the setting says so.

    The robot's position tells which object it acts on and at which distance, as the simulated
    world would judge it; here the choice the machine made stands in for that judgement.
    """
    env = physical_environment(setting)

    def bind(rig: Rig) -> Callable[[ArmCommand], list[float]]:
        def sounds(cmd: ArmCommand) -> list[float]:
            attempt = rig.fsm.attempt
            if attempt is None:
                return []
            return [0.8] if env.sounds(attempt.choice.object_id, attempt.choice.action_string()) else []
        return sounds
    return bind


@dataclass
class Pair:
    """A learner and a partner sharing one clock; their messages pass through ``channel``.

    ``channel(kind, message)`` returns how many copies arrive (0: lost, 2: duplicated).
    """

    learner: Rig
    partner: Rig
    channel: Callable[[str, object], int] = lambda kind, msg: 1
    log: list = field(default_factory=list)
    dead: Rig | None = None  # a killed robot: messages to it are lost

    def __post_init__(self) -> None:
        self.learner.partner_feed = lambda out: self._route(out, self.partner)
        self.partner.partner_feed = lambda out: self._route(out, self.learner)

    def _route(self, out: object, to: Rig) -> None:
        kind = "turn" if isinstance(out, TurnOut) else "record"
        copies = 0 if to is self.dead else self.channel(kind, out)
        self.log.append((kind, out, copies))
        for _ in range(copies):
            if isinstance(out, TurnOut):
                to.feed(to.fsm.on_turn(out.turn, to.now))
            else:
                to.feed(to.fsm.on_partner_interaction(out.record, to.now))

    def start(self) -> None:
        self.learner.start()
        self.partner.start()

    def step(self, dt: float = 0.05) -> None:
        self.learner.step(dt)
        self.partner.step(dt)

    def run_until(self, predicate: Callable[[], bool], limit: float = 300.0) -> None:
        end = self.learner.now + limit
        while not predicate():
            if self.learner.now > end:
                raise AssertionError(f"not reached within {limit} s; learner {self.learner.states()[-8:]}, "
                                     f"partner {self.partner.states()[-8:]}")
            self.step()

    def finished(self) -> bool:
        return self.learner.fsm.state in ("done", "failed") and self.partner.fsm.state in ("done", "failed")
