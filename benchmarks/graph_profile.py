"""Where the CPU of the two-robot graph goes: CPU seconds per sim second of each process.

Starts ``playmates launch sim --local`` (the demo's graph) as a session would, lets it run for
``--seconds`` of wall time, and reads every process's CPU time (utime + stime from
/proc/<pid>/stat, children included) at the start and the end of a window that begins once
the robots are exploring; sim time comes from /clock. Prints, per process, CPU s per sim s and
its share, and the whole graph's total, then stops the graph.

    python benchmarks/graph_profile.py [--seconds 60] [--rtf 1.0] [--py-spy DIR] [-- graph args]

With ``--py-spy DIR`` each process is also sampled by py-spy (``py-spy record --pid``) for the
window; DIR gets its collapsed stacks (``<process>.txt``, for flamegraph.pl or speedscope) and
the functions with the most samples are printed per process.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
from playmates.launch.dds import local_environment  # noqa: E402

TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float | None:
    """utime + stime of ``pid`` (and its reaped children), or None when it is gone."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    utime, stime, cutime, cstime = (int(fields[i]) for i in (11, 12, 13, 14))
    return (utime + stime + cutime + cstime) / TICK


def children(pid: int) -> list[int]:
    out = []
    for path in Path("/proc").iterdir():
        if path.name.isdigit():
            try:
                ppid = int(path.joinpath("stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            if ppid == pid:
                out.append(int(path.name))
    return out


def label_of(pid: int, labels: dict[int, str]) -> str:
    if pid in labels:
        return labels[pid]
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return str(pid)
    text = " ".join(c.decode(errors="replace") for c in cmd if c)
    if "render_worker" in text or "multiprocessing" in text:
        return "sim/render worker"
    return text[:60]


class ClockWatch:
    """The latest /clock, from a private rclpy context."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        self.context = Context()
        rclpy.init(args=[], context=self.context)
        self.node = Node("_graph_profile", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.now = 0.0
        self.node.create_subscription(Clock, "/clock", self._on, QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))

    def _on(self, msg) -> None:  # noqa: ANN001
        self.now = msg.clock.sec + msg.clock.nanosec * 1e-9

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.node.destroy_node()
        self.executor.shutdown(timeout_sec=1.0)
        self.context.try_shutdown()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="wall seconds measured (default 60)")
    ap.add_argument("--warmup", type=float, default=25.0, help="wall seconds before measuring (start-up)")
    ap.add_argument("--rtf", type=float, default=1.0)
    ap.add_argument("--py-spy", metavar="DIR", help="also record a py-spy flame graph per process into DIR")
    ap.add_argument("graph_args", nargs="*", help="more graph arguments (name:=value)")
    args = ap.parse_args()
    domain = 160 + os.getpid() % 40
    os.environ.update(local_environment(domain))
    state = tempfile.mkdtemp(prefix="graph-profile-")
    argv = [sys.executable, "-m", "playmates.cli", "launch", "sim", "--local", "--domain-id", str(domain),
            f"rtf:={args.rtf:g}", "budget:=100", f"state_dir:={state}", f"sim_dir:={state}/sim", "fresh:=true",
            *args.graph_args]
    log = open(Path(state) / "launch.log", "w+")
    launcher = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    clock = ClockWatch()
    spies = []
    try:
        clock.spin(args.warmup)
        labels = {}
        for match in re.finditer(r"\[INFO\] \[([^\]]+)\]: process started with pid \[(\d+)\]", Path(log.name).read_text()):
            labels[int(match.group(2))] = match.group(1)
        pids = sorted(set(labels) | {c for p in labels for c in children(p)})
        if args.py_spy:
            Path(args.py_spy).mkdir(parents=True, exist_ok=True)
            for pid in pids:
                name = label_of(pid, labels).replace("/", "_").replace(" ", "_")
                spies.append(subprocess.Popen(
                    [str(Path(sys.executable).parent / "py-spy"), "record", "--pid", str(pid), "--duration",
                     str(int(args.seconds)), "--rate", "50", "--format", "raw", "--output", f"{args.py_spy}/{name}.txt"],
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        start_cpu = {pid: cpu_seconds(pid) for pid in pids}
        sim0, wall0 = clock.now, time.monotonic()
        launcher_cpu0 = cpu_seconds(launcher.pid)
        clock.spin(args.seconds)
        sim1, wall1 = clock.now, time.monotonic()
        end_cpu = {pid: cpu_seconds(pid) for pid in pids}
        launcher_cpu1 = cpu_seconds(launcher.pid)
    finally:
        for spy in spies:
            spy.wait(30)
        clock.close()
        os.killpg(launcher.pid, signal.SIGINT)
        try:
            launcher.wait(30)
        except subprocess.TimeoutExpired:
            os.killpg(launcher.pid, signal.SIGKILL)
    sim = sim1 - sim0
    wall = wall1 - wall0
    rows = []
    for pid in pids:
        if start_cpu.get(pid) is None or end_cpu.get(pid) is None:
            continue
        rows.append((label_of(pid, labels), end_cpu[pid] - start_cpu[pid]))
    if launcher_cpu0 is not None and launcher_cpu1 is not None:
        rows.append(("launcher", launcher_cpu1 - launcher_cpu0))
    total = sum(c for _, c in rows)
    print(f"load average {os.getloadavg()[0]:.1f}; {wall:.1f} s wall, {sim:.1f} s sim (sustained rtf {sim / wall:.2f})")
    print(f"{'process':34s} {'CPU s':>7s} {'per sim s':>9s} {'share':>6s}")
    for name, cpu in sorted(rows, key=lambda r: -r[1]):
        print(f"{name:34s} {cpu:7.2f} {cpu / sim:9.3f} {100 * cpu / total:5.1f}%")
    print(f"{'whole graph':34s} {total:7.2f} {total / sim:9.3f}")
    if args.py_spy:
        for path in sorted(Path(args.py_spy).glob("*.txt")):
            print(f"\n{path.stem}: {hot_functions(path)}")
    return 0


def hot_functions(path: Path, top: int = 8) -> str:
    """The functions with most samples (inclusive) in py-spy's collapsed stacks, as percentages."""
    total = 0
    inclusive: dict[str, int] = {}
    for line in path.read_text().splitlines():
        stack, _, count = line.rpartition(" ")
        if not count.isdigit():
            continue
        n = int(count)
        total += n
        for frame in set(stack.split(";")):
            name = frame.split(" (")[0]
            if name and not name.startswith("<module>") and not name.startswith("process "):
                inclusive[name] = inclusive.get(name, 0) + n
    if not total:
        return "no samples"
    ranked = sorted(inclusive.items(), key=lambda kv: -kv[1])
    return ", ".join(f"{name} {100 * n / total:.0f}%" for name, n in ranked[:top])


if __name__ == "__main__":
    sys.exit(main())
