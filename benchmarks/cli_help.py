"""How fast the command line answers: ``playmates --help`` and ``--version`` beside the eager parser.

Run: .venv/bin/python benchmarks/cli_help.py [--runs N]

Each figure is the median wall time of N fresh interpreters (what a user waits for, start-up
included). The baseline, measured in the same run, is the parser as it was built before
issue 18: every subcommand module imported to register its parser (scipy through the
simulation, OpenCV, rclpy), which is what ``playmates --help`` cost then. Also shown: a bare
``python -c pass`` (the interpreter and the ROS wheels' start-up hook alone) and one
subcommand's help (``playmates bag --help``, which imports only its own module). The floor from
issue 18 is 0.5 s for ``playmates --help``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

CASES = {
    "python -c pass": ["-c", "pass"],
    "playmates --help": ["-m", "playmates.cli", "--help"],
    "playmates --version": ["-m", "playmates.cli", "--version"],
    "playmates bag --help": ["-m", "playmates.cli", "bag", "--help"],
    "eager parser --help (baseline)": ["-c", "from playmates.cli import build_parser; build_parser().print_help()"],
}


def median_wall(argv: list[str], runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run([sys.executable, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=7, help="fresh interpreters per case (default 7)")
    args = parser.parse_args()
    results = {name: median_wall(argv, args.runs) for name, argv in CASES.items()}
    for name, seconds in results.items():
        print(f"{name:34s} {seconds:7.3f} s (median of {args.runs})")
    baseline = results["eager parser --help (baseline)"]
    fast = results["playmates --help"]
    print(f"playmates --help is {baseline / fast:.1f}x faster than the eager parser; floor 0.5 s: "
          f"{'met' if fast < 0.5 else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
