"""Settings of the simulated world: the hidden sound-making truth of one learning problem.

A setting file (sim_bridge/worlds/<name>.yaml) names a layout and says which of its objects are
sound-makers and which executed actions make a sound-maker sound, in the attribute and
parameter words of docs/architecture.md::

    description: "Act.: 50%, Obj.: 50% (Sect. 6.2)"
    layout: playground               # hw/playground.yaml, or a path
    sound_makers: {size: small}      # a condition, a list of them (any of), 'all' or 'none'
    sounding_actions:                # the same over action_type, distance, speed, width
      - {action_type: poke}
    actions:                         # optional: nominal values when they differ from hw/<robot>.yaml
      speed: {very-slow: 0.5, slow: 1.5, fast: 3.5, very-fast: 6.0}

Values are checked against the known vocabularies so that a typo (the paper's own
"every-slow") fails at load time rather than silently never sounding. Only the simulated world
reads these files; no node under test does.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from playmates_sim import SimError
from playmates_sim.layout import COLOURS, SHAPES, SIZES, Layout, load_layout, read_yaml, resolve, worlds_dir
from playmates_sim.outcomes import ACTION_PARAMETERS, DEFAULT_NOMINALS, ActionTable, Environment, Rule

SETTING_KEYS = {"description", "layout", "sound_makers", "sounding_actions", "actions"}


@dataclass(frozen=True)
class Setting:
    """A loaded setting: its layout and the environment (sound-makers + sounding rule)."""

    name: str
    description: str
    layout: Layout
    environment: Environment
    source: str


def _check_rule_words(rule: Rule, allowed: dict[str, set[str]], where: str) -> None:
    for cond in rule.conditions:
        for key, value in cond.values():
            if key not in allowed:
                raise SimError(f"{where}: unknown key {key!r}; use {', '.join(sorted(allowed))}")
            if value not in allowed[key]:
                raise SimError(
                    f"{where}: {key} value {value!r} is not known; use one of {', '.join(sorted(allowed[key]))}"
                )


def parse_setting(
    data: dict[str, Any],
    source: str = "<memory>",
    name: str = "",
    table: ActionTable | None = None,
    layout: Layout | None = None,
) -> Setting:
    """Validate a setting mapping. ``table`` is the robot's action table (hw/<robot>.yaml)."""
    unknown = set(data) - SETTING_KEYS
    if unknown:
        raise SimError(f"setting {source} has unknown keys {sorted(unknown)}; allowed: {', '.join(sorted(SETTING_KEYS))}")
    for key in ("sound_makers", "sounding_actions"):
        if key not in data:
            raise SimError(f"setting {source} has no {key!r}; add it ('all', 'none' or conditions)")
    if layout is None:
        name_of_layout = data.get("layout", "playground")
        if not isinstance(name_of_layout, str) or not name_of_layout:
            raise SimError(f"setting {source}: 'layout' must name a layout file, got {name_of_layout!r}")
        layout = load_layout(name_of_layout)

    nominals = {k: dict(v) for k, v in (table_nominals(table) if table else DEFAULT_NOMINALS).items()}
    override = data.get("actions", {})
    if not isinstance(override, dict):
        raise SimError(f"setting {source}: 'actions' must map distance/speed/width to nominal values")
    for key, values in override.items():
        if key not in nominals or not isinstance(values, dict):
            raise SimError(f"setting {source}: actions.{key} must be one of distance, speed, width mapping values to numbers")
        nominals[key] = dict(values)
    table = ActionTable.from_nominals(nominals, f"setting {source}")

    makers_rule = Rule.parse(data["sound_makers"], f"setting {source}: sound_makers")
    object_words = {
        "colour": set(COLOURS),
        "size": set(SIZES),
        "shape": set(SHAPES),
        "id": set(layout.ids()),
    }
    _check_rule_words(makers_rule, object_words, f"setting {source}: sound_makers")
    makers = frozenset(
        obj.id for obj in layout.objects if makers_rule.matches({**obj.attributes(), "id": obj.id})
    )

    actions_rule = Rule.parse(data["sounding_actions"], f"setting {source}: sounding_actions")
    action_words = {
        "action_type": set(ACTION_PARAMETERS),
        "distance": set(table.distance.values),
        "speed": set(table.speed.values),
        "width": set(table.width.values),
    }
    _check_rule_words(actions_rule, action_words, f"setting {source}: sounding_actions")
    environment = Environment(makers, actions_rule, table)
    return Setting(name or Path(source).stem, str(data.get("description", "")), layout, environment, source)


def table_nominals(table: ActionTable) -> dict[str, dict[str, float]]:
    return {
        b.name: dict(zip(b.values, b.nominals)) for b in (table.distance, table.speed, table.width)
    }


def load_setting(
    name_or_path: str | Path, table: ActionTable | None = None, layout: Layout | None = None
) -> Setting:
    """Load a setting by name (sim_bridge/worlds/<name>.yaml) or path."""
    path = resolve(name_or_path, worlds_dir(), "setting")
    return parse_setting(read_yaml(path, "setting"), str(path), path.stem, table, layout)


def list_settings() -> list[tuple[str, str]]:
    """(name, description) of every setting file shipped in sim_bridge/worlds/."""
    out = []
    for path in sorted(worlds_dir().glob("*.yaml")):
        try:
            data = read_yaml(path, "setting")
        except SimError:
            continue
        if "sound_makers" in data:
            out.append((path.stem, str(data.get("description", ""))))
    return out
