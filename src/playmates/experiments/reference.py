"""The straightforward reference: one episode at a time through the per-interaction API.

This is how a robot runs a condition: :class:`~playmates.attention.Saliencies` selects,
the :class:`~playmates.domain.Environment` answers, the
:class:`~playmates.partner.PartnerBehaviour` demonstrates, the
:class:`~playmates.strategies.Strategy` updates, and a
:class:`~playmates.learner.Learner` going through scikit-learn's ``SVC`` fits and predicts.
benchmarks/experiments.py and the tests check that it gives exactly the results of the fast
path (playmates.experiments.core), repetition by repetition.
"""

from __future__ import annotations

import numpy as np

from playmates.attention import Saliencies
from playmates.domain import Interaction
from playmates.experiments.core import (
    METRICS,
    Condition,
    ConditionResult,
    get_domain,
    get_environment,
    rep_generator,
)
from playmates.learner import Learner
from playmates.metrics import evaluate
from playmates.partner import PartnerBehaviour
from playmates.strategies import Strategy
from playmates.switching import UNINFORMED, SwitchingStrategy

__all__ = ["run_episode", "run_condition_reference"]


def run_episode(cond: Condition, seed: int, rep: int, engine: str = "sklearn"
                ) -> dict[str, dict[str, list[float]]]:
    """Play repetition ``rep`` of ``cond``; return metrics[classifier][metric] per checkpoint
    (and for a switcher ``["chose"]["strategy"]``: the strategy that chose each interaction)."""
    dom = get_domain(cond.domain, cond.shared_distance)
    env = get_environment(cond).with_noise(cond.noise)
    # One generator per repetition: the learner, the world and the partner draw from it in
    # the order of the steps below (core.step_draws).
    rng = rep_generator(seed, cond, rep)
    strategy = (SwitchingStrategy(cond.strategy, dom, cond.variant) if cond.switching
                else Strategy(cond.strategy, cond.variant))
    partner = PartnerBehaviour(cond.partner) if cond.social else None
    learners = {c: Learner(dom, c, cond.class_weight, engine=engine) for c in cond.classifiers}
    sal = Saliencies(dom)
    strategy.initialize(sal, rng)
    out = {c: {m: [] for m in METRICS} for c in cond.classifiers}
    out["positives"] = {"svm": []}
    out["chose"] = {"strategy": [UNINFORMED]} if cond.switching else {}
    truth = env.truth.ravel()
    for t in range(max(cond.checkpoints)):
        obj, action = sal.select(rng)
        own = Interaction(obj.id, str(action), env.outcome(obj, action, rng), "self")
        seen = None
        for lr in learners.values():
            lr.add(own)
        if partner is not None:
            _kind, pobj, paction = partner.demonstrate(env, rng)
            seen = Interaction(pobj.id, str(paction), env.outcome(pobj, paction, rng),
                               "partner")
            if cond.partner_in_training:
                for lr in learners.values():
                    lr.add(seen)
        chosen = strategy.update(sal, rng, own=own, partner=seen)
        if cond.switching:
            out["chose"]["strategy"].append(chosen)
        if t + 1 in cond.checkpoints:
            for c, lr in learners.items():
                lr.fit()
                res = evaluate(lr.confidences().ravel(), truth, lr.model.threshold)
                for m in METRICS:
                    out[c][m].append(float(res[m]))
            out["positives"]["svm"].append(sum(i.sound for i in lr.interactions))
    return out


def run_condition_reference(cond: Condition, seed: int, reps: range,
                            engine: str = "sklearn") -> ConditionResult:
    """Every repetition of ``cond`` through :func:`run_episode`, as a ConditionResult."""
    per_rep = [run_episode(cond, seed, r, engine) for r in reps]
    metrics = {c: {m: np.array([e[c][m] for e in per_rep]).T.reshape(len(cond.checkpoints),
                                                                       len(reps))
                   for m in METRICS} for c in cond.classifiers}
    positives = np.array([e["positives"]["svm"] for e in per_rep], dtype=np.intp).T.reshape(
        len(cond.checkpoints), len(reps))
    return ConditionResult(cond, reps, metrics, positives)
