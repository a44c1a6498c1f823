"""What each colour template takes in a recorded frame, and whether that looks like the room.

``check_frame`` runs the detector on a frame and, per template, reports the share of the frame
its box takes, the largest regions it takes (box, area, mean HSV), and the blobs that survive;
a template that takes much of the frame outside its blobs, or regions that do not become
blobs, is flagged with what to do (``playmates perception check``). ``overlay`` draws it: each template's pixels tinted
in its display colour, the blobs boxed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from playmates.perception.blobs import Blob, BlobDetector

#: A template taking more of the frame than this outside its blobs is lighting up the room.
LARGE_SHARE = 0.05


@dataclass(frozen=True)
class Region:
    """One connected region a template takes (full-resolution pixels)."""

    bbox: tuple[int, int, int, int]
    area: int
    hsv: tuple[int, int, int]  # mean hue (circular), saturation, value
    blob: bool  # whether a blob came of it


@dataclass
class TemplateReport:
    """What one template takes in the frame."""

    colour: str
    share: float  # of the frame's pixels
    regions: list[Region] = field(default_factory=list)
    blobs: list[Blob] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


def check_frame(detector: BlobDetector, image: np.ndarray, neck_tilt: float | None = None,
                regions: int = 5) -> list[TemplateReport]:
    """Per template (file order): share taken, the ``regions`` largest regions, blobs, warnings."""
    blobs = detector.detect(image, neck_tilt)
    hsv = detector.hsv(image)
    s = detector.settings.scale
    reports = []
    for name, template in detector.templates.colours.items():
        mask = detector.mask(hsv, name)
        share = cv2.countNonZero(mask) / mask.size
        mine = [b for b in blobs if b.colour == name]
        report = TemplateReport(name, share, blobs=mine)
        n, labels, stats, _c = cv2.connectedComponentsWithStats(mask, connectivity=8)
        order = np.argsort(-stats[1:, cv2.CC_STAT_AREA])[:regions] + 1 if n > 1 else []
        for i in order:
            x, y, w, h, a = (int(v) for v in stats[i])
            pix = hsv[labels == i]
            angle = pix[:, 0].astype(np.float64) * (np.pi / 90)
            hue = int(round(np.arctan2(np.sin(angle).mean(), np.cos(angle).mean()) * 90 / np.pi)) % 180
            box = (x * s, y * s, w * s, h * s)
            made = any(_overlap(box, b.bbox) > 0.3 for b in mine)
            report.regions.append(Region(box, a * s * s, (hue, int(pix[:, 1].mean()), int(pix[:, 2].mean())), made))
        # What the template takes outside its blobs' boxes is what it takes of the room.
        outside = mask.copy()
        for b in mine:
            x, y, w, h = (v // s for v in b.bbox)
            outside[y:y + h, x:x + w] = 0
        loose = cv2.countNonZero(outside) / mask.size
        if loose > LARGE_SHARE:
            report.warnings.append(
                f"{name} takes {100 * loose:.1f}% of the frame outside its blobs: a background of its hue (a table, a wall)? "
                f"Calibrate with a frame of that background: playmates perception calibrate --colour {name} "
                f"... --background FRAME")
        big = [r for r in report.regions if not r.blob and r.area >= template.area_min * 4
               * (image.shape[1] / detector.templates.reference_width) ** 2]
        if big:
            r = big[0]
            report.warnings.append(
                f"{name} takes a {r.bbox[2]}x{r.bbox[3]} px region at ({r.bbox[0]}, {r.bbox[1]}) (mean HSV "
                f"{r.hsv[0]}, {r.hsv[1]}, {r.hsv[2]}) that the detector rejects as not an object; fine if it is "
                "the background, but its pixels come close to the template")
        reports.append(report)
    return reports


def _overlap(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> float:
    ix = max(0, min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0]))
    iy = max(0, min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1]))
    return ix * iy / max(1, min(a[2] * a[3], b[2] * b[3]))


def overlay(detector: BlobDetector, image: np.ndarray, reports: list[TemplateReport]) -> np.ndarray:
    """The frame with each template's pixels tinted in its display colour and every blob boxed."""
    from playmates.perception.blobs import draw_blobs

    hsv = detector.hsv(image)
    out = image.astype(np.float32)
    for name, template in detector.templates.colours.items():
        mask = cv2.resize(detector.mask(hsv, name), (image.shape[1], image.shape[0]), interpolation=cv2.INTER_NEAREST) > 0
        out[mask] = 0.45 * out[mask] + 0.55 * np.asarray(template.display, np.float32)
    blobs = [b for r in reports for b in r.blobs]
    return draw_blobs(np.clip(out, 0, 255).astype(np.uint8), blobs, detector.templates)


def format_reports(reports: list[TemplateReport]) -> str:
    """The reports as text for a terminal."""
    lines = []
    for r in reports:
        lines.append(f"{r.colour}: takes {100 * r.share:.2f}% of the frame, {len(r.blobs)} blob(s)")
        for b in r.blobs:
            size = b.size_class or "-"
            lines.append(f"  blob   {size:6} at {b.centroid_x:6.1f},{b.centroid_y:6.1f}  box {b.bbox[2]}x{b.bbox[3]}  "
                         f"area {b.area}")
        for g in r.regions:
            if not g.blob:
                lines.append(f"  region {g.bbox[2]}x{g.bbox[3]} px at ({g.bbox[0]}, {g.bbox[1]}), area {g.area}, "
                             f"mean HSV {g.hsv[0]}, {g.hsv[1]}, {g.hsv[2]}: no blob")
        lines += [f"  warning: {w}" for w in r.warnings]
    return "\n".join(lines)


__all__ = ["LARGE_SHARE", "Region", "TemplateReport", "check_frame", "format_reports", "overlay"]
