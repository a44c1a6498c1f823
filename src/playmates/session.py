"""One session of the two-robot graph on simulated hardware, started and watched from outside.

The demo, the physical experiment (Sect. 6) and the whole-graph tests all do the same thing:
start the ``sim`` graph (ros_ws/src/playmates_ros/graphs/sim.yaml) with the pure-pip launcher
as a child process, watch the robots' topics from this process over DDS, and stop the graph when
the learner's behaviour is done and its final model is out. What the session learned is read
from the learner's own topics (``learner/model`` carries recall, accuracy and correct decisions
against the world's ground truth), never computed here.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import rclpy
from playmates_msgs.msg import (
    BehaviourState,
    Decision,
    GroundTruthOutcome,
    Interaction,
    ModelState,
    Saliencies,
)
from playmates_ros import qos
from playmates_ros.records import record_from_msg
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Empty

from playmates.errors import PlaymatesError
from playmates.launch.dds import local_environment


class SessionError(PlaymatesError):
    """The graph could not be started, died, or did not finish in time."""


@dataclass
class SessionConfig:
    """The arguments of one session (graph arguments of sim.yaml, plus how to run it)."""

    setting: str = "act50-obj50"
    strategy: str = "stimulus-enhancement"
    partner_behaviour: str = "goal-only"
    budget: int = 8
    batch: int = 8
    seed: int = 1
    rtf: float = 1.5
    camera_size: str = "320x240"
    fps: float = 5.0
    learner: str = "jimmy"
    partner: str = "jenny"
    state_dir: str = ""
    fresh: bool = False        # state_dir is new for every session unless given
    hand_over: str = "outcome"  # when the turn passes on (behaviour parameter hand_over)
    sim_dir: str = "/tmp/playmates-sim"  # the servo pty links; sessions running at once need their own
    sim_args: str = ""
    domain_id: int | None = None
    log_path: str = ""
    timeout: float = 900.0
    record: str = ""           # bag directory: record RECORD_TOPICS of the session there


    def graph_arguments(self) -> list[str]:
        return [
            f"setting:={self.setting}", f"strategy:={self.strategy}",
            f"partner_behaviour:={self.partner_behaviour}", f"budget:={self.budget}",
            f"batch:={self.batch}", f"seed:={self.seed}", f"rtf:={self.rtf:g}",
            f"camera_size:={self.camera_size}", f"fps:={self.fps:g}",
            f"learner:={self.learner}", f"partner:={self.partner}",
            f"state_dir:={self.state_dir}", f"fresh:={'true' if self.fresh else 'false'}",
            f"hand_over:={self.hand_over}", f"sim_dir:={self.sim_dir}", f"sim_args:={self.sim_args}",
        ]


@dataclass
class SessionResult:
    """What a session produced, as the robots published it."""

    config: SessionConfig
    completed: bool
    interactions: list[dict[str, Any]] = field(default_factory=list)       # the learner's own
    demonstrations: list[dict[str, Any]] = field(default_factory=list)     # the partner's
    model: dict[str, Any] = field(default_factory=dict)
    decision: dict[str, Any] = field(default_factory=dict)
    failures: list[str] = field(default_factory=list)
    saliencies: list[dict[str, Any]] = field(default_factory=list)   # the learner's, in order
    outcomes: list[dict[str, Any]] = field(default_factory=list)     # the world's ground truth
    wall_time: float = 0.0
    sim_time: float = 0.0      # sim seconds from the learner's first behaviour state to its last
    log_path: str = ""

    @property
    def recall(self) -> float:
        return float(self.model.get("recall", math.nan))


Event = Callable[[str, dict[str, Any]], None]


#: What a recorded session keeps per robot (no images or audio: a bag of them grows by ~5 MB/s;
#: the camera's calibration is kept, so a viewer can still draw its frustum).
RECORD_TOPICS = (
    "interactions", "interactions/ack", "partner/observation", "behaviour/state", "saliencies",
    "learner/model", "learner/predictions", "learner/decision", "sound_events", "blobs",
    "arm/action", "arm/status", "cmd_vel", "odom", "joint_states", "camera/camera_info",
)
#: And for the whole graph: both robots' frames (docs/frames.md) and the world's ground truth.
RECORD_GLOBAL_TOPICS = ("/tf", "/tf_static", "/turn", "/sim/ground_truth/objects", "/sim/ground_truth/outcomes")


def action_text(record: dict[str, Any]) -> str:
    """``poke speed=fast distance=close`` of a record (distance last, as everywhere)."""
    params = sorted(record["parameters"].items(), key=lambda kv: (kv[0] == "distance", kv[0]))
    return " ".join([record["action_type"], *(f"{k}={v}" for k, v in params)])


class _Observer:
    """An rclpy node in this process, in a context of its own, that listens to both robots."""

    def __init__(self, config: SessionConfig, on_event: Event) -> None:
        self.config, self.on_event = config, on_event
        self.context = Context()
        rclpy.init(args=[], context=self.context, domain_id=config.domain_id)
        self.node = Node("session_observer", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        learner, partner = f"/{config.learner}", f"/{config.partner}"
        self.interactions: dict[int, dict[str, Any]] = {}
        self.demonstrations: dict[int, dict[str, Any]] = {}
        self.states: dict[str, str] = {}
        self.first_stamp: float | None = None
        self.last_stamp = 0.0
        self.failures: list[str] = []
        self.model: dict[str, Any] = {}
        self.decision: dict[str, Any] = {}
        self.saliencies: list[dict[str, Any]] = []
        self.outcomes: list[dict[str, Any]] = []
        sub = self.node.create_subscription
        sub(Interaction, f"{learner}/interactions", self._on_own, qos.RECORDS)
        sub(Interaction, f"{partner}/interactions", self._on_demo, qos.RECORDS)
        for robot in (learner, partner):
            sub(BehaviourState, f"{robot}/behaviour/state", self._on_state, qos.STATE)
        sub(ModelState, f"{learner}/learner/model", self._on_model, qos.MODEL)
        sub(Decision, f"{learner}/learner/decision", self._on_decision, qos.MODEL)
        sub(Saliencies, f"{learner}/saliencies", self._on_saliencies, qos.MODEL)
        sub(GroundTruthOutcome, "/sim/ground_truth/outcomes", self._on_outcome, qos.latched(100))
        self.train = self.node.create_publisher(Empty, f"{learner}/learner/train", qos.reliable(10))

    def _on_own(self, m: Any) -> None:
        if int(m.sequence) not in self.interactions:
            self.interactions[int(m.sequence)] = r = record_from_msg(m)
            self.on_event("interaction", r)

    def _on_demo(self, m: Any) -> None:
        if int(m.sequence) not in self.demonstrations:
            self.demonstrations[int(m.sequence)] = r = record_from_msg(m)
            self.on_event("demonstration", r)

    def _on_state(self, m: Any) -> None:
        self.states[m.robot] = m.state
        stamp = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        if m.robot == self.config.learner and stamp > 0.0:  # 0: published before the first /clock
            self.first_stamp = stamp if self.first_stamp is None else min(self.first_stamp, stamp)
            self.last_stamp = max(self.last_stamp, stamp)
        if m.failure:
            text = f"{m.robot}: {m.state} [{m.failure}] {m.detail}"
            self.failures.append(text)
            self.on_event("failure", {"robot": m.robot, "text": text})

    def _on_model(self, m: Any) -> None:
        self.model = {"version": int(m.version), "trained": bool(m.trained), "examples": int(m.examples),
                      "positives": int(m.positives), "test_cases": int(m.test_cases),
                      "recall": float(m.recall), "accuracy": float(m.accuracy),
                      "precision": float(m.precision), "correct_decision": float(m.correct_decision),
                      "classifier": m.classifier}
        if m.trained:
            self.on_event("model", self.model)

    def _on_decision(self, m: Any) -> None:
        self.decision = {"version": int(m.version), "valid": bool(m.valid), "object_id": m.object_id,
                         "action_type": m.action_type,
                         "parameters": {kv.key: kv.value for kv in m.parameters},
                         "confidence": float(m.confidence)}

    def _on_saliencies(self, m: Any) -> None:
        self.saliencies.append({
            "interaction": int(m.interaction), "update_source": m.update_source, "strategy": m.strategy,
            "objects": {(s.attribute, s.value): float(s.saliency) for s in m.objects},
            "actions": {(s.attribute, s.value): float(s.saliency) for s in m.actions}})

    def _on_outcome(self, m: Any) -> None:
        self.outcomes.append({"robot": m.robot, "object_id": m.object_id, "action": m.action,
                              "sound": bool(m.sound), "stamp": m.header.stamp.sec + m.header.stamp.nanosec * 1e-9})

    def spin(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=max(0.0, min(0.05, deadline - time.monotonic())))

    def close(self) -> None:
        if self.context.ok():
            self.node.destroy_node()
        self.executor.shutdown(timeout_sec=1.0)
        self.context.try_shutdown()


def _stop(proc: subprocess.Popen[bytes], timeout: float = 20.0) -> None:
    if proc.poll() is not None:
        return
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def run_session(config: SessionConfig, on_event: Event | None = None) -> SessionResult:
    """Start the sim graph, watch it until the learner is done and trained, stop it."""
    on_event = on_event or (lambda _kind, _data: None)
    if not config.state_dir:
        config.state_dir = tempfile.mkdtemp(prefix="playmates-session-")
    if config.domain_id is None:
        config.domain_id = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    log_path = Path(config.log_path or Path(config.state_dir) / "launch.log")
    log_path.parent.mkdir(parents=True, exist_ok=True)
    # This process must speak the same DDS as the graph: loopback only, same domain.
    os.environ.update(local_environment(config.domain_id))
    argv = [sys.executable, "-m", "playmates.cli", "launch", "sim", "--local",
            "--domain-id", str(config.domain_id), *config.graph_arguments()]
    started = time.monotonic()
    observer = _Observer(config, on_event)
    recorder = None
    with open(log_path, "ab") as log:
        if config.record:
            topics = [f"/{robot}/{topic}" for robot in (config.learner, config.partner)
                      for topic in RECORD_TOPICS]
            topics += list(RECORD_GLOBAL_TOPICS)
            recorder = subprocess.Popen(
                [sys.executable, "-m", "playmates.cli", "bag", "record", "-o", config.record, *topics],
                stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)
        proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True)
    completed = False
    try:
        trained_for = -1
        while True:
            observer.spin(0.2)
            if proc.poll() is not None:
                raise SessionError(f"the graph stopped by itself (exit code {proc.returncode}); "
                                   f"see {log_path}")
            if time.monotonic() - started > config.timeout:
                raise SessionError(f"the session did not finish within {config.timeout:.0f} s; see {log_path}")
            state = observer.states.get(config.learner)
            if state == "failed" or observer.states.get(config.partner) == "failed":
                break  # the learner cannot go on without its partner's turns
            if state == "done":
                count = len(observer.interactions)
                if observer.model.get("examples") == count and observer.model.get("trained"):
                    completed = True
                    break
                if trained_for != count:
                    # The budget need not be a multiple of the batch: ask for the final training.
                    observer.train.publish(Empty())
                    trained_for = count
    finally:
        _stop(proc)
        if recorder is not None:
            observer.spin(1.0)  # the recorder's last messages
            _stop(recorder)
        result = SessionResult(
            config=config, completed=completed,
            interactions=[observer.interactions[k] for k in sorted(observer.interactions)],
            demonstrations=[observer.demonstrations[k] for k in sorted(observer.demonstrations)],
            model=dict(observer.model), decision=dict(observer.decision),
            failures=list(observer.failures), saliencies=list(observer.saliencies),
            outcomes=list(observer.outcomes),
            wall_time=time.monotonic() - started, log_path=str(log_path),
            sim_time=observer.last_stamp - observer.first_stamp if observer.first_stamp is not None else 0.0)
        observer.close()
    return result
