"""``playmates topic list|info|type|find|echo|hz|bw|delay|pub``: ros2 topic's verbs on rclpy.

The verbs, flags, defaults, help texts and printed formats are those of ros2topic 0.32 (Jazzy),
read off its sources (ros2cli has no wheel). Each verb joins the graph as a hidden node
(playmates.tools.probe) and waits for discovery to settle where ros2 asks its daemon; messages
are printed as ``ros2 topic echo`` prints them (playmates.tools.interfaces). Where ros2 ends a
verb with a message (``Unknown topic '/x'``) it is printed alone on stderr with exit status 1.
"""

from __future__ import annotations

import argparse
import math
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

from playmates.tools.errors import ToolError
from playmates.tools.options import (
    Ros2Exit,
    add_node_arguments,
    add_qos_arguments,
    positive_float,
    positive_int,
    qos_from_args,
    qos_given,
    unsigned_int,
)

__all__ = ["register"]

DEFAULT_TRUNCATE_LENGTH = 128
DEFAULT_HZ_WINDOW = 10000
DEFAULT_BW_WINDOW = 100
DEFAULT_DELAY_WINDOW = 10000
DEFAULT_WAIT_TIME = 0.1


# ---------------------------------------------------------------------- shared
def _probe(args: argparse.Namespace, name: str | None = None) -> Any:
    from playmates.tools.probe import Probe

    return Probe(name, use_sim_time=bool(getattr(args, "use_sim_time", False)))


def _names_and_types(tool: Any, args: argparse.Namespace, include_hidden: bool) -> list[tuple[str, list[str]]]:
    from playmates.tools.probe import hidden

    def view() -> list[tuple[str, list[str], int, int]]:
        # The endpoints count too: a subscriber discovered after its topic changes no name or
        # type, and a count read before it came would be printed as final.
        node = tool.node
        return [(n, t, node.count_publishers(n), node.count_subscribers(n))
                for n, t in node.get_topic_names_and_types()]

    topics = tool.settle(view, args.spin_time)
    return [(n, t) for n, t, _, _ in topics if include_hidden or not hidden(n)]


def _expand(tool: Any, topic: str) -> str:
    """ros2's expansion of a topic name against the tool node (``chatter`` -> ``/chatter``)."""
    from rclpy.exceptions import InvalidTopicNameException
    from rclpy.expand_topic_name import expand_topic_name
    from rclpy.validate_full_topic_name import validate_full_topic_name

    try:
        expanded = expand_topic_name(topic, tool.node.get_name(), tool.node.get_namespace())
        validate_full_topic_name(expanded)
    except (ValueError, InvalidTopicNameException) as exc:
        raise Ros2Exit(str(exc)) from None
    return expanded


def _msg_class(tool: Any, topic: str, args: argparse.Namespace, *, blocking: bool) -> Any:
    """ros2topic.api.get_msg_class: the class of the topic's one type, waiting for it if asked."""
    from playmates.tools.interfaces import get_message

    expanded = _expand(tool, topic)

    def lookup() -> str | None:
        for name, types in tool.node.get_topic_names_and_types():
            if name == expanded:
                if len(types) > 1:
                    raise Ros2Exit(f"Cannot echo topic '{topic}', as it contains more than one type: [{', '.join(types)}]")
                return types[0]
        return None

    tool.settle(lambda: lookup(), args.spin_time)
    type_name = lookup()
    if type_name is None:
        print(f"WARNING: topic [{topic}] does not appear to be published yet", flush=True)
        if not blocking:
            return None
        while type_name is None:
            tool.spin(DEFAULT_WAIT_TIME)
            if not tool.ok():
                raise KeyboardInterrupt
            type_name = lookup()
    try:
        return get_message(type_name)
    except ToolError as exc:
        raise Ros2Exit(f"The message type '{type_name}' is invalid: {exc}") from None


def _filter(expr: str | None, flag: str = "--filter") -> Callable[[Any], bool] | None:
    """``--filter EXPR``: a Python expression of ``m`` (the message), as ros2 evaluates it."""
    if not expr:
        return None
    try:
        code = compile(expr, "<filter>", "eval")
    except SyntaxError as exc:
        raise ToolError(f"{flag} {expr!r} is not a Python expression: {exc.msg}; e.g. \"m.data == 'hello'\"") from None

    def passes(m: Any) -> bool:
        try:
            return bool(eval(code, {}, {"m": m}))  # noqa: S307 - the user's own expression, as in ros2
        except Exception as exc:  # noqa: BLE001 - whatever the expression raises, say which and stop
            raise ToolError(f"{flag} {expr!r} failed on a message ({type(exc).__name__}: {exc}); m is the "
                            f"{'field' if not hasattr(m, '__slots__') else 'message'} {m!r:.80}") from None

    return passes


def _spin_until(tool: Any, done: Callable[[], bool], deadline: float | None = None) -> None:
    while tool.ok() and not done():
        if deadline is not None and time.monotonic() >= deadline:
            return
        tool.spin(0.1 if deadline is None else max(0.0, min(0.1, deadline - time.monotonic())))


# ---------------------------------------------------------------------- list / info / type / find
def _topic_list(args: argparse.Namespace) -> int:
    tool = _probe(args)
    try:
        topics = _names_and_types(tool, args, args.include_hidden_topics)
        counts = {n: (tool.node.count_publishers(n), tool.node.count_subscribers(n)) for n, _ in topics} if args.verbose else {}
    finally:
        tool.close()
    if args.count_topics:
        print(len(topics))
    elif topics:
        if args.verbose:
            for is_publisher in (True, False):
                text = ("Published" if is_publisher else "Subscribed") + " topics:\n"
                for name, types in topics:
                    count = counts[name][0 if is_publisher else 1]
                    if count:
                        noun = ("publisher" if is_publisher else "subscriber") + ("s" if count > 1 else "")
                        text += f" * {name} [{', '.join(types)}] {count} {noun}\n"
                print(text)
        else:
            for name, types in topics:
                print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _topic_info(args: argparse.Namespace) -> int:
    tool = _probe(args)
    try:
        topics = dict(_names_and_types(tool, args, True))
        name = args.topic_name
        if name not in topics:
            raise Ros2Exit(f"Unknown topic '{name}'")
        end = "\n\n" if args.verbose else "\n"
        types = topics[name]
        print(f"Type: {types[0] if len(types) == 1 else types}", end=end)
        print(f"Publisher count: {tool.node.count_publishers(name)}", end=end)
        if args.verbose:
            for info in tool.node.get_publishers_info_by_topic(name):
                print(info, end=end)
        print(f"Subscription count: {tool.node.count_subscribers(name)}", end=end)
        if args.verbose:
            for info in tool.node.get_subscriptions_info_by_topic(name):
                print(info, end=end)
    finally:
        tool.close()
    return 0


def _graph_topics(args: argparse.Namespace) -> list[tuple[str, list[str]]]:
    """The graph's topics and their types, from a probe that is closed again."""
    tool = _probe(args)
    try:
        return _names_and_types(tool, args, args.include_hidden_topics)
    finally:
        tool.close()


def _topic_type(args: argparse.Namespace) -> int:
    topics = _graph_topics(args)
    for name, types in topics:
        if name == args.topic_name:
            for t in types:
                print(t)
            return 0
    return 1


def _topic_find(args: argparse.Namespace) -> int:
    topics = _graph_topics(args)
    found = [name for name, types in topics if args.topic_type in types]
    if args.count_topics:
        print(len(found))
    else:
        for name in found:
            print(name)
    return 0


# ---------------------------------------------------------------------- echo
def _choose_echo_qos(tool: Any, topic: str, args: argparse.Namespace) -> Any:
    """ros2 topic echo's choice: the preset, upgraded when every publisher offers more."""
    from rclpy.qos import QoSDurabilityPolicy, QoSPresetProfiles, QoSReliabilityPolicy

    if qos_given(args):
        return qos_from_args(args)
    profile = QoSPresetProfiles.get_from_short_key(args.qos_profile)
    pubs = tool.node.get_publishers_info_by_topic(topic)
    if not pubs:
        return profile
    reliable = sum(ep.qos_profile.reliability == QoSReliabilityPolicy.RELIABLE for ep in pubs)
    latched = sum(ep.qos_profile.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL for ep in pubs)
    if reliable == len(pubs):
        profile.reliability = QoSReliabilityPolicy.RELIABLE
    else:
        if reliable:
            print("Some, but not all, publishers are offering QoSReliabilityPolicy.RELIABLE. Falling back to "
                  "QoSReliabilityPolicy.BEST_EFFORT as it will connect to all publishers")
        profile.reliability = QoSReliabilityPolicy.BEST_EFFORT
    if latched == len(pubs):
        profile.durability = QoSDurabilityPolicy.TRANSIENT_LOCAL
    else:
        if latched:
            print("Some, but not all, publishers are offering QoSDurabilityPolicy.TRANSIENT_LOCAL. Falling back "
                  "to QoSDurabilityPolicy.VOLATILE as it will connect to all publishers")
        profile.durability = QoSDurabilityPolicy.VOLATILE
    return profile


def _lost(status: Any) -> None:
    print(f"A message was lost!!!\n\ttotal count change:{status.total_count_change}"
          f"\n\ttotal count: {status.total_count}", end="---\n", flush=True)


def _topic_echo(args: argparse.Namespace) -> int:
    import yaml

    from playmates.tools.interfaces import get_message, message_to_csv, message_to_yaml

    field = None
    if args.field is not None:
        field = [f for f in args.field.split(".") if f]
        if not field:
            raise Ros2Exit(f"Invalid field value '{args.field}'")
    passes = _filter(args.filter_expr)
    truncate = None if args.full_length else args.truncate_length
    if args.message_type is not None:
        try:
            msg_type = get_message(args.message_type)
        except ToolError as exc:
            raise Ros2Exit(f"The passed message type is invalid: {exc}") from None
    tool = _probe(args)
    state = {"done": False}
    try:
        if args.message_type is None:
            msg_type = _msg_class(tool, args.topic_name, args, blocking=False)
            if msg_type is None:
                raise Ros2Exit("Could not determine the type for the passed topic")
        else:
            tool.settle(lambda: len(tool.node.get_publishers_info_by_topic(_expand(tool, args.topic_name))), args.spin_time)
        topic = _expand(tool, args.topic_name)
        profile = _choose_echo_qos(tool, topic, args)

        def show(msg: Any, info: Any) -> None:
            if state["done"]:
                return
            sub = msg
            if field is not None:
                for part in field:
                    try:
                        sub = getattr(sub, part)
                    except AttributeError as exc:
                        raise Ros2Exit(f"Invalid field '{'.'.join(field)}': {exc}") from None
            if passes is not None and not passes(sub):
                return
            if args.once:
                state["done"] = True
            info = dict(info)
            if not hasattr(sub, "__slots__"):
                if args.include_message_info:
                    print("---Got new message, message info:---")
                    print(info)
                    print("---Message data:---")
                print(f"{sub}\n---", flush=True)
                return
            if args.csv:
                line = message_to_csv(sub, truncate_length=truncate, no_arr=args.no_arr, no_str=args.no_str)
                if args.include_message_info:
                    line = f"{','.join(str(x) for x in info.values())},{line}"
                print(line, flush=True)
                return
            if args.include_message_info:
                print(yaml.dump(info) + "---")
            # One write per message (ros2 prints it with end='---'): a reader never sees half of one.
            print(message_to_yaml(sub, truncate_length=truncate, no_arr=args.no_arr, no_str=args.no_str,
                                  flow_style=args.flow_style) + "---", flush=True)

        callbacks = None
        if not args.no_lost_messages:
            from rclpy.event_handler import SubscriptionEventCallbacks

            callbacks = SubscriptionEventCallbacks(message_lost=_lost)
        try:
            tool.node.create_subscription(msg_type, topic, show, profile, event_callbacks=callbacks, raw=args.raw)
        except Exception as exc:  # noqa: BLE001 - rclpy's UnsupportedEventTypeError, as ros2 falls back
            if type(exc).__name__ != "UnsupportedEventTypeError":
                raise
            tool.node.create_subscription(msg_type, topic, show, profile, raw=args.raw)
        deadline = time.monotonic() + args.timeout if args.timeout else None
        _spin_until(tool, lambda: state["done"], deadline)
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


# ---------------------------------------------------------------------- hz
def _topic_hz(args: argparse.Namespace) -> int:
    from rclpy.clock import Clock, ClockType
    from rclpy.qos import qos_profile_sensor_data

    passes = _filter(args.filter_expr)
    tool = _probe(args)
    try:
        msg_class = _msg_class(tool, args.topic_name, args, blocking=True)
        topic = _expand(tool, args.topic_name)
        clock = Clock(clock_type=ClockType.SYSTEM_TIME) if args.use_wtime else tool.node.get_clock()
        times: list[int] = []
        state = {"t0": -1, "tn": 0, "printed": 0}

        def heard(msg: Any) -> None:
            if passes is not None and not passes(msg):
                return
            now = clock.now().nanoseconds
            if now == 0:
                if times:
                    print("time has reset, resetting counters")
                    times.clear()
                return
            if state["t0"] < 0 or state["t0"] > now:
                state["t0"] = state["tn"] = now
                times.clear()
            else:
                times.append(now - state["tn"])
                state["tn"] = now
            if len(times) > args.window_size:
                del times[0]

        tool.node.create_subscription(msg_class, topic, heard, qos_profile_sensor_data)
        while tool.ok():
            tool.spin(0.1)
            # ros2's get_hz: print at most once per second of message time, not before a second message.
            if not times:
                continue
            if state["printed"] == 0:
                state["printed"] = state["tn"]
                continue
            if state["tn"] < state["printed"] + 1e9:
                continue
            n = len(times)
            mean = sum(times) / n
            rate = 1.0 / mean if mean > 0.0 else 0
            std = math.sqrt(sum((x - mean) ** 2 for x in times) / n)
            state["printed"] = state["tn"]
            print("average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %s"  # noqa: UP031 - ros2's own format
                  % (rate * 1e9, min(times) * 1e-9, max(times) * 1e-9, std * 1e-9, n), flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


# ---------------------------------------------------------------------- bw
def _bytes(value: float, scale: float, unit: str) -> str:
    return f"{value:.0f} B" if scale == 1 else f"{value / scale:.2f} {unit}"


def _topic_bw(args: argparse.Namespace) -> int:
    from rclpy.qos import qos_profile_sensor_data

    tool = _probe(args)
    try:
        msg_class = _msg_class(tool, args.topic, args, blocking=True)
        topic = _expand(tool, args.topic)
        clock = tool.node.get_clock()
        lock = threading.Lock()
        times: list[int] = []
        sizes: list[int] = []

        def heard(data: bytes) -> None:
            with lock:
                times.append(clock.now().nanoseconds)
                sizes.append(len(data))
                if len(times) > args.window:
                    del times[0], sizes[0]

        tool.node.create_subscription(msg_class, topic, heard, qos_profile_sensor_data, raw=True)
        print(f"Subscribed to [{args.topic}]", flush=True)
        next_print = time.monotonic() + 1.0
        while tool.ok():
            tool.spin(max(0.0, min(0.1, next_print - time.monotonic())))
            if time.monotonic() < next_print:
                continue
            next_print += 1.0
            with lock:
                if len(times) < 2:
                    continue
                n, now, t0 = len(times), clock.now().nanoseconds, times[0]
                if now <= t0:
                    print("WARNING: time is reset!", file=sys.stderr)
                    times.clear()
                    sizes.clear()
                    continue
                total = sum(sizes)
                per_s = total / ((now - t0) * 1e-9)
                mean, low, high = total / n, min(sizes), max(sizes)
            scale, unit = (1, "B") if per_s < 1000 else (1000, "KB") if per_s < 1000000 else (1000000, "MB")
            bw, mean_s, low_s, high_s = (_bytes(v, scale, unit) for v in (per_s, mean, low, high))
            print(f"{bw}/s from {n} messages\n\tMessage size mean: {mean_s} min: {low_s} max: {high_s}", flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


# ---------------------------------------------------------------------- delay
def _topic_delay(args: argparse.Namespace) -> int:
    from rclpy.qos import qos_profile_sensor_data
    from rclpy.time import Time

    tool = _probe(args)
    try:
        msg_class = _msg_class(tool, args.topic, args, blocking=True)
        if "header" not in msg_class.get_fields_and_field_types():
            raise Ros2Exit("msg does not have header")
        topic = _expand(tool, args.topic)
        clock = tool.node.get_clock()
        lock = threading.Lock()
        delays: list[int] = []
        state = {"t0": -1, "tn": 0, "printed": 0}

        def heard(msg: Any) -> None:
            now = clock.now()
            with lock:
                if now.nanoseconds == 0:
                    if delays:
                        print("time has reset, resetting counters")
                        delays.clear()
                    return
                if state["t0"] < 0 or state["t0"] > now.nanoseconds:
                    state["t0"] = state["tn"] = now.nanoseconds
                    delays.clear()
                else:
                    delays.append((now - Time.from_msg(msg.header.stamp, clock_type=now.clock_type)).nanoseconds)
                    state["tn"] = now.nanoseconds
                if len(delays) > args.window:
                    del delays[0]

        tool.node.create_subscription(msg_class, topic, heard, qos_profile_sensor_data)
        next_print = time.monotonic() + 1.0
        while tool.ok():
            tool.spin(max(0.0, min(0.1, next_print - time.monotonic())))
            if time.monotonic() < next_print:
                continue
            next_print += 1.0
            with lock:
                if not delays:
                    continue
                if state["tn"] == state["printed"]:
                    print("no new messages", flush=True)
                    continue
                n = len(delays)
                mean = sum(delays) / n
                std = math.sqrt(sum((x - mean) ** 2 for x in delays) / n)
                low, high = min(delays), max(delays)
                state["printed"] = state["tn"]
            print("average delay: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %s"  # noqa: UP031 - ros2's own format
                  % (mean * 1e-9, low * 1e-9, high * 1e-9, std * 1e-9, n), flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


# ---------------------------------------------------------------------- pub
def _nonnegative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise ValueError("Value must be positive or zero")
    return value


def _topic_pub(args: argparse.Namespace) -> int:
    import yaml

    from playmates.tools.interfaces import get_message, message_from_yaml, stamp_fields

    profile = qos_from_args(args)
    times = 1 if args.once else args.times
    wait_matching = args.wait_matching_subscriptions
    if wait_matching is None:
        wait_matching = int(times != 0)
    values = sys.stdin.read() if args.stdin else args.values
    try:
        msg_class = get_message(args.message_type)
    except ToolError as exc:
        raise Ros2Exit(f"The passed message type is invalid: {exc}") from None
    try:
        parsed = yaml.safe_load(values)
    except yaml.YAMLError as exc:
        raise ToolError(f"values for {args.message_type} are not valid YAML: {exc}") from None
    if not isinstance(parsed, dict):
        raise Ros2Exit("The passed value needs to be a dictionary in YAML format")
    if wait_matching == 0 and args.max_wait_time_secs is not None:
        raise Ros2Exit("--max-wait-time-secs option is only effective with --wait-matching-subscriptions, "
                       "--once or --times")
    msg = message_from_yaml(args.message_type, values)  # refuses a wrong field before joining the graph
    tool = _probe(args, args.node_name)
    try:
        pub = tool.node.create_publisher(msg_class, args.topic_name, profile)
        waited = 0.0
        logged = 0
        while pub.get_subscription_count() < wait_matching:
            if not logged:
                print(f"Waiting for at least {wait_matching} matching subscription(s)...", flush=True)
            if args.max_wait_time_secs is not None and args.max_wait_time_secs <= waited:
                raise Ros2Exit(f"Timed out waiting for subscribers: Expected {wait_matching} subcribers but only "
                               f"got {pub.get_subscription_count()} subscribers")
            logged = (logged + 1) % 10
            tool.spin(DEFAULT_WAIT_TIME)
            waited += DEFAULT_WAIT_TIME
            if not tool.ok():
                raise KeyboardInterrupt
        stamps = stamp_fields(msg, parsed)
        print("publisher: beginning loop", flush=True)
        count = 0
        period = 1.0 / args.rate
        next_at = time.monotonic()
        while tool.ok():
            now = tool.node.get_clock().now().to_msg()
            for stamp in stamps:
                stamp.sec, stamp.nanosec = now.sec, now.nanosec
            count += 1
            if args.print and count % args.print == 0:
                print("publishing #%d: %r\n" % (count, msg), flush=True)  # noqa: UP031 - ros2's own format
            pub.publish(msg)
            if times and count >= times:
                break
            next_at += period
            while tool.ok() and (delay := next_at - time.monotonic()) > 0:
                tool.spin(min(delay, 0.1))
            if time.monotonic() - next_at > period:
                next_at = time.monotonic()  # fell behind (a stall): do not burst to catch up
        time.sleep(args.keep_alive)
    except KeyboardInterrupt:
        pass
    finally:
        tool.close()
    return 0


# ---------------------------------------------------------------------- parser
def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``topic`` to the ``playmates`` command."""
    topic = subparsers.add_parser("topic", help="Various topic related sub-commands (like ros2 topic)",
                                  description="Various topic related sub-commands, as ros2 topic has them, over rclpy.")
    topic.add_argument("--include-hidden-topics", action="store_true", help="Consider hidden topics as well")
    verbs = topic.add_subparsers(dest="verb", metavar="Call `playmates topic <command> -h` for more detailed usage.",
                                 title="Commands")
    hidden_flag = {"action": "store_true", "default": argparse.SUPPRESS, "help": "Consider hidden topics as well"}

    p = verbs.add_parser("bw", help="Display bandwidth used by topic", description="Display bandwidth used by topic.")
    p.add_argument("topic", help="Topic name to monitor for bandwidth utilization")
    p.add_argument("--window", "-w", type=positive_int, default=DEFAULT_BW_WINDOW, metavar="WINDOW",
                   help=f"maximum window size, in # of messages, for calculating rate (default: {DEFAULT_BW_WINDOW})")
    add_node_arguments(p, daemon=False)
    p.set_defaults(func=_topic_bw)

    p = verbs.add_parser("delay", help="Display delay of topic from timestamp in header",
                         description="Display delay of topic from timestamp in header.")
    p.add_argument("topic", help="Topic name to calculate the delay for")
    p.add_argument("--window", "-w", type=positive_int, default=DEFAULT_DELAY_WINDOW,
                   help=f"window size, in # of messages, for calculating rate, string to (default: {DEFAULT_DELAY_WINDOW})")
    add_node_arguments(p, daemon=False)
    p.set_defaults(func=_topic_delay)

    p = verbs.add_parser("echo", help="Output messages from a topic", description="Output messages from a topic.")
    add_node_arguments(p)
    p.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    p.add_argument("message_type", nargs="?", help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    add_qos_arguments(p, "subscribe", "sensor_data")
    p.add_argument("--csv", action="store_true",
                   help="Output all recursive fields separated by commas (e.g. for plotting). If "
                        "--include-message-info is also passed, the following fields are prepended: source_timestamp, "
                        "received_timestamp, publication_sequence_number, reception_sequence_number.")
    p.add_argument("--field", type=str, default=None,
                   help="Echo a selected field of a message. Use '.' to select sub-fields. For example, to echo the "
                        "position field of a nav_msgs/msg/Odometry message: 'playmates topic echo /odom --field "
                        "pose.pose.position'")
    p.add_argument("--full-length", "-f", action="store_true",
                   help="Output all elements for arrays, bytes, and string with a length > '--truncate-length', by "
                        "default they are truncated after '--truncate-length' elements with '...'")
    p.add_argument("--truncate-length", "-l", type=unsigned_int, default=DEFAULT_TRUNCATE_LENGTH,
                   help=f"The length to truncate arrays, bytes, and string to (default: {DEFAULT_TRUNCATE_LENGTH})")
    p.add_argument("--no-arr", action="store_true", help="Don't print array fields of messages")
    p.add_argument("--no-str", action="store_true", help="Don't print string fields of messages")
    p.add_argument("--flow-style", action="store_true",
                   help="Print collections in the block style (not available with csv format)")
    p.add_argument("--no-lost-messages", action="store_true", help="Don't report when a message is lost")
    p.add_argument("--raw", action="store_true", help="Echo the raw binary representation")
    p.add_argument("--filter", dest="filter_expr",
                   help="Python expression to filter messages that are printed. Expression can use Python builtins "
                        "as well as m (the message).")
    p.add_argument("--once", action="store_true", help="Print the first message received and then exit.")
    p.add_argument("--timeout", metavar="N", type=positive_float, default=None,
                   help="Set a timeout in seconds for waiting")
    p.add_argument("--include-message-info", "-i", action="store_true", help="Shows the associated message info.")
    p.set_defaults(func=_topic_echo)

    p = verbs.add_parser("find", help="Output a list of available topics of a given type",
                         description="Output a list of available topics of a given type.")
    add_node_arguments(p)
    p.add_argument("topic_type", help="Name of the ROS topic type to filter for (e.g. 'std_msg/msg/String')")
    p.add_argument("-c", "--count-topics", action="store_true", help="Only display the number of topics discovered")
    p.add_argument("--include-hidden-topics", **hidden_flag)
    p.set_defaults(func=_topic_find)

    p = verbs.add_parser("hz", help="Print the average publishing rate to screen",
                         description="Print the average publishing rate to screen.")
    p.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    p.add_argument("--window", "-w", dest="window_size", type=positive_int, default=DEFAULT_HZ_WINDOW, metavar="WINDOW",
                   help=f"window size, in # of messages, for calculating rate (default: {DEFAULT_HZ_WINDOW})")
    p.add_argument("--filter", dest="filter_expr", default=None, metavar="EXPR",
                   help="only measure messages matching the specified Python expression")
    p.add_argument("--wall-time", dest="use_wtime", default=False, action="store_true",
                   help="calculates rate using wall time which can be helpful when clock is not published during "
                        "simulation")
    add_node_arguments(p, daemon=False)
    p.set_defaults(func=_topic_hz)

    p = verbs.add_parser("info", help="Print information about a topic", description="Print information about a topic.")
    add_node_arguments(p)
    p.add_argument("topic_name", help="Name of the ROS topic to get info (e.g. '/chatter')")
    p.add_argument("--verbose", "-v", action="store_true",
                   help="Prints detailed information like the node name, node namespace, topic type, topic type hash, "
                        "GUID, and QoS Profile of the publishers and subscribers to this topic")
    p.set_defaults(func=_topic_info)

    p = verbs.add_parser("list", help="Output a list of available topics", description="Output a list of available topics.")
    add_node_arguments(p)
    p.add_argument("-t", "--show-types", action="store_true", help="Additionally show the topic type")
    p.add_argument("-c", "--count-topics", action="store_true", help="Only display the number of topics discovered")
    p.add_argument("--include-hidden-topics", **hidden_flag)
    p.add_argument("-v", "--verbose", action="store_true", help="List full details about each topic")
    p.set_defaults(func=_topic_list)

    p = verbs.add_parser("pub", help="Publish a message to a topic", description="Publish a message to a topic.")
    p.add_argument("topic_name", help="Name of the ROS topic to publish to (e.g. '/chatter')")
    p.add_argument("message_type", help="Type of the ROS message (e.g. 'std_msgs/String')")
    group = p.add_mutually_exclusive_group()
    group.add_argument("values", nargs="?", default="{}",
                       help="Values to fill the message with in YAML format (e.g. 'data: Hello World'), otherwise the "
                            "message will be published with default values; 'now' stamps a builtin_interfaces/Time "
                            "field and 'auto' a std_msgs/Header at every message")
    group.add_argument("--stdin", action="store_true", help="Read values from standard input")
    p.add_argument("-r", "--rate", metavar="N", type=positive_float, default=1.0, help="Publishing rate in Hz (default: 1)")
    p.add_argument("-p", "--print", metavar="N", type=int, default=1,
                   help="Only print every N-th published message (default: 1)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("-1", "--once", action="store_true", help="Publish one message and exit")
    group.add_argument("-t", "--times", type=_nonnegative_int, default=0, help="Publish this number of times and then exit")
    p.add_argument("-w", "--wait-matching-subscriptions", type=_nonnegative_int, default=None,
                   help='Wait until finding the specified number of matching subscriptions. Defaults to 1 when using '
                        '"-1"/"--once"/"--times", otherwise defaults to 0.')
    p.add_argument("--max-wait-time-secs", type=positive_float, default=None,
                   help="This sets the maximum wait time in seconds if --wait-until-matching-subscriptions is set. By "
                        "default, this flag is not set meaning the subscriber will wait endlessly.")
    p.add_argument("--keep-alive", metavar="N", type=positive_float, default=0.1,
                   help="Keep publishing node alive for N seconds after the last msg (default: 0.1)")
    p.add_argument("-n", "--node-name", help="Name of the created publishing node")
    add_qos_arguments(p, "publish", "default")
    add_node_arguments(p, daemon=False)
    p.set_defaults(func=_topic_pub)

    p = verbs.add_parser("type", help="Print a topic's type", description="Print a topic's type.")
    add_node_arguments(p)
    p.add_argument("topic_name", help="Name of the ROS topic to get type (e.g. '/chatter')")
    p.set_defaults(func=_topic_type)

    topic.set_defaults(func=lambda a: (topic.print_help(), 0)[1])
