"""Colour calibration: a template from example images and the regions where the object is.

A user photographs the objects in their room's light and marks each one (a circle or a box, or
a mask image); ``calibrate`` takes the HSV pixels inside the marks and returns the template
that holds nearly all of them, plus how much of the rest of each image it would wrongly take.
Hue is an angle, so its range is found around the circular mean and may wrap through 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from playmates.perception import PerceptionError
from playmates.perception.templates import HUE_MAX, ColourTemplate


@dataclass(frozen=True)
class Sample:
    """One example image and the mask (bool, same size) of the object's pixels in it."""

    image: np.ndarray
    mask: np.ndarray
    name: str = ""


@dataclass(frozen=True)
class Calibration:
    """A derived template and how well it separates the marked pixels from the rest."""

    template: ColourTemplate
    pixels: int  # marked pixels used
    coverage: float  # share of marked pixels the template takes
    false_positive: float  # share of unmarked pixels it takes (lower is better)


def parse_region(spec: str, shape: tuple[int, ...]) -> np.ndarray:
    """A mask from "cx,cy,r" (circle), "x,y,w,h" (box) or "@mask.png" (non-zero = object)."""
    height, width = shape[:2]
    if spec.startswith("@"):
        path = Path(spec[1:])
        mask = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
        if mask is None:
            raise PerceptionError(f"mask {path}: cannot read it as an image")
        if mask.shape != (height, width):
            raise PerceptionError(f"mask {path} is {mask.shape[1]}x{mask.shape[0]}, the image {width}x{height}")
        return mask > 0
    try:
        numbers = [float(v) for v in spec.split(",")]
    except ValueError:
        raise PerceptionError(f"region {spec!r}: expected cx,cy,r or x,y,w,h (pixels) or @mask.png") from None
    mask = np.zeros((height, width), np.uint8)
    if len(numbers) == 3:
        cx, cy, r = numbers
        if r <= 0:
            raise PerceptionError(f"region {spec!r}: the radius must be > 0")
        cv2.circle(mask, (int(round(cx)), int(round(cy))), int(round(r)), 1, -1)
    elif len(numbers) == 4:
        x, y, w, h = (int(round(v)) for v in numbers)
        if w <= 0 or h <= 0:
            raise PerceptionError(f"region {spec!r}: width and height must be > 0")
        mask[max(y, 0):y + h, max(x, 0):x + w] = 1
    else:
        raise PerceptionError(f"region {spec!r}: expected 3 numbers (circle) or 4 (box), got {len(numbers)}")
    if not mask.any():
        raise PerceptionError(f"region {spec!r} lies outside the {width}x{height} image")
    return mask.astype(bool)


def load_sample(spec: str) -> Sample:
    """A sample from "IMAGE:REGION" (see ``parse_region``)."""
    path, sep, region = spec.rpartition(":")
    if not sep or not path:
        raise PerceptionError(f"sample {spec!r}: expected IMAGE:REGION, e.g. room.png:320,240,40")
    image = cv2.imread(path, cv2.IMREAD_COLOR)
    if image is None:
        raise PerceptionError(f"sample image {path}: missing or not an image OpenCV can read")
    return Sample(image, parse_region(region, image.shape), path)


def _hue_range(hue: np.ndarray, low_pct: float, high_pct: float, margin: int) -> tuple[int, int]:
    angle = hue.astype(np.float64) * (2 * math.pi / (HUE_MAX + 1))
    centre = math.atan2(np.sin(angle).mean(), np.cos(angle).mean()) * (HUE_MAX + 1) / (2 * math.pi)
    offset = (hue.astype(np.float64) - centre + 90) % 180 - 90
    lo = np.percentile(offset, low_pct) - margin
    hi = np.percentile(offset, high_pct) + margin
    if hi - lo >= HUE_MAX:
        raise PerceptionError("the marked pixels span every hue: mark the object only, not its surroundings")
    return int(math.floor(centre + lo)) % 180, int(math.ceil(centre + hi)) % 180


def calibrate(name: str, samples: list[Sample], base: ColourTemplate | None = None, hue_margin: int = 3,
              saturation_margin: int = 25, value_margin: int = 15, percentile: float = 1.0,
              display: tuple[int, int, int] | None = None) -> Calibration:
    """Derive the template for ``name`` from marked samples.

    The range keeps the central 100 - 2*percentile % of marked pixels plus a margin; the
    upper saturation and value bounds stay open (255) because a brighter room only raises
    them. Area bounds and display colour come from ``base`` when given.
    """
    if not samples:
        raise PerceptionError("calibration needs at least one sample (IMAGE:REGION)")
    inside, outside = [], []
    for s in samples:
        if s.mask.shape != s.image.shape[:2]:
            raise PerceptionError(f"sample {s.name}: the mask does not match the image size")
        hsv = cv2.cvtColor(s.image, cv2.COLOR_BGR2HSV)
        inside.append(hsv[s.mask])
        # A mark drawn a little inside the object's edge is normal: pixels near a mark count
        # neither way (a band half the mark's radius wide).
        band = max(3, int(0.5 * math.sqrt(s.mask.sum() / math.pi)))
        near = cv2.dilate(s.mask.view(np.uint8), cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * band + 1,) * 2))
        outside.append(hsv[near == 0])
    pix = np.concatenate(inside)
    if len(pix) < 20:
        raise PerceptionError(f"only {len(pix)} marked pixels: mark a larger part of the object")
    sat, val = pix[:, 1].astype(np.float64), pix[:, 2].astype(np.float64)
    if np.median(sat) < 40:
        raise PerceptionError(f"the marked pixels of {name!r} are nearly grey (median saturation {np.median(sat):.0f}): "
                              "a colour template cannot tell them from the floor; check the region")
    h_lo, h_hi = _hue_range(pix[:, 0], percentile, 100 - percentile, hue_margin)
    s_min = int(max(20, np.percentile(sat, percentile) - saturation_margin))
    v_min = int(max(10, np.percentile(val, percentile) - value_margin))
    if base is None:
        mean = np.median(pix, axis=0).astype(np.uint8).reshape(1, 1, 3)
        mean[..., 1:] = 230
        shown = tuple(int(c) for c in cv2.cvtColor(mean, cv2.COLOR_HSV2BGR)[0, 0])
        template = ColourTemplate(name, h_lo, h_hi, s_min, 255, v_min, 255, 40, 120000, display or shown)  # type: ignore[arg-type]
    else:
        template = base.with_values(hue_min=h_lo, hue_max=h_hi, saturation_min=s_min, saturation_max=255,
                                    value_min=v_min, value_max=255, **({"display": display} if display else {}))
    rest = np.concatenate(outside) if outside else np.zeros((0, 3), np.uint8)
    coverage = float(template.matches(pix).mean())
    false_positive = float(template.matches(rest).mean()) if len(rest) else 0.0
    return Calibration(template, int(len(pix)), coverage, false_positive)
