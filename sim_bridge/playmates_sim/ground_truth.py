"""Ground truth as messages, for evaluation only: the object table and every executed outcome.

Topics (docs/architecture.md, "Simulated hardware only"): /sim/ground_truth/objects
(playmates_msgs/GroundTruthObjects, transient local), /sim/ground_truth/outcomes
(playmates_msgs/GroundTruthOutcome, transient local depth 100), /sim/ground_truth/<robot>/pose
(geometry_msgs/PoseStamped) and /sim/ground_truth/faults (std_msgs/String, one per firing).
No node under test subscribes to any of them.
"""

from __future__ import annotations

import math
from typing import Any

from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import PoseStamped
from playmates_msgs.msg import GroundTruthObject, GroundTruthObjects, GroundTruthOutcome

from playmates_sim.settings import Setting
from playmates_sim.world import Outcome

OBJECTS_TOPIC = "/sim/ground_truth/objects"
OUTCOMES_TOPIC = "/sim/ground_truth/outcomes"
FAULTS_TOPIC = "/sim/ground_truth/faults"


def pose_topic(robot: str) -> str:
    return f"/sim/ground_truth/{robot}/pose"


def stamp(msg_time: Any, ns: int) -> Any:
    msg_time.sec = int(ns // 1_000_000_000)
    msg_time.nanosec = int(ns % 1_000_000_000)
    return msg_time


def objects_message(setting: Setting, now_ns: int) -> GroundTruthObjects:
    msg = GroundTruthObjects()
    stamp(msg.header.stamp, now_ns)
    msg.header.frame_id = "world"
    msg.setting = setting.name
    msg.description = setting.description
    rule = setting.environment.sounding_actions
    msg.sounding_actions = "all" if rule.always else "; ".join(
        ", ".join(
            [f"{k}={'|'.join(sorted(v))}" for k, v in c.include.items()]
            + [f"{k}!={'|'.join(sorted(v))}" for k, v in c.exclude.items()]
        )
        for c in rule.conditions
    )
    items = []
    for o in setting.layout.objects:
        items.append(GroundTruthObject(id=o.id, colour=o.colour, size=o.size, shape=o.shape, x=float(o.x), y=float(o.y),
                         diameter=float(o.diameter), sound_maker=setting.environment.is_sound_maker(o.id)))
    msg.objects = items
    return msg


def outcome_message(outcome: Outcome) -> GroundTruthOutcome:
    msg = GroundTruthOutcome()
    stamp(msg.header.stamp, int(round(outcome.t * 1e9)))
    msg.header.frame_id = "world"
    msg.robot = outcome.robot
    msg.object_id = outcome.object_id
    msg.action_type = outcome.action_type
    msg.parameters = [KeyValue(key=k, value=v) for k, v in sorted(outcome.parameters.items())]
    msg.action = outcome.action()
    msg.measured_distance = float(outcome.distance_m)
    msg.measured_speed = float(outcome.measure) if outcome.action_type == "poke" else math.nan
    msg.measured_width = float(outcome.measure) if outcome.action_type == "grasp" else math.nan
    msg.sound_maker = bool(outcome.sound_maker)
    msg.sound = bool(outcome.sound)
    return msg


def pose_message(body: Any, now_ns: int) -> PoseStamped:
    msg = PoseStamped()
    stamp(msg.header.stamp, now_ns)
    msg.header.frame_id = "world"
    msg.pose.position.x = float(body.pose.x)
    msg.pose.position.y = float(body.pose.y)
    msg.pose.orientation.z = math.sin(body.pose.yaw / 2.0)
    msg.pose.orientation.w = math.cos(body.pose.yaw / 2.0)
    return msg
