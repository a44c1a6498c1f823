"""rclpy.clock: Clock, ROSClock and ClockType; the ROS clock can follow /clock (sim time)."""

from __future__ import annotations

import enum
import threading
import time as _time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from playmates.runtime.errors import DdsRuntimeError

if TYPE_CHECKING:
    from playmates.runtime.duration import Duration
    from playmates.runtime.time import Time


class ClockType(enum.IntEnum):
    """rcl clock types (rclpy.clock_type.ClockType)."""

    UNINITIALIZED = 0
    ROS_TIME = 1
    SYSTEM_TIME = 2
    STEADY_TIME = 3


class JumpThreshold:
    """When a jump callback fires (rclpy.clock.JumpThreshold)."""

    def __init__(self, *, min_forward: Duration | None, min_backward: Duration | None, on_clock_change: bool = True) -> None:
        self.min_forward = min_forward
        self.min_backward = min_backward
        self.on_clock_change = on_clock_change


class JumpHandle:
    """Keeps a jump callback registered until unregister()."""

    def __init__(self, clock: Clock, threshold: JumpThreshold, pre: Callable[[], None] | None, post: Callable[[Any], None] | None) -> None:
        self.clock, self.threshold, self.pre, self.post = clock, threshold, pre, post

    def unregister(self) -> None:
        if self in self.clock._jump_handles:
            self.clock._jump_handles.remove(self)


class Clock:
    """A clock of one type; ``now()`` returns rclpy Time with that clock type."""

    def __new__(cls, *, clock_type: ClockType = ClockType.SYSTEM_TIME) -> Clock:
        if clock_type == ClockType.ROS_TIME and cls is Clock:
            cls = ROSClock
        return super().__new__(cls)

    def __init__(self, *, clock_type: ClockType = ClockType.SYSTEM_TIME) -> None:
        if not isinstance(clock_type, ClockType):
            raise TypeError("Clock type must be a ClockType enum")
        self._clock_type = clock_type
        self._jump_handles: list[JumpHandle] = []
        self._changed = threading.Condition()

    @property
    def clock_type(self) -> ClockType:
        return self._clock_type

    @property
    def handle(self) -> Clock:
        return self

    def __repr__(self) -> str:
        return f"Clock(clock_type={self._clock_type.name})"

    def _now_ns(self) -> int:
        if self._clock_type == ClockType.STEADY_TIME:
            return _time.monotonic_ns()
        return _time.time_ns()

    def now(self) -> Time:
        from playmates.runtime.time import Time

        return Time(nanoseconds=self._now_ns(), clock_type=self._clock_type)

    def create_jump_callback(self, threshold: JumpThreshold, *, pre_callback: Callable[[], None] | None = None, post_callback: Callable[[Any], None] | None = None) -> JumpHandle:
        handle = JumpHandle(self, threshold, pre_callback, post_callback)
        self._jump_handles.append(handle)
        return handle

    def sleep_until(self, until: Time, context: Any = None) -> bool:
        """Block until the clock reaches ``until``; False if the context shut down first."""
        from playmates.runtime import context as ctx_mod

        ctx = context or ctx_mod.get_default_context()
        if until.clock_type != self._clock_type:
            raise ValueError("Until time clock type does not match this clock's type")
        while ctx.ok():
            remaining = until.nanoseconds - self._now_ns()
            if remaining <= 0:
                return True
            with self._changed:
                self._changed.wait(min(remaining / 1e9, 0.1) if not self._follows_ros_time() else 0.1)
        return False

    def sleep_for(self, rel_time: Duration, context: Any = None) -> bool:
        return self.sleep_until(self.now() + rel_time, context)

    def _follows_ros_time(self) -> bool:
        return False


class ROSClock(Clock):
    """The ROS clock: system time, or the last /clock message while ros time is active."""

    def __init__(self, *, clock_type: ClockType = ClockType.ROS_TIME) -> None:
        # Clock(clock_type=ROS_TIME) builds a ROSClock, which Python then initializes with it.
        super().__init__(clock_type=ClockType.ROS_TIME)
        self._ros_time_active = False
        self._override_ns = 0

    @property
    def ros_time_is_active(self) -> bool:
        return self._ros_time_active

    def _set_ros_time_is_active(self, enabled: bool) -> None:
        self._ros_time_active = enabled
        with self._changed:
            self._changed.notify_all()

    def set_ros_time_override(self, time: Time) -> None:
        from playmates.runtime.time import Time

        if not isinstance(time, Time):
            raise DdsRuntimeError("set_ros_time_override needs an rclpy Time")
        self._override_ns = time.nanoseconds
        with self._changed:
            self._changed.notify_all()

    def _now_ns(self) -> int:
        if self._ros_time_active:
            return self._override_ns
        return _time.time_ns()

    def _follows_ros_time(self) -> bool:
        return self._ros_time_active
