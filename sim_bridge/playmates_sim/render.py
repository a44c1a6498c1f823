"""The virtual webcam: shaded spheres on a floor and wall, seen through hw/camera.yaml's model.

Pure numpy/OpenCV, no ROS: the simulated camera calls it per frame and the perception tests
use its ground truth. Ray casting is done only inside each object's image box and the empty
room is cached per neck tilt and light, so a 640x480 frame takes a few milliseconds.

API::

    from playmates.perception.camera import load_camera
    from playmates_sim.render import Renderer, SceneObject, CameraPose, Lighting, Occluder

    renderer = Renderer(load_camera())                 # or Renderer(camera.scaled(320, 240))
    result = renderer.render(
        [SceneObject(0.8, 0.12, "pink", 0.06, id="large-pink"), ...],   # world floor x, y (m)
        CameraPose(x=0.0, y=0.0, yaw=0.0, neck_tilt=0.45),              # robot pose + neck
        lighting=Lighting(level=1.0, gradient=0.4),    # level 0 = dark frame; gradient: uneven
        noise=4.0,                                     # sensor noise, std in 8-bit units
        occluders=[Occluder(0.6, 0.1, 0.03, 0.3)],     # vertical boards (e.g. a partner's arm)
        surfaces=[Surface(0.9, 0.0, 1.6, 1.2, WOOD)],   # flat things on the floor: tables, books
        rng=np.random.default_rng(1),
    )
    result.image        # (H, W, 3) uint8 BGR, what camera/image_raw carries (encoding bgr8)
    result.truth        # one ObjectTruth per object, in input order
    result.labels       # (H, W) int16: object index, -1 room, -2 occluder

World frame: x forward, y left (metres), yaw counter-clockwise from +x, as in
hw/playground.yaml. ``SceneObject.colour`` is a name of ``PALETTE`` (the paper's pink, blue,
green, orange and a few distractor colours) or a BGR triple. ``ObjectTruth`` gives the
projected centre of the sphere, the centroid and count of its visible pixels, the visible
fraction (visible pixels / pixels of the whole silhouette with nothing in front and no image
border), the size class, and the true bearing and floor distance in the perception
conventions (playmates.perception.camera). The camera is an ideal pinhole: distortion
coefficients of the camera model are ignored here.

A room other than the default grey one: ``Surface`` lays a flat rectangle or ellipse on the
floor in the world frame (a wooden or patterned table top, a book, cardboard, a hand), with a
``Texture`` (plain, wood grain in planks, gingham check, a print of dots) drawn from a tile
that is generated once from its seed; ``labels`` marks surface k's pixels ``SURFACE_LABEL - k``.
``Lighting.tint`` (BGR gains: the colour of the light, or a camera's white balance away from
the one the templates were made with) and ``Lighting.vignette`` (gain 1 - v * r^2, r = 1 in
the image corners) change the light further; ``camera_effects`` adds lens blur and JPEG. With
none of these given, frames are exactly those of the grey room.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from playmates.perception.camera import CameraModel

#: Surface colours (BGR) of the objects: the paper's four and distractors no template should take.
PALETTE: dict[str, tuple[int, int, int]] = {
    "pink": (170, 90, 240),
    "blue": (205, 95, 35),
    "green": (70, 170, 45),
    "orange": (30, 130, 245),
    "red": (45, 35, 215),
    "yellow": (40, 215, 230),
    "purple": (190, 55, 125),
    "white": (235, 235, 235),
}

FLOOR_BGR = np.array((118, 134, 150), np.float32)
WALL_BGR = np.array((196, 202, 206), np.float32)
SKIRTING_BGR = np.array((90, 95, 100), np.float32)


@dataclass(frozen=True)
class SceneObject:
    """A sphere resting on the floor at world (x, y), radius in metres."""

    x: float
    y: float
    colour: str | tuple[int, int, int]
    radius: float
    id: str = ""
    size_class: str = ""


@dataclass(frozen=True)
class Occluder:
    """A vertical board standing on the floor at world (x, y), facing the camera."""

    x: float
    y: float
    width: float
    height: float
    colour: tuple[int, int, int] = (60, 60, 60)
    bottom: float = 0.0  # height of its lower edge above the floor (an arm hangs above it)


#: ``labels`` value of surface 0; surface k is ``SURFACE_LABEL - k``.
SURFACE_LABEL = -3


@dataclass(frozen=True)
class Texture:
    """How a surface looks: ``kind`` "plain", "wood", "check" or "print".

    ``colour`` is the main BGR colour; ``colour2`` the second one (late wood, the check's dark
    squares, the print's dots); ``scale`` the pattern's period in metres (wood: ring spacing;
    check: square side; print: dot spacing); ``seed`` makes the pattern repeatable.
    """

    kind: str = "plain"
    colour: tuple[int, int, int] = (150, 150, 150)
    colour2: tuple[int, int, int] | None = None
    scale: float = 0.01
    seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in ("plain", "wood", "check", "print"):
            raise ValueError(f"texture kind {self.kind!r}: use plain, wood, check or print")
        if not self.scale > 0:
            raise ValueError(f"texture scale must be > 0 m, got {self.scale!r}")


@dataclass(frozen=True)
class Surface:
    """A flat rectangle (or ellipse) lying on the floor, centred at world (x, y), ``length`` along ``yaw``."""

    x: float
    y: float
    length: float
    width: float
    texture: Texture = Texture()
    yaw: float = 0.0
    shape: str = "rect"  # or "ellipse"
    name: str = ""  # what it is (table, book, ...), for the ground truth


#: Texture tiles cover this many metres and repeat; 1 px = 1 mm.
_TILE_M = 0.512
_TILE_PX = 512


def _texture_tile(texture: Texture) -> np.ndarray:
    """The (512, 512, 3) float32 BGR tile of a texture (1 mm per pixel, repeating)."""
    rng = np.random.default_rng(texture.seed)
    c1 = np.asarray(texture.colour, np.float32)
    c2 = np.asarray(texture.colour2 if texture.colour2 is not None else texture.colour, np.float32)
    n = _TILE_PX
    u, v = np.meshgrid(np.arange(n, dtype=np.float32) * (_TILE_M / n), np.arange(n, dtype=np.float32) * (_TILE_M / n))
    if texture.kind == "plain":
        return np.broadcast_to(c1, (n, n, 3)).astype(np.float32)
    if texture.kind == "wood":
        # Planks 128 mm wide along u; in each, growth rings across it, warped along its length.
        plank = np.floor(v / 0.128)
        offset = rng.uniform(0, 1, 16)[plank.astype(int) % 16]
        k = 2 * np.pi / _TILE_M
        warp = (0.006 * np.sin(k * u + 6.0 * offset) + 0.002 * np.sin(4 * k * u + 2.0)
                + 0.001 * np.sin(9 * k * u + 11.0 * offset))
        phase = (v + warp) / texture.scale + 5.0 * offset
        frac = phase - np.floor(phase)
        late = np.clip((frac - 0.55) / 0.2, 0.0, 1.0) * np.clip((1.0 - frac) / 0.15, 0.0, 1.0)
        fine = rng.normal(0.0, 1.0, (n, n)).astype(np.float32)
        fine = cv2.GaussianBlur(fine, (0, 0), sigmaX=6.0, sigmaY=0.8) * 0.35  # streaks along the grain
        w = np.clip(late + 0.25 * fine, 0.0, 1.0)[..., None]
        tint = (1.0 + 0.06 * (offset - 0.5))[..., None]
        tile = (c1 * (1 - w) + c2 * w) * tint
        seam = (v % 0.128) < 0.0015
        tile[seam] *= 0.55
        return tile.astype(np.float32)
    if texture.kind == "check":
        a = (np.floor(u / texture.scale) % 2).astype(np.float32)
        b = (np.floor(v / texture.scale) % 2).astype(np.float32)
        w = (0.5 * (a + b))[..., None]  # gingham: light, mixed and dark squares
        return (c1 * (1 - w) + c2 * w).astype(np.float32)
    # print: dots of colour2 on colour, scattered on a jittered grid.
    tile = np.broadcast_to(c1, (n, n, 3)).astype(np.float32).copy()
    step = max(2, int(round(texture.scale * n / _TILE_M)))
    for gy in range(0, n, step):
        for gx in range(0, n, step):
            cx, cy = gx + rng.uniform(0, step), gy + rng.uniform(0, step)
            r = rng.uniform(0.15, 0.35) * step
            for dx in (-n, 0, n):
                for dy in (-n, 0, n):
                    cv2.circle(tile, (int(cx + dx), int(cy + dy)), int(r), tuple(float(x) for x in c2), -1, cv2.LINE_AA)
    return tile


def camera_effects(image: np.ndarray, blur: float = 0.0, jpeg_quality: int | None = None) -> np.ndarray:
    """What a webcam adds after the sensor: lens blur (Gaussian sigma in px) and JPEG compression."""
    out = image
    if blur > 0:
        out = cv2.GaussianBlur(out, (0, 0), blur)
    if jpeg_quality is not None:
        ok, data = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
        if not ok:
            raise RuntimeError("JPEG encoding failed")
        out = cv2.imdecode(data, cv2.IMREAD_COLOR)
    return out


@dataclass(frozen=True)
class CameraPose:
    """The robot's pose on the floor (world frame) and its neck tilt (rad, positive down)."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    neck_tilt: float = 0.45


@dataclass(frozen=True)
class Lighting:
    """Light level (1 = the room the templates were made in), and its unevenness.

    ``gradient`` g makes the gain run from level*(1-g) to level*(1+g) across the image along
    ``direction`` (rad in the image, 0 = darker left to brighter right). ``light`` is the
    direction the light comes from in the world frame (x, y, z).
    """

    level: float = 1.0
    gradient: float = 0.0
    direction: float = 0.0
    ambient: float = 0.35
    light: tuple[float, float, float] = (0.3, 0.5, 1.0)
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)  # BGR gains: colour of the light / white balance
    vignette: float = 0.0  # gain falls to 1 - vignette in the image corners

    @property
    def tinted(self) -> bool:
        return tuple(self.tint) != (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class ObjectTruth:
    """What the renderer knows about one object in the frame it drew."""

    id: str
    colour: str
    size_class: str
    projected: tuple[float, float] | None  # the sphere centre's pixel, None if behind the camera
    visible_centroid: tuple[float, float] | None  # centroid of its visible pixels
    visible_pixels: int
    silhouette_pixels: int
    visible_fraction: float
    bearing: float  # rad from the camera, left positive
    distance: float  # m from the base's front edge to the centre, along the robot's x axis


@dataclass
class RenderResult:
    """A rendered frame with its ground truth."""

    image: np.ndarray
    truth: list[ObjectTruth]
    labels: np.ndarray


@dataclass
class Renderer:
    """Renders frames for one camera model; keeps caches between frames (not thread-safe)."""

    camera: CameraModel
    wall_distance: float = 2.0  # m: the room is a cylinder around the camera
    _cache: dict = field(default_factory=dict, repr=False)
    _noise: np.ndarray | None = field(default=None, repr=False)
    _noise_sigma: float | None = field(default=None, repr=False)

    # -- the empty room ----------------------------------------------------------------------
    def _gain(self, lighting: Lighting) -> np.ndarray:
        key = ("gain", round(lighting.level, 3), round(lighting.gradient, 3), round(lighting.direction, 3),
               round(lighting.vignette, 3))
        gain = self._cache.get(key)
        if gain is None:
            cam = self.camera
            u = (np.arange(cam.width, dtype=np.float32) / max(cam.width - 1, 1) - 0.5) * 2
            v = (np.arange(cam.height, dtype=np.float32) / max(cam.height - 1, 1) - 0.5) * 2
            along = math.cos(lighting.direction) * u[None, :] + math.sin(lighting.direction) * v[:, None]
            gain = (lighting.level * (1.0 + lighting.gradient * along)).astype(np.float32)
            if lighting.vignette:
                gain = gain * (1.0 - lighting.vignette * 0.5 * (u[None, :] ** 2 + v[:, None] ** 2))
            gain = np.clip(gain, 0.0, None)
            self._cache[key] = gain
        return gain

    def _floor(self, tilt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per pixel at a neck tilt: floor mask, where its ray meets the floor (base x, y), distance shade, skirting."""
        key = ("floor", round(tilt, 3))
        geo = self._cache.get(key)
        if geo is None:
            cam = self.camera
            u, v = np.meshgrid(np.arange(cam.width, dtype=np.float64), np.arange(cam.height, dtype=np.float64))
            rays = np.stack(((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones_like(u)), axis=-1)
            rays = rays @ cam.optical_to_base(tilt).T
            horizontal = np.hypot(rays[..., 0], rays[..., 1])
            z0 = cam.camera_position(tilt)[2]
            with np.errstate(divide="ignore", invalid="ignore"):
                floor_range = np.where(rays[..., 2] < 0, z0 * horizontal / -rays[..., 2], np.inf)
                t = np.where(rays[..., 2] < 0, z0 / -rays[..., 2], 0.0)
            floor = floor_range < self.wall_distance
            # Floor darkens a little with distance; the wall has a skirting board at its foot.
            shade_floor = np.clip(1.05 - 0.12 * floor_range, 0.7, 1.05)[..., None]
            wall_height = z0 + self.wall_distance * rays[..., 2] / np.maximum(horizontal, 1e-9)
            skirting = (~floor) & (wall_height < 0.06)
            cam_x = cam.camera_position(tilt)[0]
            xb = np.where(floor, cam_x + t * rays[..., 0], 0.0)
            yb = np.where(floor, t * rays[..., 1], 0.0)
            geo = (floor, xb, yb, shade_floor, skirting)
            self._cache[key] = geo
        return geo

    def _room(self, tilt: float, lighting: Lighting) -> np.ndarray:
        key = ("room", round(tilt, 3), round(lighting.level, 3), round(lighting.gradient, 3),
               round(lighting.direction, 3), round(lighting.vignette, 3), tuple(round(t, 4) for t in lighting.tint))
        room = self._cache.get(key)
        if room is None:
            if len(self._cache) > 64:
                self._cache.clear()
            floor, _xb, _yb, shade_floor, skirting = self._floor(tilt)
            img = np.where(floor[..., None], FLOOR_BGR * shade_floor, WALL_BGR)
            img = np.where(skirting[..., None], SKIRTING_BGR, img)
            img = img * self._gain(lighting)[..., None]
            if lighting.tinted:
                img = img * np.asarray(lighting.tint, np.float32)
            room = np.clip(img, 0, 255).astype(np.uint8)
            self._cache[key] = room
        return room

    def _tile(self, texture: Texture) -> np.ndarray:
        key = ("tile", texture)
        tile = self._cache.get(key)
        if tile is None:
            tile = self._cache[key] = _texture_tile(texture)
        return tile

    def _draw_surfaces(self, image: np.ndarray, labels: np.ndarray, surfaces: Sequence[Surface], pose: CameraPose,
                       lighting: Lighting) -> None:
        floor, xb, yb, shade_floor, _skirting = self._floor(pose.neck_tilt)
        cam = self.camera
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        gain = self._gain(lighting)
        tint = np.asarray(lighting.tint, np.float32) if lighting.tinted else None
        scale = _TILE_PX / _TILE_M
        rot = cam.optical_to_base(pose.neck_tilt)
        cam_pos = cam.camera_position(pose.neck_tilt)
        for k, surf in enumerate(surfaces):
            cy, sy = math.cos(surf.yaw), math.sin(surf.yaw)
            # The image box of the surface's corners (all of the frame when one is behind the camera).
            half = np.array([[su * surf.length / 2, sv * surf.width / 2] for su in (-1, 1) for sv in (-1, 1)])
            wxy = np.column_stack((surf.x + cy * half[:, 0] - sy * half[:, 1], surf.y + sy * half[:, 0] + cy * half[:, 1]))
            dx, dy = wxy[:, 0] - pose.x, wxy[:, 1] - pose.y
            base = np.column_stack((c * dx + s * dy, -s * dx + c * dy, np.zeros(4)))
            opt = (base - cam_pos) @ rot
            if np.all(opt[:, 2] > 0.01):
                px = cam.project(opt)
                u0, v0 = np.clip(np.floor(px.min(axis=0)).astype(int) - 1, 0, (cam.width, cam.height))
                u1, v1 = np.clip(np.ceil(px.max(axis=0)).astype(int) + 2, 0, (cam.width, cam.height))
            else:
                u0, v0, u1, v1 = 0, 0, cam.width, cam.height
            if u0 >= u1 or v0 >= v1:
                continue
            win = (slice(v0, v1), slice(u0, u1))
            xw, yw = xb[win], yb[win]
            du = pose.x + c * xw - s * yw - surf.x
            dv = pose.y + s * xw + c * yw - surf.y
            lu = cy * du + sy * dv
            lv = -sy * du + cy * dv
            if surf.shape == "ellipse":
                inside = floor[win] & ((lu / (surf.length / 2)) ** 2 + (lv / (surf.width / 2)) ** 2 <= 1.0)
            else:
                inside = floor[win] & (np.abs(lu) <= surf.length / 2) & (np.abs(lv) <= surf.width / 2)
            count = int(np.count_nonzero(inside))
            if not count:
                continue
            # remap wants 2-D maps under 32767 a side: lay the pixels out in rows of 1024.
            rows = -(-count // 1024)
            mu = np.zeros(rows * 1024, np.float32)
            mv = np.zeros(rows * 1024, np.float32)
            mu[:count] = (lu[inside] + surf.length) * scale % _TILE_PX
            mv[:count] = (lv[inside] + surf.width) * scale % _TILE_PX
            colour = cv2.remap(self._tile(surf.texture), mu.reshape(rows, 1024), mv.reshape(rows, 1024),
                               cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT).reshape(-1, 3)[:count]
            g = (gain[win][inside] * shade_floor[win][inside][:, 0])[:, None]
            if tint is not None:
                g = g * tint
            image[win][inside] = np.clip(colour * g, 0, 255).astype(np.uint8)
            labels[win][inside] = SURFACE_LABEL - k

    # -- one frame --------------------------------------------------------------------------
    def render(self, objects: Sequence[SceneObject], pose: CameraPose, lighting: Lighting = Lighting(),
               noise: float = 0.0, occluders: Sequence[Occluder] = (),
               rng: np.random.Generator | None = None, surfaces: Sequence[Surface] = ()) -> RenderResult:
        """Draw one frame; see the module docstring."""
        cam = self.camera
        tilt = pose.neck_tilt
        image = self._room(tilt, lighting).copy()
        gain = self._gain(lighting)
        if lighting.tinted:
            gain = gain[..., None] * np.asarray(lighting.tint, np.float32)
        labels = np.full((cam.height, cam.width), -1, np.int16)
        if surfaces:
            self._draw_surfaces(image, labels, surfaces, pose, lighting)
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)

        def to_base(x: float, y: float) -> tuple[float, float]:
            dx, dy = x - pose.x, y - pose.y
            return c * dx + s * dy, -s * dx + c * dy

        rot = cam.optical_to_base(tilt)
        cam_pos = cam.camera_position(tilt)
        light_world = np.asarray(lighting.light, np.float64)
        lx, ly = c * light_world[0] + s * light_world[1], -s * light_world[0] + c * light_world[1]
        light_opt = np.array((lx, ly, light_world[2])) @ rot
        light_opt /= np.linalg.norm(light_opt)

        items = []  # (depth, kind, index, data)
        for i, obj in enumerate(objects):
            bx, by = to_base(obj.x, obj.y)
            centre = (np.array((bx, by, obj.radius)) - cam_pos) @ rot
            items.append((float(np.linalg.norm(centre)), 0, i, centre))
        for k, occ in enumerate(occluders):
            bx, by = to_base(occ.x, occ.y)
            centre = (np.array((bx, by, occ.bottom + occ.height / 2)) - cam_pos) @ rot
            items.append((float(np.linalg.norm(centre)), 1, k, (bx, by)))
        silhouettes: dict[int, tuple[int, tuple[int, int, int, int] | None]] = {}
        projected: dict[int, tuple[float, float]] = {}
        for _depth, kind, idx, data in sorted(items, key=lambda it: -it[0]):
            if kind == 0:
                obj = objects[idx]
                colour = np.asarray(PALETTE[obj.colour] if isinstance(obj.colour, str) else obj.colour, np.float32)
                sil = self._draw_sphere(image, labels, gain, data, obj.radius, colour, light_opt, idx,
                                        lighting.ambient)
                silhouettes[idx] = sil
                if data[2] > 1e-6:
                    p = cam.project(data[None, :])[0]
                    projected[idx] = (float(p[0]), float(p[1]))
            else:
                self._draw_board(image, labels, gain, occluders[idx], data, cam_pos, rot)
        if noise > 0:
            image = cv2.add(image, self._noise_frame(image.shape, float(noise), rng), dtype=cv2.CV_8U)
        truth = []
        for i, obj in enumerate(objects):
            bx, by = to_base(obj.x, obj.y)
            sil, box = silhouettes.get(i, (0, None))
            count, centroid = 0, None
            if box is not None:
                v0, v1, u0, u1 = box
                visible = (labels[v0:v1, u0:u1] == i).view(np.uint8)
                m = cv2.moments(visible, binaryImage=True)
                count = int(round(m["m00"]))
                if count:
                    centroid = (u0 + m["m10"] / m["m00"], v0 + m["m01"] / m["m00"])
            name = obj.colour if isinstance(obj.colour, str) else ""
            truth.append(ObjectTruth(obj.id, name, obj.size_class, projected.get(i), centroid, count, sil,
                                     count / sil if sil else 0.0, math.atan2(by, bx - cam_pos[0]),
                                     bx - cam.base_front))
        return RenderResult(image, truth, labels)

    def _noise_frame(self, shape: tuple[int, ...], sigma: float, rng: np.random.Generator | None) -> np.ndarray:
        # Drawing a fresh Gaussian frame costs ~3 ms (more than the rest of a frame), so a bank
        # of two frames' worth is drawn once per sigma and each frame takes a random window of it.
        size = int(np.prod(shape))
        if self._noise is None or self._noise.size < 2 * size or self._noise_sigma != sigma:
            gen = rng if rng is not None else np.random.default_rng(0)
            self._noise = np.round(gen.normal(0.0, sigma, 2 * size)).astype(np.int16)
            self._noise_sigma = sigma
        gen = rng if rng is not None else np.random.default_rng()
        start = int(gen.integers(0, self._noise.size - size))
        return self._noise[start:start + size].reshape(shape)

    def _draw_sphere(self, image: np.ndarray, labels: np.ndarray, gain: np.ndarray, centre: np.ndarray,
                     radius: float, colour: np.ndarray, light: np.ndarray, index: int,
                     ambient: float) -> tuple[int, tuple[int, int, int, int] | None]:
        cam = self.camera
        if centre[2] <= radius * 1.01:
            return 0, None  # touching or behind the camera: nothing sensible to draw
        # The sphere's bounding cube projects to a box that holds the whole silhouette.
        corners = centre + radius * np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        px = cam.project(corners)
        u0, v0 = np.floor(px.min(axis=0)).astype(int)
        u1, v1 = np.ceil(px.max(axis=0)).astype(int) + 1
        if u1 - u0 > 4 * cam.width or v1 - v0 > 4 * cam.height:
            return 0, None
        # float32 is plenty for a pixel grid and halves the cost of the per-pixel maths.
        centre = centre.astype(np.float32)
        radius = np.float32(radius)
        uu = np.arange(u0, u1, dtype=np.float32)
        vv = np.arange(v0, v1, dtype=np.float32)
        dx = (uu - cam.cx) / cam.fx
        dy = (vv - cam.cy) / cam.fy
        # Ray d = (dx, dy, 1); |t d - C|^2 = r^2 has a root where b^2 - a c >= 0.
        a = dx[None, :] ** 2 + dy[:, None] ** 2 + 1.0
        b = dx[None, :] * centre[0] + dy[:, None] * centre[1] + centre[2]
        cc = np.float32(centre @ centre - radius * radius)
        disc = b * b - a * cc
        inside = disc >= 0
        silhouette = int(np.count_nonzero(inside))
        # Clip to the image.
        cu0, cv0 = max(u0, 0), max(v0, 0)
        cu1, cv1 = min(u1, cam.width), min(v1, cam.height)
        if cu0 >= cu1 or cv0 >= cv1:
            return silhouette, None
        sl = (slice(cv0 - v0, cv1 - v0), slice(cu0 - u0, cu1 - u0))
        inside_c = inside[sl]
        if not inside_c.any():
            return silhouette, None
        t = (b[sl] - np.sqrt(np.where(inside_c, disc[sl], 0.0))) / a[sl]
        px_x = t * dx[None, cu0 - u0:cu1 - u0]
        px_y = t * dy[cv0 - v0:cv1 - v0, None]
        nx, ny, nz = (px_x - centre[0]) / radius, (px_y - centre[1]) / radius, (t - centre[2]) / radius
        lambert = np.clip(nx * light[0] + ny * light[1] + nz * light[2], 0.0, 1.0)
        # Blinn-Phong highlight: half-vector between the light and the view direction (-P).
        view_norm = np.sqrt(px_x ** 2 + px_y ** 2 + t ** 2)
        hx, hy, hz = light[0] - px_x / view_norm, light[1] - px_y / view_norm, light[2] - t / view_norm
        hn = np.sqrt(hx * hx + hy * hy + hz * hz)
        spec = np.clip((nx * hx + ny * hy + nz * hz) / hn, 0.0, 1.0) ** 40 * 90.0
        shade = ambient + (1 - ambient) * lambert
        g = gain[cv0:cv1, cu0:cu1]
        pixel = (colour[None, None, :] * shade[..., None] + spec[..., None]) * (g[..., None] if g.ndim == 2 else g)
        region = image[cv0:cv1, cu0:cu1]
        region[inside_c] = np.clip(pixel[inside_c], 0, 255).astype(np.uint8)
        labels[cv0:cv1, cu0:cu1][inside_c] = index
        return silhouette, (cv0, cv1, cu0, cu1)

    def _draw_board(self, image: np.ndarray, labels: np.ndarray, gain: np.ndarray, occ: Occluder,
                    base_xy: tuple[float, float], cam_pos: np.ndarray, rot: np.ndarray) -> None:
        bx, by = base_xy
        # Face the camera: the board's width runs perpendicular to the line of sight.
        los = np.array((bx - cam_pos[0], by - cam_pos[1]))
        norm = float(np.linalg.norm(los))
        if norm < 1e-6:
            return
        side = np.array((-los[1], los[0])) / norm * occ.width / 2
        corners = np.array([(bx - side[0], by - side[1], occ.bottom), (bx + side[0], by + side[1], occ.bottom),
                            (bx + side[0], by + side[1], occ.bottom + occ.height),
                            (bx - side[0], by - side[1], occ.bottom + occ.height)])
        opt = (corners - cam_pos) @ rot
        if (opt[:, 2] <= 0.01).any():
            return
        poly = np.round(self.camera.project(opt)).astype(np.int32)
        colour = np.asarray(occ.colour, np.float32)
        h, w = labels.shape
        x0, y0 = np.clip(poly.min(axis=0), 0, (w, h))
        x1, y1 = np.clip(poly.max(axis=0) + 1, 0, (w, h))
        if x0 >= x1 or y0 >= y1:
            return
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.fillConvexPoly(mask, poly - (x0, y0), 1)
        sel = mask.astype(bool)
        region = image[y0:y1, x0:x1]
        g = gain[y0:y1, x0:x1][sel]
        region[sel] = np.clip(colour[None, :] * (g[:, None] if g.ndim == 1 else g), 0, 255).astype(np.uint8)
        labels[y0:y1, x0:x1][sel] = -2


_DEFAULT: dict[tuple, Renderer] = {}


def render(objects: Sequence[SceneObject], pose: CameraPose, camera: CameraModel, **kwargs) -> RenderResult:
    """Render one frame with a renderer cached per camera model (see ``Renderer.render``)."""
    key = (camera,)
    if key not in _DEFAULT:
        _DEFAULT[key] = Renderer(camera)
    return _DEFAULT[key].render(objects, pose, **kwargs)
