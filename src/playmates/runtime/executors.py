"""rclpy.executors: callbacks run in the spinning thread, woken by DDS data or a timer deadline.

The executor blocks in a Cyclone WaitSet (one ReadCondition per subscription plus the
context's GuardCondition), with the wait bounded by the nearest wall-clock timer deadline, so
it neither polls nor runs Python in Cyclone's threads. The wait is cut into slices of
``SIGNAL_SLICE`` seconds only so that Ctrl-C (delivered to Python between C calls) is seen
promptly; an idle node wakes a few times a second and does nothing else.

MultiThreadedExecutor shares the implementation: callbacks run one at a time in the spinning
thread. That satisfies every callback group's guarantees and is all the project's nodes need.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Generator
from typing import Any

from cyclonedds.core import DDSException, WaitSet

from playmates.runtime import context as context_mod
from playmates.runtime import messages
from playmates.runtime.errors import DdsRuntimeError, NotInitializedException
from playmates.runtime.node import Node
from playmates.runtime.rcutils_logger import RcutilsLogger
from playmates.runtime.task import Future, Task

SIGNAL_SLICE = 0.25
_TAKE_BATCH = 64


class ExternalShutdownException(Exception):
    """The context was shut down while the executor was spinning (rclpy name)."""


class ShutdownException(Exception):
    """The executor was shut down (rclpy name)."""


class TimeoutException(Exception):
    """rclpy name, kept for imports."""


class Executor:
    """Runs the callbacks of the nodes added to it (rclpy.executors.Executor)."""

    def __init__(self, *, context: context_mod.Context | None = None) -> None:
        self._context = context_mod.get_default_context() if context is None else context
        self._nodes: list[Node] = []
        self._nodes_lock = threading.RLock()
        self._tasks: list[Task] = []
        self._tasks_lock = threading.Lock()
        self._is_shutdown = False
        self._waitset: WaitSet | None = None
        self._attached: dict[int, Any] = {}
        self._generation_seen: dict[int, int] = {}
        self._log = RcutilsLogger("executor")

    @property
    def context(self) -> context_mod.Context:
        return self._context

    def create_task(self, callback: Callable[..., Any], *args: Any, **kwargs: Any) -> Task:
        task = Task(callback, args, kwargs, executor=self)
        with self._tasks_lock:
            self._tasks.append(task)
        self.wake()
        return task

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        self._is_shutdown = True
        with self._nodes_lock:
            for node in list(self._nodes):
                self.remove_node(node)
        self.wake()
        return True

    def add_node(self, node: Node) -> bool:
        with self._nodes_lock:
            if node in self._nodes:
                return False
            self._nodes.append(node)
            node._executor = self
        self.wake()
        return True

    def remove_node(self, node: Node) -> None:
        with self._nodes_lock:
            if node in self._nodes:
                self._nodes.remove(node)
                if node._executor is self:
                    node._executor = None
        self.wake()

    def wake(self) -> None:
        self._context.wake()

    def get_nodes(self) -> list[Node]:
        with self._nodes_lock:
            return list(self._nodes)

    def can_execute(self, entity: Any) -> bool:
        return True

    # ------------------------------------------------------------------ spinning
    def spin(self) -> None:
        while self._context.ok() and not self._is_shutdown:
            self.spin_once()

    def spin_until_future_complete(self, future: Future, timeout_sec: float | None = None) -> None:
        future.add_done_callback(lambda _f: self.wake())
        if timeout_sec is None or timeout_sec < 0:
            while self._context.ok() and not future.done() and not self._is_shutdown:
                self.spin_once_until_future_complete(future, None)
            return
        deadline = time.monotonic() + timeout_sec
        while self._context.ok() and not future.done() and not self._is_shutdown:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return
            self.spin_once_until_future_complete(future, remaining)

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Wait for work (at most ``timeout_sec``; None waits until there is some) and do it.

        One call runs everything that is ready at that moment (rclpy runs one callback; running
        the whole ready set keeps latency low and never starves a topic).
        """
        if self._context.ok() is False:
            self._context.teardown()  # deferred by a signal handler; nothing runs callbacks now
            raise ExternalShutdownException()
        deadline = None if timeout_sec is None or timeout_sec < 0 else time.monotonic() + timeout_sec
        while True:
            if self._run_ready():
                return
            if not self._context.ok():
                self._context.teardown()
                raise ExternalShutdownException()
            if self._is_shutdown:
                return
            wait = SIGNAL_SLICE
            timer_wait = self._next_timer_wait()
            if timer_wait is not None:
                wait = min(wait, timer_wait)
            if deadline is not None:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return
                wait = min(wait, remaining)
            self._wait(wait)
            if deadline is not None and time.monotonic() >= deadline:
                self._run_ready()
                return

    def spin_once_until_future_complete(self, future: Future, timeout_sec: float | None = None) -> None:
        future.add_done_callback(lambda _f: self.wake())
        self.spin_once(timeout_sec)

    def wait_for_ready_callbacks(self, *args: Any, **kwargs: Any) -> Generator[Any, None, None]:
        raise DdsRuntimeError("wait_for_ready_callbacks is internal to rclpy; use spin_once()")

    # ------------------------------------------------------------------ internals
    def _sync_waitset(self) -> WaitSet:
        if self._waitset is None:
            self._waitset = WaitSet(self._context.participant)
            self._waitset.attach(self._context.guard)
        wanted: dict[int, Any] = {}
        for node in self.get_nodes():
            for sub in node._subscriptions:
                reader = sub.handle
                if reader is not None and reader.condition is not None:
                    wanted[id(reader.condition)] = reader.condition
        for key in list(self._attached):
            if key not in wanted:
                try:
                    self._waitset.detach(self._attached[key])
                except Exception:  # noqa: BLE001  (entity already deleted with its reader)
                    pass
                del self._attached[key]
        for key, cond in wanted.items():
            if key not in self._attached:
                self._waitset.attach(cond)
                self._attached[key] = cond
        return self._waitset

    def _wait(self, seconds: float) -> None:
        if not self._context.ok():
            return
        try:
            waitset = self._sync_waitset()
            waitset.wait(max(0, int(seconds * 1e9)))
        except (DDSException, NotInitializedException):
            if self._context.ok():
                raise
            self._waitset = None  # deleted with the participant at shutdown
            self._attached.clear()
            return
        try:
            self._context.guard.set(False)
        except Exception:  # noqa: BLE001  (context shut down meanwhile)
            pass

    def _next_timer_wait(self) -> float | None:
        best: float | None = None
        for node in self.get_nodes():
            for timer in node._timers:
                w = timer._wall_timeout()
                if w is not None and (best is None or w < best):
                    best = w
        return best

    def _run_ready(self) -> bool:
        """Run every ready subscription, timer and task once; True if anything ran."""
        did = False
        ok = self._context.ok
        for node in self.get_nodes():
            for sub in list(node._subscriptions):
                if not ok():
                    return True  # shut down from a callback: run nothing more
                did |= self._take_and_dispatch(node, sub)
        for node in self.get_nodes():
            for timer in list(node._timers):
                if not ok():
                    return True
                if timer.is_ready():
                    timer._mark_called()
                    did = True
                    if timer.callback is not None:
                        self._call(node, f"timer of {node.get_fully_qualified_name()}", timer.callback)
        with self._tasks_lock:
            tasks, self._tasks = self._tasks, []
        for task in tasks:
            task()
            did = True
            if not task.done():
                with self._tasks_lock:
                    self._tasks.append(task)
        return did

    def _take_and_dispatch(self, node: Node, sub: Any) -> bool:
        reader = sub.handle
        if reader is None:
            return False
        samples = reader.take(_TAKE_BATCH)
        if not samples:
            return False
        typename = reader.typename
        for data, _info in samples:
            if sub.raw:
                msg: Any = data
            else:
                try:
                    msg = messages.deserialize(data, typename)
                except DdsRuntimeError as exc:
                    # A foreign or corrupt sample: rmw drops it too; say where it came from.
                    node.get_logger().error(f"dropped a sample on {sub.topic}: {exc}")
                    continue
            self._call(node, f"subscription callback of {sub.topic}", sub.callback, msg)
            if sub.handle is None or not self._context.ok():
                break
        return True

    def _call(self, node: Node, what: str, fn: Callable[..., Any], *args: Any) -> None:
        try:
            fn(*args)
        except (KeyboardInterrupt, SystemExit, ExternalShutdownException):
            raise
        except BaseException as exc:
            # rclpy lets a callback's exception end spin(); we do too, after naming the callback.
            node.get_logger().error(f"{what} raised {type(exc).__name__}: {exc}")
            raise


class SingleThreadedExecutor(Executor):
    """Runs callbacks in the thread that calls spin()."""

    def __init__(self, *, context: context_mod.Context | None = None) -> None:
        super().__init__(context=context)

    def spin_once(self, timeout_sec: float | None = None) -> None:
        super().spin_once(timeout_sec)

    def spin_once_until_future_complete(self, future: Future, timeout_sec: float | None = None) -> None:
        super().spin_once_until_future_complete(future, timeout_sec)


class MultiThreadedExecutor(Executor):
    """rclpy's name; runs callbacks one at a time in the spinning thread (see module doc)."""

    def __init__(self, num_threads: int | None = None, *, context: context_mod.Context | None = None) -> None:
        super().__init__(context=context)
        self._num_threads = num_threads or 1

    def spin_once(self, timeout_sec: float | None = None) -> None:
        super().spin_once(timeout_sec)

    def spin_once_until_future_complete(self, future: Future, timeout_sec: float | None = None) -> None:
        super().spin_once_until_future_complete(future, timeout_sec)
