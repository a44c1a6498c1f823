"""playmates topic/node tools against real rclpy node processes, compared with what ros2 prints."""

from __future__ import annotations

import re

from rclpy.qos import QoSProfile
from support.processes import TopicListener, start_playmates, start_talker



def test_topic_list_node_list_and_info_see_a_namespaced_talker():
    with start_talker("-r", "__ns:=/jimmy", "-p", "rate:=5.0") as talker:
        talker.wait_for_line("publishing std_msgs/msg/String")
        with start_playmates("topic", "list", "-t") as listing:
            assert listing.wait_exit(40) == 0
        assert "/jimmy/chatter [std_msgs/msg/String]" in listing.stdout_lines
        with start_playmates("node", "list") as nodes:
            assert nodes.wait_exit(30) == 0
        assert "/jimmy/talker" in nodes.stdout_lines
        assert not any(line.startswith("/_") for line in nodes.stdout_lines), "hidden tool node listed"
        with start_playmates("topic", "info", "/jimmy/chatter") as info:
            assert info.wait_exit(30) == 0
        assert info.stdout_lines[:3] == ["Type: std_msgs/msg/String", "Publisher count: 1", "Subscription count: 0"]
        with TopicListener("/jimmy/chatter", "std_msgs/msg/String") as sub:
            sub.wait_for_publishers(1)
            with start_playmates("topic", "info", "-v", "/jimmy/chatter") as verbose:
                assert verbose.wait_exit(30) == 0
    out = verbose.stdout_lines
    assert "Publisher count: 1" in out and "Subscription count: 1" in out
    assert "Node name: talker" in out and "Node namespace: /jimmy" in out and "Endpoint type: PUBLISHER" in out
    # DDS does not announce a remote writer's history: rclpy (and so ros2) print UNKNOWN for it.
    assert "  Reliability: RELIABLE" in out and "  History (Depth): UNKNOWN" in out
    assert any(line.startswith("Topic type hash: RIHS01_df668c74") for line in out)


def test_echo_once_prints_yaml_like_ros2_and_picks_transient_local():
    # A transient-local talker that already finished: only a TRANSIENT_LOCAL echo can see it.
    with start_talker("-p", "topic:=/latched", "-p", "count:=2", "-p", "rate:=50.0",
                    "-p", "durability:=transient_local") as talker:
        talker.wait_for_line("published 2 messages")
        with start_playmates("topic", "echo", "/latched") as echo:
            echo.wait_for_line("Hello World: 2", timeout=30)
        assert echo.stdout_lines[:4] == ["data: 'Hello World: 1'", "---", "data: 'Hello World: 2'", "---"]
        with start_playmates("topic", "echo", "--once", "/latched", "std_msgs/msg/String") as once:
            assert once.wait_exit(30) == 0
        assert once.stdout_lines == ["data: 'Hello World: 1'", "---"]


def test_pub_once_waits_for_the_subscriber_and_delivers_a_custom_message():
    with TopicListener("/jimmy/arm/action", "playmates_msgs/msg/ArmAction", QoSProfile(depth=10)) as listener:
        values = "{header: auto, id: 4, primitive: poke, parameter: fast, angle: 0.5}"
        with start_playmates("topic", "pub", "-1", "/jimmy/arm/action", "playmates_msgs/msg/ArmAction", values) as pub:
            msgs = listener.wait_for(1, timeout=30)
            assert pub.wait_exit(30) == 0
    msg = msgs[0]
    assert (msg.id, msg.primitive, msg.parameter, msg.angle) == (4, "poke", "fast", 0.5)
    assert msg.header.stamp.sec > 0  # 'auto' filled the header with the current time
    assert "publisher: beginning loop" in pub.stdout_lines


def test_hz_reports_the_talker_rate():
    with start_talker("-p", "rate:=20.0", "-p", "topic:=/fast"):
        with start_playmates("topic", "hz", "/fast") as hz:
            line = hz.wait_for_line(r"average rate: \d", timeout=20)
            hz.wait_for_line(r"average rate: \d", timeout=10, start=hz.lines.index(line) + 1)
    rates = [float(m.group(1)) for m in (re.match(r"average rate: ([\d.]+)", l) for l in hz.stdout_lines) if m]
    assert 8.0 < rates[-1] < 30.0, rates  # 20 Hz, with slack for a loaded machine
    assert any(re.match(r"\tmin: [\d.]+s max: [\d.]+s std dev: [\d.]+s window: \d+", l) for l in hz.stdout_lines)
