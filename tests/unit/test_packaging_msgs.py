"""playmates_msgs generates exactly the messages of msg_defs/, with the dependencies they use.

rosidl and ament_cmake cannot be installed on a pip-only machine, so the CMake test runs the
real ros_ws/src/playmates_msgs/CMakeLists.txt with real CMake against stand-in
``<pkg>Config.cmake`` files that record what rosidl_generate_interfaces() and ament_package()
are given. It proves the glob through the msg -> msg_defs symlink, the dependency list and
the call order; the code rosidl generates from them is only built on a ROS 2 machine
(docs/packaging.md).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

ROOT = Path(__file__).resolve().parents[2]
MSG_DEFS = ROOT / "msg_defs"
MSGS = ROOT / "ros_ws" / "src" / "playmates_msgs"

#: Field types of ROS 2 .msg files that are not messages of a package.
PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
}

STAND_IN = {
    "ament_cmake": """
        set(_PLAYMATES_LOG "${CMAKE_BINARY_DIR}/calls.txt")
        macro(ament_export_dependencies)
          file(APPEND "${_PLAYMATES_LOG}" "ament_export_dependencies;${ARGN}\\n")
        endmacro()
        macro(ament_package)
          file(APPEND "${_PLAYMATES_LOG}" "ament_package\\n")
        endmacro()
    """,
    "rosidl_default_generators": """
        macro(rosidl_generate_interfaces target)
          file(APPEND "${CMAKE_BINARY_DIR}/calls.txt" "rosidl_generate_interfaces;${target};${ARGN}\\n")
        endmacro()
    """,
}


def referenced_packages() -> set[str]:
    """Packages whose messages the .msg files of msg_defs/ use as field types."""
    found = set()
    for path in MSG_DEFS.glob("*.msg"):
        for line in path.read_text().splitlines():
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            field_type = re.sub(r"\[.*\]$", "", line.split()[0])
            if "/" in field_type:
                found.add(field_type.split("/")[0])
            elif field_type not in PRIMITIVES and not re.fullmatch(r"w?string<=\d+", field_type):
                assert (MSG_DEFS / f"{field_type}.msg").is_file(), f"{path.name}: unknown type {field_type}"
    return found


def cmake_dependencies() -> list[str]:
    text = (MSGS / "CMakeLists.txt").read_text()
    match = re.search(r"set\(PLAYMATES_MSGS_DEPENDENCIES ([^)]*)\)", text)
    assert match, "CMakeLists.txt must set PLAYMATES_MSGS_DEPENDENCIES"
    return match.group(1).split()


def run_cmake(source: Path, build: Path) -> subprocess.CompletedProcess[str]:
    prefix = build / "stand-ins"
    for name in {*cmake_dependencies(), *STAND_IN}:
        folder = prefix / "share" / name / "cmake"
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{name}Config.cmake").write_text(STAND_IN.get(name, f"# {name} stand-in\n"))
    cmake = shutil.which("cmake")
    assert cmake, "cmake is needed for this test: apt-get install cmake"
    return subprocess.run(
        [cmake, "-S", str(source), "-B", str(build / "out"), f"-DCMAKE_PREFIX_PATH={prefix}"],
        capture_output=True, text=True, timeout=120,
    )


def test_msg_is_a_relative_symlink_to_msg_defs():
    link = MSGS / "msg"
    assert link.is_symlink(), "ros_ws/src/playmates_msgs/msg must be a symlink (msg_defs is the only source)"
    # Relative, so it holds in any clone and inside the Docker image's copy of the repository.
    assert os.readlink(link) == "../../../msg_defs"
    assert link.resolve() == MSG_DEFS.resolve()


def test_package_xml_and_cmake_depend_on_every_package_the_messages_use():
    pkg = parse_package(MSGS)
    depends = {d.name for d in pkg.build_depends} & {d.name for d in pkg.exec_depends}
    used = referenced_packages()
    assert "std_msgs" in used, "the scan found no std_msgs/Header: it is broken"
    assert used <= depends, f"package.xml lacks <depend> on {sorted(used - depends)}"
    assert used <= set(cmake_dependencies()), f"CMakeLists.txt lacks {sorted(used - set(cmake_dependencies()))}"
    # builtin_interfaces is what Header's stamp is made of; rosidl needs it found directly.
    assert set(cmake_dependencies()) == depends


def test_cmakelists_hands_rosidl_every_message_of_msg_defs(tmp_path):
    done = run_cmake(MSGS, tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    calls = [line.split(";") for line in (tmp_path / "out" / "calls.txt").read_text().splitlines()]
    names = [c[0] for c in calls]
    assert names[-1] == "ament_package" and names.count("rosidl_generate_interfaces") == 1
    assert names.index("rosidl_generate_interfaces") < names.index("ament_package")
    generate = calls[names.index("rosidl_generate_interfaces")]
    assert generate[1] == "playmates_msgs"
    split = generate.index("DEPENDENCIES")
    interfaces, dependencies = generate[2:split], generate[split + 1:]
    assert interfaces == sorted(f"msg/{p.name}" for p in MSG_DEFS.glob("*.msg"))
    assert set(dependencies) == {d.name for d in parse_package(MSGS).build_depends}
    assert ["ament_export_dependencies", "rosidl_default_runtime"] in calls


def test_a_copy_of_the_package_without_msg_defs_fails_with_the_fix(tmp_path):
    # A copy of the folder alone keeps msg as a dangling link: CMake must say what to do.
    copy = tmp_path / "playmates_msgs"
    shutil.copytree(MSGS, copy, symlinks=True)
    done = run_cmake(copy, tmp_path)
    assert done.returncode != 0
    message = " ".join((done.stdout + done.stderr).split())
    assert "no .msg files" in message and "msg_defs" in message and "whole repository" in message


#: rosidl_adapter's (Jazzy) rules for names: rosidl stops the build on any other.
FIELD_NAME = re.compile(r"^(?!.*__)(?!.*_$)[a-z][a-z0-9_]*$")
CONSTANT_NAME = re.compile(r"^[A-Z]([A-Z0-9_]?[A-Z0-9]+)*$")
MESSAGE_NAME = re.compile(r"^[A-Z][A-Za-z0-9]*$")


@pytest.mark.parametrize("path", sorted(MSG_DEFS.glob("*.msg")), ids=lambda p: p.name)
def test_message_names_are_valid_ros_2_interface_names(path):
    assert MESSAGE_NAME.match(path.stem), f"{path.name}: rosidl wants CamelCase message names"
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        field_type, rest = line.split(None, 1)
        if "=" in rest.split()[0] or (len(rest.split()) > 1 and rest.split()[1].startswith("=")):
            name = rest.split("=", 1)[0].strip()
            assert CONSTANT_NAME.match(name), f"{path.name}: constant {name!r} must be UPPER_CASE"
        else:
            name = rest.split()[0]
            assert FIELD_NAME.match(name), f"{path.name}: field {name!r} must be snake_case (no __, no trailing _)"
