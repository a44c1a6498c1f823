"""The whole two-robot graph on simulated hardware: 12 nodes and the simulated hardware over DDS.

One session of Jimmy (stimulus enhancement) learning from Jenny (who always shows the goal),
recorded as a bag, with each robot's nodes in two container processes (graphs/sim.yaml): the
hardware (dynamixel, blob and sound detectors) and the learning (behaviour, relay, learner).
Midway, Jimmy's learning container (his behaviour, partner relay and learner nodes) is killed
(SIGKILL) and the launcher respawns it. The test checks what a user of the robots would:
every interaction recorded exactly once and in order, outcomes that agree with what the world physically decided,
saliency updates that follow Table 6's stimulus-enhancement rule, a trained model scored over the
72 test cases, and that replaying the bag into a fresh learner gives the very same model. A plain
rclpy node in a separate Python that has only the ROS 2 wheels from PyPI and playmates_msgs
watches the session too: the robots' records and parameters are there for any ROS 2 user.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from playmates.physical.replay import replay_into_fresh_learner
from playmates.session import SessionConfig, action_text, run_session

pytestmark = pytest.mark.graph

BUDGET = 3


def _pid(log: Path, label: str) -> int | None:
    found = re.findall(rf"\[INFO\] \[{re.escape(label)}\]: process started with pid \[(\d+)\]", log.read_text())
    return int(found[-1]) if found else None


HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


@pytest.fixture(scope="module")
def plain_python(tmp_path_factory) -> Path:
    """A new venv with only the ROS 2 wheels of pyproject.toml and the built playmates_msgs."""
    venv = tmp_path_factory.mktemp("plain") / "venv"
    base = Path(sys.base_prefix) / "bin" / f"python{sys.version_info.major}.{sys.version_info.minor}"
    subprocess.run([str(base), "-m", "venv", str(venv)], check=True, timeout=120)
    wheels = [d for d in tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
              if d.startswith("ros-jazzy-")]
    done = subprocess.run([str(venv / "bin/python"), "-m", "pip", "install", "-q", *wheels],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    # playmates_msgs as scripts/build_interfaces.py installed it: a package, its libraries, its share.
    site = f"lib/python{sys.version_info.major}.{sys.version_info.minor}/site-packages"
    shutil.copytree(Path(sys.prefix) / site / "playmates_msgs", venv / site / "playmates_msgs")
    for lib in (Path(sys.prefix) / "lib").glob("libplaymates_msgs__*.so"):
        shutil.copy2(lib, venv / "lib" / lib.name)
    shutil.copytree(Path(sys.prefix) / "share/playmates_msgs", venv / "share/playmates_msgs")
    return venv / "bin/python"


@pytest.fixture(scope="module")
def session(tmp_path_factory, plain_python):
    state = tmp_path_factory.mktemp("session")
    bag = state / "bag"
    config = SessionConfig(setting="act50-obj50", strategy="stimulus-enhancement", budget=BUDGET,
                           batch=BUDGET, seed=3, rtf=1.5, state_dir=str(state), record=str(bag),
                           domain_id=int(os.environ["ROS_DOMAIN_ID"]), timeout=600)
    killed: list[str] = []

    def on_event(kind, data):
        # After Jimmy's first interaction: a crash of the process of his behaviour and learner.
        if kind == "interaction" and data["sequence"] == 1 and not killed:
            log = Path(config.state_dir) / "launch.log"
            for label in ("jimmy/learning",):
                pid = _pid(log, label)
                assert pid is not None, f"no pid of {label} in {log}"
                os.kill(pid, signal.SIGKILL)
                killed.append(label)

    # Nothing of this environment leaks in: no PYTHONPATH, no library path, no start-up guard.
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "LD_LIBRARY_PATH", "_ROS_WHEELS_BOOTSTRAP_COMPLETE", "VIRTUAL_ENV")}
    client = subprocess.Popen([str(plain_python), str(HERE / "plain_rclpy_client.py"), str(BUDGET), "600"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd="/")
    try:
        result = run_session(config, on_event)
        try:
            # An incomplete session leaves the client waiting for records that never come: the
            # tests then report the session's own failure, not this wait.
            out, err = client.communicate(timeout=120 if result.completed else 5)
        except subprocess.TimeoutExpired:
            client.kill()
            out, err = client.communicate()
    finally:
        if client.poll() is None:
            client.kill()
    plain = json.loads(out.strip().splitlines()[-1]) if out.strip() else {"error": err[-3000:]}
    return result, killed, bag, plain


def test_session_completes_with_every_interaction_once_and_in_order(session):
    result, killed, _bag, _plain = session
    assert killed == ["jimmy/learning"]
    log = Path(result.log_path).read_text()
    assert log.count("respawning in") >= 1 and "resumed session" in log, "the killed nodes did not come back"
    assert result.completed, f"session incomplete: {result.failures[-3:]}; see {result.log_path}"
    assert [r["sequence"] for r in result.interactions] == list(range(1, BUDGET + 1))
    assert [r["sequence"] for r in result.demonstrations][:BUDGET - 1] == list(range(1, BUDGET))
    assert result.model["examples"] == BUDGET, "an interaction was lost or counted twice"


def test_outcomes_are_what_the_world_physically_decided(session):
    """Each record's action is what the world measured, and its outcome what the world decided."""
    result, _killed, _bag, _plain = session
    for robot, records in (("jimmy", result.interactions), ("jenny", result.demonstrations)):
        world = [o for o in result.outcomes if o["robot"] == robot]
        for record in records:
            match = next((i for i, o in enumerate(world) if o["object_id"] == record["object_id"]), None)
            if match is None:
                # The arms did not reach the object (e.g. a grasp from far): nothing can sound.
                assert not record["sound"], f"a sound without any contact: {record}"
                continue
            contact = world.pop(match)
            assert contact["action"] == action_text(record), (contact, record)
            assert contact["sound"] == record["sound"], (contact, record)
    # Jenny shows the goal: in act50-obj50 every demonstration makes a sound.
    assert result.demonstrations and all(d["sound"] for d in result.demonstrations)


def test_saliency_updates_follow_stimulus_enhancement(session):
    result, _killed, _bag, _plain = session
    demos = {d["sequence"]: d for d in result.demonstrations}
    checked = 0
    for before, after in zip(result.saliencies, result.saliencies[1:]):
        if after["update_source"] != "partner":
            continue
        demo = demos[after["interaction"]]  # the partner's turn that follows Jimmy's k-th interaction
        features = {"colour": demo["object_id"].split("-")[1], "size": demo["object_id"].split("-")[0]}
        for (attribute, value), new in after["objects"].items():
            old = before["objects"][(attribute, value)]
            expected = old + 0.2 if features.get(attribute) == value else old - 0.1
            assert new == pytest.approx(min(1.0, max(0.0, expected)), abs=1e-5), (attribute, value)
        assert all(0.0 <= s <= 1.0 for s in after["actions"].values())
        checked += 1
    assert checked >= 1, "no saliency update from an observed partner interaction"


def test_model_is_scored_over_the_72_test_cases_and_decides(session):
    result, _killed, _bag, _plain = session
    model = result.model
    assert model["trained"] and model["test_cases"] == 72
    assert 0.0 <= model["recall"] <= 1.0 and 0.0 <= model["accuracy"] <= 1.0
    assert result.decision["version"] == model["version"]


def test_replaying_the_bag_into_a_fresh_learner_reproduces_the_model(session):
    result, _killed, bag, _plain = session
    outcome = replay_into_fresh_learner(bag, robot="jimmy", rate=5.0,
                                        domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    assert outcome.interactions == BUDGET
    assert len(outcome.recorded) == 72
    assert outcome.identical, outcome.summary()


def test_a_plain_rclpy_node_in_another_python_sees_the_records_and_the_learners_parameters(session, plain_python):
    result, _killed, _bag, plain = session
    assert "error" not in plain, plain.get("error")
    assert Path(plain["rclpy"]).is_relative_to(plain_python.parents[1]), "the other Python used our rclpy"
    ours = {str(r["sequence"]): [r["object_id"], r["action_type"], r["sound"]] for r in result.interactions}
    assert plain["interactions"] == ours
    assert {"robot", "journal", "batch", "classifier", "evaluate", "use_sim_time"} <= set(plain["learner_parameters"])


def test_the_recorded_bag_places_both_robots_with_consistent_frames(session):
    """/tf, /tf_static and CameraInfo in the session bag (session.RECORD_TOPICS), read with rosbags:
    one tree, map -> per robot odom -> base_link -> torso_link -> neck_link -> camera_link ->
    camera_optical_frame, and each CameraInfo in the tree's optical frame (docs/frames.md)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    _result, _killed, bag, _plain = session
    parents: dict[str, str] = {}
    infos: dict[str, list] = {}
    odom_moves: dict[str, set] = {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        assert topics["/tf"] == topics["/tf_static"] == "tf2_msgs/msg/TFMessage"
        assert topics["/jimmy/camera/camera_info"] == topics["/jenny/camera/camera_info"] == "sensor_msgs/msg/CameraInfo"
        for conn, _stamp, raw in reader.messages():
            if conn.topic in ("/tf", "/tf_static"):
                for t in reader.deserialize(raw, conn.msgtype).transforms:
                    previous = parents.setdefault(t.child_frame_id, t.header.frame_id)
                    assert previous == t.header.frame_id, f"{t.child_frame_id} has two parents"
                    if t.child_frame_id.endswith("/base_link"):
                        odom_moves.setdefault(t.child_frame_id, set()).add(round(t.transform.translation.x, 3))
            elif conn.topic.endswith("/camera_info"):
                infos.setdefault(conn.topic.split("/")[1], []).append(reader.deserialize(raw, conn.msgtype))
    for robot in ("jimmy", "jenny"):
        chain, frame = [], f"{robot}/camera_optical_frame"
        while frame in parents:
            chain.append(frame)
            frame = parents[frame]
        assert [frame, *reversed(chain)] == ["map", *(f"{robot}/{f}" for f in (
            "odom", "base_link", "torso_link", "neck_link", "camera_link", "camera_optical_frame"))]
        assert len(odom_moves[f"{robot}/base_link"]) > 1, "the odometry never moved the robot in /tf"
        assert infos[robot] and {(i.header.frame_id, i.width, i.height) for i in infos[robot]} == {
            (f"{robot}/camera_optical_frame", 320, 240)}
