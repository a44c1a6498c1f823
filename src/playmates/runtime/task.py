"""rclpy.task.Future and Task: a result that executors wait for."""

from __future__ import annotations

import inspect
import threading
from collections.abc import Callable
from typing import Any


class Future:
    """A value that becomes available later (rclpy.task.Future)."""

    def __init__(self, *, executor: Any = None) -> None:
        self._state = "PENDING"
        self._result: Any = None
        self._exception: BaseException | None = None
        self._callbacks: list[Callable[[Future], None]] = []
        self._lock = threading.Lock()
        self._executor = executor

    def __await__(self) -> Any:
        while not self.done():
            yield
        return self.result()

    def cancel(self) -> None:
        with self._lock:
            if self._state == "PENDING":
                self._state = "CANCELLED"
        self._schedule_or_invoke_done_callbacks()

    def cancelled(self) -> bool:
        return self._state == "CANCELLED"

    def done(self) -> bool:
        return self._state in ("FINISHED", "CANCELLED")

    def result(self) -> Any:
        if self._exception is not None:
            raise self._exception
        return self._result

    def exception(self) -> BaseException | None:
        return self._exception

    def set_result(self, result: Any) -> None:
        with self._lock:
            self._result = result
            self._state = "FINISHED"
        self._schedule_or_invoke_done_callbacks()

    def set_exception(self, exception: BaseException) -> None:
        with self._lock:
            self._exception = exception
            self._state = "FINISHED"
        self._schedule_or_invoke_done_callbacks()

    def _schedule_or_invoke_done_callbacks(self) -> None:
        callbacks, self._callbacks = self._callbacks, []
        for cb in callbacks:
            cb(self)

    def add_done_callback(self, callback: Callable[[Future], None]) -> None:
        invoke = False
        with self._lock:
            if self.done():
                invoke = True
            else:
                self._callbacks.append(callback)
        if invoke:
            callback(self)


class Task(Future):
    """A callable (or coroutine function) run by an executor; its return value is the result."""

    def __init__(self, handler: Callable[..., Any], args: tuple[Any, ...] = (), kwargs: dict[str, Any] | None = None, executor: Any = None) -> None:
        super().__init__(executor=executor)
        self._handler: Any = handler
        self._args = args
        self._kwargs = kwargs or {}
        self._coro: Any = None

    def __call__(self) -> None:
        """Run one step; a coroutine yields back to the executor at every ``await`` of a Future."""
        if self.done():
            return
        try:
            if self._coro is None:
                out = self._handler(*self._args, **self._kwargs)
                if inspect.iscoroutine(out):
                    self._coro = out
                else:
                    self.set_result(out)
                    return
            try:
                self._coro.send(None)
            except StopIteration as stop:
                self.set_result(stop.value)
        except Exception as exc:  # noqa: BLE001  (a task's failure is its result, as in rclpy)
            self.set_exception(exc)
