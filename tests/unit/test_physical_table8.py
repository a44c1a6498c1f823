"""Planning Table 8's sessions: repetition by repetition, and resuming an interrupted table."""

from __future__ import annotations

import json

import pytest

from playmates.physical.cli import completed_runs, plan
from playmates.session import SessionError

SETTINGS = ["act50-obj50", "act3-obj25"]
STRATEGIES = ["stimulus-enhancement", "blind-mimicking"]


def test_sessions_go_repetition_by_repetition_so_an_interrupted_table_is_balanced():
    cells = plan(SETTINGS, STRATEGIES, reps=3, seed=1, budget=8, done=[])
    assert len(cells) == 12
    first_four = cells[:4]
    assert {rep for _, _, rep in first_four} == {0}
    assert {(s, g) for s, g, _ in first_four} == {(s, g) for s in SETTINGS for g in STRATEGIES}
    assert [rep for _, _, rep in cells] == sorted(rep for _, _, rep in cells)


def test_resume_keeps_completed_runs_and_reruns_failed_and_other_budgets(tmp_path):
    runs = [
        {"setting": "act50-obj50", "strategy": "blind-mimicking", "seed": 1, "budget": 8, "completed": True, "recall": 1.0},
        {"setting": "act3-obj25", "strategy": "blind-mimicking", "seed": 2, "budget": 8, "completed": False},
        {"setting": "act3-obj25", "strategy": "stimulus-enhancement", "seed": 1, "budget": 4, "completed": True},
    ]
    path = tmp_path / "table8.json"
    path.write_text(json.dumps({"runs": runs}))
    kept = completed_runs(path)
    assert [(r["setting"], r["strategy"], r["seed"]) for r in kept] == [
        ("act50-obj50", "blind-mimicking", 1), ("act3-obj25", "stimulus-enhancement", 1)]
    cells = plan(SETTINGS, STRATEGIES, reps=2, seed=1, budget=8, done=kept)
    assert ("act50-obj50", "blind-mimicking", 0) not in cells           # done: kept
    assert ("act3-obj25", "blind-mimicking", 1) in cells                # failed: run again
    assert ("act3-obj25", "stimulus-enhancement", 0) in cells           # done with another budget
    assert len(cells) == 7


def test_a_mangled_table_is_refused_by_name(tmp_path):
    path = tmp_path / "table8.json"
    path.write_text('{"runs": [{"setting": "act50-obj50", "comple')
    with pytest.raises(SessionError, match="table8.json cannot be resumed from"):
        completed_runs(path)
    assert completed_runs(tmp_path / "absent.json") == []


def test_the_figure_is_drawn_from_completed_runs_only(tmp_path):
    from playmates.physical.plot import table8_figure

    runs = [{"setting": "act50-obj50", "strategy": "blind-mimicking", "completed": True, "recall": 0.8},
            {"setting": "act50-obj50", "strategy": "blind-mimicking", "completed": False, "recall": float("nan")},
            {"setting": "act3-obj25", "strategy": "stimulus-enhancement", "completed": True, "recall": 0.2}]
    path = table8_figure(runs, SETTINGS, tmp_path / "table8.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_a_switcher_is_an_extra_column_and_the_papers_columns_stay_as_they_were():
    from playmates.physical.cli import _table

    runs = [{"setting": "act50-obj50", "strategy": "blind-mimicking", "completed": True, "recall": 1.0},
            {"setting": "act50-obj50", "strategy": "switch-sides", "completed": True, "recall": 0.75},
            {"setting": "act50-obj50", "strategy": "switch-sides", "completed": True, "recall": 0.25}]
    paper_only = _table(runs, ["act50-obj50"], STRATEGIES).splitlines()
    both = _table(runs, ["act50-obj50"], [*STRATEGIES, "switch-sides"]).splitlines()
    assert both[0] == paper_only[0][:-1] + "| Switch: by sides (here) |"
    assert both[2].startswith(paper_only[2][:-1])
    assert both[2].endswith("| 50% (n=2) |")
    assert paper_only[2] == "| Act.:50%, Obj.:50% | 70% | n/a (n=0) | 100% | 100% (n=1) |"


def test_table8_takes_switchers_and_refuses_unknown_strategies(capsys):
    from playmates.cli import build_parser

    parser = build_parser("physical")
    args = parser.parse_args(["physical", "table8", "--strategies", "blind-mimicking", "switch-sides"])
    assert args.strategies == ["blind-mimicking", "switch-sides"]
    with pytest.raises(SystemExit):
        parser.parse_args(["physical", "table8", "--strategies", "switch-sometimes"])
    assert "switch-sides" in capsys.readouterr().err


def test_the_figure_has_a_bar_for_an_extra_strategy(tmp_path):
    from playmates.physical.plot import table8_figure

    runs = [{"setting": "act50-obj50", "strategy": "switch-sides", "completed": True, "recall": 0.5},
            {"setting": "act50-obj50", "strategy": "blind-mimicking", "completed": True, "recall": 0.8}]
    plain = table8_figure(runs, SETTINGS, tmp_path / "plain.png")
    extra = table8_figure(runs, SETTINGS, tmp_path / "extra.png", ["switch-sides"])
    import matplotlib.image as mpimg

    assert mpimg.imread(extra).shape[1] > mpimg.imread(plain).shape[1], "the extra column widens the figure"
