"""Message classes with rclpy's behaviour, and their CDR bytes by rosbags' serializer.

Types come from rosbags' ROS 2 Jazzy type store (std_msgs, sensor_msgs, geometry_msgs, nav_msgs,
diagnostic_msgs, rosgraph_msgs, rcl_interfaces, builtin_interfaces, ...) plus the project's
msg_defs/*.msg (package ``playmates_msgs``). rosbags' own classes are plain dataclasses without
defaults or type checks, so this module generates rclpy-like classes over the same field
definitions and hands them to rosbags' generated (de)serializers, which only read attributes
and call ``cls(*values)``. Why not cyclonedds' serializer: rosbags gives the same XCDR1 bytes and
is ~70x faster for a 640x480 image (see benchmarks/runtime_latency.py).

rclpy conventions kept: keyword construction with a default for every field (nested messages
default-constructed), type-checked attribute assignment (``float`` fields reject ``int``, like
rclpy does, so node code that passes here also passes on the robots), constants as class
attributes, ``get_fields_and_field_types()``. Numeric arrays and sequences are numpy arrays
(rclpy uses numpy for fixed arrays and array.array for sequences; both support ``len``,
indexing, ``bytes()`` and ``numpy.frombuffer``); uint8[] accepts bytes, bytearray, memoryview,
lists and numpy arrays without a per-element loop.
"""

from __future__ import annotations

import math
import os
import re
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore, get_types_from_msg
from rosbags.typesys.base import Nodetype
from rosbags.typesys.store import Typestore

from playmates.runtime.errors import DdsRuntimeError, MessageTypeError

#: Where the project's own .msg files live (override with PLAYMATES_MSG_DEFS).
MSG_DEFS = Path(os.environ.get("PLAYMATES_MSG_DEFS", Path(__file__).resolve().parents[3] / "msg_defs"))
CUSTOM_PACKAGE = "playmates_msgs"

_INT_RANGES = {
    "int8": (-(2**7), 2**7 - 1),
    "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
    "byte": (0, 255),
    "char": (0, 255),
}
_DTYPES = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}
#: rosidl spelling of the primitive types, as rclpy's get_fields_and_field_types() prints them.
_ROSIDL_NAMES = {"float32": "float", "float64": "double", "byte": "octet"}
#: Defaults that common_interfaces' .msg files set but rosbags' field definitions do not keep.
_KNOWN_DEFAULTS = {("geometry_msgs/msg/Quaternion", "w"): 1.0}


class ByteValue(int):
    """A ``byte`` field's value: an int 0..255 that also equals rclpy's ``bytes`` of length 1.

    rclpy represents ``byte`` as ``b'\\x02'``; rosbags packs it as a number. This keeps both
    spellings working (``status.level == DiagnosticStatus.WARN``, ``status.level = b'\\x02'``).
    """

    __slots__ = ()

    def __eq__(self, other: object) -> bool:
        if isinstance(other, (bytes, bytearray)):
            return len(other) == 1 and other[0] == int(self)
        return int.__eq__(self, other)

    def __ne__(self, other: object) -> bool:
        return not self.__eq__(other)

    __hash__ = int.__hash__

    def __bytes__(self) -> bytes:
        return bytes((int(self),))

    def __repr__(self) -> str:
        return repr(bytes((int(self),)))


def _to_byte(value: Any) -> ByteValue:
    if isinstance(value, (bytes, bytearray)) and len(value) == 1:
        return ByteValue(value[0])
    if isinstance(value, int) and 0 <= value <= 255:
        return ByteValue(value)
    if isinstance(value, int) and -128 <= value < 0:
        return ByteValue(value & 0xFF)
    raise ValueError("expects bytes of length 1 or an int 0..255")


class Message:
    """Base of every generated message class (rclpy messages have no common base; this is ours)."""

    __slots__ = ()
    #: "pkg/msg/Name"
    __ros_type__: str = ""
    _fields: tuple[str, ...] = ()
    _field_types: dict[str, str] = {}
    _setters: dict[str, Callable[[Any], Any]] = {}
    _defaults: dict[str, Callable[[], Any]] = {}
    _byte_fields: frozenset[str] = frozenset()

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        cls = type(self)
        if args:
            # Fast path used by rosbags' deserializer: values in field order, already typed.
            for name, value in zip(cls._fields, args, strict=True):
                if name in cls._byte_fields:
                    value = ByteValue(value & 0xFF)
                object.__setattr__(self, name, value)
            return
        unknown = set(kwargs) - set(cls._fields)
        if unknown:
            raise MessageTypeError(
                f"{cls.__ros_type__} has no field(s) {sorted(unknown)}; its fields are {list(cls._fields)}"
            )
        for name in cls._fields:
            if name in kwargs:
                self.__setattr__(name, kwargs[name])
            else:
                object.__setattr__(self, name, cls._defaults[name]())

    def __setattr__(self, name: str, value: Any) -> None:
        cls = type(self)
        setter = cls._setters.get(name)
        if setter is None:
            raise MessageTypeError(
                f"{cls.__ros_type__} has no field '{name}'; its fields are {list(cls._fields)}"
            )
        try:
            value = setter(value)
        except (TypeError, ValueError, OverflowError) as exc:
            raise MessageTypeError(
                f"{cls.__ros_type__}.{name} ({cls._field_types[name]}) cannot take "
                f"{_short(value)} of type {type(value).__name__}: {exc}"
            ) from None
        object.__setattr__(self, name, value)

    @classmethod
    def get_fields_and_field_types(cls) -> dict[str, str]:
        """Field names and rosidl type strings, like rclpy's generated classes."""
        return dict(cls._field_types)

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return False
        for name in self._fields:
            a, b = getattr(self, name), getattr(other, name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if not np.array_equal(np.asarray(a), np.asarray(b)):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]  # mutable, like rclpy messages

    def __repr__(self) -> str:
        pkg, _, name = self.__ros_type__.split("/")
        inner = ", ".join(f"{f}={_short(getattr(self, f), 60)}" for f in self._fields)
        return f"{pkg}.msg.{name}({inner})"

    def __copy__(self) -> Message:
        new = object.__new__(type(self))
        for name in self._fields:
            object.__setattr__(new, name, getattr(self, name))
        return new


def _short(value: Any, limit: int = 40) -> str:
    text = repr(value) if not isinstance(value, np.ndarray) else f"array({value.dtype}, len={value.size})"
    return text if len(text) <= limit else text[: limit - 3] + "..."


# ---------------------------------------------------------------- field setters and defaults


def _scalar_setter(typ: str, bound: int) -> tuple[Callable[[Any], Any], Callable[[], Any]]:
    if typ == "string":

        def set_string(value: Any) -> str:
            if not isinstance(value, str):
                raise TypeError("expects str")
            if bound and len(value) > bound:
                raise ValueError(f"longer than {bound} characters")
            return value

        return set_string, str
    if typ == "bool":

        def set_bool(value: Any) -> bool:
            if not isinstance(value, (bool, np.bool_)):
                raise TypeError("expects bool")
            return bool(value)

        return set_bool, bool
    if typ == "byte":
        return _to_byte, lambda: ByteValue(0)
    if typ in ("float32", "float64"):
        limit = 3.402823466e38 if typ == "float32" else None

        def set_float(value: Any) -> float:
            # rclpy rejects int here too; accepting it would let node code fail only on the robots.
            if not isinstance(value, float):
                raise TypeError("expects float (write 1.0, not 1; use float(x) for numpy scalars)")
            if limit is not None and math.isfinite(value) and abs(value) > limit:
                raise ValueError("out of float32 range")
            return value

        return set_float, float
    low, high = _INT_RANGES[typ]

    def set_int(value: Any) -> int:
        if not isinstance(value, int):
            raise TypeError("expects int (use int(x) for numpy scalars)")
        if not low <= value <= high:
            raise ValueError(f"out of range [{low}, {high}]")
        return int(value)

    return set_int, int


def _numeric_array_setter(typ: str, length: int, fixed: bool) -> tuple[Callable[[Any], Any], Callable[[], Any]]:
    dtype = np.dtype(_DTYPES[typ])
    integral = dtype.kind in "iub"

    def set_array(value: Any) -> np.ndarray:
        if isinstance(value, str):
            raise TypeError("expects a sequence of numbers, not str")
        if isinstance(value, (bytes, bytearray, memoryview)):
            if dtype.itemsize != 1:
                raise TypeError("bytes only fit a uint8/int8/byte array")
            arr = np.frombuffer(value, dtype=dtype)
        elif isinstance(value, np.ndarray):
            if integral and value.dtype.kind == "f":
                raise TypeError("expects integers, got a float array")
            arr = value.reshape(-1) if value.dtype == dtype else value.reshape(-1).astype(dtype)
            if value.dtype != dtype and integral and value.size:
                if not np.array_equal(arr, value.reshape(-1)):
                    raise ValueError(f"values out of {typ} range")
        else:
            seq = list(value)
            if integral and any(isinstance(v, float) for v in seq):
                raise TypeError("expects integers, got floats")
            arr = np.array(seq, dtype=dtype) if seq else np.zeros(0, dtype=dtype)
        if fixed and arr.size != length:
            raise ValueError(f"needs exactly {length} elements, got {arr.size}")
        if not fixed and length and arr.size > length:
            raise ValueError(f"takes at most {length} elements, got {arr.size}")
        return arr

    def default() -> np.ndarray:
        return np.zeros(length if fixed else 0, dtype=dtype)

    return set_array, default


def _list_setter(
    check: Callable[[Any], Any], length: int, fixed: bool, make: Callable[[], Any]
) -> tuple[Callable[[Any], Any], Callable[[], Any]]:
    def set_list(value: Any) -> list[Any]:
        if isinstance(value, (str, bytes)):
            raise TypeError("expects a list")
        items = [check(v) for v in value]
        if fixed and len(items) != length:
            raise ValueError(f"needs exactly {length} elements, got {len(items)}")
        if not fixed and length and len(items) > length:
            raise ValueError(f"takes at most {length} elements, got {len(items)}")
        return items

    def default() -> list[Any]:
        return [make() for _ in range(length)] if fixed else []

    return set_list, default


def _instance_check(cls: type[Message]) -> Callable[[Any], Any]:
    def check(value: Any) -> Message:
        if type(value) is not cls:
            raise TypeError(f"expects {cls.__ros_type__}")
        return value

    return check


# ---------------------------------------------------------------- the registry


class _Registry:
    """Lazily generated classes over one rosbags type store (Jazzy + msg_defs)."""

    def __init__(self) -> None:
        self.lock = threading.RLock()
        self.jazzy = get_typestore(Stores.ROS2_JAZZY)
        # A store of our own for (de)serialization, with ``byte`` spelled ``uint8``: the same
        # wire byte, but rosbags then packs 0..255 instead of signed values (its quirk).
        self.store = Typestore()
        self.fielddefs: dict[str, Any] = dict(self.jazzy.fielddefs)
        self.defaults: dict[tuple[str, str], Any] = dict(_KNOWN_DEFAULTS)
        self.classes: dict[str, type[Message]] = {}
        self.custom_loaded = False

    def load_custom(self) -> None:
        if self.custom_loaded:
            return
        self.custom_loaded = True
        if not MSG_DEFS.is_dir():
            return
        for path in sorted(MSG_DEFS.glob("*.msg")):
            name = f"{CUSTOM_PACKAGE}/msg/{path.stem}"
            try:
                text = path.read_text()
                defs = get_types_from_msg(text, name)
            except Exception as exc:  # rosbags raises its own parse errors
                raise DdsRuntimeError(f"cannot parse message definition {path}: {exc}; fix the .msg syntax") from exc
            self.fielddefs.update(defs)
            self.jazzy.register(defs)
            self.defaults.update(_parse_defaults(text, name))

    def known(self) -> list[str]:
        with self.lock:
            self.load_custom()
            return sorted(self.fielddefs)

    def get(self, typename: str) -> type[Message]:
        with self.lock:
            cls = self.classes.get(typename)
            if cls is not None:
                return cls
            if typename.startswith(CUSTOM_PACKAGE + "/"):
                self.load_custom()
            if typename not in self.fielddefs:
                self.load_custom()
            if typename not in self.fielddefs:
                pkg = typename.split("/")[0]
                near = [t for t in self.fielddefs if t.startswith(pkg + "/")][:8]
                raise DdsRuntimeError(
                    f"unknown message type '{typename}'"
                    + (f"; {pkg} has e.g. {near}" if near else "")
                    + f" (custom types come from {MSG_DEFS}/*.msg as {CUSTOM_PACKAGE}/msg/<Name>)"
                )
            return self._build(typename)

    def _build(self, typename: str) -> type[Message]:
        consts, fields = self.fielddefs[typename]
        pkg, _, short = typename.split("/")
        # Register the class first so recursive lookups of nested types find it.
        namespace: dict[str, Any] = {"__slots__": tuple(f for f, _ in fields), "__module__": f"{pkg}.msg"}
        cls = type(short, (Message,), namespace)
        cls.__qualname__ = short
        self.classes[typename] = cls
        setters: dict[str, Callable[[Any], Any]] = {}
        defaults: dict[str, Callable[[], Any]] = {}
        ftypes: dict[str, str] = {}
        byte_fields = set()
        store_fields = []
        for fname, desc in fields:
            setter, default, spelled, store_desc = self._field(desc)
            if desc[0] == Nodetype.BASE and desc[1][0] == "byte":
                byte_fields.add(fname)
            if (typename, fname) in self.defaults:
                value = setter(self.defaults[(typename, fname)])
                default = (lambda v=value: v) if not isinstance(value, (list, np.ndarray)) else (
                    lambda v=value: v.copy()
                )
            setters[fname], defaults[fname], ftypes[fname] = setter, default, spelled
            store_fields.append((fname, store_desc))
        cls._fields = tuple(setters)
        cls._setters = setters
        cls._defaults = defaults
        cls._field_types = ftypes
        cls._byte_fields = frozenset(byte_fields)
        cls.__ros_type__ = typename
        for cname, ctype, cvalue in consts:
            setattr(cls, cname, ByteValue(cvalue & 0xFF) if ctype == "byte" else cvalue)
        self.store.fielddefs[typename] = ([], store_fields)
        self.store.types[typename] = cls
        return cls

    def _field(self, desc: Any) -> tuple[Callable[[Any], Any], Callable[[], Any], str, Any]:
        kind = desc[0]
        if kind == Nodetype.BASE:
            typ, bound = desc[1]
            setter, default = _scalar_setter(typ, bound)
            spelled = f"string<={bound}" if typ == "string" and bound else _ROSIDL_NAMES.get(typ, typ)
            store_desc = (kind, ("uint8", 0)) if typ in ("byte", "char") else desc
            return setter, default, spelled, store_desc
        if kind == Nodetype.NAME:
            sub = self.get(desc[1])
            spelled = desc[1].replace("/msg/", "/")
            return _instance_check(sub), sub, spelled, desc
        fixed = kind == Nodetype.ARRAY
        subdesc, length = desc[1]
        if subdesc[0] == Nodetype.NAME:
            sub = self.get(subdesc[1])
            setter, default = _list_setter(_instance_check(sub), length, fixed, sub)
            inner = subdesc[1].replace("/msg/", "/")
        else:
            typ, bound = subdesc[1]
            inner = f"string<={bound}" if typ == "string" and bound else _ROSIDL_NAMES.get(typ, typ)
            if typ == "string":
                check, _ = _scalar_setter(typ, bound)
                setter, default = _list_setter(check, length, fixed, str)
            else:
                setter, default = _numeric_array_setter(typ, length, fixed)
                if typ in ("byte", "char"):
                    subdesc = (subdesc[0], ("uint8", 0))
        if fixed:
            spelled = f"{inner}[{length}]"
        else:
            spelled = f"sequence<{inner}, {length}>" if length else f"sequence<{inner}>"
        return setter, default, spelled, (kind, (subdesc, length))


_DEFAULT_RE = re.compile(r"^\s*([A-Za-z0-9_/]+(?:\[[^\]]*\])?)\s+([a-z][a-z0-9_]*)\s+([^=#\s][^#]*?)\s*(?:#.*)?$")


def _parse_defaults(text: str, typename: str) -> dict[tuple[str, str], Any]:
    """Field defaults (``float32 gain 1.0``) of a .msg, which rosbags' parser drops."""
    import yaml

    out: dict[tuple[str, str], Any] = {}
    for line in text.splitlines():
        m = _DEFAULT_RE.match(line)
        if not m or "=" in line.split("#")[0]:
            continue
        typ, name, raw = m.groups()
        value = yaml.safe_load(raw)
        if typ.startswith("float") and isinstance(value, int):
            value = float(value)
        out[(typename, name)] = value
    return out


_REGISTRY = _Registry()


def normalize_type_name(identifier: str) -> str:
    """'std_msgs/String' or 'std_msgs/msg/String' -> 'std_msgs/msg/String'."""
    parts = identifier.strip().split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or parts[1] != "msg" or not all(parts):
        raise DdsRuntimeError(
            f"'{identifier}' is not a message type name; write it as 'pkg/msg/Name', e.g. 'std_msgs/msg/String'"
        )
    return "/".join(parts)


def get_message(identifier: str) -> type[Message]:
    """The message class for 'pkg/msg/Name' (rosidl_runtime_py.utilities.get_message's contract)."""
    return _REGISTRY.get(normalize_type_name(identifier))


def message_types() -> list[str]:
    """Every type name this runtime can build."""
    return _REGISTRY.known()


def type_name_of(msg_type: type) -> str:
    """'pkg/msg/Name' of a message class, with a clear error for anything else."""
    name = getattr(msg_type, "__ros_type__", "")
    if not name or not isinstance(msg_type, type):
        raise DdsRuntimeError(
            f"{msg_type!r} is not a message class of this runtime; get one with get_message('pkg/msg/Name')"
        )
    return name


def dds_type_name(typename: str) -> str:
    """'std_msgs/msg/String' -> 'std_msgs::msg::dds_::String_' (ROS 2's DDS type name)."""
    pkg, sub, name = typename.split("/")
    return f"{pkg}::{sub}::dds_::{name}_"


def type_hash(typename: str) -> str:
    """RIHS01 hash of the type, as rosidl computes it (for USER_DATA ``typehash=``)."""
    with _REGISTRY.lock:
        _REGISTRY.get(typename)
        return _REGISTRY.jazzy.hash_rihs01(typename)


def serialize(msg: Message) -> bytearray:
    """XCDR1 little-endian bytes of ``msg`` (header ``00 01 00 00``), zero-padded to 4 like rmw."""
    store = _REGISTRY.store
    msgdef = store.get_msgdef(type(msg).__ros_type__)
    size = 4 + msgdef.getsize_cdr(0, msg, store)
    buf = bytearray((size + 3) & ~3)
    buf[1] = 1
    msgdef.serialize_cdr_le(memoryview(buf)[4:], 0, msg, store)
    return buf


def deserialize(data: bytes | bytearray | memoryview, typename: str) -> Message:
    """A message from CDR bytes; raises DdsRuntimeError naming the type when they do not fit."""
    if not isinstance(data, memoryview) or data.readonly:
        # A private writable copy: numeric arrays are views into it, and rclpy's arrays are
        # mutable too (cv2 drawing into np.frombuffer(msg.data) must work here as on the robots).
        data = memoryview(bytearray(data))
    try:
        return _REGISTRY.store.deserialize_cdr(data, typename)  # type: ignore[return-value]
    except Exception as exc:  # rosbags raises SerdeError, struct.error, IndexError, ...
        raise DdsRuntimeError(f"cannot deserialize {len(data)} bytes as {typename}: {exc}") from exc


def fielddefs(typename: str) -> Any:
    """rosbags field definitions of a (loaded) type."""
    _REGISTRY.get(typename)
    return _REGISTRY.fielddefs[typename]


def message_definition(typename: str) -> str:
    """The concatenated .msg text rosbag2 stores for a type (for the bag engineer)."""
    with _REGISTRY.lock:
        _REGISTRY.get(typename)
        return _REGISTRY.jazzy.generate_msgdef(typename, ros_version=2)[0]
