"""Layouts and settings of the simulated world: the paper's counts, and clear errors."""

from __future__ import annotations

import pytest

from playmates_sim import SimError
from playmates_sim.layout import load_layout, parse_layout
from playmates_sim.outcomes import ActionTable, Bins
from playmates_sim.settings import list_settings, load_setting, parse_setting


def count_sounding_actions(setting) -> int:
    env = setting.environment
    return sum(env.sounding_actions.matches({"action_type": t, **p}) for t, p in env.all_actions())


def test_playground_has_the_four_objects_of_sect_6_and_both_homes():
    layout = load_layout("playground")
    assert sorted(layout.ids()) == ["large-green", "large-pink", "small-green", "small-pink"]
    assert {o.diameter for o in layout.objects} == {0.06, 0.12}
    assert set(layout.homes) == {"jimmy", "jenny"}


@pytest.mark.parametrize(
    ("name", "makers", "actions", "total"),
    [
        ("act50-obj50", 2, 9, 18),
        ("act50-obj25", 1, 9, 18),
        ("act3-obj50", 2, 1, 18),
        ("act3-obj25", 1, 1, 18),
    ],
)
def test_sect_6_2_settings_have_the_papers_fractions(name, makers, actions, total):
    setting = load_setting(name)
    assert len(setting.environment.sound_makers) == makers
    assert count_sounding_actions(setting) == actions
    assert len(setting.environment.all_actions()) == total


@pytest.mark.parametrize(
    ("name", "makers"),
    [("study-obj75", 18), ("study-obj50", 12), ("study-obj25", 6), ("study-obj17", 4), ("study-obj8", 2), ("study-obj4", 1)],
)
def test_table_2_sound_maker_counts(name, makers):
    setting = load_setting(name)
    assert len(setting.layout.objects) == 24
    assert len(setting.environment.sound_makers) == makers


@pytest.mark.parametrize(
    ("name", "actions"),
    [("study-act75", 18), ("study-act50", 12), ("study-act25", 6), ("study-act17", 4), ("study-act8", 2), ("study-act4", 1)],
)
def test_table_4_sounding_action_counts(name, actions):
    setting = load_setting(name)
    assert len(setting.environment.all_actions()) == 24
    assert count_sounding_actions(setting) == actions


def test_rule_needs_sound_maker_and_sounding_action():
    env = load_setting("act3-obj25").environment
    assert env.sounds("small-green", "grasp", {"distance": "close", "width": "small"})
    assert not env.sounds("small-pink", "grasp", {"distance": "close", "width": "small"})
    assert not env.sounds("small-green", "grasp", {"distance": "middle", "width": "small"})
    assert not env.sounds("small-green", "poke", {"distance": "close", "speed": "fast"})


def test_every_shipped_setting_loads():
    names = [n for n, _ in list_settings()]
    assert len(names) >= 17
    for name in names:
        load_setting(name)


def test_bins_are_halfway_between_nominals():
    table = ActionTable.default()
    assert table.distance.edges == pytest.approx((0.135, 0.205))
    assert table.speed.classify(1.99) == "slow"
    assert table.speed.classify(2.0) == "medium"
    assert table.speed.classify(4.6) == "fast"
    assert table.speed.classify(40.0) == "fast"
    assert table.width.classify(0.0) == "small"
    assert table.width.classify(0.1) == "medium"
    assert table.distance.classify(0.30) == "far"


def test_typo_in_a_rule_is_an_error_naming_the_value():
    with pytest.raises(SimError, match="every-slow"):
        parse_setting(
            {"sound_makers": "all", "sounding_actions": [{"action_type": "poke", "speed": {"not": "every-slow"}}]},
            "typo.yaml",
        )


def test_unknown_setting_lists_the_known_ones():
    with pytest.raises(SimError, match="act50-obj50"):
        load_setting("no-such-setting")


def test_bad_layouts_are_rejected_with_the_key():
    good = {"objects": [{"colour": "green", "size": "small", "position": [1, 0]}], "robots": {"jimmy": {"home": [0, 0, 0]}}}
    assert parse_layout(good).ids() == ["small-green"]
    with pytest.raises(SimError, match=r"objects\[0\].colour"):
        parse_layout({**good, "objects": [{"colour": "purple", "size": "small", "position": [1, 0]}]})
    with pytest.raises(SimError, match="overlap"):
        parse_layout({**good, "objects": [
            {"id": "a", "colour": "green", "size": "small", "position": [1, 0]},
            {"id": "b", "colour": "pink", "size": "small", "position": [1.01, 0]}]})
    with pytest.raises(SimError, match="position"):
        parse_layout({**good, "objects": [{"colour": "green", "size": "small", "position": [1]}]})
    with pytest.raises(SimError, match="home"):
        parse_layout({**good, "robots": {"jimmy": {}}})


def test_bins_reject_equal_nominals():
    with pytest.raises(SimError, match="distinct"):
        Bins.from_mapping("speed", {"slow": 1.0, "fast": 1.0})


def test_corrupt_setting_file_names_the_file(tmp_path):
    bad = tmp_path / "broken.yaml"
    bad.write_text("sound_makers: [unclosed\n")
    with pytest.raises(SimError, match="broken.yaml"):
        load_setting(bad)
