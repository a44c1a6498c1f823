"""rclpy.timer.Timer: periodic callbacks on a clock (the node's ROS clock follows sim time)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from playmates.runtime.clock import Clock


class Timer:
    """Calls ``callback`` every ``timer_period_ns`` of ``clock`` time, from the executor."""

    def __init__(self, callback: Callable[[], Any] | None, callback_group: Any, timer_period_ns: int, clock: Clock, *, context: Any = None, autostart: bool = True) -> None:
        self.callback = callback
        self.callback_group = callback_group
        self._clock = clock
        self._context = context
        self._period = int(timer_period_ns)
        self._canceled = not autostart
        self._destroyed = False
        now = self._now()
        self._last_call = now
        self._next_call = now + self._period

    def _now(self) -> int:
        return self._clock.now().nanoseconds

    @property
    def handle(self) -> Timer:
        return self

    def destroy(self) -> None:
        self._destroyed = True
        self._canceled = True

    @property
    def clock(self) -> Clock:
        return self._clock

    @property
    def timer_period_ns(self) -> int:
        return self._period

    @timer_period_ns.setter
    def timer_period_ns(self, value: int) -> None:
        self._period = int(value)
        self.reset()

    def is_ready(self) -> bool:
        if self._canceled:
            return False
        now = self._now()
        if now < self._last_call:
            # The clock jumped back (a bag looping, the simulator restarting): start over.
            self._last_call = now
            self._next_call = now + self._period
            return False
        return now >= self._next_call

    def is_canceled(self) -> bool:
        return self._canceled

    def cancel(self) -> None:
        self._canceled = True

    def reset(self) -> None:
        self._canceled = self._destroyed
        now = self._now()
        self._last_call = now
        self._next_call = now + self._period
        if self._context is not None:
            self._context.wake()

    def time_since_last_call(self) -> int:
        return self._now() - self._last_call

    def time_until_next_call(self) -> int | None:
        if self._canceled:
            return None
        return self._next_call - self._now()

    def _mark_called(self) -> None:
        now = self._now()
        self._last_call = now
        self._next_call += self._period
        if self._period <= 0:
            self._next_call = now
        elif self._next_call <= now:
            # Behind by more than a period: skip the missed calls but keep the phase (like rcl).
            self._next_call += ((now - self._next_call) // self._period + 1) * self._period

    def _wall_timeout(self) -> float | None:
        """Seconds until due on the wall clock, or None when the clock is driven by /clock."""
        if self._canceled:
            return None
        if getattr(self._clock, "ros_time_is_active", False):
            return None
        return max(0.0, (self._next_call - self._now()) / 1e9)


class Rate:
    """rclpy.timer.Rate: sleep() until the next period of a clock."""

    def __init__(self, timer: Timer, *, context: Any) -> None:
        self._timer = timer
        self._context = context
        self._timer.callback = None

    def destroy(self) -> None:
        self._timer.destroy()

    def sleep(self) -> None:
        from playmates.runtime.time import Time

        target = Time(nanoseconds=self._timer._next_call, clock_type=self._timer.clock.clock_type)
        self._timer.clock.sleep_until(target, self._context)
        self._timer._mark_called()
