"""The launcher gives up on a node that respawning cannot help, and says why (issue 13 items 4, 10, 11).

A respawning entry that exits with status 2 (bad parameters: playmates_ros.spin), dies in a
crash loop, or dies after its respawn budget is given up on: the graph stops with the reason and
the node's last lines, once, instead of respawning it for the whole session. Real processes,
and real nodes with bad parameters through the launcher.
"""

from __future__ import annotations

import json
import re
import signal

from test_launch_processes import graph_file, launch  # noqa: F401 - the fixture

SLEEPER = "{name: steady, command: [python, -m, pmtest_nodes.sleeper]}"


def starts(launcher, label: str) -> int:
    return sum(1 for line in launcher.err if line.startswith(f"[INFO] [{label}]: process started"))


def test_a_node_exiting_with_status_2_is_not_respawned_and_stops_the_graph(tmp_path, launch):  # noqa: F811
    graph = graph_file(tmp_path, f"""
        nodes:
          - name: badargs
            command: [python, -m, pmtest_nodes.crasher, "2", "0.05"]
            respawn: true
            respawn_delay: 0.1
          - {SLEEPER}
        """)
    status = tmp_path / "status.json"
    launcher = launch(graph, "--status-file", str(status))
    assert launcher.finish(30) == 1
    assert starts(launcher, "badargs") == 1
    assert "[ERROR] [badargs]: giving up on it: exited with status 2 (its parameters or arguments are wrong)" \
        in "\n".join(launcher.err)
    assert "    fatal: camera unplugged" in launcher.err  # its last lines, on the console
    report = json.loads(status.read_text())
    assert report["reason"].startswith("badargs exited with status 2")
    (failed,) = report["failed"]
    assert failed["label"] == "badargs" and "fatal: camera unplugged" in failed["last_lines"]


def test_a_crash_loop_is_given_up_after_five_quick_deaths(tmp_path, launch):  # noqa: F811
    graph = graph_file(tmp_path, f"""
        nodes:
          - name: flaky
            command: [python, -m, pmtest_nodes.crasher, "3", "0.05"]
            respawn: true
            respawn_delay: 0.1
          - {SLEEPER}
        """)
    launcher = launch(graph)
    assert launcher.finish(90) == 1
    assert starts(launcher, "flaky") == 5
    err = "\n".join(launcher.err)
    assert "[ERROR] [flaky]: giving up on it: keeps dying: 5 times in a row within 10 s of starting " \
           "(last: exit code 3)" in err
    assert re.search(r"\[INFO\] \[launch\]: flaky keeps dying: .*: stopping 1 process\(es\)", err)
    assert "[ERROR] [launch]: failed: flaky" in err


def test_a_spent_respawn_budget_after_crashes_stops_the_graph(tmp_path, launch):  # noqa: F811
    graph = graph_file(tmp_path, f"""
        nodes:
          - name: fragile
            command: [python, -m, pmtest_nodes.crasher, "3", "0.05"]
            respawn: true
            respawn_delay: 0.1
            respawn_max_retries: 2
          - {SLEEPER}
        """)
    launcher = launch(graph)
    assert launcher.finish(60) == 1
    assert starts(launcher, "fragile") == 3
    assert "[ERROR] [fragile]: giving up on it: died (exit code 3) after all 2 respawns" in "\n".join(launcher.err)


def test_a_node_that_ran_a_while_between_deaths_is_respawned(tmp_path, launch):  # noqa: F811
    # Not a crash loop: each run outlives the window (shortened here), so it is respawned on.
    graph = graph_file(tmp_path, """
        nodes:
          - name: tired
            command: [python, -m, pmtest_nodes.crasher, "3", "0.6"]
            respawn: true
            respawn_delay: 0.05
        """)
    launcher = launch(graph, "--crash-window", "0.3")
    launcher.wait_for(r"^\[INFO\] \[tired\]: process started", count=7, timeout=60)
    assert launcher.proc.poll() is None
    launcher.proc.send_signal(signal.SIGINT)
    assert launcher.finish() == 0


def _node_graph(tmp_path, parameters: str):
    return graph_file(tmp_path, f"""
        nodes:
          - executable: sound_detector
            namespace: jimmy
            parameters:
              - {parameters}
            respawn: true
            respawn_delay: 0.2
          - {SLEEPER}
        """)


def test_a_real_node_with_a_parameter_of_the_wrong_type_is_reported_once_not_respawned(tmp_path, launch):  # noqa: F811
    launcher = launch(_node_graph(tmp_path, "{threshold_db: loud}"))
    assert launcher.finish(90) == 1
    assert starts(launcher, "jimmy/sound_detector") == 1
    out = "\n".join(launcher.lines)
    assert "Traceback" not in out
    assert out.count("Trying to set parameter 'threshold_db' to 'loud' of type 'STRING', expecting type 'DOUBLE'") == 2
    # once as the node said it, once in the launcher's "last lines"; and the reason to give up
    assert "[ERROR] [jimmy/sound_detector]: giving up on it: exited with status 2" in out


def test_a_params_file_of_the_wrong_type_through_the_launcher_is_reported_once(tmp_path, launch):  # noqa: F811
    params = tmp_path / "detector.yaml"
    params.write_text("/**:\n  ros__parameters:\n    threshold_db: [1, 2]\n    min_duration: soon\n")
    launcher = launch(_node_graph(tmp_path, str(params)))
    assert launcher.finish(90) == 1
    assert starts(launcher, "jimmy/sound_detector") == 1
    out = "\n".join(launcher.lines)
    assert "Traceback" not in out and "giving up on it: exited with status 2" in out
    assert "threshold_db" in out


def test_a_params_file_that_is_not_yaml_or_not_ros_params_is_refused_before_anything_starts(tmp_path, launch):  # noqa: F811
    for text, message in (("/**:\n  ros__parameters: [1, 2\n", "parameter file"),
                          ("threshold_db: 3\n", "is not a ROS 2 parameter file")):
        params = tmp_path / "p.yaml"
        params.write_text(text)
        launcher = launch(_node_graph(tmp_path, str(params)))
        assert launcher.finish(60) == 1
        err = "\n".join(launcher.err)
        assert message in err and "Traceback" not in err
        assert starts(launcher, "jimmy/sound_detector") == 0 and starts(launcher, "steady") == 0


def test_dry_run_reports_a_missing_executable(tmp_path, launch):  # noqa: F811
    graph = graph_file(tmp_path, f"""
        nodes:
          - executable: no_such_node
            namespace: jimmy
          - name: ghost
            command: [no-such-program-anywhere, --flag]
          - {SLEEPER}
        """)
    launcher = launch(graph, "--dry-run")
    assert launcher.finish(30) == 1
    err = "\n".join(launcher.err)
    assert "no module 'playmates_ros.no_such_node' for executable 'no_such_node'" in err
    assert "program 'no-such-program-anywhere' not found on PATH" in err
    assert "Traceback" not in err
    assert any("[jimmy/no_such_node] (node)" in line for line in launcher.out)  # the plan is still printed
