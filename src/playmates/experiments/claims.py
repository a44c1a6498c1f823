"""The paper's qualitative claims (Sections 4.2, 5.3, 5.4, 6.3, 7), checked against a study.

Each claim is quoted or paraphrased with its section and judged from the numbers:
HOLDS when every check passes, PARTLY when at least half do, DOES NOT HOLD otherwise. The
checks, their tolerances (``TOL``: a difference smaller than about two standard errors of a
200-repetition mean is treated as "no change") and the numbers behind each verdict are
printed, so a reader can disagree with a threshold without rerunning anything. Nothing here
was tuned toward the paper: the thresholds were written before the results were read.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import stats as sstats

from playmates.domain import STUDY_PERCENTAGES
from playmates.experiments import suite
from playmates.experiments.stats import gap_summary
from playmates.strategies import LABELS, NON_SOCIAL, SOCIAL
from playmates.switching import LABELS as SWITCH

__all__ = ["CLAIMS", "Claim", "evaluate", "report"]

TOL = 0.03  # "no change" band for differences of 200-repetition means of recall
HOLDS, PARTLY, FAILS = "HOLDS", "PARTLY", "DOES NOT HOLD"
P = STUDY_PERCENTAGES


@dataclass(frozen=True)
class Claim:
    id: str
    section: str
    text: str
    check: Callable  # (study, variant) -> (list of (ok, description))


def _grade(checks: list[tuple[bool, str]]) -> str:
    ok = sum(bool(c) for c, _ in checks)
    if ok == len(checks):
        return HOLDS
    return PARTLY if ok * 2 >= len(checks) else FAILS


def _f(xs) -> str:
    return "[" + ", ".join(f"{x:.2f}" for x in xs) + "]"


def _nonincreasing(xs, tol=TOL) -> bool:
    return all(b <= a + tol for a, b in zip(xs, xs[1:]))


def _sys(study, sweep, variant):
    return [next(r["recall_mean"] for r in study.records if r["experiment"] == "fig3"
                 and r["strategy"] == "systematic" and r["sweep"] == sweep
                 and r["environment"] == p and r["variant"] == variant) for p in P]


def _m(study, fig, sweep, p, s, v, metric="recall", **kw):
    return study.mean(fig, sweep, p, s, v, metric, **kw)


def c_systematic_learnable(study, v):
    out = []
    for sw in ("objects", "actions"):
        r = _sys(study, sw, v)
        out.append((all(x >= 0.999 for x in r[:5]), f"{sw} sweep 75%..~8%: recall {_f(r[:5])}"))
    return out


def c_systematic_rare(study, v):
    return [(_sys(study, sw, v)[-1] == 0.0, f"{sw} sweep ~4%: recall {_sys(study, sw, v)[-1]:.2f}")
            for sw in ("objects", "actions")]


def c_random_decreases(study, v):
    out = []
    for sw in ("objects", "actions"):
        r = study.sweep_means("fig3", sw, "random", v)
        out.append((r[0] > r[-1] + TOL and _nonincreasing(r), f"random, {sw} sweep: {_f(r)}"))
    return out


def c_novelty_best_frequent(study, v):
    out = []
    for sw in ("objects", "actions"):
        for i in (0, 1):
            n = _m(study, "fig3", sw, P[i], "novelty", v)
            r = _m(study, "fig3", sw, P[i], "random", v)
            g = _m(study, "fig3", sw, P[i], "goal-directed", v)
            out.append((n > r and n > g,
                        f"{sw} {P[i]}: novelty {n:.2f}, random {r:.2f}, goal-directed {g:.2f}"))
    return out


def c_goal_directed_vs_random(study, v):
    g = study.sweep_means("fig3", "objects", "goal-directed", v)
    r = study.sweep_means("fig3", "objects", "random", v)
    return [(g[0] < r[0] - TOL, f"75%: goal-directed {g[0]:.2f} < random {r[0]:.2f}"),
            (any(g[i] > r[i] + TOL for i in (3, 4, 5)),
             f"rare (~17/~8/~4%): goal-directed {_f(g[3:])} vs random {_f(r[3:])}")]


def c_rare_nonzero(study, v):
    out = []
    for sw in ("objects", "actions"):
        vals = [_m(study, "fig3", sw, P[-1], s, v) for s in NON_SOCIAL]
        out.append((all(x > 0 for x in vals), f"{sw} ~4%: random/goal/novelty {_f(vals)}"))
    return out


def c_spread_shrinks(study, v):
    out = []
    for sw in ("objects", "actions"):
        first = [_m(study, "fig3", sw, P[0], s, v) for s in NON_SOCIAL]
        last = [_m(study, "fig3", sw, P[-1], s, v) for s in NON_SOCIAL]
        out.append((np.ptp(last) < np.ptp(first),
                    f"{sw}: spread at 75% {np.ptp(first):.2f}, at ~4% {np.ptp(last):.2f}"))
    return out


PAPER_F = {("objects", "random"): 93.91, ("objects", "goal-directed"): 11.51,
           ("objects", "novelty"): 178.19, ("actions", "random"): 138.20,
           ("actions", "goal-directed"): 10.51, ("actions", "novelty"): 130.99}


def c_table5(study, v):
    out = []
    for a in study.anova:
        if a["experiment"] == "table5" and a["variant"] == v:
            out.append((a["p"] < 0.001,
                        f"{a['sweep']} {a['strategy']}: F({a['df_between']},{a['df_within']}) = "
                        f"{a['F']:.2f}, p = {a['p']:.2g} (paper F = "
                        f"{PAPER_F[(a['sweep'], a['strategy'])]})"))
    return out


def c_shapes(study, v):
    r = study.sweep_means("fig3", "objects", "random", v)
    n = study.sweep_means("fig3", "objects", "novelty", v)
    g = study.sweep_means("fig3", "objects", "goal-directed", v)
    peak = int(np.argmax(g))
    inverted_u = 0 < peak < len(g) - 1 and g[peak] > g[0] + TOL and g[peak] > g[-1] + TOL
    return [(_nonincreasing(r), f"random monotone: {_f(r)}"),
            (_nonincreasing(n), f"novelty monotone: {_f(n)}"),
            (inverted_u, f"goal-directed rises then falls: {_f(g)}")]


def _curve_env(objs, acts):
    return f"objects {objs}, actions {acts}"


def c_curves_improve(study, v):
    out = []
    for objs, acts in suite.FIG4_ENVIRONMENTS[:2]:
        for s in NON_SOCIAL:
            xs, ys = study.curve("fig4", _curve_env(objs, acts), s, v)
            out.append((ys[-1] > ys[xs.index(28)] + TOL,
                        f"{objs}/{acts} {s}: recall at 28 {ys[xs.index(28)]:.2f}, at 116 {ys[-1]:.2f}"))
    return out


def c_curves_rare(study, v):
    out = []
    objs, acts = suite.FIG4_ENVIRONMENTS[2]
    for s in NON_SOCIAL:
        xs, ys = study.curve("fig4", _curve_env(objs, acts), s, v)
        gain = ys[-1] - ys[xs.index(28)]
        out.append((gain < 0.1, f"{objs}/{acts} {s}: 28 -> 116 interactions changes recall by "
                                f"{gain:+.2f}"))
    return out


def c_social_beats(study, v):
    out = []
    for sw in ("objects", "actions"):
        for p in P:
            soc = max(_m(study, "fig6", sw, p, s, v) for s in SOCIAL)
            non = max(_m(study, "fig3", sw, p, s, v) for s in NON_SOCIAL)
            out.append((soc > non + TOL, f"{sw} {p}: best social {soc:.2f}, best non-social {non:.2f}"))
    wins = sum(ok for ok, _ in out)
    return [(wins >= 0.75 * len(out), f"social ahead in {wins} of {len(out)} environments "
                                      "('usually': at least three quarters)"),
            (wins * 2 >= len(out), "at least half")] + [(None, d) for _, d in out]


def c_nonsocial_frequent(study, v):
    out = []
    for sw in ("objects", "actions"):
        non = max(_m(study, "fig3", sw, P[0], s, v) for s in ("random", "novelty"))
        soc = max(_m(study, "fig6", sw, P[0], s, v) for s in SOCIAL)
        out.append((non >= soc - 0.1, f"{sw} 75%: best of random/novelty {non:.2f}, best social {soc:.2f}"))
    return out


def c_doubling(study, v):
    out = []
    for p in P[:2]:
        for s in ("random", "novelty"):
            x = _m(study, "fig3", "objects", p, s, v, interactions=suite.DOUBLED)
            out.append((x >= 0.9, f"objects {p} {s}: recall after {suite.DOUBLED} interactions {x:.2f}"))
    return out


def _anova(study, fig, sweep, s, v):
    return next(a for a in study.anova if a["experiment"] == fig and a["sweep"] == sweep
                and a["strategy"] == s and a["variant"] == v)


def c_object_focus(study, v):
    out = []
    for s in ("stimulus-enhancement", "emulation"):
        r = study.sweep_means("fig6", "objects", s, v)
        out.append((r[0] - r[-1] < 0.1, f"{s}: {_f(r)} (drop {r[0] - r[-1]:+.2f})"))
    for s in ("blind-mimicking", "goal-mimicking"):
        r = study.sweep_means("fig6", "objects", s, v)
        a = _anova(study, "fig6", "objects", s, v)
        out.append((r[0] - r[-1] > 0.2 and a["p"] < 0.05,
                    f"{s}: {_f(r)}, F = {a['F']:.1f}, p = {a['p']:.2g}"))
    return out


def c_action_focus(study, v):
    out = []
    for s in ("blind-mimicking", "goal-mimicking"):
        r = study.sweep_means("fig6", "actions", s, v)
        out.append((r.min() >= 0.75 and r[0] - r[-1] < 0.1, f"{s}: {_f(r)}"))
    for s in ("stimulus-enhancement", "emulation"):
        r = study.sweep_means("fig6", "actions", s, v)
        out.append((r[0] - r[-1] > 0.2, f"{s} (must fall): {_f(r)}"))
    return out


def c_imitation_all(study, v):
    out = []
    for s in ("blind-imitation", "goal-imitation"):
        for sw in ("objects", "actions"):
            r = study.sweep_means("fig6", sw, s, v)
            out.append((r.min() >= 0.8, f"{s}, {sw}: {_f(r)}"))
    return out


def c_imitation_rare(study, v):
    out = []
    for sw in ("objects", "actions"):
        vals = {s: _m(study, "fig6", sw, P[-1], s, v) for s in SOCIAL}
        best = max(vals, key=vals.get)
        out.append(("imitation" in best or max(vals["blind-imitation"], vals["goal-imitation"])
                    >= vals[best] - TOL,
                    f"{sw} ~4%: " + ", ".join(f"{LABELS[k]} {x:.2f}" for k, x in vals.items())))
    return out


def _tt(study, fig, v):
    return [t for t in study.ttests if t["experiment"] == fig and t["variant"] == v]


def c_same_goal_effect(study, v):
    diffs = [abs(_m(study, "fig6", sw, p, "stimulus-enhancement", v)
                 - _m(study, "fig6", sw, p, "emulation", v))
             for sw in ("objects", "actions") for p in P]
    tt = _tt(study, "fig6", v)
    sig = sum(t["p"] < 0.05 for t in tt)
    return [(max(diffs) <= 0.05, f"|SE - emulation| at most {max(diffs):.2f} over 12 environments"),
            (sig <= len(tt) / 3, f"{sig} of {len(tt)} blind-vs-goal t-tests significant (p < 0.05)")]


def _direction(study, fig, v, goal_better: bool, matched: bool = False):
    tt = _tt(study, fig, v)
    if matched:  # the pair that attends to the demonstrated part: objects in (a), actions in (b)
        tt = [t for t in tt if (t["sweep"], t["blind"]) in
              (("objects", "stimulus-enhancement"), ("actions", "blind-mimicking"))]
    right = [t for t in tt if (t["goal_mean"] > t["blind_mean"]) == goal_better
             and t["goal_mean"] != t["blind_mean"]]
    sig = [t for t in right if t["p"] < 0.05]
    wrong_sig = [t for t in tt if t not in right and t["p"] < 0.05]
    cells = ", ".join(f"{t['sweep'][0]}{t['environment']} {LABELS[t['blind']]} {t['blind_mean']:.2f}"
                      f"/{t['goal_mean']:.2f}{t['stars']}" for t in tt)
    scope = "matched cells (SE/emulation in (a), mimicking in (b))" if matched else "cells"
    return [(len(right) * 2 >= len(tt), f"{'goal' if goal_better else 'blind'} ahead in "
                                        f"{len(right)} of {len(tt)} {scope}"),
            (len(sig) * 2 >= len(tt), f"significantly in {len(sig)}"),
            (not wrong_sig, f"significantly the other way in {len(wrong_sig)}"),
            (None, "blind/goal per cell: " + cells)]


def c_different_goal(study, v):
    return _direction(study, "fig7", v, goal_better=True)


def c_focused(study, v):
    # The text: blind strategies are "directed to the right parts of their action or context
    # space"; judged on the pairs that attend to the demonstrated part, and on every pair.
    return (_direction(study, "fig8", v, goal_better=False, matched=True)[:3]
            + _direction(study, "fig8", v, goal_better=False))


def c_asymmetry_example(study, v):
    e = [_m(study, "fig7", "objects", p, "emulation", v) for p in P[:2]]
    g = _m(study, "fig7", "actions", P[0], "goal-mimicking", v)
    return [(min(e) >= 0.9, f"Fig. 7(a) emulation at 75%/50% sound-makers: {_f(e)}"),
            (0.6 <= g <= 0.8, f"Fig. 7(b) goal-based mimicking at 75% sound actions: {g:.2f}"),
            (g < min(e), "mimicking in the action space below emulation in the object space")]


def c_asymmetry_general(study, v):
    out = []
    for fig in ("fig6", "fig7", "fig8"):
        obj = np.mean([study.sweep_means(fig, "objects", s, v).mean()
                       for s in ("stimulus-enhancement", "emulation")])
        act = np.mean([study.sweep_means(fig, "actions", s, v).mean()
                       for s in ("blind-mimicking", "goal-mimicking")])
        out.append((obj > act, f"{fig}: object-focused in the object sweep {obj:.2f}, "
                               f"action-focused in the action sweep {act:.2f}"))
    return out


def _t8(study, setting, s, v):
    return study.mean("table8", None, setting, s, v, interactions=8)


PAPER_T8 = {"act50-obj50": (0.70, 1.00), "act50-obj25": (0.86, 0.60), "act3-obj50": (0.0, 1.0),
            "act3-obj25": (0.20, 1.00)}


def _t8_line(study, v):
    return "; ".join(f"{k}: SE {_t8(study, k, 'stimulus-enhancement', v):.2f} "
                     f"BM {_t8(study, k, 'blind-mimicking', v):.2f} (paper {a:.2f}/{b:.2f})"
                     for k, (a, b) in PAPER_T8.items())


def c_physical_objects(study, v):
    out = []
    for act in ("act50", "act3"):
        se = _t8(study, f"{act}-obj50", "stimulus-enhancement", v) - \
            _t8(study, f"{act}-obj25", "stimulus-enhancement", v)
        bm = _t8(study, f"{act}-obj50", "blind-mimicking", v) - \
            _t8(study, f"{act}-obj25", "blind-mimicking", v)
        out.append((se < bm, f"{act}: objects 50% -> 25% costs SE {se:+.2f}, mimicking {bm:+.2f}"))
    return out + [(None, _t8_line(study, v))]


def c_physical_actions(study, v):
    out = []
    for obj in ("obj50", "obj25"):
        se = _t8(study, f"act50-{obj}", "stimulus-enhancement", v) - \
            _t8(study, f"act3-{obj}", "stimulus-enhancement", v)
        bm = _t8(study, f"act50-{obj}", "blind-mimicking", v) - \
            _t8(study, f"act3-{obj}", "blind-mimicking", v)
        out.append((bm < se, f"{obj}: actions 50% -> 3% costs mimicking {bm:+.2f}, SE {se:+.2f}"))
    return out


def c_physical_asymmetry(study, v):
    bm = np.mean([_t8(study, f"{a}-obj50", "blind-mimicking", v)
                  - _t8(study, f"{a}-obj25", "blind-mimicking", v) for a in ("act50", "act3")])
    se = np.mean([_t8(study, f"act50-{o}", "stimulus-enhancement", v)
                  - _t8(study, f"act3-{o}", "stimulus-enhancement", v) for o in ("obj50", "obj25")])
    return [(bm < se, f"mimicking loses {bm:+.2f} when objects become rare; stimulus enhancement "
                      f"loses {se:+.2f} when actions become rare")]


def c_accuracy_nonsocial(study, v):
    out = []
    for s in NON_SOCIAL:
        a = study.sweep_means("fig9", "objects", s, v, "accuracy")
        r = study.sweep_means("fig9", "objects", s, v, "recall")
        out.append((a[-1] >= a[0] - 0.02 and r[-1] < r[0],
                    f"{s}: accuracy {_f(a)}, recall {_f(r)}"))
    return out


def c_accuracy_social(study, v):
    out = []
    for s in ("stimulus-enhancement", "emulation"):
        a = study.sweep_means("fig10", "objects", s, v, "accuracy")
        out.append((np.ptp(a[2:]) <= 0.1, f"{s} accuracy (consistent when rare): {_f(a)}"))
    for s in ("blind-mimicking", "goal-mimicking"):
        a = study.sweep_means("fig10", "objects", s, v, "accuracy")
        out.append((a[-1] > a[0] + TOL, f"{s} accuracy (rises with rareness): {_f(a)}"))
    return out


def c_imitation_accuracy(study, v):
    acc = {s: study.sweep_means("fig10", "objects", s, v, "accuracy").mean() for s in SOCIAL}
    prec = {s: study.sweep_means("fig10", "objects", s, v, "precision").mean() for s in SOCIAL}
    others = min(acc[s] for s in SOCIAL if "imitation" not in s)
    line = ", ".join(f"{LABELS[s]} {acc[s]:.2f}/{prec[s]:.2f}" for s in SOCIAL)
    return [(acc[s] < others, f"{s} mean accuracy {acc[s]:.2f} vs lowest other {others:.2f}")
            for s in ("blind-imitation", "goal-imitation")] + [
        (None, "mean accuracy/precision over the object sweep: " + line)]


def c_imitation_accuracy_different(study, v):
    b = study.sweep_means("fig7", "objects", "blind-imitation", v, "accuracy")
    g = study.sweep_means("fig7", "objects", "goal-imitation", v, "accuracy")
    return [(b.mean() > g.mean() + TOL, f"different goal, accuracy: blind imitation {_f(b)}, "
                                         f"goal-based {_f(g)}")]


def c_correct_decisions(study, v):
    recs = [r for r in study.records if r["experiment"] in ("fig6", "fig7", "fig8")
            and r["variant"] == v and r["classifier"] == "svm"]
    x = np.array([r["recall_mean"] for r in recs])
    y = np.array([r["correct_decision_mean"] for r in recs])
    rho = float(np.corrcoef(x, y)[0, 1])
    return [(rho >= 0.8, f"Pearson r(recall, correct decisions) = {rho:.2f} over {len(recs)} "
                         "social conditions"),
            (rho >= 0.5, "at least moderately correlated (r >= 0.5)")]


def _switch_summary(study, v):
    return gap_summary([r for r in study.switching if r["variant"] == v])


def c_switching_floors(study, v):
    summary = _switch_summary(study, v)
    best = max(summary, key=lambda k: (summary[k]["within"], summary[k]["mean"]))
    sm = summary[best]
    cells = sm["cells"]
    rows = [r for r in study.switching if r["variant"] == v and r["learner"] == best]
    singles = {s: float(np.mean([r["fixed_means"][s] for r in rows])) for s in rows[0]["fixed_means"]}
    single = max(singles, key=singles.get)
    return [(sm["within"] >= 27, f"{SWITCH[best]} within 5 points of the best fixed strategy in "
                                  f"{sm['within']} of {cells} cells (at least 27)"),
            (sm["mean"] >= 0.85, f"{SWITCH[best]} mean recall {sm['mean']:.3f} over the {cells} "
                                 "cells (at least 0.85)")] + [
        (None, f"{SWITCH[k]}: {x['within']}/{x['cells']} within 5 points, mean {x['mean']:.3f}, "
               f"significantly below the best fixed in {x['significantly_below']}, above in "
               f"{x['significantly_above']}") for k, x in summary.items()] + [
        (None, f"best fixed strategy per cell: mean {sm['best_mean']:.3f}; best single fixed "
               f"strategy {LABELS[single]}: {singles[single]:.3f}")]


def c_switching_cues(study, v):
    summary = _switch_summary(study, v)
    naive = summary["switch-stale"]
    return [(summary[k]["mean"] > naive["mean"] + TOL,
             f"{SWITCH[k]} {summary[k]['mean']:.3f} ({summary[k]['within']} cells within 5 "
             f"points) vs {SWITCH['switch-stale']} {naive['mean']:.3f} ({naive['within']})")
            for k in ("switch-partner", "switch-sides")]


def c_classifiers_drop(study, v):
    out = []
    for clf in ("naive-bayes", "tree"):
        for s in ("blind-mimicking", "goal-mimicking"):
            r = study.sweep_means("fig11", "objects", s, v, classifier=clf)
            out.append((r[0] - r[-1] > 0.1, f"{clf} {s}: {_f(r)}"))
    return out


def c_naive_bayes_lower(study, v):
    out, gaps = [], {}
    for s in SOCIAL:
        nb = study.sweep_means("fig11", "objects", s, v, classifier="naive-bayes")
        sv = study.sweep_means("fig11", "objects", s, v, classifier="svm")
        gaps[s] = (sv - nb)[:2].mean()
        out.append((nb.mean() < sv.mean(), f"{s}: NB {nb.mean():.2f} vs SVM {sv.mean():.2f}"))
    obj = np.mean([gaps["stimulus-enhancement"], gaps["emulation"]])
    rest = np.mean([gaps[s] for s in SOCIAL if s not in ("stimulus-enhancement", "emulation")])
    out.append((obj > rest, f"SVM-NB gap at 75/50% sound-makers: SE/emulation {obj:+.2f}, "
                            f"others {rest:+.2f}"))
    return out


def c_tree_similar(study, v):
    diffs = []
    for s in SOCIAL:
        dt = study.sweep_means("fig11", "objects", s, v, classifier="tree")
        sv = study.sweep_means("fig11", "objects", s, v, classifier="svm")
        diffs += list(np.abs(dt - sv))
    n_ok = sum(d <= 0.1 for d in diffs)
    return [(n_ok == len(diffs), f"|tree - SVM| <= 0.10 in {n_ok} of {len(diffs)} cells "
                                 f"(largest {max(diffs):.2f})"),
            (n_ok * 2 >= len(diffs), "in at least half")]


def _noise(study, s, v, noise, n=28):
    env = _curve_env(*suite.FIG12_ENVIRONMENT)
    return study.mean("fig12", None, env, s, v, interactions=n, noise=noise)


def c_noise_28(study, v):
    out = []
    for s in SOCIAL:
        r = [_noise(study, s, v, z) for z in suite.NOISES]
        out.append((_nonincreasing(r) and r[-1] < r[0] - TOL, f"{s} at 28, noise 0/5/10/20%: {_f(r)}"))
    return out


def c_noise_convergence(study, v):
    env = _curve_env(*suite.FIG12_ENVIRONMENT)
    out = []
    for s in SOCIAL:
        areas = [study.curve("fig12", env, s, v, z)[1].mean() for z in suite.NOISES]
        out.append((_nonincreasing(areas) and areas[-1] < areas[0] - TOL,
                    f"{s} mean recall over the curve, noise 0/5/10/20%: {_f(areas)}"))
    return out


def c_noise_ranking(study, v):
    base = [_noise(study, s, v, 0.0) for s in SOCIAL]
    out = []
    for z in suite.NOISES[1:]:
        r = [_noise(study, s, v, z) for s in SOCIAL]
        tau = sstats.kendalltau(base, r).statistic
        out.append((tau >= 0.6, f"noise {z:.0%}: Kendall tau of the strategy ranking vs no "
                                f"noise = {tau:.2f}"))
    return out


CLAIMS: tuple[Claim, ...] = (
    Claim("4.2-systematic", "4.2.1", "Prediction is 100% accurate for the systematic data set in "
          "all environments with sound-maker frequency of 8% or greater.", c_systematic_learnable),
    Claim("4.2-systematic-rare", "4.2.1", "In the 4% environments the SVM trained on the "
          "systematic set always predicts 'no sound': recall 0%.", c_systematic_rare),
    Claim("4.2-random", "4.2.1", "The performance of random exploration reduces as the "
          "sound-makers become rare.", c_random_decreases),
    Claim("4.2-novelty", "4.2.1", "The novelty-based strategy outperforms the other exploration "
          "strategies especially when the sound-makers are frequent.", c_novelty_best_frequent),
    Claim("4.2-goal-directed", "4.2.1", "Goal-directed gives lower recall than random when "
          "sound-makers are frequent and becomes better than random as they become less "
          "frequent.", c_goal_directed_vs_random),
    Claim("4.2-rare-nonzero", "4.2.1", "In the last (4%) environment all strategies have non-zero "
          "recall, unlike the systematic data set.", c_rare_nonzero),
    Claim("4.2-spread", "4.2.1", "As sound-makers become very rare the difference between the "
          "strategies becomes less significant.", c_spread_shrinks),
    Claim("4.2-table5", "4.2.2 / Table 5", "Rareness has a significant effect on all three "
          "non-social strategies (one-way ANOVA, F(5,1194), p < 0.001).", c_table5),
    Claim("4.2-shapes", "4.2.2", "Random and novelty-based decrease monotonically with decreasing "
          "sound-maker frequency; goal-directed increases initially and decreases afterwards.",
          c_shapes),
    Claim("4.2-curves", "4.2.3", "Learning improves with the number of interactions (Fig. 4).",
          c_curves_improve),
    Claim("4.2-curves-rare", "4.2.3", "With very rare sound-makers (4%), more interactions (to "
          "116) do not improve performance.", c_curves_rare),
    Claim("5.3-social", "5.3.1", "Social learning usually outperforms non-social learning "
          "(Figs. 3 and 6).", c_social_beats),
    Claim("5.3-frequent", "5.3.1", "When the affordance is not rare, random and novelty-based "
          "exploration have comparably high performance.", c_nonsocial_frequent),
    Claim("5.3-doubling", "5.3.1", "Doubling the number of interactions raises random and "
          "novelty-based exploration to 90-100% with 75% and 50% sound-makers.", c_doubling),
    Claim("5.3-objects", "5.3.2", "Same-goal partner: object rareness does not affect stimulus "
          "enhancement and emulation but significantly reduces mimicking (Fig. 6a).",
          c_object_focus),
    Claim("5.3-actions", "5.3.3", "Same-goal partner: mimicking stays high as sound-producing "
          "actions become rare, where the object-focused strategies fall (Fig. 6b).",
          c_action_focus),
    Claim("5.3-imitation", "5.3.4", "Imitation performs well in all environments (Fig. 6).",
          c_imitation_all),
    Claim("5.3-imitation-rare", "5.3.4", "When everything is rare the most powerful strategy is "
          "imitation.", c_imitation_rare),
    Claim("5.3-same-goal", "5.3.5", "With a same-goal partner stimulus enhancement and emulation "
          "are very similar, and there are few significant differences between blind and "
          "goal-based strategies.", c_same_goal_effect),
    Claim("5.3-different-goal", "5.3.5", "With a different-goal partner the blind strategies are "
          "worse than the goal-based ones (Fig. 7).", c_different_goal),
    Claim("5.3-focused", "5.3.5", "With focused demonstrations the blind strategies are better "
          "than the goal-based ones (Fig. 8).", c_focused),
    Claim("5.4-example", "5.4", "Fig. 7: emulation reaches 90-100% at high sound-maker "
          "frequencies, whereas goal-based mimicking reaches about 70% at high sound-producing "
          "action frequencies.", c_asymmetry_example),
    Claim("5.4-asymmetry", "5.4", "Object-focused strategies do better in the object space than "
          "action-focused strategies in the action space.", c_asymmetry_general),
    Claim("6.3-objects", "6.3 / Table 8", "Stimulus enhancement is less affected by decreasing "
          "sound-maker percentage (than mimicking).", c_physical_objects),
    Claim("6.3-actions", "6.3 / Table 8", "Mimicking is less affected by decreasing "
          "sound-producing action frequency (than stimulus enhancement).", c_physical_actions),
    Claim("6.3-asymmetry", "6.3", "With the physical world's larger action space, the reduction "
          "in the performance of mimicking is less severe.", c_physical_asymmetry),
    Claim("7.1-accuracy-nonsocial", "7.1.1", "Accuracy of the non-social strategies remains high "
          "or increases as sound-makers become rare, though recall goes down (Fig. 9).",
          c_accuracy_nonsocial),
    Claim("7.1-accuracy-social", "7.1.1", "Same-goal partner: stimulus enhancement and emulation "
          "keep a consistent accuracy when sound-makers are rare; the accuracy of mimicking "
          "goes up with rareness (Fig. 10b).", c_accuracy_social),
    Claim("7.1-imitation-accuracy", "7.1.1", "The accuracy of imitation is quite low: its "
          "classifiers are too positive.", c_imitation_accuracy),
    Claim("7.1-different-goal-accuracy", "7.1.1", "Different-goal partner: goal-based imitation "
          "has a low accuracy, blind imitation a better one.", c_imitation_accuracy_different),
    Claim("7.1-decisions", "7.1.2", "Correct decisions directly correlate with the recall rate.",
          c_correct_decisions),
    Claim("7.2-classifiers", "7.2", "Naive Bayes and decision trees behave like the SVM: the "
          "action-focused strategies drop in recall as sound-makers become rare.",
          c_classifiers_drop),
    Claim("7.2-naive-bayes", "7.2", "Naive Bayes has slightly lower performance in all cases, "
          "more so for stimulus enhancement and emulation with many sound-makers.",
          c_naive_bayes_lower),
    Claim("7.2-tree", "7.2", "The recall of decision trees is similar to the SVM's in all "
          "environments.", c_tree_similar),
    Claim("7.3-noise", "7.3", "Noise reduces the performance after 28 interactions.", c_noise_28),
    Claim("7.3-convergence", "7.3", "Increasing noise reduces the convergence rate of the "
          "learning curves.", c_noise_convergence),
    Claim("7.3-ranking", "7.3", "The impact of noise is similar on all strategies: their "
          "relative performance remains the same.", c_noise_ranking),
    Claim("8-cues", "8", "Switching between strategies: a more sophisticated approach than "
          "adopting a new strategy when the current one ceases to be informative looks for cues "
          "of what kind of social partner is present (judged: both cue-based switchers above "
          "the naive one in mean recall over Figs. 6-8's 36 cells).", c_switching_cues),
    Claim("8-switching", "8 / issue 17", "Beyond the paper: a learner that switches strategies "
          "by itself comes within 5 points of the best fixed strategy in at least 27 of the 36 "
          "cells of Figs. 6-8 and averages at least 85% recall over them.", c_switching_floors),
)


def evaluate(study, variant: str) -> list[dict]:
    """Every claim's verdict and numbers under one reading of Table 6."""
    out = []
    for claim in CLAIMS:
        checks = [(None if ok is None else bool(ok), d) for ok, d in claim.check(study, variant)]
        graded = [(ok, d) for ok, d in checks if ok is not None]
        out.append({"id": claim.id, "section": claim.section, "claim": claim.text,
                    "variant": variant, "verdict": _grade(graded),
                    "checks": [{"ok": None if ok is None else bool(ok), "detail": d}
                               for ok, d in checks]})
    return out


def report(results: list[dict]) -> str:
    """The claims as text, grouped by reading."""
    lines = []
    variant = None
    for r in results:
        if r["variant"] != variant:
            variant = r["variant"]
            counts = {k: sum(x["verdict"] == k for x in results if x["variant"] == variant)
                      for k in (HOLDS, PARTLY, FAILS)}
            lines.append(f"\n=== Table 6 reading: {variant} ===  " +
                         ", ".join(f"{k}: {n}" for k, n in counts.items()))
        lines.append(f"\n[{r['verdict']}] Sect. {r['section']} ({r['id']}): {r['claim']}")
        for c in r["checks"]:
            mark = {True: "+", False: "-", None: " "}[c["ok"]]
            lines.append(f"    {mark} {c['detail']}")
    return "\n".join(lines)
