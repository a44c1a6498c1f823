"""What a whole two-robot session costs: wall time, sim time and CPU of the 13-process graph.

Runs real sessions of ``playmates launch sim`` (playmates.session.run_session), one per
configuration, the same setting, strategy and seed each time, and prints per session:

* wall s and sim s, and the real-time factor the graph sustained (sim s / wall s);
* sim s per round (one learner interaction and one demonstration);
* CPU s of the whole graph (every process of the launch, from getrusage of the reaped
  children) per sim s and per round: the figure that bounds how fast a 2-core machine can go;
* the ratios of wall time and of CPU per round to the baseline's, run in the same process.

Configurations (``--configs``, default all three, run one after another in this process):

* ``rclpy``: the graph as it first ran on ROS 2 Jazzy's rclpy (issue 12): a process per node
  (13 processes), rclpy's SingleThreadedExecutor (``PLAYMATES_EXECUTOR=single``), /clock at
  50 Hz, audio in hw/audio.yaml's 512-sample chunks;
* ``tuned``: the defaults now: each robot's nodes in two containers (hardware, learning), the
  EventsExecutor;
* ``lean``: ``tuned`` with /clock at 20 Hz and 2048-sample audio chunks (``--clock-rate 20
  --audio-block 2048``): fewer messages every node with use_sim_time wakes for.

Servo timeouts are counted from the session's launch.log (the dynamixel nodes' lines saying a
servo stopped answering or a wheel or hold command failed). The last line says whether each
configuration's session made the same interactions with the same heard outcomes as the first.

Usage: python benchmarks/session_throughput.py [--budget 4] [--rtf 1.5] [--configs baseline tuned]
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
from pathlib import Path

from playmates.session import SessionConfig, run_session

#: name -> (SessionConfig fields, environment of the graph)
CONFIGS: dict[str, tuple[dict[str, object], dict[str, str]]] = {
    "rclpy": ({"containers": False, "sim_args": "--clock-rate 50 --audio-block 512"}, {"PLAYMATES_EXECUTOR": "single"}),
    "tuned": ({}, {"PLAYMATES_EXECUTOR": "events"}),
    "lean": ({"sim_args": "--clock-rate 20 --audio-block 2048"}, {"PLAYMATES_EXECUTOR": "events"}),
}
ORDER = ("rclpy", "tuned", "lean")


def _servo_timeouts(log_path: str) -> int:
    try:
        text = Path(log_path).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return -1
    # What the driver says when a transfer went unanswered (its start-up line names the reply
    # timeout it plans with: not one).
    signs = ("stopped answering", "servos not answering", "wheel command failed", "could not hold the joints")
    return sum(1 for line in text.splitlines() if "dynamixel" in line and any(sign in line for sign in signs))


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--budget", type=int, default=4, help="interactions per robot (default 4)")
    ap.add_argument("--rtf", type=float, default=1.5, help="real-time factor of the simulated hardware")
    ap.add_argument("--setting", default="act50-obj50")
    ap.add_argument("--strategy", default="stimulus-enhancement")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--configs", nargs="+", choices=ORDER, default=list(ORDER),
                    help="configurations to run, in this order; the first is the baseline of the ratios")
    ap.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0") or 0) or 57)
    args = ap.parse_args(argv)

    rows = []
    for name in args.configs:
        fields, env = CONFIGS[name]
        os.environ.update(env)
        cfg = SessionConfig(setting=args.setting, strategy=args.strategy, budget=args.budget, batch=8,
                            seed=args.seed, rtf=args.rtf, domain_id=args.domain_id,
                            state_dir=tempfile.mkdtemp(prefix=f"playmates-bench-{name}-"), **fields)
        print(f"{name}: a session of {args.budget} rounds at rtf {args.rtf:g} (containers {cfg.containers}, "
              f"executor {env['PLAYMATES_EXECUTOR']}, sim_args {cfg.sim_args or '(defaults)'}) ...", flush=True)
        cpu0 = _children_cpu()
        result = run_session(cfg, lambda kind, data: print(f"  {kind}: {data.get('sequence', '')}", flush=True)
                             if kind in ("interaction", "demonstration") else None)
        cpu = _children_cpu() - cpu0
        rounds = max(1, len(result.interactions))
        rows.append((name, result, cpu, rounds, _servo_timeouts(result.log_path)))
        if not result.completed:
            print(f"  incomplete: {result.failures[-3:]} (log {result.log_path})")

    print()
    print(f"{'config':7s} {'done':>5s} {'wall s':>7s} {'sim s':>7s} {'rtf':>5s} {'sim s/round':>11s} "
          f"{'CPU s':>7s} {'CPU/sim s':>9s} {'CPU s/round':>11s} {'timeouts':>8s} {'wall ratio':>10s} {'CPU/sim ratio':>13s}")
    base = rows[0]
    base_cpu_per_sim = base[2] / (base[1].sim_time or float("nan"))
    for name, result, cpu, rounds, timeouts in rows:
        sim = result.sim_time or float("nan")
        ratio = result.wall_time / base[1].wall_time
        print(f"{name:7s} {len(result.interactions):5d} {result.wall_time:7.1f} {sim:7.1f} "
              f"{sim / result.wall_time:5.2f} {sim / rounds:11.1f} {cpu:7.1f} {cpu / sim:9.3f} "
              f"{cpu / rounds:11.1f} {timeouts:8d} {ratio:10.2f} {(cpu / sim) / base_cpu_per_sim:13.2f}")
    def outcomes(result: object) -> list[tuple[object, ...]]:
        records = [*result.interactions, *result.demonstrations]
        return [(r.get("robot"), r.get("sequence"), r.get("object_id"), r.get("action_type"),
                 tuple(sorted(r.get("parameters", {}).items())), r.get("sound")) for r in records]

    for name, result, *_ in rows[1:]:
        same = outcomes(result) == outcomes(base[1])
        print(f"{name}: the same interactions and heard outcomes as {base[0]}: {'yes' if same else 'NO'}")
    print(f"(machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end; wall, sim and "
          "CPU include each session's start-up and stop)")
    return 0 if all(r[1].completed for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
