"""Bad configuration files of every kind: a clear error naming the file and the key, never a traceback.

For each kind (hw robot YAML, colours, camera, audio, playground layout as the behaviour and as
the world read it, world settings and fault files) the real file is mutated: each value in turn
becomes text, nan, inf, -1, 10^12, a list, a mapping, null or true, each key is deleted, an
unknown key is added, and the file is replaced by invalid YAML, a list, a scalar, nothing or
binary bytes. Every load must either succeed or raise the package's error (a PlaymatesError);
nan, inf and unknown keys must not pass silently where the loader reads numbers and keys. Then
one test per reported case checks the exact message.
"""

from __future__ import annotations

import copy
import math
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from playmates.behaviour import BehaviourError
from playmates.behaviour.places import load_playground
from playmates.dynamixel import DynamixelError, load_robot
from playmates.errors import PlaymatesError
from playmates.launch.errors import LaunchError
from playmates.launch.graph import load_graph
from playmates.perception import PerceptionError
from playmates.perception.camera import load_camera
from playmates.perception.sound import SoundSettings, load_audio_config
from playmates.perception.templates import load_templates
from playmates_sim import SimError
from playmates_sim.faults import FaultSchedule
from playmates_sim.layout import load_layout
from playmates_sim.settings import load_setting

ROOT = Path(__file__).resolve().parents[2]
HW = ROOT / "hw"
WORLDS = ROOT / "sim_bridge" / "worlds"
BAD_VALUES: list[Any] = ["abc", math.nan, math.inf, -1, 10**12, [], {}, None, True]
RAW_FILES: list[tuple[str, bytes]] = [("invalid YAML", b"a: [b\n"), ("a list", b"- 1\n- 2\n"), ("a scalar", b"42\n"),
                                      ("empty", b""), ("binary", b"\x00\xff\xfe garbage")]

#: kind -> (the real file, its loader, whether nan/inf/unknown keys must be refused everywhere)
KINDS: dict[str, tuple[Path, Callable[[Path], Any], bool]] = {
    "hw robot YAML": (HW / "jimmy.yaml", load_robot, False),
    "colours": (HW / "colours.yaml", load_templates, False),
    "camera": (HW / "camera.yaml", load_camera, True),
    "audio": (HW / "audio.yaml", load_audio_config, True),
    "playground layout (behaviour)": (HW / "playground.yaml", load_playground, False),
    "playground layout (world)": (HW / "playground.yaml", load_layout, True),
    "world setting": (WORLDS / "act50-obj50.yaml", load_setting, False),
    "world faults": (WORLDS / "faults-servos.yaml", FaultSchedule.load, False),
}


def _leaves(node: Any, path: tuple = ()) -> Iterator[tuple]:
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _leaves(value, path + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _leaves(value, path + (i,))
    if path:
        yield path


def mutations(base: Any) -> list[tuple[str, Any, str]]:
    """(label, mutated data, what it is) for every leaf and bad value, deletion and unknown key."""
    out = []
    for path in _leaves(base):
        label = ".".join(map(str, path))
        for value in [*BAD_VALUES, "<delete>", "<unknown key>"]:
            data = copy.deepcopy(base)
            node = data
            for p in path[:-1]:
                node = node[p]
            if value == "<delete>":
                del node[path[-1]]
            elif value == "<unknown key>":
                if not isinstance(node, dict):
                    continue
                node["no_such_key"] = 1
            else:
                node[path[-1]] = value
            kind = "unknown" if value == "<unknown key>" else (
                "non-finite" if isinstance(value, float) and not math.isfinite(value) else "other")
            out.append((f"{label} = {value!r}", data, kind))
    return out


def load_mutation(tmp: Path, loader: Callable[[Path], Any], data: Any, label: str, strict: bool, kind: str) -> None:
    path = tmp / "file.yaml"
    path.write_text(yaml.safe_dump(data))
    try:
        loader(path)
    except PlaymatesError:
        return
    except Exception as exc:  # noqa: BLE001 - the point: no other exception may escape
        pytest.fail(f"{label}: {type(exc).__name__}: {exc} (a traceback, not a clear error)")
    if strict and kind in ("unknown", "non-finite"):
        pytest.fail(f"{label}: accepted silently")


@pytest.mark.parametrize("kind", [k for k in KINDS if k not in ("hw robot YAML", "colours")])
def test_no_mutation_of_a_config_file_ends_in_a_traceback(kind, tmp_path):
    source, loader, strict = KINDS[kind]
    for _name, raw in RAW_FILES:
        path = tmp_path / "raw.yaml"
        path.write_bytes(raw)
        with pytest.raises(PlaymatesError):
            loader(path)
    for label, data, what in mutations(yaml.safe_load(source.read_text())):
        load_mutation(tmp_path, loader, data, label, strict, what)


# The robot description validates slowly (every motion is planned) and a graph resolves every
# path, so their ~2000 and ~1500 mutations are sampled, the colours file's ~1000 with them.
GRAPH = ROOT / "ros_ws" / "src" / "playmates_ros" / "graphs" / "sim.yaml"
SAMPLED = ([(load_robot, m) for m in mutations(yaml.safe_load((HW / "jimmy.yaml").read_text()))]
           + [(load_templates, m) for m in mutations(yaml.safe_load((HW / "colours.yaml").read_text()))]
           + [(load_graph, m) for m in mutations(yaml.safe_load(GRAPH.read_text()))])


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(SAMPLED))
def test_no_mutation_of_a_robot_colours_or_graph_file_ends_in_a_traceback(tmp_path_factory, case):
    loader, (label, data, what) = case
    load_mutation(tmp_path_factory.mktemp("m"), loader, data, label, strict=False, kind=what)


def test_raw_garbage_robot_and_colours_files_are_clear_errors(tmp_path):
    for loader in (load_robot, load_templates):
        for _name, raw in RAW_FILES:
            path = tmp_path / "raw.yaml"
            path.write_bytes(raw)
            with pytest.raises(PlaymatesError, match="raw.yaml"):
                loader(path)


def write(tmp_path: Path, source: Path, change: Callable[[dict], None], name: str = "file.yaml") -> Path:
    data = yaml.safe_load(source.read_text())
    change(data)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


# ---- hw robot YAML (issue 13 item 9) ------------------------------------------------------


def test_robot_offset_nan_radius_inf_and_unknown_keys_are_refused_naming_file_and_key(tmp_path):
    def change(data):
        data["joints"][0]["offset"] = math.nan
        data["wheels"]["radius"] = math.inf
        data["bus"]["baud"] = 57600          # a typo of baudrate
        data["joints"][2]["limit"] = 1.0
        data["geometry"]["arms"]["left"]["wrist"] = "x"
    path = write(tmp_path, HW / "jimmy.yaml", change, "jimmy.yaml")
    with pytest.raises(DynamixelError) as refused:
        load_robot(path)
    text = str(refused.value)
    assert str(path) in text
    for expected in ("joints[0].offset: nan is not a finite number", "wheels.radius: inf is not a finite number",
                     "bus.baud: unknown key (known here: baudrate, latency_ms, port,",
                     "joints[2].limit: unknown key", "geometry.arms.left.wrist: unknown key"):
        assert expected in text, expected


def test_robot_servo_defaults_and_faults_of_the_wrong_type_are_named(tmp_path):
    def change(data):
        data["servo_defaults"]["punch"] = "abc"
        data["faults"]["cooldown"] = "soon"
        data["faults"]["max_recoveries"] = -2
        data["actions"]["poke"]["arm"] = ["right"]
    path = write(tmp_path, HW / "jimmy.yaml", change, "jimmy.yaml")
    with pytest.raises(DynamixelError) as refused:
        load_robot(path)
    text = str(refused.value)
    for expected in ("servo_defaults.punch: 'abc' is not a int", "faults.cooldown: 'soon' is not a int or float",
                     "faults.max_recoveries: -2 must be at least 0", "actions.poke.arm: ['right'] must be an arm"):
        assert expected in text, expected


def test_both_robots_shipped_pass():
    assert {load_robot(r).name for r in ("jimmy", "jenny")} == {"jimmy", "jenny"}


# ---- colours ------------------------------------------------------------------------------


def test_colours_unknown_key_and_bad_display_are_named(tmp_path):
    path = write(tmp_path, HW / "colours.yaml", lambda d: d.update(colors=d["colours"]), "colours.yaml")
    with pytest.raises(PerceptionError, match=r"colours.yaml: unknown key\(s\) colors; a colours file has space"):
        load_templates(path)
    path = write(tmp_path, HW / "colours.yaml", lambda d: d["colours"]["pink"].update(display=[math.nan, 0, 0]))
    with pytest.raises(PerceptionError, match=r"colour 'pink': display must be \[b, g, r\], each 0\.\.255"):
        load_templates(path)


# ---- camera -------------------------------------------------------------------------------


def test_camera_unknown_key_and_malformed_fields_are_named(tmp_path):
    path = write(tmp_path, HW / "camera.yaml", lambda d: d["camera"].update(fov=60))
    with pytest.raises(PerceptionError, match=r"file.yaml: unknown key 'camera.fov'; known here: resolution"):
        load_camera(path)
    path = write(tmp_path, HW / "camera.yaml", lambda d: d["camera"]["resolution"].update(width="wide"))
    with pytest.raises(PerceptionError, match=r"camera.resolution.width must be a positive whole number"):
        load_camera(path)
    path = write(tmp_path, HW / "camera.yaml", lambda d: d["neck"].update(limits=["low", 1.0]))
    with pytest.raises(PerceptionError, match=r"neck.limits\[0\] must be a finite number, got 'low'"):
        load_camera(path)
    path = write(tmp_path, HW / "camera.yaml", lambda d: d["camera"].update(distortion=None))
    with pytest.raises(PerceptionError, match=r"camera.distortion must be a list"):
        load_camera(path)


# ---- audio (issue 13 item 9) ----------------------------------------------------------------


def test_audio_file_without_a_detector_section_is_refused_not_defaulted(tmp_path):
    path = write(tmp_path, HW / "audio.yaml", lambda d: d.pop("detector"), "audio.yaml")
    with pytest.raises(PerceptionError, match=r"audio.yaml: no detector: section, so the sound detector's "
                                              r"thresholds are unset; copy the detector: section of hw/audio.yaml"):
        load_audio_config(path)
    mic, _ = load_audio_config(path, detector_required=False)  # the microphone needs only its own section
    assert mic["sample_rate"] == 16000
    path = write(tmp_path, HW / "audio.yaml", lambda d: d.update(detector={}), "audio.yaml")
    assert load_audio_config(path)[1] == SoundSettings()  # the defaults, asked for explicitly


def test_audio_unknown_sections_and_bad_microphone_values_are_named(tmp_path):
    path = write(tmp_path, HW / "audio.yaml", lambda d: d.update(detecter=d["detector"]), "audio.yaml")
    with pytest.raises(PerceptionError,
                       match=r"unknown section\(s\) detecter; an audio settings file has microphone and detector"):
        load_audio_config(path)
    path = write(tmp_path, HW / "audio.yaml", lambda d: d["microphone"].update(channels=math.nan), "audio.yaml")
    with pytest.raises(PerceptionError, match=r"microphone.channels must be a whole number >= 1, got nan"):
        load_audio_config(path)
    path = write(tmp_path, HW / "audio.yaml", lambda d: d["detector"].update(band=["low", "high"]), "audio.yaml")
    with pytest.raises(PerceptionError, match=r"detector.band must be \[low, high\] in Hz"):
        load_audio_config(path)
    path = write(tmp_path, HW / "audio.yaml", lambda d: d["detector"].update(min_level_dbfs=math.nan), "audio.yaml")
    with pytest.raises(PerceptionError, match=r"min_level_dbfs=nan must be a finite number"):
        load_audio_config(path)


# ---- playground layout -------------------------------------------------------------------


def test_playground_unknown_keys_and_a_non_text_id_are_named(tmp_path):
    path = write(tmp_path, HW / "playground.yaml", lambda d: d["objects"][0].update(colour_name="green"))
    with pytest.raises(BehaviourError, match=r"objects\[0\] has unknown key\(s\) colour_name; an object has id"):
        load_playground(path)
    with pytest.raises(SimError, match=r"objects\[0\] has unknown keys \['colour_name'\]"):
        load_layout(path)
    path = write(tmp_path, HW / "playground.yaml", lambda d: d["objects"][1].update(id=math.nan))
    with pytest.raises(BehaviourError, match=r"objects\[1\]\.id must be text, got nan"):
        load_playground(path)
    path = write(tmp_path, HW / "playground.yaml", lambda d: d["robots"]["jimmy"].update(heading=0.0))
    with pytest.raises(BehaviourError, match=r"robots.jimmy has unknown key\(s\) heading"):
        load_playground(path)
    with pytest.raises(SimError, match=r"robots.jimmy has unknown keys \['heading'\]"):
        load_layout(path)


# ---- world settings and fault files ------------------------------------------------------


def test_world_setting_and_fault_file_mistakes_are_named(tmp_path):
    path = write(tmp_path, WORLDS / "act50-obj50.yaml", lambda d: d.update(layout=3))
    with pytest.raises(SimError, match=r"'layout' must name a layout file, got 3"):
        load_setting(path)
    path = write(tmp_path, WORLDS / "act50-obj50.yaml", lambda d: d.update(sound_maker={"size": "small"}))
    with pytest.raises(SimError, match=r"unknown keys \['sound_maker'\]"):
        load_setting(path)
    path = write(tmp_path, WORLDS / "faults-servos.yaml", lambda d: d["faults"].append("overload"))
    with pytest.raises(SimError, match=r"faults\[\d+\] must be a mapping with kind, robot, at"):
        FaultSchedule.load(path)
    path = write(tmp_path, WORLDS / "faults-servos.yaml", lambda d: d["faults"][0].update(at=math.nan))
    with pytest.raises(SimError, match=r"faults\[0\]\.at must be a finite number, got nan"):
        FaultSchedule.load(path)


# ---- graph descriptions (parse errors; the launch code is not changed here) ---------------


@pytest.mark.parametrize(("name", "raw"), RAW_FILES)
def test_a_graph_file_that_does_not_parse_is_a_clear_error(tmp_path, name, raw):
    path = tmp_path / "graph.yaml"
    path.write_bytes(raw)
    with pytest.raises(LaunchError, match="graph.yaml"):
        load_graph(path)


# ---- the experiment CLI writes into --out: checked before computing (issue 13 item 11) --------


def test_experiment_into_a_read_only_folder_fails_before_computing():
    import os
    import shutil
    import tempfile

    base = Path(tempfile.mkdtemp(prefix="playmates-ro-"))  # under /tmp, reachable by any user
    try:
        base.chmod(0o755)
        out = base / "results"
        out.mkdir()
        out.chmod(0o555)
        (base / "mpl").mkdir(mode=0o777)
        (base / "mpl").chmod(0o777)  # matplotlib's cache, writable by whoever runs the command
        # root writes anywhere: run the command as nobody, to whom the folder really is read-only.
        # CAP_DAC_READ_SEARCH lets nobody read the project wherever it is cloned (mktemp -d makes
        # 0700 folders) and grants no writing.
        drop = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", "--inh-caps=+dac_read_search",
                "--ambient-caps=+dac_read_search"] if os.geteuid() == 0 else []
        env = {"PATH": "/usr/bin:/bin", "HOME": str(base), "MPLCONFIGDIR": str(base / "mpl"),
               "PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}
        # The ROS wheels' start-up hook re-executes the interpreter to set the library path; this
        # process has done so already, so the child inherits its result instead.
        env.update({k: os.environ[k] for k in ("LD_LIBRARY_PATH", "_ROS_WHEELS_BOOTSTRAP_COMPLETE") if k in os.environ})
        done = subprocess.run([*drop, sys.executable, "-m", "playmates.cli", "experiment", "fig6", "--reps", "200",
                               "--out", str(out), "--processes", "1", "--no-progress"],
                              capture_output=True, text=True, timeout=120, env=env)
    finally:
        shutil.rmtree(base, ignore_errors=True)
    assert done.returncode == 1, done.stderr
    assert f"--out folder {out} is not writable (Permission denied); nothing was computed" in done.stderr
    assert "played in" not in done.stderr and "Traceback" not in done.stderr
