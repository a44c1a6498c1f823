"""``playmates topic list|info|echo|hz|pub``: ros2 topic's verbs, flags and output, on rclpy.

Each verb joins the graph as a hidden node (playmates.tools.probe) and waits for discovery to
settle. Messages are printed as ``ros2 topic echo`` prints them (playmates.tools.interfaces).
"""

from __future__ import annotations

import argparse
import copy
import math
import sys
import time
from collections import deque
from typing import Any

from rclpy import qos
from rclpy.duration import Duration
from rclpy.qos import qos_profile_sensor_data

from playmates.tools.errors import ToolError
from playmates.tools.interfaces import (
    get_message,
    message_from_yaml,
    message_to_csv,
    message_to_yaml,
)
from playmates.tools.probe import Probe, hidden

__all__ = ["register"]


def _add_qos_args(parser: argparse.ArgumentParser, default_profile: str) -> None:
    parser.add_argument(
        "--qos-profile",
        choices=["default", "sensor_data", "system_default", "services_default", "parameters", "parameter_events", "action_status_default"],
        help=f"QoS preset to start from (default: {default_profile})",
    )
    parser.add_argument("--qos-depth", type=int, help="queue size (KEEP_LAST depth)")
    parser.add_argument("--qos-history", choices=["keep_last", "keep_all", "system_default"])
    parser.add_argument("--qos-reliability", choices=["reliable", "best_effort", "system_default"])
    parser.add_argument("--qos-durability", choices=["volatile", "transient_local", "system_default"])


def _profile_from_args(args: argparse.Namespace, default_profile: str) -> Any:
    base = qos.QoSPresetProfiles.get_from_short_key(args.qos_profile or default_profile)
    profile = copy.copy(base)
    if args.qos_history:
        profile.history = qos.HistoryPolicy[args.qos_history.upper()]
    if args.qos_depth is not None:
        profile.depth = args.qos_depth
    if args.qos_reliability:
        profile.reliability = qos.ReliabilityPolicy[args.qos_reliability.upper()]
    if args.qos_durability:
        profile.durability = qos.DurabilityPolicy[args.qos_durability.upper()]
    return profile


def _qos_given(args: argparse.Namespace) -> bool:
    return any(getattr(args, k) is not None for k in ("qos_profile", "qos_depth", "qos_history", "qos_reliability", "qos_durability"))


def _wait_for_type(tool: Probe, topic: str, wait: bool) -> str:
    warned = False
    while True:
        for name, types in tool.node.get_topic_names_and_types():
            if name == topic:
                if len(types) > 1:
                    raise ToolError(f"topic {topic} has several types {types}; give the type explicitly")
                return types[0]
        if not wait:
            raise ToolError(f"could not determine the type of {topic}: no publisher or subscriber seen; give TYPE")
        if not warned:
            print(f"WARNING: topic [{topic}] does not appear to be published yet", file=sys.stderr, flush=True)
            warned = True
        tool.spin(0.1)
        if not tool.ok():
            raise KeyboardInterrupt


def _resolve(topic: str) -> str:
    return topic if topic.startswith("/") else "/" + topic


# ---------------------------------------------------------------------- topic list / info
def _topic_list(args: argparse.Namespace) -> int:
    tool = Probe()
    try:
        topics = tool.settle(tool.node.get_topic_names_and_types, args.spin_time)
    finally:
        tool.close()
    for name, types in topics:
        if hidden(name) and not args.include_hidden_topics:
            continue
        if args.count_topics:
            continue
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    if args.count_topics:
        print(len([n for n, _ in topics if args.include_hidden_topics or not hidden(n)]))
    return 0


def _topic_info(args: argparse.Namespace) -> int:
    tool = Probe()
    topic = _resolve(args.topic)
    try:
        topics = dict(tool.settle(tool.node.get_topic_names_and_types, args.spin_time))
        if topic not in topics:
            print(f"Unknown topic '{topic}'", file=sys.stderr)
            return 1
        pubs = tool.node.get_publishers_info_by_topic(topic)
        subs = [s for s in tool.node.get_subscriptions_info_by_topic(topic)]
    finally:
        tool.close()
    print(f"Type: {', '.join(topics[topic])}")
    if args.verbose:
        print()
    print(f"Publisher count: {len(pubs)}")
    if args.verbose:
        print()
        for ep in pubs:
            print(ep)
            print()
    print(f"Subscription count: {len(subs)}")
    if args.verbose:
        for ep in subs:
            print()
            print(ep)
    return 0


# ---------------------------------------------------------------------- echo
def _choose_echo_qos(tool: Probe, topic: str, args: argparse.Namespace) -> Any:
    """ros2 topic echo's choice: sensor_data, upgraded when every publisher offers more."""
    profile = _profile_from_args(args, "sensor_data")
    if _qos_given(args):
        return profile
    pubs = tool.node.get_publishers_info_by_topic(topic)
    if not pubs:
        return profile
    if all(ep.qos_profile.reliability == qos.ReliabilityPolicy.RELIABLE for ep in pubs):
        profile.reliability = qos.ReliabilityPolicy.RELIABLE
    if all(ep.qos_profile.durability == qos.DurabilityPolicy.TRANSIENT_LOCAL for ep in pubs):
        profile.durability = qos.DurabilityPolicy.TRANSIENT_LOCAL
    return profile


def _topic_echo(args: argparse.Namespace) -> int:
    tool = Probe()
    topic = _resolve(args.topic)
    try:
        if args.type:
            type_name = args.type
        else:
            tool.settle(tool.node.get_topic_names_and_types, 1.0)
            type_name = _wait_for_type(tool, topic, wait=True)
        msg_type = get_message(type_name)
        tool.settle(lambda: len(tool.node.get_publishers_info_by_topic(topic)), 3.0)
        profile = _choose_echo_qos(tool, topic, args)
        truncate = None if args.full_length else args.truncate_length
        done = {"n": 0}

        def show(msg: Any) -> None:
            if args.once and done["n"] >= 1:
                return
            if args.raw:
                print(bytes(msg))
            else:
                if args.field:
                    for part in args.field.split("."):
                        msg = getattr(msg, part)
                    if not hasattr(msg, "get_fields_and_field_types"):
                        print(msg)
                        print("---", flush=True)
                        done["n"] += 1
                        return
                if args.csv:
                    print(message_to_csv(msg, truncate_length=truncate, no_arr=args.no_arr, no_str=args.no_str))
                else:
                    text = message_to_yaml(msg, truncate_length=truncate, no_arr=args.no_arr, no_str=args.no_str, flow_style=args.flow_style)
                    print(text + "---")
            sys.stdout.flush()
            done["n"] += 1

        tool.node.create_subscription(msg_type, topic, show, profile, raw=args.raw)
        while tool.ok():
            if args.once and done["n"] >= 1:
                break
            tool.spin(0.25)
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


# ---------------------------------------------------------------------- hz
def _topic_hz(args: argparse.Namespace) -> int:
    tool = Probe()
    topic = _resolve(args.topic)
    try:
        tool.settle(tool.node.get_topic_names_and_types, 1.0)
        type_name = _wait_for_type(tool, topic, wait=True)
        times: deque[float] = deque(maxlen=args.window + 1)
        clock = tool.node.get_clock() if not args.wall_time else None

        def heard(_raw: Any) -> None:
            times.append(time.monotonic() if clock is None or not clock.ros_time_is_active else clock.now().nanoseconds / 1e9)

        tool.node.create_subscription(get_message(type_name), topic, heard, qos_profile_sensor_data, raw=True)
        last_print = time.monotonic()
        last_count = 0
        while tool.ok():
            tool.spin(0.1)
            if time.monotonic() - last_print < 1.0:
                continue
            last_print = time.monotonic()
            if len(times) < 2 or len(times) == last_count and len(times) < (args.window + 1):
                if len(times) < 2:
                    print("no new messages", flush=True)
                continue
            last_count = len(times)
            gaps = [b - a for a, b in zip(list(times)[:-1], list(times)[1:])]
            mean = sum(gaps) / len(gaps)
            std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
            print(f"average rate: {1.0 / mean:.3f}" if mean > 0 else "average rate: inf")
            print(f"\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s std dev: {std:.5f}s window: {len(gaps) + 1}", flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


# ---------------------------------------------------------------------- pub
def _topic_pub(args: argparse.Namespace) -> int:
    msg = message_from_yaml(args.type, args.values)
    times = 1 if args.once else args.times
    wait_matching = args.wait_matching_subscriptions
    if wait_matching is None:
        wait_matching = 1 if times else 0
    tool = Probe()
    topic = _resolve(args.topic)
    try:
        profile = _profile_from_args(args, "default")
        pub = tool.node.create_publisher(type(msg), topic, profile)
        if wait_matching:
            print(f"Waiting for at least {wait_matching} matching subscription(s)...", flush=True)
            while pub.get_subscription_count() < wait_matching:
                if not tool.ok():
                    return 1
                tool.spin(0.05)
        print("publisher: beginning loop", flush=True)
        count = 0
        period = 1.0 / args.rate if args.rate > 0 else None
        next_at = time.monotonic()
        while tool.ok():
            count += 1
            if not args.values or "now" in args.values or "auto" in args.values:
                msg = message_from_yaml(args.type, args.values)
            pub.publish(msg)
            if args.print_nth and count % args.print_nth == 0:
                print(f"publishing #{count}: {msg!r}\n", flush=True)
            if times and count >= times:
                pub.wait_for_all_acked(_duration(max(args.keep_alive, 0.1) + 1.0))
                time.sleep(args.keep_alive)
                break
            if period is None:
                break
            next_at += period
            delay = next_at - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_at = time.monotonic()
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


def _duration(seconds: float) -> Duration:
    return Duration(seconds=seconds)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``topic`` to the ``playmates`` command."""
    topic = subparsers.add_parser("topic", help="list, echo, measure and publish topics (like ros2 topic)",
                                  description="Inspect and publish ROS 2 topics (like ros2 topic), over rclpy.")
    verbs = topic.add_subparsers(dest="verb", metavar="VERB")

    p = verbs.add_parser("list", help="print the topics seen in the graph")
    p.add_argument("-t", "--show-types", action="store_true", help="also print each topic's type")
    p.add_argument("-c", "--count-topics", action="store_true", help="print only the number of topics")
    p.add_argument("--include-hidden-topics", action="store_true", help="also list topics with tokens starting with '_'")
    p.add_argument("--spin-time", type=float, default=3.0, help="longest wait for discovery to settle, s (default 3)")
    p.set_defaults(func=_topic_list)

    p = verbs.add_parser("info", help="type and publisher/subscription counts of a topic")
    p.add_argument("topic", help="topic name, e.g. /jimmy/blobs")
    p.add_argument("-v", "--verbose", action="store_true", help="print every endpoint with its QoS")
    p.add_argument("--spin-time", type=float, default=3.0, help="longest wait for discovery, s")
    p.set_defaults(func=_topic_info)

    p = verbs.add_parser("echo", help="print the messages of a topic as YAML, separated by ---")
    p.add_argument("topic", help="topic name, e.g. /jimmy/blobs")
    p.add_argument("type", nargs="?", help="message type, e.g. playmates_msgs/msg/BlobArray (found from the graph if omitted)")
    p.add_argument("--once", action="store_true", help="print the first message and exit")
    p.add_argument("--csv", action="store_true", help="one comma-separated line per message")
    p.add_argument("--field", help="print only this (dotted) field, e.g. header.stamp")
    p.add_argument("--full-length", "-f", action="store_true", help="do not truncate long arrays and strings")
    p.add_argument("--truncate-length", "-l", type=int, default=128, help="truncate arrays and strings longer than this (default 128)")
    p.add_argument("--no-arr", action="store_true", help="do not print array contents")
    p.add_argument("--no-str", action="store_true", help="do not print string contents")
    p.add_argument("--flow-style", action="store_true", help="print collections in YAML flow style")
    p.add_argument("--raw", action="store_true", help="print the serialized CDR bytes")
    _add_qos_args(p, "sensor_data")
    p.set_defaults(func=_topic_echo)

    p = verbs.add_parser("hz", help="print the publishing rate of a topic every second")
    p.add_argument("topic", help="topic name")
    p.add_argument("--window", "-w", type=int, default=10000, help="number of messages the statistics cover (default 10000)")
    p.add_argument("--wall-time", action="store_true", help="use wall time even under use_sim_time")
    p.set_defaults(func=_topic_hz)

    p = verbs.add_parser("pub", help="publish a message built from YAML, at a rate or once")
    p.add_argument("topic", help="topic name, e.g. /jimmy/cmd_vel")
    p.add_argument("type", help="message type, e.g. geometry_msgs/msg/Twist")
    p.add_argument("values", nargs="?", default="", help="YAML of the fields, e.g. \"{linear: {x: 0.1}}\"; 'now' for a stamp, 'auto' for a header")
    p.add_argument("-r", "--rate", type=float, default=1.0, help="publishing rate, Hz (default 1)")
    p.add_argument("-1", "--once", action="store_true", help="wait for a subscriber, publish once, exit")
    p.add_argument("-t", "--times", type=int, default=0, help="publish this many times, then exit")
    p.add_argument("-w", "--wait-matching-subscriptions", type=int, help="wait for this many subscriptions first (default 1 with -1/-t)")
    p.add_argument("-p", "--print", dest="print_nth", type=int, default=1, help="print every Nth message (0: never)")
    p.add_argument("--keep-alive", type=float, default=0.1, help="stay this long after the last message, s (default 0.1)")
    _add_qos_args(p, "default")
    p.set_defaults(func=_topic_pub)

    topic.set_defaults(func=lambda a: (topic.print_help(), 2)[1])
