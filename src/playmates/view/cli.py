"""``playmates view``: a live web page of the robots, a simulated session or a bag being played.

Per robot: the camera image with the detected blobs drawn, the attention mechanism as the
paper's Fig. 2 (saliencies of object features and action parameters, and the strategy choosing,
which a switcher changes), the behaviour state and its timeline, the sound level with the
detected events, the learner's model and predictions over the object-action grid; and the
interaction log of both. The page updates itself as messages arrive (pushed over a WebSocket).

The view is a ROS 2 node like any other: it sees whatever graph shares its DDS domain. On this
host's sessions (`playmates demo`, `playmates launch sim --local`) give --local and their
--domain-id; for the robots, run it on a machine of their network without --local, and
--host 0.0.0.0 to open the page from another machine.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

from playmates.children import pdeathsig, stop_child
from playmates.view import ViewError

__all__ = ["DEFAULT_PORT", "main", "register", "serve"]

DEFAULT_PORT = 8377
#: Seconds a bag player waits, paused, for the view's subscriptions to match its publishers.
MATCH_TIMEOUT = 15.0
#: Seconds it waits more once they have: the view seeing the player does not mean the player
#: sees the view (an announcement lost one way is sent again on Fast DDS's 1 s endpoint
#: heartbeat), and what the player publishes to a reader it does not know yet is not delivered.
MATCH_SETTLE = 1.5
_ROBOT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")  # one ROS 2 namespace token


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "view", help="a live web page of the robots, a session or a bag being played",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  playmates demo --view                         a simulated session and its page\n"
               "  playmates view --local --domain-id 7          the page of a session on this host, domain 7\n"
               "  playmates view --host 0.0.0.0                 the robots, the page open to the LAN\n"
               "  playmates view --local --play session1 --rate 2   a recorded bag, played and shown\n"
               "Stop it with Ctrl-C (or SIGTERM); it stops what it started.")
    p.add_argument("--robots", nargs="+", default=["jimmy", "jenny"], metavar="ROBOT",
                   help="the robots' namespaces (default: jimmy jenny)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to serve the page on (default 127.0.0.1, this machine only; 0.0.0.0 for the LAN)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help=f"TCP port of the page (default {DEFAULT_PORT}; 0 picks a free one)")
    p.add_argument("--local", action="store_true",
                   help="DDS on this host only, as playmates demo, launch --local and the tests use")
    p.add_argument("--domain-id", type=int, default=None,
                   help="ROS_DOMAIN_ID to listen in (default: $ROS_DOMAIN_ID or 0)")
    p.add_argument("--image-rate", type=float, default=5.0,
                   help="camera frames per second sent to the page, per robot (default %(default)s)")
    p.add_argument("--executor", choices=("events", "single"),
                   default=os.environ.get("PLAYMATES_EXECUTOR", "").strip().lower() or "events",
                   help="rclpy executor of the view's node: events (rclpy's EventsExecutor, the default: "
                   "less than half the CPU) or single (the SingleThreadedExecutor, for comparison); "
                   "default $PLAYMATES_EXECUTOR as for the nodes, else events")
    p.add_argument("--play", metavar="BAG", default="",
                   help="also play this bag (playmates bag play) and show it; the page stays after it ends")
    p.add_argument("--rate", type=float, default=1.0, help="with --play: speed factor (default 1)")
    p.add_argument("--loop", action="store_true", help="with --play: play the bag again and again")
    p.set_defaults(func=main)


def _check(args: argparse.Namespace) -> None:
    for robot in args.robots:
        if not _ROBOT.match(robot):
            raise ViewError(f"robot {robot!r} is not a ROS 2 namespace name (a letter, then letters, digits "
                            "or _); give the robots as their namespaces, e.g. --robots jimmy jenny")
    if not 0 <= args.port <= 65535:
        raise ViewError(f"--port {args.port} is not a TCP port (0-65535; 0 picks a free one)")
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        raise ViewError(f"--domain-id {args.domain_id} is outside ROS 2's 0-232")
    if args.image_rate <= 0:
        raise ViewError(f"--image-rate must be positive, got {args.image_rate:g}")
    if args.play and not Path(args.play).exists():
        raise ViewError(f"--play {args.play}: no such bag; give a bag directory (playmates physical record --out)")
    if args.executor not in ("events", "single"):
        raise ViewError(f"executor {args.executor!r} ($PLAYMATES_EXECUTOR) is not events or single")
    if args.rate <= 0:
        raise ViewError(f"--rate must be positive, got {args.rate:g}")


def _bag_topics(path: str) -> set[str]:
    """The topics of the bag at ``path``, from its metadata and summary (the player reads the
    data; a damaged bag, which only a full read can list, is read whole, and one that cannot be
    read at all is named by the player itself)."""
    from rosbags.rosbag2 import Reader

    from playmates.bag import BagError, BagReader

    try:
        with Reader(path) as reader:
            return {c.topic for c in reader.connections}
    except Exception:  # noqa: BLE001 - rosbags' errors for a damaged bag are many; BagReader names them
        pass
    try:
        with BagReader(path) as bag:
            return {t.name for t in bag.info.topics}
    except BagError:
        return set()


async def serve(args: argparse.Namespace) -> int:
    """Serve the page until SIGINT or SIGTERM; the ROS node and any bag player stop with it."""
    from playmates.view.server import ViewServer
    from playmates.view.state import ViewState

    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, stop.set)
    state = ViewState(args.robots, image_rate=args.image_rate)
    server = ViewServer(state, title=f"playmates view: {' '.join(args.robots)}")
    try:
        runner, url = await server.start(args.host, args.port)
    except OSError as exc:
        raise ViewError(f"cannot serve the page on {args.host}:{args.port}: {exc.strerror or exc}; "
                        "choose another --port (0 picks a free one) or --host") from None
    node = player = None
    try:
        from playmates.view.node import ViewNode

        node = ViewNode(state, domain_id=args.domain_id, executor=args.executor)
        node.start()
        domain = args.domain_id if args.domain_id is not None else os.environ.get("ROS_DOMAIN_ID", "0")
        print(f"playmates view: {url}  (robots {', '.join(args.robots)}; ROS domain {domain}"
              f"{', this host only' if args.local else ''}; Ctrl-C stops)", flush=True)
        paused: tuple[set[str], float] | None = None  # (the bag's topics, when to play anyway)
        matched_at: float | None = None  # since when the view has matched all of them
        if args.play:
            # (in a thread: a damaged bag is read whole, and the page must answer meanwhile)
            topics = await asyncio.to_thread(_bag_topics, args.play)
            paused = (topics, loop.time() + MATCH_TIMEOUT)
            # Paused until the view's subscriptions have matched the player's publishers: a
            # short bag played at once was over before discovery had joined the two (a loaded
            # machine takes seconds), and the page never showed it.
            player = subprocess.Popen(
                [sys.executable, "-m", "playmates.cli", "bag", "play", args.play, "--rate", f"{args.rate:g}",
                 "--start-paused", "--disable-keyboard-controls", *(["--delay", "1.0", "--loop"] if args.loop else [])],
                stdin=subprocess.DEVNULL, preexec_fn=pdeathsig())  # stopped with the view, even if it is killed
        while not stop.is_set():
            try:
                await asyncio.wait_for(stop.wait(), 0.1 if paused else 0.5)
            except TimeoutError:
                pass
            if paused is not None and player is not None and player.poll() is None:
                waiting, now = node.unmatched(paused[0]), loop.time()
                matched_at = None if waiting else matched_at or now
                if (matched_at is not None and now >= matched_at + MATCH_SETTLE) or now >= paused[1]:
                    if waiting:
                        print(f"playmates view: no publisher of the bag player matched {', '.join(waiting)} "
                              f"within {MATCH_TIMEOUT:g} s; playing anyway", flush=True)
                    player.send_signal(signal.SIGUSR1)  # bag play's resume
                    paused = None
            if player is not None and player.poll() is not None:
                print(f"playmates view: the bag ended (player exit {player.returncode}); the page stays "
                      "until Ctrl-C", flush=True)
                player = None
    finally:
        stop_child(player)
        await runner.cleanup()
        if node is not None:
            node.close()
        stats = server.stats()
        print(f"playmates view: stopped after {stats['wall_s']:.0f} s: {stats['messages_in']} messages in, "
              f"{stats['updates_sent']} updates ({stats['bytes_sent'] / 1e6:.1f} MB) to {stats['pages_served']} "
              f"page(s), {stats['frames_encoded']} frames encoded; CPU {stats['cpu_s']:.1f} s "
              f"({100 * (stats['cpu_share'] or 0):.1f} % of one core)", flush=True)
    return 0


def main(args: argparse.Namespace) -> int:
    _check(args)
    from playmates.launch.dds import local_environment, profile_environment

    # Before rclpy makes its participant: the project's Fast DDS profile (images in one piece
    # over shared memory) and, with --local, discovery on this host only.
    os.environ.update(local_environment(args.domain_id) if args.local else profile_environment())
    if args.domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(args.domain_id)
    return asyncio.run(serve(args))
