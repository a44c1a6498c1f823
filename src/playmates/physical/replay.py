"""Replaying a recorded session into a fresh learner reproduces the session's model.

The bag holds what the robot's learner node received (``<robot>/interactions``) and what it
published after its last training (``<robot>/learner/predictions``). A fresh learner node, with
an empty journal of its own, is fed the bag's interactions by ``playmates bag play`` and asked
to train; its predictions for all 72 pairs must equal the recorded ones.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import rclpy
from playmates_msgs.msg import Interaction, InteractionAck, Predictions
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from std_msgs.msg import Empty

from playmates.bag.reader import BagReader
from playmates.children import pdeathsig, stop_child
from playmates.launch.dds import local_environment
from playmates.session import SessionError
from playmates_ros.qos import MODEL, RECORDS, reliable


@dataclass
class ReplayOutcome:
    """The recorded model and the replayed one, pair by pair."""

    interactions: int
    recorded: dict[tuple[str, str], tuple[bool, float]]
    replayed: dict[tuple[str, str], tuple[bool, float]]

    @property
    def identical(self) -> bool:
        if set(self.recorded) != set(self.replayed) or not self.recorded:
            return False
        return all(self.recorded[k][0] == self.replayed[k][0]
                   and math.isclose(self.recorded[k][1], self.replayed[k][1], rel_tol=1e-6, abs_tol=1e-6)
                   for k in self.recorded)

    def summary(self) -> str:
        same = sum(self.recorded.get(k, (None,))[0] == v[0] for k, v in self.replayed.items())
        verdict = "the SAME model" if self.identical else "a DIFFERENT model"
        return (f"replayed {self.interactions} interactions into a fresh learner: {verdict} "
                f"({same} of {len(self.recorded)} predictions agree, "
                f"{sum(v[0] for v in self.replayed.values())} pairs predicted to sound)")


def _predictions(msg) -> dict[tuple[str, str], tuple[bool, float]]:
    return {(p.object_id, p.action): (bool(p.sound), float(p.confidence)) for p in msg.predictions}


def recorded_model(bag: Path, robot: str) -> tuple[int, dict[tuple[str, str], tuple[bool, float]]]:
    """(number of interactions, last predictions) of ``robot``'s learner in the bag."""
    sequences: set[int] = set()
    last = None
    with BagReader(bag) as reader:
        for topic, _stamp, data in reader.messages({f"/{robot}/interactions", f"/{robot}/learner/predictions"}):
            if topic.endswith("/interactions"):
                sequences.add(int(deserialize_message(data, Interaction).sequence))
            else:
                last = deserialize_message(data, Predictions)
    if last is None:
        raise SessionError(f"bag {bag} has no /{robot}/learner/predictions: record a whole session "
                           "with `playmates physical record`")
    return len(sequences), _predictions(last)


def replay_into_fresh_learner(bag: Path, robot: str = "jimmy", rate: float = 5.0,
                              domain_id: int | None = None, timeout: float = 120.0) -> ReplayOutcome:
    """Play the bag's interactions into a new learner node; return both models."""
    count, recorded = recorded_model(bag, robot)
    os.environ.update(local_environment(domain_id))
    context = Context()
    rclpy.init(args=[], context=context, domain_id=domain_id)
    node = Node("replay_check", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    acks: set[int] = set()
    replayed: list = []
    node.create_subscription(InteractionAck, f"/{robot}/interactions/ack",
                             lambda m: None if m.rejected else acks.add(int(m.sequence)), RECORDS)
    node.create_subscription(Predictions, f"/{robot}/learner/predictions", replayed.append, MODEL)
    train = node.create_publisher(Empty, f"/{robot}/learner/train", reliable(10))
    scratch = Path(tempfile.mkdtemp(prefix="playmates-replay-"))  # the fresh learner's journal; removed at the end
    journal = scratch / "journal.jsonl"
    learner = player = None

    def spin_until(predicate, what: str) -> None:
        assert learner is not None
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                raise SessionError(f"replay: timed out waiting for {what}")
            if learner.poll() is not None:
                raise SessionError(f"replay: the fresh learner exited with {learner.returncode}")
            executor.spin_once(timeout_sec=0.05)

    try:
        # Both children are told by the kernel to stop should this process die without stopping them.
        learner = subprocess.Popen(
            [sys.executable, "-m", "playmates_ros.learner", "--ros-args", "-r", f"__ns:=/{robot}",
             "-p", f"robot:={robot}", "-p", f"journal:={journal}", "-p", "batch:=1000000"],
            stdin=subprocess.DEVNULL, preexec_fn=pdeathsig())
        spin_until(lambda: train.get_subscription_count() > 0, "the fresh learner")
        player = subprocess.Popen([sys.executable, "-m", "playmates.cli", "bag", "play", str(bag),
                                   "--rate", f"{rate:g}", "--topics", f"/{robot}/interactions"],
                                  stdin=subprocess.DEVNULL, preexec_fn=pdeathsig())
        spin_until(lambda: len(acks) >= count, f"{count} interactions acknowledged")
        train.publish(Empty())
        spin_until(lambda: bool(replayed) and len(replayed[-1].predictions) > 0, "the replayed model")
    finally:
        try:
            for proc in (player, learner):
                stop_child(proc)
        finally:
            node.destroy_node()
            executor.shutdown(timeout_sec=1.0)
            context.try_shutdown()
            shutil.rmtree(scratch, ignore_errors=True)
    return ReplayOutcome(count, recorded, _predictions(replayed[-1]))
