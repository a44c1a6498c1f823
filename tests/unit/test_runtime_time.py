"""Time, Duration, clocks, QoSProfile and Parameter values behave like rclpy's."""

from __future__ import annotations

import pytest

from playmates.runtime.clock import Clock, ClockType, ROSClock
from playmates.runtime.duration import Duration, Infinite
from playmates.runtime.errors import DdsRuntimeError
from playmates.runtime.parameter import Parameter
from playmates.runtime.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy, qos_profile_default
from playmates.runtime.time import Time


def test_time_and_duration_arithmetic_and_messages():
    t = Time(seconds=5, nanoseconds=250, clock_type=ClockType.ROS_TIME)
    assert t.seconds_nanoseconds() == (5, 250)
    later = t + Duration(seconds=1.5)
    assert (later - t) == Duration(nanoseconds=1_500_000_000) and later > t
    assert Time.from_msg(later.to_msg()) == later
    assert Duration.from_msg(Duration(seconds=2).to_msg()) == Duration(seconds=2)
    with pytest.raises(TypeError):
        _ = t < Time(seconds=1)  # SYSTEM_TIME vs ROS_TIME
    with pytest.raises(ValueError):
        Time(seconds=-1)
    assert str(Infinite) == "Infinite"


def test_ros_clock_override_and_system_clock():
    clock = Clock(clock_type=ClockType.ROS_TIME)
    assert isinstance(clock, ROSClock) and not clock.ros_time_is_active
    clock._set_ros_time_is_active(True)
    assert clock.now().nanoseconds == 0
    clock.set_ros_time_override(Time(seconds=42, clock_type=ClockType.ROS_TIME))
    assert clock.now() == Time(seconds=42, clock_type=ClockType.ROS_TIME)
    assert Clock().now().clock_type == ClockType.SYSTEM_TIME


def test_qos_profile_defaults_and_validation():
    q = QoSProfile(depth=3)
    assert (q.history, q.depth, q.reliability) == (HistoryPolicy.KEEP_LAST, 3, qos_profile_default.reliability)
    assert QoSProfile(depth=3, reliability=ReliabilityPolicy.BEST_EFFORT) != q
    with pytest.raises(ValueError, match="History and/or depth"):
        QoSProfile()
    with pytest.raises(DdsRuntimeError, match="depht"):
        QoSProfile(depht=3)


def test_parameter_types_follow_rclpy_inference():
    assert Parameter("a", value=1).type_ == Parameter.Type.INTEGER
    assert Parameter("a", value=1.0).type_ == Parameter.Type.DOUBLE
    assert Parameter("a", value=[True]).type_ == Parameter.Type.BOOL_ARRAY
    assert Parameter("a", value=["x"]).type_ == Parameter.Type.STRING_ARRAY
    assert Parameter.from_parameter_msg(Parameter("g", value=[0.5, 1.5]).to_parameter_msg()).value == [0.5, 1.5]
    with pytest.raises(TypeError):
        Parameter("a", value=[1, "x"])
    with pytest.raises(ValueError):
        Parameter("a", Parameter.Type.STRING, 3)
