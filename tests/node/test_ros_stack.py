"""The nodes on ROS 2 Jazzy's own rclpy (from pip) over Fast DDS: what the real stack gives them.

Real processes over real DDS: a node's parameters set from another rclpy node through the
standard parameter services, its log lines on /rosout, playmates_msgs crossing processes, a
clean stop on SIGTERM and SIGINT, and one clear line for bad ROS arguments.
"""

from __future__ import annotations

import signal

import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import KeyValue
from playmates_msgs.msg import Interaction
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from support.processes import (
    TopicListener,
    TopicPublisher,
    start_node,
    start_playmates,
    wait_until,
)

RECORDS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _relay(*args: str):
    return start_node("partner_relay", "-r", "__ns:=/jimmy", "-p", "partner:=jenny", *args)


def _done(probe, send, attempts: int = 5, reply_timeout: float = 4.0):
    """``send()``'s reply; sent again when none comes, as any client of rmw_fastrtps must.

    Its response writer drops a reply to a reader it has not matched yet (ros2/rmw_fastrtps#842),
    which a loaded machine hits right after wait_for_services.
    """
    for _ in range(attempts):
        future = send()
        try:
            wait_until(lambda f=future: (probe.spin_for(0.05), f.done())[1], reply_timeout, what="a reply")
            return future.result()
        except AssertionError:
            future.cancel()
    raise AssertionError(f"no parameter service reply to {attempts} requests, {reply_timeout} s apart")


def test_a_running_nodes_parameters_are_listed_read_and_set_through_the_parameter_services():
    with _relay() as relay, TopicListener("/unused", "std_msgs/msg/Empty") as probe:
        relay.wait_for_line("relaying /jenny/interactions", timeout=30)
        client = AsyncParameterClient(probe.node, "/jimmy/partner_relay")
        assert client.wait_for_services(timeout_sec=20.0)
        names = _done(probe, client.list_parameters).result.names
        assert {"partner", "gap_timeout", "use_sim_time"} <= set(names)
        values = _done(probe, lambda: client.get_parameters(["partner", "gap_timeout"])).values
        assert (values[0].string_value, values[1].double_value) == ("jenny", 5.0)
        results = _done(probe, lambda: client.set_parameters([Parameter("gap_timeout", value=2.5)])).results
        assert results[0].successful
        assert _done(probe, lambda: client.get_parameters(["gap_timeout"])).values[0].double_value == 2.5
        # A value of the wrong type is refused by the node, as rclpy refuses it.
        results = _done(probe, lambda: client.set_parameters([Parameter("gap_timeout", value="soon")])).results
        assert not results[0].successful and "type" in results[0].reason


def test_node_log_lines_reach_rosout_with_the_node_name():
    with TopicListener("/rosout", Log, QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                                                  durability=DurabilityPolicy.TRANSIENT_LOCAL)) as rosout:
        with _relay():
            wait_until(lambda: (rosout.spin_for(0.1), any("relaying /jenny/interactions" in m.msg
                                                          for m in rosout.messages))[1],
                       30, what="the relay's first log line on /rosout")
    line = next(m for m in rosout.messages if "relaying /jenny/interactions" in m.msg)
    assert line.name == "jimmy.partner_relay" and line.level == Log.INFO


def test_a_custom_message_crosses_processes_and_prints_as_ros2_prints_it():
    with TopicPublisher("/jenny/interactions", Interaction, RECORDS) as pub:
        sent = Interaction(robot="jenny", sequence=7, object_id="small-green", action_type="poke",
                           context=[KeyValue(key="colour", value="green")], sound=True, sound_level=-12.5,
                           strategy="social")
        pub.publish(sent)  # transient local: the echo started after it still gets it
        with start_playmates("topic", "echo", "--once", "/jenny/interactions") as echo:
            assert echo.wait_exit(40) == 0
    got = yaml.safe_load("\n".join(echo.stdout_lines[:-1]))
    assert (got["robot"], got["sequence"], got["sound"], got["sound_level"]) == ("jenny", 7, True, -12.5)
    assert got["context"] == [{"key": "colour", "value": "green"}]
    assert echo.stdout_lines[-1] == "---"


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_node_stops_cleanly_on_sigterm_and_sigint(signum):
    with _relay() as relay:
        relay.wait_for_line("relaying /jenny/interactions", timeout=30)
        relay.proc.send_signal(signum)
        assert relay.wait_exit(15) == 0, relay.output
    assert "Traceback" not in relay.output


def test_bad_ros_arguments_end_a_node_with_one_line_naming_them(tmp_path):
    with _relay("-p", "gap_timeout:=soon") as relay:
        assert relay.wait_exit(30) == 2
    assert "gap_timeout" in relay.output and "DOUBLE" in relay.output and "Traceback" not in relay.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("partner_relay:\n  ros__parameters: [1, 2\n")
    with _relay("--params-file", str(bad)) as relay:
        assert relay.wait_exit(30) == 2
    assert "bad.yaml" in relay.output and "params file" in relay.output and "Traceback" not in relay.output


def test_the_tests_run_on_real_rclpy_over_fast_dds_on_this_host():
    import os

    assert rclpy.__file__.endswith("rclpy/__init__.py") and "playmates" not in rclpy.__file__
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert os.environ["FASTRTPS_DEFAULT_PROFILES_FILE"].endswith("fastdds.xml")
    from rclpy.utilities import get_rmw_implementation_identifier

    assert get_rmw_implementation_identifier() == "rmw_fastrtps_cpp"
