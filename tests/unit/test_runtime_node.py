"""Node semantics in one process: parameters, names and remaps, executors, sim time, bad input."""

from __future__ import annotations

import pytest

from playmates.runtime.context import Context
from playmates.runtime.errors import (
    DdsRuntimeError,
    InvalidParameterTypeException,
    ParameterAlreadyDeclaredException,
    ParameterNotDeclaredException,
    ParameterUninitializedException,
)
from playmates.runtime.executors import ExternalShutdownException, SingleThreadedExecutor
from playmates.runtime.messages import get_message
from playmates.runtime.node import Node
from playmates.runtime.parameter import Parameter, ParameterDescriptor, SetParametersResult
from playmates.runtime.task import Future

String = get_message("std_msgs/msg/String")


@pytest.fixture
def context():
    ctx = Context()
    ctx.init(["prog", "--ros-args", "-p", "gain:=2.0", "-r", "talker:chatter:=/talk"])
    yield ctx
    ctx.try_shutdown()


def _spin_until(executor, predicate, timeout=10.0):
    import time

    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "condition not reached"
        executor.spin_once(timeout_sec=0.1)


def test_parameters_declare_override_and_types(context):
    node = Node("talker", context=context, parameter_overrides=[Parameter("name", value="jenny")])
    assert node.declare_parameter("gain", 1.0).value == 2.0  # from the global --ros-args
    assert node.declare_parameter("name", "jimmy").value == "jenny"
    assert node.declare_parameter("name2", "x", ignore_override=True).value == "x"
    assert node.get_parameter("use_sim_time").value is False
    with pytest.raises(ParameterAlreadyDeclaredException):
        node.declare_parameter("gain", 3.0)
    with pytest.raises(ParameterNotDeclaredException):
        node.get_parameter("nope")
    assert not node.has_parameter("nope")
    node.declare_parameter("port", Parameter.Type.STRING)
    with pytest.raises(ParameterUninitializedException, match="-p port:="):
        node.get_parameter("port")
    with pytest.raises(InvalidParameterTypeException, match="DOUBLE"):
        Node("other", context=context, cli_args=["--ros-args", "-p", "rate:=10"]).declare_parameter("rate", 1.0)
    got = node.declare_parameters("limits", [("speed", 1.5), ("names", ["a", "b"])])
    assert [p.name for p in got] == ["limits.speed", "limits.names"]
    assert node.get_parameters_by_prefix("limits")["speed"].value == 1.5


def test_set_parameters_results_callbacks_and_rejection_keeps_old_values(context):
    node = Node("tuner", context=context)
    node.declare_parameter("speed", 1.0)
    node.declare_parameter("frozen", 3, ParameterDescriptor(read_only=True))
    seen = []

    def check(params):
        seen.append([(p.name, p.value) for p in params])
        ok = all(p.value <= 5.0 for p in params if p.name == "speed")
        return SetParametersResult(successful=ok, reason="" if ok else "speed above 5.0")

    node.add_on_set_parameters_callback(check)
    results = node.set_parameters([Parameter("speed", value=2.0), Parameter("speed", value=9.0)])
    assert [r.successful for r in results] == [True, False] and results[1].reason == "speed above 5.0"
    assert node.get_parameter("speed").value == 2.0
    assert seen == [[("speed", 2.0)], [("speed", 9.0)]]
    (wrong_type,) = node.set_parameters([Parameter("speed", value="fast")])
    assert not wrong_type.successful and node.get_parameter("speed").value == 2.0
    (frozen,) = node.set_parameters([Parameter("frozen", value=4)])
    assert not frozen.successful and "read-only" in frozen.reason and node.get_parameter("frozen").value == 3


def test_names_namespaces_remaps_and_logger(context):
    node = Node("talker", context=context, cli_args=["--ros-args", "-r", "__ns:=/jimmy", "-r", "cam:=camera/image_raw"])
    assert node.get_fully_qualified_name() == "/jimmy/talker"
    assert node.get_logger().name == "jimmy.talker"
    assert node.resolve_topic_name("chatter") == "/talk"  # node-targeted global rule
    assert node.resolve_topic_name("cam") == "/jimmy/camera/image_raw"
    assert node.resolve_topic_name("~/status") == "/jimmy/talker/status"
    assert node.resolve_topic_name("/diagnostics") == "/diagnostics"
    assert Node("listener", context=context).resolve_topic_name("chatter") == "/chatter"
    with pytest.raises(DdsRuntimeError, match="invalid topic name"):
        node.resolve_topic_name("1bad//name")
    with pytest.raises(DdsRuntimeError, match="invalid node name"):
        Node("bad-name", context=context)
    names = node.get_node_names_and_namespaces()
    assert ("talker", "/jimmy") in names and ("listener", "/") in names


def test_pub_sub_timer_future_and_task_in_one_executor(context):
    node = Node("loop", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    heard, raw = [], []
    node.create_subscription(String, "echo", heard.append, 10)
    node.create_subscription(String, "echo", raw.append, 10, raw=True)
    pub = node.create_publisher(String, "echo", 10)
    ticks = []
    node.create_timer(0.01, lambda: ticks.append(1))
    _spin_until(executor, lambda: pub.get_subscription_count() >= 2)
    pub.publish(String(data="one"))
    pub.publish(bytes(raw[0]) if raw else b"\x00\x01\x00\x00\x04\x00\x00\x00two\x00")
    _spin_until(executor, lambda: len(heard) >= 2 and len(ticks) >= 3)
    assert [m.data for m in heard] == ["one", "two"]
    assert isinstance(raw[0], bytes) and raw[0][:4] == b"\x00\x01\x00\x00"
    future = Future()
    node.create_timer(0.02, lambda: future.done() or future.set_result(42))
    executor.spin_until_future_complete(future, timeout_sec=5)
    assert future.result() == 42
    task = executor.create_task(lambda a, b: a + b, 2, 3)
    executor.spin_until_future_complete(task, timeout_sec=5)
    assert task.result() == 5
    with pytest.raises(DdsRuntimeError, match="expects std_msgs/msg/String"):
        pub.publish(get_message("std_msgs/msg/Header")())


def test_bad_sample_is_logged_with_topic_and_node_keeps_going(context, capfd):
    node = Node("robust", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    heard = []
    node.create_subscription(String, "noisy", heard.append, 10)
    pub = node.create_publisher(String, "noisy", 10)
    _spin_until(executor, lambda: pub.get_subscription_count() >= 1)
    with pytest.raises(DdsRuntimeError, match="really a serialized std_msgs/msg/String"):
        pub.publish(b"\x00\x01\x00\x00\xff\xff\xff\x7f")  # Cyclone itself refuses a broken length
    pub.publish(b"\x00\x01\x00\x00\x03\x00\x00\x00\xff\xfe\x00\x00")  # valid CDR, invalid UTF-8
    pub.publish(String(data="after"))
    _spin_until(executor, lambda: heard)
    assert [m.data for m in heard] == ["after"]
    err = capfd.readouterr().err
    assert "[ERROR]" in err and "[robust]" in err and "dropped a sample on /noisy" in err


def test_callback_exception_ends_spin_like_rclpy_after_naming_it(context, capfd):
    node = Node("crashy", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def boom():
        raise ValueError("bad reading")

    node.create_timer(0.01, boom)
    with pytest.raises(ValueError, match="bad reading"):
        _spin_until(executor, lambda: False)
    assert "timer of /crashy raised ValueError: bad reading" in capfd.readouterr().err


def test_use_sim_time_set_at_runtime_freezes_clock_at_zero_until_clock_arrives(context):
    node = Node("sim", context=context)
    assert node.get_clock().now().nanoseconds > 0
    (result,) = node.set_parameters([Parameter("use_sim_time", value=True)])
    assert result.successful and node.get_clock().ros_time_is_active
    assert node.get_clock().now().nanoseconds == 0
    assert node.count_subscribers("/clock") >= 0 and any(s.topic_name == "/clock" for s in node.subscriptions)
    node.set_parameters([Parameter("use_sim_time", value=False)])
    assert not node.get_clock().ros_time_is_active and node.get_clock().now().nanoseconds > 0


def test_cli_args_outside_ros_args_are_ignored_like_rcl_with_a_warning(context, capfd):
    node = Node("plain", context=context, cli_args=["-r", "__ns:=/elsewhere"])
    assert node.get_namespace() == "/"
    assert "not inside a --ros-args section" in capfd.readouterr().err


def test_shutdown_from_a_callback_runs_nothing_after_it(context):
    node = Node("quitter", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    pub = node.create_publisher(String, "bye", 10)
    calls = []
    node.create_timer(0.01, lambda: (calls.append("first"), context.shutdown()))
    node.create_timer(0.01, lambda: (calls.append("second"), pub.publish(String(data="x"))))
    with pytest.raises(ExternalShutdownException):
        _spin_until(executor, lambda: False)
    assert calls == ["first"]


def test_shutdown_stops_spinning_and_creation(context):
    node = Node("late", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    context.shutdown()
    assert not context.ok()
    with pytest.raises(ExternalShutdownException):
        executor.spin_once(timeout_sec=0.1)
    with pytest.raises(DdsRuntimeError):
        node.create_publisher(String, "x", 10)
