"""The whole-graph commands stop all they started on SIGTERM and SIGINT (issue 13 item 5).

``timeout 60 playmates demo`` used to leave the whole graph running with the launcher
re-parented to init. Here the demo, ``physical record`` and ``physical table8 --jobs 2`` are
signalled once their graphs are up (each process started, the simulated hardware's links made),
the signal going to the command alone (or through ``timeout``); then nothing they started may
still run (found by ancestry and by an environment marker: tests/support/proctree.py), the
private servo-link folder must be gone, and the console must say it in one line.
"""

from __future__ import annotations

import os
import re
import signal
import sys
import time
from pathlib import Path

import pytest

from support.processes import Process, wait_until
from support.proctree import assert_none_survive, marker_env, new_marker, started_by

pytestmark = pytest.mark.graph

#: What graphs/sim.yaml starts: the simulated hardware and, per robot, its hardware and its
#: learning container (twelve nodes in four processes).
GRAPH_PROCESSES = 5


def start(*args: str, wrap: tuple[str, ...] = ()) -> tuple[Process, str]:
    marker = new_marker()
    argv = [*wrap, sys.executable, "-m", "playmates.cli", *args]
    return Process(argv, env=marker_env(marker), name=f"playmates {args[0]}"), marker


def cmdline(pid: int) -> list[str]:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace").split("\0")
    except OSError:
        return []


def launchers(pid: int, marker: str) -> list[list[str]]:
    """The command lines of the launchers the command started."""
    found = (cmdline(child) for child in started_by(pid, marker))
    return [argv for argv in found if "launch" in argv and "sim" in argv and "--status-file" in argv]


def graph_argument(argv: list[str], name: str) -> str:
    return next(a.split(":=", 1)[1] for a in argv if a.startswith(f"{name}:="))


def wait_for_graphs(proc: Process, marker: str, count: int = 1, timeout: float = 300.0) -> list[list[str]]:
    """Wait until ``count`` graphs have every process started and the sim's links made."""
    def up() -> list[list[str]] | None:
        if proc.returncode is not None:
            raise AssertionError(f"the command ended first:\n{proc.output}")
        found = launchers(proc.pid, marker)
        if len(found) < count:
            return None
        for argv in found:
            log = Path(graph_argument(argv, "state_dir")) / "launch.log"
            text = log.read_text(errors="replace") if log.exists() else ""
            if text.count("process started with pid") < GRAPH_PROCESSES or "[sim] sim: setting" not in text:
                return None
        return found

    return wait_until(up, timeout, interval=0.5, what=f"{count} graph(s) up")


def check_stopped(proc: Process, marker: str, graphs: list[list[str]], signum: int, code: int,
                  command: str, timeout: float = 120.0) -> None:
    seen = started_by(proc.pid, marker)
    assert len(seen) >= (GRAPH_PROCESSES + 1) * len(graphs)
    os.kill(proc.pid, signum)
    assert proc.wait_exit(timeout) == code, proc.output
    assert_none_survive(marker, seen)
    name = "SIGTERM" if signum == signal.SIGTERM else "Ctrl-C"
    assert proc.count_lines(f"playmates {command}: stopped by {name}; everything it started is stopped") == 1
    assert "Traceback" not in proc.output, proc.output
    for argv in graphs:
        assert not Path(graph_argument(argv, "sim_dir")).exists()  # the private servo links
        log = (Path(graph_argument(argv, "state_dir")) / "launch.log").read_text(errors="replace")
        assert "Traceback" not in log and "KeyboardInterrupt" not in log


def demo_args(tmp_path: Path) -> list[str]:
    return ["demo", "--state-dir", str(tmp_path / "state"), "--budget", "2", "--rtf", "1",
            "--domain-id", os.environ["ROS_DOMAIN_ID"]]


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_the_demo_stops_its_whole_graph(tmp_path, signum):
    demo, marker = start(*demo_args(tmp_path))
    graphs = wait_for_graphs(demo, marker)
    check_stopped(demo, marker, graphs, signum, 130, "demo")


def test_timeout_playmates_demo_leaves_nothing_running(tmp_path):
    # `timeout` sends SIGTERM to the demo (and its process group) when it expires or, as here,
    # when it is itself terminated once the graph is up.
    wrapped, marker = start(*demo_args(tmp_path), wrap=("timeout", "900"))
    graphs = wait_for_graphs(wrapped, marker)
    seen = started_by(wrapped.pid, marker)
    os.kill(wrapped.pid, signal.SIGTERM)
    # 124 when it expired; terminated itself, timeout passes on the demo's own status
    assert wrapped.wait_exit(120) in (124, 130)
    assert_none_survive(marker, seen)
    assert "Traceback" not in wrapped.output
    assert wrapped.count_lines("playmates demo: stopped by SIGTERM") == 1
    for argv in graphs:
        assert not Path(graph_argument(argv, "sim_dir")).exists()


def test_physical_record_stops_its_graph_and_its_recorder(tmp_path):
    record, marker = start("physical", "record", "--out", str(tmp_path / "bag"), "--budget", "2",
                           "--domain-id", os.environ["ROS_DOMAIN_ID"])
    graphs = wait_for_graphs(record, marker)
    assert any(argv[3:5] == ["bag", "record"] for argv in map(cmdline, started_by(record.pid, marker)))
    check_stopped(record, marker, graphs, signal.SIGINT, 130, "physical")
    assert (tmp_path / "bag" / "metadata.yaml").is_file()  # the recorder finished its bag


def test_physical_table8_with_two_jobs_stops_both_sessions(tmp_path):
    domain = int(os.environ["ROS_DOMAIN_ID"])
    table, marker = start("physical", "table8", "--jobs", "2", "--reps", "1", "--settings", "act50-obj50",
                          "--budget", "2", "--out", str(tmp_path / "out"), "--domain-id", str(domain))
    graphs = wait_for_graphs(table, marker, count=2, timeout=420)
    assert len({graph_argument(argv, "sim_dir") for argv in graphs}) == 2  # one link folder each
    started = time.monotonic()
    check_stopped(table, marker, graphs, signal.SIGTERM, 130, "physical")
    assert time.monotonic() - started < 120
    assert not re.search(r"Process SpawnProcess-\d+", table.output)
