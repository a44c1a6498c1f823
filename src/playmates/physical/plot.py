"""Table 8 as a figure: the paper's recall beside the graph's, every run shown as a dot.

Strategies beyond the paper's two (a switcher, another of Table 6) get a bar of their own after
the paper's pairs, without a paper bar.
"""

from __future__ import annotations

import math
import statistics
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from playmates.physical import PAPER_TABLE8, ROW_LABELS, STRATEGIES  # noqa: E402
from playmates.switching import LABELS  # noqa: E402

COLOURS = {"stimulus-enhancement": "tab:orange", "blind-mimicking": "tab:blue"}
SHORT = {"stimulus-enhancement": "Stim. Enh.", "blind-mimicking": "B. Mimicking"}
EXTRA_COLOURS = ("tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")


def table8_figure(runs: list[dict[str, Any]], settings: list[str], path: Path,
                  extras: list[str] | None = None) -> Path:
    """Bars: paper (hatched) and graph mean per setting and strategy; dots: the graph's runs."""
    extras = [s for s in (extras or []) if s not in STRATEGIES]
    # Per setting: (strategy, is it the paper's bar), the paper's pairs first.
    bars = [(s, paper) for s in STRATEGIES for paper in (True, False)] + [(s, False) for s in extras]
    fig, ax = plt.subplots(figsize=(8.5 + 1.2 * len(extras), 3.8))
    width = 0.8 / len(bars)
    for i, setting in enumerate(settings):
        for j, (strategy, paper) in enumerate(bars):
            x = i + (j - (len(bars) - 1) / 2) * width
            colour = COLOURS.get(strategy) or EXTRA_COLOURS[extras.index(strategy) % len(EXTRA_COLOURS)]
            name = SHORT.get(strategy) or LABELS.get(strategy, strategy)
            if paper:
                ax.bar(x, PAPER_TABLE8[setting][strategy], width, color="white", edgecolor=colour,
                       hatch="///", label=f"{name}, paper" if i == 0 else None)
                continue
            recalls = [100 * r["recall"] for r in runs if r["setting"] == setting and r["strategy"] == strategy
                       and r.get("completed") and math.isfinite(r["recall"])]
            if recalls:
                ax.bar(x, statistics.fmean(recalls), width, color=colour,
                       label=f"{name}, graph" if i == 0 else None)
                # Side by side, so that runs with the same recall stay countable.
                xs = [x + (k - (len(recalls) - 1) / 2) * width / 6 for k in range(len(recalls))]
                ax.scatter(xs, sorted(recalls), s=10, color="black", zorder=3,
                           label="one run" if i == 0 and j == 1 else None)
                ax.text(x, 103, f"n={len(recalls)}", ha="center", fontsize=7)
    ax.set_xticks(range(len(settings)), [ROW_LABELS[s] for s in settings], fontsize=8)
    ax.set_ylim(0, 112)
    ax.set_ylabel("recall over the 72 test cases (%)")
    ax.set_title("Table 8: paper vs. the two-robot graph on simulated hardware", fontsize=10)
    ax.legend(fontsize=7, ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.12), frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
