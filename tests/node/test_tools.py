"""playmates topic/node tools against real rclpy node processes, compared with what ros2 prints."""

from __future__ import annotations

import re

import yaml
from rclpy.qos import QoSProfile

from support.processes import PYTHON, ROOT, Process, TopicListener, start_playmates, start_talker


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
    rates = [float(m.group(1)) for m in (re.match(r"average rate: ([\d.]+)", printed) for printed in hz.stdout_lines) if m]
    assert 8.0 < rates[-1] < 30.0, rates  # 20 Hz, with slack for a loaded machine
    assert any(re.match(r"\tmin: [\d.]+s max: [\d.]+s std dev: [\d.]+s window: \d+", printed) for printed in hz.stdout_lines)


def test_list_verbose_type_find_and_info_print_as_ros2():
    with start_talker("-r", "__ns:=/jimmy", "-p", "rate:=5.0") as talker:
        talker.wait_for_line("publishing std_msgs/msg/String")
        with start_playmates("topic", "list", "-v", "-s") as listing:  # -s: --use-sim-time, as in ros2
            assert listing.wait_exit(40) == 0
        out = listing.stdout_lines
        assert " * /clock [rosgraph_msgs/msg/Clock] 1 subscriber" in out  # the tool's own clock, with -s
        # ros2topic's show_topic_info: two sections, each ended by an empty line.
        published = out.index("Published topics:")
        assert " * /jimmy/chatter [std_msgs/msg/String] 1 publisher" in out[published:]
        assert out[out.index("Subscribed topics:") - 1] == ""
        with start_playmates("topic", "type", "/jimmy/chatter") as kind, \
             start_playmates("topic", "find", "std_msgs/msg/String") as found, \
             start_playmates("topic", "find", "-c", "std_msgs/msg/String") as counted, \
             start_playmates("topic", "type", "/jimmy/nothing") as none:
            assert kind.wait_exit(40) == 0 and found.wait_exit(40) == 0 and counted.wait_exit(40) == 0
            assert none.wait_exit(40) == 1 and none.stdout_lines == []  # ros2 topic type: exit 1, silent
        assert kind.stdout_lines == ["std_msgs/msg/String"]
        assert found.stdout_lines == ["/jimmy/chatter"] and counted.stdout_lines == ["1"]
        with start_playmates("topic", "info", "/jimmy/nothing") as unknown:
            assert unknown.wait_exit(30) == 1
        assert unknown.stderr_lines == ["Unknown topic '/jimmy/nothing'"]


def test_echo_filter_field_message_info_csv_and_timeout():
    with start_talker("-p", "topic:=/counts", "-p", "type:=std_msgs/msg/Int32", "-p", "values:='{data: $n}'",
                      "-p", "rate:=20.0") as talker:
        talker.wait_for_line("publishing std_msgs/msg/Int32")
        # As in ros2 (Jazzy), --field is applied first and --filter sees the field as m.
        with start_playmates("topic", "echo", "/counts", "--filter", "m % 5 == 0", "--once",
                             "--field", "data") as filtered, \
             start_playmates("topic", "echo", "/counts", "--filter", "m.nope", "--once") as broken, \
             start_playmates("topic", "echo", "/counts", "-i", "--once") as info, \
             start_playmates("topic", "echo", "/counts", "--csv", "-i", "--timeout", "2") as csv:
            assert filtered.wait_exit(40) == 0 and info.wait_exit(40) == 0 and csv.wait_exit(40) == 0
    assert broken.wait_exit(30) == 1 and "Traceback" not in broken.output
    assert "--filter 'm.nope' failed on a message (AttributeError" in broken.stderr_lines[-1]
    value = int(filtered.stdout_lines[0])
    assert value % 5 == 0 and filtered.stdout_lines[1:] == ["---"]
    # -i: yaml.dump of the message info (sorted keys), '---', then the message.
    keys = [line.split(":")[0] for line in info.stdout_lines[:4]]
    assert keys == ["publication_sequence_number", "received_timestamp", "reception_sequence_number", "source_timestamp"]
    assert info.stdout_lines[4] == "---" and re.fullmatch(r"data: \d+", info.stdout_lines[5])
    # --csv -i: the four info fields, then the message's columns; --timeout ended it.
    rows = [line.split(",") for line in csv.stdout_lines]
    assert len(rows) >= 10 and all(len(r) == 5 and r[0].isdigit() and r[4].isdigit() for r in rows)


def test_echo_csv_keeps_an_empty_array_as_an_empty_column_and_truncates_like_ros2():
    values = "{name: [], position: [1.0, 2.0, 3.0], velocity: [], effort: [0.5]}"
    with start_talker("-p", "topic:=/joints", "-p", "type:=sensor_msgs/msg/JointState", "-p", f"values:='{values}'",
                      "-p", "rate:=10.0") as talker:
        talker.wait_for_line("publishing sensor_msgs/msg/JointState")
        with start_playmates("topic", "echo", "/joints", "--csv", "--once") as csv, \
             start_playmates("topic", "echo", "/joints", "--once", "-l", "2") as short:
            assert csv.wait_exit(40) == 0 and short.wait_exit(40) == 0
    # header (stamp sec, nanosec, frame_id), name [], position, velocity [], effort: 8 columns.
    assert csv.stdout_lines[0].split(",") == ["0", "0", "", "", "1.0", "2.0", "3.0", "", "0.5"]
    assert "position:\n- 1.0\n- 2.0\n- '...'" in "\n".join(short.stdout_lines)


def test_pub_node_name_and_max_wait_time():
    with start_playmates("topic", "pub", "--once", "--max-wait-time-secs", "1.5", "/nobody_listens",
                         "std_msgs/msg/String", "{data: x}") as lonely:
        assert lonely.wait_exit(40) == 1
    assert lonely.stderr_lines[-1] == ("Timed out waiting for subscribers: Expected 1 subcribers but only got 0 "
                                       "subscribers")
    with TopicListener("/named", "std_msgs/msg/String", QoSProfile(depth=10)) as listener:
        with start_playmates("topic", "pub", "-t", "60", "-r", "10", "-n", "my_pub", "/named", "std_msgs/msg/String",
                             "{data: hi}") as pub:
            pub.wait_for_line("publisher: beginning loop", timeout=30)
            with start_playmates("node", "list") as nodes:
                assert nodes.wait_exit(30) == 0
            msgs = listener.wait_for(3, timeout=30)
    assert "/my_pub" in nodes.stdout_lines and [m.data for m in msgs[:3]] == ["hi"] * 3


def test_bw_and_delay_report_as_ros2():
    with start_talker("-p", "topic:=/stamped", "-p", "type:=geometry_msgs/msg/PointStamped", "-p", "values:='{header: auto}'",
                      "-p", "rate:=20.0") as talker:
        talker.wait_for_line("publishing geometry_msgs/msg/PointStamped")
        with start_playmates("topic", "bw", "/stamped") as bw, start_playmates("topic", "delay", "/stamped") as delay:
            bw.wait_for_line(r"B/s from \d+ messages", timeout=30)
            delay.wait_for_line(r"average delay: ", timeout=30)
    assert "Subscribed to [/stamped]" in bw.stdout_lines
    assert any(re.fullmatch(r"\tMessage size mean: \d+ B min: \d+ B max: \d+ B", line) for line in bw.stdout_lines)
    lines = delay.stdout_lines
    i = next(i for i, line in enumerate(lines) if line.startswith("average delay: "))
    assert 0.0 <= float(lines[i].split(": ")[1]) < 1.0  # stamped on publish, heard within a second
    assert re.fullmatch(r"\tmin: -?[\d.]+s max: [\d.]+s std dev: [\d.]+s window: \d+", lines[i + 1])


def test_node_info_prints_every_endpoint_as_ros2():
    with start_talker("-r", "__ns:=/jimmy") as talker:
        talker.wait_for_line("publishing std_msgs/msg/String")
        with start_playmates("node", "info", "/jimmy/talker") as info, \
             start_playmates("node", "info", "/jimmy/_talker_parameters", "--include-hidden") as companion, \
             start_playmates("node", "info", "/jimmy/nobody") as missing:
            assert info.wait_exit(40) == 0 and companion.wait_exit(40) == 0 and missing.wait_exit(40) == 1
    out = info.stdout_lines
    assert out[0] == "/jimmy/talker"
    assert out[1:3] == ["  Subscribers:", ""]  # print(*[], sep='\n') prints an empty line
    assert out[out.index("  Publishers:") + 1] == "    /jimmy/chatter: std_msgs/msg/String"
    # Under the EventsExecutor of rclpy 7.1.6 (which answers no service) the node offers none
    # itself: its parameter services are served by its hidden companion (playmates_ros.spin).
    servers = out[out.index("  Service Servers:") + 1:out.index("  Service Clients:")]
    assert servers == [""]
    helper = companion.stdout_lines
    servers = helper[helper.index("  Service Servers:") + 1:helper.index("  Service Clients:")]
    assert "    /jimmy/talker/get_parameters: rcl_interfaces/srv/GetParameters" in servers
    assert out[-4:] == ["  Action Servers:", "", "  Action Clients:", ""]
    assert missing.stderr_lines == ["Unable to find node '/jimmy/nobody'"]


def test_param_list_get_set_dump_over_the_parameter_services(tmp_path):
    params = tmp_path / "talker.yaml"
    params.write_text("/**:\n  ros__parameters:\n    depth: 12\n")
    with start_talker("-r", "__ns:=/jimmy", "-p", "rate:=4.0") as talker:
        talker.wait_for_line("publishing std_msgs/msg/String")
        with start_playmates("param", "list", "/jimmy/talker", "--param-type") as listing:
            assert listing.wait_exit(60) == 0
        with start_playmates("param", "get", "/jimmy/talker", "rate") as got, \
             start_playmates("param", "get", "/jimmy/talker", "topic", "--hide-type") as hidden:
            assert got.wait_exit(60) == 0 and hidden.wait_exit(60) == 0
        with start_playmates("param", "set", "/jimmy/talker", "count", "7") as ok, \
             start_playmates("param", "set", "/jimmy/talker", "rate", "fast") as wrong:
            assert ok.wait_exit(60) == 0 and wrong.wait_exit(60) == 0  # ros2 param set exits 0 on a refusal
        with start_playmates("param", "describe", "/jimmy/talker", "rate") as described, \
             start_playmates("param", "load", "/jimmy/talker", str(params)) as loaded, \
             start_playmates("param", "delete", "/jimmy/talker", "rate") as deleted:
            assert described.wait_exit(60) == 0 and loaded.wait_exit(60) == 0 and deleted.wait_exit(60) == 0
        with start_playmates("param", "dump", "/jimmy/talker") as dump, \
             start_playmates("param", "get", "/jimmy/talker", "no_such_parameter") as unset, \
             start_playmates("param", "get", "/nowhere", "x") as nowhere:
            assert dump.wait_exit(60) == 0 and unset.wait_exit(60) == 1 and nowhere.wait_exit(60) == 1
    assert "  rate (type: double)" in listing.stdout_lines and "  count (type: integer)" in listing.stdout_lines
    assert got.stdout_lines == ["Double value is: 4.0"] and hidden.stdout_lines == ["chatter"]
    assert ok.stdout_lines == ["Set parameter successful"]
    assert wrong.stderr_lines[-1].startswith("Setting parameter failed")
    dumped = yaml.safe_load("\n".join(dump.stdout_lines))
    assert dumped["/jimmy/talker"]["ros__parameters"]["count"] == 7
    assert dumped["/jimmy/talker"]["ros__parameters"]["rate"] == 4.0
    assert dump.stdout_lines[:2] == ["/jimmy/talker:", "  ros__parameters:"]
    assert unset.stderr_lines[-1] == "Parameter not set" and nowhere.stderr_lines[-1] == "Node not found"
    assert described.stdout_lines == ["Parameter name: rate", "  Type: double", "  Constraints:"]
    assert loaded.stdout_lines == ["Set parameter depth successful"]
    assert dumped["/jimmy/talker"]["ros__parameters"]["depth"] == 12
    # rclpy refuses to undeclare a statically typed parameter, and ros2 param delete says so.
    assert deleted.stderr_lines[-1] == "Deleting parameter failed: Static parameter cannot be undeclared"



def test_param_get_of_a_node_that_never_answers_ends_with_a_message_instead_of_waiting_for_ever():
    mute = Process([PYTHON, str(ROOT / "tests" / "support" / "mute_node.py"), "/jimmy"], name="mute")
    with mute:
        mute.wait_for_line("mute and in the graph", timeout=30)
        with start_playmates("param", "get", "/jimmy/mute", "rate") as got:
            assert got.wait_exit(60) == 1
    assert got.stderr_lines[-1].startswith("No reply from the parameter services of node /jimmy/mute to get_parameters")
