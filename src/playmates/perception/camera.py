"""The webcam as a pinhole camera on a tilting neck: pixels to floor bearing, distance and size.

hw/camera.yaml gives the intrinsics, the resolution they refer to, where the neck axis sits on
the base and where the camera sits on the neck (its header defines the frames). The paper's
robots "use the location of the object in the camera image and the known neck angle to adjust
[their] distance to the object" (Sect. 6.1); ``CameraModel.locate_sphere`` does exactly that for
a sphere resting on the floor, and also estimates the sphere's physical diameter from its pixel
extent, from which the detector decides the size class.

The same model serves the simulated camera (playmates_sim.render) so the two agree by
construction; the renderer projects with ``world_to_camera``/``project``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from playmates.perception import PerceptionError, hw_path

#: Optical (OpenCV: x right, y down, z forward) to neck frame (x forward, y left, z up).
_OPTICAL_TO_NECK = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def tilt_rotation(tilt: float) -> np.ndarray:
    """Rotation about +y by ``tilt`` rad: a positive tilt turns +x (the gaze) towards the floor."""
    c, s = math.cos(tilt), math.sin(tilt)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass(frozen=True)
class SphereEstimate:
    """Where a sphere seen at a pixel lies on the floor, in the base frame."""

    bearing: float  # rad, left of the optical axis positive
    distance: float  # m along the floor from the base's front edge to the sphere's centre
    diameter: float  # m, estimated from the pixel extent (NaN if it cannot be)
    x: float  # sphere centre in the base frame, m
    y: float


@dataclass(frozen=True)
class CameraModel:
    """Pinhole intrinsics at one resolution plus the camera's mounting on the neck."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
    fps: float = 15.0
    neck_x: float = 0.02
    neck_z: float = 0.30
    offset_forward: float = 0.035
    offset_up: float = 0.025
    base_front: float = 0.08
    neck_joint: str = "neck_tilt"
    neck_default: float = 0.45
    neck_limits: tuple[float, float] = (-0.35, 1.10)

    def __post_init__(self) -> None:
        for name in ("fx", "fy"):
            if not getattr(self, name) > 0:
                raise PerceptionError(f"camera model: {name} must be > 0 pixels, got {getattr(self, name)!r}")
        if self.width <= 0 or self.height <= 0:
            raise PerceptionError(f"camera model: resolution {self.width}x{self.height} is not positive")
        if self.neck_z <= 0:
            raise PerceptionError(f"camera model: neck_axis z={self.neck_z} must be above the floor (> 0 m)")

    # -- resolution -------------------------------------------------------------------------
    def scaled(self, width: int, height: int) -> CameraModel:
        """Return the model for another resolution of the same sensor (intrinsics scale)."""
        if (width, height) == (self.width, self.height):
            return self
        sx, sy = width / self.width, height / self.height
        return replace(self, width=width, height=height, fx=self.fx * sx, fy=self.fy * sy,
                       cx=(self.cx + 0.5) * sx - 0.5, cy=(self.cy + 0.5) * sy - 0.5)

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 intrinsic matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    # -- geometry in the base frame ---------------------------------------------------------
    def optical_to_base(self, tilt: float) -> np.ndarray:
        """Rotation taking optical-frame vectors to the base frame at a neck tilt."""
        return tilt_rotation(tilt) @ _OPTICAL_TO_NECK

    def camera_position(self, tilt: float) -> np.ndarray:
        """The optical centre in the base frame (x, y, z) at a neck tilt."""
        offset = tilt_rotation(tilt) @ np.array([self.offset_forward, 0.0, self.offset_up])
        return np.array([self.neck_x, 0.0, self.neck_z]) + offset

    def undistort(self, points: np.ndarray) -> np.ndarray:
        """Return normalised image coordinates (x/z, y/z) of pixel points (N, 2)."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if any(self.distortion):
            import cv2

            out = cv2.undistortPoints(points.reshape(-1, 1, 2), self.matrix, np.asarray(self.distortion))
            return out.reshape(-1, 2)
        return np.column_stack(((points[:, 0] - self.cx) / self.fx, (points[:, 1] - self.cy) / self.fy))

    def pixel_rays(self, points: np.ndarray, tilt: float) -> np.ndarray:
        """Unit ray directions in the base frame through pixel points (N, 2)."""
        xy = self.undistort(points)
        rays = np.column_stack((xy, np.ones(len(xy)))) @ self.optical_to_base(tilt).T
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)

    def base_to_optical(self, points: np.ndarray, tilt: float) -> np.ndarray:
        """Points (N, 3) in the base frame to the optical frame."""
        rot = self.optical_to_base(tilt)
        return (np.asarray(points, dtype=np.float64) - self.camera_position(tilt)) @ rot

    def project(self, points_optical: np.ndarray) -> np.ndarray:
        """Ideal pinhole projection of optical-frame points (N, 3) to pixels (N, 2)."""
        p = np.asarray(points_optical, dtype=np.float64).reshape(-1, 3)
        return np.column_stack((self.fx * p[:, 0] / p[:, 2] + self.cx, self.fy * p[:, 1] / p[:, 2] + self.cy))

    def locate_sphere(self, u: float, v: float, pixel_radius: float, tilt: float,
                      diameter: float | None = None,
                      choose: Callable[[float], float | None] | None = None) -> SphereEstimate | None:
        """Locate a floor-resting sphere whose image centre is (u, v) and image radius ``pixel_radius``.

        The centre lies on the pixel's ray at height r (the radius) above the floor, and the
        sphere subtends an angular radius a with sin(a) = r / range. Both together give the
        range without knowing r: range = h / (sin(a) - ray_z), with h the camera height. That
        estimate of r decides the size class; when ``diameter`` (the class's nominal value) is
        given (or ``choose`` returns it from the estimate: the size class's diameter), the
        distance is then taken from the ray alone at height r = diameter / 2, which does not
        suffer from a partly hidden or clipped blob. Returns None when the ray does not reach
        the floor (the pixel is at or above the horizon).
        """
        cam_x, _cam_y, cam_z = self._pose(tilt)[0]
        ray, *around = self._rays3(u, v, pixel_radius, tilt)
        if ray[2] >= -1e-6:
            return None
        estimated = math.nan
        if pixel_radius > 0:
            # Angular radius from the pixel extent around the centre (both axes, averaged).
            alpha = 0.5 * sum(math.acos(max(-1.0, min(1.0, r[0] * ray[0] + r[1] * ray[1] + r[2] * ray[2])))
                              for r in around)
            denominator = math.sin(alpha) - ray[2]
            if denominator > 0:
                rng = cam_z / denominator
                estimated = 2.0 * rng * math.sin(alpha)
        if choose is not None and diameter is None:
            diameter = choose(estimated)
        radius = diameter / 2.0 if diameter else (estimated / 2.0 if math.isfinite(estimated) else 0.0)
        if cam_z - radius <= 0:
            return None
        rng = (cam_z - radius) / -ray[2]
        x, y = cam_x + rng * ray[0], rng * ray[1]
        bearing = math.atan2(y, x - cam_x)
        return SphereEstimate(bearing, float(x - self.base_front), estimated, float(x), float(y))

    def _pose(self, tilt: float) -> tuple[tuple[float, float, float], np.ndarray]:
        """(camera position, optical-to-base rotation) at a tilt; the last one is kept (a frame's
        blobs share it)."""
        cached = self.__dict__.get("_pose_cache")
        if cached is None or cached[0] != tilt:
            pos = self.camera_position(tilt)
            cached = (tilt, (float(pos[0]), float(pos[1]), float(pos[2])), self.optical_to_base(tilt))
            object.__setattr__(self, "_pose_cache", cached)
        return cached[1], cached[2]

    def _rays3(self, u: float, v: float, r: float, tilt: float) -> list[tuple[float, float, float]]:
        """Unit rays (base frame) through (u, v), (u + r, v) and (u, v + r): ``pixel_rays`` without
        numpy's per-call cost when there is no distortion to undo."""
        if any(self.distortion):
            return [tuple(row) for row in self.pixel_rays(np.array([[u, v], [u + r, v], [u, v + r]]), tilt)]
        rot = self._pose(tilt)[1]
        (a, b, c), (d, e, f), (g, h, i) = rot.tolist()
        out = []
        for pu, pv in ((u, v), (u + r, v), (u, v + r)):
            x, y = (pu - self.cx) / self.fx, (pv - self.cy) / self.fy
            rx, ry, rz = a * x + b * y + c, d * x + e * y + f, g * x + h * y + i
            n = math.sqrt(rx * rx + ry * ry + rz * rz)
            out.append((rx / n, ry / n, rz / n))
        return out


def _number(path: Path, where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise PerceptionError(f"{path}: {where} must be a finite number, got {value!r}")
    return float(value)


def _section(path: Path, data: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = data.get(key)
    if not isinstance(value, Mapping):
        raise PerceptionError(f"{path}: missing section {key!r}; see hw/camera.yaml for the form")
    return value


#: The keys of a camera file, section by section (None: a leaf).
CAMERA_KEYS: dict[str, Any] = {
    "camera": {"resolution": {"width": None, "height": None},
               "intrinsics": {"fx": None, "fy": None, "cx": None, "cy": None},
               "distortion": None, "fps": None},
    "mounting": {"neck_axis": {"x": None, "z": None}, "camera_offset": {"forward": None, "up": None},
                 "base_front": None},
    "neck": {"joint": None, "default": None, "limits": None},
}


def _unknown(path: Path, data: Mapping[str, Any], schema: Mapping[str, Any], where: str = "") -> None:
    for key, value in data.items():
        name = f"{where}.{key}" if where else str(key)
        if key not in schema:
            raise PerceptionError(f"{path}: unknown key {name!r}; known here: {', '.join(schema)}")
        if isinstance(schema[key], Mapping) and isinstance(value, Mapping):
            _unknown(path, value, schema[key], name)


def _whole(path: Path, where: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        raise PerceptionError(f"{path}: {where} must be a positive whole number of pixels, got {value!r}")
    return value


def camera_from_mapping(data: Any, path: Path | str = "<camera>") -> CameraModel:
    """Build a camera model from the parsed content of a camera file, naming bad fields."""
    path = Path(path)
    if not isinstance(data, Mapping):
        raise PerceptionError(f"{path}: expected a mapping with camera:, mounting:, neck:")
    _unknown(path, data, CAMERA_KEYS)
    cam = _section(path, data, "camera")
    mount = _section(path, data, "mounting")
    neck = data.get("neck") or {}
    res = cam.get("resolution") or {}
    intr = cam.get("intrinsics") or {}
    try:
        width = _whole(path, "camera.resolution.width", res["width"])
        height = _whole(path, "camera.resolution.height", res["height"])
        fx, fy = (_number(path, f"camera.intrinsics.{k}", intr[k]) for k in ("fx", "fy"))
        cx, cy = (_number(path, f"camera.intrinsics.{k}", intr[k]) for k in ("cx", "cy"))
        axis, offset = mount["neck_axis"], mount["camera_offset"]
        values = dict(
            neck_x=_number(path, "mounting.neck_axis.x", axis["x"]),
            neck_z=_number(path, "mounting.neck_axis.z", axis["z"]),
            offset_forward=_number(path, "mounting.camera_offset.forward", offset["forward"]),
            offset_up=_number(path, "mounting.camera_offset.up", offset["up"]),
            base_front=_number(path, "mounting.base_front", mount["base_front"]),
        )
    except (KeyError, TypeError) as exc:
        raise PerceptionError(f"{path}: missing or malformed field {exc}; see hw/camera.yaml for the form") from None
    raw_distortion = cam.get("distortion", [0.0] * 5)
    if not isinstance(raw_distortion, (list, tuple)):
        raise PerceptionError(f"{path}: camera.distortion must be a list of 4, 5 or 8 coefficients, got {raw_distortion!r}")
    distortion = tuple(_number(path, "camera.distortion[]", d) for d in raw_distortion)
    if len(distortion) not in (4, 5, 8):
        raise PerceptionError(f"{path}: camera.distortion needs 4, 5 or 8 coefficients, got {len(distortion)}")
    if not isinstance(neck, Mapping):
        raise PerceptionError(f"{path}: neck must be a mapping of joint, default, limits")
    limits = neck.get("limits", [-0.35, 1.10])
    if not isinstance(limits, (list, tuple)) or len(limits) != 2:
        raise PerceptionError(f"{path}: neck.limits must be [low, high] in rad, got {limits!r}")
    joint = neck.get("joint", "neck_tilt")
    if not isinstance(joint, str) or not joint:
        raise PerceptionError(f"{path}: neck.joint must be a joint name, got {joint!r}")
    try:
        return CameraModel(width, height, fx, fy, cx, cy, distortion,
                           fps=_number(path, "camera.fps", cam.get("fps", 15)),
                           neck_joint=joint,
                           neck_default=_number(path, "neck.default", neck.get("default", 0.45)),
                           neck_limits=(_number(path, "neck.limits[0]", limits[0]),
                                        _number(path, "neck.limits[1]", limits[1])), **values)
    except PerceptionError as exc:
        raise PerceptionError(f"{path}: {exc}") from None


def load_camera(path: Path | str | None = None) -> CameraModel:
    """Read and validate a camera file (default hw/camera.yaml)."""
    path = Path(path) if path is not None else hw_path("camera.yaml")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise PerceptionError(f"{path}: camera model file not found; pass the path of a camera.yaml "
                              "(the source tree has hw/camera.yaml)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PerceptionError(f"{path}: cannot be read as text ({exc})") from None
    except yaml.YAMLError as exc:
        raise PerceptionError(f"{path}: not valid YAML ({exc})") from None
    return camera_from_mapping(data, path)
