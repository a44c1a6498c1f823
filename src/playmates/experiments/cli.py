"""``playmates experiment``: the paper's simulation study from the command line.

    playmates experiment fig6 --reps 200 --seed 1 --out results/
    playmates experiment all --out results/          # every figure, table and the claims
    playmates experiment claims --variant both       # verdicts under both readings of Table 6
    playmates experiment switching --out results/    # switching learners vs every fixed strategy
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import tempfile
from pathlib import Path

from playmates.domain import DomainError
from playmates.experiments import suite

log = logging.getLogger("playmates.experiments")

COMMANDS = {
    **{e: suite.DESCRIPTIONS[e] for e in suite.EXPERIMENTS},
    "table5": suite.DESCRIPTIONS["table5"],
    "ttests": suite.DESCRIPTIONS["ttests"],
    "claims": "run what the claims need and print every claim with HOLDS / PARTLY / DOES NOT HOLD",
    "all": "every figure and table, results.json and the claims report, both readings",
}


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {value}")
    return value


def register(subparsers) -> None:
    """Add ``experiment`` and its subcommands to the ``playmates`` parser."""
    parser = subparsers.add_parser(
        "experiment", help="the paper's simulation study: figures, tables, claims",
        description="Reproduce the simulation study of Cakmak et al. (Sects. 3-5, 7): "
                    "figures as PNG, results.json (one record per condition), statistics and "
                    "the claims report. Results depend only on --seed and --reps.")
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    for name, help_text in COMMANDS.items():
        p = sub.add_parser(name, help=help_text.replace("%", "%%"), description=help_text)
        p.add_argument("--reps", type=_positive, default=200,
                       help="repetitions per condition (paper: 200; default %(default)s)")
        p.add_argument("--seed", type=int, default=1, help="base seed (default %(default)s)")
        p.add_argument("--out", type=Path, default=Path("results"),
                       help="output folder for PNGs, results.json, claims.txt "
                            "(default %(default)s)")
        p.add_argument("--processes", type=_positive, default=None,
                       help="worker processes (default: every core this process may use)")
        default_variant = "both" if name in ("all", "claims") else "table6"
        p.add_argument("--variant", choices=suite.VARIANT_CHOICES, default=default_variant,
                       help="reading of Table 6: table6 (literal), text (Sects. 4.1, 5.3.5), "
                            "or both (default %(default)s)")
        p.add_argument("--partner-data", action="store_true",
                       help="also train on the partner's observed interactions (default: the "
                            "learner's own interactions only, as in the paper)")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")
        p.set_defaults(func=run)


def _variants(text: str) -> tuple[str, ...]:
    return ("table6", "text") if text == "both" else (text,)


def _print_tables(study, out) -> None:
    w = out.write
    for a in study.anova:
        if a["experiment"] == "table5":
            w(f"Table 5 [{a['variant']}] {a['sweep']:7s} {a['strategy']:14s} "
              f"F({a['df_between']}, {a['df_within']}) = {a['F']:8.2f}, p = {a['p']:.3g}\n")
    for t in study.ttests:
        w(f"t-test [{t['variant']}] {t['experiment']} {t['sweep']:7s} {t['environment']:5s} "
          f"{t['blind']} {t['blind_mean']:.2f} vs {t['goal']} {t['goal_mean']:.2f}: "
          f"t = {t['t']:.2f}, p = {t['p']:.3g} {t['stars']}\n")


def _check_out(out: Path) -> None:
    """Make ``out`` and prove it writable before hours of computing, not after (DomainError)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DomainError(f"cannot create --out folder {out}: {exc}") from None
    try:
        with tempfile.NamedTemporaryFile(dir=out, prefix=".playmates-write-test-"):
            pass
    except OSError as exc:
        raise DomainError(f"--out folder {out} is not writable ({exc.strerror}); nothing was computed. "
                          "Make it writable or choose another with --out") from None
    ours = {"results.json", "claims.txt", "claims.json"}
    stuck = [p.name for p in out.iterdir()
             if (p.name in ours or p.suffix == ".png") and p.is_file() and not os.access(p, os.W_OK)]
    if stuck:
        raise DomainError(f"--out folder {out} holds read-only file(s) that would be overwritten: "
                          f"{', '.join(sorted(stuck))}; nothing was computed")


def switching_markdown(study, variant: str) -> str:
    """The switching study's table: per cell the best fixed strategy and each switcher's gap to
    it (points of recall, t-test marks), then per learner the count within 5 points and the
    mean recall over the 36 cells."""
    from playmates.experiments.stats import WITHIN, gap_summary
    from playmates.strategies import LABELS, STRATEGIES
    from playmates.switching import LABELS as SWITCH
    from playmates.switching import SWITCHERS

    rows = [r for r in study.switching if r["variant"] == variant]
    head = ("| figure | partner | sweep | level | best fixed strategy | recall | "
            + " | ".join(SWITCH[s] for s in SWITCHERS) + " |")
    lines = [head, "|" + "---|" * (6 + len(SWITCHERS))]
    for cell in study.switching_cells():
        fig, partner, sweep, env = cell
        mine = {r["learner"]: r for r in rows if (r["figure"], r["partner"], r["sweep"],
                                                    r["environment"]) == cell}
        first = next(iter(mine.values()))
        gaps = " | ".join(f"{100 * mine[s]['gap']:+.1f}{mine[s]['stars']}"
                          + ("" if mine[s]["within"] else " x") for s in SWITCHERS)
        lines.append(f"| {fig} | {partner} | {sweep} | {env} | {LABELS[first['best_fixed']]} | "
                     f"{first['best_mean']:.2f} | {gaps} |")
    summary = gap_summary(rows)
    cells = len(study.switching_cells())
    fixed = {s: sum(r["fixed_means"][s] for r in rows if r["learner"] == tuple(SWITCHERS)[0]) / cells
             for s in STRATEGIES}
    single = max(fixed, key=fixed.get)
    lines += ["", f"| learner | within {100 * WITHIN:.0f} pp of the best fixed (of {cells}) | "
                  "mean recall | significantly below / above the best fixed |", "|---|---|---|---|"]
    for name, sm in summary.items():
        lines.append(f"| {SWITCH[name]} | {sm['within']} | {sm['mean']:.3f} | "
                     f"{sm['significantly_below']} / {sm['significantly_above']} |")
    best = next(iter(summary.values()))["best_mean"]
    lines.append(f"| best fixed strategy of each cell | {cells} | {best:.3f} | - |")
    lines.append(f"| best single fixed strategy ({LABELS[single]}) | "
                 f"{sum(r['within'] for r in _as_learner(rows, single))} | {fixed[single]:.3f} | - |")
    return "\n".join(lines) + "\n"


def _as_learner(rows: list[dict], strategy: str) -> list[dict]:
    """The cells as if ``strategy`` were a learner: is it within 5 points of the best?"""
    from playmates.experiments.stats import WITHIN

    seen, out = set(), []
    for r in rows:
        key = (r["figure"], r["partner"], r["sweep"], r["environment"])
        if key not in seen:
            seen.add(key)
            out.append({"within": r["fixed_means"][strategy] >= r["best_mean"] - WITHIN})
    return out


def run(args: argparse.Namespace) -> int:
    """Run one subcommand of ``playmates experiment``."""
    from playmates.experiments import claims, plots
    from playmates.experiments.study import Study

    logging.basicConfig(level=logging.INFO, format="%(message)s")
    name = args.experiment
    experiments = suite.ALIASES.get(name, (name,))
    variants = _variants(args.variant)
    out: Path = args.out
    _check_out(out)
    study = Study(experiments, variants, args.reps, args.seed, args.processes,
                  progress=not args.no_progress, partner_in_training=args.partner_data)
    log.info("%s: %d conditions x %d repetitions, reading(s) %s", name,
             len(study.conditions()), args.reps, "/".join(variants))
    study.run()
    log.info("played in %.1f s", study.seconds)
    for path in plots.draw(study, out):
        log.info("wrote %s", path)
    if name in ("table5", "ttests", "all"):
        _print_tables(study, sys.stdout)
    if name == "table8" or name == "all":
        for r in study.records:
            if r["experiment"] == "table8":
                print(f"Table 8 [{r['variant']}] {r['environment']:12s} {r['strategy']:22s} "
                      f"recall {r['recall_mean']:.2f} (sd {r['recall_sd']:.2f}, {r['reps']} reps)")
    if study.has("switching"):
        for v in variants:
            text = switching_markdown(study, v)
            print(f"Switching learners [{v}] (gap to the best fixed strategy, points of recall; "
                  "x: more than 5 below)\n" + text)
            name_md = "switching.md" if v == "table6" else f"switching-{v}.md"
            (out / name_md).write_text(text)
            log.info("wrote %s", out / name_md)
    path = study.write_json(out / "results.json")
    log.info("wrote %s (%d records)", path, len(study.records))
    if name in ("claims", "all"):
        verdicts = [c for v in variants for c in claims.evaluate(study, v)]
        text = claims.report(verdicts)
        print(text)
        (out / "claims.txt").write_text(text.lstrip() + "\n")
        (out / "claims.json").write_text(json.dumps(verdicts, indent=1))
        log.info("wrote %s", out / "claims.txt")
    return 0
