"""The ``playmates`` command: one entry point, one subcommand module per concern.

Each subcommand lives beside the code it drives and exposes ``register(subparsers)``, which adds
its parser and sets ``func`` on it. Modules are imported lazily so that ``playmates --help``
stays fast and a broken optional dependency only affects its own subcommand.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from playmates.errors import PlaymatesError

#: (module, summary) per subcommand group; order is the order in --help.
SUBCOMMANDS: tuple[tuple[str, str], ...] = (
    ("playmates.demo", "run the main job: Jimmy learns from Jenny on simulated hardware"),
    ("playmates.experiments.cli", "the paper's simulation study: figures, tables, claims"),
    ("playmates.physical.cli", "the physical experiment (Sect. 6) on simulated hardware"),
    ("playmates.launch.cli", "start a graph of nodes, each in its own process"),
    ("playmates.bag.cli", "record, play and inspect rosbag2 (MCAP) bags"),
    ("playmates.runtime.cli", "topic and node tools without ROS (like ros2 topic / node)"),
    ("playmates_sim.cli", "the simulated hardware for both robots"),
    ("playmates.perception.cli", "colour calibration and perception tools"),
    ("playmates.dynamixel.cli", "scan and inspect a Dynamixel bus"),
)


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every importable subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="playmates",
        description="Jimmy and Jenny: social robot learning of sound-making affordances.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name, _summary in SUBCOMMANDS:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            # Only a module that is not written yet is skipped; a missing third-party
            # dependency inside an existing module is a real error.
            if exc.name and module_name.startswith(exc.name):
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``playmates`` command line; return the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except PlaymatesError as exc:
        print(f"playmates: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
