"""The topic tools' argument handling and error messages (bad input is refused before joining the graph)."""

from __future__ import annotations

import pytest

from playmates.cli import main


def test_bad_type_and_bad_field_are_named(capsys):
    assert main(["topic", "pub", "-1", "/x", "std_msgs/msg/Nope", "{}"]) == 1
    assert "unknown message type 'std_msgs/msg/Nope'" in capsys.readouterr().err
    assert main(["topic", "pub", "-1", "/x", "geometry_msgs/msg/Twist", "{linear: {q: 1}}"]) == 1
    assert "geometry_msgs/msg/Twist.linear has no field 'q'" in capsys.readouterr().err
    assert main(["topic", "pub", "-1", "/x", "std_msgs/msg/String", "{data: [oops"]) == 1
    assert "not valid YAML" in capsys.readouterr().err


def test_help_answers(capsys):
    with pytest.raises(SystemExit):
        main(["topic", "echo", "--help"])
    out = capsys.readouterr().out
    assert "--once" in out and "--qos-reliability" in out and "Type of the ROS message" in out


# ---------------------------------------------------------------------- the top-level command
def test_help_lists_every_command_with_the_modules_own_help_and_version(capsys):
    from importlib.metadata import version

    from playmates.cli import SUBCOMMANDS, build_parser

    with pytest.raises(SystemExit) as done:
        main(["--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    for _module, name, help_text in SUBCOMMANDS:
        assert name in out and help_text.split()[0] in out
    # The light table says what each module's own parser says.
    full = build_parser()
    actions = next(a for a in full._actions if a.__class__.__name__ == "_SubParsersAction")
    helps = {c.dest: c.help for c in actions._choices_actions}
    assert helps == {name: help_text for _module, name, help_text in SUBCOMMANDS}
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out == f"playmates {version('playmates')}\n"


def test_help_imports_no_subcommand_module():
    import subprocess
    import sys

    code = ("import sys; from playmates.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "heavy = [m for m in ('rclpy', 'scipy', 'cv2', 'sklearn', 'playmates.demo', 'playmates_sim') if m in sys.modules]\n"
            "print('HEAVY', heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "HEAVY []" in out


def test_shell_completion_is_generated_from_the_parser(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--print-completion", "bash"])
    assert done.value.code == 0
    script = capsys.readouterr().out
    assert "complete" in script and "playmates" in script
    for word in ("topic", "echo", "--truncate-length", "bag", "--max-bag-size", "--compression-mode"):
        assert word in script


# ---------------------------------------------------------------------- interface show, as ros2interface's tests
ROS2CLI_TEST_MSGS = {
    "ShortVariedMultiNested.msg": "# A short, varied, and nested type\n"
                                  "ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 1\n"
                                  "# Trailing comment\n",
    "ShortVariedNested.msg": "# A short, varied type\nShortVaried short_varied # Comment - Nesting Level 2: 1 of 1\n"
                             "# Trailing comment\n",
    "ShortVaried.msg": "# A constant\nbool BOOL_CONST=true # Comment - Nesting Level 1: 1 of 2\n\n"
                       "# Bool and array of bools\nbool bool_value\nbool[<=3] bool_values # Comment - Nesting Level 1: 2 of 2\n\n"
                       "# Trailing comment\n",
}


@pytest.fixture()
def test_interfaces(tmp_path, monkeypatch):
    """ros2cli_test_interfaces' three nested messages in an ament prefix of their own."""
    share = tmp_path / "share"
    (share / "ros2cli_test_interfaces" / "msg").mkdir(parents=True)
    index = share / "ament_index" / "resource_index" / "rosidl_interfaces"
    index.mkdir(parents=True)
    for name, text in ROS2CLI_TEST_MSGS.items():
        (share / "ros2cli_test_interfaces" / "msg" / name).write_text(text)
    (index / "ros2cli_test_interfaces").write_text("\n".join(f"msg/{n}" for n in ROS2CLI_TEST_MSGS) + "\n")
    import sys

    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{tmp_path}:{sys.prefix}")


@pytest.mark.parametrize("flags, expected", [
    # ros2interface/test/test_cli.py: test_show_nested_message, ..._with_no_comments, ..._with_all_comments
    ([], ["# A short, varied, and nested type",
          "ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 1",
          "\tShortVaried short_varied", "\t\tbool BOOL_CONST=true", "\t\tbool bool_value",
          "\t\tbool[<=3] bool_values", "# Trailing comment"]),
    (["--no-comments"], ["ShortVariedNested short_varied_nested", "\tShortVaried short_varied",
                         "\t\tbool BOOL_CONST=true", "\t\tbool bool_value", "\t\tbool[<=3] bool_values"]),
    (["--all-comments"], ["# A short, varied, and nested type",
                          "ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 1",
                          "\t# A short, varied type", "\tShortVaried short_varied # Comment - Nesting Level 2: 1 of 1",
                          "\t\t# A constant", "\t\tbool BOOL_CONST=true # Comment - Nesting Level 1: 1 of 2", "",
                          "\t\t# Bool and array of bools", "\t\tbool bool_value",
                          "\t\tbool[<=3] bool_values # Comment - Nesting Level 1: 2 of 2", "", "\t\t# Trailing comment",
                          "\t# Trailing comment", "# Trailing comment"]),
])
def test_interface_show_prints_what_ros2interface_tests_expect(test_interfaces, capsys, flags, expected):
    assert main(["interface", "show", "ros2cli_test_interfaces/msg/ShortVariedMultiNested", *flags]) == 0
    assert capsys.readouterr().out.splitlines() == expected


def test_interface_list_package_packages_and_unknown_names(test_interfaces, capsys):
    assert main(["interface", "package", "ros2cli_test_interfaces"]) == 0
    assert capsys.readouterr().out.splitlines() == [f"ros2cli_test_interfaces/msg/{n[:-4]}" for n in sorted(ROS2CLI_TEST_MSGS)]
    assert main(["interface", "packages", "-m"]) == 0
    packages = capsys.readouterr().out.splitlines()
    assert "ros2cli_test_interfaces" in packages and "std_msgs" in packages and packages == sorted(packages)
    assert main(["interface", "list", "-m"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert listed[0] == "Messages:" and "    std_msgs/msg/String" in listed and "    playmates_msgs/msg/Interaction" in listed
    assert main(["interface", "show", "nope/msg/X"]) == 1
    assert capsys.readouterr().err.strip() == "Unknown package 'nope'"
    assert main(["interface", "show", "std_msgs/String"]) == 1
    assert "Expected three parts separated by '/'" in capsys.readouterr().err


# ---------------------------------------------------------------------- progress bars
def test_progress_bars_stay_out_of_logs():
    """Under pytest stderr is not a terminal: every bar the commands make is disabled (tqdm disable=None)."""
    from playmates.bag.cli import _progress as bag_progress
    from playmates.experiments.runner import _progress as runner_progress

    assert runner_progress(10, "conditions", True).disable is True
    assert runner_progress(10, "conditions", False).disable is True
    assert bag_progress("recorded").disable is True
