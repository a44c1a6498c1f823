"""ament_python build of the playmates nodes: ``colcon build`` then ``ros2 run playmates_ros <node>``.

On pip-only machines the same package is installed by the repository's pyproject.toml instead;
this file is what colcon (and so the robots and the Docker image) use.
"""

from __future__ import annotations

import os
from pathlib import Path

from setuptools import find_packages, setup

package_name = "playmates_ros"

#: One executable per node of the robot graph (DESIGN.md): ``ros2 run playmates_ros <name>``
#: runs ``playmates_ros/<name>.py``'s ``main``. tests/unit/test_packaging.py checks that each
#: name has its module and that every module with a ``main`` is listed here.
NODES = (
    "camera",
    "microphone",
    "blob_detector",
    "sound_detector",
    "dynamixel",
    "behaviour",
    "partner_relay",
    "learner",
    "container",
)

HERE = Path(__file__).resolve().parent


def share_tree(source: Path, target: str) -> list[tuple[str, list[str]]]:
    """data_files entries that install every file under ``source`` into share/<pkg>/<target>/.

    setuptools installs data_files one directory at a time, so the tree is walked here to keep
    sub-folders (graphs/sim/..., config/jimmy/...); a missing folder installs nothing. Paths are
    relative to this folder, as colcon and setuptools require.
    """
    entries: list[tuple[str, list[str]]] = []
    if not source.is_dir():
        return entries
    # followlinks and the lexical relpath: hw is a symlink, and its files must keep its name.
    for folder, dirs, files in os.walk(source, followlinks=True):
        dirs[:] = sorted(d for d in dirs if not d.startswith((".", "__pycache__")))
        wanted = sorted(f for f in files if not f.startswith(".") and not f.endswith((".pyc", "~")))
        if not wanted:
            continue
        rel = os.path.relpath(folder, source)
        destination = (Path("share") / package_name / target / rel).as_posix()  # pathlib drops "."
        sources = [os.path.relpath(os.path.join(folder, f), HERE) for f in wanted]
        entries.append((destination, sources))
    return entries


data_files = [
    ("share/ament_index/resource_index/packages", [f"resource/{package_name}"]),
    (f"share/{package_name}", ["package.xml"]),
    *share_tree(HERE / "launch", "launch"),
    *share_tree(HERE / "graphs", "graphs"),
    *share_tree(HERE / "config", "config"),
    # hw/ (servo ids, poses, colour templates, playground layout) is the repository's; the hw
    # symlink brings it in, so an installed workspace finds it without the clone.
    *share_tree(HERE / "hw", "hw"),
]

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(include=[package_name, f"{package_name}.*"]),
    data_files=data_files,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="playmates maintainers",
    maintainer_email="maintainers@playmates.example.org",
    description="The ROS 2 nodes of playmates (Jimmy and Jenny), thin wrappers around the core library",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [f"{name} = {package_name}.{name}:main" for name in NODES],
    },
)
