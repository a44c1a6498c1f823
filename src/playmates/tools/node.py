"""``playmates node list``: ros2 node's verb, on rclpy."""

from __future__ import annotations

import argparse
import os

from playmates.tools.probe import Probe

__all__ = ["register"]


def _node_list(args: argparse.Namespace) -> int:
    tool = Probe()
    try:
        nodes = tool.settle(lambda: sorted(tool.node.get_fully_qualified_node_names()), args.spin_time)
    finally:
        tool.close()
    own = f"_playmates_cli_{os.getpid()}"
    shown = [n for n in nodes if not n.endswith("/" + own) and (args.all or not n.rsplit("/", 1)[-1].startswith("_"))]
    if args.count_nodes:
        print(len(shown))
    else:
        for n in shown:
            print(n)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``node`` to the ``playmates`` command."""
    node = subparsers.add_parser("node", help="list the nodes of the graph (like ros2 node)",
                                 description="Inspect ROS 2 nodes (like ros2 node), over rclpy.")
    nverbs = node.add_subparsers(dest="verb", metavar="VERB")
    p = nverbs.add_parser("list", help="print the fully qualified names of the nodes seen")
    p.add_argument("-a", "--all", action="store_true", help="also list hidden nodes (names starting with '_')")
    p.add_argument("-c", "--count-nodes", action="store_true", help="print only the number of nodes")
    p.add_argument("--spin-time", type=float, default=3.0, help="longest wait for discovery to settle, s")
    p.set_defaults(func=_node_list)
    node.set_defaults(func=lambda a: (node.print_help(), 2)[1])
