"""Every QoS combination the nodes use, between a real publisher process and listeners here.

Matching follows DDS's request/offer rules, as on ROS 2: a RELIABLE reader does not match a
BEST_EFFORT writer, a TRANSIENT_LOCAL reader does not match a VOLATILE writer, and a late
TRANSIENT_LOCAL reader gets the writer's last ``depth`` samples.
"""

from __future__ import annotations

import pytest
from support.processes import PYTHON, Process, TopicListener

from playmates.runtime.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

RELIABLE = QoSProfile(depth=100)
BEST_EFFORT = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(depth=5, durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture(scope="module")
def talker():
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "support" / "qos_talker.py"
    with Process([PYTHON, str(script)], name="qos_talker") as proc:
        proc.wait_for_line("latched done", timeout=30)
        yield proc


def _numbers(msgs):
    return [int(m.data) for m in msgs]


def test_reliable_to_reliable_loses_nothing(talker):
    with TopicListener("/qos/reliable", "std_msgs/msg/String", RELIABLE) as sub:
        sub.wait_for_publishers(1)
        got = _numbers(sub.wait_for(40, timeout=20))
    assert got == list(range(got[0], got[0] + len(got)))


def test_reliable_writer_serves_best_effort_reader(talker):
    with TopicListener("/qos/reliable", "std_msgs/msg/String", qos_profile_sensor_data) as sub:
        sub.wait_for_publishers(1)
        assert len(sub.wait_for(5, timeout=20)) >= 5


def test_best_effort_to_best_effort_delivers(talker):
    with TopicListener("/qos/best_effort", "std_msgs/msg/String", BEST_EFFORT) as sub:
        sub.wait_for_publishers(1)
        got = _numbers(sub.wait_for(5, timeout=20))
    assert got == sorted(got)


def test_reliable_reader_does_not_match_best_effort_writer(talker):
    with TopicListener("/qos/best_effort", "std_msgs/msg/String", BEST_EFFORT) as witness, \
            TopicListener("/qos/best_effort", "std_msgs/msg/String", RELIABLE) as strict:
        witness.wait_for_publishers(1)
        witness.wait_for(len(witness.messages) + 3, timeout=20)
        strict.spin_for(0.3)
        assert strict.sub.get_publisher_count() == 0
        assert strict.messages == []


@pytest.mark.parametrize("depth", [5, 1])
def test_late_transient_local_reader_gets_the_last_depth_samples(talker, depth):
    with TopicListener("/qos/latched", "std_msgs/msg/String", QoSProfile(depth=depth, durability=DurabilityPolicy.TRANSIENT_LOCAL)) as sub:
        sub.wait_for_publishers(1)
        got = _numbers(sub.wait_for(depth, timeout=20))
        sub.spin_for(0.3)
        got = _numbers(sub.messages)
    if depth == 5:
        assert got == [4, 5, 6, 7, 8]  # the writer keeps its last 5 and replays them all
    else:
        # A depth-1 reader keeps only the newest sample not yet taken: it always ends with 8 and
        # never sees anything older than the writer's history (it may catch the replay midway).
        assert got[-1] == 8 and got == sorted(got) and set(got) <= {4, 5, 6, 7, 8}


def test_late_volatile_reader_gets_no_history(talker):
    with TopicListener("/qos/latched", "std_msgs/msg/String", QoSProfile(depth=10)) as sub:
        sub.wait_for_publishers(1)
        sub.spin_for(0.5)
        assert sub.messages == []


def test_transient_local_reader_does_not_match_volatile_writer(talker):
    with TopicListener("/qos/reliable", "std_msgs/msg/String", RELIABLE) as witness, \
            TopicListener("/qos/reliable", "std_msgs/msg/String", LATCHED) as latched:
        witness.wait_for_publishers(1)
        witness.wait_for(3, timeout=20)
        latched.spin_for(0.3)
        assert latched.sub.get_publisher_count() == 0
        assert latched.messages == []
