"""``playmates physical``: Table 8 on simulated hardware, and a recorded session replayed.

- ``playmates physical table8``: every run of Table 8 as a real two-robot session; prints the
  recall table beside the paper's and writes table8.json and table8.md. Strategies beyond the
  paper's two (a switcher, another of Table 6) are extra columns after the paper's.
- ``playmates physical record --out BAG``: one session, recorded as a rosbag2 (MCAP) bag.
- ``playmates physical replay BAG``: the bag's interactions replayed into a fresh learner node;
  checks that it learns the very model the session's learner published.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import signal
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from tqdm import tqdm

from playmates.domain import physical_environment
from playmates.physical import PAPER_TABLE8, ROW_LABELS, STRATEGIES
from playmates.session import SessionConfig, SessionError, action_text, run_session
from playmates.strategies import STRATEGIES as TABLE6
from playmates.switching import LABELS, SWITCHERS, split_label

#: What --strategies takes: the paper's two first, then the rest of Table 6 and the switchers.
CHOICES = (*STRATEGIES, *(s for s in TABLE6 if s not in STRATEGIES), *SWITCHERS)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("physical", help="the physical experiment (Sect. 6) on simulated hardware",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    verbs = p.add_subparsers(dest="verb", metavar="VERB", required=True)

    t = verbs.add_parser("table8", help="Table 8: recall of stimulus enhancement and blind mimicking",
                         description="Run Table 8's 4 settings x 2 strategies x --reps sessions. Other "
                         "strategies given to --strategies (a switcher, e.g. switch-sides, or another of "
                         "Table 6) run the same sessions and are extra columns after the paper's.")
    t.add_argument("--reps", type=int, default=5, help="runs per cell (paper: 5)")
    t.add_argument("--budget", type=int, default=8, help="interactions per run (paper: 8)")
    t.add_argument("--rtf", type=float, default=1.4,
                   help="real-time factor of each session's simulated hardware (default 1.4: two sessions at "
                   "once sustain about 1.3 each on 2 cores)")
    t.add_argument("--settings", nargs="+", default=list(PAPER_TABLE8), choices=list(PAPER_TABLE8))
    t.add_argument("--strategies", nargs="+", default=list(STRATEGIES), choices=list(CHOICES), metavar="STRATEGY",
                   help="the paper's stimulus-enhancement and blind-mimicking (default), and any other of "
                   f"Table 6 or a switcher ({', '.join(SWITCHERS)}) as extra columns")
    t.add_argument("--seed", type=int, default=1, help="run r uses seed SEED + r")
    t.add_argument("--out", default="results/physical", help="folder for table8.json/.md and logs")
    t.add_argument("--domain-id", type=int, default=None,
                   help="DDS domain of the sessions (default $ROS_DOMAIN_ID); with --jobs N, N domains from it")
    t.add_argument("--jobs", type=int, default=2,
                   help="sessions at once, each its own graph, DDS domain and servo ptys (default 2: a "
                   "session takes about 0.85 cores at 1.3x real time, so 2 cores hold two)")
    t.add_argument("--resume", action="store_true",
                   help="keep the completed runs of --out's table8.json and run only the missing ones")
    t.set_defaults(func=table8)

    r = verbs.add_parser("record", help="run one session and record it as a bag")
    r.add_argument("--out", required=True, help="bag directory to create")
    r.add_argument("--setting", default="act50-obj50")
    r.add_argument("--strategy", default="blind-mimicking")
    r.add_argument("--budget", type=int, default=8)
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--rtf", type=float, default=1.5)
    r.add_argument("--domain-id", type=int, default=None)
    r.set_defaults(func=record)

    b = verbs.add_parser("replay", help="replay a recorded session into a fresh learner")
    b.add_argument("bag", help="a bag written by `playmates physical record`")
    b.add_argument("--robot", default="jimmy", help="whose learner to reproduce")
    b.add_argument("--rate", type=float, default=5.0, help="playback speed factor")
    b.add_argument("--domain-id", type=int, default=None)
    b.set_defaults(func=replay)


def _wait_for_workers(pool: ProcessPoolExecutor, pids) -> None:  # noqa: ANN001
    """Wait for the workers to end; another Ctrl-C meanwhile is passed on to them, not a reason to leave."""
    while True:
        try:
            pool.shutdown(wait=True, cancel_futures=True)
            return
        except KeyboardInterrupt:
            _interrupt_workers(pids)


def _pct(values: list[float]) -> str:
    return "n/a" if not values else f"{100 * statistics.fmean(values):.0f}%"


#: Which of the --jobs worker processes this is (1..N); 0 in the main process.
_SLOT = 0
#: In a worker: set by the main process when the table is interrupted (no session starts then).
_STOPPING = None
_IN_SESSION = False


def _slot_init(counter, pids, stopping) -> None:  # noqa: ANN001 - multiprocessing.Value, Array, Value
    global _SLOT, _STOPPING
    with counter.get_lock():
        counter.value += 1
        _SLOT = counter.value
        pids[_SLOT - 1] = os.getpid()
    _STOPPING = stopping
    # Ctrl-C stops a running session (which stops its graph); between sessions there is nothing
    # to stop, and an idle worker interrupted would only print a traceback.
    signal.signal(signal.SIGINT, _worker_interrupt)


def _worker_interrupt(signum: int, frame: object) -> None:
    if _IN_SESSION:
        raise KeyboardInterrupt


def _interrupt_workers(pids) -> None:  # noqa: ANN001 - a multiprocessing.Array
    """Ctrl-C each worker, as a terminal would: its session stops its own graph, then it ends."""
    for pid in list(pids):
        if pid:
            try:
                os.kill(pid, signal.SIGINT)
            except ProcessLookupError:
                pass


def _one_run(setting: str, strategy: str, rep: int, args: argparse.Namespace) -> dict[str, Any]:
    """One Table 8 session (in a worker process when --jobs > 1); never raises for a failed session."""
    out = Path(args.out)
    domain = args.domain_id if args.domain_id is not None else int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    # Sessions running at once must not hear each other (a DDS domain each) nor share servo ptys:
    # each links its own in a private folder (SessionConfig.sim_dir), so another session on this
    # host (another table, a demo) cannot replace them mid-run.
    config = SessionConfig(setting=setting, strategy=strategy, budget=args.budget,
                           batch=args.budget, seed=args.seed + rep, rtf=args.rtf, domain_id=domain + _SLOT,
                           state_dir=tempfile.mkdtemp(prefix=f"table8-{setting}-{strategy}-{rep}-", dir=out))
    run: dict[str, Any] = {"setting": setting, "strategy": strategy, "rep": rep, "seed": config.seed,
                           "budget": args.budget, "rtf": args.rtf}
    global _IN_SESSION
    if _STOPPING is not None and _STOPPING.value:
        raise SessionError("Table 8 was interrupted; this run was not started")
    _IN_SESSION = True
    try:
        result = run_session(config)
    except SessionError as exc:
        return {**run, "completed": False, "recall": math.nan, "error": str(exc)}
    finally:
        _IN_SESSION = False
    env = physical_environment(setting)
    records = result.interactions + result.demonstrations
    faithful = sum(env.sounds(r["object_id"], action_text(r)) == r["sound"] for r in records)
    chosen: dict[str, int] = {}
    for r in result.interactions:  # a switcher's choice per interaction (a fixed strategy: itself)
        label = split_label(r["strategy"])[1]
        chosen[label] = chosen.get(label, 0) + 1
    return {**run, "completed": result.completed, "recall": result.recall, "chosen": chosen,
            # How many interactions (both robots') were heard as the setting says the intended
            # object and action sound: where they differ, motion or perception got in the way.
            "outcomes_as_the_setting_says": faithful, "outcomes": len(records),
            "accuracy": result.model.get("accuracy", math.nan),
            "correct_decision": result.model.get("correct_decision", math.nan),
            "interactions": len(result.interactions),
            "sounds": sum(r["sound"] for r in result.interactions),
            "failures": len(result.failures), "failure_texts": result.failures[-5:],
            "wall_time": round(result.wall_time, 1), "sim_time": round(result.sim_time, 1),
            "log": result.log_path}


def extra_strategies(strategies: list[str]) -> list[str]:
    """The strategies of ``strategies`` that the paper's Table 8 has no column for, in order."""
    return [s for s in dict.fromkeys(strategies) if s not in STRATEGIES]


def _table(runs: list[dict[str, Any]], settings: list[str], strategies: list[str]) -> str:
    """The paper's four columns as they are, then one column per extra strategy that ran."""
    extras = extra_strategies(strategies)
    header = ["Environment", "Stim. Enh. (paper)", "Stim. Enh. (here)", "B. Mimicking (paper)", "B. Mimicking (here)",
              *(f"{LABELS.get(s, s)} (here)" for s in extras)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for setting in settings:
        row = [ROW_LABELS[setting]]
        for strategy in (*STRATEGIES, *extras):
            done = [r["recall"] for r in runs if r["setting"] == setting and r["strategy"] == strategy
                    and r["completed"]]
            if strategy in STRATEGIES:
                row.append(f"{PAPER_TABLE8[setting][strategy]:.0f}%")
            row.append(f"{_pct(done)} (n={len(done)})" if strategy in strategies else "-")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def _save(out: Path, runs: list[dict[str, Any]], args: argparse.Namespace, wall: float) -> str:
    table = _table(runs, args.settings, args.strategies)
    # Written after every run (to a temporary file, then renamed): an interrupted table loses nothing.
    for name, text in (("table8.md", table + "\n"),
                       ("table8.json", json.dumps({"paper": PAPER_TABLE8, "runs": runs, "reps": args.reps,
                                                   "budget": args.budget, "rtf": args.rtf, "jobs": args.jobs,
                                                   "wall_time": wall}, indent=1))):
        tmp = out / (name + ".tmp")
        tmp.write_text(text)
        os.replace(tmp, out / name)
    return table


def _key(run: dict[str, Any]) -> tuple:
    return (run["setting"], run["strategy"], int(run["seed"]), int(run.get("budget", 8)))


def completed_runs(path: Path) -> list[dict[str, Any]]:
    """The completed runs of an earlier table8.json (none if there is no such file)."""
    if not path.exists():
        return []
    try:
        runs = json.loads(path.read_text())["runs"]
        return [r for r in runs if r.get("completed") and _key(r)]
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise SessionError(f"{path} cannot be resumed from ({type(exc).__name__}: {exc}); "
                           "move it away or drop --resume") from exc


def plan(settings: list[str], strategies: list[str], reps: int, seed: int, budget: int,
         done: list[dict[str, Any]]) -> list[tuple[str, str, int]]:
    """The (setting, strategy, rep) sessions still to run, repetition by repetition.

    In that order an interrupted table has about as many runs in every cell; a run already
    ``done`` (same setting, strategy, seed and budget) is not run again.
    """
    have = {_key(r) for r in done}
    return [(s, g, rep) for rep in range(reps) for s in settings for g in strategies
            if (s, g, seed + rep, budget) not in have]


def table8(args: argparse.Namespace) -> int:
    if args.jobs < 1:
        raise SessionError(f"--jobs {args.jobs}: give at least 1 session at a time")
    if args.reps < 1:
        raise SessionError(f"--reps {args.reps}: give at least 1 run per cell")
    for setting in args.settings:  # every name and number, before the first session starts
        for strategy in args.strategies:
            SessionConfig(setting=setting, strategy=strategy, budget=args.budget, batch=max(args.budget, 1),
                          seed=args.seed, rtf=args.rtf, domain_id=args.domain_id).check()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = completed_runs(out / "table8.json") if args.resume else []
    cells = plan(args.settings, args.strategies, args.reps, args.seed, args.budget, runs)
    if runs:
        print(f"resuming: {len(runs)} completed runs kept from {out / 'table8.json'}, {len(cells)} to go")
    started = time.monotonic()

    def report(run: dict[str, Any]) -> None:
        runs.append(run)
        _save(out, runs, args, time.monotonic() - started)
        tqdm.write(f"{run['setting']:12s} {run['strategy']:21s} run {run['rep'] + 1}: "
                   + (f"recall {run['recall']:.2f} ({run['interactions']} interactions, "
                      f"{run['sounds']} with sound, {run['failures']} failures, "
                      f"{run['outcomes_as_the_setting_says']}/{run['outcomes']} outcomes as the setting says, "
                      f"{run['wall_time']} s)"
                      + (f"; chose {', '.join(f'{k} x{v}' for k, v in run['chosen'].items())}"
                         if run["strategy"] in SWITCHERS else "")
                      if run["completed"] else f"INCOMPLETE {run.get('error', '')} {run.get('failure_texts', '')}"))

    bar = tqdm(total=len(cells), desc="Table 8 sessions", unit="session", disable=None)
    if args.jobs == 1:
        for setting, strategy, rep in cells:
            report(_one_run(setting, strategy, rep, args))
            bar.update()
    else:
        spawn = multiprocessing.get_context("spawn")
        counter, pids, stopping = spawn.Value("i", 0), spawn.Array("i", args.jobs), spawn.Value("b", 0)
        pool = ProcessPoolExecutor(args.jobs, mp_context=spawn, initializer=_slot_init,
                                   initargs=(counter, pids, stopping))
        try:
            futures = [pool.submit(_one_run, s, g, rep, args) for s, g, rep in cells]
            for future in as_completed(futures):
                report(future.result())
                bar.update()
        except KeyboardInterrupt:
            # SIGTERM (or Ctrl-C) reached this process alone: no new session starts, the running
            # ones stop their graphs; the runs reported so far are saved already.
            stopping.value = 1
            pool.shutdown(wait=False, cancel_futures=True)
            _interrupt_workers(pids)
            _wait_for_workers(pool, pids)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    bar.close()
    wall = time.monotonic() - started
    table = _save(out, runs, args, wall)
    from playmates.physical.plot import table8_figure

    figure = table8_figure(runs, args.settings, out / "table8.png", extra_strategies(args.strategies))
    print(f"\nTable 8, recall over the 72 test cases, {args.reps} runs of {args.budget} interactions "
          f"per cell ({wall / 60:.1f} min):\n{table}")
    print(f"written: {out / 'table8.md'}, {out / 'table8.json'}, {figure}")
    return 0 if all(r["completed"] for r in runs) else 1


def record(args: argparse.Namespace) -> int:
    if Path(args.out).exists():
        raise SessionError(f"{args.out} exists; choose a new bag directory with --out")
    config = SessionConfig(setting=args.setting, strategy=args.strategy, budget=args.budget,
                           batch=max(args.budget, 1), seed=args.seed, rtf=args.rtf, domain_id=args.domain_id,
                           record=args.out)
    config.check()
    result = run_session(config)
    if not result.completed:
        print(f"session incomplete; see {result.log_path}")
        return 1
    print(f"recorded {len(result.interactions)} interactions of {config.learner} in {args.out}; "
          f"model v{result.model.get('version')} recall {result.recall:.2f}")
    return 0


def replay(args: argparse.Namespace) -> int:
    from playmates.physical.replay import replay_into_fresh_learner

    if not (math.isfinite(args.rate) and args.rate > 0):
        raise SessionError(f"--rate must be a positive playback speed factor, e.g. 5, got {args.rate}")
    if not Path(args.bag).exists():
        raise SessionError(f"bag {args.bag} does not exist; record one with `playmates physical record --out BAG`")

    outcome = replay_into_fresh_learner(Path(args.bag), robot=args.robot, rate=args.rate,
                                        domain_id=args.domain_id)
    print(outcome.summary())
    return 0 if outcome.identical else 1
