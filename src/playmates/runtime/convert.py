"""Messages <-> plain data/YAML, like rosidl_runtime_py.convert / set_message (used by the tools).

``set_message_fields`` casts like ``ros2 topic pub`` does (``{data: 1}`` fills a float field),
understands ``now`` for a builtin_interfaces/Time and ``auto`` for a std_msgs/Header, and names
the field on error. ``message_to_yaml`` prints what ``ros2 topic echo`` prints, including the
truncation of long arrays and strings.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from typing import Any

import numpy as np
import yaml

from playmates.runtime.errors import DdsRuntimeError
from playmates.runtime.messages import ByteValue, Message, get_message


def message_to_ordereddict(msg: Any, *, truncate_length: int | None = None, no_arr: bool = False, no_str: bool = False) -> OrderedDict[str, Any]:
    out: OrderedDict[str, Any] = OrderedDict()
    types = msg.get_fields_and_field_types()
    for name in msg._fields:
        out[name] = _convert(getattr(msg, name), types[name], truncate_length, no_arr, no_str)
    return out


def _convert(value: Any, typ: str, truncate: int | None, no_arr: bool, no_str: bool) -> Any:
    if isinstance(value, Message):
        return message_to_ordereddict(value, truncate_length=truncate, no_arr=no_arr, no_str=no_str)
    if isinstance(value, (np.ndarray, list)):
        if no_arr or (truncate is not None and len(value) > truncate):
            inner = typ.split("<", 1)[1].rstrip(">").split(",")[0] if "<" in typ else typ.split("[")[0]
            kind = "sequence" if typ.startswith("sequence") else "array"
            return f"<{kind} type: {inner}, length: {len(value)}>"
        return [_convert(v, typ, truncate, no_arr, no_str) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]
    if isinstance(value, ByteValue):
        return bytes(value)
    if isinstance(value, str):
        if no_str:
            return "<string length: <{}>>".format(len(value))
        if truncate is not None and len(value) > truncate:
            return value[:truncate] + "..."
    if isinstance(value, np.generic):
        return value.item()
    return value


class _Dumper(yaml.SafeDumper):
    pass


def _ordered(dumper: yaml.SafeDumper, data: OrderedDict[str, Any]) -> Any:
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items())


_Dumper.add_representer(OrderedDict, _ordered)


def message_to_yaml(msg: Any, *, truncate_length: int | None = None, no_arr: bool = False, no_str: bool = False, flow_style: bool = False) -> str:
    data = message_to_ordereddict(msg, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str)
    return yaml.dump(data, Dumper=_Dumper, allow_unicode=True, width=2**31 - 1, default_flow_style=flow_style, sort_keys=False)


def message_to_csv(msg: Any, *, truncate_length: int | None = None, no_arr: bool = False, no_str: bool = False) -> str:
    flat: list[str] = []

    def walk(v: Any) -> None:
        if isinstance(v, OrderedDict):
            for x in v.values():
                walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)
        else:
            flat.append(str(v))

    walk(message_to_ordereddict(msg, truncate_length=truncate_length, no_arr=no_arr, no_str=no_str))
    return ",".join(flat)


def _cast(current: Any, value: Any, where: str) -> Any:
    if isinstance(current, bool):
        if not isinstance(value, bool):
            raise DdsRuntimeError(f"{where} is bool; got {value!r}")
        return value
    if isinstance(current, ByteValue):
        return value
    if isinstance(current, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise DdsRuntimeError(f"{where} is a number; got {value!r}")
        return float(value)
    if isinstance(current, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise DdsRuntimeError(f"{where} is an integer; got {value!r}")
        return value
    if isinstance(current, str):
        return value if isinstance(value, str) else str(value)
    return value


def set_message_fields(msg: Any, values: Any, *, where: str | None = None) -> Any:
    """Fill ``msg`` from a mapping (e.g. parsed YAML); returns ``msg``."""
    where = where or msg.__ros_type__
    if values is None:
        return msg
    if not isinstance(values, dict):
        raise DdsRuntimeError(f"{where} needs a mapping of field names to values, got {values!r}")
    types = msg.get_fields_and_field_types()
    for name, value in values.items():
        if name not in types:
            raise DdsRuntimeError(f"{where} has no field '{name}'; its fields are {list(types)}")
        here = f"{where}.{name}"
        current = getattr(msg, name)
        typ = types[name]
        try:
            if isinstance(current, Message):
                if typ == "builtin_interfaces/Time" and value == "now":
                    ns = time.time_ns()
                    value = {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}
                elif typ == "std_msgs/Header" and value == "auto":
                    ns = time.time_ns()
                    value = {"stamp": {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}}
                set_message_fields(current, value, where=here)
                continue
            if isinstance(current, list) and (typ.startswith("sequence<") or "[" in typ):
                inner = typ[len("sequence<"):].split(",")[0].rstrip(">") if typ.startswith("sequence<") else typ.split("[")[0]
                if "/" in inner:
                    cls = get_message(inner)
                    items = [set_message_fields(cls(), v, where=f"{here}[{i}]") for i, v in enumerate(value or [])]
                    setattr(msg, name, items)
                    continue
            if isinstance(current, np.ndarray) and current.dtype.kind == "f" and isinstance(value, list):
                value = [float(v) for v in value]
            if not isinstance(current, (list, np.ndarray)):
                value = _cast(current, value, here)
            setattr(msg, name, value)
        except DdsRuntimeError:
            raise
        except (TypeError, ValueError) as exc:
            raise DdsRuntimeError(f"{here}: {exc}") from None
    return msg


def message_from_yaml(typename: str, text: str | None) -> Any:
    """A message of ``typename`` filled from YAML text (``ros2 topic pub`` syntax)."""
    cls = get_message(typename)
    try:
        values = yaml.safe_load(text) if text else None
    except yaml.YAMLError as exc:
        raise DdsRuntimeError(f"values for {typename} are not valid YAML: {exc}") from None
    return set_message_fields(cls(), values)
