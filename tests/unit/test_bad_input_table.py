"""docs/faults.md's table stays true: every row names tests that exist, every item of issue 13 has a row."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "faults.md"
STATUSES = ("fixed", "after the rclpy migration")
ISSUE_ITEMS = [str(n) for n in range(1, 12)]


def rows() -> list[dict[str, str]]:
    text = DOC.read_text(encoding="utf-8")
    body = text.split("<!-- faults-table: begin -->", 1)[1].split("<!-- faults-table: end -->", 1)[0]
    lines = [line for line in body.strip().splitlines() if line.startswith("|")]
    header = [cell.strip().lower() for cell in lines[0].strip("|").split("|")]
    assert header == ["item", "what was tried", "what the user sees", "status", "tests"], header
    out = []
    for line in lines[2:]:
        cells = [cell.strip() for cell in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        assert len(cells) == len(header), f"a row of docs/faults.md has {len(cells)} cells: {line[:80]}"
        out.append(dict(zip(header, cells)))
    return out


def _test_functions(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {node.name for node in ast.walk(tree) if isinstance(node, ast.FunctionDef) and node.name.startswith("test_")}


def test_every_row_has_a_status_and_its_tests_exist():
    table = rows()
    assert table, "docs/faults.md has no rows"
    for row in table:
        assert row["status"] in STATUSES, f"item {row['item']}: status {row['status']!r} is not one of {STATUSES}"
        assert row["what was tried"] and row["what the user sees"]
        specs = [s.strip() for s in row["tests"].split(",") if s.strip() and s.strip() != "-"]
        if row["status"] == "fixed":
            assert specs, f"item {row['item']} is fixed but names no test"
        for spec in specs:
            file, sep, name = spec.partition("::")
            assert sep, f"item {row['item']}: {spec!r} is not path::test_name"
            path = ROOT / file
            assert path.is_file(), f"item {row['item']}: {file} does not exist"
            assert name in _test_functions(path), f"item {row['item']}: {file} has no {name}"


def _subcommands() -> list[str]:
    """Every leaf subcommand of ``playmates`` (``demo``, ``bag record``, ...), from its parser."""
    import argparse

    from playmates.cli import build_parser

    out: list[str] = []

    def walk(parser: argparse.ArgumentParser, words: list[str]) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, [*words, name])
                return
        out.append(" ".join(words))

    walk(build_parser(), [])
    return out


def test_every_subcommand_has_a_bad_input_case_and_a_row():
    from test_bad_input_commands import CASES

    commands = _subcommands()
    assert "demo" in commands and "bag record" in commands and "experiment fig6" in commands
    missing = [c for c in commands if not CASES.get(c)]
    assert not missing, f"no bad-input case in tests/unit/test_bad_input_commands.py for: {', '.join(missing)}"
    rows_for = {row["item"] for row in rows() if row["item"].startswith("cli: ")}
    unlisted = sorted({c.split()[0] for c in commands} - {r[len("cli: "):] for r in rows_for})
    assert not unlisted, f"docs/faults.md has no 'cli: <command>' row for: {', '.join(unlisted)}"


def test_every_item_of_issue_13_has_a_row():
    items = {row["item"] for row in rows()}
    missing = [n for n in ISSUE_ITEMS if n not in items]
    assert not missing, f"docs/faults.md has no row for item(s) {', '.join(missing)} of issue 13"


@pytest.mark.parametrize("kind", ["hw robot YAML", "colours", "camera", "audio", "playground layout",
                                  "world setting", "graph description", "learner journal",
                                  "behaviour session file", "bag metadata"])
def test_every_config_file_kind_has_a_bad_input_row(kind):
    found = [row for row in rows() if row["item"] == f"file: {kind}"]
    assert found, f"docs/faults.md has no row 'file: {kind}'"
    assert all(row["tests"] not in ("", "-") for row in found), f"the 'file: {kind}' row names no test"
