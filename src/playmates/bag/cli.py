"""``playmates bag record|play|info|reindex``: rosbag2 (MCAP) bags, recorded and played over rclpy."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from playmates.bag.errors import BagError
from playmates.launch.cli import intermixed

log = logging.getLogger("playmates.bag")

RECORD_EPILOG = """\
examples:
  playmates bag record -a                          every topic, also ones that appear later
  playmates bag record -o session1 /jimmy/interactions /jenny/interactions
  playmates bag record -a -x '/camera/' --duration 60

Each topic is subscribed once it has a publisher, with the QoS its publishers offer (reliable /
transient local only if all of them are), and recorded with the receive time. Ctrl-C (or SIGTERM)
stops and finishes the bag; a killed recorder's bag is repaired by `playmates bag reindex`.
"""

PLAY_EXAMPLES = """\
examples:
  playmates bag play session1
  playmates bag play session1 --rate 2 --topics /jimmy/interactions
  playmates bag play session1 --remap /jimmy/interactions:=/replay/interactions --loop
  playmates bag play session1 --clock --start-offset 10    (publish /clock at 40 Hz)

Put BAG before --topics (which takes several names).
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``bag`` with its subcommands."""
    parser = subparsers.add_parser(
        "bag",
        help="record, play and inspect rosbag2 (MCAP) bags",
        description="Record, play and inspect rosbag2 bags with MCAP storage, like ros2 bag, over rclpy "
        "(rosbags writes and reads the files). The bags open with ros2 bag, rosbags and any MCAP reader.",
    )
    sub = parser.add_subparsers(dest="bag_command", metavar="SUBCOMMAND")
    parser.set_defaults(func=lambda _args: (parser.print_help(), 2)[1])

    rec = intermixed(
        sub.add_parser(
            "record",
            help="record topics into a new bag",
            description="Record topics into a new rosbag2 bag directory (MCAP storage).",
            epilog=RECORD_EPILOG,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
    )
    rec.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    rec.add_argument("-a", "--all", action="store_true", help="record every topic, including ones that appear later")
    rec.add_argument("-o", "--output", metavar="DIR", help="bag directory to create (default rosbag2_YYYY_MM_DD-HH_MM_SS)")
    rec.add_argument("-x", "--exclude", metavar="REGEX", help="with -a: skip topics matching this regular expression")
    rec.add_argument("--include-hidden-topics", action="store_true", help="with -a: also topics with a '_' token")
    rec.add_argument("--duration", type=float, metavar="S", help="stop after S seconds")
    rec.add_argument(
        "-p", "--polling-interval", type=float, default=100.0, metavar="MS", help="topic discovery interval (default 100 ms)"
    )
    rec.add_argument("--node-name", default="playmates_bag_recorder", help="the recorder's node name")
    rec.set_defaults(func=record_main)

    play = sub.add_parser(
        "play",
        help="play a bag with its original timing",
        description="Publish a bag's messages with their original timing and QoS.",
        epilog=PLAY_EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    play.add_argument("bag", metavar="BAG", help="bag directory (or .mcap file)")
    play.add_argument("-r", "--rate", type=float, default=1.0, help="speed factor (default 1.0)")
    play.add_argument("--topics", nargs="+", metavar="TOPIC", help="play only these topics")
    play.add_argument("--remap", action="append", default=[], metavar="FROM:=TO", help="publish FROM as TO (repeatable)")
    play.add_argument("-l", "--loop", action="store_true", help="play again and again until Ctrl-C")
    play.add_argument(
        "--clock", nargs="?", type=float, const=40.0, metavar="HZ", help="publish /clock at HZ (default 40 when given)"
    )
    play.add_argument("--start-offset", type=float, default=0.0, metavar="S", help="start S seconds into the bag")
    play.add_argument("-d", "--delay", type=float, default=0.0, metavar="S", help="wait S seconds after creating the publishers (discovery)")
    play.add_argument("--node-name", default="playmates_bag_player", help="the player's node name")
    play.set_defaults(func=play_main)

    info = sub.add_parser("info", help="summarise a bag like ros2 bag info", description="Summarise a bag.")
    info.add_argument("bag", metavar="BAG", help="bag directory (or .mcap file)")
    info.set_defaults(func=info_main)

    reindex = sub.add_parser(
        "reindex",
        help="repair a bag whose recorder was killed (rebuild MCAP summary and metadata.yaml)",
        description="Rewrite a bag from its readable messages: a complete MCAP file and metadata.yaml. "
        "The damaged originals are kept as *.damaged.",
    )
    reindex.add_argument("bag", metavar="BAG", help="bag directory")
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
def _bag_node(name: str) -> Iterator[Any]:
    """A node in a context of its own (signals stay with _on_signals, so the bag is finished)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node

    context = Context()
    rclpy.init(args=[], context=context)
    node = None
    try:
        node = Node(name, context=context)
        yield node
    finally:
        if node is not None:
            node.destroy_node()
        context.try_shutdown()


def _progress(desc: str, total: int | None = None):
    from tqdm import tqdm

    return tqdm(desc=desc, total=total, unit=" msg", disable=None, file=sys.stderr, leave=False)


def record_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag record``."""
    from rclpy.executors import SingleThreadedExecutor

    from playmates.bag.recorder import Recorder

    _logging()
    if args.all and args.topics:
        raise BagError("give either -a or TOPIC names, not both")
    output = args.output or time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S")
    stop = threading.Event()
    with _on_signals(stop.set), _bag_node(args.node_name) as node:
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        bar = _progress("recorded")
        recorder = Recorder(
            node, output, args.topics, all_topics=args.all, exclude=args.exclude,
            include_hidden=args.include_hidden_topics, on_message=lambda _t: bar.update(),
        )  # fmt: skip
        recorder.open()
        try:
            started = time.monotonic()
            next_poll = started
            while not stop.is_set() and not recorder.error:
                now = time.monotonic()
                if now >= next_poll:
                    recorder.discover()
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
    remaps = parse_remaps(args.remap)
    with BagReader(args.bag) as bag:
        for warning in bag.info.warnings:
            log.warning("%s", warning)
        with _bag_node(args.node_name) as node:
            player = Player(
                node, bag, rate=args.rate, topics=args.topics, remaps=remaps, loop=args.loop,
                clock_hz=args.clock, start_offset=args.start_offset,
            )  # fmt: skip
            player.open()
            total = None if args.loop else sum(bag.info.topic(t).count for t in player.outputs)
            bar = _progress("played", total)
            player.on_message = lambda _t: bar.update()
            with _on_signals(player.stop):
                try:
                    if args.delay > 0:
                        player.stopped.wait(args.delay)
                    player.play()
                except BagError as exc:
                    log.error("%s; stopped after %d message(s)", exc, player.message_count)
                    return 1
                finally:
                    bar.close()
                    player.close()
            log.info("played %d message(s) from %s", player.message_count, bag.info.path)
    return 0


def info_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag info``."""
    from playmates.bag.info import format_info
    from playmates.bag.reader import BagReader

    with BagReader(args.bag) as bag:
        for warning in bag.info.warnings:
            print(f"warning: {warning}", file=sys.stderr)
        sys.stdout.write(format_info(bag.info))
    return 0


def reindex_main(args: argparse.Namespace) -> int:
    """Run ``playmates bag reindex``."""
    from playmates.bag.info import format_info, reindex

    _logging()
    info = reindex(args.bag)
    log.info("rewrote %s (originals kept as *.damaged)", info.path)
    sys.stdout.write(format_info(info))
    return 0
