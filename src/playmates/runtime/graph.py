"""The ROS graph over DDS discovery: ``ros_discovery_info`` out, node/topic lists in.

What we publish is what rmw_dds_common publishes (ParticipantEntitiesInfo with the participant
GID and each node's reader/writer GIDs, re-sent on every change), so ``ros2 node list`` on a real
ROS 2 machine lists our nodes. Topic lists come from DDS's own discovery (DCPSPublication and
DCPSSubscription), demangled like rmw does (``rt/`` prefix, ``pkg::msg::dds_::Name_``).
"""

from __future__ import annotations

import threading
from typing import Any

from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsParticipant,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import InstanceState, Policy, Qos, ReadCondition, SampleState, ViewState
from cyclonedds.domain import DomainParticipant

from playmates.runtime import messages
from playmates.runtime.dds import RawReader, RawWriter, TopicCache
from playmates.runtime.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

DISCOVERY_TOPIC = "ros_discovery_info"
DISCOVERY_TYPE = "rmw_dds_common/msg/ParticipantEntitiesInfo"
_ALIVE = SampleState.Any | ViewState.Any | InstanceState.Alive


def demangle_topic(dds_name: str) -> str | None:
    """'rt/jimmy/blobs' -> '/jimmy/blobs'; None for non-ROS topics."""
    return "/" + dds_name[3:] if dds_name.startswith("rt/") else None


def demangle_type(dds_type: str) -> str:
    """'std_msgs::msg::dds_::String_' -> 'std_msgs/msg/String'."""
    parts = dds_type.split("::")
    if len(parts) == 4 and parts[2] == "dds_" and parts[3].endswith("_"):
        return f"{parts[0]}/{parts[1]}/{parts[3][:-1]}"
    return dds_type


class TopicEndpointInfo:
    """rclpy.topic_endpoint_info.TopicEndpointInfo: one reader or writer of a topic."""

    def __init__(self, node_name: str, node_namespace: str, topic_type: str, endpoint_type: str, endpoint_gid: bytes, qos_profile: Any, topic_type_hash: str = "") -> None:
        self.node_name = node_name
        self.node_namespace = node_namespace
        self.topic_type = topic_type
        self.topic_type_hash = topic_type_hash
        self.endpoint_type = endpoint_type
        self.endpoint_gid = list(endpoint_gid)
        self.qos_profile = qos_profile

    def __str__(self) -> str:
        q = self.qos_profile
        gid = ".".join(f"{b:02x}" for b in self.endpoint_gid)
        lines = [
            f"Node name: {self.node_name}",
            f"Node namespace: {self.node_namespace}",
            f"Topic type: {self.topic_type}",
            f"Topic type hash: {self.topic_type_hash or 'INVALID'}",
            f"Endpoint type: {self.endpoint_type}",
            f"GID: {gid}",
            "QoS profile:",
            f"  Reliability: {q.reliability.name}",
            f"  History (Depth): {q.history.name} ({q.depth})",
            f"  Durability: {q.durability.name}",
            f"  Lifespan: {_duration_text(q.lifespan)}",
            f"  Deadline: {_duration_text(q.deadline)}",
            f"  Liveliness: {q.liveliness.name}",
            f"  Liveliness lease duration: {_duration_text(q.liveliness_lease_duration)}",
        ]
        return "\n".join(lines)


def _duration_text(d: Any) -> str:
    return "Infinite" if d.nanoseconds in (0, 2**63 - 1) or d.nanoseconds >= 2**62 else f"{d.nanoseconds} nanoseconds"


def profile_from_dds(qos: Any) -> Any:
    """A QoSProfile read back from a discovered endpoint's DDS QoS."""
    from cyclonedds.core import Policy

    from playmates.runtime.duration import Duration
    from playmates.runtime.qos import LivelinessPolicy

    profile = QoSProfile(depth=1)
    for p in list(qos or []):
        name = type(p).__name__
        if isinstance(p, Policy.History.KeepLast):
            profile.history, profile.depth = HistoryPolicy.KEEP_LAST, p.depth
        elif name.endswith("KeepAll"):
            profile.history, profile.depth = HistoryPolicy.KEEP_ALL, 0
        elif isinstance(p, Policy.Reliability.Reliable):
            profile.reliability = ReliabilityPolicy.RELIABLE
        elif name.endswith("BestEffort"):
            profile.reliability = ReliabilityPolicy.BEST_EFFORT
        elif name.endswith("TransientLocal"):
            profile.durability = DurabilityPolicy.TRANSIENT_LOCAL
        elif name.endswith("Volatile"):
            profile.durability = DurabilityPolicy.VOLATILE
        elif isinstance(p, Policy.Lifespan):
            profile.lifespan = Duration(nanoseconds=min(p.lifespan, 2**63 - 1))
        elif isinstance(p, Policy.Deadline):
            profile.deadline = Duration(nanoseconds=min(p.deadline, 2**63 - 1))
        elif isinstance(p, Policy.Liveliness.Automatic):
            profile.liveliness = LivelinessPolicy.AUTOMATIC
            profile.liveliness_lease_duration = Duration(nanoseconds=min(p.lease_duration, 2**63 - 1))
        elif isinstance(p, Policy.Liveliness.ManualByTopic):
            profile.liveliness = LivelinessPolicy.MANUAL_BY_TOPIC
            profile.liveliness_lease_duration = Duration(nanoseconds=min(p.lease_duration, 2**63 - 1))
    return profile


class Graph:
    """Local node bookkeeping, its announcement, and queries of the remote graph."""

    def __init__(self, participant: DomainParticipant, topics: TopicCache) -> None:
        self.participant = participant
        self.gid = participant.guid.bytes
        self.lock = threading.RLock()
        self.local: dict[tuple[str, str], dict[str, list[bytes]]] = {}
        self.remote: dict[bytes, list[tuple[str, str]]] = {}
        self.remote_gids: dict[tuple[str, str], dict[str, set[bytes]]] = {}
        profile = QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=1,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL,
        )
        self.writer = RawWriter(topics, DISCOVERY_TOPIC, DISCOVERY_TYPE, profile)
        self._topics = topics
        self._reader: RawReader | None = None
        self._builtin: dict[str, BuiltinDataReader] = {}
        self._conditions: dict[str, ReadCondition] = {}
        self.PEI = messages.get_message(DISCOVERY_TYPE)
        self.NEI = messages.get_message("rmw_dds_common/msg/NodeEntitiesInfo")
        self.Gid = messages.get_message("rmw_dds_common/msg/Gid")

    # ------------------------------------------------------------------ local changes
    def add_node(self, namespace: str, name: str) -> None:
        with self.lock:
            self.local[(namespace, name)] = {"readers": [], "writers": []}
            self.publish()

    def remove_node(self, namespace: str, name: str) -> None:
        with self.lock:
            self.local.pop((namespace, name), None)
            self.publish()

    def add_endpoint(self, namespace: str, name: str, kind: str, gid: bytes) -> None:
        with self.lock:
            entry = self.local.get((namespace, name))
            if entry is not None:
                entry[kind].append(gid)
                self.publish()

    def remove_endpoint(self, namespace: str, name: str, kind: str, gid: bytes) -> None:
        with self.lock:
            entry = self.local.get((namespace, name))
            if entry is not None and gid in entry[kind]:
                entry[kind].remove(gid)
                self.publish()

    def publish(self) -> None:
        def gid(raw: bytes) -> Any:
            return self.Gid(data=raw)

        infos = [
            self.NEI(
                node_namespace=ns,
                node_name=name,
                reader_gid_seq=[gid(g) for g in entry["readers"]],
                writer_gid_seq=[gid(g) for g in entry["writers"]],
            )
            for (ns, name), entry in self.local.items()
        ]
        msg = self.PEI(gid=gid(self.gid), node_entities_info_seq=infos)
        self.writer.write(messages.serialize(msg))

    def close(self) -> None:
        with self.lock:
            self.local.clear()
            self._builtin.clear()
            self._conditions.clear()

    # ------------------------------------------------------------------ queries
    def _read_builtin(self, which: str) -> list[Any]:
        topic = {
            "participant": BuiltinTopicDcpsParticipant,
            "publication": BuiltinTopicDcpsPublication,
            "subscription": BuiltinTopicDcpsSubscription,
        }[which]
        with self.lock:
            reader = self._builtin.get(which)
            if reader is None:
                reader = BuiltinDataReader(self.participant, topic, qos=Qos(Policy.History.KeepLast(1)))
                self._builtin[which] = reader
                self._conditions[which] = ReadCondition(reader, _ALIVE)
            return list(reader.read(N=100000, condition=self._conditions[which]))

    @property
    def reader(self) -> RawReader:
        """The ros_discovery_info reader, made on the first node query (most nodes never ask).

        rmw reads KEEP_ALL from a listener thread; we read only when asked, so the queue is
        bounded instead (each peer's writer keeps its latest sample for late joiners anyway).
        """
        if self._reader is None:
            profile = QoSProfile(
                history=HistoryPolicy.KEEP_LAST,
                depth=1000,
                reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL,
            )
            self._reader = RawReader(self._topics, DISCOVERY_TOPIC, DISCOVERY_TYPE, profile, ignore_local=True)
        return self._reader

    def _update_remote(self) -> None:
        for data, _info in self.reader.take(1000):
            try:
                msg = messages.deserialize(data, DISCOVERY_TYPE)
            except Exception:  # noqa: BLE001  (a foreign peer's bad sample must not break queries)
                continue
            key = bytes(msg.gid.data)
            self.remote[key] = [(n.node_namespace, n.node_name) for n in msg.node_entities_info_seq]
            for n in msg.node_entities_info_seq:
                self.remote_gids[(n.node_namespace, n.node_name)] = {
                    "publication": {bytes(g.data) for g in n.writer_gid_seq},
                    "subscription": {bytes(g.data) for g in n.reader_gid_seq},
                }
        alive = {p.key.bytes for p in self._read_builtin("participant")}
        for key in list(self.remote):
            if key not in alive:
                del self.remote[key]

    def node_names_and_namespaces(self) -> list[tuple[str, str]]:
        with self.lock:
            self._update_remote()
            out = [(name, ns) for ns, name in self.local]
            for nodes in self.remote.values():
                out.extend((name, ns) for ns, name in nodes)
            return out

    def endpoints(self, kind: str) -> list[Any]:
        """DCPSPublication ('publication') or DCPSSubscription ('subscription') samples alive now."""
        return self._read_builtin(kind)

    def topic_names_and_types(self, no_demangle: bool = False) -> list[tuple[str, list[str]]]:
        found: dict[str, set[str]] = {}
        for kind in ("publication", "subscription"):
            for ep in self.endpoints(kind):
                name = ep.topic_name if no_demangle else demangle_topic(ep.topic_name)
                if name is None:
                    continue
                found.setdefault(name, set()).add(ep.type_name if no_demangle else demangle_type(ep.type_name))
        return sorted((name, sorted(types)) for name, types in found.items())

    def names_and_types_by_node(self, node_name: str, node_namespace: str, kind: str) -> list[tuple[str, list[str]]]:
        with self.lock:
            self._update_remote()
            gids = self.remote_gids.get((node_namespace, node_name), {}).get(kind, set())
        found: dict[str, set[str]] = {}
        for ep in self.endpoints(kind):
            name = demangle_topic(ep.topic_name)
            if name and ep.key.bytes in gids:
                found.setdefault(name, set()).add(demangle_type(ep.type_name))
        return sorted((k, sorted(v)) for k, v in found.items())

    def owner_of(self, gid: bytes) -> tuple[str, str]:
        """(namespace, name) of the node owning an endpoint, or rmw's unknown markers."""
        for (ns, name), entry in self.local.items():
            if gid in entry["readers"] or gid in entry["writers"]:
                return ns, name
        for (ns, name), kinds in self.remote_gids.items():
            if any(gid in gids for gids in kinds.values()):
                return ns, name
        return "_NODE_NAMESPACE_UNKNOWN_", "_NODE_NAME_UNKNOWN_"

    def endpoint_infos(self, kind: str, dds_name: str) -> list[TopicEndpointInfo]:
        with self.lock:
            self._update_remote()
        out = []
        for ep in self.endpoints(kind):
            if ep.topic_name != dds_name:
                continue
            ns, name = self.owner_of(ep.key.bytes)
            type_hash = ""
            try:
                from cyclonedds.core import Policy

                text = ep.qos[Policy.Userdata].data.decode()
                if text.startswith("typehash="):
                    type_hash = text[len("typehash="):].rstrip(";\x00")
            except Exception:  # noqa: BLE001  (no or foreign USER_DATA: hash unknown, as in rmw)
                pass
            out.append(
                TopicEndpointInfo(
                    name, ns, demangle_type(ep.type_name),
                    "PUBLISHER" if kind == "publication" else "SUBSCRIPTION",
                    ep.key.bytes, profile_from_dds(ep.qos), type_hash,
                )
            )
        return out

    def count(self, kind: str, dds_name: str) -> int:
        return sum(1 for ep in self.endpoints(kind) if ep.topic_name == dds_name)
