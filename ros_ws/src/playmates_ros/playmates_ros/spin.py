"""The ``main`` of every node: init rclpy, build the node, spin until Ctrl-C or SIGTERM, clean up.

rclpy's own signal handlers shut the context down on SIGINT and SIGTERM, which ends the spin
loop; the node is then destroyed (journals closed, ports released) and the process exits 0
with no traceback, also when the signal comes during start-up, and also when a Ctrl-C lands
while rclpy converts a message (pybind11 turns the KeyboardInterrupt into a RuntimeError). Bad
ROS arguments (a params file that is missing, not valid YAML or of the wrong type, ``-p
rate:=fast`` for a number) end the node with one line naming the argument instead of rcl's
traceback: exit status 2, as for any bad command line. So does a node that refuses its
configuration by raising ``SystemExit("<node>: <why>")`` (a strategy that does not exist, a
damaged session file, an unwritable journal) while it is being built: the message
is printed as one line and the status is 2, which the launcher reads as "not worth respawning"
(playmates.launch.supervisor).

Nodes spin on rclpy's EventsExecutor (``rclpy.experimental``): the middleware pushes it
callbacks and it keeps timers in C++, where the wait-set executors rebuild a wait set of every
entity in Python for each callback (about 1 ms each here; a node woken 50 times a sim second by
/clock spent a third of its CPU on it: docs/physical.md). rclpy 7.1.6, the Jazzy release the
PyPI wheels carry, has an EventsExecutor that never answers a service (fixed in 7.1.11, rclpy
PR #1613), so the node's parameter services are served by a hidden companion node on a
SingleThreadedExecutor in a thread of its own: the same service names
(``<node>/get_parameters``, ...) and the same rclpy ParameterService code, reading and setting
the node's own parameters. That thread wakes only when a service is called. The type
description service is not offered under this executor.

``PLAYMATES_EXECUTOR=single`` runs the node on rclpy's SingleThreadedExecutor instead, with its
own services (the baseline of benchmarks/session_throughput.py).
"""

from __future__ import annotations

import os
import re
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
import rclpy.logging
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    NotInitializedException,
    ParameterException,
)
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_service import ParameterService

__all__ = ["BAD_ARGUMENTS", "EXECUTORS", "executor_kind", "run", "run_nodes"]

#: Exit status of a node whose parameters or ROS arguments are wrong.
BAD_ARGUMENTS = 2
#: The executors ``PLAYMATES_EXECUTOR`` may name.
EXECUTORS = ("events", "single")


def executor_kind() -> str:
    """``events`` (the default) or ``single``, from ``PLAYMATES_EXECUTOR``."""
    kind = os.environ.get("PLAYMATES_EXECUTOR", "").strip().lower() or "events"
    if kind not in EXECUTORS:
        raise ValueError(f"PLAYMATES_EXECUTOR={kind!r} is not one of {', '.join(EXECUTORS)}")
    return kind


class _ParametersOf:
    """The node as rclpy's ParameterService sees it, with services made on the companion node."""

    def __init__(self, node: Node, companion: Node) -> None:
        self._node, self._companion = node, companion

    def get_name(self) -> str:
        return self._node.get_name()

    def create_service(self, *args: Any, **kwargs: Any) -> Any:
        return self._companion.create_service(*args, **kwargs)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._node, name)


class _ParameterServices:
    """Nodes' parameter services on hidden companion nodes, all spun in one thread of their own."""

    def __init__(self) -> None:
        self.executor: SingleThreadedExecutor | None = None
        self.companions: list[Node] = []
        self._hosts: list[_ParametersOf] = []  # ParameterService keeps only a weak reference
        self._services: list[ParameterService] = []
        self.thread: threading.Thread | None = None
        self._stopping = threading.Event()

    def serve(self, node: Node) -> None:
        """Move ``node``'s parameter services to a companion node answered by this thread."""
        for service in list(node.services):  # rclpy's own, which the EventsExecutor would not answer
            node.destroy_service(service)
        # use_global_arguments=False: the command line's -r __node:=<name> would rename it too.
        companion = Node(f"_{node.get_name()}_parameters", namespace=node.get_namespace(),
                         context=node.context, start_parameter_services=False, use_global_arguments=False,
                         parameter_overrides=[Parameter("start_type_description_service", value=False)])
        host = _ParametersOf(node, companion)
        self._hosts.append(host)
        self._services.append(ParameterService(host))
        self.companions.append(companion)
        if self.executor is None:
            self.executor = SingleThreadedExecutor(context=node.context)
        self.executor.add_node(companion)
        if self.thread is None:
            self.thread = threading.Thread(target=self._spin, name="parameter-services", daemon=True)
            self.thread.start()

    def _spin(self) -> None:
        assert self.executor is not None
        # Short waits, not spin(): close() must be able to end this thread and join it.
        try:
            while not self._stopping.is_set() and self.executor.context.ok():
                self.executor.spin_once(timeout_sec=0.25)
        except (ExternalShutdownException, RCLError):
            pass  # the context is shut down: the nodes are stopping

    def close(self) -> None:
        """Stop and join the thread, then destroy the companion nodes.

        Joined, not left as a daemon: a thread still inside rcl's wait when the interpreter
        finalises dies re-taking the GIL, and the C++ frames it unwinds through abort the whole
        process ("terminate called without an active exception", exit status -6).
        """
        self._stopping.set()
        if self.thread is not None:
            self.thread.join(timeout=5.0)
        if self.executor is not None:
            self.executor.shutdown(timeout_sec=1.0)
        for companion in self.companions:
            companion.destroy_node()


def _name() -> str:
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    return (spec.name if spec is not None else sys.argv[0]).rsplit(".", 1)[-1]


def _one_line(exc: BaseException) -> str:
    """rcl's message without its source locations (``, at /project/src/parse.c:841``) and newlines."""
    text = re.sub(r",?\s*at /\S+:\d+", "", str(exc))
    return " ".join(text.split()).rstrip(".")


#: Ctrl-Cs this process received (rclpy passes SIGINT on to Python's handler, which raises
#: KeyboardInterrupt wherever the main thread is).
_interrupted: list[int] = []


#: True once the nodes spin: rclpy's handler has shut the context down by then, which ends the
#: spin loop by itself; a KeyboardInterrupt raised into a callback would instead be logged by
#: the EventsExecutor as a FATAL "Exception in 'subscriptions' callback" with its traceback.
_spinning: list[bool] = [False]


def _on_sigint(signum: int, frame: object) -> None:
    _interrupted.append(signum)
    if not _spinning[0]:
        raise KeyboardInterrupt  # still starting: importing or building a node


def _executor(kind: str) -> Executor:
    if kind == "single":
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def run(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """Run one node in this process; the exit status is 0 on a clean stop."""
    return run_nodes([make_node], args)


def run_nodes(makers: Sequence[Callable[[], Node]], args: list[str] | None = None, name: str | None = None) -> int:
    """Build the nodes in order and spin them on one executor until a signal; 0 on a clean stop."""
    name = name or _name()
    kind = executor_kind()
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_sigint)  # before rclpy.init, which chains to it
    # rcl logs its own "Failed to parse global arguments" before raising; the line below says it.
    rclpy.logging.set_logger_level("rcl", rclpy.logging.LoggingSeverity.FATAL)
    argv = list(sys.argv if args is None else args)
    if kind == "events":
        # No type description service: this EventsExecutor would never answer it, and a server
        # on the graph that nobody answers leaves a client waiting in vain.
        argv += ["--ros-args", "-p", "start_type_description_service:=false"]
    try:
        rclpy.init(args=argv)
    except RCLError as exc:  # rcl parses --ros-args: -p, -r, --params-file
        print(f"{name}: error: its ROS arguments are wrong: {_one_line(exc)}. Check the -p name:=value "
              "overrides and that --params-file names a readable ROS 2 params file "
              "(<node>: ros__parameters: ...).", file=sys.stderr)
        return BAD_ARGUMENTS
    finally:
        rclpy.logging.set_logger_level("rcl", rclpy.logging.LoggingSeverity.UNSET)
    nodes: list[Node] = []
    services = _ParameterServices() if kind == "events" else None
    # Made before the nodes: a signal during start-up shuts the context down, after which no
    # executor can be made, and the loop below then simply ends.
    executor = _executor(kind)
    try:
        for make in makers:
            try:
                node = make()
            except RCLError as exc:  # a node's own --ros-args (in a container) did not parse
                if not rclpy.ok():
                    raise
                print(f"{name}: error: a node's ROS arguments are wrong: {_one_line(exc)}", file=sys.stderr)
                return BAD_ARGUMENTS
            nodes.append(node)
            if services is not None:
                services.serve(node)
            executor.add_node(node)
        # spin_once in a loop, not spin(): the EventsExecutor's spin() does not return when a
        # signal shuts the context down.
        _spinning[0] = True
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.5)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (RCLError, NotInitializedException, RuntimeError):
        # With the context shut down, or a Ctrl-C received, it is the signal's doing: a
        # KeyboardInterrupt raised while rclpy converts a message arrives as pybind11's
        # RuntimeError "Unable to convert call argument".
        if rclpy.ok() and not _interrupted:
            raise
    except (InvalidParameterTypeException, InvalidParameterValueException, ParameterException) as exc:
        print(f"{name}: error: {exc}; fix the parameter (-p name:=value or the params file)", file=sys.stderr)
        return BAD_ARGUMENTS
    except SystemExit as exc:
        if not isinstance(exc.code, str):
            raise
        print(exc.code if exc.code.startswith(f"{name}:") else f"{name}: {exc.code}", file=sys.stderr)
        return BAD_ARGUMENTS
    finally:
        if services is not None:
            services.close()
        for node in reversed(nodes):
            node.destroy_node()
        # An EventsExecutor left to the interpreter's exit aborts the process (its timer thread
        # is still joinable): shut it down here.
        executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown()
    return 0
