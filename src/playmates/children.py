"""The child processes a command starts: they end with it (pdeathsig), and are stopped, never abandoned."""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import subprocess
import sys
import time

__all__ = ["pdeathsig", "stop_child"]

_PR_SET_PDEATHSIG = 1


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


def pdeathsig(signum: int = signal.SIGTERM, parent: int | None = None):
    """A preexec function that asks Linux to send the child ``signum`` when its parent dies.

    ``parent``: the pid the child must outlive, when the function is made in the child itself
    (a multiprocessing pool's initializer); by default the process that makes it.

    Children run in their own process groups (so that the launcher alone decides how they stop),
    which means a SIGKILLed launcher would otherwise leave them running. (Linux sends it when
    the parent *thread* that started the child ends: start children from a long-lived thread.)
    """
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        prctl = libc.prctl
    except (OSError, AttributeError):
        return None

    parent = os.getpid() if parent is None else parent

    def preexec() -> None:
        prctl(_PR_SET_PDEATHSIG, signum, 0, 0, 0)
        if os.getppid() != parent:  # the parent died before the request was made
            os.kill(os.getpid(), signum)

    return preexec
