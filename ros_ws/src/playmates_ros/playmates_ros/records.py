"""Interaction records between their message form and the core's plain-dict form.

The core (journal, relay, learner, behaviour logic) works on plain dicts so it never imports
ROS; the nodes convert at the topic boundary with these two functions and nothing else.
"""

from __future__ import annotations

import math
from typing import Any

from diagnostic_msgs.msg import KeyValue
from playmates_msgs.msg import Interaction

from playmates.records import fields

#: Record keys carried one to one by Interaction fields.
_PLAIN = ("robot", "sequence", "object_id", "action_type", "sound", "strategy", "demonstration")


def record_from_msg(msg: Any) -> dict[str, Any]:
    """Return the plain record of an Interaction message (stamp as float seconds)."""
    record: dict[str, Any] = {key: getattr(msg, key) for key in _PLAIN}
    record["sequence"] = int(record["sequence"])
    record["sound"] = bool(record["sound"])
    # A key given twice stays a list of pairs, which the relay and the journal refuse by name.
    record["context"] = fields((kv.key, kv.value) for kv in msg.context)
    record["parameters"] = fields((kv.key, kv.value) for kv in msg.parameters)
    level = float(msg.sound_level)
    record["sound_level"] = None if math.isnan(level) else level
    record["stamp"] = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
    return record


def msg_from_record(record: dict[str, Any]) -> Any:
    """Return the Interaction message of a plain record (the inverse of record_from_msg)."""
    msg = Interaction()
    for key in _PLAIN:
        if key in record:
            setattr(msg, key, record[key])
    msg.context = [KeyValue(key=k, value=v) for k, v in record.get("context", {}).items()]
    msg.parameters = [KeyValue(key=k, value=v) for k, v in record.get("parameters", {}).items()]
    level = record.get("sound_level")
    msg.sound_level = float("nan") if level is None else float(level)
    stamp = float(record.get("stamp", 0.0))
    msg.header.stamp.sec = int(stamp)
    msg.header.stamp.nanosec = int(round((stamp - int(stamp)) * 1e9)) % 1_000_000_000
    msg.header.frame_id = record.get("robot", "")
    return msg
