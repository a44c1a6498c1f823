"""The colcon workspace ros_ws/ is a proper one: valid package.xml files that declare every
dependency, a console script per node that imports, launch files that compile and name only
declared executables.

Nodes and launch files are written by several people at once, so nothing here lists them: the
node modules are found by scanning playmates_ros/*.py, the executables by asking setuptools
what setup.py declares, and the imports by reading every module with ``ast``.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import os
import re
import subprocess
import sys
import tomllib
from configparser import ConfigParser
from functools import cache
from importlib.metadata import PathDistribution
from pathlib import Path

import pytest
from catkin_pkg.package import InvalidPackage, parse_package

ROOT = Path(__file__).resolve().parents[2]
WS_SRC = ROOT / "ros_ws" / "src"
ROS_PKG = WS_SRC / "playmates_ros"
NODE_DIR = ROS_PKG / "playmates_ros"
LAUNCH_DIR = ROS_PKG / "launch"
DOCKERFILE = ROOT / "docker" / "Dockerfile"

#: Where the first-party Python packages live (for following imports into the core).
FIRST_PARTY = {
    "playmates": ROOT / "src" / "playmates",
    "playmates_ros": NODE_DIR,
    "playmates_sim": ROOT / "sim_bridge" / "playmates_sim",
}

#: Third-party import -> rosdep key. Keys are those of rosdistro's rosdep/python.yaml (and
#: dynamixel_sdk, a ROS package of Jazzy whose ros-jazzy-dynamixel-sdk ships the Python module).
#: "-pip" keys are rosdep's own names for packages Ubuntu does not ship (installed with pip).
ROSDEP_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "sklearn": "python3-sklearn",
    "cv2": "python3-opencv",
    "yaml": "python3-yaml",
    "serial": "python3-serial",
    "dynamixel_sdk": "dynamixel_sdk",
    "sounddevice": "python3-sounddevice-pip",
    "rosbags": "python3-rosbags-pip",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
}

#: ROS 2 Python packages whose rosdep key is their own name.
ROS_PYTHON = {
    "rclpy",
    "rosidl_parser",
    "launch",
    "launch_ros",
    "launch_xml",
    "launch_yaml",
    "ament_index_python",
    "rcl_interfaces",
    "builtin_interfaces",
    "rosgraph_msgs",
}

#: Third-party modules with no rosdep key: docker/Dockerfile installs them with pip.
PIP_ONLY = {"mcap"}

#: The core library and the simulated hardware: installed with pip from the repository root
#: (docker/Dockerfile, docs/packaging.md), so no rosdep key and no exec_depend.
CORE = {"playmates", "playmates_sim"}

INTERFACE_NAME = re.compile(r"^([a-z][a-z0-9_]*)/(msg|srv|action)/[A-Z][A-Za-z0-9]*$")


# --- package.xml -------------------------------------------------------------------------


def package_dirs() -> list[Path]:
    return sorted(p.parent for p in WS_SRC.glob("*/package.xml"))


@cache
def package(path: Path):
    pkg = parse_package(path)
    pkg.evaluate_conditions(os.environ)
    return pkg


def exec_keys(pkg) -> set[str]:
    """Names a package needs at run time (depend and exec_depend both count)."""
    return {d.name for d in pkg.exec_depends if d.evaluated_condition is not False}


def test_the_workspace_has_the_interface_and_the_node_package():
    names = {package(p).name for p in package_dirs()}
    assert {"playmates_msgs", "playmates_ros"} <= names


@pytest.mark.parametrize("path", package_dirs(), ids=lambda p: p.name)
def test_package_xml_is_a_valid_format_3_manifest(path):
    pkg = package(path)
    try:
        pkg.validate()
    except InvalidPackage as exc:  # pragma: no cover - the message is the point
        pytest.fail(f"{path / 'package.xml'}: {exc}")
    assert pkg.package_format == 3
    assert pkg.name == path.name, "a package's folder and <name> must agree (colcon, ament index)"
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert pkg.version == version, f"{pkg.name} is {pkg.version}, pyproject.toml says {version}"
    build_types = {e.tagname: e.content for e in pkg.exports}
    assert build_types.get("build_type") in ("ament_python", "ament_cmake")


def test_node_package_is_ament_python_with_its_index_marker_and_script_dirs():
    pkg = package(ROS_PKG)
    assert {e.tagname: e.content for e in pkg.exports}["build_type"] == "ament_python"
    assert (ROS_PKG / "resource" / "playmates_ros").is_file(), "the ament index marker file"
    cfg = ConfigParser()
    cfg.read(ROS_PKG / "setup.cfg")
    # ros2 run looks for executables in lib/<package>, not bin/.
    assert cfg.get("develop", "script_dir") == "$base/lib/playmates_ros"
    assert cfg.get("install", "install_scripts") == "$base/lib/playmates_ros"


def test_interface_package_is_a_rosidl_interface_package():
    pkg = package(WS_SRC / "playmates_msgs")
    assert {e.tagname: e.content for e in pkg.exports}["build_type"] == "ament_cmake"
    assert [g.name for g in pkg.member_of_groups] == ["rosidl_interface_packages"]
    assert {"ament_cmake", "rosidl_default_generators"} <= {d.name for d in pkg.buildtool_depends}
    assert "rosidl_default_runtime" in exec_keys(pkg)


# --- console scripts -----------------------------------------------------------------------


@cache
def console_scripts() -> dict[str, str]:
    """name -> "module:attr" as setuptools reads setup.py (egg_info, in a scratch folder)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        done = subprocess.run(
            [sys.executable, "setup.py", "-q", "egg_info", "--egg-base", tmp],
            cwd=ROS_PKG, capture_output=True, text=True, timeout=120,
        )
        assert done.returncode == 0, f"setup.py egg_info failed:\n{done.stderr}"
        (info,) = Path(tmp).glob("*.egg-info")
        eps = PathDistribution(info).entry_points
        return {ep.name: ep.value for ep in eps if ep.group == "console_scripts"}


def node_modules() -> list[str]:
    """Modules of playmates_ros that define a top-level ``main``: the nodes."""
    found = []
    for path in sorted(NODE_DIR.glob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        if any(isinstance(n, ast.FunctionDef) and n.name == "main" for n in tree.body):
            found.append(path.stem)
    return found


def test_every_node_module_has_a_console_script():
    undeclared = sorted(set(node_modules()) - set(console_scripts()))
    assert not undeclared, (
        f"playmates_ros/{undeclared[0]}.py defines main() but setup.py has no console script "
        f"for it: add {undeclared} to NODES in ros_ws/src/playmates_ros/setup.py")


@pytest.mark.parametrize("name", sorted(console_scripts()))
def test_console_script_imports_and_its_main_takes_ros_args(name):
    target = console_scripts()[name]
    module_name, _, attr = target.partition(":")
    # ros2 run <pkg> <name> is how people start nodes; the name is the module's.
    assert target == f"playmates_ros.{name}:main"
    module_file = NODE_DIR / f"{name}.py"
    assert module_file.is_file(), (
        f"setup.py declares the node '{name}' but {module_file.relative_to(ROOT)} does not exist: "
        "write it or drop it from NODES")
    module = importlib.import_module(module_name)  # on the pip rclpy
    main = getattr(module, attr, None)
    assert callable(main), f"{module_name} has no callable {attr}"
    params = inspect.signature(main).parameters
    assert "args" in params and params["args"].default is None, (
        f"{module_name}.main must be main(args=None) like every rclpy node (ros2 run passes argv)")


# --- imports declared as dependencies ------------------------------------------------------


def module_file(name: str) -> Path | None:
    """The file a first-party dotted module name loads, or None if it is not first-party."""
    top, *rest = name.split(".")
    base = FIRST_PARTY.get(top)
    if base is None:
        return None
    path = base.joinpath(*rest)
    if (path / "__init__.py").is_file():
        return path / "__init__.py"
    if path.with_suffix(".py").is_file():
        return path.with_suffix(".py")
    return None


def module_name_of(path: Path) -> str:
    for top, base in FIRST_PARTY.items():
        if path.is_relative_to(base):
            parts = [top, *path.relative_to(base).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts.pop()
            return ".".join(parts)
    return path.stem  # a launch file: not importable by name


def imports_of(path: Path) -> set[str]:
    """Every module ``path`` imports anywhere (top level, functions, try blocks), dotted."""
    tree = ast.parse(path.read_text(), str(path))
    me = module_name_of(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1])
                module = f"{base}.{node.module}" if node.module else base
            else:
                module = node.module or ""
            if module == "__future__":
                continue
            found.add(module)
            # "from pkg import sub" may import a submodule.
            for alias in node.names:
                if module_file(f"{module}.{alias.name}") is not None:
                    found.add(f"{module}.{alias.name}")
    return found


def interface_names_in(path: Path) -> set[str]:
    """Interface types a module uses: imported (``from sensor_msgs.msg import Image``) or named
    by string (``get_message("sensor_msgs/msg/Image")``)."""
    tree = ast.parse(path.read_text(), str(path))
    names = {
        n.value for n in ast.walk(tree)
        if isinstance(n, ast.Constant) and isinstance(n.value, str) and INTERFACE_NAME.match(n.value)
    }
    for n in ast.walk(tree):
        if isinstance(n, ast.ImportFrom) and n.module and n.level == 0:
            pkg, _, kind = n.module.partition(".")
            if kind in ("msg", "srv", "action"):
                names |= {f"{pkg}/{kind}/{alias.name}" for alias in n.names}
    return names


def closure(start: list[Path]) -> tuple[dict[str, set[str]], set[str]]:
    """Follow first-party imports from ``start``; return third-party imports (-> importers)
    and the interface packages named in the node package's own modules."""
    third_party: dict[str, set[str]] = {}
    interfaces: set[str] = set()
    seen: set[Path] = set()
    todo = list(start)
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        me = module_name_of(path)
        if path.is_relative_to(NODE_DIR) or path.is_relative_to(LAUNCH_DIR):
            interfaces |= {name.split("/")[0] for name in interface_names_in(path)}
        for name in imports_of(path):
            top = name.split(".")[0]
            if top in sys.stdlib_module_names:
                continue
            if top in FIRST_PARTY:
                # Importing a.b.c runs a/__init__ and a/b/__init__ too.
                parts = name.split(".")
                for i in range(1, len(parts) + 1):
                    target = module_file(".".join(parts[:i]))
                    if target is not None:
                        todo.append(target)
                if top != "playmates_ros":
                    third_party.setdefault(top, set()).add(me)
                continue
            third_party.setdefault(top, set()).add(me)
    return third_party, interfaces


def dockerfile_pip_installs() -> str:
    return DOCKERFILE.read_text() if DOCKERFILE.is_file() else ""


def required_key(module: str) -> str | None:
    if module in ROSDEP_KEYS:
        return ROSDEP_KEYS[module]
    if module in ROS_PYTHON or module.endswith(("_msgs", "_srvs", "_interfaces")):
        return module
    return None


def node_package_sources() -> list[Path]:
    return sorted(NODE_DIR.glob("*.py")) + sorted(LAUNCH_DIR.glob("*.launch.py"))


def test_every_import_of_the_node_package_is_a_declared_dependency():
    third_party, _ = closure(node_package_sources())
    declared = exec_keys(package(ROS_PKG))
    dockerfile = dockerfile_pip_installs()
    problems = []
    for module, importers in sorted(third_party.items()):
        who = ", ".join(sorted(importers))
        if module in CORE:
            # No rosdep key exists for the core: the image pip-installs the repository root.
            if not re.search(r"pip install[^\n]*--no-deps[^\n]*/opt/playmates\b", dockerfile):
                problems.append(f"{module} (imported by {who}) must be pip-installed by docker/Dockerfile")
            continue
        if module in PIP_ONLY:
            if not re.search(rf"pip install[^\n]*\b{module}\b", dockerfile):
                problems.append(f"{module} (imported by {who}) has no rosdep key: docker/Dockerfile "
                                "must pip-install it")
            continue
        key = required_key(module)
        if key is None:
            problems.append(
                f"'{module}' (imported by {who}) has no known rosdep key: add it to ROSDEP_KEYS in "
                "tests/unit/test_packaging.py and as <exec_depend> in playmates_ros/package.xml")
        elif key not in declared:
            problems.append(f"{module} (imported by {who}) needs <exec_depend>{key}</exec_depend> "
                            "in ros_ws/src/playmates_ros/package.xml")
    assert not problems, "\n".join(problems)


def test_every_message_package_named_by_the_nodes_is_an_exec_depend():
    _, interfaces = closure(node_package_sources())
    declared = exec_keys(package(ROS_PKG))
    # The node package always talks in the project's own messages.
    assert "playmates_msgs" in declared
    missing = sorted(interfaces - declared)
    assert not missing, (
        f"the nodes use interfaces of {missing} (imports or get_message strings) but "
        f"ros_ws/src/playmates_ros/package.xml does not <exec_depend> on them")


def interface_names(paths: list[Path]) -> dict[str, set[str]]:
    found: dict[str, set[str]] = {}
    for path in paths:
        for name in interface_names_in(path):
            found.setdefault(name, set()).add(path.relative_to(ROOT).as_posix())
    return found


def test_every_playmates_msgs_type_named_anywhere_is_generated_from_msg_defs():
    # playmates_msgs.msg holds only what rosidl generated from msg_defs/; a name without its
    # .msg file fails at import (or in get_message) even if nothing else notices.
    sources = [*NODE_DIR.glob("*.py"), *(ROOT / "sim_bridge").rglob("*.py"), *(ROOT / "src").rglob("*.py")]
    missing = {name: sorted(where) for name, where in interface_names(sources).items()
               if name.startswith("playmates_msgs/msg/")
               and not (ROOT / "msg_defs" / f"{name.rsplit('/', 1)[1]}.msg").is_file()}
    assert not missing, f"no msg_defs/<Name>.msg for {missing}"


def test_the_simulated_hardware_finds_its_message_packages_in_the_image():
    # The image's sim service runs playmates_sim on rclpy: the packages of the types it names must
    # come in through the workspace's manifests (rosdep installs only what they declare).
    available = exec_keys(package(ROS_PKG)) | exec_keys(package(WS_SRC / "playmates_msgs")) | {"playmates_msgs"}
    named = {name.split("/")[0] for name in interface_names(sorted((ROOT / "sim_bridge").rglob("*.py")))}
    assert "rosgraph_msgs" in named, "the scan found no /clock type in sim_bridge: it is broken"
    assert named <= available, f"sim_bridge uses {sorted(named - available)}: add them to playmates_ros/package.xml"


def test_the_import_scan_sees_the_message_imports_of_the_nodes():
    # The nodes import their messages as modules; the scan must see them, or the checks above pass vacuously.
    found = interface_names_in(NODE_DIR / "behaviour.py")
    assert {"playmates_msgs/msg/Interaction", "geometry_msgs/msg/Twist", "nav_msgs/msg/Odometry"} <= found
    third_party, interfaces = closure([NODE_DIR / "behaviour.py"])
    assert {"rclpy", "nav_msgs", "playmates_msgs"} <= set(third_party)
    assert "cyclonedds" not in third_party


# --- launch files -------------------------------------------------------------------------


def launch_files() -> list[Path]:
    return sorted(LAUNCH_DIR.glob("*.launch.py"))


def test_launch_files_exist():
    assert launch_files(), f"no launch files in {LAUNCH_DIR.relative_to(ROOT)}"


@pytest.mark.parametrize("path", launch_files(), ids=lambda p: p.name)
def test_launch_file_compiles_and_names_only_declared_executables(path):
    source = path.read_text()
    tree = ast.parse(source, str(path))
    compile(tree, str(path), "exec")
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions, f"{path.name}: ros2 launch calls generate_launch_description()"
    scripts = set(console_scripts())
    workspace = {package(p).name for p in package_dirs()}
    for call in (n for n in ast.walk(tree) if isinstance(n, ast.Call)):
        kwargs = {k.arg: k.value for k in call.keywords if k.arg}
        pkg = kwargs.get("package")
        exe = kwargs.get("executable")
        if isinstance(pkg, ast.Constant) and pkg.value == "playmates_ros" and isinstance(exe, ast.Constant):
            assert exe.value in scripts, f"{path.name} launches '{exe.value}', which setup.py does not declare"
        if isinstance(pkg, ast.Constant) and isinstance(pkg.value, str):
            assert pkg.value in workspace or pkg.value in exec_keys(package(ROS_PKG)), (
                f"{path.name} uses package '{pkg.value}': add it to playmates_ros/package.xml")


def graph_files() -> list[Path]:
    """Graph descriptions that ros2 launch (graph.launch.py) can be given: installed ones and examples."""
    return (sorted((ROS_PKG / "graphs").rglob("*.yaml"))
            + sorted((ROOT / "src/playmates/launch/examples").glob("*.yaml"))
            + sorted(p for p in (ROOT / "docker").glob("*.yaml") if p.name != "compose.yaml"))


def graph_executables(entries: list, package_name: str = "playmates_ros") -> list[tuple[str, str]]:
    """(package, executable) of every node entry, through groups, before any substitution."""
    found = []
    for entry in entries:
        if "nodes" in entry:
            found += graph_executables(entry["nodes"], package_name)
        elif "executable" in entry:
            found.append((str(entry.get("package", package_name)), str(entry["executable"])))
    return found


@pytest.mark.parametrize("path", [p for p in graph_files() if not p.name.endswith(".params.yaml")],
                         ids=lambda p: p.relative_to(ROOT).as_posix())
def test_graph_starts_only_declared_executables(path):
    from playmates.launch.graph import read_graph

    scripts = set(console_scripts())
    for package_name, executable in graph_executables(read_graph(path).entries):
        if package_name == "playmates_ros":
            assert executable in scripts, (
                f"{path.name} starts '{executable}', which ros2 run playmates_ros would not find "
                "(not a console script of setup.py)")
        else:
            assert package_name in exec_keys(package(ROS_PKG)), (
                f"{path.name} starts a node of '{package_name}': add it to playmates_ros/package.xml")


@pytest.mark.parametrize("path", launch_files(), ids=lambda p: p.name)
def test_launch_file_first_party_imports_import_here(path):
    # launch and launch_ros do not exist off ROS 2; everything else a launch file imports does,
    # so import it for real: a typo in a module or name fails here rather than on a robot.
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] in FIRST_PARTY:
            module = importlib.import_module(node.module)
            for alias in node.names:
                assert hasattr(module, alias.name) or module_file(f"{node.module}.{alias.name}"), (
                    f"{path.name}: {node.module} has no {alias.name}")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in FIRST_PARTY:
                    importlib.import_module(alias.name)
