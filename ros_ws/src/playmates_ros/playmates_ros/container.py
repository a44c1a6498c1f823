"""container: several of the graph's nodes in one process, on one executor.

ROS 2's component containers do this for rclcpp nodes; rclpy has none, so this is the same idea
for the playmates nodes: each node keeps its own name, namespace, parameters and remaps (its own
``--ros-args``), so the graph, its topics and parameter services look exactly as with one
process per node, and each node file is unchanged. What is saved is the per-process cost: one
Python interpreter importing numpy, OpenCV and rclpy once instead of six times, one DDS
participant instead of six, and one executor (docs/physical.md measures it).

    python -m playmates_ros.container --node dynamixel --ros-args -r __ns:=/jimmy -p robot:=jimmy \\
                                      --node blob_detector --ros-args -r __ns:=/jimmy ...

A graph description asks for it with ``container: <name>`` on its node entries (docs/launch.md).
A node that fails to start stops the whole container, with its error, as it would stop its own
process; a respawning container brings all its nodes back.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Sequence
from typing import Any

from rclpy.node import Node

from playmates_ros.spin import BAD_ARGUMENTS, run_nodes

__all__ = ["NodeEntry", "main", "node_class", "parse"]

PACKAGE = "playmates_ros"


class NodeEntry:
    """One node of the container: its executable (module of playmates_ros) and its ROS arguments."""

    def __init__(self, executable: str, ros_args: Sequence[str]) -> None:
        self.executable = executable
        self.ros_args = list(ros_args)

    def factory(self) -> Callable[[], Node]:
        cls = node_class(self.executable)
        return lambda: _construct(cls, self.ros_args)


def node_class(executable: str) -> type[Node]:
    """The Node subclass that ``playmates_ros.<executable>`` defines (each node file defines one)."""
    module = importlib.import_module(f"{PACKAGE}.{executable}")
    found = [obj for obj in vars(module).values()
             if isinstance(obj, type) and issubclass(obj, Node) and obj.__module__ == module.__name__]
    if len(found) != 1:
        raise SystemExit(f"container: {PACKAGE}.{executable} defines {len(found)} node classes; "
                         "a node module must define exactly one")
    return found[0]


def _construct(cls: type[Node], ros_args: list[str]) -> Node:
    """``cls()`` with its own command-line arguments, as if it had a process of its own.

    The node files call ``super().__init__("<name>")`` with no options, so the arguments are given
    to rclpy's Node.__init__ for the time of this construction: ``cli_args`` and
    ``use_global_arguments=False``, which is what rclpy's own composition mechanism
    (node options) does.
    """
    original = Node.__init__

    def with_arguments(self: Node, node_name: str, **kwargs: Any) -> None:
        kwargs.setdefault("cli_args", ros_args)
        kwargs.setdefault("use_global_arguments", False)
        original(self, node_name, **kwargs)

    Node.__init__ = with_arguments  # type: ignore[method-assign]
    try:
        return cls()
    finally:
        Node.__init__ = original  # type: ignore[method-assign]


def parse(argv: Sequence[str]) -> list[NodeEntry]:
    """``--node <executable> [--ros-args ...]`` groups, in order."""
    entries: list[NodeEntry] = []
    args = list(argv)
    if not args or args[0] != "--node":
        raise SystemExit("container: give the nodes as --node <executable> --ros-args ..., e.g. "
                         "--node learner --ros-args -r __ns:=/jimmy -p robot:=jimmy")
    while args:
        if args[0] != "--node" or len(args) < 2:
            raise SystemExit(f"container: expected --node <executable>, got {' '.join(args[:2])!r}")
        executable, args = args[1], args[2:]
        cut = args.index("--node") if "--node" in args else len(args)
        entries.append(NodeEntry(executable, args[:cut]))
        args = args[cut:]
    return entries


def main(args: list[str] | None = None) -> int:
    argv = sys.argv[1:] if args is None else args
    entries = parse(argv)
    try:
        makers = [entry.factory() for entry in entries]
    except ImportError as exc:
        print(f"container: error: {exc}; the executables are the node modules of {PACKAGE}", file=sys.stderr)
        return BAD_ARGUMENTS
    # rclpy.init sees no node's arguments: each node gets its own (see _construct).
    return run_nodes(makers, args=["container"], name="container")


if __name__ == "__main__":
    raise SystemExit(main())
