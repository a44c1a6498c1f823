"""``python -m playmates.launch ...``: the same as ``playmates launch ...``.

The top-level CLI imports only the module of the command it is given, so this starts as quickly
as a dedicated entry point would.
"""

import sys

from playmates.cli import main as cli_main
from playmates.cli import stop_on_sigterm


def main(argv: list[str] | None = None) -> int:
    """Same as ``playmates launch ...``."""
    stop_on_sigterm()
    return cli_main(["launch", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
