"""Stopping the child processes a command started: SIGTERM, then SIGKILL, never abandoned."""

from __future__ import annotations

import signal
import subprocess
import time

__all__ = ["stop_child"]


def stop_child(proc: subprocess.Popen | None, timeout: float = 15.0) -> None:
    """Stop ``proc`` with SIGTERM, SIGKILL after ``timeout`` s; return once it has ended.

    SIGTERM, not SIGINT: our commands stop on either, and one still starting up (its interpreter
    importing) then ends quietly instead of with a KeyboardInterrupt traceback. Another Ctrl-C
    meanwhile does not abandon the child: it is told again (a launcher escalates to its next
    signal) and waited for all the same.
    """
    if proc is None or proc.poll() is not None:
        return
    proc.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + timeout
    while proc.poll() is None:
        try:
            proc.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.kill()
        except KeyboardInterrupt:
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
