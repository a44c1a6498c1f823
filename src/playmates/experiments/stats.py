"""The statistics of the paper: one-way ANOVA over the six environments of a sweep (Table 5,
the F values on each graph of Figs. 6-8) and t-tests of blind against goal-based strategies
(the * / ** marks of Figs. 6-8, Sect. 5.3), both from scipy.stats.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import stats

from playmates.domain import STUDY_PERCENTAGES

__all__ = ["anova", "ttest", "stars", "PAIRS", "anova_table", "ttest_table", "gap_table",
           "gap_summary", "WITHIN"]

#: the switching study's "close to the best fixed strategy": within 5 percentage points
WITHIN = 0.05

#: the blind / goal-based pairs compared in each graph of Figs. 6-8
PAIRS: tuple[tuple[str, str], ...] = (
    ("stimulus-enhancement", "emulation"),
    ("blind-mimicking", "goal-mimicking"),
    ("blind-imitation", "goal-imitation"),
)


def anova(groups: list[np.ndarray]) -> dict[str, float]:
    """One-way ANOVA: F, its degrees of freedom and p (p = 1 when every value is equal)."""
    groups = [np.asarray(g, float) for g in groups]
    n, k = sum(len(g) for g in groups), len(groups)
    allv = np.concatenate(groups)
    if np.ptp(allv) == 0:
        return {"F": 0.0, "df_between": k - 1, "df_within": n - k, "p": 1.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        f, p = stats.f_oneway(*groups)
    return {"F": float(f), "df_between": k - 1, "df_within": n - k, "p": float(p)}


def ttest(a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    """Two-sample t-test (equal variances); t = 0, p = 1 when both samples are one constant."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if np.ptp(np.concatenate([a, b])) == 0:
        return {"t": 0.0, "p": 1.0}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t, p = stats.ttest_ind(a, b)
    if np.isnan(p):  # both constant but different: the difference is certain
        return {"t": float(np.sign(a.mean() - b.mean()) * np.inf), "p": 0.0}
    return {"t": float(t), "p": float(p)}


def stars(p: float) -> str:
    """The paper's marks: ** for p < 0.005, * for p < 0.05."""
    return "**" if p < 0.005 else "*" if p < 0.05 else ""


def anova_table(values, experiment: str, sweeps, strategies, partner_of, variant: str,
                metric: str = "recall") -> list[dict]:
    """ANOVA of each strategy over the six environments of each sweep.

    ``values(sweep, percent, strategy)`` returns the per-repetition metric.
    """
    out = []
    for sweep in sweeps:
        for s in strategies:
            groups = [values(sweep, p, s) for p in STUDY_PERCENTAGES]
            out.append({"experiment": experiment, "sweep": sweep, "strategy": s,
                        "partner": partner_of(sweep, s), "variant": variant, "metric": metric,
                        **anova(groups)})
    return out


def ttest_table(values, experiment: str, sweeps, partner_of, variant: str,
                metric: str = "recall") -> list[dict]:
    """Blind against goal-based t-tests in every environment of each sweep."""
    out = []
    for sweep in sweeps:
        for blind, goal in PAIRS:
            for p in STUDY_PERCENTAGES:
                a, b = values(sweep, p, blind), values(sweep, p, goal)
                res = ttest(a, b)
                out.append({"experiment": experiment, "sweep": sweep, "environment": p,
                            "blind": blind, "goal": goal, "partner": partner_of(sweep, blind),
                            "variant": variant, "metric": metric,
                            "blind_mean": float(np.mean(a)), "goal_mean": float(np.mean(b)),
                            **res, "stars": stars(res["p"])})
    return out


def gap_table(values, cells, fixed, learners, variant: str, metric: str = "recall") -> list[dict]:
    """Every learner against the best fixed strategy of each cell (the switching study).

    ``values(cell, strategy)`` returns the per-repetition metric; ``cells`` are (figure,
    partner, sweep, environment). The best fixed strategy is the one of ``fixed`` with the
    highest mean in that cell; the t-test (two samples: the learners play their own random
    streams) gives the marks.
    """
    out = []
    for fig, partner, sweep, env in cells:
        cell = (fig, partner, sweep, env)
        means = {s: float(np.mean(values(cell, s))) for s in fixed}
        best = max(means, key=means.get)
        ref = values(cell, best)
        for name in learners:
            mine = values(cell, name)
            res = ttest(mine, ref)
            gap = float(np.mean(mine)) - means[best]
            out.append({"experiment": "switching", "figure": fig, "partner": partner,
                        "sweep": sweep, "environment": env, "variant": variant, "metric": metric,
                        "learner": name, "mean": float(np.mean(mine)), "best_fixed": best,
                        "best_mean": means[best], "gap": gap, "within": gap >= -WITHIN,
                        **res, "stars": stars(res["p"]), "fixed_means": means})
    return out


def gap_summary(rows: list[dict]) -> dict[str, dict[str, float]]:
    """Per learner: cells within WITHIN of the best fixed strategy, cells, mean, best's mean."""
    out: dict[str, dict[str, float]] = {}
    for name in dict.fromkeys(r["learner"] for r in rows):
        mine = [r for r in rows if r["learner"] == name]
        out[name] = {"within": sum(r["within"] for r in mine), "cells": len(mine),
                     "mean": float(np.mean([r["mean"] for r in mine])),
                     "best_mean": float(np.mean([r["best_mean"] for r in mine])),
                     "significantly_below": sum(r["gap"] < 0 and r["p"] < 0.05 for r in mine),
                     "significantly_above": sum(r["gap"] > 0 and r["p"] < 0.05 for r in mine)}
    return out
