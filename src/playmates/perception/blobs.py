"""Colour blobs: template thresholding, connected components, fragment merging, size class.

The detector of Sect. 6.1. Per frame it converts to HSV once (hue and saturation hold up when
one side of the room is darker), thresholds each colour template with cv2.inRange, and finds
connected components with cv2.connectedComponentsWithStats. Work happens at half resolution
by default (``scale=2``): averaging 2x2 pixels halves the sensor noise and quarters the cost,
and the blobs are scaled back, so centroids stay within a pixel or two.

A sphere cut by an occluder (a pole, an arm) falls apart into fragments; fragments of one
colour are merged when the gap between them is small and the union is still round and full
(``_merge``), which keeps two separate objects of one colour apart. Each blob's bearing,
distance and physical diameter come from the camera model; the size class is the class whose
diameter is nearest the estimate (not the pixel area, which also depends on distance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from playmates.perception import PerceptionError
from playmates.perception.camera import CameraModel
from playmates.perception.templates import ColourTemplate, Templates


@dataclass(frozen=True)
class Blob:
    """One detected object: image measurements in full-resolution pixels plus floor estimates."""

    colour: str
    centroid_x: float
    centroid_y: float
    area: int
    bbox: tuple[int, int, int, int]  # x, y, width, height
    size_class: str = ""
    bearing: float = math.nan
    distance: float = math.nan
    diameter: float = math.nan
    fragments: int = 1


@dataclass
class _Fragment:
    area: float
    sx: float  # area-weighted centroid sums
    sy: float
    x0: int
    y0: int
    x1: int  # exclusive
    y1: int
    count: int = 1

    def gap(self, other: _Fragment) -> int:
        dx = max(other.x0 - self.x1, self.x0 - other.x1, 0)
        dy = max(other.y0 - self.y1, self.y0 - other.y1, 0)
        return max(dx, dy)

    def union(self, other: _Fragment) -> _Fragment:
        return _Fragment(self.area + other.area, self.sx + other.sx, self.sy + other.sy,
                         min(self.x0, other.x0), min(self.y0, other.y0),
                         max(self.x1, other.x1), max(self.y1, other.y1), self.count + other.count)


@dataclass
class DetectorSettings:
    """Tunables of the detector (all exposed as node parameters)."""

    scale: int = 2  # work at 1/scale resolution (1 = full)
    merge_gap: float = 0.6  # max gap between fragments, as a fraction of the larger fragment's extent
    merge_max_aspect: float = 1.45  # a merged blob must stay this round (long side / short side)
    merge_min_fill: float = 0.55  # and fill this much of the ellipse inscribed in its box
    size_tolerance: float = 1.6  # a size class fits when estimate/nominal is within this factor

    def __post_init__(self) -> None:
        if self.scale not in (1, 2, 4):
            raise PerceptionError(f"blob detector: scale must be 1, 2 or 4, got {self.scale!r}")
        if not self.merge_gap >= 0:
            raise PerceptionError(f"blob detector: merge_gap must be >= 0, got {self.merge_gap!r}")
        if not self.merge_max_aspect >= 1:
            raise PerceptionError(f"blob detector: merge_max_aspect must be >= 1, got {self.merge_max_aspect!r}")
        if not 0 <= self.merge_min_fill <= 1:
            raise PerceptionError(f"blob detector: merge_min_fill must be in 0..1, got {self.merge_min_fill!r}")
        if not self.size_tolerance > 1:
            raise PerceptionError(f"blob detector: size_tolerance must be > 1, got {self.size_tolerance!r}")


@dataclass
class BlobDetector:
    """Find the blobs of every colour template in BGR frames."""

    templates: Templates
    camera: CameraModel | None = None
    settings: DetectorSettings = field(default_factory=DetectorSettings)

    def __post_init__(self) -> None:
        self._bounds = {name: t.bounds() for name, t in self.templates.colours.items()}
        self._cameras: dict[tuple[int, int], CameraModel] = {}

    def set_template(self, template: ColourTemplate) -> None:
        """Add or replace one colour template (run-time recalibration)."""
        self.templates = self.templates.replace_colour(template)
        self._bounds[template.name] = template.bounds()

    def _camera_for(self, width: int, height: int) -> CameraModel | None:
        if self.camera is None:
            return None
        key = (width, height)
        if key not in self._cameras:
            self._cameras[key] = self.camera.scaled(width, height)
        return self._cameras[key]

    def hsv(self, image: np.ndarray) -> np.ndarray:
        """The HSV image the templates are applied to (at the working resolution)."""
        s = self.settings.scale
        if s > 1:
            image = cv2.resize(image, (image.shape[1] // s, image.shape[0] // s), interpolation=cv2.INTER_AREA)
        return cv2.cvtColor(image, cv2.COLOR_BGR2HSV)

    def mask(self, hsv: np.ndarray, colour: str) -> np.ndarray:
        """The 0/255 mask of one colour template on an HSV image."""
        bounds = self._bounds[colour]
        mask = cv2.inRange(hsv, *bounds[0])
        for lo, hi in bounds[1:]:
            mask |= cv2.inRange(hsv, lo, hi)
        return mask

    def detect(self, image: np.ndarray, neck_tilt: float | None = None) -> list[Blob]:
        """Return the blobs in a BGR8 frame, largest first per colour, colours in template order.

        ``neck_tilt`` (rad, positive down) enables bearing, distance and size class; without it
        (or without a camera model) those stay NaN/"".
        """
        if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
            shape = getattr(image, "shape", None)
            raise PerceptionError(f"blob detector: expected a BGR8 image (H, W, 3) uint8, got shape {shape} "
                                  f"dtype {getattr(image, 'dtype', type(image).__name__)}")
        height, width = image.shape[:2]
        s = self.settings.scale
        if height < 4 * s or width < 4 * s:
            raise PerceptionError(f"blob detector: image {width}x{height} is too small")
        hsv = self.hsv(image)
        area_scale = (width / self.templates.reference_width) ** 2
        camera = self._camera_for(width, height)
        blobs: list[Blob] = []
        for name, template in self.templates.colours.items():
            fragments = self._fragments(self.mask(hsv, name), template, area_scale)
            merged = self._merge(fragments)
            found = []
            for frag in merged:
                area = int(round(frag.area))
                if not template.area_min * area_scale <= area <= template.area_max * area_scale:
                    continue
                blob = Blob(name, frag.sx / frag.area, frag.sy / frag.area, area,
                            (frag.x0, frag.y0, frag.x1 - frag.x0, frag.y1 - frag.y0), fragments=frag.count)
                found.append(self._locate(blob, camera, neck_tilt))
            found.sort(key=lambda b: -b.area)
            blobs.extend(found)
        return blobs

    def _fragments(self, mask: np.ndarray, template: ColourTemplate, area_scale: float) -> list[_Fragment]:
        s = self.settings.scale
        # Label only the box around the mask's pixels: OpenCV's labelling costs about as much
        # on an empty full frame as on a busy one, and most of a frame matches no template.
        rx, ry, rw, rh = cv2.boundingRect(mask)
        if rw == 0 or rh == 0:
            return []
        n, _labels, stats, centroids = cv2.connectedComponentsWithStatsWithAlgorithm(
            mask[ry:ry + rh, rx:rx + rw], 8, cv2.CV_32S, cv2.CCL_GRANA)
        if n <= 1:
            return []
        stats[:, 0] += rx
        stats[:, 1] += ry
        centroids = centroids + (rx, ry)
        # Fragments smaller than a quarter of the smallest blob are speckle from sensor noise.
        keep_area = max(2.0, template.area_min * area_scale / (4 * s * s))
        areas = stats[1:, cv2.CC_STAT_AREA]
        keep = np.nonzero(areas >= keep_area)[0] + 1
        out = []
        # Centroids of the half-resolution grid map back with (c + 0.5) * s - 0.5.
        for i in keep:
            x, y, w, h, a = (int(v) for v in stats[i])
            a_full = float(a * s * s)
            cx = (centroids[i, 0] + 0.5) * s - 0.5
            cy = (centroids[i, 1] + 0.5) * s - 0.5
            out.append(_Fragment(a_full, cx * a_full, cy * a_full, x * s, y * s, (x + w) * s, (y + h) * s))
        return out

    def _merge(self, fragments: list[_Fragment]) -> list[_Fragment]:
        st = self.settings
        frags = sorted(fragments, key=lambda f: -f.area)
        merged = True
        while merged and len(frags) > 1:
            merged = False
            for i in range(len(frags)):
                for j in range(i + 1, len(frags)):
                    a, b = frags[i], frags[j]
                    extent = max(a.x1 - a.x0, a.y1 - a.y0, b.x1 - b.x0, b.y1 - b.y0)
                    if a.gap(b) > st.merge_gap * extent:
                        continue
                    u = a.union(b)
                    w, h = u.x1 - u.x0, u.y1 - u.y0
                    if max(w, h) > st.merge_max_aspect * min(w, h):
                        continue
                    if u.area < st.merge_min_fill * math.pi / 4 * w * h:
                        continue
                    frags[i] = u
                    del frags[j]
                    merged = True
                    break
                if merged:
                    break
        return frags

    def _locate(self, blob: Blob, camera: CameraModel | None, neck_tilt: float | None) -> Blob:
        if camera is None or neck_tilt is None or not math.isfinite(neck_tilt):
            return blob
        x, y, w, h = blob.bbox
        # The larger box side survives an occluder cutting the sphere from one direction.
        radius = max(w, h) / 2.0
        # The box centre, not the pixel centroid, is the sphere's image centre when a part is
        # hidden; use it when the blob is visibly cut (its box is not round).
        u, v = blob.centroid_x, blob.centroid_y
        if max(w, h) > 1.15 * min(w, h) or blob.fragments > 1:
            u, v = x + w / 2.0 - 0.5, y + h / 2.0 - 0.5
            # A box cut by the image border still has its far edge: rebuild the centre from it.
            if x <= 0 and w < h:
                u = x + w - radius - 0.5
            elif x + w >= camera.width and w < h:
                u = x + radius - 0.5
            if y <= 0 and h < w:
                v = y + h - radius - 0.5
            elif y + h >= camera.height and h < w:
                v = y + radius - 0.5
        found = camera.locate_sphere(u, v, radius, neck_tilt, choose=lambda d: self.size_class(d)[1])
        if found is None:
            return blob
        return replace(blob, size_class=self.size_class(found.diameter)[0], bearing=found.bearing,
                       distance=found.distance, diameter=found.diameter)

    def size_class(self, diameter: float) -> tuple[str, float | None]:
        """The size class whose nominal diameter is nearest ``diameter`` (in ratio), or ("", None)."""
        sizes = self.templates.sizes or {}
        if not sizes or not (math.isfinite(diameter) and diameter > 0):
            return "", None
        name, nominal = min(sizes.items(), key=lambda kv: abs(math.log(diameter / kv[1])))
        if abs(math.log(diameter / nominal)) > math.log(self.settings.size_tolerance):
            return "", None
        return name, nominal


def draw_blobs(image: np.ndarray, blobs: list[Blob], templates: Templates) -> np.ndarray:
    """Return a copy of a BGR frame with each blob's box, centroid and label drawn on it."""
    out = image.copy()
    for blob in blobs:
        template = templates.colours.get(blob.colour)
        colour = tuple(int(c) for c in template.display) if template else (255, 255, 255)
        x, y, w, h = blob.bbox
        cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), colour, 2)
        cv2.drawMarker(out, (int(round(blob.centroid_x)), int(round(blob.centroid_y))), colour,
                       cv2.MARKER_CROSS, 10, 2)
        label = f"{blob.size_class or '?'} {blob.colour}"
        if math.isfinite(blob.distance):
            label += f" {blob.distance:.2f}m {math.degrees(blob.bearing):+.0f}deg"
        org = (x, max(12, y - 5))
        cv2.putText(out, label, org, cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(out, label, org, cv2.FONT_HERSHEY_SIMPLEX, 0.45, colour, 1, cv2.LINE_AA)
    return out
