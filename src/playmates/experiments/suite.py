"""The study's experiments: which conditions each figure and table needs, and its records.

Every experiment lists :class:`Item` s: a condition plus the tags of its records (experiment,
sweep, environment) and the interaction counts and classifiers it reports. :func:`plan` joins
the items of several experiments so that a condition needed by several figures (Fig. 3 and
Fig. 9 share their runs, Fig. 4's curves pass through Fig. 3's 28 interactions) is played once.
Strategies for which Table 6's two readings agree are played once and reported under both.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from playmates.domain import PHYSICAL_SETTINGS, STUDY_PERCENTAGES
from playmates.experiments.core import (
    METRICS,
    Condition,
    ConditionResult,
    get_environment,
    variant_matters,
)
from playmates.strategies import NON_SOCIAL, SOCIAL, STRATEGIES, VARIANTS
from playmates.switching import SWITCHERS

__all__ = ["EXPERIMENTS", "Item", "items", "plan", "records", "CURVE", "NOISE_CURVE",
           "FIG4_ENVIRONMENTS", "NOISES", "sweep_environment"]

#: Fig. 4: interaction counts of the learning curves (to 116, Sect. 4.2.3)
CURVE: tuple[int, ...] = (4, 8, 12, 16, 20, 24, 28, 36, 44, 56, 68, 84, 100, 116)
#: Fig. 12: interaction counts of the noisy learning curves
NOISE_CURVE: tuple[int, ...] = (4, 8, 12, 16, 20, 24, 28, 36, 44, 56)
#: Fig. 4's "three sample environments with different action and object space rareness"
#: (the paper does not say which; frequent objects, rare actions, very rare objects)
FIG4_ENVIRONMENTS: tuple[tuple[str, str], ...] = (("75%", "25%"), ("25%", "~8%"), ("~4%", "25%"))
#: Fig. 12's noise levels, 0 included as the baseline
NOISES: tuple[float, ...] = (0.0, 0.05, 0.10, 0.20)
#: Fig. 12's environment (Sect. 7.3: sound-makers 17%, sound-producing actions 17%)
FIG12_ENVIRONMENT = ("~17%", "~17%")
#: Sect. 5.3.1: "doubling the number of training interactions"
DOUBLED = 56
#: the partner behaviour of each social figure; focused demonstration depends on the sweep
FIGURE_PARTNERS = {"fig6": "same-goal", "fig7": "different-goal", "fig8": "focused"}

EXPERIMENTS: tuple[str, ...] = ("fig3", "fig4", "fig6", "fig7", "fig8", "fig9", "fig10",
                                "fig11", "fig12", "table8", "switching")
#: commands that are views of experiments: Table 5 is Fig. 3's ANOVA, the t-tests Figs. 6-8's;
#: the switching learners are compared with every fixed strategy of Figs. 3 and 6-8
ALIASES: dict[str, tuple[str, ...]] = {"table5": ("fig3",), "ttests": ("fig6", "fig7", "fig8"),
                                       "switching": ("fig3", "fig6", "fig7", "fig8", "switching"),
                                       "all": EXPERIMENTS, "claims": EXPERIMENTS}
DESCRIPTIONS = {
    "fig3": "recall of the non-social strategies and the systematic set after 28 interactions",
    "fig4": "learning curves of the non-social strategies to 116 interactions",
    "fig6": "social strategies with a same-goal partner",
    "fig7": "social strategies with a different-goal partner",
    "fig8": "social strategies with a focused-demonstration partner",
    "fig9": "accuracy of the non-social strategies, object sweep",
    "fig10": "recall, accuracy and correct decisions, same-goal partner, object sweep",
    "fig11": "Naive Bayes and decision tree against the SVM, same-goal partner, object sweep",
    "fig12": "noisy outcomes (5, 10, 20%) and learning curves, same-goal partner",
    "table5": "one-way ANOVA of sound-maker / action rareness on the non-social strategies",
    "ttests": "t-tests of blind against goal-based strategies in Figs. 6-8",
    "table8": "the physical experiment (Sect. 6) in simulation: 4 settings, 8 interactions",
    "switching": "learners that switch strategies (Sect. 8) against every fixed strategy, in "
                 "the environments and with the partners of Figs. 6-8",
}


def sweep_environment(sweep: str, percent: str) -> tuple[str, str]:
    """(objects %, actions %) of a sweep point: the other space is held at 25%."""
    return (percent, "25%") if sweep == "objects" else ("25%", percent)


@dataclass(frozen=True)
class Item:
    """A condition and how its results are reported."""

    condition: Condition
    experiment: str
    sweep: str | None
    environment: str
    report: tuple[int, ...]
    classifiers: tuple[str, ...] = ("svm",)
    variant: str = "table6"  # the reading reported (the condition may be the shared table6 one)


def _cond(strategy: str, variant: str, **kw) -> tuple[Condition, str]:
    """The condition to play for ``strategy`` under ``variant`` (shared when they agree)."""
    played = variant if variant_matters(strategy) else "table6"
    return Condition(strategy, variant=played, **kw), variant


def _sweeps(experiment: str, strategies, partner_of, variants, classifiers=("svm",),
            report=(28,), sweeps=("objects", "actions"), extra: dict | None = None) -> list[Item]:
    out = []
    for variant in variants:
        for sweep in sweeps:
            for pct in STUDY_PERCENTAGES:
                objs, acts = sweep_environment(sweep, pct)
                for s in strategies:
                    partner = partner_of(sweep) if s in SOCIAL or s in SWITCHERS else None
                    cond, rep_variant = _cond(s, variant, objects=objs, actions=acts,
                                              partner=partner, checkpoints=tuple(report),
                                              classifiers=tuple(classifiers), **(extra or {}))
                    out.append(Item(cond, experiment, sweep, pct, tuple(report),
                                    tuple(classifiers), rep_variant))
    return out


def items(experiment: str, variants: tuple[str, ...] = ("table6",), **extra) -> list[Item]:
    """The items of ``experiment`` for each reading in ``variants``."""
    if experiment in ("fig3", "fig9"):
        sweeps = ("objects",) if experiment == "fig9" else ("objects", "actions")
        report = (28,) if experiment != "fig3" else (28, DOUBLED)
        return _sweeps(experiment, NON_SOCIAL, None, variants, report=report, sweeps=sweeps,
                       extra=extra)
    if experiment == "fig4":
        out = []
        for variant in variants:
            for objs, acts in FIG4_ENVIRONMENTS:
                for s in NON_SOCIAL:
                    cond, rv = _cond(s, variant, objects=objs, actions=acts, checkpoints=CURVE,
                                     **extra)
                    out.append(Item(cond, "fig4", None, f"objects {objs}, actions {acts}",
                                    CURVE, ("svm",), rv))
        return out
    if experiment in FIGURE_PARTNERS:
        name = FIGURE_PARTNERS[experiment]
        partner_of = (lambda sw: f"focused-{sw}") if name == "focused" else (lambda sw: name)
        return _sweeps(experiment, SOCIAL, partner_of, variants, extra=extra)
    if experiment == "fig10":
        return _sweeps("fig10", SOCIAL, lambda sw: "same-goal", variants, sweeps=("objects",),
                       extra=extra)
    if experiment == "fig11":
        return _sweeps("fig11", SOCIAL, lambda sw: "same-goal", variants, sweeps=("objects",),
                       classifiers=("svm", "naive-bayes", "tree"), extra=extra)
    if experiment == "fig12":
        out = []
        objs, acts = FIG12_ENVIRONMENT
        for variant in variants:
            for noise in NOISES:
                for s in SOCIAL:
                    cond, rv = _cond(s, variant, objects=objs, actions=acts, partner="same-goal",
                                     noise=noise, checkpoints=NOISE_CURVE, **extra)
                    out.append(Item(cond, "fig12", None, f"objects {objs}, actions {acts}",
                                    NOISE_CURVE, ("svm",), rv))
        return out
    if experiment == "switching":
        out = []
        for _fig, name in FIGURE_PARTNERS.items():
            partner_of = (lambda sw: f"focused-{sw}") if name == "focused" else (lambda sw, n=name: n)
            for it in _sweeps("switching", tuple(SWITCHERS), partner_of, variants, extra=extra):
                out.append(it)
        return out
    if experiment == "table8":
        out = []
        for variant in variants:
            for setting in PHYSICAL_SETTINGS:
                for s in ("stimulus-enhancement", "blind-mimicking"):
                    cond, rv = _cond(s, variant, domain="physical", setting=setting,
                                     partner="goal-only", checkpoints=(8,), **extra)
                    out.append(Item(cond, "table8", None, setting, (8,), ("svm",), rv))
        return out
    from playmates.domain import DomainError

    raise DomainError(f"unknown experiment {experiment!r}; choose one of {', '.join(EXPERIMENTS)}")


def _base(cond: Condition) -> Condition:
    return replace(cond, checkpoints=(1,), classifiers=("svm",))


def plan(all_items: list[Item]) -> list[Condition]:
    """The conditions to play: one per distinct base, with the union of checkpoints and classifiers."""
    merged: dict[Condition, tuple[set, set]] = {}
    for it in all_items:
        cps, clfs = merged.setdefault(_base(it.condition), (set(), set()))
        cps.update(it.condition.checkpoints)
        clfs.update(it.condition.classifiers)
    order = ("svm", "naive-bayes", "tree")
    return [replace(b, checkpoints=tuple(sorted(c)), classifiers=tuple(x for x in order if x in k))
            for b, (c, k) in merged.items()]


def lookup(results: list[ConditionResult]) -> dict[Condition, ConditionResult]:
    return {_base(r.condition): r for r in results}


def _sd(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1)) if len(x) > 1 else 0.0


def records(all_items: list[Item], results: dict[Condition, ConditionResult], seed: int
            ) -> list[dict]:
    """One record per (item, interaction count, classifier), as written to results.json."""
    out = []
    for it in all_items:
        res = results[_base(it.condition)]
        c = it.condition
        env = get_environment(c)
        for n in it.report:
            ci = res.condition.checkpoints.index(n)
            for clf in it.classifiers:
                m = {k: res.metrics[clf][k][ci] for k in METRICS}
                out.append({
                    "experiment": it.experiment, "sweep": it.sweep, "environment": it.environment,
                    "objects_percent": env.objects_percent, "actions_percent": env.actions_percent,
                    "domain": c.domain, "strategy": c.strategy,
                    "partner": c.partner if c.social else None, "variant": it.variant,
                    "played_variant": c.variant, "classifier": clf, "noise": c.noise,
                    "partner_in_training": c.partner_in_training, "interactions": n,
                    "reps": len(res.reps), "seed": seed,
                    "recall_mean": float(m["recall"].mean()), "recall_sd": _sd(m["recall"]),
                    "accuracy_mean": float(m["accuracy"].mean()),
                    "accuracy_sd": _sd(m["accuracy"]),
                    "precision_mean": float(m["precision"].mean()),
                    "correct_decision_mean": float(m["correct_decision"].mean()),
                    "positives_mean": float(res.positives[ci].mean()),
                })
                if "choices" in res.extra:  # a switcher: which strategies chose the interactions
                    counts = res.extra["choices"][:n].sum(axis=0)
                    out[-1]["chosen"] = {STRATEGIES[k]: float(c / counts.sum())
                                         for k, c in enumerate(counts) if c}
    return out


def per_rep(all_items: list[Item], results: dict[Condition, ConditionResult], metric: str,
            item: Item, interactions: int = 28, classifier: str = "svm") -> np.ndarray:
    """The per-repetition values of ``metric`` behind one item (for the statistics)."""
    res = results[_base(item.condition)]
    return res.metrics[classifier][metric][res.condition.checkpoints.index(interactions)]


VARIANT_CHOICES = VARIANTS + ("both",)
