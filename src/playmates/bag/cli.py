"""``playmates bag record|play|info|reindex``: rosbag2 (MCAP) bags, recorded and played over rclpy."""

from __future__ import annotations

import argparse
import logging
import math
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from playmates.bag.errors import BagError
from playmates.launch.cli import intermixed
from playmates.tools.options import Ros2Exit

log = logging.getLogger("playmates.bag")

RECORD_EPILOG = """\
examples:
  playmates bag record -a                          every topic, also ones that appear later
  playmates bag record -o session1 --topics /jimmy/interactions /jenny/interactions
  playmates bag record -a --exclude-regex '/camera/' --duration 60
  playmates bag record -e '^/jimmy/' -d 60 --compression-mode file --compression-format zstd

Each topic is subscribed once it has a publisher, with the QoS its publishers offer (reliable /
transient local only if all of them are), and recorded with the receive time (the /clock time
with --use-sim-time). Ctrl-C (or SIGTERM) stops and finishes the bag; a killed recorder's bag is
repaired by `playmates bag reindex`. With --start-paused, SPACE on the terminal (or SIGUSR1)
starts and pauses the recording. --duration is playmates' own (rosbag2 has none).
"""

PLAY_EXAMPLES = """\
examples:
  playmates bag play session1
  playmates bag play session1 --rate 2 --topics /jimmy/interactions
  playmates bag play session1 --remap /jimmy/interactions:=/replay/interactions --loop
  playmates bag play session1 --clock --start-offset 10    (publish /clock at 40 Hz)
  playmates bag play session1 -p                            (paused: SPACE or SIGUSR1 starts it)

Put BAG before --topics and --remap (which take several values).
"""

#: rosbag2's minimum split size for MCAP (MCAPStorage::get_minimum_split_file_size).
MIN_SPLIT_SIZE = 1024


def _error(text: str) -> Ros2Exit:
    """rosbag2's ``print_error``: ``[ERROR] [ros2bag]: ...``."""
    return Ros2Exit(f"[ERROR] [ros2bag]: {text}")


def _warn(text: str) -> None:
    print(f"[WARN] [ros2bag]: {text}")


def _check_positive_float(value: str) -> float:
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value} is not the valid type (float)") from None
    if not number > 0.0 or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"{value} is not in the valid range (> 0.0)")
    return number


def _check_not_negative_float(value: str) -> float:
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value} is not the valid type (float)") from None
    if number < 0.0 or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"Value {value} is less than zero.")
    return number


def _check_not_negative_int(value: str) -> int:
    try:
        number = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value} is not the valid type (int)") from None
    if number < 0:
        raise argparse.ArgumentTypeError(f"Value {value} is less than zero.")
    return number


def _check_path_exists(value: str) -> str:
    if os.path.exists(value):
        return value
    raise argparse.ArgumentTypeError(f"Bag path '{value}' does not exist!")


def _duration(value: str) -> float:
    """``--duration S``: a finite number of seconds above 0 (issue 13: -1 recorded an empty bag)."""
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is not a number of seconds") from None
    if not math.isfinite(number) or number <= 0:
        raise argparse.ArgumentTypeError(f"{value} is not a duration: give the seconds to record, > 0 "
                                         "(leave --duration out to record until Ctrl-C)")
    return number


def _add_storage(parser: argparse.ArgumentParser, reader: bool) -> None:
    if reader:
        parser.add_argument("-s", "--storage", default="", choices=["mcap"],
                            help="Storage implementation of bag. By default attempts to detect automatically - use "
                                 "this argument to override.")
    else:
        parser.add_argument("-s", "--storage", default="mcap", choices=["mcap"],
                            help="Storage identifier to be used, defaults to '%(default)s'.")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag`` with its subcommands."""
    parser = subparsers.add_parser(
        "bag",
        help="record, play and inspect rosbag2 (MCAP) bags",
        description="Record, play and inspect rosbag2 bags with MCAP storage, like ros2 bag (rosbag2 Jazzy's verbs "
        "and flags), over rclpy (rosbags writes and reads the files). The bags open with ros2 bag, rosbags and any "
        "MCAP reader.",
    )
    sub = parser.add_subparsers(dest="bag_command", metavar="SUBCOMMAND")
    parser.set_defaults(func=lambda _args: (parser.print_help(), 2)[1])

    rec = intermixed(
        sub.add_parser(
            "record",
            help="Record ROS data to a bag",
            description="Record ROS data to a bag (a rosbag2 bag directory with MCAP storage).",
            epilog=RECORD_EPILOG,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
    )
    rec.add_argument("-o", "--output", help="Destination of the bagfile to create, defaults to a timestamped folder "
                                            "in the current directory.")
    _add_storage(rec, reader=False)
    # rosbag2 makes these two mutually exclusive; intermixed parsing cannot, so _record_options does.
    rec.add_argument("topics_positional", type=str, default=[], metavar="[Topic ...]", nargs="*",
                        help="Space-delimited list of topics to record. (deprecated)")
    rec.add_argument("--topics", type=str, default=[], metavar="Topic", nargs="+",
                        help="Space-delimited list of topics to record.")
    rec.add_argument("--topic-types", nargs="+", default=[], metavar="TopicType",
                     help="Space-delimited list of topic types to record.")
    rec.add_argument("-a", "--all", action="store_true", help="Record all topics and services (Exclude hidden topic).")
    rec.add_argument("--all-topics", action="store_true", help="Record all topics (Exclude hidden topic).")
    rec.add_argument("-e", "--regex", default="",
                     help="Record only topics and services containing provided regular expression. Note: --all, "
                          "--all-topics or --all-services will override --regex.")
    rec.add_argument("--exclude-regex", "-x", default="",
                     help="Exclude topics and services containing provided regular expression. Works on top of --all, "
                          "--all-topics, --all-services, --topics, --services or --regex.")
    rec.add_argument("--exclude-topic-types", type=str, default=[], metavar="ExcludeTopicTypes", nargs="+",
                     help="Space-delimited list of topic types not being recorded. Works on top of --all, --all-topics, "
                          "--topics or --regex.")
    rec.add_argument("--exclude-topics", type=str, metavar="Topic", nargs="+",
                     help="Space-delimited list of topics not being recorded. Works on top of --all, --all-topics, "
                          "--topics or --regex.")
    rec.add_argument("--include-unpublished-topics", action="store_true",
                     help="Discover and record topics which have no publisher. Subscriptions on such topics will be "
                          "made with default QoS unless otherwise specified in a QoS overrides file.")
    rec.add_argument("--include-hidden-topics", action="store_true",
                     help="Discover and record hidden topics as well. These are topics used internally by ROS 2 "
                          "implementation.")
    rec.add_argument("--no-discovery", action="store_true",
                     help="Disables topic auto discovery during recording: only topics present at startup will be "
                          "recorded.")
    rec.add_argument("-p", "--polling-interval", type=int, default=100,
                     help="Time in ms to wait between querying available topics for recording. It has no effect if "
                          "--no-discovery is enabled.")
    rec.add_argument("--ignore-leaf-topics", action="store_true", help="Ignore topics without a subscription.")
    rec.add_argument("-f", "--serialization-format", default="", choices=["cdr"],
                     help="The rmw serialization format in which the messages are saved, defaults to the rmw currently "
                          "in use.")
    rec.add_argument("-b", "--max-bag-size", type=int, default=0,
                     help="Maximum size in bytes before the bagfile will be split. Default: %(default)d, recording "
                          "written in single bagfile and splitting is disabled.")
    rec.add_argument("-d", "--max-bag-duration", type=int, default=0,
                     help="Maximum duration in seconds before the bagfile will be split. Default: %(default)d, "
                          "recording written in single bagfile and splitting is disabled. If both splitting by size "
                          "and duration are enabled, the bag will split at whichever threshold is reached first.")
    rec.add_argument("--max-cache-size", type=int, default=100 * 1024 * 1024,
                     help="Maximum size (in bytes) of messages to hold in each buffer of cache. Default: %(default)d. "
                          "(Here: pending data is written at least every second, and when it exceeds this size.)")
    rec.add_argument("--disable-keyboard-controls", action="store_true", default=False,
                     help="disables keyboard controls for recorder")
    rec.add_argument("--start-paused", action="store_true", default=False,
                     help="Start the recorder in a paused state (SPACE on the terminal, or SIGUSR1, resumes it).")
    rec.add_argument("--use-sim-time", action="store_true", default=False,
                     help="Use simulation time for message timestamps by subscribing to the /clock topic. Until first "
                          "/clock message is received, no messages will be written to bag.")
    rec.add_argument("--node-name", type=str, default="rosbag2_recorder",
                     help="Specify the recorder node name. Default is %(default)s.")
    rec.add_argument("--custom-data", type=str, metavar="KEY=VALUE", nargs="*",
                     help="Space-delimited list of key=value pairs. Store the custom data in metadata under the "
                          '"rosbag2_bagfile_information/custom_data". The key=value pair can appear more than once. '
                          "The last value will override the former ones.")
    rec.add_argument("--log-level", type=str, default="info", choices=["debug", "info", "warn", "error", "fatal"],
                     help="Logging level.")
    rec.add_argument("--compression-queue-size", type=int, default=1,
                     help="Number of files or messages that may be queued for compression before being dropped.  "
                          "Default is %(default)d.")
    rec.add_argument("--compression-threads", type=int, default=0,
                     help="Number of files or messages that may be compressed in parallel. Default is %(default)d, "
                          "which will be interpreted as the number of CPU cores.")
    rec.add_argument("--compression-threads-priority", type=int, default=0,
                     help='Compression threads scheduling priority: the "nice" value, -20 to +19. Default is '
                          "%(default)d.")
    rec.add_argument("--compression-mode", type=str, default="none", choices=["none", "file", "message"],
                     help="Choose mode of compression for the storage. Default: %(default)s.")
    rec.add_argument("--compression-format", type=str, default="", choices=["zstd"],
                     help="Choose the compression format/algorithm. Has no effect if no compression mode is chosen. "
                          "Default: %(default)s.")
    rec.add_argument("--duration", type=_duration, metavar="S",
                     help="stop after S seconds (playmates' own; rosbag2 records until Ctrl-C)")
    rec.set_defaults(func=record_main)

    play = intermixed(sub.add_parser(
        "play",
        help="Play back ROS data from a bag",
        description="Play back ROS data from a bag, with its original timing and QoS.",
        epilog=PLAY_EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    ))
    play.add_argument("bag_path", type=_check_path_exists, metavar="bag_path", help="Bag to open")
    _add_storage(play, reader=True)
    play.add_argument("--read-ahead-queue-size", type=int, default=1000,
                      help="size of message queue rosbag tries to hold in memory to help deterministic playback. "
                           "(Here messages are read as they are due.)")
    play.add_argument("-r", "--rate", type=_check_positive_float, default=1.0,
                      help="rate at which to play back messages. Valid range > 0.0.")
    play.add_argument("--topics", type=str, default=[], metavar="topic", nargs="+",
                      help="Space-delimited list of topics to play.")
    play.add_argument("-e", "--regex", default="", help="Play only topics and services matches with regular expression.")
    play.add_argument("-x", "--exclude-regex", default="",
                      help="regular expressions to exclude topics and services from replay.")
    play.add_argument("--exclude-topics", type=str, default=[], metavar="topic", nargs="+",
                      help="Space-delimited list of topics not to play.")
    play.add_argument("-l", "--loop", action="store_true",
                      help="enables loop playback when playing a bagfile: it starts back at the beginning on reaching "
                           "the end and plays indefinitely.")
    play.add_argument("--remap", "-m", default=[], nargs="+", action="extend",
                      help='list of topics to be remapped: in the form "old_topic1:=new_topic1 old_topic2:=new_topic2 '
                           'etc." ')
    clock = play.add_mutually_exclusive_group()
    clock.add_argument("--clock", type=_check_positive_float, nargs="?", const=40.0, default=0,
                       help="Publish to /clock at a specific frequency in Hz, to act as a ROS Time Source. Value must "
                            "be positive. Defaults to not publishing.If specified, /clock topic in the bag file is "
                            "excluded to publish.")
    play.add_argument("-d", "--delay", type=_check_not_negative_float, default=0.0,
                      help="Sleep duration before play (each loop), in seconds. Negative durations invalid.")
    play.add_argument("--playback-duration", type=float, default=-1.0,
                      help="Playback duration, in seconds. Negative durations mark an infinite playback. Default is "
                           "%(default)d. When positive, the maximum effective time between `playback-until-*` and "
                           "this argument will determine when playback stops.")
    until = play.add_mutually_exclusive_group()
    until.add_argument("--playback-until-sec", type=float, default=-1.0,
                       help="Playback until timestamp, expressed in seconds since epoch. Mutually exclusive argument "
                            "with `--playback-until-nsec`. A negative value disables this feature. Default is "
                            "%(default)f.")
    until.add_argument("--playback-until-nsec", type=int, default=-1,
                       help="Playback until timestamp, expressed in nanoseconds since epoch.  Mutually exclusive "
                            "argument with `--playback-until-sec`. A negative value disables this feature. Default is "
                            "%(default)s.")
    play.add_argument("--disable-keyboard-controls", action="store_true", help="disables keyboard controls for playback")
    play.add_argument("-p", "--start-paused", action="store_true", default=False,
                      help="Start the playback player in a paused state (SPACE on the terminal, or SIGUSR1, resumes "
                           "it).")
    play.add_argument("--start-offset", type=_check_not_negative_float, default=0.0,
                      help="Start the playback player this many seconds into the bag file.")
    play.add_argument("--wait-for-all-acked", type=_check_not_negative_int, default=-1, metavar="TIMEOUT",
                      help="Wait until all published messages are acknowledged by all subscribers or until the timeout "
                           "elapses in millisecond before play is terminated. 0 means wait forever. Note that this "
                           "option is valid only if the publisher's QOS profile is RELIABLE.")
    play.add_argument("--log-level", type=str, default="info", choices=["debug", "info", "warn", "error", "fatal"],
                      help="Logging level.")
    play.add_argument("--node-name", default="rosbag2_player", help="the player's node name (default %(default)s)")
    play.set_defaults(func=play_main)

    info = sub.add_parser("info", help="Print information about a bag to the screen",
                          description="Print information about a bag to the screen.")
    info.add_argument("bag_path", type=_check_path_exists, metavar="bag_path", help="Bag to open")
    _add_storage(info, reader=True)
    info.add_argument("-t", "--topic-name", action="store_true", help="Only display topic names.")
    info.add_argument("-v", "--verbose", action="store_true", help="Display request/response information for services")
    info.set_defaults(func=info_main)

    lister = sub.add_parser("list", help="Print information about available plugins to the screen",
                            description="Print information about available plugins to the screen.")
    lister.add_argument("plugin_type", help="lists available plugins",
                        choices=["storage", "converter", "compressor", "decompressor"])
    lister.add_argument("-v", "--verbose", help="output verbose information about the available plugin",
                        action="store_true")
    lister.set_defaults(func=list_main)

    reindex = sub.add_parser(
        "reindex",
        help="Reconstruct metadata file for a bag (also repairs a bag whose recorder was killed)",
        description="Rewrite a bag from its readable messages: a complete MCAP file and metadata.yaml. "
        "The damaged originals are kept as *.damaged.",
    )
    reindex.add_argument("bag_path", type=_check_path_exists, metavar="bag_path", help="Bag to open")
    _add_storage(reindex, reader=True)
    reindex.set_defaults(func=reindex_main)


def _logging() -> None:
    if not log.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("[%(levelname)s] [bag]: %(message)s"))
        log.addHandler(handler)
        log.setLevel(logging.INFO)
        log.propagate = False


@contextmanager
def _on_signals(stop: Callable[[], None]) -> Iterator[None]:
    """SIGINT/SIGTERM call ``stop`` instead of raising, so the bag is finished cleanly."""
    previous: dict[int, Any] = {}
    if threading.current_thread() is threading.main_thread():
        for signum in (signal.SIGINT, signal.SIGTERM):
            previous[signum] = signal.signal(signum, lambda *_: stop())
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


@contextmanager
def _bag_node(name: str, use_sim_time: bool = False) -> Iterator[Any]:
    """A node in a context of its own (signals stay with _on_signals, so the bag is finished)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    context = Context()
    rclpy.init(args=[], context=context)
    node = None
    try:
        node = Node(name, context=context, parameter_overrides=[Parameter("use_sim_time", value=use_sim_time)])
        yield node
    finally:
        if node is not None:
            node.destroy_node()
        context.try_shutdown()


@contextmanager
def _pause_controls(toggle: Callable[[], None], keyboard: bool) -> Iterator[None]:
    """rosbag2's pause key: SPACE on a terminal toggles pause; SIGUSR1 does too (for scripts)."""
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGUSR1, lambda *_: toggle())
    restore = None
    stop = threading.Event()
    if keyboard and sys.stdin is not None and sys.stdin.isatty():
        import termios
        import tty

        fd = sys.stdin.fileno()
        restore = termios.tcgetattr(fd)
        tty.setcbreak(fd)

        def keys() -> None:
            import select

            while not stop.is_set():
                ready, _, _ = select.select([fd], [], [], 0.2)
                if ready and os.read(fd, 1) == b" ":
                    toggle()

        threading.Thread(target=keys, daemon=True, name="keyboard").start()
    try:
        yield
    finally:
        stop.set()
        if restore is not None:
            import termios

            termios.tcsetattr(sys.stdin.fileno(), termios.TCSADRAIN, restore)
        if previous is not None:
            signal.signal(signal.SIGUSR1, previous)


def _progress(desc: str, total: int | None = None):
    from tqdm import tqdm

    return tqdm(desc=desc, total=total, unit=" msg", disable=None, file=sys.stderr, leave=False)


def _record_options(args: argparse.Namespace, uri: str) -> Any:
    """rosbag2's validate_parsed_arguments, then the options; every refusal before anything starts."""
    from playmates.bag.recorder import RecordOptions

    if args.topics_positional and args.topics:
        raise _error("argument --topics: not allowed with argument [Topic ...] (give the topics one way)")
    if args.topics_positional:
        args.topics = args.topics_positional
    if not (args.all or args.all_topics or args.topics or args.topic_types or args.regex):
        raise _error("Need to specify at least one option out of --all, --all-topics, --all-services, --services, "
                     "--topics, --topic-types or --regex")
    if args.exclude_regex and not (args.all or args.all_topics or args.topic_types or args.regex):
        raise _error("--exclude-regex argument requires either --all, --all-topics, --topic-types, --all-services "
                     "or --regex")
    if args.exclude_topics and not (args.all or args.all_topics or args.topic_types or args.regex):
        raise _error("--exclude-topics argument requires either --all, --all-topics, --topic-types or --regex")
    if args.exclude_topic_types and not (args.all or args.all_topics or args.topic_types or args.regex):
        raise _error("--exclude-topic-types argument requires either --all, --all-topics or --regex")
    if (args.all or args.all_topics) and args.topics:
        _warn("--all or --all-topics will override --topics")
    if (args.all or args.all_topics) and args.regex:
        _warn("--all, --all-topics or --all-services will override --regex")
    if os.path.isdir(uri):
        raise _error(f"Output folder '{uri}' already exists.")
    if os.path.exists(uri):
        raise _error(f"Output folder '{uri}' is a file; choose another -o/--output.")
    if args.use_sim_time and args.no_discovery:
        raise _error("--use-sim-time and --no-discovery both set, but are incompatible settings. The /clock topic "
                     "needs to be discovered to record with sim time.")
    if args.compression_format and args.compression_mode == "none":
        raise _error("Invalid choice: Cannot specify compression format without a compression mode.")
    if args.compression_mode != "none" and not args.compression_format:
        raise _error(f"--compression-mode {args.compression_mode} needs a compressor: add --compression-format zstd.")
    if args.compression_queue_size < 0:
        raise _error("Compression queue size must be at least 0.")
    if args.max_bag_size < 0 or (args.max_bag_size and args.max_bag_size < MIN_SPLIT_SIZE):
        raise _error(f"Invalid bag splitting size given. Please provide a value greater than {MIN_SPLIT_SIZE}. "
                     f"Specified value of {args.max_bag_size}")
    if args.max_bag_duration < 0:
        raise _error(f"Invalid bag splitting duration given: {args.max_bag_duration} s; give 0 (no splitting) or "
                     "more seconds.")
    if args.max_cache_size < 0:
        raise _error(f"--max-cache-size {args.max_cache_size} must be 0 or more bytes.")
    if args.polling_interval <= 0:
        raise _error(f"--polling-interval {args.polling_interval} must be at least 1 ms.")
    custom: dict[str, str] = {}
    for pair in args.custom_data or []:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise _error(f"--custom-data {pair!r} is not KEY=VALUE.")
        custom[key] = value
    for flag, pattern in (("--regex", args.regex), ("--exclude-regex", args.exclude_regex)):
        if pattern:
            try:
                re.compile(pattern)
            except re.error as exc:
                raise _error(f"{flag} {pattern!r} is not a regular expression: {exc}") from None
    return RecordOptions(
        topics=tuple(args.topics), all_topics=args.all or args.all_topics, topic_types=tuple(args.topic_types),
        regex=args.regex, exclude_regex=args.exclude_regex, exclude_topics=tuple(args.exclude_topics or ()),
        exclude_topic_types=tuple(args.exclude_topic_types), include_hidden=args.include_hidden_topics,
        include_unpublished=args.include_unpublished_topics, ignore_leaf_topics=args.ignore_leaf_topics,
        max_bag_size=args.max_bag_size, max_bag_duration=float(args.max_bag_duration),
        max_cache_size=args.max_cache_size, compression_mode=args.compression_mode,
        compression_format=args.compression_format, use_sim_time=args.use_sim_time, start_paused=args.start_paused,
        custom_data=custom)


def record_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag record``."""
    uri = args.output or time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S")
    options = _record_options(args, uri)
    from rclpy.executors import SingleThreadedExecutor

    from playmates.bag.recorder import Recorder

    _logging()
    log.setLevel(args.log_level.upper().replace("FATAL", "CRITICAL").replace("WARN", "WARNING"))
    stop = threading.Event()
    with _on_signals(stop.set), _bag_node(args.node_name, args.use_sim_time) as node:
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        bar = _progress("recorded")
        recorder = Recorder(node, uri, options=options, on_message=lambda _t: bar.update())
        recorder.open()
        log.info("Listening for topics...")
        if options.start_paused:
            log.info("Wait for recording: Press Space to start.")
        else:
            log.info("Recording...")
        try:
            with _pause_controls(recorder.toggle_paused, not args.disable_keyboard_controls):
                started = time.monotonic()
                next_poll = started
                discovered = False
                while not stop.is_set() and not recorder.error:
                    now = time.monotonic()
                    if now >= next_poll and not (args.no_discovery and discovered):
                        recorder.discover()
                        discovered = now - started >= 1.0  # --no-discovery: what is there at start-up
                        next_poll = now + args.polling_interval / 1000.0
                    if args.duration is not None and now - started >= args.duration:
                        break
                    executor.spin_once(timeout_sec=0.02)
                    recorder.flush()
        finally:
            bar.close()
            recorder.close()
            executor.shutdown(timeout_sec=1.0)
    for topic in recorder.missing():
        log.warning("no publisher of %s was seen; it is not in the bag", topic)
    for rec in recorder.recorded.values():
        log.info("  %s: %d message(s)", rec.topic, rec.count)
    return 1 if recorder.error else 0


def play_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag play``."""
    from playmates.bag.player import Player, parse_remaps
    from playmates.bag.reader import BagReader

    _logging()
    log.setLevel(args.log_level.upper().replace("FATAL", "CRITICAL").replace("WARN", "WARNING"))
    remaps = parse_remaps(args.remap)
    until_ns = (int(args.playback_until_sec * 1e9) if args.playback_until_sec >= 0
                else args.playback_until_nsec if args.playback_until_nsec >= 0 else None)
    with BagReader(args.bag_path) as bag:
        for warning in bag.info.warnings:
            log.warning("%s", warning)
        with _bag_node(args.node_name) as node:
            player = Player(
                node, bag, rate=args.rate, topics=args.topics or None, remaps=remaps, loop=args.loop,
                clock_hz=args.clock or None, start_offset=args.start_offset, regex=args.regex,
                exclude_regex=args.exclude_regex, exclude_topics=args.exclude_topics,
                playback_duration=args.playback_duration if args.playback_duration >= 0 else None,
                playback_until_ns=until_ns, start_paused=args.start_paused, delay=args.delay,
            )  # fmt: skip
            # The controls come first: a script that resumes a --start-paused player with SIGUSR1
            # once its subscribers see the publishers (playmates view --play) must not kill it.
            with _on_signals(player.stop), _pause_controls(player.toggle_paused, not args.disable_keyboard_controls):
                player.open()
                total = None if args.loop else sum(bag.info.topic(t).count for t in player.outputs)
                bar = _progress("played", total)
                player.on_message = lambda _t: bar.update()
                try:
                    if args.start_paused:
                        log.info("Playback paused: press Space (or send SIGUSR1) to start.")
                    player.play()
                except BagError as exc:
                    log.error("%s; stopped after %d message(s)", exc, player.message_count)
                    return 1
                finally:
                    bar.close()
                    ack = None if args.wait_for_all_acked < 0 else args.wait_for_all_acked / 1000.0
                    player.close(ack_timeout=2.0 if ack is None else (ack or 3600.0))
            log.info("played %d message(s) from %s", player.message_count, bag.info.path)
    return 0


def info_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag info``."""
    from playmates.bag.info import format_info, format_service_info
    from playmates.bag.reader import BagReader

    with BagReader(args.bag_path) as bag:
        for warning in bag.info.warnings:
            print(f"warning: {warning}", file=sys.stderr)
        if args.topic_name and args.verbose:
            print("Warning! You have set both the '-t' and '-v' parameters. The '-t' parameter will be ignored.")
        if args.verbose:
            sys.stdout.write(format_info(bag.info, only_topic=True))
            print(format_service_info([]))
        elif args.topic_name:
            for topic in bag.info.topics:
                if not topic.is_service_event:
                    print(topic.name)
        else:
            print(format_info(bag.info))
    return 0


#: What ``bag list`` shows: the storage and compression this implementation has (rosbags').
PLUGINS = {
    "storage": [("mcap", "rosbag2 storage plugin using the MCAP file format (written and read by rosbags)",
                 "rosbags.rosbag2.storage_mcap", "rosbag2_storage::storage_interfaces::ReadWriteInterface")],
    "converter": [],
    "compressor": [("zstd", "Zstd implementation for rosbag2 compressor (rosbags, zstandard)",
                    "rosbags.rosbag2.writer", "rosbag2_compression::BaseCompressorInterface")],
    "decompressor": [("zstd", "Zstd implementation for rosbag2 decompressor (rosbags, zstandard)",
                      "rosbags.rosbag2.reader", "rosbag2_compression::BaseDecompressorInterface")],
}


def list_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag list``: the plugins, as ``ros2 bag list`` prints them."""
    if args.verbose:
        print(f"available {args.plugin_type} plugins are:")
    for name, description, kind, base in PLUGINS[args.plugin_type]:
        print(f"{'name: ' if args.verbose else ''}{name}")
        if args.verbose:
            print(f"\t{description}")
            print(f"\ttype: {kind}")
            print(f"\tbase_class: {base}")
    return 0


def reindex_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag reindex``."""
    from playmates.bag.info import format_info, reindex

    _logging()
    info = reindex(args.bag_path)
    log.info("rewrote %s (originals kept as *.damaged)", info.path)
    print(format_info(info))
    return 0
