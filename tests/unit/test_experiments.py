"""The study runner: fast path == per-interaction reference, seeds, processes, CLI, claims."""

import json

import numpy as np
import pytest

from playmates.cli import main
from playmates.domain import DomainError
from playmates.experiments import claims, runner, suite
from playmates.experiments.core import Condition, run_condition
from playmates.experiments.reference import run_condition_reference
from playmates.experiments.study import Study

CONDITIONS = [
    Condition("novelty", "~17%", "25%", checkpoints=(4, 12)),
    Condition("goal-directed", "50%", "25%", variant="text", checkpoints=(12,)),
    Condition("goal-imitation", "~8%", "25%", partner="same-goal", noise=0.1, checkpoints=(10,),
              classifiers=("svm", "naive-bayes", "tree")),
    Condition("emulation", "25%", "~4%", partner="different-goal", variant="text",
              checkpoints=(10,)),
    Condition("blind-mimicking", "25%", "~4%", partner="focused-actions",
              partner_in_training=True, checkpoints=(10,)),
    Condition("stimulus-enhancement", domain="physical", setting="act3-obj25",
              partner="goal-only", checkpoints=(8,)),
    Condition("random", "75%", "25%", shared_distance=True, class_weight="balanced",
              checkpoints=(10,)),
]


def same(a, b):
    return (all(np.array_equal(a.metrics[c][m], b.metrics[c][m]) for c in a.metrics
                for m in a.metrics[c]) and np.array_equal(a.positives, b.positives))


@pytest.mark.parametrize("cond", CONDITIONS, ids=lambda c: f"{c.strategy}-{c.variant}")
def test_fast_path_equals_the_per_interaction_reference(cond):
    fast = run_condition(cond, 5, range(4))
    ref = run_condition_reference(cond, 5, range(4))  # through sklearn's SVC
    assert same(fast, ref)


def test_results_do_not_depend_on_processes_or_blocks():
    conds = [CONDITIONS[0], CONDITIONS[3]]
    one = runner.run(conds, 9, 6, processes=1, progress=False, block=2)
    two = runner.run(conds, 9, 6, processes=2, progress=False, block=6)
    assert all(same(one[c], two[c]) for c in conds)
    # and a prefix of repetitions is the same whatever the total
    part = run_condition(conds[0], 9, range(3))
    assert np.array_equal(part.metrics["svm"]["recall"], one[conds[0]].metrics["svm"]["recall"][:, :3])


def test_seed_changes_results():
    a = run_condition(CONDITIONS[0], 1, range(8)).metrics["svm"]["recall"]
    b = run_condition(CONDITIONS[0], 2, range(8)).metrics["svm"]["recall"]
    assert not np.array_equal(a, b)


def test_plan_shares_conditions_between_figures_and_readings():
    items = suite.items("fig3", ("table6", "text")) + suite.items("fig9", ("table6", "text"))
    conds = suite.plan(items)
    # 11 environments x (random, novelty, goal-directed x 2 readings)
    assert len(conds) == 11 * 4
    assert all(c.checkpoints == (28, suite.DOUBLED) for c in conds)


def test_bad_conditions_are_named():
    with pytest.raises(DomainError, match="needs a partner"):
        Condition("emulation")
    with pytest.raises(DomainError, match="checkpoints must increase"):
        Condition("random", checkpoints=(28, 4))
    with pytest.raises(DomainError, match="unknown experiment"):
        Study(("fig5",))


REQUIRED = {"experiment", "sweep", "environment", "strategy", "partner", "variant", "classifier",
            "interactions", "reps", "recall_mean", "recall_sd", "accuracy_mean",
            "correct_decision_mean"}


def test_cli_writes_figure_and_records(tmp_path, capsys):
    out = tmp_path / "res"
    assert main(["experiment", "fig7", "--reps", "3", "--out", str(out), "--processes", "1",
                 "--no-progress"]) == 0
    assert (out / "fig7.png").stat().st_size > 10_000
    data = json.loads((out / "results.json").read_text())
    recs = data["records"]
    assert len(recs) == 2 * 6 * 6  # sweeps x environments x social strategies
    assert REQUIRED <= set(recs[0])
    r = next(r for r in recs if r["sweep"] == "actions" and r["environment"] == "~8%"
             and r["strategy"] == "goal-mimicking")
    assert (r["partner"], r["reps"], r["interactions"], r["actions_percent"]) == \
        ("different-goal", 3, 28, "~8%")
    assert any(a["experiment"] == "fig7" for a in data["anova"])
    # a second experiment into the same folder keeps the first one's records
    assert main(["experiment", "table8", "--reps", "3", "--out", str(out), "--processes", "1",
                 "--no-progress"]) == 0
    data = json.loads((out / "results.json").read_text())
    assert {r["experiment"] for r in data["records"]} == {"fig7", "table8"}
    assert "Table 8" in capsys.readouterr().out


def test_cli_rejects_bad_arguments(capsys):
    with pytest.raises(SystemExit):
        main(["experiment", "fig6", "--reps", "0"])
    assert "at least 1" in capsys.readouterr().err


def test_claims_are_judged_under_both_readings():
    study = Study(suite.EXPERIMENTS, ("table6", "text"), reps=3, seed=2, processes=2,
                  progress=False).run()
    verdicts = [c for v in ("table6", "text") for c in claims.evaluate(study, v)]
    assert len(verdicts) == 2 * len(claims.CLAIMS)
    assert {v["verdict"] for v in verdicts} <= {"HOLDS", "PARTLY", "DOES NOT HOLD"}
    text = claims.report(verdicts)
    assert "Table 6 reading: text" in text and "Sect. 7.3" in text
    # the systematic set: 2 sweeps x 6 environments x 2 readings
    sys_recs = [r for r in study.records if r["strategy"] == "systematic"]
    assert len(sys_recs) == 2 * 2 * 6


def test_help_lists_every_experiment(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    assert all(name in text for name in (*suite.EXPERIMENTS, "table5", "ttests", "claims", "all"))


def test_switching_command_compares_every_switcher_with_every_fixed_strategy(tmp_path, capsys):
    from playmates.strategies import STRATEGIES
    from playmates.switching import SWITCHERS

    out = tmp_path / "results"
    assert main(["experiment", "switching", "--reps", "3", "--out", str(out), "--processes", "2",
                 "--no-progress"]) == 0
    for name in ("switching.png", "switching-gaps.png", "switching-choices.png", "fig8.png"):
        assert (out / name).stat().st_size > 10_000, name
    data = json.loads((out / "results.json").read_text())
    rows = data["switching"]
    assert len(rows) == 36 * len(SWITCHERS) and {r["learner"] for r in rows} == set(SWITCHERS)
    for r in rows:
        assert set(r["fixed_means"]) == set(STRATEGIES)
        assert r["best_mean"] == max(r["fixed_means"].values()) == r["fixed_means"][r["best_fixed"]]
        assert r["gap"] == pytest.approx(r["mean"] - r["best_mean"])
        assert r["within"] == (r["gap"] >= -0.05)
    switched = [r for r in data["records"] if r["experiment"] == "switching"]
    assert switched and all(sum(r["chosen"].values()) == pytest.approx(1.0) for r in switched)
    table = (out / "switching.md").read_text().splitlines()
    assert sum(line.startswith(("| fig6 ", "| fig7 ", "| fig8 ")) for line in table) == 36
    assert "within 5 pp" in capsys.readouterr().out
