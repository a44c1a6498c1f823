"""The view's ROS 2 side: an rclpy node, in a context of its own, that listens to the robots.

It subscribes like any node (so it sees a simulated session, the robots, or a bag being
played alike), turns each message into plain values and hands them to a
:class:`playmates.view.state.ViewState`. High-rate streams (camera, blobs, audio) are read best
effort, which a reliable publisher serves too and which never holds a publisher back for a slow
view; the latched topics (behaviour state, saliencies, records, the learner's model) are read
reliable and transient local, so a view started mid-session gets their history.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
import rclpy
from playmates_msgs.msg import (
    AudioChunk,
    BehaviourState,
    BlobArray,
    Decision,
    Interaction,
    ModelState,
    Predictions,
    Saliencies,
    SoundEvent,
    Turn,
)
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import Image

from playmates.view import ViewError
from playmates.view.state import ViewState
from playmates_ros import qos
from playmates_ros.records import record_from_msg

__all__ = ["EXECUTORS", "ViewNode", "image_array"]

#: Best effort, a few deep: what a view of a stream needs (matches reliable writers too).
_STREAM = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
_AUDIO = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)


#: The executors ``--executor`` offers.
EXECUTORS = ("events", "single")


def _executor(context: Context, kind: str) -> Any:
    """rclpy's EventsExecutor where this rclpy has it (7.1.x does), else the SingleThreadedExecutor.

    The view hears ~70 messages a second in a session (both robots' audio chunks and camera
    frames); the SingleThreadedExecutor rebuilds its wait set of some 40 entities in Python for
    each, which cost the view about 10 % of a core before a page was even open. The
    EventsExecutor queues ready entities in C++.
    """
    if kind not in EXECUTORS:
        raise ViewError(f"executor {kind!r} is not one of {', '.join(EXECUTORS)}")
    if kind == "events":
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            pass
        else:
            return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


def _seconds(stamp: Any) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def image_array(msg: Any) -> np.ndarray | None:
    """A sensor_msgs/Image as an OpenCV BGR (or mono) array; None for an encoding it cannot show."""
    channels = {"bgr8": 3, "rgb8": 3, "mono8": 1, "bgra8": 4, "rgba8": 4}.get(msg.encoding)
    if channels is None or msg.height == 0 or msg.width == 0:
        return None
    flat = np.frombuffer(msg.data, np.uint8)
    rows = flat.reshape(msg.height, msg.step)[:, : msg.width * channels]
    image = rows.reshape(msg.height, msg.width, channels) if channels > 1 else rows
    if msg.encoding == "rgb8":
        image = image[:, :, ::-1]
    elif channels == 4:
        image = image[:, :, 2::-1] if msg.encoding == "rgba8" else image[:, :, :3]
    return np.ascontiguousarray(image)


class ViewNode:
    """A ``view`` node in its own rclpy context, spun in a thread of its own."""

    def __init__(self, state: ViewState, *, domain_id: int | None = None, name: str = "view",
                 executor: str = "events") -> None:
        self.state = state
        self.context = Context()
        # The view process handles SIGINT/SIGTERM itself (web server first, then this node).
        rclpy.init(args=[], context=self.context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        try:
            # No services: the view has no parameters to serve, and rclpy 7.1.6's EventsExecutor
            # never answers a service (fixed in 7.1.11), so a tool asking would wait in vain.
            self.node = Node(name, context=self.context, start_parameter_services=False,
                             parameter_overrides=[Parameter("start_type_description_service", value=False)])
        except Exception as exc:
            self.context.try_shutdown()
            raise ViewError(f"cannot make the view's ROS node {name!r}: {exc}") from exc
        self.executor = _executor(self.context, executor)
        self.executor.add_node(self.node)
        self._warned: set[str] = set()
        self._subscriptions: dict[str, Any] = {}

        def sub(kind: Any, topic: str, callback: Any, profile: Any) -> None:
            self._subscriptions[topic] = self.node.create_subscription(kind, topic, callback, profile)
        for robot in state.robots:
            ns = f"/{robot}"

            def bind(method, robot=robot):  # noqa: ANN001, ANN202 - a callback with the robot bound
                return lambda msg: self._guard(method, robot, msg)

            sub(Image, f"{ns}/camera/image_raw", bind(self._on_image), _STREAM)
            sub(BlobArray, f"{ns}/blobs", bind(self._on_blobs), _STREAM)
            sub(AudioChunk, f"{ns}/audio", bind(self._on_audio), _AUDIO)
            sub(SoundEvent, f"{ns}/sound_events", bind(self._on_sound), qos.EVENTS)
            sub(BehaviourState, f"{ns}/behaviour/state", bind(self._on_state), qos.STATE)
            # Deeper than the writer's 1: the learner publishes the update after its own
            # interaction and the one after the partner's close together, and the view wants both.
            sub(Saliencies, f"{ns}/saliencies", bind(self._on_saliencies), qos.latched(10))
            sub(Interaction, f"{ns}/interactions", bind(self._on_interaction), qos.RECORDS)
            sub(ModelState, f"{ns}/learner/model", bind(self._on_model), qos.MODEL)
            sub(Predictions, f"{ns}/learner/predictions", bind(self._on_predictions), qos.MODEL)
            sub(Decision, f"{ns}/learner/decision", bind(self._on_decision), qos.MODEL)
        sub(Turn, "/turn", lambda msg: self._guard(self._on_turn, "", msg), qos.STATE)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, name="view-ros", daemon=True)

    def unmatched(self, topics: set[str]) -> list[str]:
        """Those of ``topics`` the view subscribes to that no publisher is matched with yet."""
        return sorted(t for t in topics if t in self._subscriptions and not self._subscriptions[t].get_publisher_count())

    # ---- running -------------------------------------------------------------------------
    def start(self) -> None:
        self._thread.start()

    def _spin(self) -> None:
        try:
            while not self._stop.is_set() and self.context.ok():
                self.executor.spin_once(timeout_sec=0.1)
        except ExternalShutdownException:
            pass

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(5.0)
        if self.context.ok():
            self.node.destroy_node()
        self.executor.shutdown(timeout_sec=1.0)
        self.context.try_shutdown()

    def _guard(self, method, robot: str, msg: Any) -> None:  # noqa: ANN001
        # A malformed message (a bag from another version, a stray publisher) is logged once
        # per topic and skipped: the view goes on showing the rest.
        try:
            method(robot, msg)
        except (ValueError, KeyError, TypeError, ViewError) as exc:
            key = f"{robot}:{method.__name__}"
            if key not in self._warned:
                self._warned.add(key)
                self.node.get_logger().warning(f"{robot or '/turn'}: skipping a message {method.__name__[4:]} "
                                               f"cannot show ({type(exc).__name__}: {exc}); further ones too, silently")

    # ---- messages -> plain values --------------------------------------------------------
    def _on_image(self, robot: str, msg: Any) -> None:
        image = image_array(msg)
        if image is None:
            raise ValueError(f"image encoding {msg.encoding!r} ({msg.width}x{msg.height}) is not "
                             "bgr8, rgb8, mono8, bgra8 or rgba8")
        self.state.on_image(robot, image, _seconds(msg.header.stamp))

    def _on_blobs(self, robot: str, msg: Any) -> None:
        self.state.on_blobs(robot, _seconds(msg.header.stamp), [
            {"colour": b.colour, "size_class": b.size_class, "bbox_x": b.bbox_x, "bbox_y": b.bbox_y,
             "bbox_width": b.bbox_width, "bbox_height": b.bbox_height, "centroid_x": b.centroid_x,
             "centroid_y": b.centroid_y, "area": b.area, "bearing": b.bearing, "distance": b.distance}
            for b in msg.blobs])

    def _on_audio(self, robot: str, msg: Any) -> None:
        self.state.on_audio(robot, _seconds(msg.header.stamp), np.frombuffer(msg.samples, np.int16))

    def _on_sound(self, robot: str, msg: Any) -> None:
        self.state.on_sound_event(robot, _seconds(msg.header.stamp), msg.duration, msg.pitch, msg.level, msg.snr)

    def _on_state(self, robot: str, msg: Any) -> None:
        self.state.on_state(robot, _seconds(msg.header.stamp), {
            "role": msg.role, "state": msg.state, "previous_state": msg.previous_state,
            "interaction": msg.interaction, "budget": msg.budget, "target_object": msg.target_object,
            "target_action": msg.target_action, "failure": msg.failure, "detail": msg.detail})

    def _on_saliencies(self, robot: str, msg: Any) -> None:
        self.state.on_saliencies(
            robot, _seconds(msg.header.stamp), msg.strategy, msg.interaction, msg.update_source,
            [(s.attribute, s.value, s.saliency) for s in msg.objects],
            [(s.attribute, s.value, s.saliency) for s in msg.actions])

    def _on_interaction(self, robot: str, msg: Any) -> None:
        self.state.on_interaction(robot, record_from_msg(msg))

    def _on_model(self, robot: str, msg: Any) -> None:
        self.state.on_model(robot, _seconds(msg.header.stamp), {
            "classifier": msg.classifier, "version": int(msg.version), "examples": int(msg.examples),
            "positives": int(msg.positives), "trained": bool(msg.trained), "test_cases": int(msg.test_cases),
            "recall": float(msg.recall), "accuracy": float(msg.accuracy), "precision": float(msg.precision),
            "correct_decision": float(msg.correct_decision)})

    def _on_predictions(self, robot: str, msg: Any) -> None:
        self.state.on_predictions(robot, _seconds(msg.header.stamp), msg.version,
                                  [(p.object_id, p.action, p.sound, p.confidence) for p in msg.predictions])

    def _on_decision(self, robot: str, msg: Any) -> None:
        self.state.on_decision(robot, _seconds(msg.header.stamp), msg.version, msg.valid, msg.object_id,
                               msg.action_type, {kv.key: kv.value for kv in msg.parameters}, msg.confidence)

    def _on_turn(self, _robot: str, msg: Any) -> None:
        self.state.on_turn(_seconds(msg.header.stamp), msg.robot, msg.next_robot, msg.turn)
