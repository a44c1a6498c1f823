"""``playmates bag record`` -> ``bag play`` with real processes over DDS.

A source process publishes a known pattern (a latched state, irregularly timed chatter, custom
BlobArrays at sensor-data QoS); the recorder records it; the bag is checked with rosbags'
AnyReader and the mcap package's reader; then the player publishes it into subscriber
processes, which must get the same bytes with the same relative timing.
"""

from __future__ import annotations

import os
import signal
import struct
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosHistory, QosReliability

from support.processes import start_module, wait_until

FIXTURES = Path(__file__).resolve().parent / "launch_fixtures"
ENV = {"PYTHONPATH": os.pathsep.join([str(FIXTURES), os.environ.get("PYTHONPATH", "")]), "PYTHONFAULTHANDLER": "1"}
TOPICS = ["/src/state", "/src/chatter", "/src/blobs"]
#: How far (s) a played message may be from its recorded offset on this shared, loaded machine:
#: most messages within TIMING_TOLERANCE, every one within TIMING_WORST (one stalled process).
TIMING_TOLERANCE = 0.06
TIMING_WORST = 0.3


def recorded_messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    with AnyReader([bag]) as reader:
        for conn, stamp, data in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, bytes(data)))
    return out


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    """Record the source's pattern once for every test of this module."""
    path = tmp_path_factory.mktemp("bags") / "session"
    with start_module("pmtest_nodes.bag_source", env=ENV) as source:
        source.wait_for_line("ready", timeout=15)
        with start_module("playmates.bag", "record", "-o", str(path), *TOPICS, env=ENV) as recorder:
            source.wait_for_line("done", timeout=20)
            wait_until(lambda: recorder.count_lines("subscribed to") >= 3, timeout=5, what="3 subscriptions")
            assert source.wait_exit(10) == 0
            assert recorder.stop() == 0, recorder.output
    assert (path / "metadata.yaml").is_file()
    return path


def sink(topic: str, typename: str, *qos: str, name: str = "sink"):
    return start_module("pmtest_nodes.bag_sink", topic, typename, *qos, env=ENV, name=name)


def received(proc) -> list[tuple[int, bytes]]:
    out = []
    for line in proc.stdout_lines:
        parts = line.split()
        if len(parts) == 2 and parts[0].isdigit():
            out.append((int(parts[0]), bytes.fromhex(parts[1])))
    return out


def assert_timing(got: list[tuple[int, bytes]], recorded: list[tuple[int, bytes]], rate: float = 1.0) -> None:
    """Arrival offsets follow the recorded (irregular) offsets divided by the rate.

    The schedule's gaps are 50-400 ms over 1.2 s, so playing all at once, at another rate, or
    with drift is far outside these bounds.
    """
    t0, r0 = got[0][0], recorded[0][0]
    shifts = [((t - t0) - (r - r0) / rate) / 1e9 for (t, _), (r, _) in zip(got, recorded)]
    middle = sorted(shifts)[len(shifts) // 2]  # so a late first message does not shift them all
    errors = sorted(abs(x - middle) for x in shifts)
    assert errors[int(len(errors) * 0.8) - 1] < TIMING_TOLERANCE, f"timing errors (s): {errors}"
    assert errors[-1] < TIMING_WORST, f"timing errors (s): {errors}"


def play(bag: Path, *args: str, sinks=(), expect: int = 0, timeout: float = 20.0) -> str:
    """Play into already running sinks; wait until the last sink has ``expect`` messages."""
    for s in sinks:
        s.wait_for_line("listening", timeout=15)
    player = start_module("playmates.bag", "play", str(bag), "--delay", "1.0", *args, env=ENV)
    try:
        try:
            code = player.wait_exit(timeout)
        except AssertionError:
            player.proc.send_signal(signal.SIGABRT)  # PYTHONFAULTHANDLER: the stacks say where it hangs
            player.wait_exit(5)
            raise AssertionError(f"bag play hung:\n{player.output}") from None
        assert code == 0, player.output
        if sinks:
            wait_until(lambda: len(received(sinks[-1])) >= expect, timeout=5, what=f"{expect} messages at the sink")
    finally:
        player.stop()
    return player.output


def test_the_bag_holds_every_message_with_types_definitions_hashes_and_qos(bag):
    messages = recorded_messages(bag)
    assert len(messages["/src/chatter"]) == 10  # reliable: nothing lost
    assert [m[1] for m in messages["/src/state"]] and len(messages["/src/state"]) == 1  # the latched one
    assert 8 <= len(messages["/src/blobs"]) <= 10  # best effort on loopback
    with AnyReader([bag]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns["/src/blobs"].msgtype == "playmates_msgs/msg/BlobArray"
        assert "MSG: playmates_msgs/Blob" in conns["/src/blobs"].msgdef.data
        assert conns["/src/blobs"].digest.startswith("RIHS01_") and len(conns["/src/blobs"].digest) == 71
        # The custom definition is enough for rosbags to decode the custom messages.
        first = next(reader.messages(connections=[conns["/src/blobs"]]))
        decoded = reader.deserialize(first[2], first[0].msgtype)
        assert decoded.blobs == [] and abs(decoded.neck_angle) < 1e-6
        text = next(reader.messages(connections=[conns["/src/chatter"]]))
        assert reader.deserialize(text[2], "std_msgs/msg/String").data == "chatter 0 "
        qos = {t: conns[t].ext.offered_qos_profiles[0] for t in TOPICS}
    # As rosbag2 records them: what the publishers announce over DDS, which carries no history
    # depth (rclpy reports history UNKNOWN, depth 0).
    assert qos["/src/state"].durability == QosDurability.TRANSIENT_LOCAL
    assert qos["/src/chatter"].reliability == QosReliability.RELIABLE
    assert qos["/src/blobs"].reliability == QosReliability.BEST_EFFORT
    assert {q.history for q in qos.values()} == {QosHistory.UNKNOWN} and {q.depth for q in qos.values()} == {0}

    # The mcap package reads it too, with the custom schema embedded as ros2msg.
    with open(next(bag.glob("*.mcap")), "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {s.name: s for s in summary.schemas.values()}
        assert schemas["playmates_msgs/msg/BlobArray"].encoding == "ros2msg"
        assert b"float32 neck_angle" in schemas["playmates_msgs/msg/BlobArray"].data
        assert sum(summary.statistics.channel_message_counts.values()) == sum(len(v) for v in messages.values())
        payloads = [m.data for _s, c, m in reader.iter_messages(topics=["/src/chatter"])]
    assert payloads == [m[1] for m in messages["/src/chatter"]]

    info = start_module("playmates.bag", "info", str(bag))
    assert info.wait_exit(10) == 0
    assert "Topic: /src/blobs | Type: playmates_msgs/msg/BlobArray | Count:" in info.output
    assert f"Messages:          {sum(len(v) for v in messages.values())}" in info.output


def test_play_gives_identical_bytes_with_the_original_timing(bag):
    recorded = recorded_messages(bag)["/src/chatter"]
    with sink("/src/chatter", "std_msgs/msg/String") as chatter, sink(
        "/src/state", "std_msgs/msg/String", "reliable", "transient_local", name="state"
    ) as state:
        play(bag, sinks=[state, chatter], expect=len(recorded))
        got = received(chatter)
        assert [d for _t, d in got] == [d for _t, d in recorded]
        assert [d for _t, d in received(state)] == [d for _t, d in recorded_messages(bag)["/src/state"]]
    assert_timing(got, recorded)


def test_rate_topics_and_remap(bag):
    recorded = recorded_messages(bag)["/src/chatter"]
    with sink("/replay/chatter", "std_msgs/msg/String") as chatter, sink(
        "/src/blobs", "playmates_msgs/msg/BlobArray", "best_effort", name="blobs"
    ) as blobs:
        play(bag, "--rate", "2", "--topics", "/src/chatter", "--remap", "/src/chatter:=/replay/chatter",
             sinks=[blobs, chatter], expect=len(recorded))  # fmt: skip
        got = received(chatter)
        assert not received(blobs)  # not selected
    assert [d for _t, d in got] == [d for _t, d in recorded]
    assert_timing(got, recorded, rate=2.0)


def test_loop_and_clock(bag):
    recorded = recorded_messages(bag)["/src/chatter"]
    with sink("/src/chatter", "std_msgs/msg/String") as chatter, sink(
        "/clock", "rosgraph_msgs/msg/Clock", "best_effort", name="clock"
    ) as clock:
        for s in (chatter, clock):
            s.wait_for_line("listening", timeout=15)
        player = start_module("playmates.bag", "play", str(bag), "--topics", "/src/chatter", "--loop", "--clock", "20",
                                 "--rate", "4", "--delay", "2.5", env=ENV)  # fmt: skip
        try:
            wait_until(lambda: len(received(chatter)) >= 2 * len(recorded) + 1, timeout=15, what="a second loop")
            player.proc.send_signal(signal.SIGINT)
            assert player.wait_exit(10) == 0, player.output
        finally:
            player.stop()
        ticks = received(clock)
    data = [d for _t, d in received(chatter)]
    assert data[: 2 * len(recorded)] == [d for _t, d in recorded] * 2
    # rosgraph_msgs/Clock: CDR header, int32 sec, uint32 nanosec.
    values = [sec * 1_000_000_000 + nsec for sec, nsec in (struct.unpack_from("<iI", d, 4) for _t, d in ticks)]
    bag_start = recorded_messages(bag)["/src/state"][0][0]
    assert len(values) >= 10
    assert all(v >= bag_start for v in values)  # bag time, not wall time now
    assert any(b < a for a, b in zip(values, values[1:]))  # it jumps back when the loop restarts


def test_all_topics_also_later_ones_and_a_killed_recorder_loses_only_the_last_second(tmp_path):
    path = tmp_path / "killed"
    # The recorder starts first: every topic appears later and is picked up by discovery.
    with start_module("playmates.bag", "record", "-a", "-x", "^/src/state$", "-o", str(path), env=ENV) as recorder:
        recorder.wait_for_line("recording to", timeout=15)
        with start_module("pmtest_nodes.bag_source", env=ENV) as source:
            source.wait_for_line("done", timeout=25)
            assert source.wait_exit(10) == 0
        wait_until(lambda: recorder.count_lines("subscribed to") >= 2, timeout=5, what="subscriptions")
        time.sleep(1.5)  # one flush interval after the last message
        recorder.proc.kill()
        recorder.wait_exit(5)
    assert not (path / "metadata.yaml").exists()
    info = start_module("playmates.bag", "info", str(path))
    assert info.wait_exit(10) == 0
    assert "metadata.yaml is missing" in info.output and "Topic: /src/chatter" in info.output
    fixed = start_module("playmates.bag", "reindex", str(path))
    assert fixed.wait_exit(10) == 0, fixed.output
    messages = recorded_messages(path)
    assert len(messages["/src/chatter"]) == 10 and "/src/blobs" in messages
    assert "/src/state" not in messages  # excluded


def test_rosbag2_record_flags_split_compress_select_pause_and_sim_time(tmp_path):
    """-e/--exclude-topics select, -d splits into <bag>_N.mcap(.zstd), --compression-mode file
    compresses, --start-paused waits for SIGUSR1 (SPACE on a terminal), --use-sim-time stamps with
    /clock; then play -p --remap plays the split, compressed bag under another name once resumed."""
    from playmates.bag.reader import BagReader
    from support.processes import TopicListener, start_talker

    keep, skip = tmp_path / "keep", tmp_path / "paused"
    with start_talker("-p", "topic:=/rec/keep", "-p", "rate:=20.0") as talker, \
         start_talker("-p", "topic:=/rec/skip", "-p", "rate:=20.0"):
        talker.wait_for_line("publishing std_msgs/msg/String")
        with start_module("playmates.bag", "record", "-o", str(keep), "-e", "^/rec/", "--exclude-topics", "/rec/skip",
                          "-d", "1", "--compression-mode", "file", "--compression-format", "zstd",
                          "--duration", "4.5", env=ENV) as split, \
             start_module("playmates.bag", "record", "-o", str(skip), "--topics", "/rec/keep", "--start-paused",
                          env=ENV) as paused:
            paused.wait_for_line("subscribed to /rec/keep", timeout=30)
            time.sleep(1.5)
            resumed_at = time.time_ns()
            paused.proc.send_signal(signal.SIGUSR1)
            paused.wait_for_line("Resuming recording.", timeout=10)
            time.sleep(1.5)
            assert paused.stop() == 0, paused.output
            assert split.wait_exit(40) == 0, split.output
    files = sorted(p.name for p in keep.glob("keep_*.mcap.zstd"))
    assert len(files) >= 2 and files[0] == "keep_0.mcap.zstd", sorted(p.name for p in keep.iterdir())
    with BagReader(keep) as bag:
        assert [t.name for t in bag.info.topics] == ["/rec/keep"]
        assert [f.name for f in bag.info.files] == files
        stamps = [stamp for _topic, stamp, _data in bag.messages()]
    gaps = [(b - a) / 1e9 for a, b in zip(stamps, stamps[1:])]
    assert len(stamps) >= 20 and max(gaps) < 0.5, "a split lost messages"
    with BagReader(skip) as bag:
        first = min(stamp for _t, stamp, _d in bag.messages())
    assert first >= resumed_at - 50_000_000, "a message from before the resume was written"

    # Played paused under another name: nothing until SIGUSR1, then every message.
    with TopicListener("/replayed", "std_msgs/msg/String") as listener:
        player = start_module("playmates.bag", "play", str(keep), "-p", "--remap", "/rec/keep:=/replayed", env=ENV)
        with player:
            player.wait_for_line("Playback paused", timeout=30)
            listener.wait_for_publishers(1, timeout=30)
            listener.spin_for(1.5)
            assert listener.messages == []
            player.proc.send_signal(signal.SIGUSR1)
            listener.wait_for(len(stamps), timeout=30)
            assert player.wait_exit(30) == 0


def test_use_sim_time_stamps_with_the_clock(tmp_path):
    from playmates.bag.reader import BagReader
    from support.processes import start_talker

    path = tmp_path / "sim"
    with start_talker("-p", "topic:=/clock", "-p", "type:=rosgraph_msgs/msg/Clock", "-p", "rate:=50.0",
                      "-p", "values:='{clock: {sec: 1000, nanosec: $n000000}}'", "-p", "reliability:=best_effort"), \
         start_talker("-p", "topic:=/rec/chatter", "-p", "rate:=10.0") as talker:
        talker.wait_for_line("publishing std_msgs/msg/String")
        with start_module("playmates.bag", "record", "-o", str(path), "--topics", "/rec/chatter", "--use-sim-time",
                          "--duration", "3", env=ENV) as recorder:
            assert recorder.wait_exit(40) == 0, recorder.output
    with BagReader(path) as bag:
        stamps = [stamp for _t, stamp, _d in bag.messages()]
    assert stamps and all(1000e9 <= s < 1001e9 for s in stamps), stamps[:5]
