"""Re-localising from the objects: the four spheres are landmarks at known places.

Wheel odometry drifts (a slipping wheel, a servo reply that times out and reads as speed 0), so
after a few trips "home" on odometry is not home and the known place of an object is not where
the robot drives. The paper's robots navigate to a known place and correct with the camera
(Sect. 6.1); here the camera also corrects the odometry itself: each object of the layout has a
unique colour and size, so the blobs of one frame taken while the robot stands still say where
the robot is in the playground.

``estimate`` is a pure function: blobs + layout + the odometry's guess -> a ``Fix`` (the pose in
the playground, which landmarks were used and which rejected) or a ``Rejection`` saying why not.

- Each blob is turned back into a point on the floor in the base frame with the camera model's
  own conventions (playmates.perception.camera.locate_sphere): ``distance`` is the sphere
  centre's x minus ``base_front``, ``bearing`` is measured from the optical centre's x.
- With two or more matched landmarks, every pair gives a closed-form pose (a 2-point rigid
  fit); the pair that explains the most landmarks wins (RANSAC over all pairs: there are at
  most six), the others are outliers (a moved or misclassified object). The pose is refined by
  robust least squares on the inliers in measurement space (bearing and distance, each weighted
  by its own noise), with scipy.optimize.least_squares.
- With one landmark, the heading alone is fixed from its bearing (the position stays the
  odometry's), when the measured range agrees with the known place.
- Sanity bounds: a strict majority of inliers, a small residual, a correction no larger than
  drift can make; otherwise the fix is rejected and odometry is kept.

``corrected_origin`` turns a fix into the new pose of the odometry frame in the playground
(what navigation maps the known places through).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from playmates.behaviour import BehaviourError
from playmates.behaviour.navigation import wrap
from playmates.behaviour.places import Place
from playmates.behaviour.signals import Blob, Pose2D


# ---- poses ----------------------------------------------------------------------------------
def compose(a: Pose2D, b: Pose2D) -> Pose2D:
    """``b`` (expressed in frame ``a``) in the frame ``a`` is expressed in."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose2D(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap(a.yaw + b.yaw))


def inverse(a: Pose2D) -> Pose2D:
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose2D(-(c * a.x + s * a.y), s * a.x - c * a.y, wrap(-a.yaw))


def corrected_origin(fix: Pose2D, odom: Pose2D) -> Pose2D:
    """The odometry frame's pose in the playground that puts odometry pose ``odom`` at ``fix``."""
    return compose(fix, inverse(odom))


# ---- configuration --------------------------------------------------------------------------
@dataclass(frozen=True)
class Geometry:
    """Where Blob.distance and Blob.bearing are measured from (hw/camera.yaml).

    Defaults are hw/camera.yaml's: base_front 0.08 m; the optical centre 0.061 m ahead of the
    base centre at the home neck tilt 0.3 rad (it moves by 2 mm over the tilts the robots use).
    """

    base_front: float = 0.08
    camera_x: float = 0.061

    @classmethod
    def from_camera(cls, model: Any, tilt: float) -> Geometry:
        """From a playmates.perception.camera.CameraModel at a neck tilt (rad, + looks down)."""
        return cls(float(model.base_front), float(model.camera_position(tilt)[0]))

    def point(self, blob: Blob) -> tuple[float, float] | None:
        """The sphere centre in the base frame (x forward, y left), or None without a distance."""
        if not (math.isfinite(blob.distance) and math.isfinite(blob.bearing)) or blob.distance <= 0.0:
            return None
        x = blob.distance + self.base_front
        ahead = x - self.camera_x
        if ahead <= 0.0 or abs(blob.bearing) >= math.pi / 2:
            return None
        return x, ahead * math.tan(blob.bearing)

    def predict(self, pose: np.ndarray, landmarks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(bearing, distance) the detector would report for ``landmarks`` (N, 2) seen from ``pose``."""
        c, s = math.cos(pose[2]), math.sin(pose[2])
        d = landmarks - pose[:2]
        bx, by = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]
        return np.arctan2(by, bx - self.camera_x), bx - self.base_front


@dataclass(frozen=True)
class Localisation:
    """How blobs become a pose, and how far a fix is trusted."""

    geometry: Geometry = Geometry()
    bearing_sigma: float = 0.01  # rad, detector bearing noise (a few pixels)
    distance_sigma: float = 0.01  # m, at zero distance ...
    distance_sigma_per_m: float = 0.04  # ... growing with the distance (ranging by the ray's depression)
    inlier_gate: float = 0.08  # m on the floor, plus inlier_gate_per_m per metre of range
    inlier_gate_per_m: float = 0.06
    max_rms: float = 0.05  # m, refined fit's position residual (RMS) above which it is refused
    max_shift: float = 0.6  # m, a fix farther than this from the odometry's guess is refused
    max_turn: float = 1.3  # rad, likewise for the heading (the search turns reach 1 rad off)
    max_shift_pair: float = 0.4  # m, the same bound for a fix from two objects only (no cross-check)
    max_range: float = 2.0  # m, farther blobs are not ranged well enough to use
    # rad: a blob nearer the image's side edge (+-0.52 rad) may be cut by it, which shifts its
    # centroid and so its bearing and distance: not used.
    max_bearing: float = 0.48
    single_landmark: bool = True  # fix the heading from one landmark when it is the only one
    single_range_gate: float = 0.15  # m, its measured and known range must agree this well
    min_change: float = 0.02  # m or rad: smaller corrections are frame-to-frame noise, not drift
    interval: float = 1.0  # s between fixes while standing and waiting (observe fixes every frame)
    search: tuple[float, ...] = (0.5, -0.5, 1.0, -1.0)  # rad from the home heading, when nothing is seen
    # On the way to an object: stop this far from it (object centre to the base front, m), where
    # two or three objects are still in view at the observe neck angle, and re-localise (0: never).
    checkpoint: float = 0.45
    check_wait: float = 2.0  # s at the checkpoint waiting for a fix before driving on without one
    # At the object: turn to face the chosen object's blob when it is more than face_tolerance off
    # the axis (up to face_max, and only when it appears within face_gate of its known place).
    face_tolerance: float = 0.06  # rad
    face_max: float = 0.7  # rad
    face_gate: float = 0.15  # m
    max_face_turns: int = 2

    def check(self) -> None:
        for name, value in vars(self).items():
            if name in ("geometry", "single_landmark", "search", "max_face_turns"):
                continue
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise BehaviourError(f"localisation setting {name} must be a number >= 0, got {value!r}")
        if not all(isinstance(v, (int, float)) and abs(v) <= math.pi for v in self.search):
            raise BehaviourError(f"localisation search headings must be within +-pi rad, got {self.search!r}")

    def face(self, blob: Blob, place: Place, pose: Pose2D) -> float | None:
        """The turn (rad, about the base centre) that puts ``blob`` straight ahead, if it should.

        ``pose`` is the robot's playground pose; the blob must appear near ``place`` (the chosen
        object's known place) so that a look-alike neighbour is not faced instead.
        """
        point = self.geometry.point(blob)
        if point is None or not self.face_tolerance < abs(blob.bearing) <= self.face_max:
            return None
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        wx, wy = pose.x + c * point[0] - s * point[1], pose.y + s * point[0] + c * point[1]
        if math.hypot(wx - place.x, wy - place.y) > self.face_gate:
            return None
        return math.atan2(point[1], point[0])

    def gate(self, rng: float) -> float:
        return self.inlier_gate + self.inlier_gate_per_m * rng


# ---- results --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Fix:
    """A pose in the playground from the landmarks."""

    pose: Pose2D
    used: tuple[str, ...]  # landmark ids of the inliers
    rejected: tuple[str, ...]  # matched but inconsistent with the others (outliers)
    rms: float  # m, position residual of the inliers on the floor
    heading_only: bool = False  # one landmark: only the yaw was fixed

    def describe(self, prior: Pose2D) -> str:
        shift = math.hypot(self.pose.x - prior.x, self.pose.y - prior.y)
        turn = wrap(self.pose.yaw - prior.yaw)
        how = "heading from 1 landmark" if self.heading_only else f"{len(self.used)} landmarks"
        out = (f"moved {shift:.3f} m, turned {turn:+.3f} rad to ({self.pose.x:.3f}, {self.pose.y:.3f}, "
               f"{self.pose.yaw:+.3f}) from {how} ({', '.join(self.used)}), residual {self.rms:.3f} m")
        if self.rejected:
            out += f"; outliers {', '.join(self.rejected)}"
        return out


@dataclass(frozen=True)
class Rejection:
    """Why no fix: the odometry stays as it is."""

    reason: str
    matched: int = 0  # known landmarks among the blobs


# ---- the estimator --------------------------------------------------------------------------
@dataclass(frozen=True)
class _Match:
    place: Place
    point: tuple[float, float]  # base frame
    blob: Blob


def _key(features: Mapping[str, str]) -> tuple[str, str]:
    return features["colour"], features["size"]


def match(blobs: Iterable[Blob], places: Sequence[Place], prior: Pose2D,
          settings: Localisation = Localisation()) -> list[_Match]:
    """Pair blobs with landmarks by colour and size class; of two alike, the one nearer the guess."""
    table: dict[tuple[str, str], Place] = {}
    for place in places:
        table.setdefault(_key(place.features), place)  # (a layout with look-alikes: first one only)
    best: dict[str, tuple[float, _Match]] = {}
    c, s = math.cos(prior.yaw), math.sin(prior.yaw)
    for blob in blobs:
        place = table.get((blob.colour, blob.size_class))
        point = settings.geometry.point(blob)
        if place is None or point is None or math.hypot(*point) > settings.max_range \
                or abs(blob.bearing) > settings.max_bearing:
            continue
        wx, wy = prior.x + c * point[0] - s * point[1], prior.y + s * point[0] + c * point[1]
        miss = math.hypot(wx - place.x, wy - place.y)
        if place.id not in best or miss < best[place.id][0]:
            best[place.id] = (miss, _Match(place, point, blob))
    return [best[k][1] for k in sorted(best)]


def _pair_pose(a: _Match, b: _Match) -> Pose2D | None:
    """The pose that maps two base-frame points onto their landmarks (rigid, closed form)."""
    (ax, ay), (bx, by) = a.point, b.point
    seen = math.atan2(by - ay, bx - ax)
    known = math.atan2(b.place.y - a.place.y, b.place.x - a.place.x)
    yaw = wrap(known - seen)
    c, s = math.cos(yaw), math.sin(yaw)
    # Translation from the midpoints: the least-squares rigid fit of two points.
    mx, my = (ax + bx) / 2, (ay + by) / 2
    kx, ky = (a.place.x + b.place.x) / 2, (a.place.y + b.place.y) / 2
    return Pose2D(kx - (c * mx - s * my), ky - (s * mx + c * my), yaw)


def _errors(pose: Pose2D, matches: Sequence[_Match]) -> list[float]:
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return [math.hypot(pose.x + c * m.point[0] - s * m.point[1] - m.place.x,
                       pose.y + s * m.point[0] + c * m.point[1] - m.place.y) for m in matches]


def _refine(start: Pose2D, matches: Sequence[_Match], settings: Localisation) -> Pose2D:
    """Robust least squares in the detector's own terms: bearing and distance residuals."""
    geometry = settings.geometry
    landmarks = np.array([[m.place.x, m.place.y] for m in matches])
    bearings = np.array([m.blob.bearing for m in matches])
    distances = np.array([m.blob.distance for m in matches])
    sigma_d = settings.distance_sigma + settings.distance_sigma_per_m * distances

    def residuals(p: np.ndarray) -> np.ndarray:
        bearing, distance = geometry.predict(p, landmarks)
        db = np.arctan2(np.sin(bearing - bearings), np.cos(bearing - bearings))
        return np.concatenate((db / settings.bearing_sigma, (distance - distances) / sigma_d))

    result = least_squares(residuals, np.array([start.x, start.y, start.yaw]), loss="soft_l1", f_scale=3.0,
                           method="trf", x_scale=np.array([0.1, 0.1, 0.1]), max_nfev=50)
    x, y, yaw = (float(v) for v in result.x)
    return Pose2D(x, y, wrap(yaw))


def estimate(blobs: Iterable[Blob], places: Sequence[Place], prior: Pose2D,
             settings: Localisation = Localisation()) -> Fix | Rejection:
    """The robot's pose in the playground from one frame's blobs, or why it cannot be trusted.

    ``prior`` is where odometry puts the robot (playground frame); it picks between look-alike
    blobs and bounds the correction, and with one landmark it supplies the position.
    """
    matches = match(blobs, places, prior, settings)
    n = len(matches)
    if n == 0:
        return Rejection("no known object in view")
    if n == 1:
        return _single(matches[0], prior, settings)
    hypotheses: list[tuple[int, float, Pose2D, list[bool]]] = []
    for a, b in itertools.combinations(matches, 2):
        seen = math.dist(a.point, b.point)
        known = math.hypot(b.place.x - a.place.x, b.place.y - a.place.y)
        if known < 0.05 or abs(seen - known) > settings.gate(max(math.hypot(*a.point), math.hypot(*b.point))):
            continue  # the two cannot both be where the layout says: no pose from them
        pose = _pair_pose(a, b)
        if pose is None:
            continue
        errors = _errors(pose, matches)
        inliers = [e <= settings.gate(math.hypot(*m.point)) for e, m in zip(errors, matches, strict=True)]
        hypotheses.append((sum(inliers), -sum(e for e, i in zip(errors, inliers, strict=True) if i), pose, inliers))
    if not hypotheses:
        return Rejection(f"the {n} objects in view are not where the layout has them relative to each other", n)
    count, _, pose, inliers = max(hypotheses, key=lambda h: (h[0], h[1]))
    # Two that agree prove little when a third is in view and disagrees (two swapped labels agree
    # with each other): with three or more in view, three must agree, and a strict majority.
    if count < min(n, 3) or 2 * count <= n:
        return Rejection(f"only {count} of {n} objects in view agree on a pose", n)
    used = [m for m, keep in zip(matches, inliers, strict=True) if keep]
    rejected = tuple(m.place.id for m, keep in zip(matches, inliers, strict=True) if not keep)
    refined = _refine(pose, used, settings)
    errors = _errors(refined, used)
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    if rms > settings.max_rms:
        return Rejection(f"the fit leaves {rms:.3f} m of residual (more than {settings.max_rms:g} m)", n)
    fix = Fix(refined, tuple(m.place.id for m in used), rejected, rms)
    if count == 2 and math.hypot(refined.x - prior.x, refined.y - prior.y) > settings.max_shift_pair:
        return Rejection(f"two objects alone put the robot {math.hypot(refined.x - prior.x, refined.y - prior.y):.2f}"
                         f" m from odometry's pose (more than {settings.max_shift_pair:g} m): not trusted", n)
    return _bounded(fix, prior, settings, n)


def _single(m: _Match, prior: Pose2D, settings: Localisation) -> Fix | Rejection:
    if not settings.single_landmark:
        return Rejection(f"only one known object in view ({m.place.id})", 1)
    known = math.hypot(m.place.x - prior.x, m.place.y - prior.y)
    seen = math.hypot(*m.point)
    if abs(known - seen) > settings.single_range_gate:
        return Rejection(f"only {m.place.id} in view, {seen:.2f} m away where odometry expects {known:.2f} m: "
                         "the position is off too, so its bearing cannot fix the heading", 1)
    yaw = wrap(math.atan2(m.place.y - prior.y, m.place.x - prior.x) - math.atan2(m.point[1], m.point[0]))
    fixed = Pose2D(prior.x, prior.y, yaw)
    return _bounded(Fix(fixed, (m.place.id,), (), abs(known - seen), heading_only=True), prior, settings, 1)


def _bounded(fix: Fix, prior: Pose2D, settings: Localisation, n: int) -> Fix | Rejection:
    shift = math.hypot(fix.pose.x - prior.x, fix.pose.y - prior.y)
    turn = abs(wrap(fix.pose.yaw - prior.yaw))
    if shift > settings.max_shift or turn > settings.max_turn:
        return Rejection(f"the fix is {shift:.2f} m and {turn:.2f} rad from odometry's pose, beyond what drift "
                         f"makes (max {settings.max_shift:g} m, {settings.max_turn:g} rad)", n)
    return fix
