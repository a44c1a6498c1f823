"""Which processes a command started, and whether any of them outlived it (from /proc).

A command's processes are found two ways, so that none escapes by being re-parented to init
or by starting a session of its own:

- by ancestry: the children, grandchildren, ... of its pid (``/proc/<pid>/stat``'s ppid), taken
  while it runs;
- by a marker: the command is started with ``PLAYMATES_TEST_TREE=<unique>`` in its environment,
  which every process it starts inherits (the launcher, the nodes, multiprocessing workers), and
  ``/proc/<pid>/environ`` is searched for it at any time, the command alive or not.

    marker = new_marker()
    proc = start_playmates("launch", "graph.yaml", env=marker_env(marker))
    ...
    seen = started_by(proc.pid, marker)         # while it runs
    os.kill(proc.pid, signal.SIGTERM)           # the command alone, as `timeout` does
    proc.wait_exit(60)
    assert_none_survive(marker, seen)           # none of them, nor anything with the marker
"""

from __future__ import annotations

import os
import signal
import time
import uuid
from contextlib import suppress
from pathlib import Path

__all__ = ["MARKER", "assert_none_survive", "describe", "descendants", "marker_env", "marked", "new_marker",
           "started_by", "survivors"]

MARKER = "PLAYMATES_TEST_TREE"


def new_marker() -> str:
    return uuid.uuid4().hex


def marker_env(marker: str) -> dict[str, str]:
    return {MARKER: marker}


def _stat(pid: int) -> tuple[str, int, int] | None:
    """(state, ppid, start time in clock ticks) of a process, None when it is gone."""
    try:
        raw = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = raw[raw.rindex(")") + 2:].split()  # the command name may hold spaces and parentheses
    return fields[0], int(fields[1]), int(fields[19])


def _pids() -> list[int]:
    return [int(name) for name in os.listdir("/proc") if name.isdigit()]


def _alive(pid: int, started: int | None = None) -> bool:
    stat = _stat(pid)
    if stat is None or stat[0] in ("Z", "X"):
        return False
    return started is None or stat[2] == started  # not a new process under a reused pid


def descendants(pid: int) -> dict[int, int]:
    """Every live descendant of ``pid``: pid -> start time."""
    children: dict[int, list[int]] = {}
    starts: dict[int, int] = {}
    for other in _pids():
        stat = _stat(other)
        if stat is not None and stat[0] not in ("Z", "X"):
            children.setdefault(stat[1], []).append(other)
            starts[other] = stat[2]
    out: dict[int, int] = {}
    todo = [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in out:
                out[child] = starts[child]
                todo.append(child)
    return out


def marked(marker: str) -> dict[int, int]:
    """Every live process whose environment holds the marker: pid -> start time."""
    needle = f"{MARKER}={marker}".encode()
    out: dict[int, int] = {}
    for pid in _pids():
        if pid == os.getpid():
            continue
        try:
            environ = Path(f"/proc/{pid}/environ").read_bytes()
        except OSError:
            continue
        if needle in environ.split(b"\0"):
            stat = _stat(pid)
            if stat is not None and stat[0] not in ("Z", "X"):
                out[pid] = stat[2]
    return out


def started_by(pid: int, marker: str) -> dict[int, int]:
    """The processes ``pid`` started, found both ways, the command itself left out."""
    found = {**descendants(pid), **marked(marker)}
    found.pop(pid, None)
    return found


def describe(pid: int) -> str:
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        cmd = "?"
    stat = _stat(pid)
    ppid = stat[1] if stat else "?"
    return f"pid {pid} (ppid {ppid}): {cmd[:200]}"


def survivors(marker: str, seen: dict[int, int]) -> list[int]:
    """Processes of ``seen`` still alive, and any other process with the marker."""
    alive = {pid for pid, start in seen.items() if _alive(pid, start)}
    return sorted(alive | set(marked(marker)))


def assert_none_survive(marker: str, seen: dict[int, int], grace: float = 3.0) -> None:
    """Fail, naming them, when processes of the command are still running ``grace`` s from now."""
    deadline = time.monotonic() + grace
    while True:
        left = survivors(marker, seen)
        if not left:
            return
        if time.monotonic() >= deadline:
            named = [describe(pid) for pid in left]
            for pid in left:  # named; now gone, so a failing test leaves nothing running
                with suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
            raise AssertionError(f"{len(left)} process(es) outlived the command:\n  " + "\n  ".join(named))
        time.sleep(0.1)
