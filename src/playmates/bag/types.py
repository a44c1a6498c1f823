"""Message definitions and type hashes for the bag writer: rosbags' Jazzy store plus msg_defs/.

A rosbag2 bag stores, per topic, the message definition (the .msg text with its dependencies,
``ros2msg`` encoding) and the RIHS01 type hash, so any reader can decode it without the
interface packages. rosbags ships the standard Jazzy interfaces; the project's own come from
msg_defs/ (the same files playmates_msgs is built from).
"""

from __future__ import annotations

import os
import threading
from functools import cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from playmates.bag.errors import BagError

__all__ = ["MSG_DEFS", "message_definition", "type_hash", "typestore"]

#: The project's .msg files (override with PLAYMATES_MSG_DEFS).
MSG_DEFS = Path(os.environ.get("PLAYMATES_MSG_DEFS", Path(__file__).resolve().parents[3] / "msg_defs"))
_LOCK = threading.Lock()


@cache
def typestore() -> Typestore:
    """Jazzy's standard types and playmates_msgs, as rosbags knows them."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for path in sorted(MSG_DEFS.glob("*.msg")):
        try:
            store.register(get_types_from_msg(path.read_text(encoding="utf-8"), f"playmates_msgs/msg/{path.stem}"))
        except Exception as exc:  # rosbags raises its own parse errors
            raise BagError(f"cannot parse message definition {path}: {exc}; fix the .msg syntax") from exc
    return store


def _known(typename: str) -> Typestore:
    store = typestore()
    if typename not in store.fielddefs:
        raise BagError(f"no message definition for {typename}: it is neither a standard ROS 2 Jazzy "
                       f"type nor one of {MSG_DEFS}/*.msg")
    return store


def message_definition(typename: str) -> str:
    """The concatenated .msg text rosbag2 stores for ``typename``."""
    with _LOCK:
        return _known(typename).generate_msgdef(typename, ros_version=2)[0]


def type_hash(typename: str) -> str:
    """The RIHS01 hash of ``typename`` (``RIHS01_<sha256>``), as rosidl computes it."""
    with _LOCK:
        return _known(typename).hash_rihs01(typename)
