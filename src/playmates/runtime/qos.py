"""rclpy.qos: QoSProfile, the policy enums and the qos_profile_* presets (rmw's values)."""

from __future__ import annotations

import enum
from typing import Any

from playmates.runtime.duration import Duration
from playmates.runtime.errors import DdsRuntimeError


class HistoryPolicy(enum.IntEnum):
    SYSTEM_DEFAULT = 0
    KEEP_LAST = 1
    KEEP_ALL = 2
    UNKNOWN = 3

    @property
    def short_key(self) -> str:
        return self.name.lower()


class ReliabilityPolicy(enum.IntEnum):
    SYSTEM_DEFAULT = 0
    RELIABLE = 1
    BEST_EFFORT = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4

    @property
    def short_key(self) -> str:
        return self.name.lower()


class DurabilityPolicy(enum.IntEnum):
    SYSTEM_DEFAULT = 0
    TRANSIENT_LOCAL = 1
    VOLATILE = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4

    @property
    def short_key(self) -> str:
        return self.name.lower()


class LivelinessPolicy(enum.IntEnum):
    SYSTEM_DEFAULT = 0
    AUTOMATIC = 1
    MANUAL_BY_TOPIC = 3
    UNKNOWN = 4
    BEST_AVAILABLE = 5

    @property
    def short_key(self) -> str:
        return self.name.lower()


# rclpy's deprecated aliases, still used in older node code.
QoSHistoryPolicy = HistoryPolicy
QoSReliabilityPolicy = ReliabilityPolicy
QoSDurabilityPolicy = DurabilityPolicy
QoSLivelinessPolicy = LivelinessPolicy

_FIELDS = (
    "history",
    "depth",
    "reliability",
    "durability",
    "lifespan",
    "deadline",
    "liveliness",
    "liveliness_lease_duration",
    "avoid_ros_namespace_conventions",
)


class QoSProfile:
    """A ROS QoS profile; unspecified policies come from qos_profile_default, as in rclpy."""

    __slots__ = tuple("_" + f for f in _FIELDS)

    def __init__(self, **kwargs: Any) -> None:
        unknown = set(kwargs) - set(_FIELDS)
        if unknown:
            raise DdsRuntimeError(f"QoSProfile has no setting(s) {sorted(unknown)}; known: {list(_FIELDS)}")
        if "history" not in kwargs:
            if "depth" not in kwargs:
                raise ValueError("History and/or depth settings are required.")
            kwargs["history"] = HistoryPolicy.KEEP_LAST
        base = _DEFAULT_VALUES
        self.history = kwargs.get("history", base["history"])
        self.depth = kwargs.get("depth", base["depth"] if self.history == HistoryPolicy.KEEP_LAST else 0)
        if self.history == HistoryPolicy.KEEP_LAST and self.depth == 0 and "depth" not in kwargs:
            self.depth = base["depth"]
        self.reliability = kwargs.get("reliability", base["reliability"])
        self.durability = kwargs.get("durability", base["durability"])
        self.lifespan = kwargs.get("lifespan", Duration())
        self.deadline = kwargs.get("deadline", Duration())
        self.liveliness = kwargs.get("liveliness", base["liveliness"])
        self.liveliness_lease_duration = kwargs.get("liveliness_lease_duration", Duration())
        self.avoid_ros_namespace_conventions = kwargs.get("avoid_ros_namespace_conventions", False)

    @property
    def history(self) -> HistoryPolicy:
        return self._history

    @history.setter
    def history(self, value: Any) -> None:
        self._history = _enum(HistoryPolicy, value, "history")

    @property
    def reliability(self) -> ReliabilityPolicy:
        return self._reliability

    @reliability.setter
    def reliability(self, value: Any) -> None:
        self._reliability = _enum(ReliabilityPolicy, value, "reliability")

    @property
    def durability(self) -> DurabilityPolicy:
        return self._durability

    @durability.setter
    def durability(self, value: Any) -> None:
        self._durability = _enum(DurabilityPolicy, value, "durability")

    @property
    def liveliness(self) -> LivelinessPolicy:
        return self._liveliness

    @liveliness.setter
    def liveliness(self, value: Any) -> None:
        self._liveliness = _enum(LivelinessPolicy, value, "liveliness")

    @property
    def depth(self) -> int:
        return self._depth

    @depth.setter
    def depth(self, value: int) -> None:
        if not isinstance(value, int) or value < 0:
            raise DdsRuntimeError(f"QoS depth must be an int >= 0, got {value!r}")
        self._depth = value

    @property
    def lifespan(self) -> Duration:
        return self._lifespan

    @lifespan.setter
    def lifespan(self, value: Duration) -> None:
        self._lifespan = _duration(value, "lifespan")

    @property
    def deadline(self) -> Duration:
        return self._deadline

    @deadline.setter
    def deadline(self, value: Duration) -> None:
        self._deadline = _duration(value, "deadline")

    @property
    def liveliness_lease_duration(self) -> Duration:
        return self._liveliness_lease_duration

    @liveliness_lease_duration.setter
    def liveliness_lease_duration(self, value: Duration) -> None:
        self._liveliness_lease_duration = _duration(value, "liveliness_lease_duration")

    @property
    def avoid_ros_namespace_conventions(self) -> bool:
        return self._avoid_ros_namespace_conventions

    @avoid_ros_namespace_conventions.setter
    def avoid_ros_namespace_conventions(self, value: bool) -> None:
        self._avoid_ros_namespace_conventions = bool(value)

    def get_c_qos_profile(self) -> dict[str, Any]:
        """rclpy returns the C struct; here a plain dict of the same fields."""
        return {f: getattr(self, f) for f in _FIELDS}

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, QoSProfile):
            return NotImplemented
        return all(getattr(self, f) == getattr(other, f) for f in _FIELDS)

    def __hash__(self) -> int:
        return hash(tuple(getattr(self, f) for f in _FIELDS))

    def __repr__(self) -> str:
        parts = ", ".join(f"{f}={getattr(self, f)!r}" for f in _FIELDS)
        return f"QoSProfile({parts})"


def _enum(kind: type[enum.IntEnum], value: Any, what: str) -> Any:
    try:
        return kind(value)
    except ValueError:
        raise DdsRuntimeError(f"{value!r} is not a {kind.__name__} (for QoS {what})") from None


def _duration(value: Any, what: str) -> Duration:
    if not isinstance(value, Duration):
        raise DdsRuntimeError(f"QoS {what} must be a Duration, got {value!r}")
    return value


_DEFAULT_VALUES: dict[str, Any] = {
    "history": HistoryPolicy.KEEP_LAST,
    "depth": 10,
    "reliability": ReliabilityPolicy.RELIABLE,
    "durability": DurabilityPolicy.VOLATILE,
    "liveliness": LivelinessPolicy.SYSTEM_DEFAULT,
}


def _preset(history: HistoryPolicy, depth: int, reliability: ReliabilityPolicy, durability: DurabilityPolicy, **extra: Any) -> QoSProfile:
    return QoSProfile(history=history, depth=depth, reliability=reliability, durability=durability, **extra)


KL, RE, BE, VO, TL = (
    HistoryPolicy.KEEP_LAST,
    ReliabilityPolicy.RELIABLE,
    ReliabilityPolicy.BEST_EFFORT,
    DurabilityPolicy.VOLATILE,
    DurabilityPolicy.TRANSIENT_LOCAL,
)
qos_profile_unknown = _preset(HistoryPolicy.UNKNOWN, 0, ReliabilityPolicy.UNKNOWN, DurabilityPolicy.UNKNOWN, liveliness=LivelinessPolicy.UNKNOWN)
qos_profile_default = _preset(KL, 10, RE, VO)
qos_profile_system_default = _preset(
    HistoryPolicy.SYSTEM_DEFAULT, 0, ReliabilityPolicy.SYSTEM_DEFAULT, DurabilityPolicy.SYSTEM_DEFAULT
)
qos_profile_sensor_data = _preset(KL, 5, BE, VO)
qos_profile_services_default = _preset(KL, 10, RE, VO)
qos_profile_parameters = _preset(KL, 1000, RE, VO)
qos_profile_parameter_events = _preset(KL, 1000, RE, VO)
qos_profile_best_available = _preset(KL, 10, ReliabilityPolicy.BEST_AVAILABLE, DurabilityPolicy.BEST_AVAILABLE, liveliness=LivelinessPolicy.BEST_AVAILABLE)
qos_profile_action_status_default = _preset(KL, 1, RE, TL)
#: rcl's rosout profile and rclcpp's ClockQoS (not rclpy module-level names, but useful)
qos_profile_rosout_default = _preset(KL, 1000, RE, TL, lifespan=Duration(seconds=10))
qos_profile_clock = _preset(KL, 1, BE, VO)
del KL, RE, BE, VO, TL


class QoSPresetProfiles(enum.Enum):
    """The presets by short key, as in rclpy (``ros2 topic --qos-profile``)."""

    UNKNOWN = qos_profile_unknown
    DEFAULT = qos_profile_default
    SYSTEM_DEFAULT = qos_profile_system_default
    SENSOR_DATA = qos_profile_sensor_data
    SERVICES_DEFAULT = qos_profile_services_default
    PARAMETERS = qos_profile_parameters
    PARAMETER_EVENTS = qos_profile_parameter_events
    ACTION_STATUS_DEFAULT = qos_profile_action_status_default
    BEST_AVAILABLE = qos_profile_best_available

    @classmethod
    def short_keys(cls) -> list[str]:
        return [m.name.lower() for m in cls]

    @classmethod
    def get_from_short_key(cls, name: str) -> QoSProfile:
        return cls[name.upper()].value
