"""Playing a bag: serialized messages republished with their original timing.

Every message is due at ``t0 + (stamp - first_stamp) / rate`` on the monotonic clock and the
player waits for that instant, so timing errors do not add up over a long bag the way a sleep of
each inter-message gap would. ``/clock`` (rosgraph_msgs/Clock), when asked for, is interleaved on
the same schedule and carries the bag time of the moment. Pausing (rosbag2's ``--start-paused``
and pause key) stops that schedule: ``t0`` moves on by the time spent paused. Topics are chosen
as rosbag2 chooses them: ``--topics``, ``--regex``, then ``--exclude-regex``/``--exclude-topics``.
"""

from __future__ import annotations

import logging
import re
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from builtin_interfaces.msg import Time
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from playmates.bag.errors import BagError
from playmates.bag.qos import describe, playback_profile
from playmates.bag.reader import BagReader
from playmates.bag.recorder import absolute
from playmates.tools.errors import ToolError
from playmates.tools.interfaces import get_message

log = logging.getLogger("playmates.bag")

_S = 1_000_000_000


def parse_remaps(items: Sequence[str]) -> dict[str, str]:
    """``["/a:=/b"]`` -> ``{"/a": "/b"}``; BagError on a malformed item."""
    remaps: dict[str, str] = {}
    for item in items:
        source, sep, target = item.partition(":=")
        if not sep or not source or not target:
            raise BagError(f"--remap {item!r} is not FROM:=TO (e.g. /jimmy/blobs:=/replay/blobs)")
        remaps[absolute(source)] = absolute(target)
    return remaps


@dataclass
class _Output:
    topic: str
    typename: str
    publisher: Any
    count: int = 0


class Player:
    """Publishes a bag's messages through a node's publishers."""

    def __init__(
        self,
        node: Any,
        bag: BagReader,
        *,
        rate: float = 1.0,
        topics: Sequence[str] | None = None,
        remaps: Mapping[str, str] | None = None,
        loop: bool = False,
        clock_hz: float | None = None,
        start_offset: float = 0.0,
        on_message: Callable[[str], None] | None = None,
        regex: str = "",
        exclude_regex: str = "",
        exclude_topics: Sequence[str] = (),
        playback_duration: float | None = None,
        playback_until_ns: int | None = None,
        start_paused: bool = False,
        delay: float = 0.0,
    ) -> None:
        if not rate > 0:
            raise BagError(f"--rate {rate} must be greater than 0")
        if clock_hz is not None and not clock_hz > 0:
            raise BagError(f"--clock {clock_hz} Hz must be greater than 0")
        if start_offset < 0:
            raise BagError(f"--start-offset {start_offset} must not be negative")
        if delay < 0:
            raise BagError(f"--delay {delay} must not be negative")
        self.node = node
        self.bag = bag
        self.rate = rate
        self.loop = loop
        self.clock_hz = clock_hz
        self.on_message = on_message
        self.delay = delay
        info = bag.info
        self.start_ns = info.start_ns + int(start_offset * _S)
        if info.message_count and self.start_ns > info.end_ns:
            raise BagError(
                f"--start-offset {start_offset} s is past the end of {info.path} ({info.duration_ns / _S:.3f} s long)"
            )
        # rosbag2: the later of --playback-duration and --playback-until-* ends the playback.
        ends = []
        if playback_duration is not None:
            ends.append(self.start_ns + int(playback_duration * _S))
        if playback_until_ns is not None:
            ends.append(playback_until_ns)
        self.end_ns = max(ends) if ends else None
        selected = [absolute(t) for t in topics] if topics else [t.name for t in info.topics]
        for name in selected:
            info.topic(name)  # BagError naming the topics the bag has
        patterns = {}
        for flag, text in (("--regex", regex), ("--exclude-regex", exclude_regex)):
            try:
                patterns[flag] = re.compile(text) if text else None
            except re.error as exc:
                raise BagError(f"{flag} {text!r} is not a regular expression: {exc}") from None
        if patterns["--regex"] is not None and not topics:
            selected = [name for name in selected if patterns["--regex"].search(name)]
        excluded = {absolute(t) for t in exclude_topics}
        if clock_hz:
            excluded.add("/clock")  # rosbag2: the bag's own /clock is not played with --clock
        selected = [name for name in selected if name not in excluded
                    and not (patterns["--exclude-regex"] and patterns["--exclude-regex"].search(name))]
        self.remaps = dict(remaps or {})
        unknown = [s for s in self.remaps if s not in selected]
        if unknown:
            raise BagError(
                f"--remap source(s) {', '.join(unknown)} are not among the played topics: {', '.join(selected)}"
            )
        self.outputs: dict[str, _Output] = {}
        self._selected = selected
        self._clock_pub: Any = None
        self.stopped = threading.Event()
        self._running = threading.Event()
        if not start_paused:
            self._running.set()
        self._paused_at: float | None = time.monotonic() if start_paused else None
        self._anchor = 0.0

    def open(self) -> None:
        """Create one publisher per played topic with the QoS its publishers had when recorded."""
        for name in self._selected:
            topic = self.bag.info.topic(name)
            if topic.serialization_format != "cdr":
                log.warning("skipping %s: serialization %r is not cdr", name, topic.serialization_format)
                continue
            try:
                msg_type = get_message(topic.type)
            except ToolError as exc:
                log.warning("skipping %s: %s", name, exc)
                continue
            profile = playback_profile(topic.offered_qos_profiles)
            target = self.remaps.get(name, name)
            publisher = self.node.create_publisher(msg_type, target, profile)
            self.outputs[name] = _Output(target, topic.type, publisher)
            log.info("playing %s%s (%s) with QoS %s", name, f" as {target}" if target != name else "", topic.type,
                     describe(profile))
        if not self.outputs:
            raise BagError(f"{self.bag.info.path}: none of the selected topics can be played")
        if self.clock_hz:
            # RELIABLE matches both rclpy's best-effort clock subscription and reliable ones.
            clock_qos = QoSProfile(
                history=HistoryPolicy.KEEP_LAST,
                depth=1,
                reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.VOLATILE,
            )
            self._clock_pub = self.node.create_publisher(Clock, "/clock", clock_qos)

    @property
    def message_count(self) -> int:
        """Messages published so far."""
        return sum(o.count for o in self.outputs.values())

    def stop(self) -> None:
        """Ask :meth:`play` to return (from a signal handler or another thread)."""
        self.stopped.set()
        self._running.set()

    @property
    def paused(self) -> bool:
        return not self._running.is_set()

    def toggle_paused(self) -> None:
        """Pause or resume (rosbag2's SPACE key); the schedule resumes where it stopped."""
        if self._running.is_set():
            self._paused_at = time.monotonic()
            self._running.clear()
            log.info("Pausing play.")
        else:
            if self._paused_at is not None:
                self._anchor += time.monotonic() - self._paused_at
                self._paused_at = None
            self._running.set()
            log.info("Resuming play.")

    def _publish_clock(self, bag_ns: int) -> None:
        sec, nanosec = divmod(max(bag_ns, 0), _S)
        self._clock_pub.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))

    def _wait_until(self, due_offset: float, clock_next: float | None) -> float | None:
        """Sleep until ``anchor + due_offset`` (monotonic), publishing /clock ticks on the way."""
        while not self.stopped.is_set():
            if not self._running.is_set():
                self._running.wait(0.1)
                continue
            now = time.monotonic()
            if clock_next is not None and now >= clock_next:
                self._publish_clock(self.start_ns + int((now - self._anchor) * self.rate * _S))
                clock_next += 1.0 / self.clock_hz  # type: ignore[operator]
                if clock_next < now:  # we fell behind (a stall): do not burst to catch up
                    clock_next = now + 1.0 / self.clock_hz  # type: ignore[operator]
                continue
            due = self._anchor + due_offset
            if now >= due:
                break
            wake = due if clock_next is None else min(due, clock_next)
            self.stopped.wait(max(0.0, min(wake - now, 0.1)))
        return clock_next

    def play(self) -> int:
        """Publish the selected messages on schedule; return how many were published."""
        topics = set(self.outputs)
        while not self.stopped.is_set():
            if self.delay > 0:
                self.stopped.wait(self.delay)
            while not self._running.is_set() and not self.stopped.is_set():
                self._running.wait(0.1)  # --start-paused: nothing is due before the first resume
            self._anchor = time.monotonic()
            clock_next = self._anchor if self._clock_pub is not None else None
            for topic, stamp, data in self.bag.messages(topics, start_ns=self.start_ns):
                if self.end_ns is not None and stamp > self.end_ns:
                    break
                clock_next = self._wait_until((stamp - self.start_ns) / _S / self.rate, clock_next)
                if self.stopped.is_set():
                    break
                out = self.outputs[topic]
                out.publisher.publish(data)
                out.count += 1
                if self.on_message is not None:
                    self.on_message(topic)
            if not self.loop:
                break
        return self.message_count

    def close(self, ack_timeout: float = 2.0) -> None:
        """Give reliable subscribers a moment to take the last samples, then drop the publishers."""
        for out in self.outputs.values():
            waiter = getattr(out.publisher, "wait_for_all_acked", None)
            if waiter is not None and out.count:
                try:
                    waiter(Duration(seconds=ack_timeout))
                except Exception:  # noqa: BLE001 - best effort on the way out
                    pass
        for out in self.outputs.values():
            self.node.destroy_publisher(out.publisher)
        if self._clock_pub is not None:
            self.node.destroy_publisher(self._clock_pub)
