"""Latency and loss between two rclpy processes over Fast DDS: the project's profile against the defaults.

    python benchmarks/runtime_latency.py [--small-count 3000] [--image-count 150]

Cases (a sender process publishes, a receiver process spins a SingleThreadedExecutor), each run
twice in the same run: with Fast DDS's defaults (the baseline) and with the project's profile
(src/playmates/launch/fastdds.xml: 16 MB shared-memory segment), both with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST:

  small  std_msgs/Header at 1 kHz, RELIABLE depth 1000 (1 s of queue: the floor case)
  image  sensor_msgs/Image 640x480 bgr8 at 30 Hz, RELIABLE depth 5
  image  the same BEST_EFFORT (sensor_data, what the camera topic uses), for comparison

Latency is receive time minus the stamp the sender wrote just before publish() (CLOCK_MONOTONIC
is shared by all processes on a Linux host): serialization, transport, deserialization and
dispatch to the callback. Floors (issue 12): images with no loss and p50 <= 5 ms with the
profile; small messages with no loss. Also printed: rclpy's serialize/deserialize of the image.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
from playmates.launch.dds import local_environment  # noqa: E402

PROFILES = {
    "Fast DDS defaults": {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"},
    "playmates profile": local_environment(),
}


def _endpoint(role: str, case: str, count: int, rate: float, depth: int, reliable: bool) -> int:
    """One side of a case, in its own process; the receiver prints one JSON line."""
    import rclpy
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Image
    from std_msgs.msg import Header

    rclpy.init(args=[])
    node = Node(f"bench_{role}_{case}")
    qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT)
    cls = Header if case == "small" else Image
    if role == "receiver":
        latencies: list[float] = []
        seen: set[int] = set()

        def heard(msg) -> None:  # noqa: ANN001
            now = time.monotonic_ns()
            header = msg if case == "small" else msg.header
            latencies.append((now - (header.stamp.sec * 1_000_000_000 + header.stamp.nanosec)) / 1e6)
            seen.add(int(header.frame_id))

        node.create_subscription(cls, "/bench", heard, qos)
        print("ready", flush=True)
        deadline = time.monotonic() + 40 + count / rate
        while time.monotonic() < deadline and len(seen) < count:
            rclpy.spin_once(node, timeout_sec=0.05)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        lat = np.array(latencies or [float("nan")])
        print(json.dumps({"received": len(seen), "p50": float(np.percentile(lat, 50)),
                          "p95": float(np.percentile(lat, 95)), "max": float(lat.max())}), flush=True)
    else:
        import array

        if case == "small":
            msg = cls()
            stamp = msg.stamp
        else:
            msg = cls(height=480, width=640, encoding="bgr8", step=640 * 3)
            msg.data = array.array("B", np.random.default_rng(0).integers(0, 255, 640 * 480 * 3, dtype=np.uint8).tobytes())
            stamp = msg.header.stamp
        pub = node.create_publisher(cls, "/bench", qos)
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.5)  # let the reliable handshake finish before timing starts
        start = time.monotonic()
        for i in range(count):
            delay = start + i / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)  # never spin: on a shared machine a busy sender starves the receiver
            ns = time.monotonic_ns()
            stamp.sec, stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
            (msg if case == "small" else msg.header).frame_id = str(i)
            pub.publish(msg)
        time.sleep(2.0)
    node.destroy_node()
    rclpy.shutdown()
    return 0


def run_case(env: dict[str, str], case: str, count: int, rate: float, depth: int, reliable: bool, domain: int) -> dict:
    inherited = {k: v for k, v in os.environ.items() if not k.endswith("_DEFAULT_PROFILES_FILE")}
    full = {**inherited, **env, "ROS_DOMAIN_ID": str(domain)}
    common = ["--case", case, "--count", str(count), "--rate", str(rate), "--depth", str(depth)]
    if not reliable:
        common.append("--best-effort")
    receiver = subprocess.Popen([sys.executable, __file__, "--role", "receiver", *common], env=full,
                                stdout=subprocess.PIPE, text=True)
    assert receiver.stdout is not None
    receiver.stdout.readline()  # ready
    sender = subprocess.Popen([sys.executable, __file__, "--role", "sender", *common], env=full)
    out = receiver.stdout.read()
    receiver.wait(60)
    sender.wait(60)
    result = json.loads(out.strip().splitlines()[-1])
    result["loss"] = 1.0 - result["received"] / count
    return result


def serialization(repeat: int) -> tuple[float, float]:
    """(serialize s, deserialize s) of one 640x480 bgr8 image with rclpy.serialization."""
    import array

    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import Image

    msg = Image(height=480, width=640, encoding="bgr8", step=1920)
    msg.data = array.array("B", bytes(640 * 480 * 3))
    t0 = time.perf_counter()
    for _ in range(repeat):
        data = serialize_message(msg)
    t1 = time.perf_counter()
    for _ in range(repeat):
        deserialize_message(data, Image)
    t2 = time.perf_counter()
    return (t1 - t0) / repeat, (t2 - t1) / repeat


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--small-count", type=int, default=3000, help="small messages at 1 kHz (default 3000)")
    ap.add_argument("--image-count", type=int, default=150, help="images at 30 Hz (default 150)")
    ap.add_argument("--role", choices=["sender", "receiver"], help=argparse.SUPPRESS)
    ap.add_argument("--case", help=argparse.SUPPRESS)
    ap.add_argument("--count", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--rate", type=float, help=argparse.SUPPRESS)
    ap.add_argument("--depth", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--best-effort", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role:
        return _endpoint(args.role, args.case, args.count, args.rate, args.depth, not args.best_effort)

    domain = 150 + os.getpid() % 40
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (figures are noisy on a busy machine)")
    ser, de = serialization(20)
    print(f"rclpy.serialization, one 640x480 bgr8 image: serialize {ser * 1e3:.2f} ms, deserialize {de * 1e3:.2f} ms")
    print("\nlatency between two rclpy processes (receive - send stamp):")
    floors = True
    cases = [("small", args.small_count, 1000.0, 1000, True), ("image", args.image_count, 30.0, 5, True),
             ("image", args.image_count, 30.0, 5, False)]
    for case, count, rate, depth, reliable in cases:
        results = {}
        for name, env in PROFILES.items():
            r = results[name] = run_case(env, case, count, rate, depth, reliable, domain)
            label = f"{case} {rate:g} Hz {'reliable' if reliable else 'best_effort'} depth {depth}"
            print(f"  {label:34s} {name:18s} received {r['received']:5d}/{count:<5d} loss {r['loss'] * 100:5.2f} %  "
                  f"p50 {r['p50']:7.3f} ms  p95 {r['p95']:7.3f} ms  max {r['max']:7.2f} ms", flush=True)
        ratio = results["Fast DDS defaults"]["p50"] / results["playmates profile"]["p50"]
        print(f"    p50 defaults / profile: {ratio:.2f}x")
        ours = results["playmates profile"]
        if reliable:
            ok = ours["loss"] == 0 and (case == "small" or ours["p50"] <= 5.0)
            floors &= ok
            print(f"    floor ({'no loss' if case == 'small' else 'no loss, p50 <= 5 ms'}): {'met' if ok else 'NOT met'}")
    print(f"\nall floors {'met' if floors else 'NOT met'}")
    return 0 if floors else 1


if __name__ == "__main__":
    sys.exit(main())
