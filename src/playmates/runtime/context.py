"""rclpy.context.Context: one DDS participant per context, its arguments and its shutdown.

The participant is created when the first node needs it (as rmw does), so ``init()`` alone
takes no Cyclone participant index. Shutdown wakes every executor waiting on the context.
"""

from __future__ import annotations

import atexit
import os
import signal
import threading
import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from playmates.runtime import arguments as arguments_mod
from playmates.runtime.errors import DdsRuntimeError

if TYPE_CHECKING:
    from cyclonedds.core import GuardCondition
    from cyclonedds.domain import DomainParticipant

    from playmates.runtime.dds import TopicCache
    from playmates.runtime.graph import Graph


def domain_id_from_env() -> int:
    text = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        raise DdsRuntimeError(f"ROS_DOMAIN_ID={text!r} is not a number; use 0..232 (or unset it for 0)") from None
    if not 0 <= value <= 232:
        raise DdsRuntimeError(f"ROS_DOMAIN_ID={value} is out of range; use 0..232")
    return value


class Context:
    """The state of one rclpy.init(): arguments, the participant, shutdown callbacks."""

    def __init__(self) -> None:
        self._lock = threading.RLock()
        self._ok = False
        self._domain_id = 0
        self._args = arguments_mod.RosArguments()
        self._participant: DomainParticipant | None = None
        self._topics: TopicCache | None = None
        self._guard: GuardCondition | None = None
        self._graph: Graph | None = None
        self._callbacks: list[Callable[[], None]] = []
        self._wake_callbacks: weakref.WeakSet[Any] = weakref.WeakSet()

    # ------------------------------------------------------------------ rclpy's Context API
    def init(self, args: list[str] | None = None, *, initialize_logging: bool = True, domain_id: int | None = None) -> None:
        with self._lock:
            if self._ok:
                raise RuntimeError("Context.init() must only be called once")
            import sys

            # rclpy reads sys.argv when no args are given.
            self._args = arguments_mod.parse(sys.argv if args is None else args)
            self._domain_id = domain_id_from_env() if domain_id is None else int(domain_id)
            if self._args.default_log_level is not None:
                from playmates.runtime import rcutils_logger

                rcutils_logger.set_default_level(self._args.default_log_level)
            from playmates.runtime import rcutils_logger

            for name, level in self._args.log_levels.items():
                rcutils_logger.set_logger_level(name, level)
            self._ok = True

    def ok(self) -> bool:
        return self._ok

    def shutdown(self, *, defer_teardown: bool = False) -> None:
        """Shut down: ok() turns False, waiting executors wake, DDS entities are deleted.

        From a signal handler the deletion is deferred (``defer_teardown``): the handler runs
        between two bytecodes of whatever the main thread was doing, maybe halfway through a
        callback that is about to publish; the executor (or interpreter exit) tears down later.
        """
        with self._lock:
            if not self._ok:
                raise RuntimeError("Context must be initialized before it can be shutdown")
            self._ok = False
            callbacks, self._callbacks = self._callbacks, []
        for cb in callbacks:
            cb()
        self.wake()
        if not defer_teardown:
            self.teardown()

    def teardown(self) -> None:
        """Delete this context's DDS participant and everything in it (idempotent)."""
        with self._lock:
            if self._ok:
                return
            if self._graph is not None:
                self._graph.close()
            participant = self._participant
            if participant is not None:
                # Delete the participant (and with it, in C, every entity of this context) now and
                # in this order, instead of leaving it to Python's garbage collector, which may
                # finalize readers, conditions and participants of a reference cycle in any order.
                # Peers see our readers and writers disappear at once instead of after a lease.
                # Python objects still holding handles get errors, never dangling memory.
                from playmates.runtime.dds import delete_entity

                delete_entity(participant)
            self._participant = None
            self._topics = None
            self._guard = None
            self._graph = None

    def try_shutdown(self) -> None:
        with self._lock:
            if self._ok:
                self.shutdown()

    def on_shutdown(self, callback: Callable[[], None]) -> None:
        if not callable(callback):
            raise TypeError("callback should be a callable, got {}", type(callback))
        with self._lock:
            if not self._ok:
                callback()
            else:
                self._callbacks.append(callback)

    def get_domain_id(self) -> int:
        return self._domain_id

    @property
    def handle(self) -> Context:
        return self

    # ------------------------------------------------------------------ runtime internals
    @property
    def arguments(self) -> arguments_mod.RosArguments:
        return self._args

    def _require(self) -> None:
        if not self._ok:
            from playmates.runtime.errors import NotInitializedException

            raise NotInitializedException("creating DDS entities")

    @property
    def participant(self) -> DomainParticipant:
        with self._lock:
            self._require()
            if self._participant is None:
                from cyclonedds.core import GuardCondition

                from playmates.runtime import dds
                from playmates.runtime.graph import Graph

                self._participant = dds.create_participant(self._domain_id)
                self._topics = dds.TopicCache(self._participant)
                self._guard = GuardCondition(self._participant)
                self._graph = Graph(self._participant, self._topics)
            return self._participant

    @property
    def topics(self) -> TopicCache:
        self.participant  # noqa: B018  (creates it)
        assert self._topics is not None
        return self._topics

    @property
    def guard(self) -> GuardCondition:
        self.participant  # noqa: B018
        assert self._guard is not None
        return self._guard

    @property
    def graph(self) -> Graph:
        self.participant  # noqa: B018
        assert self._graph is not None
        return self._graph

    def wake(self) -> None:
        """Wake every executor waiting on this context (new entity, shutdown, wake())."""
        guard = self._guard
        if guard is not None:
            try:
                guard.set(True)
            except Exception:  # noqa: BLE001  (participant already gone at shutdown)
                pass


_default_context = Context()
_installed_handlers: dict[int, Any] = {}


def get_default_context() -> Context:
    return _default_context


def _shutdown_all() -> None:
    ctx = _default_context
    if ctx.ok():
        ctx.shutdown(defer_teardown=True)


@atexit.register
def _teardown_at_exit() -> None:
    _default_context.teardown()


def _on_sigint(signum: int, frame: Any) -> None:
    # rclpy shuts the contexts down, then lets Python raise KeyboardInterrupt.
    _shutdown_all()
    raise KeyboardInterrupt


def _on_sigterm(signum: int, frame: Any) -> None:
    # Spinning code then sees ExternalShutdownException and stops cleanly.
    _shutdown_all()


def install_signal_handlers() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for sig, handler in ((signal.SIGINT, _on_sigint), (signal.SIGTERM, _on_sigterm)):
        if sig in _installed_handlers:
            continue
        current = signal.getsignal(sig)
        if current in (signal.default_int_handler, signal.SIG_DFL, signal.SIG_IGN, None):
            _installed_handlers[sig] = current
            signal.signal(sig, handler)


def uninstall_signal_handlers() -> None:
    if threading.current_thread() is not threading.main_thread():
        return
    for sig, previous in list(_installed_handlers.items()):
        signal.signal(sig, previous)
        del _installed_handlers[sig]
