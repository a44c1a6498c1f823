"""Message types by name, and messages to and from plain data and YAML, for the tools.

This is rosidl_runtime_py's job (``get_message``, ``message_to_yaml``, ``message_to_csv``,
``set_message_fields``), but rosidl_runtime_py is not among the ROS 2 wheels on PyPI, so the
tools carry these few functions with its contracts and output: ``message_to_yaml`` prints what
``ros2 topic echo`` prints (the same YAML dumper settings, truncation and ``<sequence type:
...>`` abbreviations, read off rosidl_runtime_py 0.13, Jazzy), and ``message_to_csv`` keeps an
empty array as an empty column. Field types come from the generated classes' ``SLOT_TYPES``
(rosidl_parser definitions), as there.
"""

from __future__ import annotations

import array
import importlib
import sys
import time
from collections import OrderedDict
from typing import Any

import numpy as np
import yaml
from rosidl_parser import definition

from playmates.tools.errors import ToolError

__all__ = [
    "get_message",
    "message_from_yaml",
    "message_to_csv",
    "message_to_ordereddict",
    "message_to_yaml",
    "normalize_type_name",
    "set_message_fields",
    "stamp_fields",
    "type_name",
]


def normalize_type_name(identifier: str) -> str:
    """``std_msgs/String`` or ``std_msgs/msg/String`` -> ``std_msgs/msg/String``."""
    parts = identifier.strip().split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or parts[1] != "msg" or not all(p.isidentifier() for p in parts):
        raise ToolError(f"'{identifier}' is not a message type name; write it as 'pkg/msg/Name', "
                        "e.g. 'std_msgs/msg/String'")
    return "/".join(parts)


def get_message(identifier: str) -> type:
    """The generated class of ``pkg/msg/Name`` (rosidl_runtime_py.utilities.get_message)."""
    pkg, _, name = normalize_type_name(identifier).split("/")
    try:
        module = importlib.import_module(f"{pkg}.msg")
    except ImportError as exc:
        raise ToolError(f"unknown message type '{identifier}': the interface package {pkg!r} is not "
                        f"installed here ({exc}); playmates_msgs comes from scripts/bootstrap.sh, the "
                        "standard ones from ros-jazzy-common-interfaces (or apt on a robot)") from None
    cls = getattr(module, name, None)
    if cls is None or not hasattr(cls, "SLOT_TYPES"):
        known = sorted(n for n in dir(module) if hasattr(getattr(module, n), "SLOT_TYPES"))
        raise ToolError(f"unknown message type '{identifier}'; {pkg} has {', '.join(known) or 'no messages'}")
    return cls


def type_name(msg: Any) -> str:
    """``pkg/msg/Name`` of a message or message class."""
    cls = msg if isinstance(msg, type) else type(msg)
    if not hasattr(cls, "SLOT_TYPES"):
        raise ToolError(f"{cls!r} is not a generated ROS 2 message class")
    return f"{cls.__module__.split('.')[0]}/msg/{cls.__name__}"


def _slot_types(msg: Any) -> OrderedDict[str, Any]:
    return OrderedDict(zip(msg.get_fields_and_field_types().keys(), msg.SLOT_TYPES, strict=True))


def _type_label(value_type: Any) -> str:
    if isinstance(value_type, definition.BasicType):
        return value_type.typename
    if isinstance(value_type, definition.AbstractString):
        return "string"
    if isinstance(value_type, definition.AbstractWString):
        return "wstring"
    if isinstance(value_type, definition.NamedType):
        return value_type.name
    if isinstance(value_type, definition.NamespacedType):
        return "/".join(value_type.namespaced_name())
    return "unknown"


def _abbreviated(value: Any, field_type: Any) -> str:
    label = _type_label(field_type.value_type)
    if isinstance(field_type, definition.Array):
        return f"<array type: {label}[{field_type.size}]>"
    if isinstance(field_type, definition.BoundedSequence):
        return f"<sequence type: {label}[{field_type.maximum_size}], length: {len(value)}>"
    if isinstance(field_type, definition.UnboundedSequence):
        return f"<sequence type: {label}, length: {len(value)}>"
    return "unknown"


def _convert(value: Any, field_type: Any = None, truncate: int | None = None,
             no_arr: bool = False, no_str: bool = False) -> Any:
    if isinstance(value, bytes):
        if truncate is not None and len(value) > truncate:
            return "".join(chr(c) for c in value[:truncate]) + "..."
        return "".join(chr(c) for c in value)
    if isinstance(value, str):
        if no_str:
            return f"<string length: <{len(value)}>>"
        if truncate is not None and len(value) > truncate:
            return value[:truncate] + "..."
        return value
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        kind = tuple if isinstance(value, tuple) else list
        if no_arr and field_type is not None:
            return _abbreviated(value, field_type)
        if truncate is not None and len(value) > truncate:
            items = [_convert(v, None, truncate, no_arr, no_str) for v in value[:truncate]]
            return kind([*items, "..."])
        return kind(_convert(v, None, truncate, no_arr, no_str) for v in value)
    if isinstance(value, np.number):
        return value.item()
    if isinstance(value, (bool, float, int)):
        return value
    return message_to_ordereddict(value, truncate_length=truncate, no_arr=no_arr, no_str=no_str)


def message_to_ordereddict(msg: Any, *, truncate_length: int | None = None, no_arr: bool = False,
                           no_str: bool = False) -> OrderedDict[str, Any]:
    """The message as nested OrderedDicts of plain values, fields in definition order."""
    out: OrderedDict[str, Any] = OrderedDict()
    for name, field_type in _slot_types(msg).items():
        out[name] = _convert(getattr(msg, name, None), field_type, truncate_length, no_arr, no_str)
    return out


class _Dumper(yaml.Dumper):
    """yaml.dump's own dumper, with OrderedDicts as plain mappings in their order."""


def _represent_ordereddict(dumper: yaml.Dumper, data: OrderedDict[str, Any]) -> yaml.MappingNode:
    items = [(dumper.represent_data(k), dumper.represent_data(v)) for k, v in data.items()]
    return yaml.nodes.MappingNode("tag:yaml.org,2002:map", items)


_Dumper.add_representer(OrderedDict, _represent_ordereddict)


def message_to_yaml(msg: Any, *, truncate_length: int | None = None, no_arr: bool = False,
                    no_str: bool = False, flow_style: bool = False) -> str:
    """What ``ros2 topic echo`` prints for one message (without the ``---``)."""
    data = message_to_ordereddict(msg, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str)
    return yaml.dump(data, Dumper=_Dumper, allow_unicode=True, width=sys.maxsize, default_flow_style=flow_style)


def message_to_csv(msg: Any, *, truncate_length: int | None = None, no_arr: bool = False,
                   no_str: bool = False) -> str:
    """One comma-separated line, as ``ros2 topic echo --csv`` prints it (empty arrays keep a column)."""

    def text(value: Any, field_type: Any = None) -> str:
        if isinstance(value, (list, tuple, array.array, np.ndarray)):
            if no_arr and field_type is not None:
                return _abbreviated(value, field_type)
            out = ""
            for i, item in enumerate(value):
                if out:
                    out += ","
                if truncate_length is not None and i >= truncate_length:
                    out += "..."
                    break
                out += text(item)
            return out
        if isinstance(value, (bool, bytes, float, int, str, np.number)):
            if no_str and isinstance(value, str):
                value = f"<string length: <{len(value)}>>"
            elif isinstance(value, (bytes, str)) and truncate_length is not None and len(value) > truncate_length:
                value = value[:truncate_length] + (b"..." if isinstance(value, bytes) else "...")
            return str(value)
        return message_to_csv(value, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str)

    return ",".join(text(getattr(msg, name), field_type) for name, field_type in _slot_types(msg).items())


_INT_RANGES = {f"{sign}int{bits}": ((0, 2**bits - 1) if sign else (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1))
               for sign in ("", "u") for bits in (8, 16, 32, 64)}
_INT_RANGES.update({"octet": (0, 255), "char": (0, 255)})


def _now(msg_time: Any) -> None:
    ns = time.time_ns()
    msg_time.sec, msg_time.nanosec = ns // 1_000_000_000, ns % 1_000_000_000


def set_message_fields(msg: Any, values: Any, *, where: str | None = None) -> Any:
    """Fill ``msg`` from a mapping (parsed YAML), as ``ros2 topic pub`` does; returns ``msg``.

    ``now`` for a builtin_interfaces/Time field and ``auto`` for a std_msgs/Header stamp them
    with the current time. An unknown field or a value that does not fit raises ToolError
    naming the field and what it takes.
    """
    where = where or type_name(msg)
    if values is None:
        return msg
    if not isinstance(values, dict):
        raise ToolError(f"{where} needs a mapping of field names to values, got {values!r}")
    slots = _slot_types(msg)
    for name, value in values.items():
        here = f"{where}.{name}"
        if name not in slots:
            raise ToolError(f"{where} has no field '{name}'; its fields are {', '.join(slots)}")
        current = getattr(msg, name)
        field_type = slots[name]
        try:
            if isinstance(field_type, definition.NamespacedType):
                if type_name(current) == "builtin_interfaces/msg/Time" and value == "now":
                    _now(current)
                elif type_name(current) == "std_msgs/msg/Header" and value == "auto":
                    _now(current.stamp)
                else:
                    set_message_fields(current, value, where=here)
                continue
            if isinstance(field_type, definition.AbstractNestedType):
                if not isinstance(value, (list, tuple)):
                    raise ToolError(f"{here} is a list ({_abbreviated(current, field_type)}), got {value!r}")
                if isinstance(field_type.value_type, definition.NamespacedType):
                    cls = get_message("/".join(field_type.value_type.namespaced_name()))
                    value = [set_message_fields(cls(), v, where=f"{here}[{i}]") for i, v in enumerate(value)]
                elif isinstance(current, array.array):
                    value = array.array(current.typecode, value)
                elif isinstance(current, np.ndarray):
                    value = np.array(value, dtype=current.dtype)
            elif isinstance(current, bool):
                if not isinstance(value, bool):
                    raise ToolError(f"{here} is a bool (true/false), got {value!r}")
            elif isinstance(current, float):
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ToolError(f"{here} is a number, got {value!r}")
                value = float(value)
            elif isinstance(current, int):
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ToolError(f"{here} is an integer, got {value!r}")
                low, high = _INT_RANGES.get(getattr(field_type, "typename", ""), (-(2**63), 2**64 - 1))
                if not low <= value <= high:
                    raise ToolError(f"{here} is a {field_type.typename}: {value} is outside [{low}, {high}]")
            elif isinstance(current, str) and not isinstance(value, str):
                value = str(value)
            elif isinstance(current, bytes) and isinstance(value, int):
                value = bytes((value,))
            setattr(msg, name, value)
        except ToolError:
            raise
        except (AssertionError, TypeError, ValueError, OverflowError) as exc:
            raise ToolError(f"{here}: {value!r} does not fit ({exc or 'out of range'})") from None
    return msg


def stamp_fields(msg: Any, values: Any) -> list[Any]:
    """The builtin_interfaces/Time objects of ``msg`` that ``values`` set to ``now``/``auto``.

    ``ros2 topic pub`` stamps them again before every message it publishes (rosidl_runtime_py's
    ``set_message_fields(..., expand_header_auto=True, expand_time_now=True)`` returns setters).
    """
    found: list[Any] = []
    if not isinstance(values, dict):
        return found
    for name, value in values.items():
        current = getattr(msg, name, None)
        if current is None or not hasattr(type(current), "SLOT_TYPES"):
            if isinstance(current, list) and isinstance(value, list):
                for item, sub in zip(current, value):
                    if hasattr(type(item), "SLOT_TYPES"):
                        found += stamp_fields(item, sub)
            continue
        kind = type_name(current)
        if kind == "builtin_interfaces/msg/Time" and value == "now":
            found.append(current)
        elif kind == "std_msgs/msg/Header" and value == "auto":
            found.append(current.stamp)
        else:
            found += stamp_fields(current, value)
    return found


def message_from_yaml(identifier: str, text: str | None) -> Any:
    """A message of ``identifier`` filled from YAML text (``ros2 topic pub`` syntax)."""
    cls = get_message(identifier)
    try:
        values = yaml.safe_load(text) if text else None
    except yaml.YAMLError as exc:
        raise ToolError(f"values for {identifier} are not valid YAML: {exc}") from None
    return set_message_fields(cls(check_fields=True), values)
