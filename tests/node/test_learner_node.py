"""The learner node as a real process: journal before ack, batch training, restart, decision."""

from __future__ import annotations

import math

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from playmates.domain import physical_domain, physical_environment
from playmates.tools.interfaces import get_message
from playmates_ros.records import msg_from_record
from support.processes import TopicListener, TopicPublisher, start_node, wait_until

RECORDS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
SETTING = "act50-obj50"  # small objects sound when poked


def interactions(n: int) -> list[dict]:
    """n interactions of Jimmy in the physical world, outcomes from the setting's truth."""
    domain = physical_domain()
    env = physical_environment(SETTING, domain=domain)
    out = []
    for i in range(n):
        obj = domain.objects[i % domain.n_objects]
        action = domain.actions[(5 * i) % domain.n_actions]
        out.append({"robot": "jimmy", "sequence": i + 1, "object_id": obj.id,
                    "context": dict(obj.features), "action_type": action.action_type,
                    "parameters": dict(action.parameters), "sound": env.sounds(obj, action),
                    "strategy": "random", "demonstration": "", "stamp": float(i)})
    return out


def spin_until(listeners, predicate, timeout, what):
    """Spin every listener until ``predicate()`` holds (messages arrive only while spinning)."""
    def step():
        for listener in listeners:
            listener.spin_for(0.02)
        return predicate()
    return wait_until(step, timeout, what=what)


def learner(tmp_path, *extra):
    return start_node("learner", "-r", "__ns:=/jimmy", "-p", f"journal:={tmp_path / 'j.jsonl'}",
                      "-p", "batch:=8", *extra)


def test_learner_journals_acks_trains_and_resumes_after_a_kill(tmp_path):
    records = interactions(9)
    with TopicPublisher("/sim/ground_truth/objects", "playmates_msgs/msg/GroundTruthObjects",
                        LATCHED) as truth:
        gt = get_message("playmates_msgs/msg/GroundTruthObjects")(setting=SETTING)
        truth.publish(gt)
        with TopicPublisher("/jimmy/interactions", "playmates_msgs/msg/Interaction", RECORDS) as pub, \
             TopicListener("/jimmy/interactions/ack", "playmates_msgs/msg/InteractionAck", RECORDS) as acks, \
             TopicListener("/jimmy/learner/model", "playmates_msgs/msg/ModelState", LATCHED) as models, \
             TopicListener("/jimmy/learner/predictions", "playmates_msgs/msg/Predictions", LATCHED) as preds:
            node = learner(tmp_path, "-p", "evaluate:=true")
            with node:
                node.wait_for_line("resumed with 0", timeout=20)
                pub.wait_for_subscribers(1)
                for record in records[:8]:
                    pub.publish(msg_from_record(record))
                acks.wait_for(8, timeout=20)
                assert sorted(a.sequence for a in acks.messages) == list(range(1, 9))
                # Scored once the world's truth has reached the learner (it may come after v1).
                spin_until([models], lambda: any(m.version == 1 and m.test_cases for m in models.messages),
                           20, "model v1 scored against the ground truth")
                model = [m for m in models.messages if m.version == 1 and m.test_cases][-1]
                assert model.trained and model.examples == 8 and model.test_cases == 72
                assert 0.0 <= model.recall <= 1.0 and not math.isnan(model.accuracy)
                predictions = preds.wait_for(1, timeout=20)[-1]
                assert len(predictions.predictions) == 72
                node.proc.kill()  # a crash, not a clean stop
                node.proc.wait()
            # The restarted learner resumes with all 8 and does not count a resent one twice.
            with learner(tmp_path) as again:
                again.wait_for_line("resumed with 8", timeout=20)
                again.wait_for_line("trained model v1 on 8", timeout=20)
                before = len(acks.messages)
                pub.publish(msg_from_record(records[7]))          # resent after the restart
                pub.publish(msg_from_record(records[8]))          # a new one
                spin_until([acks], lambda: len(acks.messages) >= before + 2, 20, "acks after restart")
                again.wait_for_line("9 in the training set", timeout=20)
                assert again.count_lines("in the training set") == 1


def test_learner_rejects_a_bad_batch_parameter(tmp_path):
    with learner(tmp_path, "-p", "batch:=0") as node:
        code = node.wait_exit(20)
    assert code != 0 and "batch" in node.output
