"""``python -m playmates.launch ...``: the launcher without loading every other subcommand."""

import argparse
import sys

from playmates.launch.cli import register
from playmates.errors import PlaymatesError


def main(argv: list[str] | None = None) -> int:
    """Same as ``playmates launch ...``."""
    parser = argparse.ArgumentParser(prog="playmates")
    register(parser.add_subparsers(dest="command", metavar="COMMAND"))
    args = parser.parse_args(["launch", *(sys.argv[1:] if argv is None else argv)])
    try:
        return int(args.func(args) or 0)
    except PlaymatesError as exc:
        print(f"playmates: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
