"""Real processes and real topics for tests: start, watch, talk to, and stop nodes.

Start a process (it inherits the local DDS settings and ROS_DOMAIN_ID from tests/conftest.py)::

    from support.processes import start_node, start_playmates, start_module, TopicListener

    with start_node("camera", "-p", "rate:=5.0", "-r", "__ns:=/jimmy") as cam:
        # python -m playmates_ros.camera --ros-args -p rate:=5.0 -r __ns:=/jimmy
        cam.wait_for_line("started", timeout=10)         # regex or plain substring, stdout+stderr
        with TopicListener("/jimmy/camera/image_raw", "sensor_msgs/msg/Image",
                           qos=qos_profile_sensor_data) as images:
            images.wait_for_publishers(1)                 # polls matched count, no fixed sleep
            msgs = images.wait_for(3, timeout=10)         # spins until 3 messages arrived
    # leaving the block sends SIGINT, waits, then SIGKILLs; cam.returncode, cam.output

- ``start_node(module, *ros_args)``: ``python -m playmates_ros.<module> --ros-args ...``
- ``start_module(module, *args)``: ``python -m <module> ...``
- ``start_playmates(*args)``: the ``playmates`` CLI
- ``start_talker(*ros_args)``: tests/support/talker.py, a node that publishes any type
- ``Process``: ``.lines`` (all output lines so far, stdout and stderr interleaved),
  ``.stdout_lines``, ``.stderr_lines``, ``.wait_for_line(pattern)``, ``.wait_exit(timeout)``,
  ``.stop()`` (SIGINT, then SIGKILL after ``timeout``; returns the exit code).
  A failing wait raises AssertionError with the process's output, so failures explain
  themselves.
- ``TopicListener(topic, type, qos=10, raw=False)``: an rclpy subscription in its own
  context (own DDS participant), collecting messages in ``.messages``; ``wait_for(n)`` spins
  until n arrived. ``type`` is a message class or a ``pkg/msg/Name`` string.
- ``TopicPublisher(topic, type, qos=10)``: publish into the graph; ``wait_for_subscribers(n)``.
- ``wait_for_topic(name, type=None)`` / ``wait_for_node("/jimmy/camera")``: poll the graph
  (a short-lived private participant) until it shows the topic (with that type) or the node.
- ``wait_until(predicate, timeout)``: poll any condition.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
import weakref
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
PYTHON = sys.executable
#: The Processes of this pytest process, for stop_left_running at the session's end (weak: one
#: still running is kept alive by its output reader threads; the rest may go).
_STARTED: weakref.WeakSet[Process] = weakref.WeakSet()


def wait_until(predicate: Callable[[], Any], timeout: float = 10.0, interval: float = 0.02, what: str = "condition") -> Any:
    """Poll ``predicate`` until truthy; return its value or raise AssertionError naming ``what``."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() >= deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(interval)


class Process:
    """A child process whose stdout and stderr are collected line by line."""

    def __init__(self, argv: list[str], *, env: dict[str, str] | None = None, name: str | None = None,
                 cwd: str | Path | None = None) -> None:
        self.argv = list(argv)
        self.name = name or Path(argv[0]).name
        full_env = dict(os.environ)
        full_env["PYTHONUNBUFFERED"] = "1"
        if env:
            full_env.update(env)
        self.lines: list[str] = []
        self.stdout_lines: list[str] = []
        self.stderr_lines: list[str] = []
        self._cond = threading.Condition()
        self.proc = subprocess.Popen(
            self.argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            stdin=subprocess.DEVNULL,
            env=full_env,
            cwd=str(cwd or ROOT),
            text=True,
            bufsize=1,
        )
        self._readers = [
            threading.Thread(target=self._pump, args=(self.proc.stdout, self.stdout_lines), daemon=True),
            threading.Thread(target=self._pump, args=(self.proc.stderr, self.stderr_lines), daemon=True),
        ]
        for t in self._readers:
            t.start()
        _STARTED.add(self)

    def _pump(self, stream: Any, into: list[str]) -> None:
        for line in stream:
            line = line.rstrip("\n")
            with self._cond:
                into.append(line)
                self.lines.append(line)
                self._cond.notify_all()
        with self._cond:
            self._cond.notify_all()

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def returncode(self) -> int | None:
        return self.proc.poll()

    @property
    def output(self) -> str:
        with self._cond:
            return "\n".join(self.lines)

    def _describe(self) -> str:
        tail = "\n".join(self.lines[-40:])
        return f"{self.name} (pid {self.pid}, exit {self.proc.poll()}); last output:\n{tail}"

    def wait_for_line(self, pattern: str, timeout: float = 10.0, *, start: int = 0) -> str:
        """The first output line (from index ``start``) matching a regex or containing a text."""
        regex = re.compile(pattern)
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for line in self.lines[start:]:
                    if pattern in line or regex.search(line):
                        return line
                if self.proc.poll() is not None and all(not t.is_alive() for t in self._readers):
                    raise AssertionError(f"{self.name} exited before printing {pattern!r}: {self._describe()}")
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise AssertionError(f"timed out after {timeout} s waiting for {pattern!r} from {self._describe()}")
                self._cond.wait(min(remaining, 0.1))

    def count_lines(self, pattern: str) -> int:
        regex = re.compile(pattern)
        with self._cond:
            return sum(1 for line in self.lines if pattern in line or regex.search(line))

    def wait_exit(self, timeout: float = 10.0) -> int:
        try:
            code = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"{self.name} did not exit within {timeout} s: {self._describe()}") from None
        for t in self._readers:
            t.join(2)
        return code

    def stop(self, timeout: float = 8.0) -> int:
        """SIGINT (Ctrl-C) and wait; SIGKILL if it is still running after ``timeout`` s."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        for t in self._readers:
            t.join(2)
        return self.proc.returncode

    def __enter__(self) -> Process:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.stop()


def stop_left_running(grace: float = 5.0) -> list[str]:
    """Stop every Process still running (a test that failed before it stopped its command):
    SIGINT to all, SIGKILL to those still running ``grace`` s later. Returns their names."""
    left = [p for p in _STARTED if p.proc.poll() is None]
    for p in left:
        p.proc.send_signal(signal.SIGINT)
    deadline = time.monotonic() + grace
    for p in left:
        try:
            p.proc.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.proc.kill()
            p.proc.wait(5)
    _STARTED.clear()
    return [f"{p.name} (pid {p.pid})" for p in left]


def start_module(module: str, *args: str, env: dict[str, str] | None = None, name: str | None = None) -> Process:
    """``python -m <module> <args>``."""
    return Process([PYTHON, "-m", module, *args], env=env, name=name or module)


def start_node(module: str, *ros_args: str, env: dict[str, str] | None = None, name: str | None = None) -> Process:
    """``python -m playmates_ros.<module> --ros-args <ros_args>`` (no --ros-args when none)."""
    extra = ["--ros-args", *ros_args] if ros_args else []
    return start_module(f"playmates_ros.{module}", *extra, env=env, name=name or module)


def start_playmates(*args: str, env: dict[str, str] | None = None, name: str | None = None) -> Process:
    """The ``playmates`` command line (as ``python -m playmates.cli``)."""
    return start_module("playmates.cli", *args, env=env, name=name or f"playmates {' '.join(args[:2])}")


def start_talker(*ros_args: str, env: dict[str, str] | None = None) -> Process:
    """tests/support/talker.py: publishes ``type`` messages from ``values`` at ``rate`` (its docstring)."""
    extra = ["--ros-args", *ros_args] if ros_args else []
    return Process([PYTHON, str(ROOT / "tests" / "support" / "talker.py"), *extra], env=env, name="talker")


class _Endpoint:
    """One private rclpy context + node, for helpers living inside the test process."""

    _counter = 0

    def __init__(self) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        _Endpoint._counter += 1
        self.context = Context()
        rclpy.init(args=[], context=self.context)
        self.node = Node(f"pytest_probe_{os.getpid()}_{_Endpoint._counter}", context=self.context,
                         start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=max(0.0, min(0.05, deadline - time.monotonic())))

    def close(self) -> None:
        if self.context.ok():
            self.node.destroy_node()
        self.executor.shutdown(timeout_sec=1.0)
        self.context.try_shutdown()

    def __enter__(self) -> Any:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _profile(qos: Any) -> Any:
    from rclpy.qos import QoSProfile

    return QoSProfile(depth=qos) if isinstance(qos, int) else qos


def _message_class(type_name: Any) -> Any:
    if isinstance(type_name, str):
        from playmates.tools.interfaces import get_message

        return get_message(type_name)
    return type_name


class TopicListener(_Endpoint):
    """Collects the messages of one topic (through rclpy, in this test process)."""

    def __init__(self, topic: str, type_name: Any, qos: Any = 10, *, raw: bool = False) -> None:
        super().__init__()
        self.messages: list[Any] = []
        self.stamps: list[float] = []
        self.sub = self.node.create_subscription(_message_class(type_name), topic, self._heard, _profile(qos), raw=raw)

    def _heard(self, msg: Any) -> None:
        self.messages.append(msg)
        self.stamps.append(time.monotonic())

    def wait_for_publishers(self, n: int = 1, timeout: float = 15.0) -> None:
        wait_until(lambda: self.sub.get_publisher_count() >= n, timeout, what=f"{n} publisher(s) on {self.sub.topic_name}")

    def wait_for(self, n: int, timeout: float = 10.0) -> list[Any]:
        """Spin until at least ``n`` messages arrived; return them all."""
        deadline = time.monotonic() + timeout
        while len(self.messages) < n:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise AssertionError(
                    f"got {len(self.messages)} of {n} messages on {self.sub.topic_name} within {timeout} s "
                    f"(matched publishers: {self.sub.get_publisher_count()})"
                )
            self.executor.spin_once(timeout_sec=min(remaining, 0.1))
        return list(self.messages)


class TopicPublisher(_Endpoint):
    """Publishes into the graph from the test process."""

    def __init__(self, topic: str, type_name: Any, qos: Any = 10) -> None:
        super().__init__()
        self.type = _message_class(type_name)
        self.pub = self.node.create_publisher(self.type, topic, _profile(qos))

    def wait_for_subscribers(self, n: int = 1, timeout: float = 15.0) -> None:
        wait_until(lambda: self.pub.get_subscription_count() >= n, timeout, what=f"{n} subscriber(s) on {self.pub.topic_name}")

    def publish(self, msg: Any) -> None:
        self.pub.publish(msg)


def wait_for_topic(name: str, type_name: str | None = None, timeout: float = 20.0) -> list[str]:
    """Poll the graph until topic ``name`` exists (with ``type_name`` if given); return its types."""
    with _Endpoint() as probe:
        def found() -> list[str] | None:
            for topic, types in probe.node.get_topic_names_and_types():
                if topic == name and (type_name is None or type_name in types):
                    return types
            return None

        return wait_until(found, timeout, interval=0.05, what=f"topic {name}" + (f" [{type_name}]" if type_name else ""))


def wait_for_node(fully_qualified_name: str, timeout: float = 20.0) -> None:
    """Poll the graph (ros_discovery_info) until the node is listed."""
    with _Endpoint() as probe:
        wait_until(lambda: fully_qualified_name in probe.node.get_fully_qualified_node_names(), timeout,
                   interval=0.05, what=f"node {fully_qualified_name}")
