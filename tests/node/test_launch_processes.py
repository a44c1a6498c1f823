"""``playmates launch`` with real processes: prefixes, deaths, Ctrl-C, escalation, respawn, DDS."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

FIXTURES = Path(__file__).resolve().parent / "launch_fixtures"


class Launcher:
    """``playmates launch`` in a subprocess, its stdout and stderr collected line by line."""

    def __init__(self, graph: Path, *args: str, env: dict[str, str] | None = None) -> None:
        environ = {**os.environ, **(env or {})}
        environ["PYTHONPATH"] = os.pathsep.join([str(FIXTURES), environ.get("PYTHONPATH", "")])
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "playmates.launch", str(graph), *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=environ,
        )
        self.lines: list[str] = []
        self.out: list[str] = []
        self.err: list[str] = []
        self.cond = threading.Condition()
        self.threads = [
            threading.Thread(target=self._read, args=(self.proc.stdout, self.out), daemon=True),
            threading.Thread(target=self._read, args=(self.proc.stderr, self.err), daemon=True),
        ]
        for t in self.threads:
            t.start()

    def _read(self, stream, into: list[str]) -> None:
        for line in stream:
            with self.cond:
                into.append(line.rstrip("\n"))
                self.lines.append(line.rstrip("\n"))
                self.cond.notify_all()

    def wait_for(self, pattern: str, timeout: float = 15.0, count: int = 1) -> list[re.Match]:
        regex = re.compile(pattern)
        deadline = time.monotonic() + timeout
        with self.cond:
            while True:
                found = [m for line in self.lines if (m := regex.search(line))]
                if len(found) >= count:
                    return found
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"no {count} x {pattern!r} within {timeout} s; output:\n" + "\n".join(self.lines))
                self.cond.wait(left)

    def finish(self, timeout: float = 20.0) -> int:
        code = self.proc.wait(timeout=timeout)
        for t in self.threads:
            t.join(timeout=5)
        return code

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture
def launch():
    started: list[Launcher] = []

    def start(graph: Path, *args: str, **kw) -> Launcher:
        launcher = Launcher(graph, *args, **kw)
        started.append(launcher)
        return launcher

    yield start
    for launcher in started:
        launcher.kill()


def graph_file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "graph.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def pid_of(launcher: Launcher, label: str) -> int:
    return int(launcher.wait_for(rf"^\[{re.escape(label)}\] up pid=(\d+)")[0].group(1))


def gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return Path(f"/proc/{pid}/stat").read_text().split()[2] == "Z"


def test_output_is_prefixed_arguments_reach_the_node_and_ctrl_c_stops_all(tmp_path, launch):
    (tmp_path / "p.yaml").write_text("/**:\n  ros__parameters:\n    gain: 2.0\n")
    graph = graph_file(
        tmp_path,
        """
        arguments: {robot: jimmy}
        nodes:
          - {name: a, command: [python, -m, pmtest_nodes.sleeper]}
          - {name: b, command: "python -m pmtest_nodes.sleeper"}
          - executable: echo_args
            package: pmtest_nodes
            name: x
            namespace: ${robot}
            parameters: [p.yaml, {gain: 2.5, label: "true"}]
            remappings: {chatter: talk}
            env: {PM_EXTRA: "${robot}-extra"}
        """,
    )
    launcher = launch(graph, "--local", "--domain-id", "77")
    pids = [pid_of(launcher, "a"), pid_of(launcher, "b")]
    argv = json.loads(launcher.wait_for(r"^\[jimmy/x\] ARGV (.*)$")[0].group(1))
    assert argv == [
        "--ros-args", "-r", "__node:=x", "-r", "__ns:=/jimmy",
        "--params-file", str(tmp_path / "p.yaml"),
        "-p", "gain:=2.5", "-p", "label:='true'",
        "-r", "chatter:=talk",
    ]  # fmt: skip
    launcher.wait_for(r"^\[jimmy/x\] ENV PM_EXTRA=jimmy-extra$")
    launcher.wait_for(r"^\[jimmy/x\] ENV ROS_DOMAIN_ID=77$")
    launcher.wait_for(r"^\[jimmy/x\] ENV ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST$")
    profile = launcher.wait_for(r"^\[jimmy/x\] ENV FASTRTPS_DEFAULT_PROFILES_FILE=(.*)$")[0].group(1)
    assert Path(profile).is_file() and profile.endswith("fastdds.xml")
    launcher.wait_for(r"^\[INFO\] \[a\]: process started with pid \[\d+\]$")

    launcher.proc.send_signal(signal.SIGINT)
    assert launcher.finish() == 0
    for label in ("a", "b"):
        assert f"[{label}] got SIGINT" in launcher.out
    assert "[jimmy/x] stopping on SIGINT" in launcher.out
    assert all(gone(pid) for pid in pids)
    assert any("Ctrl-C received: stopping 3 process(es) with SIGINT" in line for line in launcher.err)


def test_death_of_a_required_process_is_reported_and_stops_the_rest(tmp_path, launch):
    graph = graph_file(
        tmp_path,
        """
        nodes:
          - {name: camera, command: [python, -m, pmtest_nodes.crasher, "3", "0.3"]}
          - {name: other, command: [python, -m, pmtest_nodes.sleeper]}
        """,
    )
    launcher = launch(graph)
    other = pid_of(launcher, "other")
    assert launcher.finish() == 1
    died = [line for line in launcher.err if "process has died" in line]
    assert len(died) == 1 and re.match(
        r"\[ERROR\] \[camera\]: process has died \[pid \d+, exit code 3, cmd '.*crasher 3 0.3'\]", died[0])
    report = "\n".join(launcher.err)
    assert re.search(r"last lines:\n(    .*\n)*    fatal: camera unplugged", report)
    assert "[camera] fatal: camera unplugged" in launcher.err  # stderr stays stderr, prefixed
    assert "[other] got SIGINT" in launcher.out
    assert gone(other)
    assert any("failed: camera" in line for line in launcher.err)


def test_a_not_required_process_may_die_while_the_rest_runs_on(tmp_path, launch):
    graph = graph_file(
        tmp_path,
        """
        nodes:
          - {name: flaky, command: [python, -m, pmtest_nodes.crasher, "2", "0.1"], required: false}
          - {name: steady, command: [python, -m, pmtest_nodes.sleeper]}
        """,
    )
    launcher = launch(graph)
    steady = pid_of(launcher, "steady")
    launcher.wait_for(r"\[ERROR\] \[flaky\]: process has died \[pid \d+, exit code 2")
    time.sleep(0.5)
    assert launcher.proc.poll() is None and not gone(steady)
    launcher.proc.send_signal(signal.SIGINT)
    assert launcher.finish() == 0
    assert "[steady] got SIGINT" in launcher.out


def test_processes_that_ignore_sigint_get_sigterm_then_sigkill(tmp_path, launch):
    graph = graph_file(
        tmp_path,
        """
        nodes:
          - {name: deaf, command: [python, -m, pmtest_nodes.stubborn]}
          - {name: deafer, command: [python, -m, pmtest_nodes.stubborn, --ignore-term]}
        """,
    )
    launcher = launch(graph, "--sigterm-timeout", "0.5", "--sigkill-timeout", "0.5")
    pids = [pid_of(launcher, "deaf"), pid_of(launcher, "deafer")]
    launcher.proc.send_signal(signal.SIGINT)
    assert launcher.finish() == 0
    assert "[deaf] ignoring SIGINT" in launcher.out and "[deafer] ignoring SIGTERM" in launcher.out
    assert "[WARNING] [deaf]: still running; sending SIGTERM" in launcher.err
    assert "[WARNING] [deafer]: still running; sending SIGKILL" in launcher.err
    assert any(line.startswith("[WARNING] [deafer]: process killed with SIGKILL") for line in launcher.err)
    assert all(gone(pid) for pid in pids)


def test_respawn_restarts_up_to_the_retry_limit(tmp_path, launch):
    graph = graph_file(
        tmp_path,
        """
        nodes:
          - name: blinker
            command: [python, -m, pmtest_nodes.crasher, "0", "0.05"]
            respawn: true
            respawn_delay: 0.2
            respawn_max_retries: 2
          - {name: steady, command: [python, -m, pmtest_nodes.sleeper]}
        """,
    )
    launcher = launch(graph)
    launcher.wait_for(r"^\[INFO\] \[blinker\]: process has finished cleanly", count=3)
    time.sleep(0.8)  # a 4th start would come 0.2 s after the 3rd exit
    assert len([line for line in launcher.err if line.startswith("[INFO] [blinker]: process started")]) == 3
    assert launcher.proc.poll() is None  # a respawning entry is not required
    launcher.proc.send_signal(signal.SIGINT)
    assert launcher.finish() == 0


def test_a_graph_that_cannot_start_starts_nothing(tmp_path, launch):
    graph = graph_file(
        tmp_path,
        """
        nodes:
          - {name: ok, command: [python, -m, pmtest_nodes.sleeper]}
          - {executable: nope, package: pmtest_nodes}
          - {name: tool, command: [no-such-program-here]}
        """,
    )
    launcher = launch(graph)
    assert launcher.finish() == 1
    text = "\n".join(launcher.err)
    assert "playmates: error: cannot start the graph:" in text
    assert "no module 'pmtest_nodes.nope' for executable 'nope'" in text
    assert "program 'no-such-program-here' not found on PATH" in text
    assert not any("process started" in line for line in launcher.lines)


def test_bad_arguments_are_refused_before_anything_starts(tmp_path, launch):
    graph = graph_file(tmp_path,
                       "arguments: {robot: jimmy}\nnodes:\n  - {name: a, command: [python, -m, pmtest_nodes.sleeper]}\n")
    launcher = launch(graph, "robto:=jenny")
    assert launcher.finish() == 1
    assert any("no argument 'robto' (did you mean 'robot'?)" in line for line in launcher.err)


def test_talker_and_listener_per_robot_talk_over_dds(launch):
    launcher = launch(FIXTURES / "talker_listener.yaml", "robots:=jimmy jenny")
    for robot in ("jimmy", "jenny"):
        launcher.wait_for(rf"^\[{robot}/ear\] listening as /{robot}/ear$", timeout=20)
        launcher.wait_for(rf"^\[{robot}/ear\] heard: hello \d+$", timeout=20, count=3)
    launcher.proc.send_signal(signal.SIGINT)
    assert launcher.finish() == 0
    assert not any("process has died" in line for line in launcher.err)
