"""The pure-pip launcher: one process per entry, output prefixed, deaths reported, clean stops.

``ros2 launch`` is not installable from PyPI (the ``launch`` package there is an unrelated
project), so this is a small supervisor in the same spirit: every line a process prints is
prefixed with its label (``[jimmy/blob_detector] ...``), launcher messages look like launch's
(``[INFO] [jimmy/blob_detector]: process started with pid [1234]``), and stopping is
SIGINT -> wait -> SIGTERM -> wait -> SIGKILL, to each process's whole process group (SIGTERM at
once to a process that has printed nothing yet: an interpreter still starting up would turn SIGINT
into a KeyboardInterrupt traceback).

A respawning entry is given up on, and the graph stopped with the reason and the entry's last
output lines, when respawning it cannot help: it exited with status 2 (the nodes' status for bad
parameters or ROS arguments, playmates_ros.spin), it died ``CRASH_LOOP`` times in a row within
``CRASH_WINDOW`` seconds of starting, or it died after its ``respawn_max_retries`` were spent.
:attr:`Supervisor.reason` and :attr:`Supervisor.failures` say why it stopped, for a caller (the
session runner) to show; ``playmates launch --status-file`` writes them as JSON.
"""

from __future__ import annotations

import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import util as importlib_util
from pathlib import Path
from queue import Empty, Queue
from typing import TextIO

from playmates.children import pdeathsig
from playmates.launch.errors import LaunchError
from playmates.launch.graph import Entry, NodeSpec, ProcessSpec

__all__ = ["BAD_ARGUMENTS", "CRASH_LOOP", "CRASH_WINDOW", "Failure", "Supervisor", "describe_exit", "pdeathsig"]


#: Exit status of a node whose parameters or ROS arguments are wrong (playmates_ros.spin):
#: respawning it would fail the same way.
BAD_ARGUMENTS = 2
#: Deaths in a row, each within CRASH_WINDOW seconds of the start, that make a crash loop.
CRASH_LOOP = 5
CRASH_WINDOW = 10.0


def describe_exit(returncode: int) -> str:
    """``exit code 3`` or ``killed by SIGSEGV``."""
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exit code {returncode}"


@dataclass(frozen=True)
class Failure:
    """Why the graph stopped because of one entry: what it did and its last output lines."""

    label: str
    why: str
    last_lines: tuple[str, ...] = ()

    def __str__(self) -> str:
        tail = "".join(f"\n    {line}" for line in self.last_lines)
        return f"{self.label}: {self.why}" + (f"; its last lines:{tail}" if tail else "")


@dataclass
class _Process:
    spec: Entry
    argv: list[str]
    env: dict[str, str]
    popen: subprocess.Popen[bytes] | None = None
    tail: deque[str] = field(default_factory=lambda: deque(maxlen=10))
    threads: list[threading.Thread] = field(default_factory=list)
    restarts: int = 0
    quick_deaths: int = 0  # deaths in a row within CRASH_WINDOW of the start
    spoke: bool = False  # printed a line since it was (re)started
    started_at: float = 0.0
    respawn_at: float | None = None
    returncode: int | None = None
    signalled: int | None = None

    @property
    def label(self) -> str:
        return self.spec.label

    @property
    def alive(self) -> bool:
        return self.popen is not None and self.returncode is None


class Supervisor:
    """Starts entries as processes and keeps them until one required entry ends or a signal."""

    def __init__(
        self,
        entries: Sequence[Entry],
        *,
        env: Mapping[str, str] | None = None,
        python: str = sys.executable,
        sigterm_timeout: float = 5.0,
        sigkill_timeout: float = 5.0,
        out: TextIO | None = None,
        err: TextIO | None = None,
        tail_lines: int = 10,
        crash_loop: int = CRASH_LOOP,
        crash_window: float = CRASH_WINDOW,
    ) -> None:
        if not entries:
            raise LaunchError("nothing to launch: the graph has no entries")
        self.python = python
        self.sigterm_timeout = sigterm_timeout
        self.sigkill_timeout = sigkill_timeout
        self.out = out or sys.stdout
        self.err = err or sys.stderr
        base = dict(os.environ if env is None else env)
        self.processes = [self._prepare(e, base, tail_lines) for e in entries]
        self._events: Queue[tuple[_Process, int]] = Queue()
        self._lock = threading.Lock()
        self._signals: list[int] = []
        self._stopping: str | None = None
        self._stage = 0  # 0 running, 1 SIGINT sent, 2 SIGTERM sent, 3 SIGKILL sent
        self._stage_since = 0.0
        self.crash_loop = crash_loop
        self.crash_window = crash_window
        self.failed: list[str] = []
        #: why the graph stopped (None while it runs), and the entries that made it stop
        self.reason: str | None = None
        self.failures: list[Failure] = []

    # -- preparation

    def _prepare(self, spec: Entry, base: dict[str, str], tail_lines: int) -> _Process:
        if isinstance(spec, NodeSpec):
            argv = spec.command(self.python)
        else:
            argv = list(spec.command)
            if argv[0] in ("python", "python3"):
                # The launcher's own interpreter, so a venv's packages are there too.
                argv[0] = self.python
            elif argv[0] == "playmates" and shutil.which("playmates") is None:
                argv[:1] = [self.python, "-m", "playmates.cli"]
        env = {**base, **spec.env, "PYTHONUNBUFFERED": "1"}
        return _Process(spec, argv, env, tail=deque(maxlen=tail_lines))

    def check(self) -> None:
        """Raise LaunchError naming every entry that cannot start (missing module or program)."""
        problems = []
        for proc in self.processes:
            spec = proc.spec
            if isinstance(spec, NodeSpec):
                module = proc.argv[2]
                try:
                    found = importlib_util.find_spec(module) is not None
                except (ImportError, ValueError):
                    found = False
                if not found:
                    problems.append(
                        f"{spec.where or spec.label}: no module {module!r} for executable {spec.executable!r} "
                        f"(expected {module.replace('.', '/')}.py importable by {self.python})"
                    )
            elif isinstance(spec, ProcessSpec):
                program = proc.argv[0]
                if shutil.which(program, path=proc.env.get("PATH")) is None and not Path(program).is_file():
                    problems.append(f"{spec.where or spec.label}: program {program!r} not found on PATH")
            if isinstance(spec, ProcessSpec) and spec.cwd is not None and not spec.cwd.is_dir():
                problems.append(f"{spec.where or spec.label}: cwd {spec.cwd} is not a directory")
        if problems:
            raise LaunchError("cannot start the graph:\n  " + "\n  ".join(problems))

    # -- output

    def _say(self, level: str, label: str, message: str) -> None:
        self._write(self.err, f"[{level}] [{label}]: {message}\n")

    def _write(self, stream: TextIO, text: str) -> None:
        with self._lock:
            try:
                stream.write(text)
                stream.flush()
            except (BrokenPipeError, ValueError):
                pass

    def _pump(self, proc: _Process, pipe, stream: TextIO) -> None:
        prefix = f"[{proc.label}] "
        for raw in iter(pipe.readline, b""):
            line = raw.decode("utf-8", errors="replace").rstrip("\r\n")
            proc.spoke = True
            proc.tail.append(line)
            self._write(stream, prefix + line + "\n")
        pipe.close()

    def _wait(self, proc: _Process, popen: subprocess.Popen[bytes]) -> None:
        returncode = popen.wait()
        for thread in proc.threads:
            thread.join(timeout=2.0)  # the last lines belong before the death report
        self._events.put((proc, returncode))

    # -- processes

    def _start(self, proc: _Process) -> None:
        try:
            popen = subprocess.Popen(
                proc.argv,
                env=proc.env,
                cwd=str(proc.spec.cwd) if isinstance(proc.spec, ProcessSpec) and proc.spec.cwd else None,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                process_group=0,
                preexec_fn=pdeathsig(),
            )
        except OSError as exc:
            raise LaunchError(f"{proc.label}: cannot start {shlex.join(proc.argv)}: {exc}") from None
        proc.popen = popen
        proc.spoke = False
        proc.started_at = time.monotonic()
        proc.returncode = None
        proc.signalled = None
        proc.threads = [
            threading.Thread(target=self._pump, args=(proc, popen.stdout, self.out), daemon=True),
            threading.Thread(target=self._pump, args=(proc, popen.stderr, self.err), daemon=True),
        ]
        for thread in proc.threads:
            thread.start()
        threading.Thread(target=self._wait, args=(proc, popen), daemon=True).start()
        self._say("INFO", proc.label, f"process started with pid [{popen.pid}]")

    def _signal(self, proc: _Process, signum: int) -> None:
        if not proc.alive:
            return
        assert proc.popen is not None
        proc.signalled = signum
        try:
            os.killpg(proc.popen.pid, signum)
        except ProcessLookupError:
            pass
        except PermissionError:
            proc.popen.send_signal(signum)

    def _on_exit(self, proc: _Process, returncode: int) -> None:
        proc.returncode = returncode
        pid = proc.popen.pid if proc.popen else "?"
        spec = proc.spec
        if self._stopping is not None:
            if proc.signalled == signal.SIGKILL:
                self._say("WARNING", proc.label, f"process killed with SIGKILL [pid {pid}]")
            else:
                self._say("INFO", proc.label, f"process has finished [pid {pid}, {describe_exit(returncode)}]")
            return
        if returncode == 0:
            self._say("INFO", proc.label, f"process has finished cleanly [pid {pid}]")
        else:
            self._say(
                "ERROR",
                proc.label,
                f"process has died [pid {pid}, {describe_exit(returncode)}, cmd '{shlex.join(proc.argv)}']",
            )
            if proc.tail:
                self._say("ERROR", proc.label, "last lines:\n" + "\n".join(f"    {line}" for line in proc.tail))
        if spec.respawn:
            give_up = self._not_worth_respawning(proc, returncode)
            if give_up is None and (spec.respawn_max_retries < 0 or proc.restarts < spec.respawn_max_retries):
                proc.respawn_at = time.monotonic() + spec.respawn_delay
                self._say("INFO", proc.label, f"respawning in {spec.respawn_delay:g} s")
            elif give_up is not None or returncode != 0:
                # A respawning entry is one the graph needs running; without it the graph is broken.
                why = give_up or (f"died ({describe_exit(returncode)}) after all {spec.respawn_max_retries} "
                                  "respawns")
                self._fail(proc, why)
                self._say("ERROR", proc.label, f"giving up on it: {why}")
                self._begin_stop(f"{proc.label} {why}")
        elif spec.required:
            if returncode != 0:
                self._fail(proc, f"required and exited ({describe_exit(returncode)})")
            self._begin_stop(f"required process {proc.label} exited ({describe_exit(returncode)})")

    def _not_worth_respawning(self, proc: _Process, returncode: int) -> str | None:
        """Why respawning ``proc`` would not help, or None."""
        if returncode == 0:
            proc.quick_deaths = 0
            return None
        if returncode == BAD_ARGUMENTS:
            return (f"exited with status {BAD_ARGUMENTS} (its parameters or arguments are wrong), which "
                    "a respawn would repeat")
        quick = time.monotonic() - proc.started_at < self.crash_window
        proc.quick_deaths = proc.quick_deaths + 1 if quick else 0
        if proc.quick_deaths >= self.crash_loop:
            return (f"keeps dying: {proc.quick_deaths} times in a row within {self.crash_window:g} s of "
                    f"starting (last: {describe_exit(returncode)})")
        return None

    def _fail(self, proc: _Process, why: str) -> None:
        self.failed.append(proc.label)
        self.failures.append(Failure(proc.label, why, tuple(proc.tail)))

    def _begin_stop(self, reason: str) -> None:
        if self._stopping is None:
            self._stopping = self.reason = reason
            alive = [p for p in self.processes if p.alive]
            for proc in self.processes:
                proc.respawn_at = None
            if alive:
                self._say("INFO", "launch", f"{reason}: stopping {len(alive)} process(es) with SIGINT")
        self._escalate(1)

    def _escalate(self, stage: int) -> None:
        if stage <= self._stage:
            return
        self._stage = min(stage, 3)
        self._stage_since = time.monotonic()
        signum = {1: signal.SIGINT, 2: signal.SIGTERM, 3: signal.SIGKILL}[self._stage]
        for proc in self.processes:
            if proc.alive:
                if self._stage > 1:
                    self._say("WARNING", proc.label, f"still running; sending {signum.name}")
                    self._signal(proc, signum)
                else:
                    # One that has printed nothing yet is most likely an interpreter still importing
                    # its modules, which SIGINT would end in a KeyboardInterrupt traceback; SIGTERM
                    # ends it quietly (and a node past rclpy.init takes it as it takes SIGINT).
                    self._signal(proc, signum if proc.spoke else signal.SIGTERM)

    def _handle_signal(self, signum: int, _frame: object) -> None:
        self._signals.append(signum)

    # -- main loop

    def run(self) -> int:
        """Start everything and supervise; return 0, or 1 if a required process failed."""
        self.check()
        installed: dict[int, object] = {}
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                installed[signum] = signal.signal(signum, self._handle_signal)
        try:
            for proc in self.processes:
                self._start(proc)
            self._loop()
        finally:
            for signum, handler in installed.items():
                signal.signal(signum, handler)  # type: ignore[arg-type]
            for proc in self.processes:  # only reached this way if the loop itself failed
                if proc.alive:
                    self._signal(proc, signal.SIGKILL)
        if self.failed:
            self._say("ERROR", "launch", f"failed: {', '.join(self.failed)}")
            return 1
        return 0

    def status(self) -> dict[str, object]:
        """Why the graph stopped, as ``playmates launch --status-file`` writes it."""
        return {"reason": self.reason, "failed": [
            {"label": f.label, "why": f.why, "last_lines": list(f.last_lines)} for f in self.failures]}

    def _loop(self) -> None:
        while True:
            while self._signals:
                signum = self._signals.pop(0)
                if self._stopping is None:
                    name = "Ctrl-C" if signum == signal.SIGINT else signal.Signals(signum).name
                    self._begin_stop(f"{name} received")
                else:
                    # A second Ctrl-C means "faster": go to the next signal now.
                    self._escalate(self._stage + 1)
            try:
                proc, returncode = self._events.get(timeout=0.05)
            except Empty:
                pass
            else:
                self._on_exit(proc, returncode)
            now = time.monotonic()
            if self._stopping is None:
                for proc in self.processes:
                    if proc.respawn_at is not None and now >= proc.respawn_at:
                        proc.respawn_at = None
                        proc.restarts += 1
                        self._start(proc)
            elif self._stage == 1 and now - self._stage_since > self.sigterm_timeout:
                self._escalate(2)
            elif self._stage == 2 and now - self._stage_since > self.sigkill_timeout:
                self._escalate(3)
            pending = any(p.respawn_at is not None for p in self.processes)
            if not pending and not any(p.alive for p in self.processes) and self._events.empty():
                return
