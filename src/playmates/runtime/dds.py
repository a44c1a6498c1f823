"""The Cyclone DDS layer: ROS 2 QoS mapped like rmw_cyclonedds, raw CDR writers and readers.

cyclonedds' DataWriter.write()/DataReader.take() serialize through the IdlStruct; the runtime
instead calls the binding's own C entry points (``ddspy_write`` / ``ddspy_take``) with bytes
made by rosbags, which is why this module reaches into ``cyclonedds._clayer``. The topic still
carries the IdlStruct (playmates.runtime.idl) so type matching and type discovery work.
"""

from __future__ import annotations

import threading
from typing import Any

from cyclonedds._clayer import ddspy_take, ddspy_write
from cyclonedds.core import DDSException, InstanceState, Policy, Qos, ReadCondition, SampleState, ViewState
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from playmates.runtime import messages
from playmates.runtime.errors import DdsRuntimeError
from playmates.runtime.idl import idl_struct
from playmates.runtime.qos import DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy

ANY_STATE = SampleState.Any | ViewState.Any | InstanceState.Any
_INFINITE = duration(infinite=True)
_UNSPECIFIED_NS = 0
_RMW_INFINITE_NS = 2**63 - 1


def create_participant(domain_id: int) -> DomainParticipant:
    """One participant per context, announcing the ROS enclave like rmw does."""
    qos = Qos(Policy.Userdata(data=b"enclave=/;"))
    try:
        return DomainParticipant(domain_id, qos=qos)
    except DDSException as exc:
        raise DdsRuntimeError(
            f"cannot join DDS domain {domain_id}: {exc}. Too many processes on this host for "
            "Cyclone's participant indices? Raise MaxAutoParticipantIndex in the file CYCLONEDDS_URI "
            "points to (see docs/runtime.md), or check ROS_DOMAIN_ID is 0..232"
        ) from exc


def _ns(value: Any) -> int:
    ns = value.nanoseconds
    return _INFINITE if ns >= _RMW_INFINITE_NS else ns


def dds_qos(profile: QoSProfile, user_data: bytes, *, ignore_local: bool = False) -> Qos:
    """rmw_cyclonedds' ``create_readwrite_qos``: every policy explicit (Python defaults differ)."""
    if profile.history == HistoryPolicy.KEEP_ALL:
        history = Policy.History.KeepAll
    else:
        depth = profile.depth or 1
        if depth > 2**31 - 1:
            raise DdsRuntimeError(f"QoS depth {depth} is too large (max 2**31-1)")
        history = Policy.History.KeepLast(depth)
    if profile.reliability == ReliabilityPolicy.BEST_EFFORT:
        reliability = Policy.Reliability.BestEffort
    else:
        reliability = Policy.Reliability.Reliable(max_blocking_time=_INFINITE)
    policies: list[Any] = [history, reliability, Policy.WriterDataLifecycle(autodispose=False)]
    if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        policies.append(Policy.Durability.TransientLocal)
        policies.append(
            Policy.DurabilityService(
                cleanup_delay=0, history=history, max_samples=-1, max_instances=-1, max_samples_per_instance=-1
            )
        )
    else:
        policies.append(Policy.Durability.Volatile)
    if profile.deadline.nanoseconds != _UNSPECIFIED_NS:
        policies.append(Policy.Deadline(deadline=_ns(profile.deadline)))
    if profile.lifespan.nanoseconds != _UNSPECIFIED_NS:
        policies.append(Policy.Lifespan(lifespan=_ns(profile.lifespan)))
    lease = profile.liveliness_lease_duration
    lease_ns = _INFINITE if lease.nanoseconds == _UNSPECIFIED_NS else _ns(lease)
    if profile.liveliness == LivelinessPolicy.MANUAL_BY_TOPIC:
        policies.append(Policy.Liveliness.ManualByTopic(lease_duration=lease_ns))
    else:
        policies.append(Policy.Liveliness.Automatic(lease_duration=lease_ns))
    policies.append(Policy.Userdata(data=user_data))
    policies.append(Policy.DataRepresentation(use_cdrv0_representation=True))
    if ignore_local:
        policies.append(Policy.IgnoreLocal.Participant)
    return Qos(*policies)


class TopicCache:
    """One DDS Topic per (participant, name); Cyclone rejects a second type for one name."""

    def __init__(self, participant: DomainParticipant) -> None:
        self.participant = participant
        self.topics: dict[str, tuple[Topic, str]] = {}
        self.lock = threading.Lock()

    def get(self, dds_name: str, typename: str) -> Topic:
        with self.lock:
            have = self.topics.get(dds_name)
            if have is not None:
                topic, have_type = have
                if have_type != typename:
                    raise DdsRuntimeError(
                        f"topic '{dds_name}' is already used with type {have_type} in this process; "
                        f"it cannot also carry {typename}"
                    )
                return topic
            topic = Topic(self.participant, dds_name, idl_struct(typename))
            self.topics[dds_name] = (topic, typename)
            return topic


def user_data_for(typename: str) -> bytes:
    return f"typehash={messages.type_hash(typename)};".encode()


class RawWriter:
    """A DataWriter that sends ready-made CDR bytes."""

    def __init__(self, topics: TopicCache, dds_name: str, typename: str, profile: QoSProfile) -> None:
        self.typename = typename
        topic = topics.get(dds_name, typename)
        self.writer = DataWriter(topics.participant, topic, qos=dds_qos(profile, user_data_for(typename)))
        self._ref = self.writer._ref

    def write(self, data: bytes | bytearray | memoryview) -> None:
        if len(data) % 4:
            data = bytes(data) + b"\0" * (4 - len(data) % 4)
        ret = ddspy_write(self._ref, data)
        if ret < 0:
            hint = f" (are these {len(data)} bytes really a serialized {self.typename}?)" if ret == -3 else ""
            raise DdsRuntimeError(f"DDS write failed on {self.writer.topic.name}: {DDSException(ret)}{hint}")

    def matched_count(self) -> int:
        return int(self.writer.get_publication_matched_status().current_count)

    @property
    def gid(self) -> bytes:
        return self.writer.guid.bytes

    def close(self) -> None:
        # Delete now, not when Python collects it: peers see the writer go at once (as with rclpy).
        delete_entity(self.writer)
        self.writer = None  # type: ignore[assignment]


class RawReader:
    """A DataReader that hands back CDR bytes and their SampleInfo."""

    def __init__(
        self, topics: TopicCache, dds_name: str, typename: str, profile: QoSProfile, *, ignore_local: bool = False
    ) -> None:
        self.typename = typename
        topic = topics.get(dds_name, typename)
        qos = dds_qos(profile, user_data_for(typename), ignore_local=ignore_local)
        self.reader = DataReader(topics.participant, topic, qos=qos)
        self._ref = self.reader._ref
        self.condition = ReadCondition(self.reader, ANY_STATE)

    def take(self, n: int = 64) -> list[tuple[bytes, Any]]:
        ret = ddspy_take(self._ref, ANY_STATE, n)
        if isinstance(ret, int):
            raise DdsRuntimeError(f"DDS take failed on {self.reader.topic.name}: {DDSException(ret)}")
        return [(data, info) for data, info in ret if info.valid_data]

    def matched_count(self) -> int:
        return int(self.reader.get_subscription_matched_status().current_count)

    @property
    def gid(self) -> bytes:
        return self.reader.guid.bytes

    def close(self) -> None:
        delete_entity(self.condition)
        delete_entity(self.reader)
        self.condition = None  # type: ignore[assignment]
        self.reader = None  # type: ignore[assignment]


def delete_entity(entity: Any) -> None:
    """dds_delete an entity now; a later collection of the Python object is then a no-op error."""
    if entity is None:
        return
    try:
        entity._delete(entity._ref)
    except Exception:  # noqa: BLE001  (already deleted with its participant)
        pass
