"""``playmates bag`` with rosbag2 Jazzy's flags: refusals before anything starts (rosbag2's own
messages), ``info -t/-v``, ``list``; a bag made with rosbags stands in for a recording."""

from __future__ import annotations

import pytest
from test_bag_files import make_bag  # noqa: E402 - the same two-topic bag

from playmates.cli import main


@pytest.mark.parametrize("argv, message", [
    (["--duration", "-1", "-a"], "argument --duration: -1 is not a duration: give the seconds to record, > 0"),
    (["--duration", "0", "-a"], "argument --duration: 0 is not a duration"),
    (["--duration", "nan", "-a"], "argument --duration: nan is not a duration"),
    (["--duration", "inf", "-a"], "argument --duration: inf is not a duration"),
    (["--duration", "soon", "-a"], "argument --duration: 'soon' is not a number of seconds"),
])
def test_record_refuses_a_duration_that_is_not_one_before_recording(tmp_path, capsys, argv, message):
    """Issue 13 item 11: `bag record --duration -1` wrote an empty bag and exited 0."""
    out = tmp_path / "bag"
    with pytest.raises(SystemExit) as done:
        main(["bag", "record", "-o", str(out), *argv])
    assert done.value.code == 2 and message in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("argv, message", [
    ([], "Need to specify at least one option out of --all, --all-topics, --all-services, --services, --topics, "
         "--topic-types or --regex"),
    (["--topics", "/a", "--exclude-regex", "b"], "--exclude-regex argument requires either --all, --all-topics, "
                                                 "--topic-types, --all-services or --regex"),
    (["--topics", "/a", "--exclude-topics", "/b"], "--exclude-topics argument requires either --all, --all-topics, "
                                                   "--topic-types or --regex"),
    (["-a", "--compression-format", "zstd"], "Invalid choice: Cannot specify compression format without a "
                                             "compression mode."),
    (["-a", "--compression-mode", "file"], "--compression-mode file needs a compressor: add --compression-format zstd."),
    (["-a", "-b", "5"], "Invalid bag splitting size given. Please provide a value greater than 1024. Specified value of 5"),
    (["-a", "-d", "-3"], "Invalid bag splitting duration given: -3 s"),
    (["-a", "--use-sim-time", "--no-discovery"], "--use-sim-time and --no-discovery both set, but are incompatible"),
    (["-e", "(unclosed"], "--regex '(unclosed' is not a regular expression"),
    (["-a", "--custom-data", "novalue"], "--custom-data 'novalue' is not KEY=VALUE."),
    (["/a", "--topics", "/b"], "argument --topics: not allowed with argument [Topic ...]"),
])
def test_record_refuses_what_rosbag2_refuses_with_its_words(tmp_path, capsys, argv, message):
    out = tmp_path / "bag"
    assert main(["bag", "record", "-o", str(out), *argv]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("[ERROR] [ros2bag]: ") and message in err
    assert not out.exists()


def test_record_refuses_an_existing_output_folder(tmp_path, capsys):
    (tmp_path / "taken").mkdir()
    assert main(["bag", "record", "-o", str(tmp_path / "taken"), "-a"]) == 1
    assert capsys.readouterr().err.strip() == f"[ERROR] [ros2bag]: Output folder '{tmp_path / 'taken'}' already exists."


def test_info_topic_names_and_verbose(tmp_path, capsys):
    path = tmp_path / "session"
    make_bag(path, n=20, chunk_every=10)
    assert main(["bag", "info", "-t", str(path)]) == 0
    assert capsys.readouterr().out.splitlines() == ["/chatter", "/jimmy/blob"]
    assert main(["bag", "info", "-v", str(path)]) == 0
    verbose = capsys.readouterr().out.split("\n")
    assert verbose[0] == "" and verbose[1] == "Files:             session.mcap"
    assert verbose[-3:] == ["Service:           0", "Service information: ", ""]  # rosbag2: std::endl after it
    assert main(["bag", "info", str(path)]) == 0
    plain = capsys.readouterr().out.split("\n")
    assert plain[-2:] == ["Service information: ", ""] and "Messages:          20" in plain
    with pytest.raises(SystemExit) as done:
        main(["bag", "info", str(tmp_path / "nowhere")])
    assert done.value.code == 2 and f"Bag path '{tmp_path / 'nowhere'}' does not exist!" in capsys.readouterr().err


def test_list_names_the_plugins_as_ros2_bag_list(capsys):
    assert main(["bag", "list", "storage"]) == 0
    assert capsys.readouterr().out.splitlines() == ["mcap"]
    assert main(["bag", "list", "compressor", "-v"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[:2] == ["available compressor plugins are:", "name: zstd"]
    assert out[3] == "\ttype: rosbags.rosbag2.writer" and out[4] == "\tbase_class: rosbag2_compression::BaseCompressorInterface"
    assert main(["bag", "list", "converter"]) == 0 and capsys.readouterr().out == ""


def test_play_refuses_a_rate_or_delay_that_is_not_one(tmp_path, capsys):
    path = tmp_path / "session"
    make_bag(path, n=4, chunk_every=2)
    for flag, value, message in (("-r", "0", "0 is not in the valid range (> 0.0)"),
                                 ("-d", "-1", "Value -1 is less than zero."),
                                 ("--start-offset", "nan", "Value nan is less than zero.")):
        with pytest.raises(SystemExit):
            main(["bag", "play", str(path), flag, value])
        assert message in capsys.readouterr().err


def test_splitting_by_size_writes_rosbag2s_layout_that_rosbags_reads_whole(tmp_path):
    """-b BYTES: <bag>_0.mcap, <bag>_1.mcap, ... and one metadata.yaml listing them (rosbag2's layout)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    from playmates.bag.recorder import RecordOptions, _Recorded, _SplitWriter
    from playmates.bag.types import message_definition, type_hash

    store = get_typestore(Stores.ROS2_JAZZY)
    String = store.types["std_msgs/msg/String"]
    out = tmp_path / "sized"
    writer = _SplitWriter(out, RecordOptions(topics=("/t",), max_bag_size=4096))
    writer.open()
    rec = _Recorded("/t", "std_msgs/msg/String", None, None, message_definition("std_msgs/msg/String"),
                    type_hash("std_msgs/msg/String"))
    rec.connection = writer.add_connection(rec)
    sent = []
    for i in range(120):
        data = store.serialize_cdr(String(data=f"message {i:03d} " + "x" * 80), "std_msgs/msg/String")
        stamp = 1_700_000_000_000_000_000 + i * 10_000_000
        if writer.due(stamp, len(data)):
            writer.rotate([rec])
        writer.write(rec.connection, stamp, data)
        sent.append((stamp, bytes(data)))
    writer.close()
    files = sorted(p.name for p in out.glob("*.mcap"))
    assert len(files) >= 3 and files[:2] == ["sized_0.mcap", "sized_1.mcap"] and not list(out.glob(".split-*"))
    with AnyReader([out]) as reader:
        got = [(stamp, bytes(raw)) for _c, stamp, raw in reader.messages()]
    assert got == sent
    assert main(["bag", "info", str(out)]) == 0
