"""The exploration state machine of Sect. 3, event-driven, with time as an input.

observe -> approach -> act -> observe_outcome -> return -> update, and in social exploration
an observing state (``observe_partner``) after each own interaction in which the learner waits
for the partner's demonstration and updates from it; the partner waits for its turn
(``wait_turn``) and demonstrates by its policy with the same act/observe machinery.

The machine owns no thread and no clock: the node calls ``on_*`` with each message and ``tick``
periodically, always passing the current time, and publishes the outputs each call returns, in
order. Every state has a timeout and named failures; a failure is reported on the state topic,
then retried (same choice) up to ``max_retries`` times, then the interaction is skipped without
being counted; more than ``max_skips`` skips in a row abort the session (state ``failed``).
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from playmates.behaviour import BehaviourError
from playmates.behaviour.localisation import Fix, Localisation, Rejection, compose, corrected_origin, estimate, inverse
from playmates.behaviour.navigation import (
    Adjustment,
    GoToPose,
    Limits,
    Standoff,
    map_distance,
    target_blob,
    to_odom,
    wrap,
)
from playmates.behaviour.persistence import SessionStore
from playmates.behaviour.places import Playground
from playmates.behaviour.roles import Choice, Role, Saliencies
from playmates.behaviour.signals import (
    ArmCommand,
    ArmStatus,
    BlobFrame,
    InteractionOut,
    Output,
    Pose2D,
    SaliencyReport,
    SoundEvent,
    StateReport,
    Turn,
    TurnOut,
    Velocity,
)
from playmates.behaviour.turns import TurnTaker
from playmates.records import RecordError, check_record

log = logging.getLogger(__name__)

# States (the values of BehaviourState.state).
OBSERVE = "observe"
APPROACH = "approach"
ACT = "act"
OBSERVE_OUTCOME = "observe_outcome"
RETURN = "return"
UPDATE = "update"
OBSERVE_PARTNER = "observe_partner"
WAIT_TURN = "wait_turn"
DONE = "done"
FAILED = "failed"
HAND_OVER = ("outcome", "home")
STATES = (OBSERVE, APPROACH, ACT, OBSERVE_OUTCOME, RETURN, UPDATE, OBSERVE_PARTNER, WAIT_TURN, DONE, FAILED)

# Named failures (the values of BehaviourState.failure).
OBJECT_NOT_SEEN = "object_not_seen"
OBJECT_MISMATCH = "object_mismatch"
ACTION_FAILED = "action_failed"
ARM_NO_ANSWER = "arm_no_answer"
NAVIGATION_TIMEOUT = "navigation_timeout"
DISTANCE_UNREACHED = "distance_unreached"
PARTNER_SILENT = "partner_silent"
OBSERVATION_MISSING = "observation_missing"
FAILURES = (OBJECT_NOT_SEEN, OBJECT_MISMATCH, ACTION_FAILED, ARM_NO_ANSWER, NAVIGATION_TIMEOUT,
            DISTANCE_UNREACHED, PARTNER_SILENT, OBSERVATION_MISSING)

#: Nominal acting distances, object centre to the front of the base (docs/architecture.md).
NOMINAL_DISTANCES = {"close": 0.10, "middle": 0.17, "far": 0.24}


@dataclass(frozen=True)
class Timeouts:
    """Seconds each state may last before its failure is declared."""

    observe: float = 5.0  # a fresh BlobArray showing the chosen object
    approach: float = 60.0  # navigation plus distance adjustment
    act: float = 20.0  # ArmAction sent -> ArmStatus DONE or FAILED
    return_home: float = 60.0
    partner: float = 300.0  # waiting for the other robot's turn (it is acting meanwhile)
    observation: float = 15.0  # the partner's turn came, its interaction record has not

    def check(self) -> None:
        for name, value in vars(self).items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise BehaviourError(f"timeout {name} must be a positive number of seconds, got {value!r}")


@dataclass(frozen=True)
class Settings:
    """The parameters of one robot's behaviour (the node's ROS parameters)."""

    robot: str
    budget: int = 8
    partner: str = ""  # the other robot; required when the role is social
    first: str = ""  # who holds the first turn; "" means the learner
    distances: Mapping[str, float] = field(default_factory=lambda: dict(NOMINAL_DISTANCES))
    outcome_window: float = 4.0  # s after the action starts in which a sound onset counts
    outcome_grace: float = 0.5  # s more to wait for the detector to report a late onset
    max_retries: int = 2
    max_skips: int = 3
    # s at home after a skipped interaction, times the skips in a row, before the next look: a
    # fault that lasts a moment (a servo missing a burst of replies) does not use up max_skips.
    skip_pause: float = 1.0
    # Neck joint angles (rad, hw/<robot>.yaml, REP 103: + looks down): over the playground from home,
    # and looking down at the object in front while adjusting the distance. None: leave the neck.
    observe_neck: float | None = None
    approach_neck: float | None = None
    turn_resend: float = 1.0
    ack_resend: float = 2.0
    # When the turn passes to the other robot: "outcome" as soon as the outcome is decided (the
    # other robot approaches while this one drives home; the sound window is closed, so sounds
    # still never mix), or "home" after the return and the update (strictly one robot moving).
    hand_over: str = "outcome"
    timeouts: Timeouts = field(default_factory=Timeouts)
    limits: Limits = field(default_factory=Limits)
    standoff: Standoff = field(default_factory=Standoff)
    adjustment: Adjustment = field(default_factory=Adjustment)
    # Re-localising from the objects while standing still (localisation.py); None: odometry only.
    # Its geometry must be the blob detector's camera model, so the node builds it (hw/camera.yaml).
    localisation: Localisation | None = None

    def check(self) -> None:
        if not self.robot:
            raise BehaviourError("the behaviour needs the robot's name (parameter 'robot')")
        if not isinstance(self.budget, int) or self.budget < 1:
            raise BehaviourError(f"budget must be a positive number of interactions, got {self.budget!r}")
        for name in ("outcome_window", "turn_resend", "ack_resend"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise BehaviourError(f"{name} must be a positive number of seconds, got {value!r}")
        if not (math.isfinite(self.outcome_grace) and self.outcome_grace >= 0):
            raise BehaviourError(f"outcome_grace must be >= 0 s, got {self.outcome_grace!r}")
        if not (math.isfinite(self.skip_pause) and self.skip_pause >= 0):
            raise BehaviourError(f"skip_pause must be >= 0 s, got {self.skip_pause!r}")
        if self.max_retries < 0 or self.max_skips < 0:
            raise BehaviourError("max_retries and max_skips must be >= 0")
        if self.hand_over not in HAND_OVER:
            raise BehaviourError(f"hand_over must be one of {', '.join(HAND_OVER)}, not {self.hand_over!r}")
        for value, metres in self.distances.items():
            if not (math.isfinite(metres) and 0.0 < metres < 1.0):
                raise BehaviourError(f"nominal distance {value}={metres!r} m must be in (0, 1)")
        self.timeouts.check()
        self.limits.check()
        if self.localisation is not None:
            self.localisation.check()


@dataclass
class Attempt:
    """The interaction being tried: its choice survives retries, its progress does not."""

    choice: Choice
    failures: int = 0
    phase: str = ""  # approach: checkpoint, check, navigate, neck, measure, nudge
    face_turns: int = 0  # turns made to face the object's blob
    check_turns: int = 0  # turns made at the checkpoint to find objects to re-localise from
    leg_from: Pose2D | None = None  # the playground pose the approach started from
    steps: int = 0
    stopped_at: float = 0.0
    arrived: Pose2D | None = None  # where navigation stopped, before any adjustment
    measured: tuple[float, Pose2D] | None = None  # last distance seen in the image, and where
    context: dict[str, str] = field(default_factory=dict)
    action_id: int = 0
    action_started: float = 0.0
    arm_started: bool = False
    arm_done_at: float | None = None


class Behaviour:
    """One robot's exploration: feed it events, publish what it returns."""

    def __init__(self, settings: Settings, role: Role, playground: Playground,
                 store: SessionStore | None = None) -> None:
        settings.check()
        self.settings = settings
        self.role = role
        self.playground = playground
        self.store = store
        self.home = playground.home(settings.robot)
        # The odometry frame's pose in the playground: the home pose (odometry starts there) until
        # the objects in view say otherwise (re-localisation corrects the drift).
        self.origin = self.home
        self.corrections = 0
        self.still_since = 0.0  # when the wheels last stopped
        self.last_fix = -math.inf  # when a re-localisation was last tried
        self.search = 0  # search turns made in this observe
        self.seen_known = False  # a known object was in view in this look
        self.fixed_look = False  # ... and the robot re-localised from it
        self.last_rejection = "no frame"  # why the last re-localisation was refused
        self.turns: TurnTaker | None = None
        if role.social:
            if not settings.partner:
                raise BehaviourError(
                    f"{role.kind} {role.label!r} is social: set parameter 'partner' to the other robot's name"
                )
            learner = settings.robot if role.kind == "learner" else settings.partner
            self.turns = TurnTaker(settings.robot, settings.partner, settings.first or learner,
                                   settings.turn_resend)
        # The durable session (persistence.py).
        self.sequence = 0
        self.completed = 0
        self.skipped = 0
        self.unacked: dict[int, dict[str, Any]] = {}
        self.pending_update: dict[str, Any] | None = None
        self.last_partner_sequence = 0
        self.awaiting: int | None = None  # the partner's record this turn was handed back with
        self.handed_for = 0  # the sequence of the own interaction whose turn was handed over
        self.next_action_id = 1
        # Volatile.
        self.state = ""
        self.entered = 0.0
        self.failure_count = 0  # consecutive failures of a waiting or returning state
        self.consecutive_skips = 0
        self.resume_at: float | None = None  # at home after a skip, waiting until then
        self.pose: Pose2D | None = None
        self.attempt: Attempt | None = None
        self.motion: GoToPose | None = None
        self.sounds: deque[SoundEvent] = deque(maxlen=256)
        self.partner_records: dict[int, dict[str, Any]] = {}
        self.turn_taken_at: float | None = None
        self.saw_frame = False
        self.neck: float | None = None  # the neck angle last reached (None: unknown)
        self.neck_wait: tuple[int, float, float] | None = None  # (action id, angle, sent at) of a neck move
        self.frames_after = 0.0  # frames that arrive earlier were taken with the neck elsewhere
        self._last_ack_resend = -math.inf
        self._loaded: bool | None = None  # None: the session file is not read yet
        self._out: list[Output] = []
        self.log: list[StateReport] = []  # every transition, for tests and the node's log

    # ---- inputs --------------------------------------------------------------------------
    def load(self) -> bool:
        """Restore the saved session now, once; True if there was one.

        Raises BehaviourError when the session file is damaged (it is moved aside) or another
        robot's or role's. A node calls this while it starts, so that such a file stops it before
        it spins; :meth:`start` calls it otherwise.
        """
        if self._loaded is not None:
            return self._loaded
        self._loaded = False
        if self.store is not None:
            saved = self.store.load()
            if saved is not None:
                self._restore(saved)
                self._loaded = True
                log.info("%s: resumed session: %d interactions done, %d unacknowledged",
                         self.settings.robot, self.completed, len(self.unacked))
        return self._loaded

    def start(self, now: float) -> list[Output]:
        """Resume the saved session (if any) and begin by going home."""
        self.load()
        for record in self.unacked.values():
            self._out.append(InteractionOut(dict(record)))
        self._last_ack_resend = now
        # Start with a return: after a restart mid-interaction the robot is not at home.
        self._enter(RETURN, now, detail="going home before the next interaction")
        return self._flush()

    def on_odom(self, pose: Pose2D, now: float) -> list[Output]:
        self._drive(pose, now)
        return self._flush()

    def _drive(self, pose: Pose2D, now: float) -> None:
        self.pose = pose
        if self.motion is not None and self.state in (APPROACH, RETURN, OBSERVE):
            linear, angular, arrived = self.motion.step(pose)
            if not arrived:
                self._out.append(Velocity(linear, angular))
            else:
                self.motion = None
                self._out.append(Velocity(0.0, 0.0))
                self.still_since = now
                if self.state == OBSERVE:  # a search turn done: a new look from here
                    self.entered, self.last_fix = now, -math.inf
                    if self.neck_wait is None:
                        self.frames_after = now + self.settings.adjustment.settle
                elif self.state == RETURN:
                    self._after_return(now)
                elif self.attempt is not None and self.attempt.phase == "checkpoint":
                    self.attempt.phase = "check"  # on_blobs re-localises from the next still frame
                elif self.attempt is not None and self.attempt.phase == "navigate" \
                        and self.settings.approach_neck is not None and self.neck != self.settings.approach_neck:
                    self.attempt.arrived = pose
                    self.attempt.phase = "neck"
                    self._turn_neck(self.settings.approach_neck, now)
                else:
                    self._measure(now)

    def on_blobs(self, frame: BlobFrame, now: float) -> list[Output]:
        # Freshness by the image's own stamp: a loaded camera pipeline delivers frames late, and
        # a frame taken before the robot stopped or the neck arrived shows another view.
        taken = frame.stamp if frame.stamp > 0.0 else now
        if self.neck_wait is not None or taken < self.frames_after:
            return self._flush()  # taken while the neck moves or just after: not trusted
        if self.state == OBSERVE and taken >= self.entered and self.motion is None:
            self._observe(frame, now)
        elif self.state == APPROACH and self.attempt is not None and self.attempt.phase == "measure":
            if taken >= self.attempt.stopped_at + self.settings.adjustment.settle:
                self._adjust(frame, now)
        elif self.state == APPROACH and self.attempt is not None and self.attempt.phase == "check":
            if taken >= self.still_since + self.settings.adjustment.settle and self.pose is not None:
                believed = compose(self.origin, self.pose)
                fix = self._relocalise(frame, now)
                if isinstance(fix, Fix):
                    self._check_wheels(believed, fix.pose)
                    self._begin_approach(now, checkpoint=False)
        elif self.state in (WAIT_TURN, OBSERVE_PARTNER) and self.motion is None \
                and taken >= self.still_since + self.settings.adjustment.settle:
            # Standing at home between turns: a good moment to check where home really is.
            loc = self.settings.localisation
            if loc is not None and now - self.last_fix >= loc.interval:
                self._relocalise(frame, now)
        return self._flush()

    # ---- re-localisation ----
    def _relocalise(self, frame: BlobFrame, now: float) -> Fix | Rejection | None:
        """Correct the odometry frame from the known objects in view (the robot stands still)."""
        loc = self.settings.localisation
        if loc is None or self.pose is None:
            return None
        self.last_fix = now
        prior = compose(self.origin, self.pose)
        result = estimate(frame.blobs, self.playground.places, prior, loc)
        if isinstance(result, Fix):
            self.fixed_look = True
            shift = math.hypot(result.pose.x - prior.x, result.pose.y - prior.y)
            # Waiting at home, frame after frame: twice the threshold, so noise does not flap it.
            least = loc.min_change * (2.0 if self.state in (WAIT_TURN, OBSERVE_PARTNER) else 1.0)
            if shift >= least or abs(wrap(result.pose.yaw - prior.yaw)) >= least:
                self.origin = corrected_origin(result.pose, self.pose)
                self.corrections += 1
                log.info("%s: re-localised (%s, correction %d): %s", self.settings.robot, self.state,
                         self.corrections, result.describe(prior))
        else:
            self.last_rejection = result.reason
            if result.matched:
                log.debug("%s: not re-localised (%s): %s", self.settings.robot, self.state, result.reason)
        return result

    def _check_wheels(self, believed: Pose2D, seen: Pose2D) -> None:
        """Say so when odometry drove far and the camera says the robot hardly moved."""
        start = self.attempt.leg_from if self.attempt is not None else None
        if start is None:
            return
        driven = math.hypot(believed.x - start.x, believed.y - start.y)
        moved = math.hypot(seen.x - start.x, seen.y - start.y)
        if driven > 0.15 and moved < 0.25 * driven:
            log.warning("%s: odometry says it drove %.2f m towards the checkpoint, the objects say it moved "
                        "%.2f m: are the wheels turning?", self.settings.robot, driven, moved)

    def _home_heading(self) -> float:
        """The home heading in the odometry frame (0 until a correction)."""
        return wrap(self.home.yaw - self.origin.yaw)

    def _search(self, now: float) -> bool:
        """Turn in place (bounded) to look again: to the chosen object's known place when the
        robot knows where it is (re-localised in this look), else to the next search heading."""
        loc = self.settings.localisation
        if loc is None or self.pose is None or not self.saw_frame or self.search >= len(loc.search):
            return False
        if self.seen_known:
            if self.attempt is None or not self.fixed_look:
                return False
            place = self.playground.place(self.attempt.choice.object_id)
            ox, oy = to_odom(self.origin, place.x, place.y)
            heading = math.atan2(oy - self.pose.y, ox - self.pose.x)
            if abs(wrap(heading - self.pose.yaw)) <= loc.face_tolerance:
                return False  # it should be in front: hidden, not out of view
            self.search += 1
            detail = (f"{place.id} not in view where the objects put it: turning to its known place "
                      f"({self.search}/{len(loc.search)})")
        else:
            offset = loc.search[self.search]
            self.search += 1
            heading = wrap(self._home_heading() + offset)
            detail = (f"no known object in view for {self.settings.timeouts.observe:g} s: turning to "
                      f"{offset:+.2f} rad from the home heading to search ({self.search}/{len(loc.search)})")
        self._enter(OBSERVE, now, detail=detail)
        self._turn_in_place(heading, now)
        return True

    def _turn_in_place(self, heading: float, now: float) -> None:
        """Start turning on the spot to ``heading`` (odometry frame); _drive says when it is there."""
        assert self.pose is not None
        self.motion = GoToPose(Pose2D(self.pose.x, self.pose.y, heading), self.settings.limits)
        self._drive(self.pose, now)

    # ---- the neck ----
    def _turn_neck(self, angle: float | None, now: float) -> None:
        """Move the neck to ``angle`` (if it is not there); frames count again once it is."""
        if angle is None or self.neck == angle:
            return
        action_id = self.next_action_id
        self.next_action_id += 1
        self.neck_wait = (action_id, angle, now)
        self.frames_after = math.inf
        self._out.append(ArmCommand(action_id, "neck", "", float(angle)))

    def _neck_status(self, status: ArmStatus, now: float) -> None:
        assert self.neck_wait is not None
        if status.state == "started":
            return
        _, angle, _ = self.neck_wait
        self.neck_wait = None
        if status.state == "done":
            self.neck = angle
            self.frames_after = now + self.settings.adjustment.settle
            if self.state == APPROACH and self.attempt is not None and self.attempt.phase == "neck":
                self._measure(now)
            return
        self.neck = None
        self.frames_after = 0.0
        self._fail(ACTION_FAILED, f"the neck did not reach {angle:+.2f} rad: {status.reason or 'no reason given'}", now)

    def on_arm_status(self, status: ArmStatus, now: float) -> list[Output]:
        if self.neck_wait is not None and status.id == self.neck_wait[0]:
            self._neck_status(status, now)
            return self._flush()
        attempt = self.attempt
        if self.state != ACT or attempt is None or status.id != attempt.action_id:
            return self._flush()  # a status of an earlier action (or of another requester)
        if status.state == "started":
            attempt.arm_started = True
        elif status.state == "done":
            attempt.arm_done_at = now
            self.neck = None  # the primitives end in the home pose, whose neck we do not assume
            self._enter(OBSERVE_OUTCOME, now)
            self._decide_outcome(now)
        elif status.state == "failed":
            self._fail(ACTION_FAILED, f"arm reported {attempt.choice.action_string()} failed: "
                       f"{status.reason or 'no reason given'}", now)
        return self._flush()

    def on_sound(self, event: SoundEvent, now: float) -> list[Output]:
        self.sounds.append(event)
        return self._flush()

    def on_partner_interaction(self, record: Mapping[str, Any], now: float) -> list[Output]:
        """A record of the partner's interaction (from the relay, already validated and ordered)."""
        if self.turns is None or record.get("robot") != self.settings.partner:
            return self._flush()
        try:  # the relay checked it, but anyone may publish on partner/observation
            check_record(record, robot=self.settings.partner)
        except RecordError as exc:
            log.warning("ignored on partner/observation: %s", exc)
            return self._flush()
        sequence = int(record["sequence"])
        if sequence <= self.last_partner_sequence or sequence in self.partner_records:
            return self._flush()  # a resend of one already seen
        self.partner_records[sequence] = dict(record)
        if self.state == OBSERVE_PARTNER:
            self._try_observe(now)
        return self._flush()

    def on_turn(self, turn: Turn, now: float) -> list[Output]:
        if self.turns is None:
            return self._flush()
        received = self.turns.receive(turn, now)
        if received.kind == "resend":
            again = self.turns.due(now) if self.turns.ended else None
            if again is not None:
                self._out.append(TurnOut(again))
        elif received.kind == "ended":
            self._checkpoint()
            if self.state not in (DONE, FAILED):
                self._enter(DONE, now, detail=f"{turn.robot} ended the session at turn {turn.turn}")
        elif received.kind == "taken":
            self.turn_taken_at = now
            if self.role.kind == "learner":
                self.awaiting = turn.last_sequence if turn.last_sequence > self.last_partner_sequence else None
            self._checkpoint()
            if self.state == OBSERVE_PARTNER:
                self._try_observe(now)
            elif self.state == WAIT_TURN:
                self._next(now)
        return self._flush()

    def on_ack(self, robot: str, sequence: int, now: float, rejected: bool = False,
               reason: str = "") -> list[Output]:
        """The learner journalled a record (or refused it for good: then it is not resent)."""
        if robot == self.settings.robot and self.unacked.pop(int(sequence), None) is not None:
            if rejected:
                log.error("%s: the learner refused interaction #%d for good (%s); it is not resent",
                          robot, int(sequence), reason or "no reason given")
            self._checkpoint()
        return self._flush()

    def tick(self, now: float) -> list[Output]:
        """Check timeouts and resend what is unanswered; call it a few times per second."""
        self._check_timeout(now)
        if self.resume_at is not None and now >= self.resume_at:
            self._next(now)
        if self.state == OBSERVE_OUTCOME:
            self._decide_outcome(now)
        if self.turns is not None:
            turn = self.turns.due(now)
            if turn is not None:
                self._out.append(TurnOut(turn))
        if self.unacked and now - self._last_ack_resend >= self.settings.ack_resend:
            self._last_ack_resend = now
            for record in self.unacked.values():
                self._out.append(InteractionOut(dict(record)))
        return self._flush()

    # ---- states --------------------------------------------------------------------------
    def _enter(self, state: str, now: float, *, failure: str = "", detail: str = "",
               target: Choice | None = None) -> None:
        previous, self.state, self.entered = self.state, state, now
        self.resume_at = None  # a pause at home ends with any change of state
        choice = target or (self.attempt.choice if self.attempt is not None else None)
        report = StateReport(
            state=state, previous_state=previous, interaction=self.completed,
            budget=self.settings.budget,
            target_object=choice.object_id if choice else "",
            target_action=choice.action_string() if choice else "",
            failure=failure, detail=detail,
        )
        self.log.append(report)
        self._out.append(report)
        level = logging.WARNING if failure else logging.INFO
        log.log(level, "%s: %s -> %s%s%s", self.settings.robot, previous or "start", state,
                f" [{failure}]" if failure else "", f": {detail}" if detail else "")
        if state == OBSERVE:
            self.saw_frame = self.seen_known = self.fixed_look = False
            self.last_fix = -math.inf
            if previous != OBSERVE:
                self.search = 0
            self._turn_neck(self.settings.observe_neck, now)
        elif state == APPROACH:
            self._begin_approach(now)
        elif state == ACT:
            self._begin_act(now)
        elif state == RETURN:
            self.motion = GoToPose(compose(inverse(self.origin), self.home), self.settings.limits)
            if self.pose is not None:
                self._drive(self.pose, now)  # at home already: arrive at once
        elif state in (DONE, FAILED):
            self.motion = None

    def _next(self, now: float) -> None:
        """After a return or an observation: the next interaction, a wait, or the end."""
        self.failure_count = 0
        kind = self.role.kind
        if self.turns is not None and self.turns.ended:
            self._enter(DONE, now, detail="session ended")
            return
        if kind == "learner" and self.turns is not None and self.awaiting is not None:
            self._enter(OBSERVE_PARTNER, now, detail=f"waiting for {self.settings.partner}'s record {self.awaiting}")
            self._try_observe(now)
            return
        if kind == "learner" and self.turns is not None and not self.turns.mine:
            # The partner's demonstration closes every round, the last one included.
            self._enter(OBSERVE_PARTNER, now, detail=f"{self.settings.partner}'s turn")
            return
        if self.completed >= self.settings.budget:
            if kind == "learner" and self.turns is not None and self.turns.mine:
                self._out.append(TurnOut(self.turns.hand_over(self.sequence, now, end=True)))
                self._checkpoint()
            self._enter(DONE, now, detail=f"{self.completed} interactions done, {self.skipped} skipped")
            return
        if self.turns is not None and not self.turns.mine:
            self._enter(WAIT_TURN, now, detail=f"{self.settings.partner}'s turn")
            return
        self._enter(OBSERVE, now)

    def _observe(self, frame: BlobFrame, now: float) -> None:
        self.saw_frame = True
        known = {(p.features["colour"], p.features["size"]) for p in self.playground.places}
        if any((b.colour, b.size_class) in known for b in frame.blobs):
            self.seen_known = True
            loc = self.settings.localisation
            if loc is not None and now - self.last_fix >= loc.interval:
                self._relocalise(frame, now)  # before the approach is planned in the odometry frame
        if not frame.blobs:
            return  # keep looking until the timeout: a dark or empty frame is not an answer yet
        if self.attempt is None:
            choice = self.role.choose()
            self._check_choice(choice)
            self.attempt = Attempt(choice)
        place = self.playground.place(self.attempt.choice.object_id)
        seen = {(b.colour, b.size_class) for b in frame.blobs}
        if (place.features["colour"], place.features["size"]) not in seen:
            return  # maybe the next frame; the timeout names the failure
        self._enter(APPROACH, now)

    def _check_choice(self, choice: Choice) -> None:
        self.playground.place(choice.object_id)
        if choice.action_type not in ("poke", "grasp"):
            raise BehaviourError(f"{self.role.label} chose action type {choice.action_type!r}; use poke or grasp")
        if choice.parameters.get("distance") not in self.settings.distances:
            raise BehaviourError(
                f"{self.role.label} chose distance {choice.parameters.get('distance')!r}; nominal "
                f"distances are known for {', '.join(self.settings.distances)}"
            )

    def _begin_approach(self, now: float, checkpoint: bool = True) -> None:
        attempt = self.attempt
        assert attempt is not None
        place = self.playground.place(attempt.choice.object_id)
        nominal = self.settings.distances[attempt.choice.distance]
        standoff, heading, loc = self.settings.standoff, self._home_heading(), self.settings.localisation
        goal = standoff.pose(self.origin, (place.x, place.y), nominal, heading)
        attempt.phase, attempt.steps, attempt.face_turns = "navigate", 0, 0
        if checkpoint:
            attempt.check_turns = 0
            attempt.leg_from = compose(self.origin, self.pose) if self.pose is not None else None
        if checkpoint and loc is not None and loc.checkpoint > 0 and self.pose is not None:
            # Odometry drifts on the way too: stop where several objects are still in view and
            # re-localise, then plan the rest of the way afresh.
            check = standoff.pose(self.origin, (place.x, place.y), loc.checkpoint, heading)
            if math.hypot(check.x - self.pose.x, check.y - self.pose.y) > 0.1 \
                    and math.hypot(goal.x - check.x, goal.y - check.y) > 0.1:
                goal, attempt.phase = check, "checkpoint"
        self.motion = GoToPose(goal, self.settings.limits)
        if self.pose is not None:
            self._drive(self.pose, now)

    def _measure(self, now: float) -> None:
        assert self.attempt is not None
        if self.attempt.phase == "navigate" or self.attempt.arrived is None:
            self.attempt.arrived = self.pose
        self.attempt.phase = "measure"
        self.attempt.stopped_at = now

    def _adjust(self, frame: BlobFrame, now: float) -> None:
        attempt = self.attempt
        assert attempt is not None and self.pose is not None
        adjustment, standoff = self.settings.adjustment, self.settings.standoff
        place = self.playground.place(attempt.choice.object_id)
        nominal = self.settings.distances[attempt.choice.distance]
        predicted = adjustment.predicted(*attempt.measured, self.pose) if attempt.measured else None
        # Nearer than measure_from the object is at the image's edge: trust the last measurement
        # and the odometry since, not a cut-off blob.
        blind = predicted is not None and predicted < standoff.measure_from - adjustment.tolerance
        loc = self.settings.localisation
        if not blind and loc is not None and attempt.face_turns < loc.max_face_turns:
            # Drift puts the object off the axis, or out of it: face the chosen object's own blob.
            want = (place.features["colour"], place.features["size"])
            same = [b for b in frame.blobs if (b.colour, b.size_class) == want]
            turn = loc.face(min(same, key=lambda b: abs(b.bearing)), place,
                            compose(self.origin, self.pose)) if same else None
            if turn is not None:
                attempt.face_turns += 1
                attempt.phase = "nudge"
                log.info("%s: turning %+.3f rad to face %s (seen %+.3f rad off the axis)", self.settings.robot,
                         turn, place.id, min(same, key=lambda b: abs(b.bearing)).bearing)
                self._turn_in_place(wrap(self.pose.yaw + turn), now)
                return
        blob = None if blind else target_blob(frame)
        if blob is not None and abs(blob.bearing) > adjustment.max_bearing:
            blob = None
        if blob is None:
            if predicted is None or (not blind and now < attempt.stopped_at + adjustment.settle + adjustment.blind_wait):
                return  # nothing in front yet; the timeout names the failure if it stays so
            distance = predicted
            how = "by odometry from the last measurement"
        else:
            want = (place.features["colour"], place.features["size"])
            if (blob.colour, blob.size_class) != want:
                self._fail(OBJECT_MISMATCH, f"in front of {place.id} the camera sees a "
                           f"{blob.size_class or 'unclassified'} {blob.colour} blob, not a {want[1]} {want[0]} one",
                           now)
                return
            expected = map_distance(self.origin, (place.x, place.y), self.pose, standoff.base_front)
            if abs(blob.distance - expected) > adjustment.max_disagreement:
                self._fail(DISTANCE_UNREACHED, f"the camera puts {place.id} at {blob.distance:.3f} m, its known "
                           f"place at {expected:.3f} m: more than {adjustment.max_disagreement:g} m apart, so the "
                           "estimate is not trusted", now)
                return
            distance = blob.distance
            attempt.measured = (distance, self.pose)
            attempt.context = {"colour": blob.colour, "size": blob.size_class}
            for name, value in place.features.items():
                attempt.context.setdefault(name, value)  # shape: the layout's (no shape detector)
            how = "in the image"
        error = distance - nominal
        if abs(error) <= adjustment.tolerance:
            self._enter(ACT, now, detail=f"at {distance:.3f} m from {place.id} {how} "
                        f"({attempt.choice.distance} = {nominal:.2f} m)")
            return
        attempt.steps += 1
        if attempt.steps > adjustment.max_steps:
            self._fail(DISTANCE_UNREACHED, f"{distance:.3f} m from {place.id} after "
                       f"{adjustment.max_steps} adjustments; wanted {nominal:.2f} +- {adjustment.tolerance} m", now)
            return
        attempt.phase = "nudge"
        self.motion = GoToPose(adjustment.nudge(self.pose, error), self.settings.limits, final_yaw=False)
        self._drive(self.pose, now)

    def _begin_act(self, now: float) -> None:
        attempt = self.attempt
        assert attempt is not None
        attempt.action_id = self.next_action_id
        self.next_action_id += 1
        attempt.action_started = now
        attempt.arm_started, attempt.arm_done_at = False, None
        choice = attempt.choice
        self._out.append(ArmCommand(attempt.action_id, choice.action_type, choice.primitive_parameter))

    def _decide_outcome(self, now: float) -> None:
        attempt = self.attempt
        assert attempt is not None
        start = attempt.action_started
        # The window covers the action however long the arm takes: a slow poke may strike after
        # outcome_window, but never after the arm reported DONE.
        end = max(start + self.settings.outcome_window, attempt.arm_done_at or start)
        if now < end + self.settings.outcome_grace:
            return
        heard = [e for e in self.sounds if start <= e.onset <= end]
        levels = [e.level for e in heard if math.isfinite(e.level)]
        choice = attempt.choice
        self.sequence += 1
        self.completed += 1
        record: dict[str, Any] = {
            "robot": self.settings.robot,
            "sequence": self.sequence,
            "object_id": choice.object_id,
            "context": dict(attempt.context),
            "action_type": choice.action_type,
            "parameters": dict(choice.parameters),
            "sound": bool(heard),
            "sound_level": max(levels) if levels else None,
            "strategy": choice.strategy or self.role.label,
            "demonstration": choice.demonstration,
            "stamp": now,
        }
        self.unacked[self.sequence] = record
        self.pending_update = record
        self.attempt = None
        self.consecutive_skips = 0
        handed = self._hand_over(record, now) if self.settings.hand_over == "outcome" else None
        self._checkpoint()  # durable before anyone hears of it
        self._out.append(InteractionOut(dict(record)))
        if handed is not None:
            self._out.append(TurnOut(handed))
        self._enter(RETURN, now, detail=f"interaction {self.sequence}: {choice.object_id} "
                    f"{choice.action_string()} -> {'sound' if heard else 'no sound'}")

    def _after_return(self, now: float) -> None:
        if self.pending_update is None:
            pause = self.settings.skip_pause * self.consecutive_skips
            if pause > 0:
                self.resume_at = now + pause  # tick() goes on from here
                return
            self._next(now)
            return
        record = self.pending_update
        self._enter(UPDATE, now)
        saliencies = self.role.after_own(record)
        self.pending_update = None
        handed = self._hand_over(record, now)
        self._checkpoint()
        if saliencies is not None:
            self._out.append(self._saliency_report(saliencies, "self"))
        if handed is not None:
            self._out.append(TurnOut(handed))
        self._next(now)

    def _hand_over(self, record: Mapping[str, Any], now: float) -> Turn | None:
        """Pass the turn on after the own interaction ``record``, once (not again after the return)."""
        if self.turns is None or not self.turns.mine or self.handed_for >= int(record["sequence"]):
            return None
        self.handed_for = int(record["sequence"])
        self.turn_taken_at = None
        return self.turns.hand_over(self.handed_for, now)

    def _try_observe(self, now: float) -> None:
        if self.turns is None or not self.turns.mine:
            return
        if self.awaiting is None:
            self._next(now)
            return
        record = self.partner_records.get(self.awaiting)
        if record is None:
            return
        saliencies = self.role.after_partner(record)
        self.last_partner_sequence = self.awaiting
        self.awaiting = None
        for sequence in [s for s in self.partner_records if s <= self.last_partner_sequence]:
            del self.partner_records[sequence]
        self._checkpoint()
        if saliencies is not None:
            self._out.append(self._saliency_report(saliencies, "partner"))
        self._enter(UPDATE, now, detail=f"from {record['robot']}'s interaction {record['sequence']}: "
                    f"{record['object_id']} {record['action_type']} -> {'sound' if record['sound'] else 'no sound'}")
        self._next(now)

    def _saliency_report(self, saliencies: Saliencies, source: str) -> SaliencyReport:
        objects, actions = saliencies
        return SaliencyReport(self.completed, source, tuple(objects), tuple(actions))

    # ---- failures ------------------------------------------------------------------------
    def _check_timeout(self, now: float) -> None:
        t = self.settings.timeouts
        waited = now - self.entered
        state = self.state
        if self.neck_wait is not None and now - self.neck_wait[2] > t.act:
            self._fail(ARM_NO_ANSWER, f"neck move {self.neck_wait[0]} to {self.neck_wait[1]:+.2f} rad: "
                       f"no DONE within {t.act:g} s", now)
        elif state == OBSERVE and waited > t.observe and self._search(now):
            pass  # (a search turn that outlasts the timeout is replaced by the next one: bounded)
        elif state == OBSERVE and waited > t.observe:
            if not self.saw_frame:
                detail = f"no BlobArray arrived within {t.observe:g} s: is the blob detector running?"
            elif self.attempt is None:
                detail = f"every frame for {t.observe:g} s was empty"
                if self.search:
                    detail += f" (after {self.search} search turns)"
            else:
                place = self.playground.place(self.attempt.choice.object_id)
                detail = (f"no {place.features['size']} {place.features['colour']} blob ({place.id}) "
                          f"in view for {t.observe:g} s")
            self._fail(OBJECT_NOT_SEEN, detail, now)
        elif state == APPROACH and self.attempt is not None and self.attempt.phase == "check" \
                and self.settings.localisation is not None \
                and now - self.still_since > self.settings.localisation.check_wait:
            attempt, loc = self.attempt, self.settings.localisation
            if attempt.check_turns < len(loc.search) and self.pose is not None:
                # Drift can turn the robot away from the row on the way: look around, bounded.
                offset = loc.search[attempt.check_turns]
                attempt.check_turns += 1
                log.info("%s: no fix at the checkpoint to %s (%s): turning to %+.2f rad from the home heading "
                         "to look (%d/%d)", self.settings.robot, attempt.choice.object_id, self.last_rejection,
                         offset, attempt.check_turns, len(loc.search))
                attempt.phase = "checkpoint"
                self._turn_in_place(wrap(self._home_heading() + offset), now)
            else:
                log.info("%s: no fix at the checkpoint to %s (%s): driving on by odometry", self.settings.robot,
                         attempt.choice.object_id, self.last_rejection)
                self._begin_approach(now, checkpoint=False)
        elif state == APPROACH and self.attempt is not None and self.attempt.phase == "measure" \
                and now - self.attempt.stopped_at > t.observe:
            self._fail(OBJECT_NOT_SEEN, f"no blob in front (within {self.settings.adjustment.max_bearing:g} rad "
                       f"of the axis) for {t.observe:g} s after reaching {self.attempt.choice.object_id}", now)
        elif state == APPROACH and waited > t.approach:
            attempt = self.attempt
            where = "no odometry" if self.pose is None else f"at ({self.pose.x:.2f}, {self.pose.y:.2f})"
            self._fail(NAVIGATION_TIMEOUT, f"approach to {attempt.choice.object_id if attempt else '?'} "
                       f"took over {t.approach:g} s ({where})", now)
        elif state == ACT and waited > t.act:
            assert self.attempt is not None
            said = "it started but never finished" if self.attempt.arm_started else "no ArmStatus at all"
            self._fail(ARM_NO_ANSWER, f"ArmAction {self.attempt.action_id} ({self.attempt.choice.action_string()}): "
                       f"{said} within {t.act:g} s", now)
        elif state == RETURN and waited > t.return_home and self.resume_at is None:
            where = "no odometry" if self.pose is None else f"at ({self.pose.x:.2f}, {self.pose.y:.2f})"
            self._fail(NAVIGATION_TIMEOUT, f"return home took over {t.return_home:g} s ({where})", now)
        elif state in (OBSERVE_PARTNER, WAIT_TURN):
            if self.turns is not None and self.turns.mine and self.awaiting is not None:
                since = self.turn_taken_at if self.turn_taken_at is not None else self.entered
                if now - since > t.observation:
                    self._fail(OBSERVATION_MISSING, f"{self.settings.partner} handed the turn back but its "
                               f"interaction {self.awaiting} did not arrive within {t.observation:g} s", now)
            elif waited > t.partner:
                self._fail(PARTNER_SILENT, f"no turn from {self.settings.partner} for {t.partner:g} s "
                           f"(still resending turn {self.turns.number if self.turns else 0})", now)

    def _fail(self, failure: str, detail: str, now: float) -> None:
        """Report a named failure and recover by the bounded retry/skip/abort policy."""
        s = self.settings
        self._out.append(Velocity(0.0, 0.0))
        self.motion = None
        if self.neck_wait is not None:  # a late answer to it will not match anything any more
            self.neck_wait, self.neck, self.frames_after = None, None, 0.0
        state = self.state
        if failure == OBSERVATION_MISSING:
            # The turn is ours; go on without that one observation rather than stall the session.
            self.awaiting = None
            self._checkpoint()
            self._enter(UPDATE, now, failure=failure, detail=detail + "; continuing without it")
            self._next(now)
            return
        if state in (RETURN, OBSERVE_PARTNER, WAIT_TURN):
            self.failure_count += 1
            if self.failure_count > s.max_retries:
                self._abort(failure, f"{detail}; gave up after {s.max_retries} retries", now)
                return
            self._enter(state, now, failure=failure,
                        detail=f"{detail}; retry {self.failure_count}/{s.max_retries}")
            return
        attempt = self.attempt
        if attempt is not None:
            attempt.failures += 1
            if attempt.failures <= s.max_retries:
                attempt.phase = ""
                self._enter(RETURN, now, failure=failure,
                            detail=f"{detail}; retry {attempt.failures}/{s.max_retries} of the same interaction")
                return
        self.skipped += 1
        self.consecutive_skips += 1
        target = attempt.choice if attempt is not None else None
        self.attempt = None
        if self.consecutive_skips > s.max_skips:
            self._abort(failure, f"{detail}; {self.consecutive_skips} interactions skipped in a row", now, target)
            return
        self._enter(RETURN, now, failure=failure, target=target,
                    detail=f"{detail}; interaction skipped, not counted ({self.skipped} skipped so far)")

    def _abort(self, failure: str, detail: str, now: float, target: Choice | None = None) -> None:
        log.error("%s: session aborted: %s: %s", self.settings.robot, failure, detail)
        self._enter(FAILED, now, failure=failure, detail=detail, target=target)

    # ---- persistence ---------------------------------------------------------------------
    def session(self) -> dict[str, Any]:
        """The durable state of the session (persistence.py writes it)."""
        return {
            "robot": self.settings.robot, "role": self.role.kind, "label": self.role.label,
            "budget": self.settings.budget, "sequence": self.sequence, "completed": self.completed,
            "skipped": self.skipped, "unacked": [self.unacked[k] for k in sorted(self.unacked)],
            "pending_update": self.pending_update, "last_partner_sequence": self.last_partner_sequence,
            "awaiting": self.awaiting, "handed_for": self.handed_for, "next_action_id": self.next_action_id,
            "turn": self.turns.state() if self.turns is not None else None,
            "role_state": self.role.state(),
        }

    def _checkpoint(self) -> None:
        if self.store is not None:
            self.store.save(self.session())

    def _restore(self, saved: Mapping[str, Any]) -> None:
        where = self.store.path if self.store is not None else "session"
        for key, mine in (("robot", self.settings.robot), ("role", self.role.kind), ("label", self.role.label)):
            if saved.get(key) != mine:
                raise BehaviourError(
                    f"session file {where} is of {key} {saved.get(key)!r}, not {mine!r}: remove it to start "
                    "a new session, or point 'state_file' elsewhere"
                )
        def count(key: str, default: Any = ...) -> int:
            value = saved[key] if default is ... else saved.get(key, default)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"{key!r}: {value!r} is not a count")
            return value

        try:
            self.sequence = count("sequence")
            self.completed = count("completed")
            self.skipped = count("skipped")
            for record in saved["unacked"]:
                check_record(record, robot=self.settings.robot)
            self.unacked = {int(r["sequence"]): dict(r) for r in saved["unacked"]}
            self.pending_update = saved["pending_update"]
            self.last_partner_sequence = count("last_partner_sequence")
            self.awaiting = saved["awaiting"]
            if self.awaiting is not None and (isinstance(self.awaiting, bool) or not isinstance(self.awaiting, int)):
                raise ValueError(f"'awaiting': {self.awaiting!r} is not a sequence")
            self.handed_for = count("handed_for", 0)
            self.next_action_id = count("next_action_id")
            if self.turns is not None and saved["turn"] is not None:
                self.turns.restore(saved["turn"])
            self.role.restore(saved["role_state"])
        except (KeyError, TypeError, ValueError, OverflowError, AttributeError, IndexError, RecordError) as exc:
            raise BehaviourError(f"session file {where} lacks or mangles {exc}; remove it to start anew") from exc

    # ---- plumbing ------------------------------------------------------------------------
    def _flush(self) -> list[Output]:
        out, self._out = self._out, []
        return out
