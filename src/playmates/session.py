"""One session of the two-robot graph on simulated hardware, started and watched from outside.

The demo, the physical experiment (Sect. 6) and the whole-graph tests all do the same thing:
start the ``sim`` graph (ros_ws/src/playmates_ros/graphs/sim.yaml) with the pure-pip launcher
as a child process, watch the robots' topics from this process over DDS, and stop the graph when
the learner's behaviour is done and its final model is out. What the session learned is read
from the learner's own topics (``learner/model`` carries recall, accuracy and correct decisions
against the world's ground truth), never computed here.

Before anything starts, :meth:`SessionConfig.check` refuses names that do not exist (strategy,
setting, partner behaviour) with the valid choices, and numbers that make no session. Each
session links its servo ptys in a private folder of its own (unless ``sim_dir`` is given),
removed at the end, so sessions at once never share them. When the graph stops by itself the
error says why, with the failing node's last lines (the launcher's ``--status-file``), and a
session stopped by Ctrl-C or SIGTERM stops the whole graph before it returns; the launcher is
also told by the kernel to stop should this process die without a chance to (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import json
import math
import os
import shutil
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
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Empty

from playmates.children import pdeathsig, stop_child
from playmates.errors import PlaymatesError
from playmates.launch.dds import local_environment
from playmates_ros import qos
from playmates_ros.records import record_from_msg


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
    sim_dir: str = ""          # the servo pty links; "": a private folder, removed at the end
    sim_args: str = ""
    domain_id: int | None = None
    log_path: str = ""
    timeout: float = 900.0
    record: str = ""           # bag directory: record RECORD_TOPICS of the session there
    containers: bool = True    # each robot's nodes in two processes; False: a process per node


    def check(self) -> None:
        """Raise SessionError naming every argument that makes no session, with the valid choices."""
        from playmates.behaviour.fsm import HAND_OVER
        from playmates.partner import PARTNERS
        from playmates.strategies import STRATEGIES
        from playmates.switching import SWITCHERS
        from playmates_sim.settings import list_settings

        problems = []
        if self.strategy not in STRATEGIES and self.strategy not in SWITCHERS:
            problems.append(f"--strategy {self.strategy!r} is neither a Table 6 strategy ({', '.join(STRATEGIES)}) "
                            f"nor a switcher ({', '.join(SWITCHERS)})")
        if self.partner_behaviour not in PARTNERS:
            problems.append(f"--partner-behaviour {self.partner_behaviour!r} does not exist; the partner "
                            f"behaviours (Table 7, and goal-only): {', '.join(PARTNERS)}")
        settings = [name for name, _ in list_settings()]
        if self.setting not in settings and not (self.setting.endswith((".yaml", ".yml"))
                                                 and Path(self.setting).is_file()):
            problems.append(f"--setting {self.setting!r} does not exist; the settings (sim_bridge/worlds/): "
                            f"{', '.join(settings)}, or a setting file (.yaml)")
        if self.hand_over not in HAND_OVER:
            problems.append(f"hand_over {self.hand_over!r} is one of {', '.join(HAND_OVER)}")

        def whole(name: str, value: object, low: int, high: int | None = None) -> None:
            if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
                span = f"{low}..{high}" if high is not None else f"at least {low}"
                problems.append(f"{name} must be a whole number {span}, got {value!r}")

        def positive(name: str, value: object, what: str, high: float = math.inf) -> None:
            if (isinstance(value, bool) or not isinstance(value, (int, float))
                    or not (math.isfinite(value) and 0 < value <= high)):
                limit = f" up to {high:g}" if math.isfinite(high) else ""
                problems.append(f"{name} must be a positive number{limit} ({what}), got {value!r}")

        whole("--budget", self.budget, 1)
        whole("batch", self.batch, 1)
        whole("--seed", self.seed, 0, 2**32 - 1)
        if self.domain_id is not None:
            whole("--domain-id", self.domain_id, 0, 232)
        positive("--rtf", self.rtf, "sim seconds per wall second, e.g. 1.5", 1000.0)
        positive("fps", self.fps, "camera frames per sim second", 120.0)
        positive("--timeout", self.timeout, "seconds before the session gives up")
        width, sep, height = self.camera_size.lower().partition("x")
        if not (sep and width.isdigit() and height.isdigit() and 16 <= int(width) <= 4096 and 16 <= int(height) <= 4096):
            problems.append(f"camera size {self.camera_size!r} is not WIDTHxHEIGHT (16..4096 each), e.g. 320x240")
        if not self.learner or not self.partner or self.learner == self.partner:
            problems.append(f"the learner and the partner must be two robots, got {self.learner!r} and {self.partner!r}")
        if problems:
            raise SessionError("nothing was started: " + "; ".join(problems))

    def graph_arguments(self) -> list[str]:
        return [
            f"setting:={self.setting}", f"strategy:={self.strategy}",
            f"partner_behaviour:={self.partner_behaviour}", f"budget:={self.budget}",
            f"batch:={self.batch}", f"seed:={self.seed}", f"rtf:={self.rtf:g}",
            f"camera_size:={self.camera_size}", f"fps:={self.fps:g}",
            f"learner:={self.learner}", f"partner:={self.partner}",
            f"state_dir:={self.state_dir}", f"fresh:={'true' if self.fresh else 'false'}",
            f"hand_over:={self.hand_over}", f"sim_dir:={self.sim_dir}", f"sim_args:={self.sim_args}",
            *([] if self.containers else ["hardware_container:=", "learning_container:="]),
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


def _graph_stopped(proc: subprocess.Popen[bytes], status_file: Path, log_path: Path) -> SessionError:
    """The error for a graph that ended by itself: the launcher's reason and the failing nodes' last lines."""
    try:
        status = json.loads(status_file.read_text())
    except (OSError, ValueError):
        status = {}
    reason = status.get("reason") if isinstance(status, dict) else None
    failed = status.get("failed", []) if isinstance(status, dict) else []
    text = f"the graph stopped by itself (exit code {proc.returncode})"
    if reason:
        text += f": {reason}"
    for failure in failed if isinstance(failed, list) else []:
        lines = "".join(f"\n    {line}" for line in failure.get("last_lines", []))
        text += f"\n  {failure.get('label')}: {failure.get('why')}" + (f"; its last lines:{lines}" if lines else "")
    return SessionError(f"{text}\n  the whole log: {log_path}")


def run_session(config: SessionConfig, on_event: Event | None = None) -> SessionResult:
    """Check the configuration, start the sim graph, watch it until the learner is done and trained, stop it."""
    on_event = on_event or (lambda _kind, _data: None)
    config.check()
    if not config.state_dir:
        config.state_dir = tempfile.mkdtemp(prefix="playmates-session-")
    if config.domain_id is None:
        config.domain_id = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    log_path = Path(config.log_path or Path(config.state_dir) / "launch.log")
    log_path.parent.mkdir(parents=True, exist_ok=True)
    # What this session alone uses and nobody keeps: the servo links (unless given) and the
    # launcher's status; removed at the end.
    private = Path(tempfile.mkdtemp(prefix="playmates-run-"))
    try:
        if not config.sim_dir:
            config.sim_dir = str(private / "sim")
        return _run(config, on_event, log_path, private / "launch-status.json")
    finally:
        shutil.rmtree(private, ignore_errors=True)
        if config.sim_dir.startswith(str(private)):
            config.sim_dir = ""


def _run(config: SessionConfig, on_event: Event, log_path: Path, status_file: Path) -> SessionResult:
    # This process must speak the same DDS as the graph: loopback only, same domain.
    os.environ.update(local_environment(config.domain_id))
    argv = [sys.executable, "-m", "playmates.cli", "launch", "sim", "--local",
            "--domain-id", str(config.domain_id), "--status-file", str(status_file), *config.graph_arguments()]
    started = time.monotonic()
    observer = _Observer(config, on_event)
    recorder = None
    proc = None
    completed = False
    try:
        with open(log_path, "ab") as log:
            if config.record:
                topics = [f"/{robot}/{topic}" for robot in (config.learner, config.partner)
                          for topic in RECORD_TOPICS]
                topics += list(RECORD_GLOBAL_TOPICS)
                recorder = subprocess.Popen(
                    [sys.executable, "-m", "playmates.cli", "bag", "record", "-o", config.record, *topics],
                    stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True,
                    preexec_fn=pdeathsig())
            proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True, preexec_fn=pdeathsig())
        trained_for = -1
        while True:
            observer.spin(0.2)
            if proc.poll() is not None:
                raise _graph_stopped(proc, status_file, log_path)
            if time.monotonic() - started > config.timeout:
                raise SessionError(f"the session did not finish within {config.timeout:g} s; see {log_path}")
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
        try:
            if proc is not None:
                stop_child(proc, timeout=20.0)
            if recorder is not None:
                try:
                    observer.spin(1.0)  # the recorder's last messages
                except KeyboardInterrupt:
                    pass
                stop_child(recorder, timeout=20.0)
        finally:
            observer.close()
    return SessionResult(
        config=config, completed=completed,
        interactions=[observer.interactions[k] for k in sorted(observer.interactions)],
        demonstrations=[observer.demonstrations[k] for k in sorted(observer.demonstrations)],
        model=dict(observer.model), decision=dict(observer.decision),
        failures=list(observer.failures), saliencies=list(observer.saliencies),
        outcomes=list(observer.outcomes),
        wall_time=time.monotonic() - started, log_path=str(log_path),
        sim_time=observer.last_stamp - observer.first_stamp if observer.first_stamp is not None else 0.0)
