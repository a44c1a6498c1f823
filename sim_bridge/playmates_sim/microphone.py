"""The virtual webcam microphone of one robot: room noise, servo whine, coin rattles, faults.

Blocks of ``block_size`` samples are due in *sim* time at the sample rate (hw/audio.yaml). A
block is the sum of: room noise (a long pre-drawn loop, read on continuously so it has no
seams), the whine of this robot's servos while any of them moves (pre-drawn loops at a few
speeds, faded in and out across a block so the gate does not click), and the coin rattle of
every sound-maker that sounded, attenuated 1/r with the distance from the object to this robot
(playmates_sim.audio_synth.distance_gain), so the robot that is closer hears it louder.
Audio faults are applied last: clipping amplifies the block into the int16 rails, a noise
burst adds loud white noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from playmates_sim import SimError
from playmates_sim import audio_synth as synth
from playmates_sim.faults import FaultSchedule
from playmates_sim.layout import hw_dir

#: Joint speeds (rad/s) at which whine loops are pre-drawn; the nearest one plays.
WHINE_SPEEDS = (1.0, 3.0, 6.0)
NOISE_LOOP_S = 7.3  # not a multiple of anything the detector does, so it never locks onto it


def audio_settings(path: Path | None = None) -> dict:
    """The microphone section of hw/audio.yaml (sample_rate, block_size, channels)."""
    path = path or hw_dir() / "audio.yaml"
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise SimError(f"cannot read the audio settings {path}: {exc}") from exc
    return dict(data.get("microphone", {}))


@dataclass
class _Sound:
    start: int  # sample index of the first sample
    samples: np.ndarray


@dataclass
class Chunk:
    """One published block: int16 PCM and the sim time of its first sample."""

    stamp_ns: int
    samples: np.ndarray
    sample_rate: int
    fault: str = ""


@dataclass
class VirtualMicrophone:
    """The microphone of ``robot``; call :meth:`sound` for rattles and :meth:`block` when due."""

    robot: str
    sample_rate: int = 16000
    block_size: int = 512
    noise_dbfs: float = -50.0
    whine_dbfs: float = -38.0
    rattle_dbfs: float = -20.0  # at the reference distance of distance_gain (0.2 m)
    faults: FaultSchedule = field(default_factory=FaultSchedule)
    seed: int = 0
    blocks: int = 0

    def __post_init__(self) -> None:
        if not 4000 <= self.sample_rate <= 96000:
            raise SimError(f"microphone sample_rate {self.sample_rate} Hz is out of range (4000..96000)")
        if not 16 <= self.block_size <= 16384:
            raise SimError(f"microphone block_size {self.block_size} is out of range (16..16384)")
        self.rng = np.random.default_rng(self.seed)
        self._noise = synth.room_noise(self.rng, self.sample_rate, NOISE_LOOP_S, self.noise_dbfs)
        self._whines = {
            s: synth.servo_whine(self.rng, self.sample_rate, 1.0, speed=s, level_dbfs=self.whine_dbfs)[
                int(0.03 * self.sample_rate) : -int(0.03 * self.sample_rate)
            ]
            for s in WHINE_SPEEDS
        }
        self._whine_gain = 0.0
        self._sounds: list[_Sound] = []
        self.next_index = 0  # first sample of the next block

    @property
    def block_s(self) -> float:
        return self.block_size / self.sample_rate

    def due(self, now_ns: int) -> bool:
        """Whether the next block has been fully 'recorded' by sim time ``now_ns``."""
        return (self.next_index + self.block_size) * 1_000_000_000 <= now_ns * self.sample_rate

    def sound(self, t: float, distance: float) -> None:
        """A sound-maker rattled at sim time ``t``, ``distance`` m from this microphone."""
        samples = synth.rattle(self.rng, self.sample_rate, self.rattle_dbfs) * synth.distance_gain(max(distance, 0.05))
        self._sounds.append(_Sound(int(round(t * self.sample_rate)), samples.astype(np.float32)))

    def block(self, servo_speed: float) -> Chunk:
        """The next block; ``servo_speed`` is the fastest joint speed of this robot (rad/s)."""
        n, start = self.block_size, self.next_index
        loop = len(self._noise)
        idx = (start + np.arange(n)) % loop
        out = self._noise[idx].astype(np.float32)
        target = 1.0 if abs(servo_speed) > 0.05 else 0.0
        if target or self._whine_gain:
            speed = min(WHINE_SPEEDS, key=lambda s: abs(s - abs(servo_speed)))
            whine = self._whines[speed]
            gain = np.linspace(self._whine_gain, target, n, dtype=np.float32)
            out += gain * whine[(start + np.arange(n)) % len(whine)]
            self._whine_gain = target
        keep = []
        for s in self._sounds:
            lo, hi = max(start, s.start), min(start + n, s.start + len(s.samples))
            if lo < hi:
                out[lo - start : hi - start] += s.samples[lo - s.start : hi - s.start]
            if s.start + len(s.samples) > start + n:
                keep.append(s)
        self._sounds = keep
        t = start / self.sample_rate
        label = ""
        self.faults.expire(t)
        if (fault := self.faults.active(self.robot, "noise_burst", t)) is not None:
            self.faults.fire(fault, t, f"{fault.level:g} dBFS")
            out += self.rng.normal(0.0, synth.db_to_rms(fault.level) * math.sqrt(2), n).astype(np.float32)
            label = "noise_burst"
        if (fault := self.faults.active(self.robot, "audio_clipping", t)) is not None:
            self.faults.fire(fault, t, f"gain {fault.gain:g}")
            out *= fault.gain
            label = "clipped"
        self.next_index += n
        self.blocks += 1
        stamp = start * 1_000_000_000 // self.sample_rate
        return Chunk(stamp, synth.to_int16(out), self.sample_rate, label)
