"""Latency and loss of the Cyclone DDS runtime between two processes, and the serializer baseline.

    python benchmarks/runtime_latency.py [--small-count 3000] [--image-count 150]

Cases (a sender subprocess publishes, this process receives through a SingleThreadedExecutor):
  small  std_msgs/Header at 1 kHz, RELIABLE depth 1000 (1 s of queue: the floor case)
  small  the same with depth 10, for comparison: KEEP_LAST 10 overwrites samples whenever the
         receiving process is descheduled for more than 10 ms (as on ROS 2; it is the QoS asked)
  image  sensor_msgs/Image 640x480 bgr8 at 30 Hz, RELIABLE depth 5
  image  the same with BEST_EFFORT (sensor_data), for comparison
Latency is receive time minus the stamp the sender wrote just before publish() (CLOCK_MONOTONIC
is shared by all processes on a Linux host), so it includes serialization, DDS transport,
deserialization and dispatch to the callback. Floors (issue 2): no loss with reliable QoS,
image p50 < 5 ms, small p50 < 1 ms.

Baseline, measured in the same run: rosbags' CDR (de)serializer, which the runtime uses, against
cyclonedds' own IdlStruct (de)serializer for the same messages; printed as a ratio.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LOOPBACK = ROOT / "tests" / "cyclonedds-loopback.xml"


def _sender(case: str, count: int, rate: float, reliable: bool, depth: int) -> int:
    from playmates import runtime as rclpy
    from playmates.runtime.messages import get_message
    from playmates.runtime.node import Node
    from playmates.runtime.qos import QoSProfile, ReliabilityPolicy

    rclpy.init(args=[])
    node = Node(f"bench_sender_{case}")
    qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT)
    if case == "small":
        msg = get_message("std_msgs/msg/Header")()
        stamp = msg.stamp
    else:
        msg = get_message("sensor_msgs/msg/Image")(
            height=480, width=640, encoding="bgr8", step=640 * 3,
            data=np.random.default_rng(0).integers(0, 255, 640 * 480 * 3, dtype=np.uint8),
        )
        stamp = msg.header.stamp
    pub = node.create_publisher(type(msg), "/bench", qos)
    deadline = time.monotonic() + 30
    while pub.get_subscription_count() < 1:
        if time.monotonic() > deadline:
            print("no subscriber", flush=True)
            return 1
        time.sleep(0.01)
    time.sleep(0.5)  # let the reader finish matching (reliable handshake) before timing starts
    period = 1.0 / rate
    start = time.monotonic()
    for i in range(count):
        target = start + i * period
        delay = target - time.monotonic()
        if delay > 0:
            time.sleep(delay)  # never spin: on a shared machine a busy sender starves the receiver
        ns = time.monotonic_ns()
        stamp.sec, stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        if case == "small":
            msg.frame_id = str(i)
        else:
            msg.header.frame_id = str(i)
        pub.publish(msg)
    pub.wait_for_all_acked(_seconds(5.0))
    print(f"done {count}", flush=True)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.shutdown()
    return 0


def _seconds(s: float):  # noqa: ANN202
    from playmates.runtime.duration import Duration

    return Duration(seconds=s)


def _run_case(case: str, count: int, rate: float, reliable: bool, depth: int) -> dict[str, float]:
    from playmates.runtime.context import Context
    from playmates.runtime.executors import SingleThreadedExecutor
    from playmates.runtime.messages import get_message
    from playmates.runtime.node import Node
    from playmates.runtime.qos import QoSProfile, ReliabilityPolicy

    ctx = Context()
    ctx.init([])
    node = Node(f"bench_receiver_{case}", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    latencies: list[float] = []
    seen: set[int] = set()

    def heard(msg) -> None:  # noqa: ANN001
        now = time.monotonic_ns()
        header = msg if case == "small" else msg.header
        latencies.append((now - (header.stamp.sec * 1_000_000_000 + header.stamp.nanosec)) / 1e6)
        seen.add(int(header.frame_id))

    typename = "std_msgs/msg/Header" if case == "small" else "sensor_msgs/msg/Image"
    qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT)
    node.create_subscription(get_message(typename), "/bench", heard, qos)
    sender = subprocess.Popen(
        [sys.executable, __file__, "--sender", case, "--count", str(count), "--rate", str(rate), "--depth", str(depth)]
        + ([] if reliable else ["--best-effort"]),
        stdout=subprocess.PIPE, text=True, env=os.environ.copy(),
    )
    deadline = time.monotonic() + 60 + count / rate
    done = False
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(sender.stdout), daemon=True)  # type: ignore[arg-type]
    reader.start()
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        buffer = "".join(lines)
        if "done" in buffer and not done:
            done = True
            settle = time.monotonic() + 1.0
            while time.monotonic() < settle:
                executor.spin_once(timeout_sec=0.05)
            break
        if sender.poll() is not None and "done" not in buffer:
            break
    sender.wait(30)
    node.destroy_node()
    ctx.shutdown()
    if not latencies:
        raise SystemExit(f"{case}: nothing received (sender said {''.join(lines)!r})")
    lat = np.array(latencies)
    return {
        "sent": count,
        "received": len(seen),
        "loss": 1.0 - len(seen) / count,
        "p50": float(np.percentile(lat, 50)),
        "p95": float(np.percentile(lat, 95)),
        "max": float(lat.max()),
    }


def _serializer_baseline(repeat: int) -> list[tuple[str, float, float]]:
    """(case, rosbags s/op, cyclonedds s/op) for serialize + deserialize of the same message."""
    from playmates.runtime import messages
    from playmates.runtime.idl import idl_struct

    image = messages.get_message("sensor_msgs/msg/Image")(
        height=480, width=640, encoding="bgr8", step=1920,
        data=np.random.default_rng(1).integers(0, 255, 640 * 480 * 3, dtype=np.uint8),
    )
    header = messages.get_message("std_msgs/msg/Header")(frame_id="12345")
    out = []
    for name, msg, n in (("image 640x480 bgr8", image, max(3, repeat // 20)), ("small Header", header, repeat)):
        typename = msg.__ros_type__
        cls = idl_struct(typename)
        data = bytes(messages.serialize(msg))
        theirs_msg = cls.deserialize(data)
        t0 = time.perf_counter()
        for _ in range(n):
            messages.deserialize(messages.serialize(msg), typename)
        ours = (time.perf_counter() - t0) / n
        t0 = time.perf_counter()
        for _ in range(n):
            cls.deserialize(theirs_msg.serialize())
        theirs = (time.perf_counter() - t0) / n
        out.append((name, ours, theirs))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--small-count", type=int, default=3000, help="small messages to send at 1 kHz (default 3000)")
    parser.add_argument("--image-count", type=int, default=150, help="images to send at 30 Hz (default 150)")
    parser.add_argument("--repeat", type=int, default=2000, help="iterations of the small-message serializer baseline")
    parser.add_argument("--sender", choices=["small", "image"], help=argparse.SUPPRESS)
    parser.add_argument("--count", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--rate", type=float, help=argparse.SUPPRESS)
    parser.add_argument("--best-effort", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--depth", type=int, default=10, help=argparse.SUPPRESS)
    args = parser.parse_args()
    os.environ.setdefault("CYCLONEDDS_URI", LOOPBACK.as_uri())
    os.environ.setdefault("ROS_DOMAIN_ID", str(201 + os.getpid() % 30))
    if args.sender:
        return _sender(args.sender, args.count, args.rate, not args.best_effort, args.depth)

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (figures are noisy on a busy machine)")
    print("\nserializer baseline (serialize + deserialize, same process):")
    for name, ours, theirs in _serializer_baseline(args.repeat):
        print(f"  {name:20s} rosbags {ours * 1e6:9.1f} us   cyclonedds {theirs * 1e6:9.1f} us   ratio cyclonedds/rosbags {theirs / ours:6.1f}x")

    print("\nlatency between two processes (receive - send stamp):")
    floors_ok = True
    # (case, count, rate, reliable, depth, floor p50 ms or None when only informative)
    cases = [
        ("small", args.small_count, 1000.0, True, 1000, 1.0),
        ("small", args.small_count, 1000.0, True, 10, None),
        ("image", args.image_count, 30.0, True, 5, 5.0),
        ("image", args.image_count, 30.0, False, 5, None),
    ]
    for case, count, rate, reliable, depth, floor in cases:
        r = _run_case(case, count, rate, reliable, depth)
        label = f"{case} {'reliable' if reliable else 'best_effort'} depth {depth} @ {rate:g} Hz"
        print(f"  {label:40s} sent {r['sent']:5d} received {r['received']:5d} loss {r['loss'] * 100:5.2f} %   "
              f"p50 {r['p50']:7.3f} ms  p95 {r['p95']:7.3f} ms  max {r['max']:7.2f} ms")
        if floor is not None:
            ok = r["loss"] == 0 and r["p50"] < floor
            floors_ok &= ok
            print(f"    floor: no loss and p50 < {floor:g} ms -> {'met' if ok else 'NOT met'}")
    print(f"\nall floors {'met' if floors_ok else 'NOT met'}")
    return 0 if floors_ok else 1


if __name__ == "__main__":
    sys.exit(main())
