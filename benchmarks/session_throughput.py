"""What a whole two-robot session costs: wall time, sim time and CPU of the 13-process graph.

Runs real sessions of ``playmates launch sim`` (playmates.session.run_session), one per
configuration, the same setting, strategy and seed each time, and prints per session:

* wall s and sim s, and the real-time factor the graph sustained (sim s / wall s);
* sim s per round (one learner interaction and one demonstration);
* CPU s of the whole graph (every process of the launch, from getrusage of the reaped
  children) per sim s and per round: the figure that bounds how fast a 2-core machine can go;
* the ratios of wall time and of CPU per round to the baseline's, run in the same process.

Configurations (``--configs``, default both):

* ``baseline``: the graph as it was first written: the turn passes on after the robot is
  home (``hand_over:=home``), /clock at 100 Hz, servo replies spinning the last 2 ms;
* ``tuned``: the defaults now: the turn passes on when the outcome is decided, /clock at 50 Hz,
  replies spinning 0.2 ms.

Usage: python benchmarks/session_throughput.py [--budget 4] [--rtf 1.5] [--configs baseline tuned]
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile

from playmates.session import SessionConfig, run_session

CONFIGS = {
    "baseline": {"hand_over": "home", "sim_args": "--clock-rate 100 --reply-spin 0.002"},
    "tuned": {"hand_over": "outcome", "sim_args": ""},
}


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
    ap.add_argument("--configs", nargs="+", choices=sorted(CONFIGS), default=["baseline", "tuned"])
    ap.add_argument("--domain-id", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "0") or 0) or 57)
    args = ap.parse_args(argv)

    rows = []
    for name in args.configs:
        cfg = SessionConfig(setting=args.setting, strategy=args.strategy, budget=args.budget, batch=8,
                            seed=args.seed, rtf=args.rtf, domain_id=args.domain_id,
                            state_dir=tempfile.mkdtemp(prefix=f"playmates-bench-{name}-"), **CONFIGS[name])
        print(f"{name}: a session of {args.budget} rounds at rtf {args.rtf:g} ({cfg.hand_over=}, sim_args "
              f"{cfg.sim_args or '(defaults)'}) ...", flush=True)
        cpu0 = _children_cpu()
        result = run_session(cfg, lambda kind, data: print(f"  {kind}: {data.get('sequence', '')}", flush=True)
                             if kind in ("interaction", "demonstration") else None)
        cpu = _children_cpu() - cpu0
        rounds = max(1, len(result.interactions))
        rows.append((name, result, cpu, rounds))
        if not result.completed:
            print(f"  incomplete: {result.failures[-3:]} (log {result.log_path})")

    print()
    print(f"{'config':9s} {'done':>5s} {'wall s':>7s} {'sim s':>7s} {'rtf':>5s} {'sim s/round':>11s} "
          f"{'CPU s':>7s} {'CPU/sim s':>9s} {'CPU s/round':>11s} {'wall ratio':>10s} {'CPU ratio':>9s}")
    base = rows[0]
    for name, result, cpu, rounds in rows:
        sim = result.sim_time or float("nan")
        ratio = result.wall_time / base[1].wall_time
        cpu_ratio = (cpu / rounds) / (base[2] / base[3])
        print(f"{name:9s} {len(result.interactions):5d} {result.wall_time:7.1f} {sim:7.1f} "
              f"{sim / result.wall_time:5.2f} {sim / rounds:11.1f} {cpu:7.1f} {cpu / sim:9.3f} "
              f"{cpu / rounds:11.1f} {ratio:10.2f} {cpu_ratio:9.2f}")
    print(f"(machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end; wall, sim and "
          "CPU include each session's start-up and stop)")
    return 0 if all(r[1].completed for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
