"""colcon builds the node package into an install space, and a node runs from it over DDS.

This is what a robot does (``colcon build`` then ``ros2 run playmates_ros <node>``), with
colcon and rclpy from PyPI. playmates_msgs (ament_cmake/rosidl) is already built into the
environment by scripts/bootstrap.sh the same way (scripts/build_interfaces.py), so only the
ament_python package is built here (docs/packaging.md).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from support.processes import Process, TopicListener, TopicPublisher

ROOT = Path(__file__).resolve().parents[2]
ROS_PKG = ROOT / "ros_ws" / "src" / "playmates_ros"
PY = f"python{sys.version_info.major}.{sys.version_info.minor}"


def records_qos():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def colcon() -> str:
    path = Path(sys.executable).parent / "colcon"
    assert path.is_file(), "colcon is missing: pip install colcon-core colcon-ros colcon-python-setup-py"
    return str(path)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory) -> Path:
    """Build playmates_ros with colcon into <tmp>/install (build and log beside it)."""
    base = tmp_path_factory.mktemp("colcon")
    done = subprocess.run(
        [colcon(), "--log-base", str(base / "log"), "build",
         "--build-base", str(base / "build"), "--install-base", str(base / "install"),
         # Only the ament_python package: --base-paths last, it takes several values.
         "--base-paths", str(ROS_PKG)],
        cwd=base, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, f"colcon build failed:\n{done.stdout[-4000:]}\n{done.stderr[-4000:]}"
    assert "Finished <<< playmates_ros" in done.stdout
    return base / "install"


def sourced(install: Path, *command: str) -> list[str]:
    """``command`` run in the environment of install/local_setup.sh, as a user would."""
    return ["sh", "-c", f'. "{install}/local_setup.sh" && exec "$@"', "sh", *command]


def declared_nodes(install: Path) -> list[str]:
    (info,) = (install / "playmates_ros" / "lib" / PY / "site-packages").glob("playmates_ros-*.egg-info")
    from importlib.metadata import PathDistribution

    return sorted(ep.name for ep in PathDistribution(info).entry_points if ep.group == "console_scripts")


def source_files(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts and not p.name.startswith("."))


def test_install_space_has_the_ament_layout(workspace):
    pkg = workspace / "playmates_ros"
    # ros2 pkg/launch/run find a package through this marker and its share/ folder.
    assert (pkg / "share/ament_index/resource_index/packages/playmates_ros").is_file()
    assert (pkg / "share/playmates_ros/package.xml").read_text() == (ROS_PKG / "package.xml").read_text()
    for folder, source in (("launch", ROS_PKG / "launch"), ("graphs", ROS_PKG / "graphs"),
                           ("config", ROS_PKG / "config"), ("hw", ROOT / "hw")):
        installed = pkg / "share/playmates_ros" / folder
        assert source_files(installed) == source_files(source), f"share/playmates_ros/{folder} != {source}"
    assert "graph.launch.py" in source_files(pkg / "share/playmates_ros/launch")
    modules = sorted(p.name for p in (ROS_PKG / "playmates_ros").glob("*.py"))
    installed = sorted(p.name for p in (pkg / "lib" / PY / "site-packages/playmates_ros").glob("*.py"))
    assert installed == modules


def test_symlink_install_links_resolve(tmp_path):
    # --symlink-install (docs/packaging.md, on a robot) links every installed file back to the
    # sources; a link built from a path relative to the wrong folder would dangle.
    done = subprocess.run(
        [colcon(), "--log-base", str(tmp_path / "log"), "build", "--symlink-install",
         "--build-base", str(tmp_path / "build"), "--install-base", str(tmp_path / "install"),
         "--base-paths", str(ROS_PKG)],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-4000:]
    share = tmp_path / "install/playmates_ros/share/playmates_ros"
    links = [p for p in share.rglob("*") if p.is_symlink()]
    assert links, "--symlink-install made no links"
    dangling = [str(p.relative_to(share)) for p in links if not p.exists()]
    assert not dangling, f"dangling links in share/playmates_ros: {dangling}"
    assert (share / "hw/jimmy.yaml").resolve() == (ROOT / "hw/jimmy.yaml").resolve()
    assert (share / "launch/graph.launch.py").resolve() == (ROS_PKG / "launch/graph.launch.py").resolve()


def test_every_node_is_an_executable_where_ros2_run_looks(workspace):
    nodes = declared_nodes(workspace)
    assert nodes, "no console scripts were installed"
    for name in nodes:
        exe = workspace / "playmates_ros/lib/playmates_ros" / name
        assert exe.is_file() and os.access(exe, os.X_OK), f"ros2 run playmates_ros {name} would not find {exe}"
        shebang = exe.read_text().splitlines()[0]
        assert shebang.startswith("#!") and "python" in shebang, f"{exe}: {shebang}"


def test_the_sourced_environment_imports_the_installed_package(workspace):
    done = subprocess.run(
        sourced(workspace, sys.executable, "-c",
                "import os, playmates_ros.spin as r; print(r.__file__); print(os.environ['AMENT_PREFIX_PATH'])"),
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 0, done.stderr
    module, prefixes = done.stdout.split()
    assert Path(module).is_relative_to(workspace), f"imported {module}, not the install space's copy"
    assert str(workspace / "playmates_ros") in prefixes.split(":")


def test_an_installed_node_runs_and_relays_a_partner_record(workspace):
    # partner_relay, started from the install space as `ros2 run` would, relays one of Jenny's
    # interaction records onto Jimmy's partner/observation and stops cleanly on Ctrl-C.
    from playmates.tools.interfaces import get_message

    Interaction = get_message("playmates_msgs/msg/Interaction")
    KeyValue = get_message("diagnostic_msgs/msg/KeyValue")
    exe = workspace / "playmates_ros/lib/playmates_ros/partner_relay"
    argv = sourced(workspace, str(exe), "--ros-args", "-r", "__ns:=/jimmy", "-p", "partner:=jenny")
    with Process(argv, name="partner_relay (installed)") as relay:
        with TopicListener("/jimmy/partner/observation", "playmates_msgs/msg/Interaction", qos=records_qos()) as seen, \
                TopicPublisher("/jenny/interactions", "playmates_msgs/msg/Interaction", qos=records_qos()) as jenny:
            jenny.wait_for_subscribers(1, timeout=30)  # the relay is up and listening to Jenny
            seen.wait_for_publishers(1, timeout=30)
            sent = Interaction(
                robot="jenny", sequence=1, object_id="small-green",
                context=[KeyValue(key="colour", value="green"), KeyValue(key="size", value="small")],
                action_type="poke",
                parameters=[KeyValue(key="speed", value="fast"), KeyValue(key="distance", value="close")],
                sound=True, sound_level=-18.0, strategy="emulation", demonstration="goal",
            )
            jenny.publish(sent)
            (got,) = seen.wait_for(1, timeout=15)
        code = relay.stop()
    assert (got.robot, got.sequence, got.object_id, got.action_type) == ("jenny", 1, "small-green", "poke")
    assert {kv.key: kv.value for kv in got.parameters} == {"speed": "fast", "distance": "close"}
    assert got.sound and math.isclose(got.sound_level, -18.0)
    assert code == 0, relay.output
