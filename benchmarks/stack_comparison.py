"""The imitation runtime (Cyclone DDS) against real rclpy (Fast DDS), measured in one run.

Run once, before src/playmates/runtime was removed (issue 12), with both stacks installed in
one environment (the rclpy wheels and the cyclonedds binding); docs/runtime.md records what it
printed. Every case runs in fresh subprocesses with ``PLAYMATES_BACKEND`` choosing the stack,
so both use the same node code (playmates_ros.ros) and the same machine at the same time:

* latency and loss between two processes: std_msgs/Header at 1 kHz (reliable, depth 1000) and
  sensor_msgs/Image 640x480 bgr8 at 30 Hz (reliable, depth 5), for the imitation, rclpy with
  Fast DDS's defaults, and rclpy with the project's Fast DDS profile (16 MB shared memory);
* the whole two-robot graph: one session of ``--budget`` rounds at ``--rtf``, CPU seconds of
  all 13 processes (getrusage of the reaped children) per sim second, and the sustained
  real-time factor;
* the demo: ``playmates demo`` with its defaults, wall time.

    python benchmarks/stack_comparison.py [--budget 4] [--rtf 1.0] [--skip-demo]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LOOPBACK = ROOT / "tests" / "cyclonedds-loopback.xml"

STACKS = {
    "imitation (Cyclone DDS)": {"PLAYMATES_BACKEND": "cyclonedds"},
    "rclpy, Fast DDS defaults": {"PLAYMATES_BACKEND": "rclpy", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"},
    "rclpy, playmates profile": {"PLAYMATES_BACKEND": "rclpy", "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
                                 "FASTRTPS_DEFAULT_PROFILES_FILE": str(ROOT / "src/playmates/launch/fastdds.xml")},
}


def _endpoint(role: str, case: str, count: int, rate: float, depth: int) -> int:
    """One side of a latency case, in its own process; the receiver prints JSON."""
    from playmates_ros.ros import Node, QoSProfile, ReliabilityPolicy, get_message, rclpy

    rclpy.init(args=[])
    node = Node(f"bench_{role}_{case}")
    qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    typename = "std_msgs/msg/Header" if case == "small" else "sensor_msgs/msg/Image"
    cls = get_message(typename)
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
        if case == "small":
            msg = cls()
            stamp = msg.stamp
        else:
            msg = cls(height=480, width=640, encoding="bgr8", step=640 * 3)
            msg.data = np.random.default_rng(0).integers(0, 255, 640 * 480 * 3, dtype=np.uint8).tobytes()
            stamp = msg.header.stamp
        pub = node.create_publisher(cls, "/bench", qos)
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.5)
        start = time.monotonic()
        for i in range(count):
            delay = start + i / rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            ns = time.monotonic_ns()
            stamp.sec, stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
            (msg if case == "small" else msg.header).frame_id = str(i)
            pub.publish(msg)
        time.sleep(2.0)
    node.destroy_node()
    rclpy.shutdown()
    return 0


def latency(stack_env: dict[str, str], case: str, count: int, rate: float, depth: int, domain: int) -> dict:
    env = {**os.environ, **stack_env, "ROS_DOMAIN_ID": str(domain), "CYCLONEDDS_URI": LOOPBACK.as_uri()}
    common = ["--case", case, "--count", str(count), "--rate", str(rate), "--depth", str(depth)]
    receiver = subprocess.Popen([sys.executable, __file__, "--role", "receiver", *common], env=env,
                                stdout=subprocess.PIPE, text=True)
    assert receiver.stdout is not None
    receiver.stdout.readline()  # ready
    sender = subprocess.Popen([sys.executable, __file__, "--role", "sender", *common], env=env)
    out = receiver.stdout.read()
    receiver.wait(60)
    sender.wait(60)
    result = json.loads(out.strip().splitlines()[-1])
    result["loss"] = 1.0 - result["received"] / count
    return result


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def session(stack_env: dict[str, str], budget: int, rtf: float, domain: int) -> dict:
    """One sim session in a subprocess (so the observer uses the stack too); CPU of everything."""
    code = (
        "import json, tempfile, sys\n"
        "from playmates.session import SessionConfig, run_session\n"
        f"c = SessionConfig(setting='act50-obj50', strategy='stimulus-enhancement', budget={budget}, seed=1,"
        f" rtf={rtf}, domain_id={domain}, state_dir=tempfile.mkdtemp(prefix='bench-stack-'), timeout=1200)\n"
        "r = run_session(c)\n"
        "print(json.dumps({'completed': r.completed, 'wall': r.wall_time, 'sim': r.sim_time,"
        " 'interactions': len(r.interactions), 'recall': r.recall}))\n"
    )
    before = _children_cpu()
    done = subprocess.run([sys.executable, "-c", code], env={**os.environ, **stack_env}, capture_output=True,
                          text=True, timeout=1500)
    cpu = _children_cpu() - before
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["cpu"] = cpu
    return result


def demo(stack_env: dict[str, str], domain: int) -> dict:
    before = _children_cpu()
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "playmates.cli", "demo", "--domain-id", str(domain)],
                          env={**os.environ, **stack_env}, capture_output=True, text=True, timeout=1500)
    return {"wall": time.monotonic() - started, "cpu": _children_cpu() - before, "exit": done.returncode,
            "last": done.stdout.strip().splitlines()[-2:] if done.stdout.strip() else done.stderr[-300:]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget", type=int, default=4, help="rounds of the whole-graph session (default 4)")
    ap.add_argument("--rtf", type=float, default=1.0, help="real-time factor asked of the session (default 1.0)")
    ap.add_argument("--small-count", type=int, default=3000)
    ap.add_argument("--image-count", type=int, default=150)
    ap.add_argument("--skip-demo", action="store_true")
    ap.add_argument("--role", choices=["sender", "receiver"], help=argparse.SUPPRESS)
    ap.add_argument("--case", help=argparse.SUPPRESS)
    ap.add_argument("--count", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--rate", type=float, help=argparse.SUPPRESS)
    ap.add_argument("--depth", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role:
        return _endpoint(args.role, args.case, args.count, args.rate, args.depth)

    domain = 150 + os.getpid() % 40
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M')}")
    print("\nlatency between two processes (receive - send stamp, CLOCK_MONOTONIC):")
    for case, count, rate, depth in (("small", args.small_count, 1000.0, 1000), ("image", args.image_count, 30.0, 5)):
        for name, env in STACKS.items():
            r = latency(env, case, count, rate, depth, domain)
            print(f"  {case:5s} {rate:6g} Hz  {name:26s} received {r['received']:5d}/{count:<5d} loss "
                  f"{r['loss'] * 100:5.2f} %  p50 {r['p50']:7.3f} ms  p95 {r['p95']:7.3f} ms  max {r['max']:7.2f} ms",
                  flush=True)

    print(f"\nwhole two-robot graph, one session of {args.budget} rounds asked at rtf {args.rtf:g}:")
    graphs = {"imitation (Cyclone DDS)": STACKS["imitation (Cyclone DDS)"],
              "rclpy (Fast DDS + profile)": {"PLAYMATES_BACKEND": "rclpy"}}
    rows = {}
    for name, env in graphs.items():
        r = session(env, args.budget, args.rtf, domain)
        rows[name] = r
        print(f"  {name:28s} completed {r['completed']}  wall {r['wall']:6.1f} s  sim {r['sim']:6.1f} s  "
              f"rtf {r['sim'] / r['wall']:4.2f}  CPU {r['cpu']:6.1f} s  CPU per sim s {r['cpu'] / max(r['sim'], 1e-9):5.3f}",
              flush=True)
    base, new = rows["imitation (Cyclone DDS)"], rows["rclpy (Fast DDS + profile)"]
    print(f"  ratio rclpy / imitation: CPU per sim s {(new['cpu'] / new['sim']) / (base['cpu'] / base['sim']):4.2f}")

    if not args.skip_demo:
        print("\nthe demo (playmates demo, its defaults):")
        for name, env in graphs.items():
            r = demo(env, domain)
            print(f"  {name:28s} exit {r['exit']}  wall {r['wall']:6.1f} s  CPU {r['cpu']:6.1f} s  | {' / '.join(r['last'])}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
