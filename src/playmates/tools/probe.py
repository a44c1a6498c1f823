"""The hidden node a tool joins the graph with, in an rclpy context of its own.

ros2's tools talk to the graph through a daemon node; these start their own node, named
``_playmates_cli_<pid>`` (a leading underscore hides it from ``node list``), and wait for
discovery to settle before answering: a graph query right after joining sees only part of it.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any, TypeVar

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

__all__ = ["DISCOVERY_MIN", "DISCOVERY_SETTLE", "Probe", "hidden"]

#: Seconds without a change in a graph query before it is taken as settled.
DISCOVERY_SETTLE = 0.5
#: Seconds after joining before any answer is final: one announcement period of the Fast DDS
#: profile (1 s), then one heartbeat period of Fast DDS's endpoint discovery (1 s, fixed in
#: EDPSimple), which is how long an endpoint announcement lost on a loaded machine takes to be
#: sent again, and a margin (CI once printed a subscriber count read 1.5 s after joining, too early).
DISCOVERY_MIN = 2.5
T = TypeVar("T")


def hidden(name: str) -> bool:
    """Whether a topic or node name is hidden (a token starting with '_')."""
    return any(token.startswith("_") for token in name.split("/") if token)


class Probe:
    """A hidden node with its own context and executor; use as a context manager."""

    def __init__(self, name: str | None = None, *, domain_id: int | None = None,
                 use_sim_time: bool = False) -> None:
        from rclpy.parameter import Parameter

        self.context = Context()
        rclpy.init(args=[], context=self.context, domain_id=domain_id)
        self.name = name or f"_playmates_cli_{os.getpid()}"
        self.node = Node(self.name, context=self.context, start_parameter_services=False,
                         parameter_overrides=[Parameter("use_sim_time", value=use_sim_time)])
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.joined = time.monotonic()

    def settle(self, probe: Callable[[], T], spin_time: float) -> T:
        """Poll ``probe()`` until its answer stops changing (or ``spin_time`` passes)."""
        start = time.monotonic()
        last = probe()
        changed = start
        while True:
            now = time.monotonic()
            settled = now - changed >= DISCOVERY_SETTLE and now - self.joined >= DISCOVERY_MIN
            if settled or now - start >= spin_time:
                return last
            self.spin(0.05)
            value = probe()
            if value != last:
                last, changed = value, time.monotonic()

    def spin(self, timeout: float | None = None) -> None:
        """Run callbacks that are ready, waiting at most ``timeout`` s for one."""
        self.executor.spin_once(timeout_sec=timeout)

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while self.ok() and time.monotonic() < deadline:
            self.spin(max(0.0, min(0.05, deadline - time.monotonic())))

    def ok(self) -> bool:
        return self.context.ok()

    def close(self) -> None:
        if self.context.ok():
            self.node.destroy_node()
        self.executor.shutdown(timeout_sec=1.0)
        self.context.try_shutdown()

    def __enter__(self) -> Probe:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
