"""Damaged bags (issue 13 item 3) and bag metadata that lies (item 11: ``message_count: -7``).

A chunk corrupted in the middle of an MCAP file: ``bag info`` warns and counts what is
readable, ``bag play`` (the reader it iterates) and ``bag reindex`` skip that chunk and keep
every message after it. A hypothesis property corrupts random bytes of a random chunk, with and
without metadata.yaml, and checks that every message of every other chunk still comes out, in
order, from the reader and from the reindexed bag.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader
from test_bag_files import make_bag

from playmates.bag import BagReader
from playmates.bag.info import format_info, reindex

N, EVERY = 60, 10  # 60 messages in 6 chunks, as in the report
EXAMPLES = 100


def chunks_of(mcap: Path) -> list:
    with mcap.open("rb") as f:
        return sorted(make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset)


def corrupt_chunk(path: Path, number: int, at: int = 49, garbage: bytes = b"\xa5" * 16) -> None:
    """Overwrite bytes of chunk ``number`` (1-based), by default its first record's header."""
    mcap = path / f"{path.name}.mcap"
    ci = chunks_of(mcap)[number - 1]
    data = bytearray(mcap.read_bytes())
    data[ci.chunk_start_offset + at:ci.chunk_start_offset + at + len(garbage)] = garbage
    mcap.write_bytes(bytes(data))


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "playmates.bag", *args], capture_output=True, text=True,
                          timeout=120, env=os.environ.copy())


def test_issue_13_item_3_a_corrupted_chunk_in_the_middle_is_skipped_not_fatal(tmp_path):
    path = tmp_path / "session"
    written = make_bag(path, n=N, chunk_every=EVERY)
    corrupt_chunk(path, 3)
    lost = written[20:30]
    with BagReader(path) as bag:
        info = bag.info
        assert info.message_count == 50
        assert {t.name: t.count for t in info.topics} == {"/chatter": 25, "/jimmy/blob": 25}
        warnings = "\n".join(info.warnings)
        assert "1 corrupted chunk(s) skipped; kept 50 of 60 message(s)" in warnings
        assert "chunk 3 of 6" in warnings and "10 message(s) (5 on /chatter, 5 on /jimmy/blob) are skipped" in warnings
        assert list(bag.messages()) == [m for m in written if m not in lost]  # the player iterates this
        assert list(bag.messages({"/chatter"}, start_ns=written[40][1])) == [m for m in written[40:] if m[0] == "/chatter"]
        assert "Messages:          50" in format_info(info)
    fixed = reindex(path)
    assert fixed.warnings == [] and fixed.message_count == 50
    assert (path / "session.mcap.damaged").exists()  # the original is kept
    with BagReader(path) as bag:
        assert list(bag.messages()) == [m for m in written if m not in lost]


def test_bag_info_and_reindex_commands_on_a_corrupted_chunk(tmp_path):
    path = tmp_path / "session"
    make_bag(path, n=N, chunk_every=EVERY)
    corrupt_chunk(path, 4)
    shown = run_cli("info", str(path))
    assert shown.returncode == 0, shown.stderr
    assert "warning:" in shown.stderr and "chunk 4 of 6" in shown.stderr
    assert "Messages:          50" in shown.stdout
    fixed = run_cli("reindex", str(path))
    assert fixed.returncode == 0, fixed.stderr
    assert "Messages:          50" in fixed.stdout


def test_bag_play_plays_every_message_after_a_corrupted_chunk(tmp_path):
    path = tmp_path / "session"
    make_bag(path, n=N, chunk_every=EVERY)
    corrupt_chunk(path, 2)
    played = run_cli("play", str(path), "--rate", "20")
    assert played.returncode == 0, played.stderr
    assert "chunk 2 of 6" in played.stderr
    assert "played 50 message(s)" in played.stderr


@st.composite
def damage(draw):
    """(chunk, byte hits, keep metadata.yaml, cut the file at this fraction or not)."""
    cut = draw(st.none() | st.floats(0.7, 0.95))
    number = draw(st.integers(1, N // EVERY) if cut is None else st.integers(2, 5))
    hits = draw(st.lists(st.tuples(st.integers(0, 10_000), st.integers(1, 255)), min_size=1, max_size=30))
    return number, hits, draw(st.booleans()), cut


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                        HealthCheck.too_slow])
@given(damage())
# Found by a run: chunk 4's opcode 0x06 with bit 2 flipped is a footer (0x02), which ended the
# walk of a file without a summary; chunks 5 and 6 were lost without a warning.
@example((4, [(0, 4)], False, 0.8435663433337905))
def test_any_damage_to_one_chunk_loses_nothing_of_the_others(tmp_path_factory, case):
    """Flipped bytes in one chunk, maybe the file cut too (the summary gone): the rest is read."""
    number, hits, keep_metadata, cut = case
    path = tmp_path_factory.mktemp("bag") / "session"
    written = make_bag(path, n=N, chunk_every=EVERY)
    mcap = path / "session.mcap"
    indexes = chunks_of(mcap)
    ci = indexes[number - 1]
    data = bytearray(mcap.read_bytes())
    for offset, xor in hits:
        data[ci.chunk_start_offset + offset % ci.chunk_length] ^= xor
    end = len(data) if cut is None else int(len(data) * cut)
    mcap.write_bytes(bytes(data[:end]))
    if not keep_metadata:
        (path / "metadata.yaml").unlink()
    whole = {k for k, c in enumerate(indexes) if c.chunk_start_offset + c.chunk_length <= end and k != number - 1}
    others = [m for i, m in enumerate(written) if i // EVERY in whole]
    with BagReader(path) as bag:
        got = list(bag.messages())
        assert bag.info.message_count == len(got)
        warnings = bag.info.warnings
    before_cut = {k for k, c in enumerate(indexes) if c.chunk_start_offset + c.chunk_length <= end}
    # (counted, not compared: a changed payload byte of a chunk without a CRC is not a loss)
    if len(got) < sum(1 for i in range(len(written)) if i // EVERY in before_cut):
        assert warnings, "messages were lost without a warning"
    # Every message of the other whole chunks, in order; the damaged chunk's come out only if
    # its damage did not show (payload bytes of a chunk without a CRC: see docs/bags.md).
    it = iter(got)
    assert all(any(m == g for g in it) for m in others)
    assert len(got) <= N
    reindex(path)
    with BagReader(path) as bag:
        # The same messages; in log-time order now, which differs from the file order read
        # before when the damage changed a log time and left its CRC-less chunk readable.
        assert sorted(bag.messages()) == sorted(got)


def test_metadata_message_count_that_is_not_a_count_is_flagged(tmp_path):
    """Item 11: `message_count: -7` in metadata.yaml was printed as is."""
    path = tmp_path / "session"
    make_bag(path, n=N, chunk_every=EVERY)
    meta = path / "metadata.yaml"
    data = yaml.safe_load(meta.read_text())
    info = data["rosbag2_bagfile_information"]
    info["message_count"] = -7
    info["topics_with_message_count"][0]["message_count"] = 31
    meta.write_text(yaml.safe_dump(data))
    with BagReader(path) as bag:
        assert bag.info.message_count == 60
        assert {t.name: t.count for t in bag.info.topics} == {"/chatter": 30, "/jimmy/blob": 30}
        warnings = "\n".join(bag.info.warnings)
    assert "metadata.yaml: message_count -7 is not a count of messages; the MCAP file holds 60" in warnings
    assert "topic /chatter has message_count 31, the MCAP file 30" in warnings
    assert "`playmates bag reindex" in warnings
    shown = run_cli("info", str(path))
    assert "warning:" in shown.stderr and "message_count -7" in shown.stderr
    assert "Messages:          60" in shown.stdout and "-7" not in shown.stdout


@pytest.mark.parametrize("value", ["many", None, 2.5, True])
def test_metadata_message_count_of_the_wrong_type_is_flagged_not_a_traceback(tmp_path, value):
    path = tmp_path / "session"
    make_bag(path, n=20, chunk_every=10)
    meta = path / "metadata.yaml"
    data = yaml.safe_load(meta.read_text())
    data["rosbag2_bagfile_information"]["message_count"] = value
    meta.write_text(yaml.safe_dump(data))
    with BagReader(path) as bag:
        assert bag.info.message_count == 20
        assert any("is not a count of messages" in w for w in bag.info.warnings)


def test_a_killed_recorders_bag_whose_first_chunk_holds_only_its_channels_is_read(tmp_path):
    """The recorder's first chunk has schemas and channels but no message (its times are 2^63-1..0)."""
    from rclpy.serialization import serialize_message
    from rosbags.rosbag2 import StoragePlugin, Writer
    from std_msgs.msg import String

    from playmates.bag.types import message_definition, type_hash

    path = tmp_path / "killed"
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conn = writer.add_connection("/chatter", "std_msgs/msg/String",
                                 msgdef=message_definition("std_msgs/msg/String"),
                                 rihs01=type_hash("std_msgs/msg/String"))
    writer.storage.close_chunk()  # an empty chunk, as the recorder's once-a-second close leaves
    for i in range(20):
        writer.write(conn, 1_000 + i, bytes(serialize_message(String(data=f"m{i}"))))
        if i % 5 == 4:
            writer.storage.close_chunk()
    writer.close()
    mcap = path / "killed.mcap"
    data = mcap.read_bytes()
    summary_start = int.from_bytes(data[-8 - 20:-8 - 12], "little")  # the footer's summary_start
    mcap.write_bytes(data[:summary_start])  # as a killed recorder leaves it: no summary, no footer
    (path / "metadata.yaml").unlink()
    with BagReader(path) as bag:
        assert [stamp for _t, stamp, _d in bag.messages()] == [1_000 + i for i in range(20)]
        assert not any("corrupted" in w for w in bag.info.warnings)
