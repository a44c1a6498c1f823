"""Servo-link folders are never shared: a lock per simulation, a private folder per session (issue 13 item 6).

Two demos or sims at once used to share /tmp/playmates-sim: the second replaced the first's links
and deleted them on exit. Now a simulation holds its folder (an flock on ``<dir>/.lock``) and a
second one refuses; a session gives its graph a folder of its own and removes it at the end.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from playmates.cli import main
from playmates_sim import SimError
from playmates_sim.simulation import SimOptions, Simulation


def sim(link_dir) -> Simulation:
    return Simulation(SimOptions(robots=("jimmy",), cameras=False, audio=False, link_dir=link_dir))


def test_a_second_sim_on_a_held_link_folder_refuses_and_leaves_the_first_alone(tmp_path, capsys):
    first = sim(tmp_path)
    first.start()
    try:
        link = tmp_path / "jimmy" / "ttyDXL"
        target = os.readlink(link)
        with pytest.raises(SimError, match=rf"the servo link folder {tmp_path} is in use by another running "
                                           rf"simulation \(pid {os.getpid()}\).*--link-dir"):
            sim(tmp_path).start()
        # the command line says the same, in one line, and changes nothing
        assert main(["sim", "--robots", "jimmy", "--no-camera", "--no-audio", "--link-dir", str(tmp_path)]) == 1
        err = capsys.readouterr().err
        assert err.startswith(f"playmates: error: the servo link folder {tmp_path} is in use") and "Traceback" not in err
        assert os.readlink(link) == target and first.buses["jimmy"].path == target
    finally:
        first.close()
    assert list(tmp_path.iterdir()) == []  # its link, its robot folder and the lock
    again = sim(tmp_path)  # free again
    again.start()
    again.close()


def test_the_lock_goes_with_its_holder_however_it_ends(tmp_path):
    code = ("import sys, time; from playmates_sim.simulation import SimOptions, Simulation; "
            f"s = Simulation(SimOptions(robots=('jimmy',), cameras=False, audio=False, link_dir={str(tmp_path)!r})); "
            "s.start(); print('held', flush=True); time.sleep(60)")
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(SimError, match=rf"pid {holder.pid}"):
            sim(tmp_path).start()
        holder.send_signal(signal.SIGKILL)  # no clean-up at all: a stale link and lock file stay
        holder.wait(10)
    finally:
        holder.kill()
    successor = sim(tmp_path)
    successor.start()  # the kernel let the lock go with the process
    try:
        assert os.readlink(tmp_path / "jimmy" / "ttyDXL") == successor.buses["jimmy"].path
    finally:
        successor.close()


def test_sessions_get_a_private_link_folder_each(monkeypatch, tmp_path):
    from playmates import session

    seen = []

    def fake_run(config, on_event, log_path, status_file):
        folder = session.Path(config.sim_dir)
        seen.append((folder, folder.parent.is_dir(), status_file.parent == folder.parent))
        raise session.SessionError("stopped here: the graph is not the point")

    monkeypatch.setattr(session, "_run", fake_run)
    for _ in range(2):
        config = session.SessionConfig(state_dir=str(tmp_path / "state"))
        with pytest.raises(session.SessionError, match="stopped here"):
            session.run_session(config)
        assert config.sim_dir == ""  # the private folder was the session's, not the caller's
    (a, a_existed, a_shared), (b, b_existed, _) = seen
    assert a != b and a_existed and b_existed and a_shared
    assert not a.parent.exists() and not b.parent.exists()  # removed at the end
    given = session.SessionConfig(state_dir=str(tmp_path / "state"), sim_dir=str(tmp_path / "mine"))
    with pytest.raises(session.SessionError):
        session.run_session(given)
    assert seen[-1][0] == tmp_path / "mine" and given.sim_dir == str(tmp_path / "mine")
