"""``playmates launch GRAPH [name:=value ...]``: start a graph, each entry in its own process."""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

from playmates.launch.dds import local_environment
from playmates.launch.errors import LaunchError
from playmates.launch.graph import Graph, NodeSpec, find_graph, load_graph, read_graph
from playmates.launch.supervisor import CRASH_LOOP, CRASH_WINDOW, Supervisor

EPILOG = """\
examples:
  playmates launch robot robot:=jimmy          a named graph (ros_ws/src/playmates_ros/graphs/robot.yaml)
  playmates launch my_graph.yaml --local       a file; DDS on loopback only
  playmates launch robot --show-args           the graph's arguments and defaults
  playmates launch robot --dry-run             print the command lines, start nothing

Ctrl-C (or SIGTERM) stops every process (SIGINT, then SIGTERM, then SIGKILL after the timeouts;
press it again to skip to the next signal). A respawning entry that exits with status 2 (bad
parameters), dies 5 times in a row within 10 s of starting, or dies after its respawn_max_retries
is given up on and stops the graph, with its last lines. The exit status is 1 if a required
process failed or an entry was given up on, else 0.
The format of graph files is in docs/launch.md.
"""


class _IntermixedParser(argparse.ArgumentParser):
    """A parser that accepts options between positionals (``GRAPH --local a:=1 b:=2``).

    argparse's subparsers always call ``parse_known_args``, which stops filling a ``nargs='*'``
    positional at the first option; the intermixed variant does not.
    """

    _intermixing = False

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        if self._intermixing:
            return super().parse_known_args(args, namespace)
        self._intermixing = True
        try:
            return self.parse_known_intermixed_args(args, namespace)
        finally:
            self._intermixing = False


def intermixed(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Let ``parser`` (made by ``add_parser``) take options between its positionals."""
    parser.__class__ = _IntermixedParser
    return parser


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``launch`` subcommand."""
    parser = intermixed(subparsers.add_parser(
        "launch",
        help="start a graph of nodes, each in its own process",
        description="Start the nodes and processes of a graph description (YAML), each in its own "
        "process, with output prefixed by node name, like ros2 launch.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    ))
    parser.add_argument("graph", help="a graph file, or the name of one in ros_ws/src/playmates_ros/graphs/")
    parser.add_argument("assignments", nargs="*", metavar="name:=value", help="graph arguments")
    parser.add_argument(
        "--local",
        action="store_true",
        help="keep DDS on this host (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) with the project's Fast DDS "
        "profile (fastdds.xml: 16 MB shared memory for images); otherwise the environment's DDS settings "
        "are inherited",
    )
    parser.add_argument("--domain-id", type=int, metavar="N", help="set ROS_DOMAIN_ID for every process")
    parser.add_argument("-s", "--show-args", action="store_true", help="list the graph's arguments and exit")
    parser.add_argument("--dry-run", action="store_true",
                        help="print each process's command line, check that every executable and program "
                        "exists, and exit (1 when one does not)")
    parser.add_argument("--status-file", metavar="FILE", type=Path,
                        help="at the end, write why the graph stopped (JSON: reason, and per failed entry its "
                        "label, why and last lines)")
    parser.add_argument(
        "--sigterm-timeout", type=_seconds, default=5.0, metavar="S", help="seconds from SIGINT to SIGTERM (default 5)"
    )
    parser.add_argument(
        "--sigkill-timeout", type=_seconds, default=5.0, metavar="S", help="seconds from SIGTERM to SIGKILL (default 5)"
    )
    parser.add_argument(
        "--crash-loop", type=_count, default=CRASH_LOOP, metavar="N",
        help=f"give up on a respawning entry after N deaths in a row, each within --crash-window of its "
        f"start (default {CRASH_LOOP})")
    parser.add_argument(
        "--crash-window", type=_seconds, default=CRASH_WINDOW, metavar="S",
        help=f"a death within S seconds of the start counts towards --crash-loop (default {CRASH_WINDOW:g})")
    parser.set_defaults(func=main)


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= 1")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds >= 0")
    return value


def show_args(path: str) -> str:
    """The graph's arguments as ``ros2 launch --show-args`` prints them."""
    desc = read_graph(path)
    if not desc.arguments:
        return f"{desc.path}: no arguments\n"
    lines = [f"Arguments of {desc.name} ({desc.path}) (pass arguments as '<name>:=<value>'):", ""]
    for spec in desc.arguments.values():
        lines.append(f"    '{spec.name}':")
        lines.append(f"        {spec.description or 'no description given'}")
        if spec.choices:
            lines.append(f"        Valid choices are: {', '.join(spec.choices)}")
        lines.append(f"        (default: {spec.default!r})" if spec.default is not None else "        (required)")
        lines.append("")
    return "\n".join(lines)


def environment(local: bool, domain_id: int | None) -> dict[str, str]:
    """The environment the processes inherit."""
    env = dict(os.environ)
    if local:
        env.update(local_environment())
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    return env


def dry_run(graph: Graph, supervisor: Supervisor) -> str:
    """One line per process: label, then the command line."""
    lines = [f"# {graph.name}: {graph.path} with {' '.join(f'{k}:={v}' for k, v in graph.arguments.items())}"]
    for proc in supervisor.processes:
        kind = "node" if isinstance(proc.spec, NodeSpec) else "process"
        flags = [] if proc.spec.required else ["required: false"]
        if proc.spec.respawn:
            flags.append("respawn")
        suffix = f"  # {', '.join(flags)}" if flags else ""
        lines.append(f"[{proc.label}] ({kind}) {shlex.join(proc.argv)}{suffix}")
    return "\n".join(lines) + "\n"


def main(args: argparse.Namespace) -> int:
    """Run ``playmates launch``."""
    path = find_graph(args.graph)
    if args.show_args:
        sys.stdout.write(show_args(str(path)))
        return 0
    graph = load_graph(path, args.assignments)
    supervisor = Supervisor(
        graph.entries,
        env=environment(args.local, args.domain_id),
        sigterm_timeout=args.sigterm_timeout,
        sigkill_timeout=args.sigkill_timeout,
        crash_loop=args.crash_loop,
        crash_window=args.crash_window,
    )
    if args.dry_run:
        sys.stdout.write(dry_run(graph, supervisor))
        supervisor.check()  # a missing executable is an error here too, not at the real start
        return 0
    if args.status_file is not None:
        try:
            args.status_file.parent.mkdir(parents=True, exist_ok=True)
            args.status_file.write_text("{}")
        except OSError as exc:
            raise LaunchError(f"--status-file {args.status_file}: {exc.strerror}; nothing was started") from None
    try:
        return supervisor.run()
    finally:
        if args.status_file is not None:
            args.status_file.write_text(json.dumps(supervisor.status(), indent=1) + "\n")
