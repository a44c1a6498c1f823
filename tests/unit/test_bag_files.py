"""Bag files without DDS: reading, info, damaged bags, salvage and reindex, QoS choice."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer

from playmates.bag import BagError, BagReader
from playmates.bag.info import format_info, reindex
from playmates.bag.player import Player, parse_remaps
from playmates.bag.qos import playback_profile, subscription_profile
from playmates.bag.types import message_definition, type_hash
from playmates.tools.interfaces import get_message

START = 1_700_000_000_000_000_000
_T0 = QosTime(0, 0)


def qos(reliable: bool = True, transient: bool = False, depth: int = 10) -> Qos:
    return Qos(
        QosHistory.KEEP_LAST, depth,
        QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        QosDurability.TRANSIENT_LOCAL if transient else QosDurability.VOLATILE,
        _T0, _T0, QosLiveliness.AUTOMATIC, _T0, False,
    )  # fmt: skip


def make_bag(path: Path, n: int = 400, chunk_every: int = 50) -> list[tuple[str, int, bytes]]:
    """A bag with a standard and a custom topic; a chunk is closed every ``chunk_every`` messages."""
    String = get_message("std_msgs/msg/String")
    Blob = get_message("playmates_msgs/msg/Blob")
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {}
    for topic, typename, offers in (
        ("/chatter", "std_msgs/msg/String", [qos()]),
        ("/jimmy/blob", "playmates_msgs/msg/Blob", [qos(reliable=False, depth=5)]),
    ):
        conns[topic] = writer.add_connection(
            topic, typename, msgdef=message_definition(typename), rihs01=type_hash(typename),
            offered_qos_profiles=offers,
        )  # fmt: skip
    written = []
    for i in range(n):
        if i % 2:
            topic, data = "/jimmy/blob", bytes(serialize_message(Blob(colour="green", area=i, distance=0.1)))
        else:
            topic, data = "/chatter", bytes(serialize_message(String(data=f"message {i} " + "pad" * 50)))
        stamp = START + i * 10_000_000
        writer.write(conns[topic], stamp, data)
        written.append((topic, stamp, data))
        if (i + 1) % chunk_every == 0:
            writer.storage.close_chunk()
    writer.close()
    return written


@pytest.fixture
def bag(tmp_path) -> tuple[Path, list[tuple[str, int, bytes]]]:
    path = tmp_path / "session"
    return path, make_bag(path)


def test_an_intact_bag_reads_back_every_message_in_order(bag):
    path, written = bag
    with BagReader(path) as reader:
        info = reader.info
        assert not reader.salvaged and info.warnings == []
        assert info.message_count == 400 and info.start_ns == START and info.end_ns == START + 399 * 10_000_000
        assert {t.name: t.count for t in info.topics} == {"/chatter": 200, "/jimmy/blob": 200}
        blob = info.topic("/jimmy/blob")
        assert blob.type == "playmates_msgs/msg/Blob" and "float32 distance" in blob.msgdef
        assert blob.type_hash == type_hash("playmates_msgs/msg/Blob")
        assert blob.offered_qos_profiles[0].reliability == QosReliability.BEST_EFFORT
        assert list(reader.messages()) == written
        assert list(reader.messages({"/chatter"}, start_ns=START + 100 * 10_000_000)) == [
            m for m in written if m[0] == "/chatter" and m[1] >= START + 100 * 10_000_000
        ]


def test_info_is_laid_out_like_ros2_bag_info(bag):
    """rosbag2_py's format_bag_meta_data (rosbag2 Jazzy): a leading empty line, labels padded to
    column 19, one topic per line without padding, sizes in KiB with one decimal."""
    path, _ = bag
    with BagReader(path) as reader:
        text = format_info(reader.info)
        size = reader.info.size_bytes
    lines = text.split("\n")
    assert lines[0] == ""
    assert lines[1] == "Files:             session.mcap"
    assert lines[2] == f"Bag size:          {size / 1024:.1f} KiB"
    assert lines[3:6] == ["Storage id:        mcap", "ROS Distro:        rosbags", "Duration:          3.990000000s"]
    assert lines[6].startswith("Start:             ") and lines[6].endswith(f"({START // 10**9}.000000000)")
    assert lines[7].endswith(f"({START // 10**9 + 3}.990000000)")
    assert lines[8:] == [
        "Messages:          400",
        "Topic information: Topic: /chatter | Type: std_msgs/msg/String | Count: 200 | Serialization Format: cdr",
        "                   Topic: /jimmy/blob | Type: playmates_msgs/msg/Blob | Count: 200 | Serialization Format: cdr",
        "Service:           0",
        "Service information: ",
    ]


def test_missing_and_not_a_bag(tmp_path):
    with pytest.raises(BagError, match=r"bag .*nowhere does not exist"):
        BagReader(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match=r"empty is not a rosbag2 bag: it has neither metadata.yaml nor an .mcap file"):
        BagReader(tmp_path / "empty")
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(BagError, match=r"notes.txt is neither a rosbag2 bag directory nor an .mcap file"):
        BagReader(tmp_path / "notes.txt")


def test_corrupted_metadata_is_a_clear_error(bag):
    path, _ = bag
    meta = path / "metadata.yaml"
    meta.write_text("rosbag2_bagfile_information: {version: 9, [unclosed\n")
    with pytest.raises(BagError, match=r"metadata.yaml is corrupted \(not valid YAML.*playmates bag reindex"):
        BagReader(path)
    meta.write_text("something_else: 1\n")
    with pytest.raises(BagError, match=r"metadata.yaml has no 'rosbag2_bagfile_information'"):
        BagReader(path)
    meta.write_text("rosbag2_bagfile_information: {version: 9, storage_identifier: mcap, relative_file_paths: [gone.mcap], "
                    "topics_with_message_count: []}\n")
    with pytest.raises(BagError, match=r"the storage file\(s\) gone.mcap listed in metadata.yaml are missing"):
        BagReader(path)
    meta.write_text("rosbag2_bagfile_information: {version: 9, storage_identifier: mcap, relative_file_paths: , "
                    "topics_with_message_count: []}\n")
    with pytest.raises(BagError, match=r"'relative_file_paths' must list the storage files, got None"):
        BagReader(path)
    meta.write_text("rosbag2_bagfile_information: {version: 9, storage_identifier: mcap, relative_file_paths: [session.mcap], "
                    "topics_with_message_count: [{message_count: 3}]}\n")
    with pytest.raises(BagError, match=r"metadata.yaml: a topic entry is malformed \(KeyError: 'topic_metadata'\)"):
        BagReader(path)


def test_a_file_that_is_not_mcap_or_empty_is_a_clear_error(bag):
    path, _ = bag
    mcap = path / "session.mcap"
    mcap.write_bytes(b"SQLite format 3\x00" + bytes(100))
    with pytest.raises(BagError, match=r"session.mcap is not an MCAP file"):
        BagReader(path)
    mcap.write_bytes(b"")
    with pytest.raises(BagError, match=r"session.mcap is empty or missing"):
        BagReader(path)


@pytest.mark.parametrize("keep_metadata", [True, False])
def test_a_truncated_mcap_keeps_every_complete_chunk(bag, keep_metadata):
    path, written = bag
    mcap = path / "session.mcap"
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * 0.6)])  # like a recorder killed mid-file
    if not keep_metadata:
        (path / "metadata.yaml").unlink()
    with BagReader(path) as reader:
        assert reader.salvaged
        info = reader.info
        warnings = "\n".join(info.warnings)
        assert "session.mcap is truncated or corrupted near byte" in warnings
        assert ("metadata.yaml is missing" in warnings) != keep_metadata
        got = list(reader.messages())
    assert 150 <= len(got) < 400 and len(got) % 50 == 0  # whole chunks only
    assert got == written[: len(got)]  # identical bytes, in order
    assert info.message_count == len(got)
    assert info.topic("/jimmy/blob").offered_qos_profiles[0].reliability == QosReliability.BEST_EFFORT
    assert "float32 distance" in info.topic("/jimmy/blob").msgdef


def test_reindex_rewrites_a_truncated_bag_that_rosbags_then_opens(bag):
    path, written = bag
    mcap = path / "session.mcap"
    mcap.write_bytes(mcap.read_bytes()[:-2000])
    (path / "metadata.yaml").unlink()
    with pytest.raises(FileNotFoundError):  # rosbags alone cannot open it
        with AnyReader([path]):
            pass
    info = reindex(path)
    assert (path / "session.mcap.damaged").exists()
    assert info.warnings == [] and info.message_count >= 300
    with AnyReader([path]) as reader:
        got = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
        blob = next(c for c in reader.connections if c.topic == "/jimmy/blob")
        first = next(d for c, _t, d in reader.messages(connections=[blob]))
        assert reader.deserialize(first, "playmates_msgs/msg/Blob").colour == "green"
    assert got == written[: len(got)] and len(got) >= 300


def test_a_single_mcap_file_can_be_read_directly_even_truncated(bag, tmp_path):
    path, written = bag
    copy = tmp_path / "loose.mcap"
    shutil.copy(path / "session.mcap", copy)
    with BagReader(copy) as reader:
        assert not reader.salvaged and reader.info.message_count == 400
        assert reader.info.topic("/jimmy/blob").offered_qos_profiles[0].depth == 5
        assert list(reader.messages()) == written
    copy.write_bytes(copy.read_bytes()[: int(copy.stat().st_size * 0.7)])
    with BagReader(copy) as reader:
        assert reader.salvaged and "rosbags cannot open it" in reader.info.warnings[0]
        got = list(reader.messages())
    assert 200 <= len(got) < 400 and got == written[: len(got)]


def test_recording_qos_follows_the_publishers_like_rosbag2():
    reliable_tl = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    best_effort = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)
    p = subscription_profile([reliable_tl])
    assert (p.reliability, p.durability, p.depth) == (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 100)
    p = subscription_profile([reliable_tl, best_effort])  # mixed: what matches both
    assert (p.reliability, p.durability) == (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE)
    assert subscription_profile([QoSProfile(depth=500)]).depth == 500
    p = subscription_profile([])
    assert (p.reliability, p.durability, p.depth) == (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE, 100)
    p = playback_profile([qos(transient=True, depth=100)])
    assert (p.reliability, p.durability, p.depth) == (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 100)
    assert playback_profile([qos(), qos(reliable=False)]).reliability == ReliabilityPolicy.BEST_EFFORT


def test_player_options_are_checked_before_anything_is_published(bag):
    path, _ = bag
    with BagReader(path) as reader:
        with pytest.raises(BagError, match=r"--rate 0.0 must be greater than 0"):
            Player(None, reader, rate=0.0)
        with pytest.raises(BagError, match=r"topic /nope is not in the bag .*it has: /chatter, /jimmy/blob"):
            Player(None, reader, topics=["nope"])
        with pytest.raises(BagError, match=r"--start-offset 10.0 s is past the end"):
            Player(None, reader, start_offset=10.0)
        with pytest.raises(BagError, match=r"--remap source\(s\) /jimmy/blob are not among the played topics"):
            Player(None, reader, topics=["/chatter"], remaps={"/jimmy/blob": "/x"})
    with pytest.raises(BagError, match=r"--remap 'a:b' is not FROM:=TO"):
        parse_remaps(["a:b"])
    assert parse_remaps(["chatter:=/replay/chatter"]) == {"/chatter": "/replay/chatter"}
