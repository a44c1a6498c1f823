"""A process that draws and publishes the camera frames the bridge plans.

Why a process: the virtual servos answer the driver from a thread of the bridge process within
the DynamixelSDK's reply timeout (a few ms), and rendering plus serialising 640x480 frames in
that same process holds the interpreter too long on a loaded machine. The bridge therefore only
*plans* frames (sim-time schedule, faults, the robot's camera pose: playmates_sim.camera
FrameRequest) and hands them to this worker, which renders them with the same VirtualCamera code
and publishes ``/<robot>/camera/image_raw`` itself; the second core does the drawing. When the
worker falls behind (a real-time factor the machine cannot sustain) the bridge drops frames
rather than queueing them, as a real camera does, and counts them.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import queue
import threading
from dataclasses import dataclass

from playmates_sim.camera import FrameRequest, VirtualCamera
from playmates_sim.layout import WorldObject

log = logging.getLogger("playmates_sim.render_worker")

MAX_PENDING = 2  # frames per robot in flight before new ones are dropped


@dataclass(frozen=True)
class CameraSpec:
    """How to build one robot's camera in the worker (picklable)."""

    robot: str
    width: int
    height: int
    fps: float
    lighting: float
    gradient: float
    noise: float
    seed: int


def _serve(specs: list[CameraSpec], objects: tuple[WorldObject, ...], requests: mp.Queue, done, ready) -> None:
    import array

    import rclpy
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import CameraInfo, Image

    from playmates.frames import camera_info, frame_id
    from playmates.perception.camera import load_camera
    from playmates_ros.tf import camera_info_message
    from playmates_sim.ground_truth import stamp
    from playmates_sim.render import Lighting

    rclpy.init(args=[])
    node = rclpy.create_node("sim_camera")
    cameras, pubs, info_pubs, calibrations = {}, {}, {}, {}
    for spec in specs:
        model = load_camera()
        if spec.width and spec.height:
            model = model.scaled(spec.width, spec.height)
        cameras[spec.robot] = VirtualCamera(spec.robot, model, spec.lighting, spec.gradient, spec.noise,
                                            spec.fps or None, seed=spec.seed)
        pubs[spec.robot] = node.create_publisher(Image, f"/{spec.robot}/camera/image_raw", qos_profile_sensor_data)
        info_pubs[spec.robot] = node.create_publisher(CameraInfo, f"/{spec.robot}/camera/camera_info",
                                                      qos_profile_sensor_data)
        calibrations[spec.robot] = camera_info(model, model.width, model.height)
    ready.set()
    try:
        while True:
            item = requests.get()
            if item is None:
                break
            if item[0] == "lighting":
                for cam in cameras.values():
                    cam.lighting = Lighting(level=float(item[1]), gradient=cam.lighting.gradient)
                continue
            request: FrameRequest = item[1]
            try:
                frame = cameras[request.robot].execute(request, objects)
                msg = Image()
                stamp(msg.header.stamp, frame.stamp_ns)
                msg.header.frame_id = frame_id(request.robot, "camera_optical_frame")
                h, w = frame.image.shape[:2]
                msg.height, msg.width, msg.encoding, msg.is_bigendian, msg.step = h, w, "bgr8", 0, w * 3
                msg.data = array.array("B", frame.image.tobytes())
                pubs[request.robot].publish(msg)
                info_pubs[request.robot].publish(
                    camera_info_message(calibrations[request.robot], msg.header.stamp, msg.header.frame_id))
            finally:
                with done.get_lock():
                    done[list(cameras).index(request.robot)] += 1
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


class RenderWorker:
    """The bridge's handle on the render process."""

    def __init__(self, specs: list[CameraSpec], objects: tuple[WorldObject, ...]) -> None:
        ctx = mp.get_context("spawn")  # never fork a process that holds DDS participants and threads
        self.robots = [s.robot for s in specs]
        self.requests: mp.Queue = ctx.Queue()
        self.done = ctx.Array("q", len(specs))
        self.sent = [0] * len(specs)
        self.overruns = 0
        self._reported_exit = False
        self._ready = ctx.Event()
        self.process = ctx.Process(target=_serve, args=(specs, objects, self.requests, self.done, self._ready),
                                   name="sim-render", daemon=True)
        self.process.start()

    def wait_ready(self, timeout: float = 30.0) -> bool:
        return self._ready.wait(timeout)

    def submit(self, request: FrameRequest) -> bool:
        """Queue a frame; False (and counted) when the worker is too far behind."""
        i = self.robots.index(request.robot)
        if not self.process.is_alive():
            if not self._reported_exit:
                self._reported_exit = True
                log.error("render worker exited with code %s: no more camera frames; restart playmates sim",
                          self.process.exitcode)
            self.overruns += 1
            return False
        if self.sent[i] - self.done[i] >= MAX_PENDING:
            self.overruns += 1
            if self.overruns in (1, 10, 100) or self.overruns % 1000 == 0:
                log.warning("render worker behind: %d frames dropped so far (lower --rtf or --camera-size)", self.overruns)
            return False
        self.sent[i] += 1
        self.requests.put(("frame", request))
        return True

    def set_lighting(self, level: float) -> None:
        self.requests.put(("lighting", level))

    def _send_stop(self) -> None:
        try:
            self.requests.put(None)
        except (OSError, ValueError):
            pass

    def close(self) -> None:
        # The stop sentinel from a thread of its own, waited for 1 s at most: a Ctrl-C that
        # landed inside requests.put() left the queue's lock taken, and a put here then blocks
        # forever (the sim hung after "stopped by a signal").
        sender = threading.Thread(target=self._send_stop, name="render-stop", daemon=True)
        sender.start()
        sender.join(1.0)
        self.process.join(5)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(2)
        if self.process.is_alive():
            # A worker still importing when the stop came may not heed SIGTERM; left alive,
            # multiprocessing's exit handler would wait for it forever.
            self.process.kill()
            self.process.join(2)
        try:
            self.requests.cancel_join_thread()
        except (OSError, ValueError, queue.Full):
            pass
