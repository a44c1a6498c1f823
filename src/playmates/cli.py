"""The ``playmates`` command: one entry point, one subcommand module per concern.

Each subcommand lives beside the code it drives and exposes ``register(subparsers)``, which adds
its parser and sets ``func`` on it. Modules are imported lazily: ``playmates --help`` and
``--version`` import none of them (the one-line helps are in :data:`SUBCOMMANDS`, and a test
checks them against the modules' own), and ``playmates COMMAND ...`` imports only the module
that provides COMMAND, so a slow import (scipy, OpenCV, rclpy) costs only the commands that need
it. ``--print-completion bash|zsh|tcsh`` prints a shell completion script generated from the
full parser by shtab (argcomplete, which ros2 uses, would import every module at every TAB).
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
from types import FrameType

from playmates.errors import PlaymatesError

__all__ = ["SUBCOMMANDS", "build_parser", "light_parser", "main", "stop_on_sigterm", "version"]

#: (module, command, one-line help) per subcommand; order is the order in --help.
SUBCOMMANDS: tuple[tuple[str, str, str], ...] = (
    ("playmates.demo", "demo", "run the main job: Jimmy learns from Jenny on simulated hardware"),
    ("playmates.experiments.cli", "experiment", "the paper's simulation study: figures, tables, claims"),
    ("playmates.physical.cli", "physical", "the physical experiment (Sect. 6) on simulated hardware"),
    ("playmates.view.cli", "view", "a live web page of the robots, a session or a bag being played"),
    ("playmates.launch.cli", "launch", "start a graph of nodes, each in its own process"),
    ("playmates.bag.cli", "bag", "record, play and inspect rosbag2 (MCAP) bags"),
    ("playmates.tools.topic", "topic", "Various topic related sub-commands (like ros2 topic)"),
    ("playmates.tools.node", "node", "Various node related sub-commands (like ros2 node)"),
    ("playmates.tools.param", "param", "Various param related sub-commands (like ros2 param)"),
    ("playmates.tools.interface", "interface", "Show information about ROS interfaces (like ros2 interface)"),
    ("playmates_sim.cli", "sim", "the simulated hardware for both robots (servo ptys, cameras, microphones, /clock)"),
    ("playmates.perception.cli", "perception", "colour calibration and perception tools"),
    ("playmates.dynamixel.cli", "dynamixel", "scan and inspect a Dynamixel bus"),
)
DESCRIPTION = "Jimmy and Jenny: social robot learning of sound-making affordances."
SHELLS = ("bash", "zsh", "tcsh")


def version() -> str:
    """The installed distribution's version (pyproject.toml)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as dist_version

    try:
        return dist_version("playmates")
    except PackageNotFoundError:
        return "unknown (not installed; pip install -e .)"


class _Version(argparse.Action):
    """``--version`` that looks the version up only when asked."""

    def __init__(self, option_strings: list[str], dest: str = argparse.SUPPRESS, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="print the version and exit")

    def __call__(self, parser: argparse.ArgumentParser, *args: object) -> None:
        print(f"playmates {version()}")
        parser.exit()


class _Completion(argparse.Action):
    """``--print-completion SHELL``: shtab's script for the full parser."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: object,
                 option_string: str | None = None) -> None:
        try:
            import shtab
        except ImportError:
            parser.exit(1, "playmates: error: shell completion needs shtab (pip install shtab)\n")
        print(shtab.complete(build_parser(), shell=str(values)))
        parser.exit()


def _top_parser() -> tuple[argparse.ArgumentParser, argparse._SubParsersAction]:
    parser = argparse.ArgumentParser(prog="playmates", description=DESCRIPTION)
    parser.add_argument("--version", action=_Version)
    parser.add_argument("--print-completion", choices=SHELLS, action=_Completion, metavar="{bash,zsh,tcsh}",
                        help="print a shell completion script, e.g. "
                             "`playmates --print-completion bash > /etc/bash_completion.d/playmates`")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    return parser, sub


def light_parser() -> argparse.ArgumentParser:
    """The top-level parser with each subcommand's one-line help and no module imported."""
    parser, sub = _top_parser()
    for _module, name, help_text in SUBCOMMANDS:
        sub.add_parser(name, help=help_text, add_help=False)
    return parser


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """Return the top-level parser with the subcommands registered.

    With ``command`` (the first word of the command line) only the module that provides it is
    imported: some pull in scipy or OpenCV, and ``playmates bag info`` should not wait for them.
    """
    parser, sub = _top_parser()
    wanted = [entry for entry in SUBCOMMANDS if entry[1] == command]
    for module_name, _name, _help in wanted or SUBCOMMANDS:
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


#: The signal that interrupted the program (what the one line at the end names).
_received: list[int] = []


def _interrupt(signum: int, frame: FrameType | None) -> None:
    _received.append(signum)
    raise KeyboardInterrupt


def stop_on_sigterm() -> None:
    """Make SIGTERM (what a CI runner, ``timeout`` or systemd sends) stop this program as Ctrl-C does."""
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _interrupt)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupt)


def main(argv: list[str] | None = None) -> int:
    """Run the ``playmates`` command line; return the process exit status.

    Run as the program (no ``argv``), SIGTERM stops a command as Ctrl-C does: every command
    cleans up, stops what it started and exits 130, with one line saying so. A caller of
    ``main([...])`` keeps its own signal handling.
    """
    if argv is None:
        stop_on_sigterm()
    words = sys.argv[1:] if argv is None else argv
    try:
        command = next((w for w in words[:1] if not w.startswith("-")), None)
        known = command in {name for _module, name, _help in SUBCOMMANDS}
        # Without a known command there is only the top-level help (or an error) to print.
        parser = build_parser(command) if known else light_parser()
        args = parser.parse_args(words)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return int(args.func(args) or 0)
    except PlaymatesError as exc:
        # ros2's own ending messages ("Node not found") are printed as ros2 prints them.
        print(exc if getattr(exc, "plain", False) else f"playmates: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        name = {signal.SIGTERM: "SIGTERM"}.get(_received[0] if _received else signal.SIGINT, "Ctrl-C")
        command = " ".join(["playmates", *words[:1]])
        print(f"{command}: stopped by {name}; everything it started is stopped", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # `playmates interface list | head`: the reader left; say nothing more.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
