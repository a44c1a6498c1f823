"""The ``main`` of every node: init rclpy, build the node, spin until Ctrl-C or SIGTERM, clean up.

rclpy's own signal handlers turn SIGINT and SIGTERM into ExternalShutdownException inside
spin (or KeyboardInterrupt before it starts), so a node stops with one log line and no
traceback, and its ``destroy_node`` (journals, ports) runs in every case; a Ctrl-C that lands
while rclpy converts a message (pybind11 turns the KeyboardInterrupt into a RuntimeError) too. Bad ROS arguments (a
params file that is not valid YAML, ``-p rate:=fast`` for a number) end the node with one line
naming the argument instead of rcl's traceback: exit status 2, as for any bad command line.
So does a node that refuses its configuration by raising ``SystemExit("<node>: <why>")`` (a
strategy that does not exist, a damaged session file, an unwritable journal), in its
constructor or in a callback: the message is printed as one line and the status is 2, which the
launcher reads as "not worth respawning" (playmates.launch.supervisor).
"""

from __future__ import annotations

import re
import signal
import sys
from collections.abc import Callable

import rclpy
import rclpy.logging
from rclpy._rclpy_pybind11 import RCLError
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

__all__ = ["BAD_ARGUMENTS", "run"]

#: Exit status of a node whose parameters or ROS arguments are wrong.
BAD_ARGUMENTS = 2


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


def _on_sigint(signum: int, frame: object) -> None:
    _interrupted.append(signum)
    raise KeyboardInterrupt


def run(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """Run one node in this process; the exit status is 0 on a clean stop."""
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _on_sigint)  # before rclpy.init, which chains to it
    # rcl logs its own "Failed to parse global arguments" before raising; the line below says it.
    rclpy.logging.set_logger_level("rcl", rclpy.logging.LoggingSeverity.FATAL)
    try:
        rclpy.init(args=sys.argv if args is None else args)
    except RCLError as exc:  # rcl parses --ros-args: -p, -r, --params-file
        print(f"{_name()}: error: its ROS arguments are wrong: {_one_line(exc)}. Check the -p name:=value "
              "overrides and that --params-file names a readable ROS 2 params file "
              "(<node>: ros__parameters: ...).", file=sys.stderr)
        return BAD_ARGUMENTS
    finally:
        rclpy.logging.set_logger_level("rcl", rclpy.logging.LoggingSeverity.UNSET)
    node = None
    # Made before the node: a signal during start-up shuts the context down, after which no
    # executor can be made, and spin() of this one then simply returns.
    executor = SingleThreadedExecutor()
    try:
        node = make_node()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (RCLError, RuntimeError):
        # With the context shut down, or a Ctrl-C received, it is the signal's doing: a
        # KeyboardInterrupt raised while rclpy converts a message arrives as pybind11's
        # RuntimeError "Unable to convert call argument".
        if rclpy.ok() and not _interrupted:
            raise
    except (InvalidParameterTypeException, InvalidParameterValueException, ParameterException) as exc:
        print(f"{_name()}: error: {exc}; fix the parameter (-p name:=value or the params file)", file=sys.stderr)
        return BAD_ARGUMENTS
    except SystemExit as exc:
        if not isinstance(exc.code, str):
            raise
        print(exc.code if exc.code.startswith(f"{_name()}:") else f"{_name()}: {exc.code}", file=sys.stderr)
        return BAD_ARGUMENTS
    finally:
        if node is not None:
            node.destroy_node()
        executor.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown()
    return 0
