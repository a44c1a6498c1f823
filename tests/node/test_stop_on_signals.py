"""Every long-running command stops itself and all it started on SIGTERM and SIGINT (issue 13 item 5).

The signal goes to the command's process alone, as ``timeout``, a CI runner or ``kill`` sends
it (not to its process group, as a terminal's Ctrl-C does). Then no process it started may
survive: they are found by ancestry while it runs and by an environment marker afterwards
(tests/support/proctree.py), so a child re-parented to init is found too. The console gets a
line or two, never a traceback; the servo links and temporary folders the command made are
gone. The whole-graph commands (demo, physical record and table8) are in
tests/graph/test_graph_stops_on_signals.py.
"""

from __future__ import annotations

import os
import signal
import sys
import textwrap
from pathlib import Path

import pytest
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer

from support.processes import Process, TopicListener, start_playmates, start_talker, wait_until
from support.proctree import assert_none_survive, marker_env, new_marker, started_by

SIGNALS = pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
FIXTURES = Path(__file__).resolve().parent / "launch_fixtures"


def command(*args: str, env: dict[str, str] | None = None) -> tuple[Process, str]:
    marker = new_marker()
    return start_playmates(*args, env={**(env or {}), **marker_env(marker)}), marker


def stop_alone(proc: Process, marker: str, signum: int, timeout: float = 60.0) -> int:
    """Signal the command alone; wait for it; fail if anything it started is still running."""
    seen = started_by(proc.pid, marker)
    os.kill(proc.pid, signum)
    try:
        code = proc.wait_exit(timeout)
    finally:
        if proc.proc.poll() is None:  # it failed to stop: do not leave it running after the test
            proc.proc.kill()
            proc.proc.wait(5)
    assert_none_survive(marker, seen)
    assert "Traceback" not in proc.output, proc.output
    return code


@SIGNALS
def test_launch_stops_every_process_and_their_children(tmp_path, signum):
    spawner = tmp_path / "spawner.py"  # a process with a child of its own, in its process group
    spawner.write_text(textwrap.dedent("""
        import subprocess, time
        child = subprocess.Popen(["sleep", "600"])
        print(f"child {child.pid}", flush=True)
        try:
            time.sleep(600)
        except KeyboardInterrupt:
            print("spawner: stopped", flush=True)
        """))
    graph = tmp_path / "graph.yaml"
    graph.write_text(textwrap.dedent(f"""
        nodes:
          - {{name: a, command: [python, -m, pmtest_nodes.sleeper]}}
          - {{name: spawner, command: [python, "{spawner}"]}}
          - {{name: relay, executable: partner_relay, namespace: jimmy, parameters: [{{partner: jenny}}]}}
        """))
    env = {"PYTHONPATH": os.pathsep.join([str(FIXTURES), os.environ.get("PYTHONPATH", "")])}
    launcher, marker = command("launch", str(graph), "--local", env=env)
    launcher.wait_for_line(r"\[spawner\] child \d+", timeout=60)
    launcher.wait_for_line("relaying /jenny/interactions", timeout=60)
    wait_until(lambda: len(started_by(launcher.pid, marker)) >= 4, 10, what="4 processes under the launcher")
    assert stop_alone(launcher, marker, signum) == 0
    reason = "SIGTERM received" if signum == signal.SIGTERM else "Ctrl-C received"
    assert launcher.count_lines(f"[INFO] [launch]: {reason}: stopping 3 process(es)") == 1


@SIGNALS
def test_sim_stops_its_render_worker_and_removes_its_links_and_lock(tmp_path, signum):
    links = tmp_path / "links"
    sim, marker = command("sim", "--link-dir", str(links), "--camera-size", "160x120", "--fps", "2")
    sim.wait_for_line("sim: setting", timeout=90)
    assert (links / "jimmy" / "ttyDXL").is_symlink() and (links / ".lock").is_file()
    wait_until(lambda: len(started_by(sim.pid, marker)) >= 1, 10, what="the render worker")
    assert stop_alone(sim, marker, signum) == 0
    assert sim.count_lines("sim: stopped by a signal") == 1
    assert list(links.iterdir()) == []  # links, robot folders and the lock file


@SIGNALS
def test_bag_record_finishes_the_bag(tmp_path, signum):
    with start_talker("-p", "topic:=/chatter", "-p", "rate:=20.0"):
        recorder, marker = command("bag", "record", "-o", str(tmp_path / "bag"), "/chatter")
        recorder.wait_for_line("subscribed to", timeout=60)
        wait_until(lambda: any((tmp_path / "bag").glob("*.mcap")), 10, what="the bag file")
        stop_alone(recorder, marker, signum)
    assert (tmp_path / "bag" / "metadata.yaml").is_file()


def _interactions_bag(path: Path, robot: str = "jimmy", n: int = 4) -> None:
    """A bag like `playmates physical record` writes: the learner's interactions and its last predictions."""
    from rclpy.serialization import serialize_message

    from playmates.bag.types import message_definition, type_hash
    from playmates.tools.interfaces import get_message

    t0 = QosTime(0, 0)
    qos = Qos(QosHistory.KEEP_LAST, 100, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
              t0, t0, QosLiveliness.AUTOMATIC, t0, False)
    Interaction, KeyValue = get_message("playmates_msgs/msg/Interaction"), get_message("diagnostic_msgs/msg/KeyValue")
    Predictions, Prediction = get_message("playmates_msgs/msg/Predictions"), get_message("playmates_msgs/msg/Prediction")
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns = {name: writer.add_connection(topic, name, msgdef=message_definition(name), rihs01=type_hash(name),
                                         offered_qos_profiles=[qos])
             for topic, name in ((f"/{robot}/interactions", "playmates_msgs/msg/Interaction"),
                                 (f"/{robot}/learner/predictions", "playmates_msgs/msg/Predictions"))}
    start = 1_700_000_000_000_000_000
    for i in range(1, n + 1):
        msg = Interaction(robot=robot, sequence=i, object_id="small-green", action_type="poke",
                          parameters=[KeyValue(key="speed", value="fast"), KeyValue(key="distance", value="close")],
                          sound=bool(i % 2))
        writer.write(conns["playmates_msgs/msg/Interaction"], start + i * 1_000_000_000,
                     bytes(serialize_message(msg)))
    last = Predictions(robot=robot, version=1, predictions=[Prediction(object_id="small-green", action="poke",
                                                                       sound=True, confidence=0.9)])
    writer.write(conns["playmates_msgs/msg/Predictions"], start + (n + 1) * 1_000_000_000,
                 bytes(serialize_message(last)))
    writer.close()


@SIGNALS
def test_bag_play_stops(tmp_path, signum):
    _interactions_bag(tmp_path / "bag")
    from playmates_ros.qos import RECORDS

    with TopicListener("/jimmy/interactions", "playmates_msgs/msg/Interaction", RECORDS) as heard:
        player, marker = command("bag", "play", str(tmp_path / "bag"), "--loop", "--rate", "2")
        heard.wait_for(1, timeout=60)
        assert player.returncode is None, player.output
        stop_alone(player, marker, signum)


@SIGNALS
def test_physical_replay_stops_its_learner_and_player_and_removes_the_journal(tmp_path, signum):
    _interactions_bag(tmp_path / "bag")
    scratch = tmp_path / "tmp"  # where the replay makes its temporary journal folder
    scratch.mkdir()
    replay, marker = command("physical", "replay", str(tmp_path / "bag"), "--rate", "0.05",
                             env={"TMPDIR": str(scratch)})
    replay.wait_for_line("resumed with 0 interaction(s)", timeout=90)
    wait_until(lambda: len(started_by(replay.pid, marker)) >= 2, 60, what="the fresh learner and the player")
    assert stop_alone(replay, marker, signum) == 130
    assert replay.count_lines("playmates physical: stopped by") == 1
    assert list(scratch.iterdir()) == []  # the fresh learner's journal is gone


@pytest.mark.parametrize("verb", ["echo", "hz"])
@SIGNALS
def test_topic_echo_and_hz_stop(verb, signum):
    with start_talker("-p", "topic:=/sigtest", "-p", "rate:=10.0"):
        tool, marker = command("topic", verb, "/sigtest", *(["std_msgs/msg/String"] if verb == "echo" else []))
        tool.wait_for_line("data:" if verb == "echo" else "average rate", timeout=60)
        stop_alone(tool, marker, signum, timeout=20)


@SIGNALS
def test_topic_pub_stops(signum):
    tool, marker = command("topic", "pub", "/sigtest_pub", "std_msgs/msg/String", "{data: hi}", "-r", "5")
    tool.wait_for_line("publishing #2", timeout=60)
    stop_alone(tool, marker, signum, timeout=20)


def test_the_marker_finds_a_child_that_escaped_to_init(tmp_path):
    # The check itself must be able to fail: a grandchild re-parented to init is found.
    marker = new_marker()
    code = ("import subprocess, sys; "
            "subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'], start_new_session=True)")
    proc = Process([sys.executable, "-c", code], env=marker_env(marker))
    proc.wait_exit(30)
    with pytest.raises(AssertionError, match="outlived the command"):
        assert_none_survive(marker, {}, grace=0.5)
    from support.proctree import marked
    for pid in marked(marker):
        os.kill(pid, signal.SIGKILL)


@SIGNALS
def test_an_interrupted_experiment_ends_with_one_line(tmp_path, signum):
    experiment, marker = command("experiment", "fig6", "--reps", "200", "--processes", "2", "--no-progress",
                                 "--out", str(tmp_path / "out"))
    experiment.wait_for_line("fig6: 66 conditions", timeout=60)
    wait_until(lambda: len(started_by(experiment.pid, marker)) >= 2, 30, what="the pool's two workers")
    assert stop_alone(experiment, marker, signum) == 130
    name = "SIGTERM" if signum == signal.SIGTERM else "Ctrl-C"
    assert experiment.lines[-1] == f"playmates experiment: stopped by {name}; everything it started is stopped"
    assert not any(line.startswith("Process ForkPoolWorker") for line in experiment.lines)


@SIGNALS
def test_view_playing_a_bag_stops_its_player(tmp_path, signum):
    _interactions_bag(tmp_path / "bag")
    view, marker = command("view", "--local", "--port", "0", "--play", str(tmp_path / "bag"), "--loop")
    view.wait_for_line("playmates view: http", timeout=90)
    wait_until(lambda: len(started_by(view.pid, marker)) >= 1, 30, what="the bag player the view started")
    assert stop_alone(view, marker, signum) == 0
    assert view.count_lines(r"playmates view: stopped after") == 1
