"""Seeded evaluation corpora for perception: rooms the templates were not made in, and sounds over speech.

``scene_corpus`` renders frames through hw/camera.yaml's model (playmates_sim.render) with the
things a real room adds: wooden and patterned tables, brown books (flat and standing),
cardboard, hands, distractor spheres, a pole in front of an object, same-colour objects close
together, light levels, uneven light, vignetting, white balance away from the calibration
frames, sensor noise, lens blur and JPEG, at several neck tilts. ``calibration_frames`` draws
the few frames a user would calibrate from (one room, one light). ``sound_corpus`` builds
audio with its ground truth: rattles over room, fan, servo and speech noise at a set SNR,
rattles under speech, rattles clipped at full scale, and the sounds that must not be taken
for a rattle (speech, claps, knocks, servo whine, fans).

Everything is a function of a seed: tests build small corpora, ``playmates perception
evaluate`` bigger ones (docs/perception.md). Nothing here scores; playmates.perception.evaluate
does.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from playmates.perception.camera import CameraModel
from playmates_sim import audio_synth as synth
from playmates_sim.render import (
    CameraPose,
    Lighting,
    Occluder,
    Renderer,
    RenderResult,
    SceneObject,
    Surface,
    Texture,
    camera_effects,
)

#: Table tops (textures) of the scene corpus, by name. "floor" is the renderer's grey floor.
TABLES: dict[str, Texture | None] = {
    "floor": None,
    "oak": Texture("wood", (105, 155, 200), (75, 120, 170), 0.008, seed=1),
    "walnut": Texture("wood", (60, 85, 120), (40, 60, 90), 0.006, seed=2),
    "cherry": Texture("wood", (65, 100, 160), (45, 70, 125), 0.007, seed=3),
    "check": Texture("check", (195, 210, 222), (95, 115, 140), 0.025, seed=4),
    "print": Texture("print", (180, 192, 200), (120, 150, 130), 0.045, seed=5),
}

#: Background things on the table (BGR), by name: what a colour template must not take.
CLUTTER: dict[str, tuple[int, int, int]] = {
    "brown book": (50, 80, 125),
    "red-brown book": (45, 58, 112),
    "cardboard": (95, 140, 180),
    "light skin": (135, 165, 215),
    "medium skin": (100, 135, 185),
    "dark skin": (70, 100, 150),
}

#: The four template colours of the paper (playmates_sim.render.PALETTE names) and the others.
COLOURS = ("pink", "blue", "green", "orange")
DISTRACTORS = ("red", "yellow", "purple", "white")
SIZES = {"small": 0.03, "large": 0.06}

#: White balance away from the calibration frames: BGR gains.
WHITE_BALANCE: dict[str, tuple[float, float, float]] = {
    "neutral": (1.0, 1.0, 1.0),
    "warm": (0.9, 1.0, 1.1),
    "cool": (1.1, 1.0, 0.91),
}
#: Stronger casts, for white-balance correction (the detector's grey-world or patch option).
STRONG_WHITE_BALANCE: dict[str, tuple[float, float, float]] = {
    "tungsten": (0.72, 1.0, 1.3),
    "shade": (1.3, 1.0, 0.78),
}

LIGHT_LEVELS = (0.5, 0.75, 1.0, 1.3)
#: Objects of one colour keep at least this many pixels (at 640x480) of background between them.
TOUCH_PX = 6
NECK_TILTS = (0.2, 0.45, 0.7, 0.95)


@dataclass
class SceneFrame:
    """One rendered corpus frame with what it shows and under which conditions."""

    image: np.ndarray
    tilt: float
    render: RenderResult
    surfaces: list[Surface]
    conditions: dict[str, object]
    occluders: list[Occluder] = field(default_factory=list)

    def surface_name(self, label: int) -> str:
        """What a label of ``render.labels`` shows: an object id, a surface's name, 'occluder' or 'room'."""
        if label >= 0:
            t = self.render.truth[label]
            return t.id or t.colour or "object"
        if label == -1:
            return "room"
        if label == -2:
            return "occluder"
        return self.surfaces[-3 - label].name or "surface"


def _visible(camera: CameraModel, tilt: float, x: float, y: float, radius: float, margin: float) -> bool:
    centre = camera.base_to_optical(np.array([[x, y, radius]]), tilt)[0]
    if centre[2] <= 0.05:
        return False
    u, v = camera.project(centre[None, :])[0]
    r_px = camera.fx * radius / centre[2]
    return (margin + r_px <= u <= camera.width - margin - r_px) and (margin + r_px <= v <= camera.height - margin - r_px)


def _floor_point(camera: CameraModel, tilt: float, u: float, v: float) -> tuple[float, float] | None:
    ray = camera.pixel_rays(np.array([[u, v]]), tilt)[0]
    if ray[2] >= -1e-3:
        return None
    cam = camera.camera_position(tilt)
    t = cam[2] / -ray[2]
    x, y = cam[0] + t * ray[0], t * ray[1]
    return (float(x), float(y)) if 0.05 < x < 1.8 else None


def _image_circle(camera: CameraModel, tilt: float, x: float, y: float, radius: float) -> tuple[float, float, float]:
    centre = camera.base_to_optical(np.array([[x, y, radius]]), tilt)[0]
    u, v = camera.project(centre[None, :])[0]
    return float(u), float(v), float(camera.fx * radius / math.sqrt(max(centre @ centre - radius ** 2, 1e-9)))


def _place(rng: np.random.Generator, camera: CameraModel, tilt: float, radius: float,
           placed: list[tuple[float, float, float]], gap: tuple[float, float] | None = None,
           near: tuple[float, float, float] | None = None, tries: int = 60,
           apart: Sequence[tuple[float, float, float]] = ()) -> tuple[float, float] | None:
    """A floor point in view for a sphere of ``radius`` that keeps clear of the ones placed (3-D),
    and whose image stays at least 3 px clear of the ``apart`` spheres (same colour: background
    must show between them)."""
    for _ in range(tries):
        if near is not None and gap is not None:
            # Beside ``near``, surface to surface ``gap`` metres, in a random direction.
            ang = rng.uniform(0, 2 * math.pi)
            d = near[2] + radius + rng.uniform(*gap)
            x, y = near[0] + d * math.cos(ang), near[1] + d * math.sin(ang)
        else:
            p = _floor_point(camera, tilt, rng.uniform(0.1, 0.9) * camera.width, rng.uniform(0.15, 0.95) * camera.height)
            if p is None:
                continue
            x, y = p
        if not _visible(camera, tilt, x, y, radius, 4.0):
            continue
        if not all(math.hypot(x - px, y - py) > pr + radius + 0.01 for px, py, pr in placed):
            continue
        u, v, r = _image_circle(camera, tilt, x, y, radius)
        if all(math.hypot(u - au, v - av) > r + ar + 3.0
               for au, av, ar in (_image_circle(camera, tilt, *a) for a in apart)):
            return x, y
    return None


def _touching_same_colour(result: RenderResult, scene: list[SceneObject]) -> int | None:
    """The index of an object whose visible pixels come within ``TOUCH_PX`` of those of another of its colour."""
    import cv2

    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * TOUCH_PX + 1, 2 * TOUCH_PX + 1))
    for j in range(len(scene)):
        for i in range(j):
            if scene[i].colour != scene[j].colour:
                continue
            a = (result.labels == i).astype(np.uint8)
            if not a.any():
                continue
            if np.any(cv2.dilate(a, kernel).astype(bool) & (result.labels == j)):
                return j
    return None


def scene_frame(renderer: Renderer, rng: np.random.Generator, table: str, light: float, tilt: float,
                white_balance: str = "neutral", effects: bool = True, clutter: bool = True,
                objects: int | None = None, distractors: float = 0.25,
                colours: Sequence[str] = ()) -> SceneFrame:
    """One frame of the scene corpus (see the module docstring); the robot at the origin facing +x.
    ``colours`` fixes the colours of the first objects (the rest are drawn)."""
    cam = renderer.camera
    wb = {**WHITE_BALANCE, **STRONG_WHITE_BALANCE}[white_balance]
    placed: list[tuple[float, float, float]] = []
    scene: list[SceneObject] = []
    n = int(rng.integers(2, 6)) if objects is None else objects
    for i in range(n):
        colour = str(rng.choice(COLOURS))
        size = str(rng.choice(list(SIZES)))
        radius = SIZES[size]
        spot = None
        if i < len(colours):
            colour = colours[i]
        elif scene and rng.uniform() < 0.35:
            # A second object of the same colour close to one placed already: the two must stay two blobs.
            other = scene[int(rng.integers(len(scene)))]
            colour = other.colour if isinstance(other.colour, str) else colour
            same = [(o.x, o.y, o.radius) for o in scene if o.colour == colour]
            spot = _place(rng, cam, tilt, radius, placed, gap=(0.008, 0.05), near=(other.x, other.y, other.radius),
                          apart=same)
        if spot is None:
            same = [(o.x, o.y, o.radius) for o in scene if o.colour == colour]
            spot = _place(rng, cam, tilt, radius, placed, apart=same)
        if spot is None:
            continue
        placed.append((spot[0], spot[1], radius))
        scene.append(SceneObject(spot[0], spot[1], colour, radius, f"{size}-{colour}-{i}", size))
    surfaces: list[Surface] = []
    occluders: list[Occluder] = []
    texture = TABLES[table]
    if texture is not None:
        surfaces.append(Surface(0.9, 0.0, 2.2, 2.4, texture, yaw=float(rng.uniform(-0.3, 0.3)), name=table))
    if clutter:
        for _ in range(int(rng.integers(1, 4))):
            kind = str(rng.choice(list(CLUTTER)))
            p = _floor_point(cam, tilt, rng.uniform(0.05, 0.95) * cam.width, rng.uniform(0.1, 1.0) * cam.height)
            if p is None:
                continue
            if "skin" in kind:
                size = (float(rng.uniform(0.15, 0.19)), float(rng.uniform(0.08, 0.1)))
                shape = "ellipse"
            elif "book" in kind:
                size = (float(rng.uniform(0.17, 0.26)), float(rng.uniform(0.12, 0.18)))
                shape = "rect"
            else:
                size = (float(rng.uniform(0.2, 0.35)), float(rng.uniform(0.15, 0.3)))
                shape = "rect"
            surfaces.append(Surface(p[0], p[1], size[0], size[1], Texture("plain", CLUTTER[kind]),
                                    yaw=float(rng.uniform(-1, 1)), shape=shape, name=kind))
        if rng.uniform() < 0.4:
            # A book standing upright, its cover towards the camera.
            p = _floor_point(cam, tilt, rng.uniform(0.1, 0.9) * cam.width, rng.uniform(0.2, 0.6) * cam.height)
            if p is not None:
                kind = str(rng.choice(["brown book", "red-brown book"]))
                occluders.append(Occluder(p[0] + 0.3, p[1], float(rng.uniform(0.15, 0.22)), float(rng.uniform(0.2, 0.28)),
                                          CLUTTER[kind]))
        for colour in DISTRACTORS:
            if rng.uniform() < distractors:
                radius = float(rng.choice(list(SIZES.values())))
                spot = _place(rng, cam, tilt, radius, placed)
                if spot is not None:
                    placed.append((spot[0], spot[1], radius))
                    scene.append(SceneObject(spot[0], spot[1], colour, radius, f"distractor-{colour}"))
    if scene and rng.uniform() < 0.3:
        # A pole (a partner's arm) between the camera and one object.
        target = scene[int(rng.integers(len(scene)))]
        cam_x = cam.camera_position(tilt)[0]
        f = float(rng.uniform(0.55, 0.8))
        side = float(rng.uniform(-0.6, 0.6)) * target.radius
        occluders.append(Occluder(cam_x + f * (target.x - cam_x), f * (target.y + side), 0.015, 0.45,
                                  (60, 60, 60)))
    # Few distinct values of what the renderer caches by (the empty room's light, the noise bank).
    lighting = Lighting(light, float(rng.choice([0.0, 0.2, 0.4])), float(rng.choice(np.linspace(-math.pi, math.pi, 8,
                                                                                                    endpoint=False))),
                        tint=wb, vignette=float(rng.choice([0.0, 0.15, 0.3])) if effects else 0.0)
    noise = float(rng.choice([2.0, 3.0, 4.0, 5.0]))
    pose = CameraPose(0.0, 0.0, 0.0, tilt)
    while True:
        result = renderer.render(scene, pose, lighting, noise=noise, occluders=occluders, rng=rng, surfaces=surfaces)
        touching = _touching_same_colour(result, scene)
        if touching is None:
            break
        # Objects of one colour whose images touch are one blob by any account: keep background between them.
        del scene[touching]
    image = result.image
    blur, quality = 0.0, None
    if effects:
        blur = float(rng.uniform(0.0, 1.0))
        quality = int(rng.integers(75, 96))
        image = camera_effects(image, blur, quality)
    conditions = {"table": table, "light": light, "tilt": tilt, "white_balance": white_balance,
                  "gradient": lighting.gradient, "noise": noise, "blur": blur, "jpeg": quality or 0}
    return SceneFrame(image, tilt, result, surfaces, conditions, occluders)


def scene_corpus(camera: CameraModel, seed: int, tables: Sequence[str] = tuple(TABLES),
                 lights: Sequence[float] = LIGHT_LEVELS, tilts: Sequence[float] = NECK_TILTS,
                 white_balances: Sequence[str] = tuple(WHITE_BALANCE), per_cell: int = 1,
                 renderer: Renderer | None = None) -> Iterator[SceneFrame]:
    """Frames for every table x light level, ``per_cell`` each, tilt and white balance drawn per frame."""
    renderer = renderer or Renderer(camera)
    rng = np.random.default_rng(seed)
    for table in tables:
        for light in lights:
            for _ in range(per_cell):
                tilt = float(rng.choice(tilts))
                wb = str(rng.choice(list(white_balances)))
                yield scene_frame(renderer, rng, table, light, tilt, wb)


def calibration_frames(camera: CameraModel, seed: int = 0, tables: Sequence[str] = ("oak", "floor"), count: int = 4,
                       light: float = 1.0, tilt: float = 0.45, renderer: Renderer | None = None) -> list[SceneFrame]:
    """The photos a user calibrates from: one light, the room's tables, every colour in view, with the
    room's clutter and other toys (most distractor colours in most frames)."""
    renderer = renderer or Renderer(camera)
    rng = np.random.default_rng(seed)
    frames = []
    for k in range(count):
        # Everything the room holds in view: every template colour, and most distractors (the
        # negatives calibration learns from).
        frames.append(scene_frame(renderer, rng, tables[k % len(tables)], light, tilt, "neutral", effects=True,
                                  objects=5, distractors=0.6, colours=COLOURS))
    return frames


# -- sound ---------------------------------------------------------------------------------------

#: Kinds of background a rattle is heard against, and of sounds that are not rattles.
NOISES = ("room", "fan", "servo", "speech")
NON_RATTLES = ("speech", "loud speech", "clipped speech", "clap", "knock", "servo", "fan")


@dataclass
class SoundClip:
    """A stretch of audio with its ground truth."""

    audio: np.ndarray  # float32, may exceed [-1, 1] before to_int16 clips it
    sample_rate: int
    kind: str  # "rattle/<noise>", "rattle/clipped", or a non-rattle kind
    rattles: list[tuple[float, float]] = field(default_factory=list)
    snr_db: float = math.nan

    @property
    def duration(self) -> float:
        return len(self.audio) / self.sample_rate


_SPEECH_CACHE: dict[tuple[str, str, int], np.ndarray] = {}


def _speech(rng: np.random.Generator, rate: int) -> np.ndarray:
    text = str(rng.choice(synth.SENTENCES))
    voice = str(rng.choice(["en", "en-us", "en-gb"]))
    pitch = int(rng.choice([30, 45, 60, 75]))
    key = (text, voice, pitch)
    if key not in _SPEECH_CACHE:
        _SPEECH_CACHE[key] = synth.speech(text, rate, voice=voice, pitch=pitch)
    return _SPEECH_CACHE[key]


def _background(rng: np.random.Generator, rate: int, kind: str, duration: float, room: np.ndarray) -> np.ndarray:
    """An interferer of ``kind`` (without the room noise), as long as ``duration``, at its natural level."""
    n = len(room)
    if kind == "room":
        return np.zeros(n, np.float32)
    if kind == "fan":
        return synth.fan_noise(rng, rate, duration, level_dbfs=float(rng.uniform(-45, -35)))[:n]
    if kind == "servo":
        speeds = rng.uniform(0.5, 6.0, 5)
        return synth.servo_whine(rng, rate, duration, speed=speeds, level_dbfs=float(rng.uniform(-40, -30)))[:n]
    if kind == "speech":
        out = np.zeros(n, np.float32)
        t = 0.0
        while t < duration:
            s = _speech(rng, rate)
            out = synth.mix_at(out, s, t, rate)
            t += len(s) / rate + float(rng.uniform(0.05, 0.3))
        return out
    raise ValueError(f"unknown background {kind!r}")


def rattle_clip(rng: np.random.Generator, rate: int, noise: str, snr_db: float, clipped: bool = False,
                room_dbfs: float = -50.0) -> SoundClip:
    """A 3 s clip with one rattle at 1 s over room noise plus ``noise``; SNR against all of the background
    over the rattle's span (broadband). ``clipped``: the rattle peaks 1.5-16 times above full scale."""
    duration = 3.0
    room = synth.room_noise(rng, rate, duration, room_dbfs)
    other = _background(rng, rate, noise, duration, room)
    if noise == "speech":
        other = other * synth.db_to_rms(float(rng.uniform(-40, -25))) / max(float(np.sqrt(np.mean(other ** 2))), 1e-9)
    background = (room + other).astype(np.float32)
    sound = synth.rattle(rng, rate)
    at = 1.0 + float(rng.uniform(-0.1, 0.1))
    start = int(at * rate)
    span = background[start:start + len(sound)]
    if clipped:
        gain = float(np.exp(rng.uniform(math.log(1.5), math.log(16.0)))) / max(float(np.max(np.abs(sound))), 1e-9)
        snr = 10 * math.log10(float(np.mean((gain * sound) ** 2)) / float(np.mean(span ** 2)))
    else:
        gain = synth.snr_gain(sound, span, snr_db)
        snr = snr_db
    audio = synth.mix_at(background, sound, at, rate, gain)
    kind = "rattle/clipped" if clipped else f"rattle/{noise}"
    return SoundClip(audio, rate, kind, [(at, len(sound) / rate)], snr)


def non_rattle_clip(rng: np.random.Generator, rate: int, kind: str, duration: float = 30.0,
                    room_dbfs: float = -50.0) -> SoundClip:
    """``duration`` seconds of a sound that is not a rattle, over room noise."""
    room = synth.room_noise(rng, rate, duration, room_dbfs)
    audio = room.copy()
    if kind in ("speech", "loud speech", "clipped speech"):
        speech = _background(rng, rate, "speech", duration, room)
        level = {"speech": float(rng.uniform(-40, -30)), "loud speech": float(rng.uniform(-30, -18)),
                 "clipped speech": -6.0}[kind]
        speech = speech * synth.db_to_rms(level) / max(float(np.sqrt(np.mean(speech ** 2))), 1e-9)
        if kind == "clipped speech":
            speech = speech * 4.0  # peaks far over full scale: to_int16 clips them
        audio = audio + speech
    elif kind in ("clap", "knock"):
        t = 0.5
        while t < duration - 1.0:
            if kind == "clap":
                burst = synth.clap(rng, rate, level_dbfs=float(rng.uniform(-30, -5)))
                if rng.uniform() < 0.3:  # a double clap
                    burst = synth.mix_at(np.concatenate((burst, np.zeros(int(0.3 * rate), np.float32))),
                                         synth.clap(rng, rate, float(rng.uniform(-30, -5))), 0.15 + 0.1 * rng.uniform(), rate)
            else:
                burst = synth.knock(rng, rate, knocks=int(rng.integers(1, 5)), level_dbfs=float(rng.uniform(-30, -5)))
            audio = synth.mix_at(audio, burst, t, rate)
            t += len(burst) / rate + float(rng.uniform(0.8, 2.0))
    elif kind in ("servo", "fan"):
        audio = audio + _background(rng, rate, kind, duration, room)
        if kind == "servo":
            # The arm starting and stopping: whine bursts with clicks of the gears.
            for t in np.arange(0.5, duration - 1.0, 2.5):
                burst = synth.servo_whine(rng, rate, float(rng.uniform(0.4, 1.5)), speed=rng.uniform(0.5, 6.0, 3),
                                          level_dbfs=float(rng.uniform(-30, -18)))
                audio = synth.mix_at(audio, burst, float(t), rate)
    else:
        raise ValueError(f"unknown non-rattle kind {kind!r}; use one of {', '.join(NON_RATTLES)}")
    return SoundClip(audio.astype(np.float32), rate, kind)


def sound_corpus(seed: int, rate: int = 16000, snrs: Sequence[float] = (5.0, 10.0, 20.0), per_cell: int = 4,
                 clipped: int = 8, non_rattle_seconds: float = 60.0,
                 speech_seconds: float = 120.0) -> Iterator[SoundClip]:
    """Rattle clips for every noise kind x SNR (``per_cell`` each) and ``clipped`` clipped ones, then
    the non-rattle kinds (``non_rattle_seconds`` each; speech ``speech_seconds`` per loudness)."""
    rng = np.random.default_rng(seed)
    for noise in NOISES:
        for snr in snrs:
            for _ in range(per_cell):
                yield rattle_clip(rng, rate, noise, float(snr))
    for _ in range(clipped):
        yield rattle_clip(rng, rate, str(rng.choice(NOISES)), math.nan, clipped=True)
    for kind in NON_RATTLES:
        total = speech_seconds if "speech" in kind else non_rattle_seconds
        remaining = total
        while remaining > 0:
            chunk = min(30.0, remaining)
            yield non_rattle_clip(rng, rate, kind, chunk)
            remaining -= chunk


def marked_samples(frames: Sequence[SceneFrame], colour: str) -> list:
    """Calibration samples from rendered frames: every object of ``colour`` marked by its pixels,
    as a user would with a mask image (playmates.perception.calibration.Sample)."""
    from playmates.perception.calibration import Sample

    out = []
    for k, frame in enumerate(frames):
        ids = [i for i, t in enumerate(frame.render.truth) if t.colour == colour and t.visible_pixels]
        if ids:
            mask = np.isin(frame.render.labels, ids)
            out.append(Sample(frame.image, mask, f"calibration frame {k} ({frame.conditions['table']})"))
    return out
