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

#: hw/<robot>.yaml, joint_states and the renderer (and hw/camera.yaml) share REP 103's
#: convention: neck_tilt + = looks down. Kept as a named constant so a robot whose neck is
#: mounted the other way round changes one place.
NECK_TILT_DOWN_SIGN = 1.0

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


@dataclass(frozen=True)
class FrameRequest:
    """What to draw for one frame: everything the renderer needs, small enough to send to a process."""

    robot: str
    stamp_ns: int
    pose: tuple[float, float, float, float]  # x, y, camera yaw (base yaw + torso), tilt down
    others: tuple[tuple[float, float], ...]  # partner robots' floor positions
    light: float  # lighting level (0 for a dark frame)
    repeat: bool = False  # camera freeze: publish the last image again
    fault: str = ""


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

    @staticmethod
    def scene(objects: tuple[WorldObject, ...]) -> list[SceneObject]:
        return [SceneObject(o.x, o.y, o.colour, o.radius, id=o.id, size_class=o.size) for o in objects]

    @staticmethod
    def pose_of(body: Body) -> tuple[float, float, float, float]:
        return (body.pose.x, body.pose.y, body.pose.yaw + body.q(body.model.torso_joint), camera_tilt(body))

    def render(self, body: Body, objects: tuple[WorldObject, ...], others: list[Body] = (), lighting: Lighting | None = None):
        """Render the view of ``body`` now (no schedule, no faults): a RenderResult."""
        return self.draw(self.pose_of(body), objects, tuple((o.pose.x, o.pose.y) for o in others),
                         lighting or self.lighting)

    def draw(self, pose: tuple[float, float, float, float], objects, others=(), lighting: Lighting | None = None):
        occluders = [Occluder(x, y, PARTNER_WIDTH, PARTNER_HEIGHT, PARTNER_BGR) for x, y in others]
        return self.renderer.render(self.scene(objects), CameraPose(*pose), lighting or self.lighting,
                                    noise=self.noise, occluders=occluders, rng=self.rng)

    def plan(self, now_ns: int, body: Body, others: list[Body] = ()) -> FrameRequest | None:
        """Decide the frame due at ``now_ns`` (faults included); None when a fault drops it."""
        self.next_ns = max(self.next_ns + self.period_ns, now_ns - self.period_ns)
        t = now_ns / 1e9
        self.faults.expire(t)
        if (fault := self.faults.active(self.robot, "drop_frames", t)) is not None:
            self.faults.fire(fault, t, f"frame {self.frames} dropped")
            self.dropped += 1
            return None
        self.frames += 1
        positions = tuple((o.pose.x, o.pose.y) for o in others)
        pose = self.pose_of(body)
        if self.frames > 1 and (fault := self.faults.active(self.robot, "camera_freeze", t)) is not None:
            self.faults.fire(fault, t, "frame repeated")
            return FrameRequest(self.robot, now_ns, pose, positions, self.lighting.level, True, "frozen")
        if (fault := self.faults.active(self.robot, "dark_frames", t)) is not None:
            self.faults.fire(fault, t, "light off")
            return FrameRequest(self.robot, now_ns, pose, positions, 0.0, False, "dark")
        return FrameRequest(self.robot, now_ns, pose, positions, self.lighting.level)

    def execute(self, request: FrameRequest, objects: tuple[WorldObject, ...]) -> Frame:
        """Draw a planned frame (in this process or in a render worker)."""
        if request.repeat and self.last is not None:
            return Frame(request.stamp_ns, self.last, request.fault)
        lighting = self.lighting if request.light == self.lighting.level else Lighting(
            level=request.light, gradient=self.lighting.gradient)
        image = self.draw(request.pose, objects, request.others, lighting).image
        self.last = image
        return Frame(request.stamp_ns, image, request.fault)

    def capture(self, now_ns: int, body: Body, objects: tuple[WorldObject, ...], others: list[Body] = ()) -> Frame | None:
        """The frame due at ``now_ns``, drawn here, or None when a fault drops it."""
        request = self.plan(now_ns, body, others)
        return None if request is None else self.execute(request, objects)
