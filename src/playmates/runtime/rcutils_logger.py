"""rclpy.impl.rcutils_logger.RcutilsLogger: rcutils' console lines on stderr.

Lines look like rcutils' default ``[{severity}] [{time}] [{name}]: {message}`` with wall time as
``sec.nanosec``; ``RCUTILS_CONSOLE_OUTPUT_FORMAT`` is honoured like rcutils does. Levels are
hierarchical by dotted logger name (``--log-level jimmy.camera:=debug``).
"""

from __future__ import annotations

import enum
import inspect
import os
import sys
import threading
import time
from typing import Any


class LoggingSeverity(enum.IntEnum):
    """rclpy.logging.LoggingSeverity."""

    UNSET = 0
    DEBUG = 10
    INFO = 20
    WARN = 30
    ERROR = 40
    FATAL = 50


_NAMES = {10: "DEBUG", 20: "INFO", 30: "WARN", 40: "ERROR", 50: "FATAL"}
_levels: dict[str, int] = {}
_default_level = int(LoggingSeverity.INFO)
_lock = threading.Lock()
_call_state: dict[tuple[Any, ...], dict[str, Any]] = {}
_DEFAULT_FORMAT = "[{severity}] [{time}] [{name}]: {message}"


def set_default_level(level: int) -> None:
    global _default_level
    _default_level = int(level)


def set_logger_level(name: str, level: int) -> None:
    with _lock:
        if level == LoggingSeverity.UNSET:
            _levels.pop(name, None)
        else:
            _levels[name] = int(level)


def get_effective_level(name: str) -> int:
    parts = name.split(".") if name else []
    while parts:
        level = _levels.get(".".join(parts))
        if level is not None:
            return level
        parts.pop()
    return _default_level


def _format_line(severity: int, name: str, message: str, frame: Any) -> str:
    fmt = os.environ.get("RCUTILS_CONSOLE_OUTPUT_FORMAT") or _DEFAULT_FORMAT
    ns = time.time_ns()
    values = {
        "severity": _NAMES.get(severity, str(severity)),
        "time": f"{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}",
        "time_as_nanoseconds": str(ns),
        "name": name,
        "message": message,
        "function_name": frame.f_code.co_name if frame else "",
        "file_name": frame.f_code.co_filename if frame else "",
        "line_number": str(frame.f_lineno) if frame else "0",
        "date_time_with_ms": time.strftime("%Y-%m-%d %H:%M:%S") + f".{(ns // 1_000_000) % 1000:03d}",
    }
    try:
        return fmt.format(**values)
    except (KeyError, IndexError, ValueError):
        return _DEFAULT_FORMAT.format(**values)


class RcutilsLogger:
    """A named logger (rclpy.impl.rcutils_logger.RcutilsLogger)."""

    def __init__(self, name: str = "") -> None:
        self.name = name

    def get_child(self, name: str) -> RcutilsLogger:
        if not name:
            raise ValueError("Child logger name must not be empty.")
        return RcutilsLogger(f"{self.name}.{name}" if self.name else name)

    def set_level(self, level: int) -> None:
        set_logger_level(self.name, int(LoggingSeverity(level)))

    def get_effective_level(self) -> LoggingSeverity:
        return LoggingSeverity(get_effective_level(self.name))

    def is_enabled_for(self, severity: int) -> bool:
        return int(severity) >= get_effective_level(self.name)

    def log(self, message: Any, severity: int, **kwargs: Any) -> bool:
        severity = int(LoggingSeverity(severity))
        if not self.is_enabled_for(severity):
            return False
        frame = inspect.currentframe()
        caller = frame.f_back if frame else None
        # The public helpers (info(), warn(), ...) add one frame.
        if caller is not None and caller.f_code.co_filename == __file__:
            caller = caller.f_back
        if kwargs and not self._filters_pass(caller, kwargs):
            return False
        name = kwargs.get("name") or self.name
        line = _format_line(severity, name, str(message), caller)
        stream = sys.stderr
        try:
            stream.write(line + "\n")
            stream.flush()
        except (OSError, ValueError):  # stderr closed: nothing sensible to do
            return False
        return True

    def _filters_pass(self, caller: Any, kwargs: dict[str, Any]) -> bool:
        unknown = set(kwargs) - {"once", "throttle_duration_sec", "throttle_time_source_type", "skip_first", "name"}
        if unknown:
            raise TypeError(f"unsupported logging filter(s) {sorted(unknown)}")
        key = (self.name, caller.f_code.co_filename if caller else "", caller.f_lineno if caller else 0)
        with _lock:
            state = _call_state.setdefault(key, {"calls": 0, "last": None})
            state["calls"] += 1
            if kwargs.get("skip_first") and state["calls"] == 1:
                return False
            if kwargs.get("once") and state.get("done"):
                return False
            period = kwargs.get("throttle_duration_sec")
            if period:
                now = time.monotonic()
                if state["last"] is not None and now - state["last"] < float(period):
                    return False
                state["last"] = now
            state["done"] = True
        return True

    def debug(self, message: Any, **kwargs: Any) -> bool:
        return self.log(message, LoggingSeverity.DEBUG, **kwargs)

    def info(self, message: Any, **kwargs: Any) -> bool:
        return self.log(message, LoggingSeverity.INFO, **kwargs)

    def warning(self, message: Any, **kwargs: Any) -> bool:
        return self.log(message, LoggingSeverity.WARN, **kwargs)

    def warn(self, message: Any, **kwargs: Any) -> bool:
        return self.log(message, LoggingSeverity.WARN, **kwargs)

    def error(self, message: Any, **kwargs: Any) -> bool:
        return self.log(message, LoggingSeverity.ERROR, **kwargs)

    def fatal(self, message: Any, **kwargs: Any) -> bool:
        return self.log(message, LoggingSeverity.FATAL, **kwargs)


def get_logger(name: str) -> RcutilsLogger:
    """rclpy.logging.get_logger."""
    return RcutilsLogger(name)
