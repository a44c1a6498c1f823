"""Fault injection: a schedule of faults in sim time, each logged when it fires.

A fault file (YAML) lists faults; each has a kind, the robot it hits, a start ``at`` and a
``duration`` in sim seconds (0 = one event), and for some kinds a probability or a level::

    faults:
      - {kind: dark_frames, robot: jimmy, at: 2.0, duration: 1.0}
      - {kind: drop_frames, robot: jimmy, at: 0.0, duration: 5.0, probability: 0.5}
      - {kind: camera_freeze, robot: jenny, at: 3.0, duration: 2.0}
      - {kind: audio_clipping, robot: jimmy, at: 1.0, duration: 1.0, gain: 8.0}
      - {kind: noise_burst, robot: jimmy, at: 1.0, duration: 0.3, level: -12.0}
      - {kind: servo_lost_reply, robot: jimmy, servo: 3, at: 0.0, duration: 10.0, probability: 0.2}
      - {kind: servo_corrupt_checksum, robot: jimmy, servo: 3, at: 0.0, duration: 1.0, probability: 1.0}
      - {kind: servo_overload, robot: jenny, servo: 5, at: 4.0}
      - {kind: servo_overheat, robot: jenny, servo: 5, at: 4.0}

The same faults can come from the command line as ``KIND:ROBOT[:key=value...]`` strings
(``dark_frames:jimmy:at=2:duration=1``). Camera and microphone faults are applied by
playmates_sim.camera and .microphone; servo faults are handed to the virtual servos.
"""

from __future__ import annotations

import logging
import math
import random
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from playmates_sim import SimError
from playmates_sim.layout import read_yaml

log = logging.getLogger("playmates_sim.faults")

CAMERA_KINDS = ("dark_frames", "drop_frames", "camera_freeze")
AUDIO_KINDS = ("audio_clipping", "noise_burst")
SERVO_KINDS = ("servo_lost_reply", "servo_corrupt_checksum", "servo_overload", "servo_overheat")
KINDS = CAMERA_KINDS + AUDIO_KINDS + SERVO_KINDS

_FIELDS = {"kind", "robot", "at", "duration", "probability", "gain", "level", "servo"}


@dataclass
class Fault:
    """One scheduled fault; ``fired`` counts the events it has caused."""

    kind: str
    robot: str
    at: float = 0.0
    duration: float = 0.0
    probability: float = 1.0
    gain: float = 8.0  # audio_clipping: amplification before the int16 clip
    level: float = -12.0  # noise_burst: dBFS of the burst
    servo: int | str | None = None  # servo faults: id or joint name
    fired: int = 0
    started: bool = field(default=False, repr=False)
    ended: bool = field(default=False, repr=False)

    def window(self, t: float) -> bool:
        """Whether sim time ``t`` lies in the fault's window (a zero duration is one instant)."""
        if self.duration <= 0.0:
            return t >= self.at and not self.ended
        return self.at <= t < self.at + self.duration

    def describe(self) -> str:
        extra = f" servo {self.servo}" if self.servo is not None else ""
        span = f"for {self.duration:g} s" if self.duration > 0 else "once"
        return f"{self.kind} on {self.robot}{extra} at {self.at:g} s {span}"


def _fault_from_mapping(raw: dict[str, Any], where: str, robots: tuple[str, ...]) -> Fault:
    if not isinstance(raw, dict):
        raise SimError(f"{where} must be a mapping with kind, robot, at, ...; got {raw!r}")
    unknown = set(raw) - _FIELDS
    if unknown:
        raise SimError(f"{where} has unknown keys {sorted(unknown)}; allowed: {', '.join(sorted(_FIELDS))}")
    kind = raw.get("kind")
    if kind not in KINDS:
        raise SimError(f"{where}.kind = {kind!r}; use one of {', '.join(KINDS)}")
    robot = raw.get("robot")
    if robot not in robots:
        raise SimError(f"{where}.robot = {robot!r}; use one of {', '.join(robots)}")
    kwargs: dict[str, Any] = {}
    for key in ("at", "duration", "probability", "gain", "level"):
        if key in raw:
            try:
                kwargs[key] = float(raw[key])
            except (TypeError, ValueError):
                raise SimError(f"{where}.{key} must be a number, got {raw[key]!r}") from None
            if not math.isfinite(kwargs[key]):
                raise SimError(f"{where}.{key} must be a finite number, got {raw[key]!r}")
    if kwargs.get("at", 0.0) < 0 or kwargs.get("duration", 0.0) < 0:
        raise SimError(f"{where}: at and duration must not be negative")
    if not 0.0 <= kwargs.get("probability", 1.0) <= 1.0:
        raise SimError(f"{where}.probability must lie in [0, 1]")
    if kind in SERVO_KINDS:
        if "servo" not in raw:
            raise SimError(f"{where}: a {kind} fault needs servo: <id or joint name>")
        servo = raw["servo"]
        if isinstance(servo, bool) or not isinstance(servo, (int, str)) or servo in ("", None):
            raise SimError(f"{where}.servo must be a servo id or a joint name, got {servo!r}")
        kwargs["servo"] = int(servo) if isinstance(servo, int) or str(servo).isdigit() else str(servo)
    return Fault(kind=kind, robot=robot, **kwargs)


def parse_spec(spec: str, robots: tuple[str, ...] = ("jimmy", "jenny")) -> Fault:
    """``KIND:ROBOT[:key=value...]`` -> Fault (the command-line form)."""
    parts = spec.split(":")
    if len(parts) < 2:
        raise SimError(f"fault {spec!r}: write KIND:ROBOT[:key=value...], e.g. dark_frames:jimmy:at=2:duration=1")
    raw: dict[str, Any] = {"kind": parts[0], "robot": parts[1]}
    for part in parts[2:]:
        key, sep, value = part.partition("=")
        if not sep:
            raise SimError(f"fault {spec!r}: {part!r} is not key=value")
        raw[key] = value
    return _fault_from_mapping(raw, f"fault {spec!r}", robots)


class FaultSchedule:
    """The faults of one run; asks answer "is a fault of this kind active now for this robot?"."""

    def __init__(self, faults: list[Fault] | None = None, seed: int = 0) -> None:
        self.faults = list(faults or [])
        self._rng = random.Random(seed)
        self.events: list[tuple[float, str]] = []  # (sim time, description) of every firing

    @classmethod
    def load(cls, path: str | Path, robots: tuple[str, ...] = ("jimmy", "jenny"), seed: int = 0) -> FaultSchedule:
        data = read_yaml(Path(path), "fault file")
        raw = data.get("faults")
        if not isinstance(raw, list):
            raise SimError(f"fault file {path}: needs a list under 'faults:'")
        return cls([_fault_from_mapping(f, f"fault file {path}: faults[{i}]", robots) for i, f in enumerate(raw)], seed)

    def add(self, fault: Fault) -> None:
        self.faults.append(fault)

    def for_robot(self, robot: str, kinds: tuple[str, ...]) -> list[Fault]:
        return [f for f in self.faults if f.robot == robot and f.kind in kinds]

    def fire(self, fault: Fault, t: float, detail: str = "") -> None:
        """Record and log one event caused by ``fault``."""
        fault.fired += 1
        if not fault.started:
            fault.started = True
            log.warning("fault fired at %.3f s: %s%s", t, fault.describe(), f" ({detail})" if detail else "")
        self.events.append((t, fault.kind + (f" {detail}" if detail else "")))
        if fault.duration <= 0.0:
            fault.ended = True

    def active(self, robot: str, kind: str, t: float) -> Fault | None:
        """The fault of ``kind`` hitting ``robot`` at sim time ``t`` (drawing its probability), if any.

        A caller that gets a fault back must apply it and call :meth:`fire`.
        """
        for fault in self.faults:
            if fault.robot != robot or fault.kind != kind or not fault.window(t):
                continue
            if fault.probability < 1.0 and self._rng.random() >= fault.probability:
                continue
            return fault
        return None

    def expire(self, t: float) -> None:
        """Log the end of faults whose window has passed."""
        for fault in self.faults:
            if fault.started and not fault.ended and fault.duration > 0 and t >= fault.at + fault.duration:
                fault.ended = True
                log.warning("fault ended at %.3f s: %s (%d events)", t, fault.describe(), fault.fired)
