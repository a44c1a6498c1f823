"""A study run: the experiments asked for, played, with records and statistics, as JSON.

:class:`Study` is what the CLI, the claims and the benchmark use: it plans the conditions of
the requested experiments (both readings of Table 6 if asked), plays them with
playmates.experiments.runner, and derives records (one per condition, interaction count and
classifier), the systematic set's cross-validation, the ANOVA tables and the t-tests.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np

from playmates.domain import STUDY_PERCENTAGES, DomainError
from playmates.experiments import runner, suite
from playmates.experiments.core import Condition, ConditionResult
from playmates.experiments.stats import anova_table, gap_table, ttest_table
from playmates.strategies import NON_SOCIAL, SOCIAL, STRATEGIES
from playmates.switching import SWITCHERS

__all__ = ["Study"]

log = logging.getLogger(__name__)


class Study:
    """Experiments x readings of Table 6, played with ``reps`` repetitions from ``seed``."""

    def __init__(self, experiments: tuple[str, ...], variants: tuple[str, ...] = ("table6",),
                 reps: int = 200, seed: int = 1, processes: int | None = None,
                 progress: bool = True, partner_in_training: bool = False) -> None:
        for e in experiments:
            if e not in suite.EXPERIMENTS:
                raise DomainError(
                    f"unknown experiment {e!r}; choose one of {', '.join(suite.EXPERIMENTS)}")
        if reps < 2:
            raise DomainError(f"--reps must be at least 2 (statistics need a spread), not {reps}")
        if "switching" in experiments:  # compared with every fixed strategy of Figs. 3, 6-8
            experiments = tuple(dict.fromkeys(("fig3", "fig6", "fig7", "fig8", *experiments)))
        self.experiments = tuple(experiments)
        self.variants = tuple(variants)
        self.reps, self.seed = int(reps), int(seed)
        self.processes, self.progress = processes, progress
        extra = {"partner_in_training": True} if partner_in_training else {}
        self.partner_in_training = partner_in_training
        self.items: list[suite.Item] = []
        for e in self.experiments:
            self.items += suite.items(e, self.variants, **extra)
        self.results: dict[Condition, ConditionResult] = {}
        self.systematic: dict[tuple[str, str], dict] = {}
        self.records: list[dict] = []
        self.anova: list[dict] = []
        self.ttests: list[dict] = []
        self.switching: list[dict] = []
        self.seconds = 0.0

    # -- running ---------------------------------------------------------------------------
    def conditions(self) -> list[Condition]:
        return suite.plan(self.items)

    def run(self) -> Study:
        t0 = time.perf_counter()
        played = runner.run(self.conditions(), self.seed, self.reps, self.processes,
                            self.progress)
        self.results = suite.lookup(list(played.values()))
        if "fig3" in self.experiments:
            self.systematic = runner.run_systematic(self.seed, self.processes)
        self.seconds = time.perf_counter() - t0
        self.derive()
        return self

    def derive(self) -> None:
        self.records = suite.records(self.items, self.results, self.seed)
        for (objs, acts), m in sorted(self.systematic.items()):
            for sweep in ("objects", "actions"):
                if (sweep == "objects" and acts != "25%") or (sweep == "actions" and objs != "25%"):
                    continue
                for variant in self.variants:
                    self.records.append({
                        "experiment": "fig3", "sweep": sweep,
                        "environment": objs if sweep == "objects" else acts,
                        "objects_percent": objs, "actions_percent": acts, "domain": "study",
                        "strategy": "systematic", "partner": None, "variant": variant,
                        "played_variant": "table6", "classifier": "svm", "noise": 0.0,
                        "partner_in_training": False, "interactions": 576, "reps": 1,
                        "folds": 20, "seed": self.seed, "recall_mean": m["recall"],
                        "recall_sd": 0.0, "accuracy_mean": m["accuracy"], "accuracy_sd": 0.0,
                        "precision_mean": m["precision"],
                        "correct_decision_mean": m["correct_decision"],
                        "positives_mean": float("nan")})
        self.anova, self.ttests, self.switching = [], [], []
        for v in self.variants:
            if self.has("switching"):
                self.switching += gap_table(lambda cell, s, v=v: self.cell_values(cell, s, v),
                                            self.switching_cells(), STRATEGIES,
                                            tuple(SWITCHERS), v)
            if self.has("fig3"):
                self.anova += anova_table(
                    lambda sw, p, s, v=v: self.values("fig3", sw, p, s, v), "table5",
                    ("objects", "actions"), NON_SOCIAL, lambda sw, s: None, v)
            for fig, name in suite.FIGURE_PARTNERS.items():
                if not self.has(fig):
                    continue
                def partner_of(sw, s, n=name):
                    return f"focused-{sw}" if n == "focused" else n

                self.anova += anova_table(
                    lambda sw, p, s, f=fig, v=v: self.values(f, sw, p, s, v), fig,
                    ("objects", "actions"), SOCIAL, partner_of, v)
                self.ttests += ttest_table(
                    lambda sw, p, s, f=fig, v=v: self.values(f, sw, p, s, v), fig,
                    ("objects", "actions"), partner_of, v)

    def has(self, experiment: str) -> bool:
        return any(i.experiment == experiment for i in self.items)

    # -- reading ---------------------------------------------------------------------------
    def item(self, experiment: str, sweep: str | None, environment: str, strategy: str,
             variant: str, noise: float = 0.0, partner: str | None = None) -> suite.Item:
        """The item of a cell; ``partner`` is needed where one experiment has several (the
        switching study)."""
        if getattr(self, "_index", None) is None:
            self._index, self._by_partner = {}, {}
            for i in self.items:
                key = (i.experiment, i.sweep, i.environment, i.condition.strategy, i.variant,
                       i.condition.noise)
                self._index[key] = None if key in self._index else i  # None: ambiguous
                self._by_partner[key + (i.condition.partner,)] = i
        key = (experiment, sweep, environment, strategy, variant, noise)
        found = self._by_partner.get(key + (partner,)) if partner else self._index.get(key)
        if found is not None:
            return found
        if partner is None and key in self._index:
            raise DomainError(f"{experiment} {sweep} {environment} {strategy} has several "
                              "partners; name one (partner=...)")
        raise DomainError(f"this study has no {experiment} {sweep} {environment} {strategy} "
                          f"{variant} noise={noise}{f' partner={partner}' if partner else ''}; "
                          "run the experiment first")

    def values(self, experiment: str, sweep: str | None, environment: str, strategy: str,
               variant: str = "table6", metric: str = "recall", interactions: int = 28,
               classifier: str = "svm", noise: float = 0.0, partner: str | None = None
               ) -> np.ndarray:
        """Per-repetition ``metric`` of one cell."""
        it = self.item(experiment, sweep, environment, strategy, variant, noise, partner)
        return suite.per_rep(self.items, self.results, metric, it, interactions, classifier)

    def switching_cells(self) -> list[tuple[str, str, str, str]]:
        """(figure, partner, sweep, environment) of the 36 cells of Figs. 6-8."""
        out = []
        for fig, name in suite.FIGURE_PARTNERS.items():
            for sweep in ("objects", "actions"):
                partner = f"focused-{sweep}" if name == "focused" else name
                out += [(fig, partner, sweep, p) for p in STUDY_PERCENTAGES]
        return out

    def cell_values(self, cell: tuple[str, str, str, str], strategy: str,
                    variant: str = "table6", metric: str = "recall") -> np.ndarray:
        """Per-repetition ``metric`` of a fixed strategy or a switcher in a cell of Figs. 6-8
        (non-social strategies from Fig. 3: they never look at the partner)."""
        fig, partner, sweep, env = cell
        if strategy in SWITCHERS:
            return self.values("switching", sweep, env, strategy, variant, metric,
                               partner=partner)
        return self.values("fig3" if strategy in NON_SOCIAL else fig, sweep, env, strategy,
                           variant, metric)

    def choices(self, cell: tuple[str, str, str, str], switcher: str,
                variant: str = "table6") -> np.ndarray:
        """(interactions, len(STRATEGIES)): how many repetitions had each strategy choose each
        interaction of a switcher in a cell."""
        fig, partner, sweep, env = cell
        it = self.item("switching", sweep, env, switcher, variant, partner=partner)
        return self.results[suite._base(it.condition)].extra["choices"]

    def mean(self, *args, **kw) -> float:
        return float(np.mean(self.values(*args, **kw)))

    def sweep_means(self, experiment: str, sweep: str, strategy: str, variant: str = "table6",
                    metric: str = "recall", **kw) -> np.ndarray:
        """Means over the six environments of a sweep, frequent to rare."""
        return np.array([self.mean(experiment, sweep, p, strategy, variant, metric, **kw)
                         for p in STUDY_PERCENTAGES])

    def curve(self, experiment: str, environment: str, strategy: str, variant: str = "table6",
              noise: float = 0.0, metric: str = "recall") -> tuple[tuple[int, ...], np.ndarray]:
        it = self.item(experiment, None, environment, strategy, variant, noise)
        return it.report, np.array([self.mean(experiment, None, environment, strategy, variant,
                                              metric, n, noise=noise) for n in it.report])

    # -- output ----------------------------------------------------------------------------
    def to_json(self) -> dict:
        return {
            "meta": {"seed": self.seed, "reps": self.reps, "variants": list(self.variants),
                     "experiments": list(self.experiments), "seconds": round(self.seconds, 2),
                     "partner_in_training": self.partner_in_training,
                     "paper": "Cakmak, DePalma, Arriaga, Thomaz: Exploiting social partners "
                              "in robot learning (Autonomous Robots 2010)"},
            "records": self.records, "anova": self.anova, "ttests": self.ttests,
            "switching": self.switching,
        }

    def write_json(self, path: Path) -> Path:
        """Write results.json, keeping records of other experiments already in the file."""
        path = Path(path)
        data = self.to_json()
        if path.exists():
            try:
                old = json.loads(path.read_text())
            except (OSError, ValueError) as exc:
                raise DomainError(f"{path} exists but is not readable JSON ({exc}); move it away "
                                  "or choose another --out") from None
            mine = set(self.experiments) | {"table5"}
            keep = [r for r in old.get("records", []) if r.get("experiment") not in mine]
            data["records"] = keep + data["records"]
            for key in ("anova", "ttests", "switching"):
                names = {r["experiment"] for r in data[key]}
                data[key] = [r for r in old.get(key, []) if r.get("experiment") not in names] + data[key]
            data["meta"]["experiments"] = sorted(set(old.get("meta", {}).get("experiments", []))
                                                 | set(self.experiments))
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(data, indent=1))
        tmp.replace(path)
        return path
