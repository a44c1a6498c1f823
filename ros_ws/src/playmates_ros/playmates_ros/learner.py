"""learner: the robot's sound-making classifier, fed by its own interaction records.

Each record on ``interactions`` is journalled (fsync'ed) before it is acknowledged on
``interactions/ack``, so a restart resumes with every acknowledged interaction and a record
sent again is not counted twice. A record the journal refuses for good (malformed, another
robot's, outside the physical domain, in conflict with a journalled one: playmates.journal's
RecordRejected) is answered with an ack marked ``rejected`` and the reason, so the behaviour does
not resend it forever; it is logged once per sequence and kept aside in ``<journal>.rejected``.
When the disk fails, nothing is acknowledged and the record is resent. What the journal set aside
when it was opened is logged at start-up. The SVM of the learning core is trained in batch after every
``batch`` interactions (8 in the physical experiment) and on ``learner/train``; after each
training the node publishes ``learner/model``, ``learner/predictions`` for every object-action
pair and ``learner/decision``, the answer to "make a sound".

With ``evaluate:=true`` (simulated hardware only) it also scores the model against the world's
ground truth (/sim/ground_truth/objects names the running setting); that truth is used for the
report only, never for training or decisions.
"""

from __future__ import annotations

import logging
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
from diagnostic_msgs.msg import KeyValue
from playmates_msgs.msg import (
    Decision,
    GroundTruthObjects,
    InteractionAck,
    ModelState,
    Prediction,
    Predictions,
)
from playmates_msgs.msg import Interaction as InteractionMsg
from rclpy.node import Node
from std_msgs.msg import Empty

from playmates.domain import (
    DomainError,
    Interaction,
    physical_domain,
    physical_environment,
)
from playmates.journal import InteractionJournal, JournalError, RecordRejected
from playmates.learner import CLASSIFIERS, Learner
from playmates.metrics import evaluate
from playmates_ros.logs import core_logs_to
from playmates_ros.qos import MODEL, RECORDS
from playmates_ros.records import record_from_msg
from playmates_ros.spin import run

NAN = float("nan")


def default_journal(robot: str) -> str:
    """Where a robot's journal lives unless the 'journal' parameter says otherwise."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return str(Path(base) / "playmates" / (robot or "robot") / "journal.jsonl")


class LearnerNode(Node):
    """Journal interactions, train in batch, answer "make a sound"."""

    def __init__(self) -> None:
        super().__init__("learner")
        robot = self.declare_parameter("robot", self.get_namespace().strip("/")).value
        journal = self.declare_parameter("journal", "").value or default_journal(robot)
        batch = int(self.declare_parameter("batch", 8).value)
        classifier = self.declare_parameter("classifier", "svm").value
        class_weight = self.declare_parameter("class_weight", "").value or None
        shared_distance = bool(self.declare_parameter("shared_distance", False).value)
        self.evaluate_enabled = bool(self.declare_parameter("evaluate", False).value)
        fresh = bool(self.declare_parameter("fresh", False).value)
        if batch < 1:
            raise SystemExit(f"learner: parameter 'batch' must be at least 1, got {batch}")
        if classifier not in CLASSIFIERS:
            raise SystemExit(f"learner: parameter 'classifier' is one of {', '.join(CLASSIFIERS)}, "
                             f"got {classifier!r}")
        self.robot = robot
        self.batch = batch
        self.domain = physical_domain(shared_distance=shared_distance)
        self.learner = Learner(self.domain, classifier=classifier, class_weight=class_weight)
        self.truth: np.ndarray | None = None
        self.setting = ""
        if fresh and Path(journal).exists():
            # A new session never deletes an old one's data: the journal is set aside.
            kept = Path(journal).with_name(f"{Path(journal).name}.{time.strftime('%Y%m%d-%H%M%S')}")
            Path(journal).rename(kept)
            self.get_logger().info(f"fresh session: the previous journal is kept as {kept}")
        # What the journal sets aside on opening (each named by sequence) and mends is said here.
        core_logs_to(self, "playmates.journal", logging.WARNING)
        try:
            self.journal = InteractionJournal(journal, robot=robot, domain=self.domain)
        except JournalError as exc:
            raise SystemExit(f"learner: {exc}") from None
        self._refused: dict[tuple[str, int], int] = {}  # (robot, sequence) -> times refused

        self.ack_pub = self.create_publisher(InteractionAck, "interactions/ack", RECORDS)
        self.model_pub = self.create_publisher(ModelState, "learner/model", MODEL)
        self.predictions_pub = self.create_publisher(Predictions, "learner/predictions", MODEL)
        self.decision_pub = self.create_publisher(Decision, "learner/decision", MODEL)
        self.create_subscription(InteractionMsg, "interactions", self.on_interaction, RECORDS)
        self.create_subscription(Empty, "learner/train", lambda _msg: self.train("on request"), 10)
        if self.evaluate_enabled:
            self.create_subscription(GroundTruthObjects, "/sim/ground_truth/objects",
                                     self.on_ground_truth, MODEL)

        resumed = 0
        for record in self.journal:
            if self._add(record):
                resumed += 1
        self.get_logger().info(
            f"journal {self.journal.path}: resumed with {resumed} interaction(s); "
            f"training after every {batch}")
        if len(self.learner.interactions) >= batch:
            self.train("resumed from the journal")
        else:
            self.publish_model()

    def _add(self, record: dict[str, Any]) -> bool:
        """Add a journalled record to the training set; False if it does not fit the domain."""
        try:
            action = self.domain.parse_action(
                " ".join([record["action_type"],
                          *(f"{k}={v}" for k, v in record.get("parameters", {}).items())]))
            self.learner.add(Interaction(record["object_id"], str(action), bool(record["sound"])))
        except (DomainError, KeyError) as exc:
            self.get_logger().error(
                f"interaction {record.get('robot')}#{record.get('sequence')} does not fit the "
                f"physical domain ({exc}); kept in the journal, left out of training")
            return False
        return True

    def on_interaction(self, msg: Any) -> None:
        record = record_from_msg(msg)
        try:
            new = self.journal.append(record)
        except RecordRejected as exc:
            self._refuse(msg, record, exc)
            return
        except JournalError as exc:
            self.get_logger().error(f"not acknowledged, will be resent: {exc}")
            return
        self._ack(msg)
        if not new:
            return
        added = self._add(record)
        count = len(self.learner.interactions)
        self.get_logger().info(
            f"interaction #{record['sequence']}: {record['action_type']} on {record['object_id']} "
            f"-> {'sound' if record['sound'] else 'silence'} ({count} in the training set)")
        if added and count % self.batch == 0:
            self.train(f"batch of {self.batch}")

    def _ack(self, msg: Any, reason: str | None = None) -> None:
        ack = InteractionAck(robot=msg.robot, sequence=msg.sequence, rejected=reason is not None,
                             reason=reason or "")
        ack.header.stamp = self.get_clock().now().to_msg()
        self.ack_pub.publish(ack)

    def _refuse(self, msg: Any, record: dict[str, Any], exc: RecordRejected) -> None:
        """Answer a record refused for good as rejected; log it once per (robot, sequence)."""
        key = (str(msg.robot), int(msg.sequence))
        times = self._refused.get(key, 0)
        if times == 0:
            if len(self._refused) >= 10000:  # a flood of distinct hostile sequences
                self._refused.clear()
            self.get_logger().error(f"{exc}; answered as rejected, so it is not resent")
        self._refused[key] = times + 1
        if record["robot"] != self.robot:
            return  # another robot's record: not this learner's to answer
        self._ack(msg, exc.rejection.reason)

    def on_ground_truth(self, msg: Any) -> None:
        try:
            environment = physical_environment(msg.setting, domain=self.domain)
        except DomainError as exc:
            self.get_logger().warning(f"cannot evaluate against setting {msg.setting!r}: {exc}")
            return
        first = self.truth is None
        self.truth, self.setting = environment.truth.ravel(), msg.setting
        if first:
            self.get_logger().info(f"evaluating against the world's setting {msg.setting!r}")
            if self.learner.trained:
                self.publish_model()

    def train(self, why: str) -> None:
        if not self.learner.interactions:
            self.get_logger().warning(f"training requested ({why}) but no interaction yet")
            return
        model = self.learner.fit()
        self.get_logger().info(
            f"trained model v{self.learner.version} on {model.examples} interaction(s) "
            f"({model.positives} with sound), {why}")
        self.publish_model()
        self.publish_predictions()
        self.publish_decision()

    def publish_model(self) -> None:
        model = self.learner.model
        msg = ModelState(robot=self.robot, classifier=self.learner.classifier,
                         version=self.learner.version, trained=model is not None,
                         recall=NAN, accuracy=NAN, precision=NAN, correct_decision=NAN)
        msg.header.stamp = self.get_clock().now().to_msg()
        if model is not None:
            msg.examples, msg.positives = model.examples, model.positives
            if self.truth is not None:
                scores = self.learner.confidences().ravel()
                result = evaluate(scores, self.truth, model.threshold)
                msg.test_cases = int(self.truth.size)
                msg.recall = float(result["recall"])
                msg.accuracy = float(result["accuracy"])
                msg.precision = float(result["precision"])
                msg.correct_decision = float(result["correct_decision"])
                self.get_logger().info(
                    f"v{self.learner.version} against {self.setting!r} over {msg.test_cases} "
                    f"test cases: recall {msg.recall:.2f}, accuracy {msg.accuracy:.2f}, "
                    f"correct decision {msg.correct_decision:.2f}")
        self.model_pub.publish(msg)

    def publish_predictions(self) -> None:
        confidences = self.learner.confidences()
        threshold = self.learner.model.threshold
        msg = Predictions(robot=self.robot, version=self.learner.version)
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.predictions = [
            Prediction(object_id=obj.id, action=str(action),
                       sound=bool(confidences[o, a] > threshold),
                       confidence=float(confidences[o, a]))
            for o, obj in enumerate(self.domain.objects)
            for a, action in enumerate(self.domain.actions)
        ]
        self.predictions_pub.publish(msg)

    def publish_decision(self) -> None:
        msg = Decision(robot=self.robot, version=self.learner.version, valid=False,
                       confidence=NAN)
        msg.header.stamp = self.get_clock().now().to_msg()
        choice = self.learner.decide()
        if choice is not None:
            obj, action, confidence = choice
            msg.valid, msg.object_id, msg.action_type = True, obj.id, action.action_type
            msg.parameters = [KeyValue(key=k, value=v) for k, v in action.parameters]
            msg.confidence = confidence
            self.get_logger().info(f"to make a sound: {action} on {obj.id} ({confidence:.2f})")
        else:
            self.get_logger().info("to make a sound: no pair is predicted to sound yet")
        self.decision_pub.publish(msg)

    def destroy_node(self) -> None:
        self.journal.close()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return run(LearnerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
