"""Table 8 as a figure: the paper's recall beside the graph's, every run shown as a dot."""

from __future__ import annotations

import math
import statistics
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from playmates.physical import PAPER_TABLE8, ROW_LABELS, STRATEGIES  # noqa: E402

COLOURS = {"stimulus-enhancement": "tab:orange", "blind-mimicking": "tab:blue"}
SHORT = {"stimulus-enhancement": "Stim. Enh.", "blind-mimicking": "B. Mimicking"}


def table8_figure(runs: list[dict[str, Any]], settings: list[str], path: Path) -> Path:
    """Bars: paper (hatched) and graph mean per setting and strategy; dots: the graph's runs."""
    fig, ax = plt.subplots(figsize=(8.5, 3.8))
    width = 0.2
    for i, setting in enumerate(settings):
        for j, strategy in enumerate(STRATEGIES):
            x0 = i + (j - 0.5) * 2 * width
            recalls = [100 * r["recall"] for r in runs if r["setting"] == setting and r["strategy"] == strategy
                       and r.get("completed") and math.isfinite(r["recall"])]
            colour = COLOURS[strategy]
            ax.bar(x0 - width / 2, PAPER_TABLE8[setting][strategy], width, color="white", edgecolor=colour,
                   hatch="///", label=f"{SHORT[strategy]}, paper" if i == 0 else None)
            if recalls:
                ax.bar(x0 + width / 2, statistics.fmean(recalls), width, color=colour,
                       label=f"{SHORT[strategy]}, graph" if i == 0 else None)
                # Side by side, so that runs with the same recall stay countable.
                xs = [x0 + width / 2 + (k - (len(recalls) - 1) / 2) * width / 6 for k in range(len(recalls))]
                ax.scatter(xs, sorted(recalls), s=10, color="black", zorder=3,
                           label="one run" if i == 0 and j == 0 else None)
                ax.text(x0 + width / 2, 103, f"n={len(recalls)}", ha="center", fontsize=7)
    ax.set_xticks(range(len(settings)), [ROW_LABELS[s] for s in settings], fontsize=8)
    ax.set_ylim(0, 112)
    ax.set_ylabel("recall over the 72 test cases (%)")
    ax.set_title("Table 8: paper vs. the two-robot graph on simulated hardware", fontsize=10)
    ax.legend(fontsize=7, ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.12), frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
