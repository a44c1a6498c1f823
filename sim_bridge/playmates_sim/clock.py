"""The sim clock: fixed physics steps in sim time, paced against the wall at a real-time factor.

Everything physical (servo motion, wheel odometry, contacts, camera frames, audio blocks)
advances in whole steps of sim time, so the same commands give the same outcomes whatever the
real-time factor: the factor only decides how long the bridge sleeps between steps. A factor of
0 runs as fast as the machine allows (benchmarks), 1 is real time (a desk), above 1 is faster
than real time (CI).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from playmates_sim import SimError


@dataclass
class SimClock:
    """Sim time in integer nanoseconds, advanced in steps of ``step`` seconds."""

    rtf: float = 1.0
    step: float = 0.002
    start_ns: int = 0
    now_ns: int = field(init=False)
    _wall0: float | None = field(default=None, init=False)
    _sim0: int = field(default=0, init=False)
    behind_s: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        if not (self.rtf >= 0.0) or self.rtf > 1000.0:
            raise SimError(f"real-time factor {self.rtf} is out of range; use 0 (as fast as possible) or 0 < rtf <= 1000")
        if not (1e-5 <= self.step <= 0.1):
            raise SimError(f"sim step {self.step} s is out of range; use 1e-5 .. 0.1 s")
        self.step_ns = int(round(self.step * 1e9))
        self.now_ns = int(self.start_ns)

    @property
    def now(self) -> float:
        """Sim time in seconds."""
        return self.now_ns / 1e9

    def advance(self) -> int:
        """Move sim time on by one step; return the new time in ns."""
        self.now_ns += self.step_ns
        return self.now_ns

    def set_rtf(self, rtf: float) -> None:
        """Change the factor without a jump: pacing restarts from the present instant."""
        if not (rtf >= 0.0) or rtf > 1000.0:
            raise SimError(f"real-time factor {rtf} is out of range; use 0 or 0 < rtf <= 1000")
        self.rtf = rtf
        self._wall0 = None

    def resync(self) -> None:
        """Restart pacing from the present instant (after the loop was held)."""
        self._wall0 = None

    def pace(self) -> float:
        """Sleep until the wall catches up with sim time / rtf; return the seconds slept.

        When the bridge falls behind it does not try to catch up by running steps without
        sleeping for long: a lag of more than 0.25 s of wall time resets the pacing origin, so
        a stall (a loaded machine) slows the world down instead of making it race afterwards.
        """
        wall = time.perf_counter()
        if self._wall0 is None:
            self._wall0, self._sim0 = wall, self.now_ns
            return 0.0
        if self.rtf == 0.0:
            return 0.0
        target = self._wall0 + (self.now_ns - self._sim0) / 1e9 / self.rtf
        delay = target - wall
        if delay > 0:
            time.sleep(delay)
            return delay
        if delay < -0.25:
            self.behind_s += -delay
            self._wall0, self._sim0 = wall, self.now_ns
        return 0.0


class RateMeter:
    """Measures the sustained real-time factor: sim seconds advanced per wall second."""

    def __init__(self) -> None:
        self.reset(0)

    def reset(self, sim_ns: int) -> None:
        self._wall0 = time.perf_counter()
        self._sim0 = sim_ns

    def rtf(self, sim_ns: int) -> float:
        wall = time.perf_counter() - self._wall0
        return (sim_ns - self._sim0) / 1e9 / wall if wall > 0 else 0.0
