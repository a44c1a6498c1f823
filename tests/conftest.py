"""Test-wide set-up: real DDS on loopback, one DDS domain per pytest run.

Every process a test starts inherits these variables, so nodes, tools and the simulated
hardware talk over Cyclone DDS on 127.0.0.1 only, and two test runs on one machine (or a test
run beside a running demo) never hear each other.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
# Shared helpers for all suites live in tests/support (import support.<module>).
sys.path.insert(0, str(TESTS))

os.environ["CYCLONEDDS_URI"] = (TESTS / "cyclonedds-loopback.xml").as_uri()
# Domains 1..200 keep every port of the range below 65535; the pid spreads concurrent runs.
os.environ.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 200))
os.environ.setdefault("PLAYMATES_BACKEND", "cyclonedds")
os.environ.setdefault("MPLBACKEND", "Agg")
