"""The virtual webcam of one robot: renders the world from the robot's pose and neck angle.

Frames are due at the camera's frame rate in *sim* time (hw/camera.yaml ``fps``). Each frame
is drawn by playmates_sim.render from the robot's body pose, its torso yaw and its neck tilt as
the neck servo reports it; the partner robot stands in the picture as a grey board. Camera
faults of the schedule are applied here: a dark frame is rendered with the light off, a
dropped frame is not published, a frozen camera repeats its last frame with a new stamp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from playmates.perception.camera import CameraModel, load_camera
from playmates_sim.bodies import Body
from playmates_sim.faults import FaultSchedule
from playmates_sim.layout import WorldObject
from playmates_sim.render import CameraPose, Lighting, Occluder, Renderer, SceneObject

#: hw/<robot>.yaml says neck_tilt + = looks up; the renderer's (and hw/camera.yaml's) tilt is
#: positive looking down. The one place the two conventions meet.
NECK_TILT_DOWN_SIGN = -1.0

#: The partner robot as the camera sees it: a board the size of a Bioloid torso on its base.
PARTNER_WIDTH = 0.20
PARTNER_HEIGHT = 0.36
PARTNER_BGR = (70, 70, 75)


def camera_tilt(body: Body) -> float:
    """The camera's downward tilt (rad, renderer convention) for the body's neck joint angle."""
    return NECK_TILT_DOWN_SIGN * body.neck_tilt()


@dataclass
class Frame:
    """One published camera frame."""

    stamp_ns: int
    image: np.ndarray  # (H, W, 3) uint8 BGR
    fault: str = ""  # "dark" / "frozen" when a fault shaped it


class VirtualCamera:
    """Renders one robot's frames on a sim-time schedule."""

    def __init__(
        self,
        robot: str,
        camera: CameraModel | None = None,
        lighting: float = 1.0,
        gradient: float = 0.2,
        noise: float = 3.0,
        fps: float | None = None,
        faults: FaultSchedule | None = None,
        seed: int = 0,
    ) -> None:
        self.robot = robot
        self.model = camera or load_camera()
        self.renderer = Renderer(self.model)
        self.lighting = Lighting(level=lighting, gradient=gradient)
        self.noise = noise
        self.fps = float(fps or self.model.fps)
        self.period_ns = int(round(1e9 / self.fps))
        self.next_ns = 0
        self.faults = faults or FaultSchedule()
        self.rng = np.random.default_rng(seed)
        self.last: np.ndarray | None = None
        self.frames = 0
        self.dropped = 0

    def due(self, now_ns: int) -> bool:
        return now_ns >= self.next_ns

    def scene(self, objects: tuple[WorldObject, ...]) -> list[SceneObject]:
        return [SceneObject(o.x, o.y, o.colour, o.radius, id=o.id, size_class=o.size) for o in objects]

    def render(self, body: Body, objects: tuple[WorldObject, ...], others: list[Body] = (), lighting: Lighting | None = None):
        """Render the view of ``body`` now (no schedule, no faults): a RenderResult."""
        pose = CameraPose(body.pose.x, body.pose.y, body.pose.yaw + body.q(body.model.torso_joint), camera_tilt(body))
        occluders = [
            Occluder(o.pose.x, o.pose.y, PARTNER_WIDTH, PARTNER_HEIGHT, PARTNER_BGR) for o in others
        ]
        return self.renderer.render(
            self.scene(objects), pose, lighting or self.lighting, noise=self.noise, occluders=occluders, rng=self.rng
        )

    def capture(self, now_ns: int, body: Body, objects: tuple[WorldObject, ...], others: list[Body] = ()) -> Frame | None:
        """The frame due at ``now_ns``, or None when a fault drops it."""
        self.next_ns = max(self.next_ns + self.period_ns, now_ns - self.period_ns)
        t = now_ns / 1e9
        self.faults.expire(t)
        if (fault := self.faults.active(self.robot, "drop_frames", t)) is not None:
            self.faults.fire(fault, t, f"frame {self.frames} dropped")
            self.dropped += 1
            return None
        if self.last is not None and (fault := self.faults.active(self.robot, "camera_freeze", t)) is not None:
            self.faults.fire(fault, t, "frame repeated")
            self.frames += 1
            return Frame(now_ns, self.last, "frozen")
        label = ""
        lighting = None
        if (fault := self.faults.active(self.robot, "dark_frames", t)) is not None:
            self.faults.fire(fault, t, "light off")
            lighting = Lighting(level=0.0)
            label = "dark"
        image = self.render(body, objects, others, lighting).image
        self.last = image
        self.frames += 1
        return Frame(now_ns, image, label)
