"""ROS 2 command-line conventions parsed like rcl, with errors that name the fix."""

from __future__ import annotations

import pytest

from playmates.runtime.arguments import ArgumentError, load_params_file, parse, remove_ros_args


def test_sections_values_remaps_and_levels():
    args = parse(["prog", "--verbose", "--ros-args", "-p", "a:=1", "-p", "b:=[1.0, 2.0]", "-p", "c:='007'",
                  "--param", "n:d:=true", "-r", "x:=y", "-r", "n:__node:=m", "-r", "__ns:=jimmy",
                  "--log-level", "debug", "--log-level", "jimmy.cam:=warn", "--", "--after"])
    assert args.unparsed == ["prog", "--verbose", "--after"]
    assert args.parameters_for("/n", "n") == {"a": 1, "b": [1.0, 2.0], "c": "007", "d": True}
    assert args.parameters_for("/other", "other") == {"a": 1, "b": [1.0, 2.0], "c": "007"}
    assert args.node_name("n") == "m" and args.node_name("k") is None
    assert args.namespace("n") == "/jimmy"
    assert args.default_log_level == 10 and args.log_levels == {"jimmy.cam": 30}
    assert remove_ros_args(["p", "--ros-args", "-p", "a:=1", "--", "x"]) == ["p", "x"]


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--ros-args", "-p", "rate"], ["missing ':='"]),
        (["--ros-args", "-p"], ["needs a value"]),
        (["--ros-args", "--bogus"], ["unknown ROS arguments", "--bogus"]),
        (["--ros-args", "--log-level", "loud"], ["unknown log level"]),
        (["--ros-args", "-p", "m:={a: 1}"], ["mapping"]),
    ],
)
def test_bad_arguments_are_named(argv, words):
    with pytest.raises(ArgumentError) as err:
        parse(argv)
    for w in words:
        assert w in str(err.value)


def test_params_file_sections_and_wildcards(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("/**:\n  ros__parameters:\n    a: 1\n/jimmy/*:\n  ros__parameters:\n    b: 2\n"
                 "camera:\n  ros__parameters:\n    c: {d: 3}\n/jenny:\n  camera:\n    ros__parameters:\n      e: 4\n")
    args = parse(["--ros-args", "--params-file", str(f)])
    assert args.parameters_for("/jimmy/camera", "camera") == {"a": 1, "b": 2}
    assert args.parameters_for("/camera", "camera") == {"a": 1, "c.d": 3}
    assert args.parameters_for("/jenny/camera", "camera") == {"a": 1, "e": 4}


def test_own_section_beats_wildcards_wherever_it_is_and_later_arguments_win(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("camera:\n  ros__parameters:\n    rate: 5.0\n/**:\n  ros__parameters:\n    rate: 1.0\n    gain: 2.0\n")
    g = tmp_path / "q.yaml"
    g.write_text("/**:\n  ros__parameters:\n    gain: 3.0\n")
    args = parse(["--ros-args", "-p", "rate:=9.0", "--params-file", str(f), "--params-file", str(g)])
    assert args.parameters_for("/camera", "camera") == {"rate": 5.0, "gain": 3.0}
    assert parse(["--ros-args", "--params-file", str(f), "-p", "rate:=9.0"]).parameters_for("/camera", "camera")["rate"] == 9.0


def test_bad_params_files_name_the_file(tmp_path):
    with pytest.raises(ArgumentError, match="cannot read parameter file .*nope.yaml"):
        load_params_file(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("node:\n  ros__parameters:\n    a: [1\n")
    with pytest.raises(ArgumentError, match="bad.yaml is not valid YAML"):
        load_params_file(bad)
    flat = tmp_path / "flat.yaml"
    flat.write_text("rate: 3\n")
    with pytest.raises(ArgumentError, match="not a node"):
        load_params_file(flat)
    empty_value = tmp_path / "empty.yaml"
    empty_value.write_text("node:\n  ros__parameters:\n    a:\n")
    with pytest.raises(ArgumentError, match="'a' in .*empty.yaml has no value"):
        load_params_file(empty_value)
