"""Figures laid out like the paper's (matplotlib, Agg backend, PNG).

Panels (a) / (b) are the object sweep (sound-maker %, actions at 25%) and the action sweep
(sound-producing action %, objects at 25%), frequent to rare from left to right. In Figs. 6-8
each graph compares a blind strategy with its goal-based version, with the paper's t-test
marks (* p < 0.05, ** p < 0.005) above each environment and the one-way ANOVA F in the legend.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from playmates.domain import STUDY_PERCENTAGES  # noqa: E402
from playmates.experiments import suite  # noqa: E402
from playmates.experiments.stats import PAIRS  # noqa: E402
from playmates.learner import LABELS as CLF_LABELS  # noqa: E402
from playmates.partner import LABELS as PARTNER_LABELS  # noqa: E402
from playmates.strategies import LABELS, NON_SOCIAL, SOCIAL, STRATEGIES  # noqa: E402
from playmates.switching import LABELS as SWITCH_LABELS  # noqa: E402
from playmates.switching import SWITCHERS  # noqa: E402

__all__ = ["FIGURES", "draw", "switching", "switching_gaps", "switching_choices"]

SWEEP_TITLE = {"objects": "(a) sound-maker objects (actions 25%)",
               "actions": "(b) sound-producing actions (objects 25%)"}
STYLE = {
    "random": ("tab:gray", "o"), "goal-directed": ("tab:orange", "s"),
    "novelty": ("tab:green", "^"), "systematic": ("black", "x"),
    "stimulus-enhancement": ("tab:blue", "o"), "emulation": ("tab:blue", "s"),
    "blind-mimicking": ("tab:red", "o"), "goal-mimicking": ("tab:red", "s"),
    "blind-imitation": ("tab:purple", "o"), "goal-imitation": ("tab:purple", "s"),
    "switch-stale": ("tab:olive", "D"), "switch-partner": ("tab:cyan", "P"),
    "switch-sides": ("black", "*"),
}
ROW_TITLE = {"fig6": "same-goal partner (Fig. 6)", "fig7": "different-goal partner (Fig. 7)",
             "fig8": "focused partner (Fig. 8)"}
X = list(range(len(STUDY_PERCENTAGES)))


def _line(ax, strategy, ys, dashed=False, label=None):
    color, marker = STYLE[strategy]
    goal = strategy in ("emulation", "goal-mimicking", "goal-imitation")
    ax.plot(X[: len(ys)], ys, marker=marker, color=color, linestyle="--" if (goal or dashed) else "-",
            label=label or LABELS[strategy])


def _axes(ax, ylabel="recall"):
    ax.set_xticks(X, STUDY_PERCENTAGES)
    ax.set_ylim(-0.02, 1.05)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _title(study, variant):
    return f"Table 6 reading: {variant}; {study.reps} repetitions, seed {study.seed}"


def fig3(study, variant):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, sweep in zip(axes, ("objects", "actions")):
        for s in NON_SOCIAL:
            _line(ax, s, study.sweep_means("fig3", sweep, s, variant))
        sys_r = [r["recall_mean"] for p in STUDY_PERCENTAGES for r in study.records
                 if r["experiment"] == "fig3" and r["strategy"] == "systematic"
                 and r["sweep"] == sweep and r["environment"] == p and r["variant"] == variant]
        if sys_r:
            _line(ax, "systematic", sys_r, dashed=True, label="Systematic (20-fold CV)")
        _axes(ax)
        ax.set_title(SWEEP_TITLE[sweep])
    axes[0].legend(loc="lower left", fontsize=8)
    fig.suptitle("Fig. 3: non-social strategies after 28 interactions. " + _title(study, variant),
                 fontsize=9)
    return fig


def fig4(study, variant):
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    for ax, (objs, acts) in zip(axes, suite.FIG4_ENVIRONMENTS):
        env = f"objects {objs}, actions {acts}"
        for s in NON_SOCIAL:
            xs, ys = study.curve("fig4", env, s, variant)
            color, marker = STYLE[s]
            ax.plot(xs, ys, marker=marker, color=color, label=LABELS[s], markersize=4)
        ax.set_title(f"sound-makers {objs}, sound actions {acts}", fontsize=9)
        ax.set_xlabel("interactions")
        ax.set_ylim(-0.02, 1.05)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("recall")
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 4: learning curves of the non-social strategies. " + _title(study, variant),
                 fontsize=9)
    return fig


def social_figure(study, variant, experiment):
    partner = suite.FIGURE_PARTNERS[experiment]
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), sharey=True)
    for row, sweep in enumerate(("objects", "actions")):
        for col, (blind, goal) in enumerate(PAIRS):
            ax = axes[row, col]
            for s in (blind, goal):
                an = [a for a in study.anova if a["experiment"] == experiment and a["sweep"] == sweep
                      and a["strategy"] == s and a["variant"] == variant]
                lab = LABELS[s] + (f"  F(5,{an[0]['df_within']})={an[0]['F']:.1f}" if an else "")
                _line(ax, s, study.sweep_means(experiment, sweep, s, variant), label=lab)
            for i, p in enumerate(STUDY_PERCENTAGES):
                tt = [t for t in study.ttests if t["experiment"] == experiment
                      and t["sweep"] == sweep and t["environment"] == p and t["blind"] == blind
                      and t["variant"] == variant]
                if tt and tt[0]["stars"]:
                    ax.annotate(tt[0]["stars"], (i, 1.0), ha="center", fontsize=10)
            _axes(ax)
            ax.legend(loc="lower left", fontsize=7)
            if row == 0:
                ax.set_title(f"{LABELS[blind]} vs {LABELS[goal]}", fontsize=9)
        axes[row, 0].set_ylabel(f"recall\n{SWEEP_TITLE[sweep]}", fontsize=8)
    who = "focused demonstration (objects in (a), actions in (b))" if partner == "focused" else \
        PARTNER_LABELS[partner] + " partner"
    fig.suptitle(f"Fig. {experiment[3:]}: social strategies, {who}. " + _title(study, variant),
                 fontsize=9)
    return fig


def fig9(study, variant):
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for s in NON_SOCIAL:
        _line(ax, s, study.sweep_means("fig9", "objects", s, variant, "accuracy"))
    _axes(ax, "accuracy")
    ax.set_xlabel("sound-maker objects (actions 25%)")
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("Fig. 9: accuracy of non-social strategies\n" + _title(study, variant), fontsize=8)
    return fig


def fig10(study, variant):
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharey=True)
    for ax, (metric, name) in zip(axes, (("recall", "(a) Recall rate"), ("accuracy", "(b) Accuracy"),
                                         ("correct_decision", "(c) Correct decisions"))):
        for s in SOCIAL:
            _line(ax, s, study.sweep_means("fig10", "objects", s, variant, metric))
        _axes(ax, metric.replace("_", " "))
        ax.set_title(name)
        ax.set_xlabel("sound-maker objects (actions 25%)")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Fig. 10: alternate metrics, same-goal partner. " + _title(study, variant),
                 fontsize=9)
    return fig


def fig11(study, variant):
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharey=True)
    for ax, clf in zip(axes, ("svm", "naive-bayes", "tree")):
        for s in SOCIAL:
            _line(ax, s, study.sweep_means("fig11", "objects", s, variant, classifier=clf))
        _axes(ax)
        ax.set_title(CLF_LABELS[clf])
        ax.set_xlabel("sound-maker objects (actions 25%)")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Fig. 11: classifiers, same-goal partner. " + _title(study, variant), fontsize=9)
    return fig


def fig12(study, variant):
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharey=True, sharex=True)
    objs, acts = suite.FIG12_ENVIRONMENT
    env = f"objects {objs}, actions {acts}"
    shades = ("black", "tab:blue", "tab:orange", "tab:red")
    for ax, s in zip(axes.ravel(), SOCIAL):
        for noise, color in zip(suite.NOISES, shades):
            xs, ys = study.curve("fig12", env, s, variant, noise)
            ax.plot(xs, ys, marker="o", markersize=3, color=color, label=f"noise {noise:.0%}")
        ax.set_title(LABELS[s], fontsize=9)
        ax.set_ylim(-0.02, 1.05)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("interactions")
    axes[0, 0].set_ylabel("recall")
    axes[1, 0].set_ylabel("recall")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Fig. 12: outcome noise, same-goal partner, sound-makers {objs}, sound actions "
                 f"{acts}. " + _title(study, variant), fontsize=9)
    return fig


def table8(study, variant):
    from playmates.domain import PHYSICAL_SETTINGS

    fig, ax = plt.subplots(figsize=(7, 4))
    names = list(PHYSICAL_SETTINGS)
    for k, s in enumerate(("stimulus-enhancement", "blind-mimicking")):
        ys = [study.mean("table8", None, n, s, variant, interactions=8) for n in names]
        ax.bar([i + 0.38 * k for i in range(len(names))], ys, width=0.36, label=LABELS[s],
               color=STYLE[s][0])
    ax.set_xticks([i + 0.19 for i in range(len(names))], names)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("recall after 8 interactions")
    ax.legend(fontsize=8)
    ax.set_title("Table 8 setting (physical world, goal-demonstrating partner)\n"
                 + _title(study, variant), fontsize=8)
    return fig


def _gap_rows(study, variant):
    return [r for r in study.switching if r["variant"] == variant]


def switching(study, variant):
    """Every switcher and every fixed strategy in the 36 cells; marks: t-test of each switcher
    against the best fixed strategy of the cell."""
    rows = _gap_rows(study, variant)
    fig, axes = plt.subplots(3, 2, figsize=(13, 11), sharey=True)
    for r, experiment in enumerate(suite.FIGURE_PARTNERS):
        for c, sweep in enumerate(("objects", "actions")):
            ax = axes[r, c]
            cells = [x for x in study.switching_cells() if x[0] == experiment and x[2] == sweep]
            for s in STRATEGIES:
                color, marker = STYLE[s]
                ys = [float(study.cell_values(cell, s, variant).mean()) for cell in cells]
                ax.plot(X, ys, marker=marker, color=color, alpha=0.35, linewidth=0.9,
                        markersize=3, linestyle="--" if s in ("emulation", "goal-mimicking",
                                                                "goal-imitation") else "-",
                        label=LABELS[s] if (r, c) == (0, 0) else None)
            best = [next(x["best_mean"] for x in rows if x["figure"] == experiment
                         and x["sweep"] == sweep and x["environment"] == p) for p in STUDY_PERCENTAGES]
            ax.plot(X, best, color="grey", linewidth=6, alpha=0.25, solid_capstyle="round",
                    label="best fixed (per cell)" if (r, c) == (0, 0) else None)
            for k, name in enumerate(SWITCHERS):
                color, marker = STYLE[name]
                mine = [x for p in STUDY_PERCENTAGES for x in rows if x["learner"] == name
                        and x["figure"] == experiment and x["sweep"] == sweep
                        and x["environment"] == p]
                ax.plot(X, [x["mean"] for x in mine], marker=marker, color=color, linewidth=2.2,
                        markersize=7, label=SWITCH_LABELS[name] if (r, c) == (0, 0) else None)
                for i, x in enumerate(mine):
                    if x["stars"]:
                        ax.annotate(("+" if x["gap"] > 0 else "-") + x["stars"],
                                    (i, 1.03 + 0.045 * k), ha="center", fontsize=8, color=color)
            _axes(ax)
            ax.set_ylim(-0.02, 1.17)
            if r == 0:
                ax.set_title(SWEEP_TITLE[sweep], fontsize=9)
        axes[r, 0].set_ylabel(f"recall after 28\n{ROW_TITLE[experiment]}", fontsize=8)
        axes[r, 1].set_ylabel("")
    fig.legend(loc="lower center", ncol=7, fontsize=7, frameon=False)
    fig.suptitle("Switching learners against every fixed strategy (marks: switcher vs the best "
                 "fixed strategy of the cell, t-test, * p < 0.05, ** p < 0.005, sign of the "
                 "difference). " + _title(study, variant), fontsize=8)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    return fig


def switching_gaps(study, variant):
    """The 36-cell table as heat maps: recall minus the best fixed strategy's, in points."""
    from matplotlib.colors import TwoSlopeNorm

    from playmates.experiments.stats import WITHIN, gap_summary

    rows = _gap_rows(study, variant)
    summary = gap_summary(rows)
    fig, axes = plt.subplots(1, len(SWITCHERS), figsize=(5.2 * len(SWITCHERS), 4.6))
    labels = [f"{e[3:]} {ROW_TITLE[e].split(' partner')[0]} {'(a)' if sw == 'objects' else '(b)'}"
              for e in suite.FIGURE_PARTNERS for sw in ("objects", "actions")]
    norm = TwoSlopeNorm(vmin=-50, vcenter=0, vmax=15)
    for ax, name in zip(axes, SWITCHERS):
        grid = [[next(100 * x["gap"] for x in rows if x["learner"] == name and x["figure"] == e
                      and x["sweep"] == sw and x["environment"] == p) for p in STUDY_PERCENTAGES]
                for e in suite.FIGURE_PARTNERS for sw in ("objects", "actions")]
        marks = [[next(x["stars"] for x in rows if x["learner"] == name and x["figure"] == e
                       and x["sweep"] == sw and x["environment"] == p) for p in STUDY_PERCENTAGES]
                 for e in suite.FIGURE_PARTNERS for sw in ("objects", "actions")]
        ax.imshow(grid, cmap="RdBu", norm=norm, aspect="auto")
        for i, line in enumerate(grid):
            for j, g in enumerate(line):
                bold = g >= -100 * WITHIN
                ax.text(j, i, f"{g:+.0f}{marks[i][j]}", ha="center", va="center", fontsize=7,
                        fontweight="bold" if bold else "normal")
        ax.set_xticks(range(len(STUDY_PERCENTAGES)), STUDY_PERCENTAGES)
        ax.set_yticks(range(len(labels)), labels if ax is axes[0] else [""] * len(labels),
                      fontsize=7)
        sm = summary[name]
        ax.set_title(f"{SWITCH_LABELS[name]}: within {100 * WITHIN:.0f} pp in "
                     f"{sm['within']}/{sm['cells']}, mean recall {sm['mean']:.2f}", fontsize=8)
    fig.suptitle("Gap to the best fixed strategy of each cell (recall points; bold: within "
                 f"{100 * WITHIN:.0f} pp; marks: t-test). Best fixed per cell averages "
                 f"{next(iter(summary.values()))['best_mean']:.2f}. "
                 + _title(study, variant), fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig


def switching_choices(study, variant):
    """Which strategy chose each interaction, share of repetitions, averaged over a partner's
    environments."""
    partners = (("fig6", "same-goal", None), ("fig7", "different-goal", None),
                ("fig8", "focused-objects", "objects"), ("fig8", "focused-actions", "actions"))
    fig, axes = plt.subplots(len(SWITCHERS), len(partners), figsize=(14, 8), sharex=True,
                             sharey=True)
    colors = {s: STYLE[s][0] for s in STRATEGIES}
    hatch = {s: "//" if s in ("emulation", "goal-mimicking", "goal-imitation") else None
             for s in STRATEGIES}
    for r, name in enumerate(SWITCHERS):
        for c, (experiment, partner, only) in enumerate(partners):
            ax = axes[r, c]
            cells = [x for x in study.switching_cells() if x[0] == experiment and x[1] == partner
                     and (only is None or x[2] == only)]
            total = sum(study.choices(cell, name, variant) for cell in cells)
            share = total / total.sum(axis=1, keepdims=True)
            xs = range(1, share.shape[0] + 1)
            used = [k for k in range(len(STRATEGIES)) if share[:, k].any()]
            polys = ax.stackplot(xs, *(share[:, k] for k in used),
                                 colors=[colors[STRATEGIES[k]] for k in used], alpha=0.8,
                                 labels=[LABELS[STRATEGIES[k]] for k in used])
            for poly, k in zip(polys, used):
                if hatch[STRATEGIES[k]]:
                    poly.set_hatch(hatch[STRATEGIES[k]])
            ax.set_ylim(0, 1)
            ax.set_xlim(1, share.shape[0])
            if r == 0:
                ax.set_title(PARTNER_LABELS[partner], fontsize=9)
            if c == 0:
                ax.set_ylabel(f"{SWITCH_LABELS[name]}\nshare of repetitions", fontsize=8)
            if r == len(SWITCHERS) - 1:
                ax.set_xlabel("interaction")
    handles = {}
    for ax in axes.ravel():
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=9, fontsize=7,
               frameon=False)
    fig.suptitle("The strategy that chose each interaction (averaged over the partner's "
                 "environments). " + _title(study, variant), fontsize=9)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    return fig


FIGURES = {"fig3": fig3, "fig4": fig4, "fig6": lambda s, v: social_figure(s, v, "fig6"),
           "fig7": lambda s, v: social_figure(s, v, "fig7"),
           "fig8": lambda s, v: social_figure(s, v, "fig8"), "fig9": fig9, "fig10": fig10,
           "fig11": fig11, "fig12": fig12, "table8": table8,
           "switching": lambda s, v: {"": switching(s, v), "-gaps": switching_gaps(s, v),
                                      "-choices": switching_choices(s, v)}}


def draw(study, out: Path) -> list[Path]:
    """Draw every figure of the study's experiments; ``figN.png`` for the Table 6 reading,
    ``figN-text.png`` for the text's reading."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name in study.experiments:
        if name not in FIGURES:
            continue
        for variant in study.variants:
            figs = FIGURES[name](study, variant)
            if not isinstance(figs, dict):
                figs = {"": figs}
                figs[""].tight_layout()
            for part, fig in figs.items():
                suffix = "" if variant == "table6" else f"-{variant}"
                path = out / f"{name}{part}{suffix}.png"
                fig.savefig(path, dpi=90)
                plt.close(fig)
                written.append(path)
    return written
