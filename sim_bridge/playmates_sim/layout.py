"""Playground layouts: which objects stand where, and where each robot's home is.

A layout file (hw/playground.yaml, or any file of the same form such as the 24-object world of
the simulation study) lists objects with their id, colour, size, optional shape and floor
position, a diameter per size class, and each robot's home pose. It says nothing about sound:
which objects are sound-makers is a property of a *setting* (playmates_sim.settings), which the
nodes under test never read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from playmates_sim import SimError

#: The attribute values of docs/architecture.md (physical experiment and simulation study).
COLOURS = ("green", "pink", "blue", "orange")
SIZES = ("small", "medium", "large")
SHAPES = ("sphere", "cube")

#: Folders searched for a layout given by bare name ("playground" -> hw/playground.yaml).
ROOT = Path(__file__).resolve().parents[2]


def hw_dir() -> Path:
    """Return the folder of the hardware descriptions (hw/ of the source tree)."""
    return ROOT / "hw"


def worlds_dir() -> Path:
    """Return the folder of the settings and layouts of the simulated world."""
    return ROOT / "sim_bridge" / "worlds"


@dataclass(frozen=True)
class WorldObject:
    """One object on the floor: its attributes (what a robot can perceive) and where it is."""

    id: str
    colour: str
    size: str
    x: float
    y: float
    diameter: float
    shape: str = "sphere"

    @property
    def radius(self) -> float:
        return self.diameter / 2.0

    def attributes(self) -> dict[str, str]:
        """The perceivable features by attribute name (colour, size, shape)."""
        return {"colour": self.colour, "size": self.size, "shape": self.shape}


@dataclass(frozen=True)
class Pose:
    """A robot's pose on the floor: position in metres, yaw in radians (REP 103)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class Layout:
    """The objects and the robots' home poses of one playground."""

    objects: tuple[WorldObject, ...]
    homes: dict[str, Pose]
    source: str = "<memory>"
    sizes: dict[str, float] = field(default_factory=dict)

    def object(self, object_id: str) -> WorldObject:
        for obj in self.objects:
            if obj.id == object_id:
                return obj
        raise SimError(
            f"layout {self.source} has no object {object_id!r}; it has {', '.join(self.ids())}"
        )

    def ids(self) -> list[str]:
        return [obj.id for obj in self.objects]

    def vocabulary(self) -> dict[str, set[str]]:
        """Every attribute value present in the layout, by attribute."""
        vocab: dict[str, set[str]] = {"colour": set(), "size": set(), "shape": set()}
        for obj in self.objects:
            for name, value in obj.attributes().items():
                vocab[name].add(value)
        return vocab


def resolve(name_or_path: str | Path, folder: Path, kind: str) -> Path:
    """Find a file given by path or by bare name in ``folder``; a miss lists what exists."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") and path.exists():
        return path
    candidate = folder / f"{name_or_path}.yaml"
    if candidate.exists():
        return candidate
    if path.exists():
        return path
    known = sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []
    raise SimError(
        f"no {kind} {str(name_or_path)!r}: give a path to a YAML file or one of "
        f"{', '.join(known) or '(none found in ' + str(folder) + ')'}"
    )


def read_yaml(path: Path, kind: str) -> dict[str, Any]:
    """Load a YAML mapping; a parse error or a non-mapping names the file and the line."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise SimError(f"cannot read {kind} {path}: {exc.strerror}") from exc
    except UnicodeDecodeError as exc:
        raise SimError(f"{kind} {path} is not a text file ({exc})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SimError(f"{kind} {path} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise SimError(f"{kind} {path} must be a mapping at the top level, got {type(data).__name__}")
    return data


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SimError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _pair(value: Any, where: str, n: int) -> list[float]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise SimError(f"{where} must be a list of {n} numbers, got {value!r}")
    return [_number(v, f"{where}[{i}]") for i, v in enumerate(value)]


def parse_layout(data: dict[str, Any], source: str = "<memory>") -> Layout:
    """Validate a layout mapping and build the Layout; errors name the file and the key."""
    unknown = set(map(str, data)) - {"objects", "sizes", "robots", "description"}
    if unknown:
        raise SimError(f"{source} has unknown keys {sorted(unknown)}; allowed: description, objects, robots, sizes")
    sizes_raw = data.get("sizes", {"small": 0.06, "medium": 0.09, "large": 0.12})
    if not isinstance(sizes_raw, dict):
        raise SimError(f"{source}: 'sizes' must map a size class to a diameter in metres")
    sizes: dict[str, float] = {}
    for size, diameter in sizes_raw.items():
        if size not in SIZES:
            raise SimError(f"{source}: sizes.{size} is not a size class; use one of {', '.join(SIZES)}")
        d = _number(diameter, f"{source}: sizes.{size}")
        if not 0.005 <= d <= 1.0:
            raise SimError(f"{source}: sizes.{size} = {d} m is not a plausible diameter (0.005..1 m)")
        sizes[size] = d

    raw_objects = data.get("objects")
    if not isinstance(raw_objects, list) or not raw_objects:
        raise SimError(f"{source}: 'objects' must be a non-empty list of objects")
    if len(raw_objects) > 64:
        raise SimError(f"{source}: {len(raw_objects)} objects; the world holds at most 64")
    objects: list[WorldObject] = []
    seen: set[str] = set()
    for i, raw in enumerate(raw_objects):
        where = f"{source}: objects[{i}]"
        if not isinstance(raw, dict):
            raise SimError(f"{where} must be a mapping with id, colour, size, position")
        unknown = set(raw) - {"id", "colour", "size", "shape", "position", "diameter"}
        if unknown:
            raise SimError(f"{where} has unknown keys {sorted(unknown)}; allowed: id, colour, size, shape, position, diameter")
        colour, size, shape = raw.get("colour"), raw.get("size"), raw.get("shape", "sphere")
        if colour not in COLOURS:
            raise SimError(f"{where}.colour = {colour!r}; use one of {', '.join(COLOURS)}")
        if size not in SIZES:
            raise SimError(f"{where}.size = {size!r}; use one of {', '.join(SIZES)}")
        if shape not in SHAPES:
            raise SimError(f"{where}.shape = {shape!r}; use one of {', '.join(SHAPES)}")
        default_id = f"{size}-{colour}" if "shape" not in raw else f"{size}-{colour}-{shape}"
        object_id = raw.get("id", default_id)
        if not isinstance(object_id, str) or not object_id:
            raise SimError(f"{where}.id must be a non-empty string")
        if object_id in seen:
            raise SimError(f"{where}.id {object_id!r} is used twice; ids must be unique")
        seen.add(object_id)
        x, y = _pair(raw.get("position"), f"{where}.position", 2)
        if "diameter" in raw:
            diameter = _number(raw["diameter"], f"{where}.diameter")
        elif size in sizes:
            diameter = sizes[size]
        else:
            raise SimError(f"{where}: no diameter for size {size!r}; add sizes.{size} or a diameter")
        objects.append(WorldObject(object_id, colour, size, x, y, diameter, shape))

    for a_i, a in enumerate(objects):
        for b in objects[a_i + 1 :]:
            gap = math.hypot(a.x - b.x, a.y - b.y) - a.radius - b.radius
            if gap < 0.0:
                raise SimError(f"{source}: objects {a.id} and {b.id} overlap by {-gap:.3f} m; move one")

    robots = data.get("robots")
    if not isinstance(robots, dict) or not robots:
        raise SimError(f"{source}: 'robots' must map each robot name to {{home: [x, y, yaw]}}")
    homes: dict[str, Pose] = {}
    for name, robot in robots.items():
        if not isinstance(robot, dict) or "home" not in robot:
            raise SimError(f"{source}: robots.{name} needs home: [x, y, yaw]")
        if set(robot) != {"home"}:
            raise SimError(f"{source}: robots.{name} has unknown keys {sorted(map(str, set(robot) - {'home'}))}; "
                           "a robot has home only")
        x, y, yaw = _pair(robot["home"], f"{source}: robots.{name}.home", 3)
        homes[str(name)] = Pose(x, y, yaw)
    return Layout(tuple(objects), homes, source, sizes)


def load_layout(name_or_path: str | Path = "playground") -> Layout:
    """Load a layout by path or by name (hw/<name>.yaml, then sim_bridge/worlds/<name>.yaml)."""
    try:
        path = resolve(name_or_path, hw_dir(), "layout")
    except SimError:
        path = resolve(name_or_path, worlds_dir(), "layout")
    return parse_layout(read_yaml(path, "layout"), str(path))
