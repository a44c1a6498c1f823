"""The statistics of the paper: one-way ANOVA over the six environments of a sweep (Table 5,
the F values on each graph of Figs. 6-8) and t-tests of blind against goal-based strategies
(the * / ** marks of Figs. 6-8, Sect. 5.3), both from scipy.stats.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import stats

from playmates.domain import STUDY_PERCENTAGES

__all__ = ["anova", "ttest", "stars", "PAIRS", "anova_table", "ttest_table"]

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
