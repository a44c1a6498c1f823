"""The whole simulation study: the fast path against a per-episode reference loop.

Fast path: playmates.experiments (every figure and table, both readings of Table 6; all
repetitions of a condition moved at once as arrays, SVMs fitted through LibSVM's entry point,
naive Bayes in closed form), over ``--processes`` workers.

Reference: the straightforward loop a robot would run, one episode at a time through the
per-interaction API (Saliencies.select, Environment.outcome, PartnerBehaviour.demonstrate,
Strategy.update, Learner.add / fit / confidences with scikit-learn's SVC, BernoulliNB and
DecisionTreeClassifier), on the same seeds, over the same number of workers.

Both runs happen in this process; the script checks that every repetition's recall, accuracy,
precision, correct decision and training-set positives are identical (the switching learners
included: their reference is playmates.switching.SwitchingStrategy, one interaction at a time),
prints both times and the ratio, where the fast path's time goes (one worker, a sample of
conditions) and what the switching learners cost against the fixed strategies.

    python benchmarks/experiments.py [--reps 200] [--reference-reps 200] [--processes 2]

With ``--reference-reps`` below ``--reps`` the reference plays the first repetitions only
and its time is scaled to ``--reps`` (marked "extrapolated").
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import time

import numpy as np
from tqdm import tqdm

from playmates.experiments import core, suite
from playmates.experiments.reference import run_condition_reference
from playmates.experiments.runner import merge_blocks
from playmates.experiments.study import Study


def _reference_task(args):
    cond, seed, start, stop = args
    return cond, run_condition_reference(cond, seed, range(start, stop), engine="sklearn")


def reference(conditions, seed, reps, processes, block=10):
    tasks = [(c, seed, s, min(s + block, reps)) for c in conditions for s in range(0, reps, block)]
    tasks.sort(key=lambda t: -len(t[0].checkpoints) * max(t[0].checkpoints))
    parts = {}
    ctx = mp.get_context("fork")
    with ctx.Pool(processes) as pool, tqdm(total=len(tasks), desc="reference", leave=False, disable=None) as bar:
        for cond, res in pool.imap_unordered(_reference_task, tasks):
            parts.setdefault(cond, []).append(res)
            bar.update()
    out = merge_blocks(parts)
    systematic = {}
    for objs, acts in sorted({(p, "25%") for p in suite.STUDY_PERCENTAGES}
                             | {("25%", p) for p in suite.STUDY_PERCENTAGES}):
        systematic[(objs, acts)] = core.systematic(objs, acts, seed, engine="sklearn")
    return out, systematic


def compare(fast: Study, ref: dict, ref_sys: dict, n: int) -> list[str]:
    problems = []
    for cond, r in ref.items():
        f = fast.results[suite._base(cond)]
        for clf in r.metrics:
            for m in r.metrics[clf]:
                if not np.array_equal(f.metrics[clf][m][:, :n], r.metrics[clf][m]):
                    problems.append(f"{cond} {clf} {m}")
        if not np.array_equal(f.positives[:, :n], r.positives):
            problems.append(f"{cond} positives")
    for key, m in ref_sys.items():
        if m != fast.systematic[key]:
            problems.append(f"systematic {key}")
    return problems


def where_time_goes(conditions, seed, reps):
    """Time fits against everything else, one worker, every 8th condition."""
    import playmates.experiments.core as c

    sample = conditions[::8]
    spent = {"fit": 0.0, "n": 0, "constant": 0}
    real_fit = c.fit_model

    def timed(*args, **kw):
        t = time.perf_counter()
        model = real_fit(*args, **kw)
        spent["fit"] += time.perf_counter() - t
        spent["n"] += 1
        spent["constant"] += model.kind == "constant"
        return model

    c.fit_model = timed
    t0 = time.perf_counter()
    try:
        for cond in sample:
            c.run_condition(cond, seed, range(reps))
    finally:
        c.fit_model = real_fit
    total = time.perf_counter() - t0
    return total, spent, len(sample)


def switcher_share(conditions, seed, reps):
    """CPU per condition, 1 worker, of the switching learners against the fixed strategies
    (every 6th condition of each kind), and the switchers' share of the suite's CPU."""
    import playmates.experiments.core as c

    kinds = {"switchers": [x for x in conditions if x.switching],
             "fixed": [x for x in conditions if not x.switching]}
    per = {}
    for name, conds in kinds.items():
        sample = conds[::6]
        t = time.process_time()
        for cond in sample:
            c.run_condition(cond, seed, range(reps))
        per[name] = (time.process_time() - t) / max(1, len(sample))
    total = {k: per[k] * len(v) for k, v in kinds.items()}
    return per, {k: len(v) for k, v in kinds.items()}, total["switchers"] / sum(total.values())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reps", type=int, default=200)
    ap.add_argument("--reference-reps", type=int, default=None,
                    help="repetitions the reference plays (default: --reps; 0: fast path only)")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    ref_reps = args.reps if args.reference_reps is None else args.reference_reps

    study = Study(suite.EXPERIMENTS, ("table6", "text"), args.reps, args.seed, args.processes,
                  progress=True)
    conditions = study.conditions()
    n_fits = sum(args.reps * len(c.checkpoints) * len(c.classifiers) for c in conditions)
    print(f"suite: {len(conditions)} conditions x {args.reps} repetitions, {n_fits} fits "
          f"(+ 12 x 20-fold systematic), {args.processes} processes")
    def cpu():  # this process and its finished workers: a load-independent measure
        t = os.times()
        return t.user + t.system + t.children_user + t.children_system

    t, c = time.perf_counter(), cpu()
    study.run()
    fast_s, fast_cpu = time.perf_counter() - t, cpu() - c
    print(f"fast path:      {fast_s:7.1f} s wall, {fast_cpu:7.1f} s CPU")

    if ref_reps == 0:
        print("reference loop: skipped (--reference-reps 0)")
        return 0
    t, c = time.perf_counter(), cpu()
    ref, ref_sys = reference(conditions, args.seed, ref_reps, args.processes)
    ref_s, ref_cpu = time.perf_counter() - t, cpu() - c
    scale = args.reps / ref_reps
    note = f" (extrapolated from {ref_reps} repetitions)" if scale != 1 else ""
    print(f"reference loop: {ref_s * scale:7.1f} s wall, {ref_cpu * scale:7.1f} s CPU{note}")
    print(f"ratio:          {ref_s * scale / fast_s:7.1f} x wall, {ref_cpu / fast_cpu * scale:5.1f} x CPU"
          f"  (load average now {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")

    problems = compare(study, ref, ref_sys, ref_reps)
    if problems:
        print(f"MISMATCH in {len(problems)} places, e.g. {problems[:3]}")
    else:
        print(f"identical: every repetition of all {len(ref)} conditions (first {ref_reps} "
              "repetitions) and the systematic cross-validations")

    total, spent, n_cond = where_time_goes(conditions, args.seed, min(args.reps, 50))
    print(f"where the fast path's time goes (1 worker, {n_cond} conditions x "
          f"{min(args.reps, 50)} repetitions): {total:.2f} s, of which fitting "
          f"{spent['fit']:.2f} s ({100 * spent['fit'] / total:.0f}%) in {spent['n']} fits "
          f"({spent['constant']} single-class, no solver), "
          f"{1e6 * spent['fit'] / max(1, spent['n'] - spent['constant']):.0f} us per solver fit")
    per, counts, share = switcher_share(conditions, args.seed, args.reps)
    print(f"switching learners: {counts['switchers']} conditions at {per['switchers']:.2f} s CPU each "
          f"(1 worker, {args.reps} repetitions), fixed strategies: {counts['fixed']} at "
          f"{per['fixed']:.2f} s; the switchers take {100 * share:.0f}% of the suite's CPU")
    print("floor: fast path < 60 s:", "yes" if fast_s < 60 else "NO",
          "| ratio >= 4:", "yes" if ref_s * scale / fast_s >= 4 else "NO")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
