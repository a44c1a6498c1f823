"""Latency from a topic message to the page of ``playmates view``, against a plain subscriber.

    python benchmarks/view_latency.py [--count 100] [--rate 10]

A publisher in this process sends Interaction records on /jimmy/interactions (what a robot's
behaviour node sends after every interaction), each stamped with the wall clock just before
publish(). Two receivers hear them at once:

  baseline  a plain rclpy subscriber in another process (the DDS hop alone);
  page      ``playmates view`` (its own process) and a headless chromium on its page: the time
            the page's script has put the record into the log (performance.timeOrigin + now()).

Each is measured with the topics alone (idle) and with both robots' camera (320x240 bgr8 at
5 Hz) and audio (512 samples at 16 kHz: 31 chunks/s) streaming into the view as in a session
(streams), and for both of the view's executors (``--executor events``, the default, and
``single``, rclpy's SingleThreadedExecutor). The page's latency is split into the DDS hop (the
view's node receiving), the view (until the update is built) and the page (WebSocket, parse,
draw). Also printed: the view's CPU over each case (its /stats). Latency is receive time minus
stamp; all processes share this host's clock.
"""

from __future__ import annotations

import argparse
import array
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))
from playmates.launch.dds import local_environment  # noqa: E402


def _receiver(count: int, seconds: float) -> int:
    """The baseline: a plain subscriber; prints one JSON line of latencies (s)."""
    import rclpy
    from playmates_msgs.msg import Interaction
    from rclpy.node import Node

    from playmates_ros import qos

    rclpy.init(args=[])
    node = Node("bench_view_baseline")
    got: dict[int, float] = {}

    def heard(msg) -> None:  # noqa: ANN001
        got.setdefault(int(msg.sequence), time.time() - (msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9))

    node.create_subscription(Interaction, "/jimmy/interactions", heard, qos.RECORDS)
    print("ready", flush=True)
    deadline = time.monotonic() + seconds
    while len(got) < count and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    print(json.dumps({"latencies": [got[k] for k in sorted(got)]}), flush=True)
    node.destroy_node()
    rclpy.shutdown()
    return 0


def _stats(url: str) -> dict:
    with urllib.request.urlopen(url + "stats", timeout=5) as reply:
        return json.loads(reply.read())


def _pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def _streams(node, stop: threading.Event) -> None:  # noqa: ANN001
    """Both robots' camera frames (5 Hz) and audio chunks (31 Hz), as the simulated hardware sends them."""
    from playmates_msgs.msg import AudioChunk
    from sensor_msgs.msg import Image

    from playmates_ros import qos

    frame = np.random.default_rng(1).integers(0, 255, (240, 320, 3), dtype=np.uint8)
    samples = (np.sin(np.arange(512) / 3.0) * 300).astype(np.int16)
    pubs = [(node.create_publisher(Image, f"/{r}/camera/image_raw", qos.SENSOR),
             node.create_publisher(AudioChunk, f"/{r}/audio", qos.AUDIO)) for r in ("jimmy", "jenny")]
    image = Image(height=240, width=320, encoding="bgr8", step=960, data=array.array("B", frame.tobytes()))
    chunk = AudioChunk(sample_rate=16000, channels=1, samples=array.array("h", samples.tobytes()))
    tick = 0
    while not stop.is_set():
        now = time.time()
        for img_pub, audio_pub in pubs:
            chunk.header.stamp.sec, chunk.header.stamp.nanosec = int(now), int((now % 1) * 1e9)
            audio_pub.publish(chunk)
            if tick % 6 == 0:
                image.header.stamp = chunk.header.stamp
                img_pub.publish(image)
        tick += 1
        time.sleep(1 / 31.25)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=100, help="interactions per case (default 100)")
    parser.add_argument("--rate", type=float, default=10.0, help="interactions per second (default 10)")
    parser.add_argument("--receiver", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.receiver:
        return _receiver(args.count, 120.0)

    import rclpy
    from diagnostic_msgs.msg import KeyValue
    from playmates_msgs.msg import Interaction
    from rclpy.node import Node

    from playmates.view.process import ViewProcess
    from playmates_ros import qos
    from support.browser import chromium

    domain = 150 + os.getpid() % 50
    os.environ.update(local_environment(domain))
    rclpy.init(args=[])
    node = Node("bench_view_publisher")
    results = []
    with tempfile.TemporaryDirectory(prefix="playmates-bench-view-") as tmp, chromium() as browser:
        for executor, case in (("events", "idle"), ("events", "streams"), ("single", "idle"), ("single", "streams")):
            # A fresh view per case: its log (and the page's) starts empty, sequence 1 again.
            view = ViewProcess(domain, ["jimmy", "jenny"], Path(tmp) / f"view-{executor}-{case}.log",
                               extra=["--executor", executor])
            url = view.wait_url()
            baseline = subprocess.Popen([sys.executable, __file__, "--receiver", "--count", str(args.count)],
                                        stdout=subprocess.PIPE, text=True, env=os.environ.copy())
            assert baseline.stdout.readline().strip() == "ready"
            pub = node.create_publisher(Interaction, "/jimmy/interactions", qos.RECORDS)
            deadline = time.monotonic() + 30
            while pub.get_subscription_count() < 2 and time.monotonic() < deadline:
                time.sleep(0.05)
            browser.get(url)
            while not browser.execute_script("return document.body.dataset.connected === 'true'"):
                time.sleep(0.05)
            stop = threading.Event()
            streamer = threading.Thread(target=_streams, args=(node, stop), daemon=True)
            if case == "streams":
                streamer.start()
                time.sleep(2.0)  # streams flowing before the first record
            before = _stats(url)
            for sequence in range(1, args.count + 1):
                msg = Interaction(robot="jimmy", sequence=sequence, object_id="small-green", action_type="poke",
                                  sound=sequence % 3 == 0, sound_level=float("nan"), strategy="switch-sides:novelty")
                msg.parameters = [KeyValue(key="speed", value="fast"), KeyValue(key="distance", value="close")]
                now = time.time()
                msg.header.stamp.sec, msg.header.stamp.nanosec = int(now), int((now % 1) * 1e9)
                pub.publish(msg)
                time.sleep(1 / args.rate)
            deadline = time.monotonic() + 30
            shown: list = []
            while time.monotonic() < deadline:
                shown = browser.execute_script("return window.playmatesView.received.filter(r => r.robot === 'jimmy')")
                if len(shown) >= args.count:
                    break
                time.sleep(0.1)
            after = _stats(url)
            stop.set()
            if streamer.is_alive():
                streamer.join()
            base = json.loads(baseline.communicate(timeout=60)[0].strip().splitlines()[-1])["latencies"]
            node.destroy_publisher(pub)
            view.stop()
            page = [r["shown"] / 1000 - r["t"] for r in shown]
            parts = {"DDS hop to the view": [r["rx"] - r["t"] for r in shown],
                     "in the view": [r["sent"] - r["rx"] for r in shown],
                     "WebSocket to the page": [r["arrived"] / 1000 - r["sent"] for r in shown],
                     "the page drawing it": [(r["shown"] - r["arrived"]) / 1000 for r in shown]}
            cpu = after["cpu_s"] - before["cpu_s"]
            wall = after["wall_s"] - before["wall_s"]
            results.append((f"{case}, {executor}", len(base), base, len(page), page, parts, cpu, wall))

    node.destroy_node()
    rclpy.shutdown()
    print(f"\nInteraction records at {args.rate:g}/s, {args.count} per case; latency = receive time - stamp\n")
    print("| case | receiver | received | p50 | p95 | max |")
    print("|---|---|---|---|---|---|")
    for case, nb, base, npg, page, parts, _cpu, _wall in results:
        for name, n, values in (("plain rclpy subscriber (baseline)", nb, base), ("page in chromium", npg, page),
                                *((f"  of which {k}", npg, v) for k, v in parts.items())):
            print(f"| {case} | {name} | {n}/{args.count} | {1e3 * _pct(values, 50):.1f} ms | "
                  f"{1e3 * _pct(values, 95):.1f} ms | {1e3 * max(values, default=float('nan')):.1f} ms |")
    print()
    for case, _nb, base, _npg, page, _parts, cpu, wall in results:
        print(f"{case}: page p50 / baseline p50 = {_pct(page, 50) / _pct(base, 50):.1f}x; "
              f"view CPU {cpu:.2f} s over {wall:.1f} s = {100 * cpu / wall:.1f} % of one core")
    return 0


if __name__ == "__main__":
    sys.exit(main())
