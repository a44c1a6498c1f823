"""Colour templates as data: per colour an HSV box, an area range and a display colour.

hw/colours.yaml holds them (its header explains the colour space), with the detector's settings
(``detector:``) and white balance (``white_balance:``, playmates.perception.settings) of the
room they were made for. ``load_templates`` reads and validates the file and names the colour,
the field and the fix when something is wrong; the blob_detector node turns every template
field into a run-time parameter (``PARAMETER_FIELDS``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from playmates.perception import PerceptionError, hw_path
from playmates.perception.settings import (
    DetectorSettings,
    WhiteBalance,
    detector_settings_from_mapping,
    white_balance_from_mapping,
)

#: Upper bounds of OpenCV's 8-bit HSV channels.
HUE_MAX = 179
CHANNEL_MAX = 255

#: Template fields exposed as scalar parameters ("<colour>.<field>"), with their bounds.
PARAMETER_FIELDS: dict[str, tuple[int, int]] = {
    "hue_min": (0, HUE_MAX),
    "hue_max": (0, HUE_MAX),
    "saturation_min": (0, CHANNEL_MAX),
    "saturation_max": (0, CHANNEL_MAX),
    "value_min": (0, CHANNEL_MAX),
    "value_max": (0, CHANNEL_MAX),
    "area_min": (1, 10**8),
    "area_max": (1, 10**8),
    "saturation_core": (0, CHANNEL_MAX),
}


@dataclass(frozen=True)
class ColourTemplate:
    """One colour: a box in HSV (hue may wrap through 0), an area range and a display colour."""

    name: str
    hue_min: int
    hue_max: int
    saturation_min: int
    saturation_max: int
    value_min: int
    value_max: int
    area_min: int
    area_max: int
    display: tuple[int, int, int] = (255, 255, 255)
    #: A blob's mean saturation must reach this (0: no test): a background of the object's hue
    #: whose most saturated pixels pass saturation_min still falls short of it as a whole.
    saturation_core: int = 0

    def __post_init__(self) -> None:
        where = f"colour template {self.name!r}"
        for param, (low, high) in PARAMETER_FIELDS.items():
            value = getattr(self, param)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise PerceptionError(f"{where}: {param} must be an integer, got {value!r}")
            if not low <= value <= high:
                raise PerceptionError(f"{where}: {param}={value} is outside {low}..{high}")
        for low, high in (("saturation_min", "saturation_max"), ("value_min", "value_max"),
                          ("area_min", "area_max")):
            if getattr(self, low) > getattr(self, high):
                raise PerceptionError(
                    f"{where}: {low}={getattr(self, low)} is above {high}={getattr(self, high)}; "
                    "swap them (only the hue range may wrap)")
        if len(self.display) != 3 or not all(0 <= int(c) <= 255 for c in self.display):
            raise PerceptionError(f"{where}: display must be three BGR values 0..255, got {self.display!r}")

    @property
    def wraps(self) -> bool:
        """True when the hue range runs through 0 (hue_min > hue_max), as red's does."""
        return self.hue_min > self.hue_max

    def bounds(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Return the (lower, upper) HSV bounds for cv2.inRange: two boxes when the hue wraps."""
        lo_sv = (self.saturation_min, self.value_min)
        hi_sv = (self.saturation_max, self.value_max)
        if self.wraps:
            spans = [(self.hue_min, HUE_MAX), (0, self.hue_max)]
        else:
            spans = [(self.hue_min, self.hue_max)]
        return [(np.array((h0, *lo_sv), np.uint8), np.array((h1, *hi_sv), np.uint8)) for h0, h1 in spans]

    def matches(self, hsv: np.ndarray) -> np.ndarray:
        """Return a boolean mask of the HSV pixels (..., 3) inside the template."""
        h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
        if self.wraps:
            hue_ok = (h >= self.hue_min) | (h <= self.hue_max)
        else:
            hue_ok = (h >= self.hue_min) & (h <= self.hue_max)
        return (hue_ok & (s >= self.saturation_min) & (s <= self.saturation_max)
                & (v >= self.value_min) & (v <= self.value_max))

    def with_values(self, **values: Any) -> ColourTemplate:
        """Return a copy with some fields changed (validated like a loaded one)."""
        unknown = set(values) - set(PARAMETER_FIELDS) - {"display"}
        if unknown:
            raise PerceptionError(
                f"colour template {self.name!r}: unknown field(s) {sorted(unknown)}; "
                f"known: {sorted(PARAMETER_FIELDS)}")
        return replace(self, **values)

    def to_yaml(self) -> dict[str, Any]:
        """Return the template in hw/colours.yaml's form."""
        data: dict[str, Any] = {
            "hue": [int(self.hue_min), int(self.hue_max)],
            "saturation": [int(self.saturation_min), int(self.saturation_max)],
            "value": [int(self.value_min), int(self.value_max)],
            "area": [int(self.area_min), int(self.area_max)],
        }
        if self.saturation_core:
            data["saturation_core"] = int(self.saturation_core)
        data["display"] = [int(c) for c in self.display]
        return data


@dataclass(frozen=True)
class Templates:
    """Every colour template of a file, the resolution their areas refer to, and the size classes."""

    colours: dict[str, ColourTemplate]
    reference_width: int = 640
    sizes: dict[str, float] | None = None
    detector: DetectorSettings = field(default_factory=DetectorSettings)
    white_balance: WhiteBalance = WhiteBalance()

    def __post_init__(self) -> None:
        if not self.colours:
            raise PerceptionError("colour templates: no colour defined; add one under 'colours:'")
        sizes = self.sizes or {}
        for name, diameter in sizes.items():
            if not (isinstance(diameter, (int, float)) and math.isfinite(diameter) and diameter > 0):
                raise PerceptionError(f"colour templates: size {name!r} must be a diameter > 0 in metres, got {diameter!r}")

    def replace_colour(self, template: ColourTemplate) -> Templates:
        """Return a copy with one colour added or replaced."""
        return replace(self, colours={**self.colours, template.name: template})

    def to_yaml(self) -> dict[str, Any]:
        """Return the templates in hw/colours.yaml's form."""
        data: dict[str, Any] = {"space": "hsv", "reference_width": self.reference_width}
        if self.sizes:
            data["sizes"] = dict(self.sizes)
        data["detector"] = self.detector.to_yaml()
        data["white_balance"] = self.white_balance.to_yaml()
        data["colours"] = {name: t.to_yaml() for name, t in self.colours.items()}
        return data


def _pair(path: Path, colour: str, field: str, value: Any) -> tuple[int, int]:
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        raise PerceptionError(
            f"{path}: colour {colour!r}: {field} must be a pair of integers [min, max], got {value!r}")
    return int(value[0]), int(value[1])


def template_from_mapping(name: str, entry: Mapping[str, Any], path: Path | str = "<templates>") -> ColourTemplate:
    """Build one template from its hw/colours.yaml entry, with errors that name file and field."""
    path = Path(path)
    if not isinstance(entry, Mapping):
        raise PerceptionError(f"{path}: colour {name!r} must be a mapping with hue, saturation, value, area")
    missing = [k for k in ("hue", "saturation", "value", "area") if k not in entry]
    if missing:
        raise PerceptionError(f"{path}: colour {name!r} lacks {', '.join(missing)}; see hw/colours.yaml for the form")
    unknown = set(entry) - {"hue", "saturation", "value", "area", "display", "saturation_core"}
    if unknown:
        raise PerceptionError(f"{path}: colour {name!r} has unknown field(s) {sorted(unknown)}")
    h = _pair(path, name, "hue", entry["hue"])
    s = _pair(path, name, "saturation", entry["saturation"])
    v = _pair(path, name, "value", entry["value"])
    a = _pair(path, name, "area", entry["area"])
    display = entry.get("display", [255, 255, 255])
    if (not isinstance(display, (list, tuple)) or len(display) != 3
            or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 255 for c in display)):
        raise PerceptionError(f"{path}: colour {name!r}: display must be [b, g, r], each 0..255, got {display!r}")
    core = entry.get("saturation_core", 0)
    if isinstance(core, bool) or not isinstance(core, int):
        raise PerceptionError(f"{path}: colour {name!r}: saturation_core must be an integer 0..255, got {core!r}")
    try:
        return ColourTemplate(name, h[0], h[1], s[0], s[1], v[0], v[1], a[0], a[1],
                              tuple(int(c) for c in display), core)  # type: ignore[arg-type]
    except PerceptionError as exc:
        raise PerceptionError(f"{path}: {exc}") from None


def templates_from_mapping(data: Any, path: Path | str = "<templates>") -> Templates:
    """Build and validate templates from the parsed content of a colours file."""
    path = Path(path)
    if not isinstance(data, Mapping):
        raise PerceptionError(f"{path}: expected a mapping with 'colours:'; is this a colours file?")
    known = ("space", "reference_width", "sizes", "detector", "white_balance", "colours")
    unknown = sorted(str(k) for k in data if k not in known)
    if unknown:
        raise PerceptionError(f"{path}: unknown key(s) {', '.join(unknown)}; a colours file has "
                              f"{', '.join(known)}")
    space = data.get("space", "hsv")
    if space != "hsv":
        raise PerceptionError(f"{path}: space {space!r} is not supported; use 'hsv'")
    colours = data.get("colours")
    if not isinstance(colours, Mapping) or not colours:
        raise PerceptionError(f"{path}: no 'colours:' mapping; add at least one colour template")
    width = data.get("reference_width", 640)
    if not isinstance(width, int) or width <= 0:
        raise PerceptionError(f"{path}: reference_width must be a positive integer (pixels), got {width!r}")
    sizes = data.get("sizes")
    if sizes is not None and not isinstance(sizes, Mapping):
        raise PerceptionError(f"{path}: sizes must map size class to diameter in metres")
    detector = detector_settings_from_mapping(data.get("detector"), path)
    white_balance = white_balance_from_mapping(data.get("white_balance"), path)
    try:
        return Templates({str(n): template_from_mapping(str(n), e, path) for n, e in colours.items()},
                         width, dict(sizes) if sizes else None, detector, white_balance)
    except PerceptionError as exc:
        text = str(exc)
        raise PerceptionError(text if text.startswith(str(path)) else f"{path}: {text}") from None


def load_templates(path: Path | str | None = None) -> Templates:
    """Read and validate a colours file (default hw/colours.yaml)."""
    path = Path(path) if path is not None else hw_path("colours.yaml")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise PerceptionError(f"{path}: colour templates file not found; pass the path of a colours.yaml "
                              "(the source tree has hw/colours.yaml)") from None
    except OSError as exc:
        raise PerceptionError(f"{path}: cannot read the colour templates: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise PerceptionError(f"{path}: not a text file ({exc}); is this a colours file?") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise PerceptionError(f"{path}: not valid YAML ({exc}); fix the file or recalibrate") from None
    return templates_from_mapping(data, path)


def save_templates(templates: Templates, path: Path | str) -> None:
    """Write templates to a colours file, keeping the comment block at the top of an existing one."""
    path = Path(path)
    header = "# Colour templates of the blob detector; hw/colours.yaml of the source tree explains the form.\n"
    if path.exists():
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
        kept = []
        for line in lines:
            if not line.startswith("#"):
                break
            kept.append(line)
        if kept:
            header = "".join(kept)
    body = yaml.safe_dump(templates.to_yaml(), sort_keys=False, default_flow_style=None)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(header + body, encoding="utf-8")
    # Replace in one step so an interrupted write never leaves a half file behind.
    tmp.replace(path)
