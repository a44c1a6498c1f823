"""``playmates node list|info``: ros2 node's verbs on rclpy, with ros2node 0.32's flags and output."""

from __future__ import annotations

import argparse
import sys
from typing import Any, NamedTuple

from playmates.tools.options import Ros2Exit, add_node_arguments

__all__ = ["NodeName", "node_names", "parse_node_name", "register"]

NONUNIQUE_WARNING = ('There are {num_nodes} nodes in the graph with the exact name "{node_name}". '
                     "You are seeing information about only one of them.")


class NodeName(NamedTuple):
    """A node's name, namespace and fully qualified name (ros2node.api.NodeName)."""

    name: str
    namespace: str
    full_name: str


def parse_node_name(node_name: str) -> NodeName:
    """``/jimmy/learner`` (or ``jimmy/learner``) -> its parts."""
    full = node_name if node_name.startswith("/") else "/" + node_name
    namespace, base = full.rsplit("/", 1)
    return NodeName(base, namespace or "/", full)


def _hidden(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("/"))


def node_names(tool: Any, spin_time: float, include_hidden: bool = False) -> list[NodeName]:
    """Every node in the graph but this tool's own (ros2's daemon is not in its own list either)."""
    own = tool.node.get_name()
    found = tool.settle(lambda: sorted(tool.node.get_node_names_and_namespaces()), spin_time)
    out = []
    for name, namespace in found:
        if name == own and namespace == tool.node.get_namespace():
            continue
        if not include_hidden and (not name or name.startswith("_")):
            continue
        out.append(NodeName(name, namespace, namespace + ("" if namespace.endswith("/") else "/") + name))
    return out


def _probe(args: argparse.Namespace) -> Any:
    from playmates.tools.probe import Probe

    return Probe(use_sim_time=bool(getattr(args, "use_sim_time", False)))


def _node_list(args: argparse.Namespace) -> int:
    tool = _probe(args)
    try:
        names = node_names(tool, args.spin_time, args.all)
    finally:
        tool.close()
    if args.count_nodes:
        print(len(names))
    elif names:
        full = sorted(n.full_name for n in names)
        if len(set(full)) < len(full):
            print("WARNING: Be aware that there are nodes in the graph that share an exact name, which can have "
                  "unintended side effects.", file=sys.stderr)
        print(*full, sep="\n")
    return 0


def _print_names_and_types(items: list[tuple[str, list[str]]], include_hidden: bool) -> None:
    print(*["    " + name + ": " + ", ".join(types) for name, types in items if include_hidden or not _hidden(name)],
          sep="\n")


def _node_info(args: argparse.Namespace) -> int:
    from rclpy.action import (
        get_action_client_names_and_types_by_node,
        get_action_server_names_and_types_by_node,
    )

    tool = _probe(args)
    try:
        names = node_names(tool, args.spin_time, args.include_hidden)
        count = [n.full_name for n in names].count(args.node_name)
        if count > 1:
            print(NONUNIQUE_WARNING.format(num_nodes=count, node_name=args.node_name), file=sys.stderr)
        if not count:
            raise Ros2Exit(f"Unable to find node '{args.node_name}'")
        who = parse_node_name(args.node_name)
        node = tool.node
        # A node's endpoints are announced after the node itself: wait until they stop changing.
        tool.settle(lambda: (node.get_subscriber_names_and_types_by_node(who.name, who.namespace),
                             node.get_publisher_names_and_types_by_node(who.name, who.namespace),
                             node.get_service_names_and_types_by_node(who.name, who.namespace)), args.spin_time)
        print(args.node_name)
        sections = (
            ("Subscribers", node.get_subscriber_names_and_types_by_node),
            ("Publishers", node.get_publisher_names_and_types_by_node),
            ("Service Servers", node.get_service_names_and_types_by_node),
            ("Service Clients", node.get_client_names_and_types_by_node),
            ("Action Servers", lambda n, ns: get_action_server_names_and_types_by_node(node, n, ns)),
            ("Action Clients", lambda n, ns: get_action_client_names_and_types_by_node(node, n, ns)),
        )
        for title, query in sections:
            print(f"  {title}:")
            _print_names_and_types(query(who.name, who.namespace), args.include_hidden)
    finally:
        tool.close()
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``node`` to the ``playmates`` command."""
    node = subparsers.add_parser("node", help="Various node related sub-commands (like ros2 node)",
                                 description="Various node related sub-commands, as ros2 node has them, over rclpy.")
    verbs = node.add_subparsers(dest="verb", metavar="Call `playmates node <command> -h` for more detailed usage.",
                                title="Commands")
    p = verbs.add_parser("info", help="Output information about a node", description="Output information about a node.")
    add_node_arguments(p)
    p.add_argument("node_name", help="Node name to request information")
    p.add_argument("--include-hidden", action="store_true", help="Display hidden topics, services, and actions as well")
    p.set_defaults(func=_node_info)

    p = verbs.add_parser("list", help="Output a list of available nodes", description="Output a list of available nodes.")
    add_node_arguments(p)
    p.add_argument("-a", "--all", action="store_true", help="Display all nodes even hidden ones")
    p.add_argument("-c", "--count-nodes", action="store_true", help="Only display the number of nodes discovered")
    p.set_defaults(func=_node_list)
    node.set_defaults(func=lambda a: (node.print_help(), 0)[1])

