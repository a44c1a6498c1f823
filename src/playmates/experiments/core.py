"""Conditions, seeds and the fast, vectorised simulation of a condition's repetitions.

A :class:`Condition` is one cell of the study: an environment, a strategy, a partner, a variant
of Table 6, outcome noise, the numbers of interactions after which the learner is trained and
evaluated, and the classifiers. :func:`run_condition` plays all repetitions of a condition at
once: the saliencies of the R repetitions are one (R, n_values) array moved by the same
functions the per-interaction API uses (playmates.attention, playmates.strategies,
playmates.partner), then every repetition's training set is fitted with
:func:`playmates.learner.fit_model` and scored by playmates.metrics.

Randomness: each repetition has one generator seeded from
``SeedSequence(seed, spawn_key=(condition key, repetition))``, shared by the learner's
selection and updates, the world's outcome noise and the partner, in a fixed order per step. The condition key leaves out the
variant, the noise level, the classifier and whether partner data is trained, so those
comparisons are paired (common random numbers), and a result never depends on how the
repetitions were split over processes. Every step consumes a fixed count of numbers from each
kind (see :func:`step_draws`: playmates.attention.selection_draws, one per outcome,
playmates.partner.PARTNER_DRAWS, playmates.strategies.update_draws), which is why the
reference loop in
playmates.experiments.reference reproduces this module's results exactly.
"""

from __future__ import annotations

import zlib
from dataclasses import asdict, dataclass, field
from functools import cache

import numpy as np

from playmates.attention import select_actions, select_objects, selection_draws
from playmates.domain import (
    Domain,
    DomainError,
    Environment,
    physical_domain,
    physical_environment,
    study_domain,
    study_environment,
)
from playmates.learner import fit_model
from playmates.metrics import evaluate
from playmates.partner import PARTNER_DRAWS, PartnerBehaviour, choose_batch
from playmates.strategies import SOCIAL, STRATEGIES, TABLE6, VARIANTS, update_batch, update_draws
from playmates.switching import (
    SWITCHER_CHOICES,
    SWITCHERS,
    UNINFORMED,
    make_switcher,
    update_rows,
)

__all__ = ["Condition", "ConditionResult", "run_condition", "rep_generator", "systematic",
           "get_domain", "get_environment", "METRICS"]

METRICS = ("recall", "accuracy", "precision", "correct_decision")


@dataclass(frozen=True)
class Condition:
    """One cell of the study (see the module docstring)."""

    strategy: str
    objects: str = "25%"
    actions: str = "25%"
    partner: str | None = None
    variant: str = "table6"
    noise: float = 0.0
    checkpoints: tuple[int, ...] = (28,)
    classifiers: tuple[str, ...] = ("svm",)
    partner_in_training: bool = False
    domain: str = "study"
    setting: str | None = None
    shared_distance: bool = False
    class_weight: str | None = None

    def __post_init__(self) -> None:
        if self.strategy not in STRATEGIES and self.strategy not in SWITCHERS:
            raise DomainError(f"unknown strategy {self.strategy!r}; choose one of "
                              f"{', '.join(STRATEGIES + tuple(SWITCHERS))}")
        if self.variant not in VARIANTS:
            raise DomainError(f"unknown variant {self.variant!r}; choose {', '.join(VARIANTS)}")
        if self.social and self.partner is None:
            raise DomainError(f"social strategy {self.strategy!r} needs a partner behaviour")
        if not self.checkpoints or min(self.checkpoints) < 1:
            raise DomainError(f"checkpoints must be positive interaction counts: {self.checkpoints}")
        if tuple(sorted(set(self.checkpoints))) != tuple(self.checkpoints):
            raise DomainError(f"checkpoints must increase: {self.checkpoints}")

    @property
    def social(self) -> bool:
        """True when the learner watches a partner: the social strategies and every switcher."""
        return self.strategy in SOCIAL or self.strategy in SWITCHERS

    @property
    def switching(self) -> bool:
        return self.strategy in SWITCHERS

    def key(self) -> int:
        """The seed key: what the random streams of this condition's repetitions depend on."""
        text = "|".join(str(v) for v in (self.domain, self.setting, self.objects, self.actions,
                                         self.strategy, self.partner if self.social else None,
                                         self.shared_distance))
        return zlib.crc32(text.encode())

    def as_dict(self) -> dict:
        d = asdict(self)
        d["checkpoints"] = list(self.checkpoints)
        d["classifiers"] = list(self.classifiers)
        return d


def variant_matters(strategy: str) -> bool:
    """True if Table 6's two readings differ for ``strategy`` (for a switcher: for a strategy
    it may choose)."""
    if strategy in SWITCHER_CHOICES:
        return any(variant_matters(s) for s in SWITCHER_CHOICES[strategy])
    return strategy == "goal-directed" or "goal-partner" in TABLE6[strategy]


@cache
def get_domain(name: str, shared_distance: bool = False) -> Domain:
    if name == "study":
        return study_domain(shared_distance)
    if name == "physical":
        return physical_domain(shared_distance)
    raise DomainError(f"unknown domain {name!r}; 'study' or 'physical'")


@cache
def _environment(domain: str, setting: str | None, objects: str, actions: str,
                 shared_distance: bool) -> Environment:
    dom = get_domain(domain, shared_distance)
    if domain == "physical":
        return physical_environment(setting or "act50-obj50", domain=dom)
    return study_environment(objects, actions, domain=dom)


def get_environment(cond: Condition) -> Environment:
    """The (noise-free) environment of a condition."""
    return _environment(cond.domain, cond.setting, cond.objects, cond.actions, cond.shared_distance)


def rep_generator(seed: int, cond: Condition, rep: int) -> np.random.Generator:
    """The generator of repetition ``rep`` of ``cond``: ``SeedSequence(seed, (key, rep))``."""
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(cond.key(), int(rep))))


def step_draws(cond: Condition) -> int:
    """Uniform numbers one step of an episode consumes, in the order of the reference loop:
    selection, own outcome, [partner demonstration, its outcome,] update."""
    dom = get_domain(cond.domain, cond.shared_distance)
    partner = PARTNER_DRAWS + 1 if cond.social else 0
    return selection_draws(dom) + 1 + partner + update_draws(dom)


@dataclass
class ConditionResult:
    """Per-repetition metrics of a condition: ``metrics[classifier][metric]`` is (checkpoints, R)."""

    condition: Condition
    reps: range
    metrics: dict[str, dict[str, np.ndarray]]
    positives: np.ndarray  # (checkpoints, R) sound examples in the training set
    #: switchers: ``choices`` (horizon, len(STRATEGIES)), how many repetitions had each
    #: strategy choose each interaction (summed when blocks merge)
    extra: dict = field(default_factory=dict)

    def merge(self, other: ConditionResult) -> ConditionResult:
        """Join two blocks of repetitions of the same condition (in repetition order)."""
        a, b = (self, other) if self.reps.start < other.reps.start else (other, self)
        if a.reps.stop != b.reps.start:
            raise DomainError("repetition blocks do not join")
        metrics = {c: {m: np.concatenate([a.metrics[c][m], b.metrics[c][m]], axis=1)
                       for m in a.metrics[c]} for c in a.metrics}
        extra = {k: a.extra[k] + b.extra[k] for k in a.extra if k in b.extra}  # counts
        return ConditionResult(a.condition, range(a.reps.start, b.reps.stop), metrics,
                               np.concatenate([a.positives, b.positives], axis=1), extra)


def simulate(cond: Condition, seed: int, reps: range) -> dict[str, np.ndarray]:
    """Play repetitions ``reps`` of ``cond``; return (R, T) arrays of what happened."""
    dom = get_domain(cond.domain, cond.shared_distance)
    env = get_environment(cond)
    n_reps, horizon = len(reps), max(cond.checkpoints)
    k_sel, social = selection_draws(dom), cond.social
    gens = [rep_generator(seed, cond, r) for r in reps]
    init = np.stack([g.random(dom.n_values) for g in gens]).reshape(n_reps, dom.n_values)
    u = np.stack([g.random((horizon, step_draws(cond))) for g in gens]).reshape(
        n_reps, horizon, step_draws(cond))
    c_own = k_sel
    c_partner = c_own + 1
    c_upd = c_partner + (PARTNER_DRAWS + 1 if social else 0)
    if social:
        partner = PartnerBehaviour(cond.partner)
        pools = partner.check(env)
    out = {k: np.zeros((n_reps, horizon), dtype=np.intp)
           for k in ("obj", "act", "pobj", "pact", "kind", "choice")}
    switcher = make_switcher(cond.strategy, dom) if cond.switching else None
    if switcher is not None:
        state = switcher.start(n_reps, 2 * horizon)
    out["sound"] = np.zeros((n_reps, horizon), bool)
    out["psound"] = np.zeros((n_reps, horizon), bool)
    sal = init
    n_obj = dom.n_objects
    for t in range(horizon):
        keys = u[:, t, :k_sel]
        o = select_objects(sal, dom, keys[:, :n_obj])
        a = select_actions(sal, dom, keys[:, n_obj:])
        s = env.truth[o, a] != (u[:, t, c_own] < cond.noise)
        partner_obs = None
        if social:
            kind, po, pa = choose_batch(partner.cumulative, pools,
                                        u[:, t, c_partner:c_partner + PARTNER_DRAWS])
            ps = env.truth[po, pa] != (u[:, t, c_partner + PARTNER_DRAWS] < cond.noise)
            partner_obs = (po, pa, ps)
            out["pobj"][:, t], out["pact"][:, t], out["psound"][:, t], out["kind"][:, t] = po, pa, ps, kind
        if switcher is None:
            sal = update_batch(sal, dom, cond.strategy, u[:, t, c_upd:], own=(o, a, s),
                               partner=partner_obs, variant=cond.variant)
        else:
            switcher.observe_own(state, o, a, s)
            switcher.observe_partner(state, po, pa, ps)
            choice = switcher.choose(state)
            out["choice"][:, t] = choice
            sal = update_rows(sal, dom, choice, u[:, t, c_upd:], (o, a, s), partner_obs,
                              cond.variant)
        out["obj"][:, t], out["act"][:, t], out["sound"][:, t] = o, a, s
    return out


def training_rows(cond: Condition, episode: dict[str, np.ndarray], r: int, n: int
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(objects, actions, sounds) of repetition ``r``'s training set after ``n`` interactions.

    The learner's own interactions; with ``partner_in_training`` each followed by the partner
    interaction observed right after it (the order the learner node receives them in).
    """
    o, a, s = episode["obj"][r, :n], episode["act"][r, :n], episode["sound"][r, :n]
    if not cond.partner_in_training or not cond.social:
        return o, a, s
    po, pa, ps = episode["pobj"][r, :n], episode["pact"][r, :n], episode["psound"][r, :n]
    return (np.stack([o, po], 1).ravel(), np.stack([a, pa], 1).ravel(),
            np.stack([s, ps], 1).ravel())


def run_condition(cond: Condition, seed: int, reps: range) -> ConditionResult:
    """Simulate and evaluate repetitions ``reps`` of ``cond`` the fast way."""
    dom = get_domain(cond.domain, cond.shared_distance)
    truth = get_environment(cond).truth.ravel()
    episode = simulate(cond, seed, reps)
    n_reps, n_cp = len(reps), len(cond.checkpoints)
    metrics = {c: {m: np.zeros((n_cp, n_reps)) for m in METRICS} for c in cond.classifiers}
    positives = np.zeros((n_cp, n_reps), dtype=np.intp)
    for ci, n in enumerate(cond.checkpoints):
        for clf in cond.classifiers:
            scores = np.zeros((n_reps, len(truth)))
            thresholds = np.zeros(n_reps)
            for r in range(n_reps):
                o, a, y = training_rows(cond, episode, r, n)
                model = fit_model(dom.encode_indices(o, a), y, clf, cond.class_weight)
                scores[r] = model.scores(dom.pairs_x)
                thresholds[r] = model.threshold
                positives[ci, r] = int(y.sum())
            if (thresholds != thresholds[0]).any():
                raise DomainError(f"classifier {clf!r} changed its threshold between fits")
            res = evaluate(scores, truth, thresholds[0])
            for m in METRICS:
                metrics[clf][m][ci] = res[m]
    extra = {}
    if cond.switching:
        extra["choices"] = choice_counts(episode["choice"])
    return ConditionResult(cond, reps, metrics, positives, extra)


def choice_counts(choice: np.ndarray) -> np.ndarray:
    """(horizon, len(STRATEGIES)): per interaction, how many repetitions' interaction was chosen
    by each strategy (the first by the switcher's uninformed choice; interaction t + 1 by the
    strategy picked after step t)."""
    reps, horizon = choice.shape
    chose = np.concatenate([np.full((reps, 1), STRATEGIES.index(UNINFORMED)),
                            choice[:, : horizon - 1]], axis=1)
    return np.stack([np.bincount(chose[:, t], minlength=len(STRATEGIES))
                     for t in range(horizon)]).astype(np.intp)


def systematic(objects: str, actions: str, seed: int, folds: int = 20,
               classifier: str = "svm", domain: str = "study",
               engine: str = "libsvm") -> dict[str, float]:
    """Sect. 4.2.1: the systematic data set (every pair once), ``folds``-fold cross-validation.

    Stratified folds, predictions pooled over the folds (as WEKA reports a cross-validation).
    correct_decision is that of a model trained on the whole systematic set.
    """
    from sklearn.model_selection import StratifiedKFold

    dom = get_domain(domain)
    env = _environment(domain, None, objects, actions, False)
    x, y = dom.pairs_x, env.truth.ravel()
    key = zlib.crc32(f"systematic|{domain}|{objects}|{actions}".encode())
    rs = int(np.random.SeedSequence(int(seed), spawn_key=(key,)).generate_state(1)[0])
    predicted = np.zeros(len(y), bool)
    import warnings

    warnings.filterwarnings("ignore", "The least populated class", UserWarning)
    for train, test in StratifiedKFold(folds, shuffle=True, random_state=rs).split(x, y):
        model = fit_model(x[train], y[train], classifier, engine=engine)
        predicted[test] = model.predict(x[test])
    full = fit_model(x, y, classifier, engine=engine)
    res = evaluate(np.where(predicted, 1.0, -1.0), y, 0.0)
    decision = evaluate(full.scores(x), y, full.threshold)["correct_decision"]
    return {"recall": float(res["recall"]), "accuracy": float(res["accuracy"]),
            "precision": float(res["precision"]), "correct_decision": float(decision)}
