"""The simulated-hardware bridge process: one node that is both robots' hardware, plus /clock.

The node ``sim`` publishes, with sim-time stamps, per robot ``/<robot>/camera/image_raw``
(sensor_msgs/Image, bgr8, at the camera's frame rate in sim time) and ``/<robot>/audio``
(playmates_msgs/AudioChunk), and ``/clock`` and the ground truth of
playmates_sim.ground_truth. The servos are not topics: each robot's dynamixel node opens the
robot's pty (the link ``<link_dir>/<robot>/ttyDXL``) as its serial port.

The physics loop runs in the main thread at the real-time factor (parameter
``real_time_factor``, changeable while running; 0 = as fast as possible); the node spins in a
background thread for parameter changes.
"""

from __future__ import annotations

import array
import logging
import sys
import threading
import time

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped
from playmates_msgs.msg import AudioChunk, GroundTruthObjects, GroundTruthOutcome
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from playmates.frames import camera_info, frame_id
from playmates_ros.qos import AUDIO, CAMERA_INFO, SENSOR, latched, reliable
from playmates_ros.tf import camera_info_message
from playmates_sim import SimError
from playmates_sim import ground_truth as gt
from playmates_sim.clock import RateMeter
from playmates_sim.faults import FaultSchedule
from playmates_sim.simulation import SimOptions, Simulation, StepOutput

log = logging.getLogger("playmates_sim")

CLOCK_QOS = reliable(1)
LATCHED = latched(1)
OUTCOMES_QOS = latched(100)
POSE_PERIOD_NS = 100_000_000
GIL_SWITCH_INTERVAL = 0.0002  # s
HOLD_POLL = 0.0005  # s between looks at a lagging driver's bus


class SimBridgeNode(Node):
    """Publishes what a Simulation produces."""

    def __init__(self, sim: Simulation) -> None:
        super().__init__("sim")
        self.sim = sim
        o = sim.options
        self.declare_parameter("setting", sim.setting.name)
        self.declare_parameter("real_time_factor", float(o.rtf))
        self.declare_parameter("lighting", float(o.lighting))
        self.add_on_set_parameters_callback(self._on_parameters)
        self.clock_pub = self.create_publisher(Clock, "/clock", CLOCK_QOS)
        # With a render worker, the worker process publishes the images (playmates_sim.render_worker).
        self.image_pubs = {} if sim.render_worker is not None else {
            r: self.create_publisher(Image, f"/{r}/camera/image_raw", SENSOR) for r in sim.cameras}
        self.info_pubs = {} if sim.render_worker is not None else {
            r: self.create_publisher(CameraInfo, f"/{r}/camera/camera_info", CAMERA_INFO) for r in sim.cameras}
        self._calibrations: dict = {}
        self.audio_pubs = {r: self.create_publisher(AudioChunk, f"/{r}/audio", AUDIO) for r in sim.microphones}
        self.objects_pub = self.create_publisher(GroundTruthObjects, gt.OBJECTS_TOPIC, LATCHED)
        self.outcomes_pub = self.create_publisher(GroundTruthOutcome, gt.OUTCOMES_TOPIC, OUTCOMES_QOS)
        self.faults_pub = self.create_publisher(String, gt.FAULTS_TOPIC, OUTCOMES_QOS)
        self.pose_pubs = {r: self.create_publisher(PoseStamped, gt.pose_topic(r), SENSOR)
                          for r in sim.world.robots}
        self._faults_seen = 0
        self._next_pose_ns = 0
        self.objects_pub.publish(gt.objects_message(sim.setting, 0))

    def _on_parameters(self, params):
        for p in params:
            if p.name == "real_time_factor":
                try:
                    self.sim.clock.set_rtf(float(p.value))
                except (SimError, TypeError, ValueError) as exc:
                    return _set_parameters_result(False, str(exc))
                self.get_logger().info(f"real-time factor now {float(p.value):g}")
            elif p.name == "lighting":
                value = float(p.value)
                if not 0.0 <= value <= 3.0:
                    return _set_parameters_result(False, "lighting must lie in [0, 3] (1 = the calibration room)")
                from playmates_sim.render import Lighting

                for cam in self.sim.cameras.values():
                    cam.lighting = Lighting(level=value, gradient=cam.lighting.gradient)
                if self.sim.render_worker is not None:
                    self.sim.render_worker.set_lighting(value)
            elif p.name == "setting":
                return _set_parameters_result(False, "the setting is fixed for a run; restart `playmates sim --setting NAME`")
        return _set_parameters_result(True)

    def publish_step(self, out: StepOutput) -> None:
        now_ns = self.sim.clock.now_ns
        if out.clock:
            msg = Clock()
            gt.stamp(msg.clock, now_ns)
            self.clock_pub.publish(msg)
        for robot, frame in out.frames:
            msg = Image()
            gt.stamp(msg.header.stamp, frame.stamp_ns)
            msg.header.frame_id = frame_id(robot, "camera_optical_frame")
            h, w = frame.image.shape[:2]
            msg.height, msg.width = h, w
            msg.encoding = "bgr8"
            msg.is_bigendian = 0
            msg.step = w * 3
            msg.data = array.array("B", frame.image.tobytes())
            self.image_pubs[robot].publish(msg)
            if (robot, w, h) not in self._calibrations:
                self._calibrations[(robot, w, h)] = camera_info(self.sim.cameras[robot].model, w, h)
            self.info_pubs[robot].publish(camera_info_message(self._calibrations[(robot, w, h)], msg.header.stamp,
                                                              msg.header.frame_id))
        for robot, chunk in out.chunks:
            msg = AudioChunk()
            gt.stamp(msg.header.stamp, chunk.stamp_ns)
            msg.header.frame_id = f"{robot}_microphone"
            msg.sample_rate = chunk.sample_rate
            msg.channels = 1
            msg.samples = array.array("h", np.asarray(chunk.samples, np.int16).tobytes())
            self.audio_pubs[robot].publish(msg)
        for outcome in out.outcomes:
            self.outcomes_pub.publish(gt.outcome_message(outcome))
        events = self.sim.faults.events
        while self._faults_seen < len(events):
            t, what = events[self._faults_seen]
            self._faults_seen += 1
            self.faults_pub.publish(String(data=f"{t:.3f} {what}"))
        if now_ns >= self._next_pose_ns:
            self._next_pose_ns = now_ns + POSE_PERIOD_NS
            for robot, slot in self.sim.world.robots.items():
                self.pose_pubs[robot].publish(gt.pose_message(slot.body, now_ns))


def _set_parameters_result(successful: bool, reason: str = "") -> SetParametersResult:
    return SetParametersResult(successful=successful, reason=reason)




def run(options: SimOptions, faults: FaultSchedule | None = None, duration: float | None = None,
        announce=print) -> int:
    """Start the bridge, print where the servo ports are, run until Ctrl-C (or ``duration`` sim s)."""
    # The servo ptys answer from a reader thread of this process; the DynamixelSDK's reply timeout
    # is a few ms (2 x latency + 2 ms), shorter than Python's default 5 ms GIL switch interval,
    # so the physics and rendering loop must hand the GIL over much sooner.
    sys.setswitchinterval(GIL_SWITCH_INTERVAL)
    sim = Simulation(options, faults)
    node = None
    spinner = None
    stop = threading.Event()
    try:
        # Inside the try: a Ctrl-C or SIGTERM during start-up still removes the links and the lock.
        sim.start()
        rclpy.init()
        node = SimBridgeNode(sim)
        for robot, (pty, link) in sim.ports().items():
            announce(f"{robot}: servo port {link} -> {pty}")
        announce(f"sim: setting {sim.setting.name}, real-time factor {options.rtf:g}, "
                 f"robots {', '.join(options.robots)}")
        spinner = threading.Thread(target=_spin, args=(node, stop), name="sim-spin", daemon=True)
        spinner.start()
        meter = RateMeter()
        report_at = time.perf_counter() + 10.0
        held = False
        while not stop.is_set() and rclpy.ok():
            if sim.lagging() is not None:
                held = True
                time.sleep(HOLD_POLL)
                continue
            if held:
                held = False
                sim.clock.resync()
            out = sim.step()
            node.publish_step(out)
            sim.clock.pace()
            if duration is not None and sim.clock.now >= duration:
                break
            if time.perf_counter() >= report_at:
                node.get_logger().info(
                    f"sim time {sim.clock.now:.1f} s, sustained real-time factor {meter.rtf(sim.clock.now_ns):.2f}"
                    + (f", {sim.held_s:.1f} s held for late drivers so far" if sim.held_s >= 0.05 else "")
                )
                meter.reset(sim.clock.now_ns)
                report_at = time.perf_counter() + 10.0
    except (KeyboardInterrupt, ExternalShutdownException):
        announce(f"sim: stopped by a signal at sim time {sim.clock.now:.1f} s; servo links removed")
    finally:
        stop.set()
        sim.close()
        rclpy.try_shutdown()  # ends the spin thread's wait
        if spinner is not None:
            spinner.join(5.0)  # before the interpreter exits: a thread inside rcl's wait then aborts it
        if node is not None:
            node.destroy_node()
    return 0


def _spin(node: Node, stop: threading.Event) -> None:
    try:
        rclpy.spin(node)
    except ExternalShutdownException:
        pass
    except Exception as exc:  # the executor stops at shutdown; anything else is worth a line
        if not stop.is_set():
            log.warning("sim: node spin ended: %s", exc)
