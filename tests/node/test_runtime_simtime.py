"""use_sim_time: a node's clock and timers follow /clock (rosgraph_msgs/Clock), like rclpy's TimeSource."""

from __future__ import annotations

import time

from support.processes import TopicPublisher, start_demo, wait_until

from playmates.runtime.messages import get_message
from playmates.runtime.qos import qos_profile_clock

Clock = get_message("rosgraph_msgs/msg/Clock")
Time = get_message("builtin_interfaces/msg/Time")
S = 1_000_000_000


def _ticks(proc):
    return [int(line.split()[1]) for line in proc.stdout_lines if line.startswith("tick ")]


def test_timer_follows_published_clock_and_stops_when_it_stops():
    with start_demo("clock", "-p", "use_sim_time:=true", "-p", "period:=0.1") as probe:
        with TopicPublisher("/clock", "rosgraph_msgs/msg/Clock", qos_profile_clock) as clock:
            clock.wait_for_subscribers(1)
            # Nothing ticks before the first /clock message: sim time is 0.
            assert _ticks(probe) == []
            # Run sim time from 100 s to 102 s in steps of 50 ms, faster than real time.
            for k in range(41):
                ns = 100 * S + k * 50_000_000
                clock.publish(Clock(clock=Time(sec=ns // S, nanosec=ns % S)))
                time.sleep(0.01)
            wait_until(lambda: len(_ticks(probe)) >= 5, 20, what="5 sim-time ticks")
            frozen = len(_ticks(probe))
            clock.spin_for(0.6)  # sim time stands still: no timer may fire
            assert len(_ticks(probe)) == frozen
    ticks = _ticks(probe)
    # Every tick reads a published sim time (multiples of 50 ms from 100 s), never the wall clock.
    assert all(100 * S <= t <= 102 * S and t % 50_000_000 == 0 for t in ticks), ticks
    assert ticks == sorted(ticks)
    # 2 s of sim time at a 0.1 s period: at most 21 ticks (a /clock sample lost on a busy
    # machine skips periods, as rcl timers do, so the lower bound is loose).
    assert 5 <= len(ticks) <= 21


def test_without_sim_time_the_clock_is_wall_time():
    with start_demo("clock", "-p", "period:=0.05") as probe:
        probe.wait_for_line("tick ", timeout=30)
    first = _ticks(probe)[0]
    assert abs(first - time.time_ns()) < 120 * S
