"""Colour calibration: a template from marked examples that holds the object's colour and not the room's.

A user photographs the objects in their room's light and marks each one (a circle, a box or a
mask image); optionally also photographs the empty table (``backgrounds``). ``calibrate`` looks
at the frames as the detector does (the same shrinking and white balance) and:

1. takes the marked pixels as *positives* and every unmarked pixel away from the marks, plus
   every pixel of the background frames, as *negatives*;
2. copies both under the light the robot will meet later: darker and brighter (``exposures``)
   and with the white balance off by +-10 % (``casts``), with sensor noise, so that the bounds
   hold after one calibration rather than locking to these frames' exposure;
3. derives the HSV box that holds the central 98 % of the positives plus margins: hue around
   its circular mean (it may wrap through 0); saturation from below; the value bound stays the
   template's low floor (value only says a pixel is too dark to have a hue, and darker light
   than today's must not cut the shaded side of an object);
4. if the box takes more than ``max_background`` of the negatives (a table of the object's
   hue), tightens it step by step, each time by the bound that loses the fewest positives per
   negative dropped, while it keeps ``min_coverage`` of the positives;
5. if that is not enough, sets ``saturation_core`` (a blob's mean saturation must reach it)
   from the marked objects' own means;
6. runs the detector with the result over the copies and counts false blobs on the
   negatives and the marked objects found. A template that still gives false blobs is refused
   (``CalibrationRefused``, with the numbers), unless the caller accepts it anyway.

Hue is an angle, so the box is worked out with the hue axis turned to put the positives'
circular mean at the middle. ``read_frames`` takes calibration frames from any source: image
files, a directory, a video, a rosbag2 bag's sensor_msgs/Image topic, or a callable (a running
camera). ``marks_from_detector`` makes samples from what the current templates find, for
re-calibrating a running robot in new light without marking by hand.

The search is written here because no library fits: it is a box over two histograms with a
constraint on one side, a few hundred steps over summed-area tables.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from playmates.perception import PerceptionError
from playmates.perception.settings import (
    DetectorSettings,
    WhiteBalance,
    apply_gains,
    region_mean,
    white_balance_gains,
)
from playmates.perception.templates import HUE_MAX, ColourTemplate, Templates

#: Light the calibrated template must hold up in, relative to the calibration frames.
EXPOSURES = (0.55, 1.0, 1.35)
#: White balance off by about 10 % either way (BGR gains).
CASTS = ((1.0, 1.0, 1.0), (0.9, 1.0, 1.1), (1.1, 1.0, 0.91))


@dataclass(frozen=True)
class Sample:
    """One example image and the mask (bool, same size) of the object's pixels in it."""

    image: np.ndarray
    mask: np.ndarray
    name: str = ""


@dataclass(frozen=True)
class Background:
    """A frame with none of the calibrated colour in it (the empty table), all of it negatives."""

    image: np.ndarray
    name: str = ""


@dataclass(frozen=True)
class Calibration:
    """A derived template, how well it separates the marked pixels from the rest, and what was done."""

    template: ColourTemplate
    pixels: int  # marked pixels used (at the working resolution, before the copies)
    coverage: float  # share of the positives (all copies) the template takes
    false_positive: float  # share of the negatives it takes
    first_false_positive: float = 0.0  # share the box from the marked pixels alone took
    first_template: ColourTemplate | None = None
    steps: tuple[str, ...] = ()  # what was tightened, in words
    background: dict[str, float] = field(default_factory=dict)  # per negative source: share taken
    false_blobs: int = 0  # blobs on negatives when the detector runs over the copies
    found: int = 0  # marked objects the detector finds in the copies
    objects: int = 0  # marked objects in the copies
    white_balance: WhiteBalance | None = None  # with its reference, when white balance is on
    refused: str = ""  # why the template should not be used, or ""
    copies: tuple[int, int] = (1, 1)  # light levels x white balances each frame was also seen under

    @property
    def tightened(self) -> bool:
        return bool(self.steps)


class CalibrationRefused(PerceptionError):
    """The marked pixels cannot be told from the background well enough; ``calibration`` has the numbers."""

    def __init__(self, message: str, calibration: Calibration) -> None:
        super().__init__(message)
        self.calibration = calibration


# -- marks ---------------------------------------------------------------------------------------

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
    """A sample from "IMAGE:REGION" (see ``parse_region``); several regions joined by ';'."""
    path, sep, region = spec.rpartition(":")
    if not sep or not path:
        raise PerceptionError(f"sample {spec!r}: expected IMAGE:REGION, e.g. room.png:320,240,40")
    image = cv2.imread(path, cv2.IMREAD_COLOR)
    if image is None:
        raise PerceptionError(f"sample image {path}: missing or not an image OpenCV can read")
    mask = np.zeros(image.shape[:2], bool)
    for part in region.split(";"):
        mask |= parse_region(part, image.shape)
    return Sample(image, mask, path)


def load_background(path: str | Path) -> Background:
    """A background frame from an image file."""
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise PerceptionError(f"background image {path}: missing or not an image OpenCV can read")
    return Background(image, str(path))


# -- frame sources -------------------------------------------------------------------------------

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mkv", ".mov", ".webm", ".mjpg", ".mjpeg")


def read_frames(source: str | Path | Callable[[], np.ndarray | None] | Iterable[np.ndarray],
                topic: str | None = None, limit: int | None = None, every: int = 1) -> list[np.ndarray]:
    """BGR8 frames from an image file, a directory of images, a video, a rosbag2 bag (its
    sensor_msgs/Image ``topic``; the only image topic when None), a callable that returns the
    next frame (None when there is none: a running camera), or an iterable of frames.
    ``every`` keeps every n-th frame, ``limit`` stops after that many."""
    if every < 1:
        raise PerceptionError(f"read_frames: every must be >= 1, got {every}")
    if callable(source) and not isinstance(source, (str, Path)):
        def pull() -> Iterable[np.ndarray]:
            while True:
                frame = source()
                if frame is None:
                    return
                yield frame
        frames: Iterable[np.ndarray] = pull()
    elif isinstance(source, (str, Path)):
        frames = _frames_from_path(Path(source), topic)
    else:
        frames = source
    out: list[np.ndarray] = []
    for i, frame in enumerate(frames):
        if i % every:
            continue
        frame = np.asarray(frame)
        if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
            raise PerceptionError(f"frame {i} from {source!r} is not BGR8 (H, W, 3) uint8: {frame.shape} {frame.dtype}")
        out.append(frame)
        if limit is not None and len(out) >= limit:
            break
    if not out:
        raise PerceptionError(f"no frames in {source!r}")
    return out


def _frames_from_path(path: Path, topic: str | None) -> Iterable[np.ndarray]:
    if not path.exists():
        raise PerceptionError(f"{path}: no such file or directory (give images, a directory, a video or a bag)")
    if path.is_dir() and not (path / "metadata.yaml").exists() and not list(path.glob("*.mcap")):
        files = sorted(p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if not files:
            raise PerceptionError(f"{path}: a directory without images ({', '.join(IMAGE_SUFFIXES)}) or a bag")
        for p in files:
            image = cv2.imread(str(p), cv2.IMREAD_COLOR)
            if image is None:
                raise PerceptionError(f"{p}: not an image OpenCV can read")
            yield image
        return
    if path.is_dir() or path.suffix == ".mcap":
        yield from _frames_from_bag(path, topic)
        return
    if path.suffix.lower() in VIDEO_SUFFIXES:
        cap = cv2.VideoCapture(str(path))
        if not cap.isOpened():
            raise PerceptionError(f"{path}: OpenCV cannot open the video")
        try:
            while True:
                ok, frame = cap.read()
                if not ok:
                    return
                yield frame
        finally:
            cap.release()
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise PerceptionError(f"{path}: missing or not an image OpenCV can read")
    yield image


def _frames_from_bag(path: Path, topic: str | None) -> Iterable[np.ndarray]:
    from rosbags.typesys import Stores, get_typestore

    from playmates.bag.errors import BagError
    from playmates.bag.reader import BagReader
    from playmates.perception.images import image_to_bgr

    try:
        reader = BagReader(path)
    except BagError as exc:
        raise PerceptionError(str(exc)) from None
    with reader:
        images = [t.name for t in reader.info.topics if t.type == "sensor_msgs/msg/Image"]
        if topic is None:
            if len(images) != 1:
                raise PerceptionError(f"{path}: {'no' if not images else 'several'} sensor_msgs/Image topics "
                                      f"({', '.join(images) or 'none'}); name one with --topic")
            topic = images[0]
        elif topic not in images:
            raise PerceptionError(f"{path}: no sensor_msgs/Image topic {topic}; the bag has {', '.join(images) or 'none'}")
        store = get_typestore(Stores.ROS2_JAZZY)
        for _topic, _stamp, data in reader.messages({topic}):
            yield image_to_bgr(store.deserialize_cdr(data, "sensor_msgs/msg/Image"))


def marks_from_detector(frames: Sequence[np.ndarray], detector: Any, colour: str, neck_tilt: float | None = None,
                        shrink: float = 0.8) -> list[Sample]:
    """Samples marked where ``detector`` (a BlobDetector with the current templates) finds round,
    sized blobs of ``colour``: a disc of ``shrink`` times each blob's radius. For re-calibrating
    a running robot in new light: its objects are marked by what it still recognises."""
    samples = []
    for k, frame in enumerate(frames):
        mask = np.zeros(frame.shape[:2], np.uint8)
        for blob in detector.detect(frame, neck_tilt):
            x, y, w, h = blob.bbox
            if blob.colour != colour or max(w, h) > 1.2 * min(w, h) or blob.fragments > 1:
                continue
            if neck_tilt is not None and not blob.size_class:
                continue
            cv2.circle(mask, (int(round(blob.centroid_x)), int(round(blob.centroid_y))),
                       max(1, int(shrink * min(w, h) / 2)), 1, -1)
        if mask.any():
            samples.append(Sample(frame, mask.astype(bool), f"frame {k}"))
    return samples


# -- the search ----------------------------------------------------------------------------------

@dataclass
class _Pixels:
    """HSV pixels of one source (positives or negatives) in all copies, with where they came from."""

    hsv: list[np.ndarray] = field(default_factory=list)
    source: list[str] = field(default_factory=list)

    def add(self, hsv: np.ndarray, source: str) -> None:
        if len(hsv):
            self.hsv.append(hsv.reshape(-1, 3))
            self.source.append(source)

    def all(self) -> np.ndarray:
        return np.concatenate(self.hsv) if self.hsv else np.zeros((0, 3), np.uint8)


def _copies(image: np.ndarray, exposures: Sequence[float], casts: Sequence[tuple[float, float, float]],
            rng: np.random.Generator, noise: float, wb: WhiteBalance) -> list[np.ndarray]:
    """The working image under other light: each exposure x white-balance cast, with sensor noise,
    white-balanced again as the detector will (when that is on)."""
    out = []
    base = image.astype(np.float32)
    for e in exposures:
        for cast in casts:
            if e == 1.0 and tuple(cast) == (1.0, 1.0, 1.0):
                out.append(image)
                continue
            x = base * (e * np.asarray(cast, np.float32))
            if noise > 0:
                x = x + rng.normal(0.0, noise, x.shape).astype(np.float32)
            copy = np.clip(np.round(x), 0, 255).astype(np.uint8)
            out.append(apply_gains(copy, white_balance_gains(copy, wb)) if wb.enabled else copy)
    return out


class _Histogram:
    """A hue x saturation count of pixels (value >= floor), hue turned so ``centre`` sits at 90.

    ``spread`` (hue, saturation) smears every count over that many units each side: a box then
    counts the pixels it takes or nearly takes, which keeps a margin between a template and the
    background it was shown (a table a little more saturated than this one is not taken).
    """

    def __init__(self, hsv: np.ndarray, centre: float, value_min: int, value_max: int,
                 spread: tuple[int, int] = (0, 0)) -> None:
        self.shift = int(round(90 - centre))
        self.value_range = (value_min, value_max)
        self.spread = spread
        self.total = len(hsv)
        self.hist = self._bins(hsv)
        self._build()

    def _bins(self, hsv: np.ndarray) -> np.ndarray:
        ok = (hsv[:, 2] >= self.value_range[0]) & (hsv[:, 2] <= self.value_range[1])
        h = (hsv[ok, 0].astype(np.int64) + self.shift) % 180
        s = hsv[ok, 1].astype(np.int64)
        hist = np.bincount(h * 256 + s, minlength=180 * 256).reshape(180, 256).astype(np.float64)
        dh, ds = self.spread
        if dh or ds:
            from scipy.ndimage import uniform_filter1d

            if dh:
                hist = uniform_filter1d(hist, 2 * dh + 1, axis=0, mode="wrap")
            if ds:
                hist = uniform_filter1d(hist, 2 * ds + 1, axis=1, mode="constant")
        return hist

    def _build(self) -> None:
        self.table = np.zeros((181, 257), np.float64)
        self.table[1:, 1:] = self.hist.cumsum(0).cumsum(1)

    def add(self, hsv: np.ndarray, weight: float) -> None:
        """Count more pixels, each ``weight`` times (hard negatives: what formed false blobs)."""
        self.hist = self.hist + weight * self._bins(hsv)
        self.total += weight * len(hsv)
        self._build()

    def count(self, h0: int, h1: int, s0: int, s1: int) -> float:
        """Pixels with turned hue in h0..h1 and saturation in s0..s1 (inclusive)."""
        if h0 > h1 or s0 > s1:
            return 0.0
        t = self.table
        return float(t[h1 + 1, s1 + 1] - t[h0, s1 + 1] - t[h1 + 1, s0] + t[h0, s0])


def _circular_centre(hue: np.ndarray) -> float:
    angle = hue.astype(np.float64) * (2 * math.pi / (HUE_MAX + 1))
    return math.atan2(np.sin(angle).mean(), np.cos(angle).mean()) * (HUE_MAX + 1) / (2 * math.pi) % 180


def _prepare(image: np.ndarray, settings: DetectorSettings, wb: WhiteBalance) -> np.ndarray:
    s = settings.scale
    if s > 1:
        image = cv2.resize(image, (image.shape[1] // s, image.shape[0] // s), interpolation=cv2.INTER_AREA)
    return apply_gains(image, white_balance_gains(image, wb))


def _shrink_mask(mask: np.ndarray, settings: DetectorSettings) -> np.ndarray:
    s = settings.scale
    if s == 1:
        return mask
    m = cv2.resize(mask.astype(np.uint8) * 255, (mask.shape[1] // s, mask.shape[0] // s), interpolation=cv2.INTER_AREA)
    return m >= 192  # only cells that lie (nearly) inside the mark


def calibrate(name: str, samples: Sequence[Sample], base: ColourTemplate | None = None,
              backgrounds: Sequence[Background] = (), hue_margin: int = 2, saturation_margin: int = 15,
              percentile: float = 1.0, display: tuple[int, int, int] | None = None,
              templates: Templates | None = None, max_background: float = 0.002, min_coverage: float = 0.9,
              exposures: Sequence[float] = EXPOSURES, casts: Sequence[tuple[float, float, float]] = CASTS,
              noise: float = 2.0, seed: int = 0, margin: tuple[int, int] = (2, 12), core_margin: int = 8,
              max_hard: float = 0.1) -> Calibration:
    """Derive the template for ``name`` from marked samples and background frames (module docstring).

    ``templates`` gives the detector settings, the white balance and the size classes the result
    will be used with (default: a file holding only this colour, with default settings); its
    other colours are not changed. Area bounds and display colour come from ``base`` when given.
    """
    if not samples:
        raise PerceptionError("calibration needs at least one sample (IMAGE:REGION)")
    if not 0 < min_coverage <= 1:
        raise PerceptionError(f"calibration: min_coverage must be in (0, 1], got {min_coverage}")
    settings = templates.detector if templates is not None else DetectorSettings()
    wb = templates.white_balance if templates is not None else WhiteBalance()
    if wb.enabled:
        # The room's own balance becomes the reference the detector restores later.
        means = [m for m in (region_mean(cv2.resize(s.image, (s.image.shape[1] // settings.scale,
                                                               s.image.shape[0] // settings.scale),
                                                     interpolation=cv2.INTER_AREA), wb.region) for s in samples)
                 if m is not None]
        if means:
            wb = replace(wb, reference=tuple(float(v) for v in np.mean(means, axis=0)))
    rng = np.random.default_rng(seed)
    positives, negatives, original = _Pixels(), _Pixels(), _Pixels()
    first_copy_pixels = 0
    work: list[tuple[str, list[np.ndarray], np.ndarray | None, np.ndarray | None]] = []
    for s in samples:
        if s.mask.shape != s.image.shape[:2]:
            raise PerceptionError(f"sample {s.name}: the mask does not match the image size")
        image = _prepare(s.image, settings, wb)
        mask = _shrink_mask(s.mask, settings)
        if not mask.any():
            raise PerceptionError(f"sample {s.name}: the marked region is smaller than the detector's grid "
                                  f"({settings.scale} px): mark a larger part of the object")
        # A mark drawn a little inside the object's edge is normal: pixels near a mark count
        # neither way (a band half the mark's radius wide).
        band = max(3, int(0.5 * math.sqrt(mask.sum() / math.pi)))
        near = cv2.dilate(mask.view(np.uint8), cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * band + 1,) * 2)) > 0
        original.add(cv2.cvtColor(image, cv2.COLOR_BGR2HSV)[mask], s.name)
        copies = _copies(image, exposures, casts, rng, noise, wb)
        for copy in copies:
            hsv = cv2.cvtColor(copy, cv2.COLOR_BGR2HSV)
            positives.add(hsv[mask], s.name or "sample")
            negatives.add(hsv[~near], f"{s.name or 'sample'} (unmarked)")
        first_copy_pixels += int(mask.sum())
        work.append((s.name, copies, mask, ~near))
    for b in backgrounds:
        image = _prepare(b.image, settings, wb)
        copies = _copies(image, exposures, casts, rng, noise, wb)
        for copy in copies:
            negatives.add(cv2.cvtColor(copy, cv2.COLOR_BGR2HSV), b.name or "background")
        work.append((b.name, copies, None, np.ones(image.shape[:2], bool)))
    pix = positives.all()
    if first_copy_pixels < 20:
        raise PerceptionError(f"only {first_copy_pixels} marked pixels: mark a larger part of the object")
    grey = float(np.median(original.all()[:, 1]))
    if grey < 40:
        raise PerceptionError(f"the marked pixels of {name!r} are nearly grey (median saturation {grey:.0f}): "
                              "a colour template cannot tell them from the floor; check the region")
    sat = pix[:, 1].astype(np.float64)
    value_min = base.value_min if base is not None else 20
    value_max = 255
    centre = _circular_centre(pix[:, 0])
    pos = _Histogram(pix, centre, value_min, value_max)
    neg_all = negatives.all()
    neg = _Histogram(neg_all, centre, value_min, value_max, spread=margin)
    turned = (pix[:, 0].astype(np.int64) + pos.shift) % 180
    lit = pix[:, 2] >= value_min
    h0 = int(math.floor(np.percentile(turned[lit], percentile))) - hue_margin
    h1 = int(math.ceil(np.percentile(turned[lit], 100 - percentile))) + hue_margin
    if h1 - h0 >= HUE_MAX - 10:
        raise PerceptionError("the marked pixels span every hue: mark the object only, not its surroundings")
    h0, h1 = max(h0, 0), min(h1, 179)
    s0 = int(max(20, np.percentile(sat[lit], percentile) - saturation_margin))
    s1 = 255

    def to_template(h0: int, h1: int, s0: int, s1: int, core: int = 0) -> ColourTemplate:
        lo, hi = (h0 - pos.shift) % 180, (h1 - pos.shift) % 180
        values = dict(hue_min=int(lo), hue_max=int(hi), saturation_min=int(s0), saturation_max=int(s1),
                      value_min=int(value_min), value_max=int(value_max), saturation_core=int(core))
        if base is None:
            mean = np.array([[[int(centre) % 180, 230, 230]]], np.uint8)
            shown = tuple(int(c) for c in cv2.cvtColor(mean, cv2.COLOR_HSV2BGR)[0, 0])
            return ColourTemplate(name, area_min=40, area_max=120000, display=display or shown,  # type: ignore[arg-type]
                                  **values)
        return base.with_values(**values, **({"display": display} if display else {}))

    def rates(h0: int, h1: int, s0: int, s1: int) -> tuple[float, float]:
        cov = pos.count(h0, h1, s0, s1) / max(pos.total, 1)
        fp = neg.count(h0, h1, s0, s1) / max(neg.total, 1)
        return cov, fp

    hard: _Histogram | None = None  # pixels of false blobs the detector found: the box must drop most

    def excess(box: list[int]) -> float:
        """How far a box is from good enough: 1 or less is."""
        _cov, fp = rates(*box)
        over = fp / max_background
        if hard is not None and hard.total:
            over = max(over, hard.count(*box) / hard.total / max_hard)
        return over

    def search(box: list[int]) -> list[int]:
        """Greedy: each step moves the one bound that drops the most negatives per positive lost."""
        cov, _fp = rates(*box)
        cost = excess(box)
        moves = ((0, +1), (1, -1), (2, +2), (3, -2))
        for _ in range(2000):
            if cost <= 1.0:
                break
            best = None
            for index, delta in moves:
                trial = list(box)
                trial[index] += delta
                if trial[0] > trial[1] or trial[2] > trial[3]:
                    continue
                c = rates(*trial)[0]
                e = excess(trial)
                if e >= cost - 1e-12 or c < min_coverage:
                    continue
                score = (cost - e) / (cov - c + 1e-6)
                if best is None or score > best[0]:
                    best = (score, trial, c, e)
            if best is None:
                break
            box, cov, cost = best[1], best[2], best[3]
        return box

    from playmates.perception.blobs import BlobDetector

    def core_for(template: ColourTemplate) -> int:
        """Just under the least saturated marked object, on average, in any copy."""
        means = []
        for _name, copies, mask, _neg in work:
            if mask is None:
                continue
            count, labels = cv2.connectedComponents(mask.view(np.uint8), connectivity=8)
            for copy in copies:
                hsv = cv2.cvtColor(copy, cv2.COLOR_BGR2HSV)
                inside = template.matches(hsv)
                for i in range(1, count):
                    sel = (labels == i) & inside
                    if np.count_nonzero(sel) >= 4:
                        means.append(float(hsv[..., 1][sel].mean()))
        return int(np.percentile(means, 2) - core_margin) if means else 0

    def check(template: ColourTemplate) -> tuple[int, int, int, list[np.ndarray]]:
        """False blobs on the negatives, marked objects found, marked objects (over every copy),
        and the HSV pixels of the false blobs."""
        one = Templates({name: template}, templates.reference_width if templates else 640,
                        templates.sizes if templates else None, replace(settings, scale=1), WhiteBalance())
        detector = BlobDetector(one)
        false_blobs = found = objects = 0
        hard: list[np.ndarray] = []
        for _name, copies, mask, negative in work:
            marked, count = None, 1
            if mask is not None:
                count, marked = cv2.connectedComponents(mask.view(np.uint8), connectivity=8)
            for copy in copies:
                hit: set[int] = set()
                hsv = None
                for blob in detector.detect(copy):
                    x = min(max(int(round(blob.centroid_x)), 0), copy.shape[1] - 1)
                    y = min(max(int(round(blob.centroid_y)), 0), copy.shape[0] - 1)
                    bx, by, bw, bh = blob.bbox
                    if marked is not None:
                        inside = marked[by:by + bh, bx:bx + bw]
                        ids = set(np.unique(inside[inside > 0]).tolist())
                        if ids:
                            hit |= ids
                            continue
                    if negative[y, x]:
                        false_blobs += 1
                        hsv = cv2.cvtColor(copy, cv2.COLOR_BGR2HSV) if hsv is None else hsv
                        region = hsv[by:by + bh, bx:bx + bw]
                        taken = template.matches(region) & negative[by:by + bh, bx:bx + bw]
                        hard.append(region[taken])
                objects += count - 1
                found += len(hit)
        return false_blobs, found, objects, hard

    first = to_template(h0, h1, s0, s1)
    neg_pixels = negatives.all()
    first_fp = float(first.matches(neg_pixels).mean()) if len(neg_pixels) else 0.0
    box = search([h0, h1, s0, s1])
    template = to_template(*box)
    false_blobs, found, objects, blob_pixels = check(template)
    hard_pixels: list[np.ndarray] = []
    for _round in range(4):
        if not false_blobs:
            break
        # The pixels that formed false blobs: the box must leave out most of them.
        hard_pixels += blob_pixels
        hard = _Histogram(np.concatenate(hard_pixels), centre, value_min, value_max, spread=margin)
        box = search(box)
        template = to_template(*box)
        false_blobs, found, objects, blob_pixels = check(template)
    steps: list[str] = []
    for f in ("hue_min", "hue_max", "saturation_min", "saturation_max"):
        if getattr(template, f) != getattr(first, f):
            steps.append(f"{f} {getattr(first, f)} -> {getattr(template, f)}")
    cov, fp = rates(*box)
    core = core_for(template)
    if (steps or false_blobs) and core > template.saturation_min + 5:
        # The background came close: blobs must also be about as saturated, on the whole, as the
        # marked objects are in any of the copies; a background whose most saturated pixels pass
        # saturation_min (a table of another wood than this one) does not.
        cored = template.with_values(saturation_core=min(core, 255))
        result = check(cored)
        if result[1] >= found or result[0] < false_blobs:
            template = cored
            false_blobs, found, objects, blob_pixels = result
            steps.append(f"saturation_core {core} (a blob must be this saturated on average)")
    fp = float(template.matches(neg_pixels).mean()) if len(neg_pixels) else 0.0
    per_source: dict[str, float] = {}
    for src, part in zip(negatives.source, negatives.hsv, strict=True):
        per_source[src] = max(per_source.get(src, 0.0), float(template.matches(part).mean()) if len(part) else 0.0)
    refused = ""
    if false_blobs:
        refused = (f"{name}: the template still gives {false_blobs} false blob(s) on the background in "
                   f"{sum(len(c) for _n, c, _m, _g in work)} copies of the frames under other light")
    return Calibration(template, first_copy_pixels, cov, fp, first_fp, first, tuple(steps), per_source,
                       false_blobs, found, objects, wb if wb.enabled else None, refused, (len(exposures), len(casts)))


def describe(result: Calibration) -> list[str]:
    """What calibration found and did, in lines for a terminal."""
    t, f = result.template, result.first_template or result.template
    lines = [f"{t.name}: hue {t.hue_min}..{t.hue_max}{' (wraps)' if t.wraps else ''}, saturation "
             f"{t.saturation_min}..{t.saturation_max}, value >= {t.value_min}"
             + (f", saturation_core {t.saturation_core}" if t.saturation_core else "")]
    lines.append(f"  {result.pixels} marked pixels (working resolution), each seen under {result.copies[0]} "
                 f"light level(s) x {result.copies[1]} white balance(s)")
    if result.tightened:
        lines.append(f"  from the marked pixels alone (hue {f.hue_min}..{f.hue_max}, saturation >= {f.saturation_min}) "
                     f"the template took {100 * result.first_false_positive:.2f}% of the background; tightened:")
        lines += [f"    {step}" for step in result.steps]
    lines.append(f"  the template takes {100 * result.coverage:.1f}% of the marked pixels and "
                 f"{100 * result.false_positive:.3f}% of the background")
    worst = sorted(result.background.items(), key=lambda kv: -kv[1])[:3]
    if worst and worst[0][1] > 0:
        lines.append("  most taken: " + "; ".join(f"{src} {100 * v:.2f}%" for src, v in worst if v > 0))
    lines.append(f"  detector over the copies: {result.found} of {result.objects} marked objects found, "
                 f"{result.false_blobs} false blob(s) on the background")
    if result.white_balance is not None and result.white_balance.reference is not None:
        ref = result.white_balance.reference
        lines.append(f"  white balance {result.white_balance.mode}: reference BGR {ref[0]:.1f}, {ref[1]:.1f}, {ref[2]:.1f}")
    return lines


__all__ = ["Background", "CASTS", "Calibration", "CalibrationRefused", "EXPOSURES", "Sample", "calibrate", "describe",
           "load_background", "load_sample", "marks_from_detector", "parse_region", "read_frames"]
