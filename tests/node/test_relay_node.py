"""The partner relay node: lossy, duplicating, reordering link in; ordered observations out."""

from __future__ import annotations

import random

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from playmates_ros.records import msg_from_record
from support.processes import TopicListener, TopicPublisher, start_node

RECORDS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def record(seq: int, robot: str = "jenny") -> dict:
    return {"robot": robot, "sequence": seq, "object_id": "small-green",
            "context": {"colour": "green", "size": "small"}, "action_type": "poke",
            "parameters": {"speed": "fast", "distance": "close"}, "sound": seq % 2 == 0,
            "strategy": "same-goal", "demonstration": "goal", "stamp": float(seq)}


def test_relay_restores_order_drops_duplicates_and_reports_a_gap():
    rng = random.Random(7)
    sent = [record(s) for s in range(1, 13) if s != 9]       # 9 is lost on the way
    sent += [record(3), record(5)]                            # duplicates
    sent.append(record(4, robot="jimmy"))                     # not the partner
    rng.shuffle(sent)
    with TopicListener("/jimmy/partner/observation", "playmates_msgs/msg/Interaction", RECORDS) as obs, \
         TopicPublisher("/jenny/interactions", "playmates_msgs/msg/Interaction", RECORDS) as pub, \
         start_node("partner_relay", "-r", "__ns:=/jimmy", "-p", "partner:=jenny",
                    "-p", "gap_timeout:=1.0") as relay:
        relay.wait_for_line("relaying", timeout=20)
        pub.wait_for_subscribers(1)
        for rec in sent:
            pub.publish(msg_from_record(rec))
        obs.wait_for(11, timeout=20)
        obs.spin_for(0.5)
        relay.wait_for_line("gap: jenny interaction", timeout=10)
        relay.wait_for_line("configured partner is 'jenny'", timeout=10)
    sequences = [m.sequence for m in obs.messages]
    assert sequences == [s for s in range(1, 13) if s != 9]
    assert all(m.robot == "jenny" for m in obs.messages)
