"""A session whose graph stops by itself says why, with the failing node's last lines (issue 13 item 4).

It used to end with "the graph stopped by itself; see launch.log" (after the whole timeout when a
node was respawned forever). Here the simulated hardware is given an argument it refuses: the
session ends within a minute, naming the node, why the launcher stopped and what the node said.
"""

from __future__ import annotations

import os
import time

import pytest

from playmates.session import SessionConfig, SessionError, run_session

pytestmark = pytest.mark.graph


def test_a_graph_that_stops_by_itself_is_reported_with_the_reason_and_the_last_lines(tmp_path):
    config = SessionConfig(setting="act50-obj50", strategy="blind-mimicking", budget=2, rtf=1.0,
                           state_dir=str(tmp_path / "state"), domain_id=int(os.environ["ROS_DOMAIN_ID"]),
                           sim_args="--no-such-flag", timeout=600)
    started = time.monotonic()
    with pytest.raises(SessionError) as stopped:
        run_session(config)
    text = str(stopped.value)
    assert time.monotonic() - started < 180
    assert text.startswith("the graph stopped by itself (exit code 1): required process sim exited (exit code 2)")
    assert "sim: required and exited (exit code 2); its last lines:" in text
    assert "unrecognized arguments: --no-such-flag" in text
    assert f"the whole log: {tmp_path / 'state' / 'launch.log'}" in text
