"""``playmates view`` as a child process beside a session (``playmates demo --view``, benchmarks).

The view runs in a process of its own, not in the session's: the session's observer and the
view are then two DDS participants like any two nodes, and the view's CPU is its own to
measure. It gets the session's domain and stays on this host (``--local``); its first line
gives the page's address, its last what it cost.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

from playmates.children import pdeathsig, stop_child
from playmates.launch.dds import local_environment
from playmates.view import ViewError

__all__ = ["ViewProcess"]


class ViewProcess:
    """A running ``playmates view --local --domain-id N``; its stderr (ROS log lines) go to ``log``."""

    def __init__(self, domain_id: int, robots: Sequence[str], log: Path, *, host: str = "127.0.0.1",
                 port: int = 0, extra: Sequence[str] = ()) -> None:
        log.parent.mkdir(parents=True, exist_ok=True)
        self.log_path = log
        self._log = open(log, "ab")  # noqa: SIM115 - closed in stop()
        self.lines: list[str] = []
        self.url = ""
        self._ready = threading.Event()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "playmates.cli", "view", "--local", "--domain-id", str(domain_id),
             "--host", host, "--port", str(port), "--robots", *robots, *extra],
            stdout=subprocess.PIPE, stderr=self._log, stdin=subprocess.DEVNULL, text=True, bufsize=1,
            env={**os.environ, **local_environment(domain_id), "PYTHONUNBUFFERED": "1"},
            start_new_session=True,  # a Ctrl-C at the terminal reaches the caller, which stops it
            preexec_fn=pdeathsig())  # and should the caller die without stopping it, the kernel does
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    @property
    def pid(self) -> int:
        return self.proc.pid

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            line = line.rstrip("\n")
            self.lines.append(line)
            if not self.url and line.startswith("playmates view: http"):
                self.url = line.split()[2]
                self._ready.set()
        self._ready.set()

    def wait_url(self, timeout: float = 60.0) -> str:
        """The page's address once the view serves it; ViewError (with the view's words) if it does not."""
        self._ready.wait(timeout)
        if not self.url:
            self.stop()
            said = self.log_path.read_text(errors="replace").strip().splitlines()[-2:]
            raise ViewError(f"the view did not start (exit {self.proc.poll()}): "
                            f"{' '.join(said) or 'no output'}; see {self.log_path}")
        return self.url

    def stop(self) -> str:
        """Stop the view (SIGTERM, SIGKILL after 15 s); return its last line: what it cost."""
        stop_child(self.proc)
        self._reader.join(5)
        self._log.close()
        return self.lines[-1] if self.lines else ""
