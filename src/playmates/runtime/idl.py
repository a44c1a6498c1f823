"""cyclonedds IdlStruct classes for ROS types: the DDS type name and layout, not the codec.

Cyclone needs a type object per topic for matching and type discovery (XTypes). We give it an
IdlStruct with ROS 2's name (``pkg::msg::dds_::Name_``) and the exact .msg layout and member
names, so a plain cyclonedds program declaring the same struct matches our readers and writers.
Payload bytes never go through these classes: the runtime writes and takes serialized CDR
(see playmates.runtime.dds), produced by rosbags.
"""

from __future__ import annotations

import threading
from typing import Any

from cyclonedds.idl import IdlStruct, make_idl_struct
from cyclonedds.idl import types as t
from rosbags.typesys.base import Nodetype

from playmates.runtime import messages

_PRIMITIVES: dict[str, Any] = {
    "bool": bool,
    "byte": t.uint8,
    "char": t.uint8,
    "int8": t.int8,
    "uint8": t.uint8,
    "int16": t.int16,
    "uint16": t.uint16,
    "int32": t.int32,
    "uint32": t.uint32,
    "int64": t.int64,
    "uint64": t.uint64,
    "float32": t.float32,
    "float64": t.float64,
}
_CACHE: dict[str, type[IdlStruct]] = {}
_LOCK = threading.RLock()


def _annotation(desc: Any) -> Any:
    kind = desc[0]
    if kind == Nodetype.BASE:
        typ, bound = desc[1]
        if typ == "string":
            return t.bounded_str[bound] if bound else str
        return _PRIMITIVES[typ]
    if kind == Nodetype.NAME:
        return idl_struct(desc[1])
    sub, length = desc[1]
    inner = _annotation(sub)
    if kind == Nodetype.ARRAY:
        return t.array[inner, length]
    return t.sequence[inner, length] if length else t.sequence[inner]


def idl_struct(typename: str) -> type[IdlStruct]:
    """The IdlStruct declaring ``typename`` ('pkg/msg/Name') under its ROS 2 DDS type name."""
    with _LOCK:
        cls = _CACHE.get(typename)
        if cls is None:
            _, fields = messages.fielddefs(typename)
            annotated = {name: _annotation(desc) for name, desc in fields}
            if not annotated:
                # An empty struct is not valid IDL; rosidl adds this member for empty messages.
                annotated = {"structure_needs_at_least_one_member": t.uint8}
            short = typename.split("/")[-1] + "_"
            cls = make_idl_struct(short, messages.dds_type_name(typename), annotated)
            _CACHE[typename] = cls
        return cls
