"""Colour blobs: template thresholding, connected components, fragment merging, size class.

The detector of Sect. 6.1. Per frame it shrinks the image (``scale=2`` by area averaging: half
the sensor noise, a quarter of the work; blobs are scaled back, so centroids stay within a pixel
or two), corrects its white balance when hw/colours.yaml asks for it
(playmates.perception.settings), converts it to HSV once (hue and saturation hold up when one
side of the room is darker), thresholds each colour template with cv2.inRange, and finds
connected components with cv2.connectedComponentsWithStats over the box that holds the mask's
pixels. When a template lights up a large share of the frame (a table of its hue) the mask is
labelled on a grid twice as coarse, and only the ``max_fragments`` largest components go on,
so the cost stays bounded whatever the template takes.

A template may ask that a blob's mean saturation reach ``saturation_core``: a wooden table or a
brown book whose most saturated pixels pass the template's saturation_min is, as a whole, less
saturated than a toy.

A sphere cut by an occluder (a pole, an arm) or by its own shadow falls apart into fragments.
Fragments of one colour are merged when the gap between them is small, the union is round
(``merge_max_aspect``) and fills the smallest circle around it (``merge_min_fill``), and they are
not both *whole*: a fragment that fills its own smallest circle (``whole_fill``) is an object by
itself, so two toys of one colour stay two blobs however close they are, as long as background
shows between them. Blobs more ragged than ``min_fill`` of their smallest circle are dropped
(noise, a stripe of table), unless cut by the image border. Each blob's bearing, distance and
physical diameter come from the camera model; the size class is the class whose diameter is
nearest the estimate (not the pixel area, which also depends on distance), and a blob smaller
than ``speck_size`` of the smallest class is a speck, not an object.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import cv2
import numpy as np

from playmates.perception import PerceptionError
from playmates.perception.camera import CameraModel
from playmates.perception.settings import DetectorSettings, apply_gains, white_balance_gains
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
    """A connected component (or a merge of several) in working-grid pixels."""

    area: float  # working pixels
    sx: float  # area-weighted centroid sums (working pixels)
    sy: float
    x0: int
    y0: int
    x1: int  # exclusive
    y1: int
    outline: np.ndarray | Callable[[], np.ndarray]  # outline points (N, 2) float32, working pixels, or how to get them
    saturation: float  # sum of the saturation of its pixels
    count: int = 1
    _circle: tuple[float, float, float] | None = None

    @property
    def points(self) -> np.ndarray:
        if callable(self.outline):
            self.outline = self.outline()  # traced only when a test needs the shape
        return self.outline

    @property
    def circle(self) -> tuple[float, float, float]:
        """The smallest circle (cx, cy, r) around the fragment's pixels."""
        if self._circle is None:
            (cx, cy), r = cv2.minEnclosingCircle(self.points)
            # Outline points are pixel centres: the pixels themselves reach half a pixel further.
            self._circle = (cx, cy, r + 0.5)
        return self._circle

    @property
    def fill(self) -> float:
        """Its area over that of its smallest circle (1 for a disc)."""
        r = self.circle[2]
        return self.area / (math.pi * r * r) if r > 0 else 0.0

    def gap(self, other: _Fragment) -> int:
        dx = max(other.x0 - self.x1, self.x0 - other.x1, 0)
        dy = max(other.y0 - self.y1, self.y0 - other.y1, 0)
        return max(dx, dy)

    def union(self, other: _Fragment) -> _Fragment:
        return _Fragment(self.area + other.area, self.sx + other.sx, self.sy + other.sy,
                         min(self.x0, other.x0), min(self.y0, other.y0),
                         max(self.x1, other.x1), max(self.y1, other.y1),
                         np.concatenate((self.points, other.points)), self.saturation + other.saturation,
                         self.count + other.count)


@dataclass(frozen=True)
class Coverage:
    """What one template took in a frame: its share of the frame, components and blobs (``BlobDetector.coverage``)."""

    colour: str
    fraction: float  # share of the frame's pixels in the template
    components: int  # connected components above the speckle size
    blobs: int
    coarse: bool  # labelled on the coarse grid because the mask was large


@dataclass
class BlobDetector:
    """Find the blobs of every colour template in BGR frames."""

    templates: Templates
    camera: CameraModel | None = None
    settings: DetectorSettings | None = None
    #: Per template, what it took in the last frame (for the check command and the node's warnings).
    coverage: dict[str, Coverage] = field(default_factory=dict, init=False)
    #: The white-balance gains (B, G, R) applied to the last frame.
    gains: tuple[float, float, float] = field(default=(1.0, 1.0, 1.0), init=False)

    def __post_init__(self) -> None:
        if self.settings is None:
            self.settings = replace(self.templates.detector)
        self._bounds = {name: t.bounds() for name, t in self.templates.colours.items()}
        self._cameras: dict[tuple[int, int], CameraModel] = {}
        self._kernel = np.ones((3, 3), np.uint8)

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

    def working_image(self, image: np.ndarray) -> np.ndarray:
        """The BGR frame at the working resolution, white-balanced as configured."""
        s = self.settings.scale
        if s > 1:
            image = cv2.resize(image, (image.shape[1] // s, image.shape[0] // s), interpolation=cv2.INTER_AREA)
        self.gains = white_balance_gains(image, self.templates.white_balance)
        return apply_gains(image, self.gains)

    def hsv(self, image: np.ndarray) -> np.ndarray:
        """The HSV image the templates are applied to (working resolution, white-balanced)."""
        return cv2.cvtColor(self.working_image(image), cv2.COLOR_BGR2HSV)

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
        self.coverage = {}
        work_w, work_h = hsv.shape[1], hsv.shape[0]
        smallest = min((self.templates.sizes or {"": 0.0}).values())
        for name, template in self.templates.colours.items():
            mask = self.mask(hsv, name)
            fragments, coverage = self._fragments(mask, hsv, template, area_scale)
            merged = self._merge(fragments)
            found = []
            for frag in merged:
                area = int(round(frag.area * s * s))
                if not template.area_min * area_scale <= area <= template.area_max * area_scale:
                    continue
                # Centroids of the working grid map back with (c + 0.5) * s - 0.5.
                cx = (frag.sx / frag.area + 0.5) * s - 0.5
                cy = (frag.sy / frag.area + 0.5) * s - 0.5
                box = (frag.x0 * s, frag.y0 * s, (frag.x1 - frag.x0) * s, (frag.y1 - frag.y0) * s)
                blob = self._locate(Blob(name, cx, cy, area, box, fragments=frag.count), camera, neck_tilt)
                if blob.diameter < smallest * self.settings.speck_size:
                    continue  # a speck: far smaller than any object could look, even half hidden
                border = frag.x0 <= 0 or frag.y0 <= 0 or frag.x1 >= work_w or frag.y1 >= work_h
                if not border and frag.fill < self.settings.min_fill:
                    continue  # ragged: noise, a stripe of table, an edge
                found.append(blob)
            found.sort(key=lambda b: -b.area)
            self.coverage[name] = Coverage(name, coverage.fraction, coverage.components, len(found), coverage.coarse)
            blobs.extend(found)
        return blobs

    def _fragments(self, mask: np.ndarray, hsv: np.ndarray, template: ColourTemplate,
                   area_scale: float) -> tuple[list[_Fragment], Coverage]:
        st = self.settings
        s = st.scale
        if st.opening and cv2.countNonZero(mask):
            # Cuts the thin bridges that blur and JPEG's halved chroma lay across a narrow gap
            # between two objects, and drops single-pixel speckle.
            mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, self._kernel)
        taken = cv2.countNonZero(mask)
        fraction = taken / mask.size
        if taken == 0:
            return [], Coverage(template.name, 0.0, 0, 0, False)
        # Fragments smaller than a quarter of the smallest blob are speckle from sensor noise.
        keep_area = max(2.0, template.area_min * area_scale / (4 * s * s))
        coarse = fraction > st.coarse_above
        frags, components, failed = self._label(mask, hsv, template, keep_area, coarse)
        if failed:
            # Components less saturated, as a whole, than the template's core, or not round and
            # partly below it: background of the object's hue (a wooden table) with perhaps an
            # object glued to it. What reaches the core saturation in them is kept; the rest was
            # background. One mask for all of them, labelled once.
            # Over the boxes' union only, with a margin so the opening sees the zeros around it.
            x0 = max(min(b[0] for b in failed) - 2, 0)
            y0 = max(min(b[1] for b in failed) - 2, 0)
            x1 = min(max(b[0] + b[2] for b in failed) + 2, mask.shape[1])
            y1 = min(max(b[1] + b[3] for b in failed) + 2, mask.shape[0])
            strict = np.zeros_like(mask)
            for rx, ry, rw, rh in failed:
                strict[ry:ry + rh, rx:rx + rw] = mask[ry:ry + rh, rx:rx + rw]
            window = strict[y0:y1, x0:x1]
            window &= cv2.inRange(hsv[y0:y1, x0:x1], (0, template.saturation_core, 0), (255, 255, 255))
            if st.opening:
                strict[y0:y1, x0:x1] = cv2.morphologyEx(window, cv2.MORPH_OPEN, self._kernel)
            more, n, _ = self._label(strict, hsv, template, keep_area, coarse=False, core=False)
            frags += more
            components += n
        return frags, Coverage(template.name, fraction, components, 0, coarse)

    def _label(self, mask: np.ndarray, hsv: np.ndarray, template: ColourTemplate, keep_area: float, coarse: bool,
               core: bool = True) -> tuple[list[_Fragment], int, list[tuple[int, int, int, int]]]:
        """Fragments of a mask, their count above speckle size, and the boxes of components that
        failed the core-saturation test (working pixels)."""
        st = self.settings
        # Label only the box around the mask's pixels: OpenCV's labelling costs about as much
        # on an empty full frame as on a busy one, and most of a frame matches no template.
        rx, ry, rw, rh = cv2.boundingRect(mask)
        if rw == 0 or rh == 0:
            return [], 0, []
        sub = mask[ry:ry + rh, rx:rx + rw]
        k = 2 if coarse and min(rw, rh) >= 8 else 1
        if k > 1:
            # A template that lights up much of the frame (a table of its hue): label a grid
            # twice as coarse, where a cell is set when half its pixels are.
            sub = cv2.threshold(cv2.resize(sub, (rw // 2, rh // 2), interpolation=cv2.INTER_AREA), 127, 255,
                                cv2.THRESH_BINARY)[1]
        n, labels, stats, centroids = cv2.connectedComponentsWithStatsWithAlgorithm(sub, 8, cv2.CV_32S, cv2.CCL_GRANA)
        if n <= 1:
            return [], 0, []
        areas = stats[1:, cv2.CC_STAT_AREA]
        keep = np.nonzero(areas >= keep_area / (k * k))[0] + 1
        components = len(keep)
        # A mask over a large share of the frame is a background of the template's hue: only its
        # few largest pieces (where an object would be glued to it) are worth the shape tests.
        most = st.max_fragments if k == 1 else max(1, st.max_fragments // 3)
        if len(keep) > most:
            keep = keep[np.argsort(-areas[keep - 1], kind="stable")[:most]]
        sat = None
        if template.saturation_core and len(keep):
            sat = hsv[ry:ry + rh, rx:rx + rw, 1]
            if k > 1:
                sat = cv2.resize(sat, (rw // 2, rh // 2), interpolation=cv2.INTER_AREA)
        out: list[_Fragment] = []
        failed: list[tuple[int, int, int, int]] = []
        for i in keep:
            x, y, w, h, a = (int(v) for v in stats[i])
            part = labels[y:y + h, x:x + w] == i
            saturation = low = 0.0
            if sat is not None:
                # The saturation of the component's own pixels (its box holds little else).
                values = sat[y:y + h, x:x + w][part]
                saturation = float(values.sum(dtype=np.int64))
                low = float(np.count_nonzero(values < template.saturation_core))
                if core and saturation / a < template.saturation_core:
                    failed.append((rx + x * k, ry + y * k, w * k, h * k))
                    continue

            def outline(part: np.ndarray = part, x: int = x, y: int = y) -> np.ndarray:
                contours, _ = cv2.findContours(part.view(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
                points = np.concatenate(contours).reshape(-1, 2).astype(np.float32)
                # Back to the working grid (a coarse cell is k x k pixels, its centre at (c + 0.5) k - 0.5).
                return ((points + (x, y) + 0.5) * k - 0.5 + (rx, ry)).astype(np.float32)

            area = float(a * k * k)
            cx = (centroids[i, 0] + 0.5) * k - 0.5 + rx
            cy = (centroids[i, 1] + 0.5) * k - 0.5 + ry
            frag = _Fragment(area, cx * area, cy * area, rx + x * k, ry + y * k, rx + (x + w) * k,
                             ry + (y + h) * k, outline, saturation * k * k)
            if core and sat is not None and low > 0.2 * a and frag.fill < st.whole_fill:
                # Not a whole disc, and much of it less saturated than the core: perhaps an object
                # with background of its hue glued to it (a ball on a book); its core pixels tell.
                failed.append((frag.x0, frag.y0, frag.x1 - frag.x0, frag.y1 - frag.y0))
                continue
            out.append(frag)
        return out, components, failed

    def _merge(self, fragments: list[_Fragment]) -> list[_Fragment]:
        st = self.settings
        frags = sorted(fragments, key=lambda f: -f.area)
        refused: set[tuple[int, int]] = set()  # pairs that failed a circle test: not tried again
        while len(frags) > 1:
            # The box tests first (cheap); the smallest circles only for the pairs that pass.
            pairs = []
            for i in range(len(frags)):
                a = frags[i]
                for j in range(i + 1, len(frags)):
                    b = frags[j]
                    gap = a.gap(b)
                    if gap > st.merge_gap * max(a.x1 - a.x0, a.y1 - a.y0, b.x1 - b.x0, b.y1 - b.y0):
                        continue
                    w = max(a.x1, b.x1) - min(a.x0, b.x0)
                    h = max(a.y1, b.y1) - min(a.y0, b.y0)
                    if max(w, h) <= st.merge_max_aspect * min(w, h):
                        pairs.append((gap, i, j))
            if not pairs:
                break
            used: set[int] = set()
            merged: dict[int, _Fragment] = {}
            for _gap, i, j in sorted(pairs):
                a, b = frags[i], frags[j]
                if i in used or j in used or (id(a), id(b)) in refused:
                    continue
                # Two fragments that are each a whole disc are two objects with background between.
                if a.fill >= st.whole_fill and b.fill >= st.whole_fill:
                    refused.add((id(a), id(b)))
                    continue
                u = a.union(b)
                if u.fill < st.merge_min_fill:
                    refused.add((id(a), id(b)))
                    continue
                used |= {int(i), int(j)}
                merged[int(i)] = u
            if not merged:
                break
            frags = sorted([f for k, f in enumerate(frags) if k not in used] + list(merged.values()),
                           key=lambda f: -f.area)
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
        return Blob(blob.colour, blob.centroid_x, blob.centroid_y, blob.area, blob.bbox,
                    self.size_class(found.diameter)[0], found.bearing, found.distance, found.diameter, blob.fragments)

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


__all__ = ["Blob", "BlobDetector", "Coverage", "DetectorSettings", "draw_blobs"]
