"""The wire convention, checked with plain cyclonedds (its own IDL types, no runtime code).

A ROS 2 Jazzy machine using rmw_cyclonedds_cpp reads what these readers read: DDS topic
``rt/<name>``, type ``<pkg>::msg::dds_::<Name>_`` with the .msg layout, XCDR1 payload,
USER_DATA ``typehash=RIHS01_...;`` on endpoints and ``enclave=/;`` on the participant, and
``ros_discovery_info`` naming the node.
"""


# No "from __future__ import annotations": cyclonedds resolves IdlStruct annotations at runtime.
import os
from dataclasses import dataclass

from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsParticipant, BuiltinTopicDcpsPublication
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from support.processes import start_demo, wait_until


@dataclass
class Time_(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: t.int32
    nanosec: t.uint32


@dataclass
class Header_(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time_
    frame_id: str


@dataclass
class Blob_(IdlStruct, typename="playmates_msgs::msg::dds_::Blob_"):
    colour: str
    size_class: str
    centroid_x: t.float32
    centroid_y: t.float32
    area: t.uint32
    bbox_x: t.int32
    bbox_y: t.int32
    bbox_width: t.int32
    bbox_height: t.int32
    bearing: t.float32
    distance: t.float32


@dataclass
class BlobArray_(IdlStruct, typename="playmates_msgs::msg::dds_::BlobArray_"):
    header: Header_
    neck_angle: t.float32
    blobs: t.sequence[Blob_]


@dataclass
class Gid_(IdlStruct, typename="rmw_dds_common::msg::dds_::Gid_"):
    data: t.array[t.uint8, 16]


@dataclass
class NodeEntitiesInfo_(IdlStruct, typename="rmw_dds_common::msg::dds_::NodeEntitiesInfo_"):
    node_namespace: t.bounded_str[256]
    node_name: t.bounded_str[256]
    reader_gid_seq: t.sequence[Gid_]
    writer_gid_seq: t.sequence[Gid_]


@dataclass
class ParticipantEntitiesInfo_(IdlStruct, typename="rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"):
    gid: Gid_
    node_entities_info_seq: t.sequence[NodeEntitiesInfo_]


VALUES = (
    "{header: {frame_id: camera, stamp: {sec: 12, nanosec: 34}}, neck_angle: 0.25, blobs: ["
    "{colour: green, size_class: small, centroid_x: 10.5, centroid_y: 20.0, area: 300, bbox_x: 1, bbox_y: 2,"
    " bbox_width: 30, bbox_height: 10, bearing: -0.125, distance: 0.5}]}"
)


def test_plain_cyclonedds_reader_receives_a_node_message_and_its_graph_info():
    dp = DomainParticipant(int(os.environ["ROS_DOMAIN_ID"]))
    blobs = DataReader(dp, Topic(dp, "rt/jimmy/blobs", BlobArray_),
                       qos=Qos(Policy.Reliability.Reliable(0), Policy.History.KeepLast(10)))
    discovery = DataReader(
        dp, Topic(dp, "ros_discovery_info", ParticipantEntitiesInfo_),
        qos=Qos(Policy.Reliability.Reliable(0), Policy.Durability.TransientLocal, Policy.History.KeepLast(10)),
    )
    with start_demo("talker", "-r", "__ns:=/jimmy", "-r", "__node:=blob_detector", "-p", "topic:=blobs",
                    "-p", "type:=playmates_msgs/msg/BlobArray", "-p", f"values:='{VALUES}'", "-p", "rate:=20.0"):
        got = wait_until(lambda: blobs.take(), 30, what="a BlobArray on rt/jimmy/blobs")
        infos = []

        def announced():
            # The info is re-sent on every change; the newest one lists the publisher too.
            infos.extend(discovery.take(10))
            nodes = [n for n in (infos[-1].node_entities_info_seq if infos else []) if n.node_name == "blob_detector"]
            return nodes and nodes[0].writer_gid_seq

        wait_until(announced, 20, what="ros_discovery_info naming blob_detector and its publisher")
        pubs = [p for p in BuiltinDataReader(dp, BuiltinTopicDcpsPublication).take(N=200)
                if p.topic_name == "rt/jimmy/blobs"]
        parts = BuiltinDataReader(dp, BuiltinTopicDcpsParticipant).take(N=200)
    (pub,) = pubs
    msg = got[0]
    assert msg.header.frame_id == "camera" and (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 34)
    assert msg.neck_angle == 0.25
    blob = msg.blobs[0]
    assert (blob.colour, blob.size_class, blob.area, blob.bbox_width, blob.bearing) == ("green", "small", 300, 30, -0.125)

    node = next(n for n in infos[-1].node_entities_info_seq if n.node_name == "blob_detector")
    assert bytes(infos[-1].gid.data) == bytes(pub.participant_key.bytes)
    assert node.node_namespace == "/jimmy"
    assert pub.type_name == "playmates_msgs::msg::dds_::BlobArray_"
    assert bytes(pub.key.bytes) in {bytes(g.data) for g in node.writer_gid_seq}
    user_data = pub.qos[Policy.Userdata].data
    assert user_data.startswith(b"typehash=RIHS01_") and user_data.endswith(b";") and len(user_data) == len(b"typehash=;") + 71
    owner = [p for p in parts if p.key == pub.participant_key]
    assert owner and owner[0].qos[Policy.Userdata].data == b"enclave=/;"


def test_raw_subscription_gets_the_cdr_bytes_rosbags_makes():
    from playmates.runtime.messages import get_message, serialize

    String = get_message("std_msgs/msg/String")
    with start_demo("listener", "-p", "raw:=true", "-p", "topic:=/raw") as listener, \
            start_demo("talker", "-p", "topic:=/raw", "-p", "values:='{data: abc}'", "-p", "rate:=20.0"):
        line = listener.wait_for_line("I heard ", timeout=30)
    expected = bytes(serialize(String(data="abc")))
    assert line == f"I heard {len(expected)} bytes: {expected[:8].hex()}"
    assert expected[:4] == b"\x00\x01\x00\x00"  # XCDR1 little endian, as rmw_cyclonedds writes
