"""The objects' known places and the robots' homes, read from the layout file (hw/playground.yaml).

The behaviour node needs only ids, perceivable features, floor positions and home poses. The
simulated world has a fuller parser (playmates_sim.layout), but the core on the robots must not
depend on the simulator, so this reads the same file for what the behaviour needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from playmates.behaviour import BehaviourError
from playmates.behaviour.signals import Pose2D

ROOT = Path(__file__).resolve().parents[3]


@dataclass(frozen=True)
class Place:
    """One object of the playground: what it looks like and where it stands."""

    id: str
    features: dict[str, str]  # perceivable: colour, size (and shape in the simulation study)
    x: float
    y: float

    def __hash__(self) -> int:
        return hash(self.id)


@dataclass(frozen=True)
class Playground:
    """The layout as the behaviour sees it."""

    places: tuple[Place, ...]
    homes: dict[str, Pose2D]
    source: str

    def place(self, object_id: str) -> Place:
        for place in self.places:
            if place.id == object_id:
                return place
        raise BehaviourError(
            f"layout {self.source} has no object {object_id!r}; it has {', '.join(p.id for p in self.places)}"
        )

    def home(self, robot: str) -> Pose2D:
        if robot not in self.homes:
            raise BehaviourError(
                f"layout {self.source} has no home for robot {robot!r}; add robots.{robot}.home: [x, y, yaw]"
            )
        return self.homes[robot]


#: The keys of a layout file and of one of its objects (``sizes`` and ``diameter`` are the world's).
LAYOUT_KEYS = ("objects", "sizes", "robots")
OBJECT_KEYS = ("id", "colour", "size", "shape", "position", "diameter")


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BehaviourError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def parse_playground(data: Any, source: str = "<memory>") -> Playground:
    """Validate a layout mapping; errors name the file and the key to fix."""
    if not isinstance(data, dict):
        raise BehaviourError(f"layout {source} must be a mapping with 'objects' and 'robots'")
    unknown = sorted(str(k) for k in data if k not in LAYOUT_KEYS)
    if unknown:
        raise BehaviourError(f"layout {source}: unknown key(s) {', '.join(unknown)}; a layout has "
                             f"{', '.join(LAYOUT_KEYS)}")
    objects = data.get("objects")
    if not isinstance(objects, list) or not objects:
        raise BehaviourError(f"layout {source}: 'objects' must be a non-empty list")
    places: list[Place] = []
    for i, raw in enumerate(objects):
        where = f"layout {source}: objects[{i}]"
        if not isinstance(raw, dict):
            raise BehaviourError(f"{where} must be a mapping with id, colour, size, position")
        unknown = sorted(str(k) for k in raw if k not in OBJECT_KEYS)
        if unknown:
            raise BehaviourError(f"{where} has unknown key(s) {', '.join(unknown)}; an object has "
                                 f"{', '.join(OBJECT_KEYS)}")
        features = {k: raw[k] for k in ("colour", "size", "shape") if k in raw}
        if not {"colour", "size"} <= set(features) or not all(isinstance(v, str) for v in features.values()):
            raise BehaviourError(f"{where} needs string 'colour' and 'size'")
        object_id = raw.get("id") or "-".join(features[k] for k in ("size", "colour", "shape") if k in features)
        if not isinstance(object_id, str):
            raise BehaviourError(f"{where}.id must be text, got {object_id!r}")
        position = raw.get("position")
        if not isinstance(position, (list, tuple)) or len(position) != 2:
            raise BehaviourError(f"{where}.position must be [x, y] in metres, got {position!r}")
        if any(p.id == object_id for p in places):
            raise BehaviourError(f"{where}: object id {object_id!r} is used twice")
        places.append(Place(str(object_id), features, _number(position[0], f"{where}.position[0]"),
                            _number(position[1], f"{where}.position[1]")))
    robots = data.get("robots")
    if not isinstance(robots, dict) or not robots:
        raise BehaviourError(f"layout {source}: 'robots' must map robot names to {{home: [x, y, yaw]}}")
    homes: dict[str, Pose2D] = {}
    for name, robot in robots.items():
        if isinstance(robot, dict) and set(robot) - {"home"}:
            raise BehaviourError(f"layout {source}: robots.{name} has unknown key(s) "
                                 f"{', '.join(sorted(map(str, set(robot) - {'home'})))}; a robot has home")
        home = robot.get("home") if isinstance(robot, dict) else None
        if not isinstance(home, (list, tuple)) or len(home) != 3:
            raise BehaviourError(f"layout {source}: robots.{name}.home must be [x, y, yaw], got {home!r}")
        homes[str(name)] = Pose2D(*(_number(v, f"layout {source}: robots.{name}.home") for v in home))
    return Playground(tuple(places), homes, source)


def load_playground(name_or_path: str | Path = "playground") -> Playground:
    """Load a layout by path, or by bare name from hw/ ("playground" -> hw/playground.yaml)."""
    path = Path(name_or_path)
    if not path.exists():
        candidate = ROOT / "hw" / f"{name_or_path}.yaml"
        if not candidate.exists():
            raise BehaviourError(
                f"no layout {str(name_or_path)!r}: give the path of a layout YAML file or a name in {ROOT / 'hw'}"
            )
        path = candidate
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise BehaviourError(f"cannot read layout {path}: {exc.strerror}") from exc
    except UnicodeDecodeError as exc:
        raise BehaviourError(f"layout {path} is not a text file ({exc})") from None
    except yaml.YAMLError as exc:
        raise BehaviourError(f"layout {path} is not valid YAML: {exc}") from exc
    return parse_playground(data, str(path))
