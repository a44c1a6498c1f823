"""The blob detector's tunables and its white balance, as data (hw/colours.yaml ``detector:`` and ``white_balance:``).

``DetectorSettings`` are the geometric and cost knobs of playmates.perception.blobs (every one a
node parameter of blob_detector). ``WhiteBalance`` says whether each frame's colour cast is
corrected before the templates are applied: ``grey_world`` takes the mean of the frame's
well-exposed pixels (or of ``region``) to be the colour it had when the templates were made
(``reference``, written by calibration; grey when absent), ``patch`` does the same on a region
known to hold a neutral or known-colour patch. Both only change the balance of the channels,
never the frame's brightness. ``white_balance_gains`` computes the per-channel gains.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from playmates.perception import PerceptionError


@dataclass
class DetectorSettings:
    """Tunables of the blob detector (hw/colours.yaml ``detector:``; node parameters of blob_detector)."""

    scale: int = 2  # work at 1/scale resolution (1 = full)
    merge_gap: float = 1.0  # max gap between fragments, as a fraction of the larger fragment's extent
    merge_max_aspect: float = 1.45  # a merged blob must stay this round (long side / short side)
    merge_min_fill: float = 0.45  # and fill this much of the smallest circle around it
    whole_fill: float = 0.8  # a fragment filling this much of its smallest circle is a whole object
    min_fill: float = 0.4  # a blob filling less of its smallest circle is not an object (unless cut by the border)
    size_tolerance: float = 1.6  # a size class fits when estimate/nominal is within this factor
    speck_size: float = 0.4  # with a neck tilt: blobs smaller than this share of the smallest size class are dropped
    max_fragments: int = 12  # per colour, the largest fragments considered for merging (bounds the cost)
    coarse_above: float = 0.4  # a mask over this share of the frame is labelled on a 2x coarser grid
    opening: bool = True  # open each mask with a 3x3 square (cuts 1-2 px bridges and speckle)

    def __post_init__(self) -> None:
        if self.scale not in (1, 2, 4):
            raise PerceptionError(f"blob detector: scale must be 1, 2 or 4, got {self.scale!r}")
        if not self.merge_gap >= 0:
            raise PerceptionError(f"blob detector: merge_gap must be >= 0, got {self.merge_gap!r}")
        if not self.merge_max_aspect >= 1:
            raise PerceptionError(f"blob detector: merge_max_aspect must be >= 1, got {self.merge_max_aspect!r}")
        for name in ("merge_min_fill", "whole_fill", "min_fill", "coarse_above", "speck_size"):
            if not 0 <= getattr(self, name) <= 1:
                raise PerceptionError(f"blob detector: {name} must be in 0..1, got {getattr(self, name)!r}")
        if not self.size_tolerance > 1:
            raise PerceptionError(f"blob detector: size_tolerance must be > 1, got {self.size_tolerance!r}")
        if isinstance(self.max_fragments, bool) or not isinstance(self.max_fragments, int) or self.max_fragments < 1:
            raise PerceptionError(f"blob detector: max_fragments must be an integer >= 1, got {self.max_fragments!r}")

    def to_yaml(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def detector_settings_from_mapping(data: Any, path: Path | str = "<colours>") -> DetectorSettings:
    """Settings from a ``detector:`` mapping, naming unknown or mistyped keys."""
    if data is None:
        return DetectorSettings()
    if not isinstance(data, Mapping):
        raise PerceptionError(f"{path}: detector: must be a mapping of detector settings")
    known = {f.name: f for f in fields(DetectorSettings)}
    unknown = set(data) - set(known)
    if unknown:
        raise PerceptionError(f"{path}: unknown detector setting(s) {sorted(unknown)}; known: {sorted(known)}")
    values: dict[str, Any] = {}
    for name, value in data.items():
        if name == "opening":
            if not isinstance(value, bool):
                raise PerceptionError(f"{path}: detector.opening must be true or false, got {value!r}")
            values[name] = value
            continue
        want_int = name in ("scale", "max_fragments")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (want_int and not isinstance(value, int)):
            raise PerceptionError(f"{path}: detector.{name} must be {'an integer' if want_int else 'a number'}, got {value!r}")
        values[name] = int(value) if want_int else float(value)
    try:
        return DetectorSettings(**values)
    except PerceptionError as exc:
        raise PerceptionError(f"{path}: {exc}") from None


WHITE_BALANCE_MODES = ("none", "grey_world", "patch")


@dataclass(frozen=True)
class WhiteBalance:
    """Colour-cast correction before thresholding (see the module docstring)."""

    mode: str = "none"
    region: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)  # x, y, w, h as fractions of the frame
    reference: tuple[float, float, float] | None = None  # BGR mean the region had at calibration; None = grey
    max_gain: float = 2.0  # no channel is scaled by more than this (or less than its inverse)

    def __post_init__(self) -> None:
        if self.mode not in WHITE_BALANCE_MODES:
            raise PerceptionError(f"white_balance: mode {self.mode!r} is not one of {', '.join(WHITE_BALANCE_MODES)}")
        x, y, w, h = self.region
        if not (0 <= x < 1 and 0 <= y < 1 and 0 < w <= 1 - x + 1e-9 and 0 < h <= 1 - y + 1e-9):
            raise PerceptionError(f"white_balance: region {list(self.region)} must be x, y, w, h fractions inside the frame")
        if self.reference is not None and (len(self.reference) != 3 or not all(v > 0 for v in self.reference)):
            raise PerceptionError(f"white_balance: reference must be three BGR values > 0, got {self.reference!r}")
        if not self.max_gain >= 1:
            raise PerceptionError(f"white_balance: max_gain must be >= 1, got {self.max_gain!r}")

    @property
    def enabled(self) -> bool:
        return self.mode != "none"

    def to_yaml(self) -> dict[str, Any]:
        data: dict[str, Any] = {"mode": self.mode}
        if self.region != (0.0, 0.0, 1.0, 1.0):
            data["region"] = [float(v) for v in self.region]
        if self.reference is not None:
            data["reference"] = [round(float(v), 2) for v in self.reference]
        if self.max_gain != 2.0:
            data["max_gain"] = float(self.max_gain)
        return data


def white_balance_from_mapping(data: Any, path: Path | str = "<colours>") -> WhiteBalance:
    """A WhiteBalance from a ``white_balance:`` mapping (or a bare mode string)."""
    if data is None:
        return WhiteBalance()
    if isinstance(data, str):
        data = {"mode": data}
    if not isinstance(data, Mapping):
        raise PerceptionError(f"{path}: white_balance: must be a mode ({', '.join(WHITE_BALANCE_MODES)}) or a mapping")
    unknown = set(data) - {"mode", "region", "reference", "max_gain"}
    if unknown:
        raise PerceptionError(f"{path}: white_balance has unknown field(s) {sorted(unknown)}")
    try:
        region = tuple(float(v) for v in data.get("region", (0.0, 0.0, 1.0, 1.0)))
        reference = data.get("reference")
        reference = tuple(float(v) for v in reference) if reference is not None else None
        if len(region) != 4:
            raise ValueError
        return WhiteBalance(str(data.get("mode", "none")), region, reference,  # type: ignore[arg-type]
                            float(data.get("max_gain", 2.0)))
    except (TypeError, ValueError):
        raise PerceptionError(f"{path}: white_balance: region must be 4 numbers and reference 3") from None
    except PerceptionError as exc:
        raise PerceptionError(f"{path}: {exc}") from None


def region_mean(image: np.ndarray, region: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)) -> np.ndarray | None:
    """The BGR mean of the well-exposed pixels (no channel clipped, not dark) of a region; None if too few."""
    height, width = image.shape[:2]
    x, y, w, h = region
    x0, y0 = int(x * width), int(y * height)
    x1, y1 = max(x0 + 1, int(round((x + w) * width))), max(y0 + 1, int(round((y + h) * height)))
    pix = image[y0:y1, x0:x1].reshape(-1, 3)
    # A clipped channel has lost its share of the colour; a dark pixel is mostly noise.
    ok = (pix.max(axis=1) < 250) & (pix.max(axis=1) >= 20)
    if np.count_nonzero(ok) < max(16, 0.02 * len(pix)):
        return None
    return pix[ok].astype(np.float64).mean(axis=0)


def white_balance_gains(image: np.ndarray, wb: WhiteBalance) -> tuple[float, float, float]:
    """Per-channel (B, G, R) gains that give the region the reference's (or grey) balance, brightness kept."""
    if not wb.enabled:
        return (1.0, 1.0, 1.0)
    mean = region_mean(image, wb.region)
    if mean is None or not np.all(mean > 1.0):
        return (1.0, 1.0, 1.0)
    target = np.asarray(wb.reference if wb.reference is not None else (1.0, 1.0, 1.0), np.float64)
    target = target / target.mean()
    gains = target * mean.mean() / mean
    gains = np.clip(gains, 1.0 / wb.max_gain, wb.max_gain)
    if not np.all(np.isfinite(gains)):
        return (1.0, 1.0, 1.0)
    return (float(gains[0]), float(gains[1]), float(gains[2]))


def apply_gains(image: np.ndarray, gains: tuple[float, float, float]) -> np.ndarray:
    """The image with each channel scaled (saturating at 255); the image itself when the gains are 1."""
    if all(abs(g - 1.0) < 1e-3 for g in gains):
        return image
    import cv2

    ramp = np.arange(256, dtype=np.float64)
    lut = np.stack([np.clip(np.round(ramp * g), 0, 255) for g in gains], axis=-1).astype(np.uint8).reshape(256, 1, 3)
    return cv2.LUT(image, lut)


__all__ = ["DetectorSettings", "WHITE_BALANCE_MODES", "WhiteBalance", "apply_gains", "detector_settings_from_mapping",
           "region_mean", "white_balance_from_mapping", "white_balance_gains"]
