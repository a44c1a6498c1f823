"""The ``playmates`` command: one entry point, one subcommand module per concern.

Each subcommand lives beside the code it drives and exposes ``register(subparsers)``, which adds
its parser and sets ``func`` on it. Modules are imported lazily so that ``playmates --help``
stays fast and a broken optional dependency only affects its own subcommand.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
from types import FrameType

from playmates.errors import PlaymatesError

#: (module, commands it registers) per subcommand group; order is the order in --help.
SUBCOMMANDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("playmates.demo", ("demo",)),
    ("playmates.experiments.cli", ("experiment",)),
    ("playmates.physical.cli", ("physical",)),
    ("playmates.view.cli", ("view",)),
    ("playmates.launch.cli", ("launch",)),
    ("playmates.bag.cli", ("bag",)),
    ("playmates.tools.topic", ("topic",)),
    ("playmates.tools.node", ("node",)),
    ("playmates_sim.cli", ("sim",)),
    ("playmates.perception.cli", ("perception",)),
    ("playmates.dynamixel.cli", ("dynamixel",)),
)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """Return the top-level parser with the subcommands registered.

    With ``command`` (the first word of the command line) only the module that provides it is
    imported: some pull in scipy or OpenCV, and ``playmates bag info`` should not wait for them.
    """
    parser = argparse.ArgumentParser(
        prog="playmates",
        description="Jimmy and Jenny: social robot learning of sound-making affordances.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    wanted = [m for m, names in SUBCOMMANDS if command in names]
    for module_name in wanted or [m for m, _ in SUBCOMMANDS]:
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
        parser = build_parser(words[0] if words else None)
        args = parser.parse_args(words)
        if not getattr(args, "func", None):
            parser.print_help()
            return 2
        return int(args.func(args) or 0)
    except PlaymatesError as exc:
        print(f"playmates: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        name = {signal.SIGTERM: "SIGTERM"}.get(_received[0] if _received else signal.SIGINT, "Ctrl-C")
        command = " ".join(["playmates", *words[:1]])
        print(f"{command}: stopped by {name}; everything it started is stopped", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
