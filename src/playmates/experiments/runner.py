"""Play a list of conditions over several processes, with a progress bar.

Work is cut into blocks of repetitions; a block's results depend only on (seed, condition,
repetitions), so the number of processes and the block size never change a result.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import signal
import time

from playmates.children import pdeathsig
from playmates.domain import STUDY_PERCENTAGES
from playmates.experiments.core import Condition, ConditionResult, run_condition, systematic

__all__ = ["run", "run_systematic", "default_processes"]

log = logging.getLogger(__name__)

BLOCK = 200  # repetitions per task: the per-step cost of numpy calls is paid once per block


def default_processes() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def _worker_signals(parent: int) -> None:
    """In a pool worker: Ctrl-C is the parent's to handle, and SIGTERM (the pool's terminate) just ends it.

    Forked workers inherit the parent's handlers, which turn SIGTERM into KeyboardInterrupt; a
    worker interrupted that way would print a traceback for a stop that is on purpose. A worker
    the pool forks again while it is being terminated is missed by terminate(), so each worker
    also ends with its parent (a clean-clone run found one left over after Ctrl-C).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    with_parent = pdeathsig(signal.SIGTERM, parent)
    if with_parent is not None:
        with_parent()


def _cost(cond: Condition, n_reps: int) -> float:
    weight = sum(1.0 if c == "svm" else 4.0 for c in cond.classifiers)
    return n_reps * (len(cond.checkpoints) * weight + 0.05 * max(cond.checkpoints))


def _task(args: tuple[Condition, int, int, int]) -> tuple[Condition, ConditionResult]:
    cond, seed, start, stop = args
    return cond, run_condition(cond, seed, range(start, stop))


def _systematic_task(args: tuple[str, str, int]) -> tuple[tuple[str, str], dict]:
    objs, acts, seed = args
    return (objs, acts), systematic(objs, acts, seed)


def _progress(total: int, desc: str, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="task", disable=None if enabled else True, leave=False)


def run(conditions: list[Condition], seed: int, reps: int, processes: int | None = None,
        progress: bool = True, block: int = BLOCK) -> dict[Condition, ConditionResult]:
    """Play ``reps`` repetitions of every condition; returns results keyed by condition."""
    processes = processes or default_processes()
    tasks = [(c, seed, s, min(s + block, reps)) for c in conditions for s in range(0, reps, block)]
    tasks.sort(key=lambda t: -_cost(t[0], t[3] - t[2]))  # longest first balances the pool
    parts: dict[Condition, list[ConditionResult]] = {}
    t0 = time.perf_counter()
    with _progress(len(tasks), "conditions", progress) as bar:
        if processes == 1:
            results = map(_task, tasks)
            for cond, res in results:
                parts.setdefault(cond, []).append(res)
                bar.update()
        else:
            ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
            with ctx.Pool(processes, initializer=_worker_signals, initargs=(os.getpid(),)) as pool:
                for cond, res in pool.imap_unordered(_task, tasks):
                    parts.setdefault(cond, []).append(res)
                    bar.update()
    out = merge_blocks(parts)
    log.info("played %d conditions x %d repetitions in %.1f s on %d processes",
             len(conditions), reps, time.perf_counter() - t0, processes)
    return out


def run_systematic(seed: int, processes: int | None = None) -> dict[tuple[str, str], dict]:
    """Sect. 4.2.1's systematic data set in the 11 environments of the two sweeps."""
    envs = sorted({(p, "25%") for p in STUDY_PERCENTAGES} | {("25%", p) for p in STUDY_PERCENTAGES})
    args = [(o, a, seed) for o, a in envs]
    processes = processes or default_processes()
    if processes == 1:
        return dict(map(_systematic_task, args))
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
    with ctx.Pool(processes, initializer=_worker_signals, initargs=(os.getpid(),)) as pool:
        return dict(pool.map(_systematic_task, args))


def merge_blocks(parts: dict) -> dict:
    """Join each condition's results computed in blocks of repetitions, in repetition order."""
    out = {}
    for cond, blocks in parts.items():
        blocks.sort(key=lambda r: r.reps.start)
        merged = blocks[0]
        for b in blocks[1:]:
            merged = merged.merge(b)
        out[cond] = merged
    return out
