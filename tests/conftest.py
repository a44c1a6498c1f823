"""Test-wide set-up: real DDS on this host only, one DDS domain per pytest run.

Every process a test starts inherits these variables, so nodes, tools and the simulated
hardware talk over Fast DDS on this host only (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST: shared
memory and loopback, no multicast), with the project's Fast DDS profile, and two test runs on
one machine (or a test run beside a running demo, or two pytest-xdist workers) never hear each
other.
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
# Shared helpers for all suites live in tests/support (import support.<module>).
sys.path.insert(0, str(TESTS))

from hypothesis import settings  # noqa: E402

from playmates.launch.dds import local_environment  # noqa: E402

# The hypothesis properties draw the same examples on every run (derandomize), so a failure in
# CI is the same failure on a laptop; HYPOTHESIS_PROFILE=explore draws new ones each run, to hunt
# (`HYPOTHESIS_PROFILE=explore bash scripts/test.sh tests/unit`, run again and again; it found
# the damaged chunk opcode that docs/bags.md now describes).
settings.register_profile("repeatable", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))

os.environ.update(local_environment())
# Fast DDS computes ports from the domain (7400 + 250 x domain): 1..200 stays below 65535,
# and the pid spreads concurrent runs.
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 200))
# pytest-xdist (scripts/test.sh runs tests/unit and tests/node on two workers): the workers
# inherit the controller's domain, so each moves to its own next to it, and `playmates sim`
# without --link-dir gets a link folder of the worker's own.
_WORKER = os.environ.get("PYTEST_XDIST_WORKER", "")
if _WORKER.startswith("gw") and _WORKER[2:].isdigit():
    _index = int(_WORKER[2:])
    os.environ["ROS_DOMAIN_ID"] = str(1 + (int(os.environ["ROS_DOMAIN_ID"]) + _index) % 200)
    os.environ.setdefault("PLAYMATES_SIM_DIR", f"/tmp/playmates-sim-{os.environ['PYTEST_XDIST_TESTRUNUID'][:8]}-{_index}")
# Generated message classes check every field assignment, as the imitation runtime did, so a
# node that puts an int into a float field fails here, not silently on the wire.
os.environ.setdefault("ROS_PYTHON_CHECK_FIELDS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
# A shell without job control starts a background job (`bash scripts/test.sh &`, nohup) with
# SIGINT ignored, every process it starts inherits that, and then Python installs no Ctrl-C
# handler: the tests that stop commands with SIGINT would fail for how the suite was started. A
# handler (not SIG_IGN) is reset to the default on exec, so the commands the tests start get
# their own Ctrl-C back.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_sessionfinish(session, exitstatus):  # noqa: ANN001, ANN201, ARG001 - pytest's hook
    """A test that failed before it stopped a command it started leaves nothing running."""
    from support.processes import stop_left_running

    left = stop_left_running()
    if left:
        print(f"\nstopped {len(left)} process(es) that tests left running: {', '.join(left)}", file=sys.stderr)
