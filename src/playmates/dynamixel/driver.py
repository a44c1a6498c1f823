"""The robot driver: one bus, the servos of a robot description, primitives, wheels, faults.

``RobotDriver.tick(now)`` is the whole control cycle, called by its owner at a steady rate
with the owner's clock (the node's ROS clock, a test's sim time): read every answering servo's
state, react to alarms, advance the running arm action, drive the wheels (stopping them when
cmd_vel goes quiet), integrate odometry. Requests (``request``, ``set_twist``) only record
intent, so callers on other threads never wait for the bus.

Faults: an overload or overheating alarm stops every motion, fails the running action with the
reason, and follows ``faults.recovery`` (``reenable``: after ``cooldown`` s with the alarm
condition gone, goal := present position, torque back on, at most ``max_recoveries`` times;
``stay_off``: only a ``home`` action re-enables it). A servo failing ``unresponsive_after``
transactions in a row is marked missing, skipped, and pinged once per ``reprobe_interval``
and whenever an arm action needs it; the rest of the robot keeps working.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from playmates.dynamixel.bus import Bus
from playmates.dynamixel.control_table import (
    AX12A,
    direction_bit_from_signed,
    load_to_fraction,
    present_speed_to_rad_s,
    signed_from_direction_bit,
    speed_to_units,
)
from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.kinematics import Odometry, WheelGeometry
from playmates.dynamixel.motion import Phase, Plan, plan
from playmates.dynamixel.port import effective_latency
from playmates.dynamixel.protocol import ERR_OVERHEATING, ERR_OVERLOAD, error_names
from playmates.dynamixel.robot import JointSpec, RobotDescription, WheelSpec

log = logging.getLogger(__name__)

#: AX-12A stall torque at 12 V (N m), to report load as effort.
STALL_TORQUE_NM = 1.5
ALARMS = ERR_OVERLOAD | ERR_OVERHEATING
#: rad/s: two AX-12 wheel-speed units (of 1023) at 6.18 rad/s top speed.
WHEEL_SPEED_TOLERANCE = 0.015
STATE_ITEMS = ("present_position", "present_speed", "present_load", "present_voltage", "present_temperature", "moving")

STARTED, DONE, FAILED = 1, 2, 3
#: Reply wait on a pseudo-terminal (see RobotDriver.open); a lost reply then costs ~22 ms.
PTY_LATENCY_MS = 10.0  # playmates_msgs/ArmStatus


@dataclass
class ServoState:
    """What the driver knows about one servo."""

    name: str
    id: int
    spec: JointSpec | WheelSpec
    present: bool = False
    position: int = 512
    speed: int = 0
    load: int = 0
    voltage: int = 0
    temperature: int = 0
    moving: bool = False
    error: int = 0
    alarm: int = 0  # alarm bits that stopped motion, 0 when none is active
    alarm_cleared_at: float | None = None
    torque_off: bool = False
    recoveries: int = 0
    gave_up: bool = False
    next_probe: float = 0.0
    updated: float = -1.0
    last_problem: str = ""

    @property
    def is_wheel(self) -> bool:
        return isinstance(self.spec, WheelSpec)


@dataclass
class ArmEvent:
    """An ArmStatus to publish."""

    id: int
    primitive: str
    parameter: str
    state: int
    reason: str = ""


@dataclass
class _Running:
    request_id: int
    plan: Plan
    index: int = -1
    phase_started: float = 0.0
    arrived_at: float | None = None
    deadline: float = 0.0


@dataclass
class ServoDiagnostic:
    """One servo's health, for diagnostic_msgs/DiagnosticStatus (level 0 OK, 1 WARN, 2 ERROR)."""

    name: str
    hardware_id: str
    level: int
    message: str
    values: dict[str, str] = field(default_factory=dict)


class RobotDriver:
    """Drive a robot's servos on ``bus`` as ``robot`` describes them."""

    def __init__(self, robot: RobotDescription, bus: Bus) -> None:
        self.robot = robot
        self.bus = bus
        self.faults = robot.faults
        self.servos: dict[str, ServoState] = {}
        for spec in (*robot.joints, *robot.wheels):
            self.servos[spec.name] = ServoState(spec.name, spec.id, spec)
        self.geometry = WheelGeometry.of(robot)
        self.odometry = Odometry(self.geometry)
        self.wheel_angle = {w.name: 0.0 for w in robot.wheels}
        self.tolerance = float(robot.actions.get("tolerance", 0.05))
        self.lock = threading.RLock()
        self.events: list[ArmEvent] = []
        self._pending: tuple[int, Plan] | None = None
        self._running: _Running | None = None
        self._twist = (0.0, 0.0)
        self._twist_at: float | None = None
        self._wheel_command: dict[str, int] = {}
        self._last_tick: float | None = None
        #: Owner's clock, read when wheel speeds are written (the node's sim or wall clock);
        #: None uses the time of the tick.
        self.clock: Callable[[], float] | None = None
        self._odom_at: float | None = None
        self._odom_speeds: tuple[float, ...] = ()
        self._torque_turn = -1
        self._lame_warned = False
        self.timed_out_twists = 0
        self.refused_twists = 0  #: drive cycles refused because a wheel was missing or off

    @classmethod
    def open(cls, robot: RobotDescription, port: str | None = None, latency_ms: float | None = None) -> RobotDriver:
        """Open the robot's bus (``port`` overrides ``bus.port`` of the yaml).

        ``latency_ms`` overrides ``bus.latency_ms`` (which is raised to at least
        ``port.PTY_LATENCY_MS`` on a pseudo-terminal, see ``port.effective_latency``).
        """
        b = robot.bus
        path = port or b["port"]
        latency = effective_latency(path, b["latency_ms"]) if latency_ms is None else latency_ms
        bus = Bus.open(path, b["baudrate"], latency_ms=latency, retries=b["retries"])
        return cls(robot, bus)

    def close(self) -> None:
        try:
            self.stop_wheels()
        except DynamixelError:
            pass
        self.bus.close()

    # -- start-up ---------------------------------------------------------------------------

    def scan(self, passes: int = 2, pause: float = 0.05) -> list[str]:
        """Ping every configured servo (with retries); return the names of the missing ones.

        Servos still booting or a bus disturbed at power-up are missed by a single scan (a
        common complaint), so the missing ones get ``passes - 1`` more tries after ``pause`` s.
        """
        found, missing = self.bus.scan([s.id for s in self.servos.values()])
        for _ in range(passes - 1):
            if not missing:
                break
            time.sleep(pause)
            more, missing = self.bus.scan(missing)
            found.update(more)
        for s in self.servos.values():
            s.present = s.id in found
            if s.present and found[s.id] != AX12A.model_number:
                log.warning("%s (id %d) is model %d, not an AX-12A (%d)", s.name, s.id, found[s.id], AX12A.model_number)
            if not s.present:
                s.last_problem = "no status packet at start-up"
        names = [s.name for s in self.servos.values() if not s.present]
        if names:
            log.error("%s: servos not answering on %s: %s", self.robot.name, self.bus.port.port_name,
                      ", ".join(f"{n} (id {self.servos[n].id})" for n in names))
        return names

    def start(self) -> list[str]:
        """Scan and configure every answering servo; return the names of the missing ones."""
        missing = self.scan()
        for s in self.servos.values():
            if s.present:
                self._configure_quietly(s)
        return missing

    def _configure_quietly(self, s: ServoState) -> None:
        try:
            self.configure(s)
        except DynamixelError as exc:
            self._failed(s, exc, now=0.0)

    def configure(self, s: ServoState) -> None:
        """Return delay, status return level, mode (angle limits), compliance, torque limit, torque on."""
        b, d, bus = self.robot.bus, self.robot.servo_defaults, self.bus
        # EEPROM items are written only when they differ: EEPROM wears out, RAM does not.
        eeprom = {
            "return_delay_time": int(b["return_delay_us"]) // 2,
            "status_return_level": b["status_return_level"],
            "alarm_shutdown": ALARMS,  # overload and overheating switch torque off (factory 36)
        }
        if s.is_wheel:
            eeprom.update(cw_angle_limit=0, ccw_angle_limit=0)
        else:
            eeprom["cw_angle_limit"], eeprom["ccw_angle_limit"] = s.spec.limit_units()
        _, current = bus.read(s.id, *eeprom)
        if current["status_return_level"] < 2:
            bus.silent_writes.add(s.id)  # until it is raised below, its writes get no reply
        else:
            bus.silent_writes.discard(s.id)
        for name, value in eeprom.items():
            if current[name] != value:
                bus.write(s.id, name, value)
                if name == "status_return_level":
                    (bus.silent_writes.add if value < 2 else bus.silent_writes.discard)(s.id)
        torque = max(1, min(1023, int(round(d.get("torque_limit", 1.0) * 1023))))
        if s.is_wheel:
            bus.write(s.id, "moving_speed", 0)
            self._wheel_command[s.name] = 0
            self._wheels_written()
        else:
            cw, ccw = s.spec.limit_units()
            for side in ("cw", "ccw"):
                bus.write(s.id, f"{side}_compliance_margin", int(d.get("compliance_margin", 1)))
                bus.write(s.id, f"{side}_compliance_slope", int(d.get("compliance_slope", 32)))
            bus.write(s.id, "punch", int(d.get("punch", 32)))
            # Hold where it is: torque on must not jump to a stale goal.
            _, state = bus.read(s.id, "present_position")
            bus.write(s.id, "goal_position", max(cw, min(ccw, state["present_position"])))
        bus.write(s.id, "torque_limit", torque)
        bus.write(s.id, "torque_enable", 1)
        s.torque_off = False
        s.present = True

    # -- requests (any thread) ------------------------------------------------------------------

    def request(self, request_id: int, primitive: str, parameter: str = "", angle: float = 0.0) -> None:
        """Queue an arm action; an impossible one fails at once with the reason (an event)."""
        try:
            p = plan(self.robot, primitive, parameter, angle)
        except (DynamixelError, KeyError) as exc:
            with self.lock:
                self.events.append(ArmEvent(request_id, primitive, parameter, FAILED, str(exc)))
            return
        with self.lock:
            if self._pending is not None:
                old_id, old = self._pending
                self.events.append(ArmEvent(old_id, old.primitive, old.parameter, FAILED, f"superseded by action {request_id}"))
            self._pending = (request_id, p)

    def set_twist(self, linear: float, angular: float, now: float) -> None:
        """Drive command (geometry_msgs/Twist linear.x, angular.z); expires after cmd_vel_timeout."""
        with self.lock:
            self._twist = (float(linear), float(angular))
            self._twist_at = now

    def pop_events(self) -> list[ArmEvent]:
        with self.lock:
            events, self.events = self.events, []
        return events

    @property
    def busy(self) -> bool:
        return self._running is not None or self._pending is not None

    # -- the control cycle ---------------------------------------------------------------------

    def tick(self, now: float) -> None:
        """One control cycle at time ``now`` (seconds of the owner's clock)."""
        with self.lock:
            self._last_tick = now
            self._read_all(now)
            self._reconcile_wheels(now)
            self._check_torque()
            self._handle_alarms(now)
            self._advance_action(now)
            self._drive(now)
            self._integrate_until(now)

    def _read_all(self, now: float) -> None:
        for s in self.servos.values():
            if not s.present:
                if now >= s.next_probe:
                    self._probe(s, now)
                continue
            try:
                error, values = self.bus.read(s.id, *STATE_ITEMS)
            except DynamixelError as exc:
                self._failed(s, exc, now)
                continue
            s.position = values["present_position"]
            s.speed = values["present_speed"]
            s.load = values["present_load"]
            s.voltage = values["present_voltage"]
            s.temperature = values["present_temperature"]
            s.moving = bool(values["moving"])
            s.error = error
            s.updated = now

    def _check_torque(self) -> None:
        """Each cycle one servo, in turn, is asked whether its torque is on.

        A servo that browned out and restarted answers normally but limp, with factory RAM
        (torque off); nothing in its status says so, so the driver looks and reconfigures it.
        """
        present = [s for s in self.servos.values() if s.present and not s.torque_off and not s.alarm]
        if not present:
            return
        self._torque_turn = (self._torque_turn + 1) % len(present)
        s = present[self._torque_turn]
        try:
            error, values = self.bus.read(s.id, "torque_enable")
        except DynamixelError as exc:
            self._failed(s, exc, self._last_tick or 0.0)
            return
        if values["torque_enable"]:
            return
        if (error | s.error) & ALARMS:
            s.error |= error  # an alarm shut it down since the state read: _handle_alarms' case
            return
        log.warning("%s (id %d) has torque off without an alarm (power cycle?): reconfiguring it", s.name, s.id)
        s.last_problem = "found with torque off (power cycle?); reconfigured"
        if self._running and s.name in self._running.plan.joints:
            self._fail_running(f"servo {s.name} (id {s.id}) lost its settings (power cycle?)")
        self._configure_quietly(s)
        if s.is_wheel:
            self._wheel_command.pop(s.name, None)

    def _failed(self, s: ServoState, exc: DynamixelError, now: float) -> None:
        stats = self.bus.stat(s.id)
        s.last_problem = str(exc)
        if s.present and stats.consecutive_failures >= self.faults["unresponsive_after"]:
            s.present = False
            s.next_probe = now + self.faults["reprobe_interval"]
            log.error("%s (id %d) stopped answering: %s; the rest of the robot carries on", s.name, s.id, exc)
            if self._running and s.name in self._running.plan.joints:
                self._fail_running(f"servo {s.name} (id {s.id}) stopped answering")

    def _probe(self, s: ServoState, now: float) -> None:
        s.next_probe = now + self.faults["reprobe_interval"]
        try:
            self.bus.ping(s.id, retries=0)
        except DynamixelError:
            return
        log.warning("%s (id %d) answers again; reconfiguring it", s.name, s.id)
        try:
            self.configure(s)
        except DynamixelError as exc:
            s.present = False
            s.last_problem = str(exc)
            return
        if s.is_wheel:
            self._wheel_command.pop(s.name, None)  # resend the current wheel speed

    def _handle_alarms(self, now: float) -> None:
        for s in self.servos.values():
            if not s.present:
                continue
            bits = s.error & ALARMS
            if bits and not s.alarm:
                s.alarm = bits
                s.alarm_cleared_at = None
                s.torque_off = True  # alarm shutdown (factory setting 36 covers both)
                what = " and ".join(error_names(bits))
                s.last_problem = f"{what} alarm"
                log.error("%s (id %d): %s alarm, temperature %d C, load %.0f %%: stopping all motion",
                          s.name, s.id, what, s.temperature, 100 * load_to_fraction(s.load))
                self._stop_everything(f"{what} alarm on {s.name} (id {s.id})")
            elif s.alarm:
                s.alarm |= bits
                # Overheating clears when the servo has cooled below its limit; an overload
                # latches until torque is enabled again, so only the cooldown applies to it.
                still = bits & ERR_OVERHEATING
                if still:
                    s.alarm_cleared_at = None
                elif s.alarm_cleared_at is None:
                    s.alarm_cleared_at = now
                if (
                    not still
                    and self.faults["recovery"] == "reenable"
                    and not s.gave_up
                    and now - s.alarm_cleared_at >= self.faults["cooldown"]
                ):
                    self._recover(s, now)

    def _recover(self, s: ServoState, now: float) -> bool:
        if s.recoveries >= self.faults["max_recoveries"]:
            if not s.gave_up:
                s.gave_up = True
                s.last_problem = f"{' and '.join(error_names(s.alarm))} alarm; gave up after {s.recoveries} recoveries"
                log.error("%s (id %d): %s", s.name, s.id, s.last_problem)
            return False
        try:
            if not s.is_wheel:
                self.bus.write(s.id, "goal_position", self._clamped(s, s.position))
            else:
                self.bus.write(s.id, "moving_speed", 0)
                self._wheel_command[s.name] = 0
                self._wheels_written()
            self.bus.write(s.id, "torque_enable", 1)
        except DynamixelError as exc:
            s.last_problem = f"recovery failed: {exc}"
            return False
        s.recoveries += 1
        log.warning("%s (id %d): torque re-enabled after %s alarm (recovery %d of %d)", s.name, s.id,
                    " and ".join(error_names(s.alarm)), s.recoveries, self.faults["max_recoveries"])
        s.alarm = 0
        s.alarm_cleared_at = None
        s.torque_off = False
        s.error = 0
        return True

    @staticmethod
    def _clamped(s: ServoState, units: int) -> int:
        cw, ccw = s.spec.limit_units()
        return max(cw, min(ccw, units))

    def _stop_everything(self, reason: str) -> None:
        if self._running is not None:
            self._fail_running(reason)
        if self._pending is not None:
            pid, p = self._pending
            self.events.append(ArmEvent(pid, p.primitive, p.parameter, FAILED, reason))
            self._pending = None
        hold = {s.id: self._clamped(s, s.position) for s in self.servos.values() if s.present and not s.is_wheel and not s.alarm}
        try:
            if hold:
                self.bus.sync_write("goal_position", hold)
        except DynamixelError as exc:
            log.error("could not hold the joints: %s", exc)
        self._twist = (0.0, 0.0)
        self._twist_at = None
        self.stop_wheels()

    def stop_wheels(self) -> None:
        ids = {self.servos[w.name].id: 0 for w in self.robot.wheels if self.servos[w.name].present}
        if ids:
            self.bus.sync_write("moving_speed", ids)
            for w in self.robot.wheels:
                self._wheel_command[w.name] = 0
            self._wheels_written()

    # -- arm actions ------------------------------------------------------------------------------

    def _fail_running(self, reason: str) -> None:
        r = self._running
        if r is None:
            return
        self.events.append(ArmEvent(r.request_id, r.plan.primitive, r.plan.parameter, FAILED, reason))
        log.warning("%s %s (action %d) failed: %s", r.plan.primitive, r.plan.parameter, r.request_id, reason)
        self._running = None

    def _advance_action(self, now: float) -> None:
        if self._pending is not None:
            pid, p = self._pending
            self._pending = None
            if self._running is not None:
                self._fail_running(f"superseded by action {pid}")
            if p.primitive == "home":
                self._manual_recovery(now)
            for name in sorted(p.joints):
                if not self.servos[name].present:
                    # Worth a ping now rather than at the next reprobe: a servo that missed a
                    # few replies in a burst (a stalled host, a glitch on the bus) often answers.
                    self._probe(self.servos[name], now)
            problem = self._unavailable(p)
            if problem:
                self.events.append(ArmEvent(pid, p.primitive, p.parameter, FAILED, problem))
                return
            self._running = _Running(pid, p)
            self.events.append(ArmEvent(pid, p.primitive, p.parameter, STARTED))
            self._start_phase(0, now)
            return
        r = self._running
        if r is None:
            return
        problem = self._unavailable(r.plan)
        if problem:
            self._fail_running(problem)
            return
        phase = r.plan.phases[r.index]
        if r.arrived_at is None:
            if self._arrived(phase):
                r.arrived_at = now
            elif now > r.deadline:
                worst = max(phase.goals, key=lambda j: abs(self.joint_angle(j) - phase.goals[j]))
                self._fail_running(
                    f"{worst} did not reach {phase.goals[worst]:.2f} rad in the {phase.name} phase within "
                    f"{r.deadline - r.phase_started:.1f} s (at {self.joint_angle(worst):.2f} rad)"
                )
                return
        if r.arrived_at is not None and now - r.arrived_at >= phase.hold:
            if r.index + 1 < len(r.plan.phases):
                self._start_phase(r.index + 1, now)
            else:
                self.events.append(ArmEvent(r.request_id, r.plan.primitive, r.plan.parameter, DONE))
                self._running = None

    def _manual_recovery(self, now: float) -> None:
        """A home action is the operator's way to re-enable servos whose alarm condition is gone."""
        for s in self.servos.values():
            if s.present and s.alarm and not s.error & ERR_OVERHEATING:
                s.recoveries = 0
                s.gave_up = False
                self._recover(s, now)

    def _unavailable(self, p: Plan) -> str:
        for name in sorted(p.joints):
            s = self.servos[name]
            if not s.present:
                return f"servo {name} (id {s.id}) is not answering"
            if s.alarm or s.torque_off:
                return f"servo {name} (id {s.id}) is off after a {' and '.join(error_names(s.alarm)) or 'fault'} alarm"
        return ""

    def _start_phase(self, index: int, now: float) -> None:
        r = self._running
        assert r is not None
        phase = r.plan.phases[index]
        r.index, r.phase_started, r.arrived_at = index, now, None
        values = {}
        duration = 0.0
        for joint, goal in phase.goals.items():
            spec = self.robot.joint(joint)
            goal = spec.clamp(goal)
            speed = phase.speeds[joint]
            values[spec.id] = (spec.to_units(goal), speed_to_units(speed))
            duration = max(duration, abs(goal - self.joint_angle(joint)) / speed)
        r.deadline = now + duration * 1.2 + self.faults["action_timeout_margin"]
        try:
            self.bus.sync_write(("goal_position", "moving_speed"), values)
        except DynamixelError as exc:
            self._fail_running(str(exc))

    def _arrived(self, phase: Phase) -> bool:
        for joint, goal in phase.goals.items():
            s = self.servos[joint]
            if abs(self.joint_angle(joint) - self.robot.joint(joint).clamp(goal)) > self.tolerance or s.moving:
                return False
        return True

    # -- wheels and odometry ----------------------------------------------------------------------

    def _drive(self, now: float) -> None:
        linear, angular = self._twist
        if self._twist_at is not None and now - self._twist_at > self.robot.cmd_vel_timeout:
            if linear or angular:
                log.warning("no cmd_vel for %.2f s: stopping the wheels", now - self._twist_at)
                self.timed_out_twists += 1
            self._twist = (0.0, 0.0)
            self._twist_at = None
            linear = angular = 0.0
        lame = [w.name for w in self.robot.wheels if not self._wheel_ok(self.servos[w.name])]
        if lame and (linear or angular):
            # One wheel alone would spin the robot on the spot: drive both or neither.
            if not self._lame_warned:
                log.error("not driving: %s unavailable (%s)", ", ".join(lame),
                          "; ".join(self.servos[n].last_problem or "no status packet" for n in lame))
                self._lame_warned = True
            self.refused_twists += 1
            linear = angular = 0.0
        elif not lame:
            self._lame_warned = False
        left, right = self.geometry.wheel_speeds(linear, angular)
        commands: dict[int, int] = {}
        for w, speed in zip(self.robot.wheels, (left, right)):
            s = self.servos[w.name]
            if not s.present or s.alarm:
                continue
            units = direction_bit_from_signed(round(w.direction * speed / self.geometry.max_speed * 1023))
            if self._wheel_command.get(w.name) != units:
                commands[s.id] = units
                self._wheel_command[w.name] = units
        if commands:
            try:
                self.bus.sync_write("moving_speed", commands)
            except DynamixelError as exc:
                log.error("wheel command failed: %s", exc)
                for w in self.robot.wheels:  # not sent: resend next cycle, odometry unchanged
                    if self.servos[w.name].id in commands:
                        self._wheel_command.pop(w.name, None)
                return
            self._wheels_written()

    def _wheel_ok(self, s: ServoState) -> bool:
        # A wheel that missed even its last reply is not trusted to drive: a few cycles of the
        # other wheel alone would already turn the robot.
        return s.present and not s.alarm and self.bus.stat(s.id).consecutive_failures == 0

    def wheel_speed(self, name: str) -> float:
        """Measured wheel speed (rad/s, + forward) from present speed (wheel mode: output fraction)."""
        s = self.servos[name]
        if not s.present:
            return 0.0
        return s.spec.direction * signed_from_direction_bit(s.speed) / 1023.0 * self.geometry.max_speed

    def _commanded_speed(self, name: str) -> float:
        """The wheel speed (rad/s, + forward) last written to wheel ``name``."""
        units = self._wheel_command.get(name, 0)
        spec = self.servos[name].spec
        return spec.direction * signed_from_direction_bit(units) / 1023.0 * self.geometry.max_speed

    def _wheels_written(self) -> None:
        """Wheel speeds changed just now: close the odometry interval at the write's time."""
        t = self.clock() if self.clock is not None else (self._last_tick or 0.0)
        self._integrate_until(t)
        self._odom_speeds = tuple(self._commanded_speed(w.name) for w in self.robot.wheels)

    def _reconcile_wheels(self, now: float) -> None:
        """Trust a wheel's command for the cycle just ended only if its reading agrees.

        A wheel read this cycle whose present speed differs from the speed it was told
        (stalled, alarm, a command that never arrived) turned at the measured speed; a wheel
        that no longer answers at all is taken as stopped. A reply merely missed this cycle keeps
        the command: the servo most likely did what it was told.
        """
        if len(self._odom_speeds) != len(self.robot.wheels):
            return
        speeds = list(self._odom_speeds)
        for i, w in enumerate(self.robot.wheels):
            s = self.servos[w.name]
            if not s.present or s.alarm:
                speeds[i] = 0.0
            elif s.updated == now and abs(self.wheel_speed(w.name) - speeds[i]) > WHEEL_SPEED_TOLERANCE:
                speeds[i] = self.wheel_speed(w.name)
        self._odom_speeds = tuple(speeds)

    def _integrate_until(self, t: float) -> None:
        """Dead reckoning up to ``t`` from the wheel speeds in force since the last interval.

        The speeds are the commanded ones, each from the moment it was written: in wheel mode an
        AX-12 turns at what it was told (its present speed echoes the command), and integrating
        speeds read at the next cycle over the cycle before drifts by speed x bus latency at
        every start and stop, which under load added up to decimetres within a minute.
        """
        if len(self.robot.wheels) != 2:
            return
        if self._odom_at is None or t < self._odom_at:
            self._odom_at = t if self._odom_at is None else self._odom_at
            return
        dt = t - self._odom_at
        self._odom_at = t
        left, right = self._odom_speeds or (0.0, 0.0)
        for w, v in zip(self.robot.wheels, (left, right)):
            self.wheel_angle[w.name] += v * dt
        self.odometry.update(left, right, dt)

    # -- views --------------------------------------------------------------------------------------

    def joint_angle(self, name: str) -> float:
        s = self.servos[name]
        return s.spec.to_angle(s.position)

    def joint_state(self) -> tuple[list[str], list[float], list[float], list[float]]:
        """(names, positions rad, velocities rad/s, efforts N m) of answering joints and wheels."""
        names, pos, vel, eff = [], [], [], []
        for s in self.servos.values():
            if not s.present or s.updated < 0:
                continue
            names.append(s.name)
            if s.is_wheel:
                pos.append(self.wheel_angle[s.name])
                vel.append(self.wheel_speed(s.name))
                eff.append(s.spec.direction * load_to_fraction(s.load) * STALL_TORQUE_NM)
            else:
                pos.append(s.spec.to_angle(s.position))
                vel.append(s.spec.direction * present_speed_to_rad_s(s.speed))
                eff.append(s.spec.direction * load_to_fraction(s.load) * STALL_TORQUE_NM)
        return names, pos, vel, eff

    def diagnostics(self) -> list[ServoDiagnostic]:
        """One status per servo: level, a message a person can act on, and the numbers."""
        out = []
        for s in self.servos.values():
            st = self.bus.stat(s.id)
            if not s.present:
                level, message = 2, f"not answering: {s.last_problem or 'no status packet'}"
            elif s.alarm or s.torque_off:
                level, message = 2, f"torque off: {s.last_problem}"
            elif s.error:
                level, message = 1, "reports " + ", ".join(error_names(s.error))
            elif st.retries or st.failures:
                level, message = 1 if st.consecutive_failures else 0, f"ok ({st.retries} retries, {st.failures} failures so far)"
            else:
                level, message = 0, "ok"
            values = {
                "id": str(s.id),
                "mode": "wheel" if s.is_wheel else "joint",
                "position": f"{self.joint_angle(s.name):.4f}" if not s.is_wheel else f"{self.wheel_angle[s.name]:.4f}",
                "temperature_c": str(s.temperature),
                "voltage_v": f"{s.voltage / 10:.1f}",
                "load_percent": f"{100 * load_to_fraction(s.load):.1f}",
                "faults": ",".join(error_names(s.error)) or "none",
                "alarm": ",".join(error_names(s.alarm)) or "none",
                "torque": "off" if s.torque_off else "on",
                "recoveries": str(s.recoveries),
                "transactions": str(st.transactions),
                "timeouts": str(st.timeouts),
                "corrupt_replies": str(st.corrupt),
                "retries": str(st.retries),
                "failures": str(st.failures),
            }
            for fault, count in sorted(st.fault_counts.items()):
                values[f"fault_count_{fault}"] = str(count)
            out.append(ServoDiagnostic(
                name=f"{self.robot.name}/dynamixel/{s.name}",
                hardware_id=f"AX-12A id {s.id} on {self.bus.port.port_name}",
                level=level,
                message=message,
                values=values,
            ))
        return out

