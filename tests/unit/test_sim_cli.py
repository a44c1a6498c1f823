"""`playmates sim` options, start poses, the sim clock and the ground-truth messages."""

from __future__ import annotations

import math
import time

import pytest

from playmates.cli import build_parser, main
from playmates_sim import SimError
from playmates_sim.cli import options_from_args
from playmates_sim.clock import SimClock
from playmates_sim.ground_truth import objects_message, outcome_message
from playmates_sim.settings import load_setting
from playmates_sim.simulation import SimOptions, Simulation
from playmates_sim.world import Outcome


def parse(*argv):
    return options_from_args(build_parser().parse_args(["sim", *argv]))


def test_options_from_the_command_line():
    o = parse("--setting", "act3-obj25", "--rtf", "3", "--robots", "jimmy,jenny", "--camera-size", "320x240",
              "--place", "jimmy=small-green:close", "--place", "jenny=1.2,0.1,3.0")
    assert (o.setting, o.rtf, o.robots, o.camera_width, o.camera_height) == ("act3-obj25", 3.0, ("jimmy", "jenny"), 320, 240)
    assert o.placements == {"jimmy": ("small-green", "close"), "jenny": (1.2, 0.1, 3.0)}
    assert o.render_process and o.cameras and o.audio


@pytest.mark.parametrize("bad", [["--place", "bob=small-green:close"], ["--place", "jimmy=1,2"], ["--robots", "jimmy", "jimmy"]])
def test_bad_options_name_the_fix(bad):
    with pytest.raises(SimError, match="--place|--robots"):
        parse(*bad)


def test_list_settings_and_help(capsys):
    assert main(["sim", "--list-settings"]) == 0
    out = capsys.readouterr().out
    assert "act50-obj50" in out and "study-act4" in out
    with pytest.raises(SystemExit):
        main(["sim", "--help"])
    assert "ttyDXL" in capsys.readouterr().out


def test_placement_faces_the_object_at_the_nominal_distance(tmp_path):
    sim = Simulation(SimOptions(robots=("jimmy",), cameras=False, audio=False, link_dir=tmp_path))
    pose = sim.placement("jimmy", ("small-green", "middle"))
    obj = sim.world.layout.object("small-green")
    front = sim.models["jimmy"].base_front
    assert math.hypot(obj.x - pose.x, obj.y - pose.y) == pytest.approx(front + 0.17)
    assert math.atan2(obj.y - pose.y, obj.x - pose.x) == pytest.approx(pose.yaw)
    with pytest.raises(SimError, match="closer"):
        sim.placement("jimmy", ("small-green", "closer"))
    with pytest.raises(SimError, match="no object"):
        sim.placement("jimmy", ("blue-thing", "close"))


def test_sim_clock_steps_and_paces():
    with pytest.raises(SimError, match="real-time factor"):
        SimClock(rtf=-1)
    clock = SimClock(rtf=0.0, step=0.005)
    start = time.perf_counter()
    for _ in range(1000):
        clock.advance()
        clock.pace()
    assert clock.now == pytest.approx(5.0)
    assert time.perf_counter() - start < 2.0  # rtf 0 never sleeps
    paced = SimClock(rtf=10.0, step=0.01)
    paced.pace()
    start = time.perf_counter()
    for _ in range(20):
        paced.advance()
        paced.pace()
    assert time.perf_counter() - start >= 0.019  # 0.2 sim s at 10x is at least 20 ms of wall time


def test_ground_truth_messages():
    setting = load_setting("act50-obj25")
    table = objects_message(setting, 0)
    assert [o.id for o in table.objects if o.sound_maker] == ["small-green"]
    assert table.sounding_actions == "action_type=poke"
    o = Outcome(1.5, "jimmy", "small-green", "poke", {"distance": "close", "speed": "fast"}, 0.1, 6.0, True, True, 0.8, 0.36)
    msg = outcome_message(o)
    assert msg.action == "poke speed=fast distance=close"
    assert {(kv.key, kv.value) for kv in msg.parameters} == {("distance", "close"), ("speed", "fast")}
    assert msg.measured_speed == pytest.approx(6.0) and math.isnan(msg.measured_width)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 500_000_000)


def test_bad_setting_is_a_clear_error_and_exit_1(tmp_path, capsys):
    assert main(["sim", "--setting", "no-such", "--link-dir", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "playmates: error: no setting 'no-such'" in err and "act50-obj50" in err


@pytest.mark.parametrize(("flag", "value", "name"), [("--fps", "-5", "fps"), ("--lighting", "7", "lighting"),
                                                    ("--image-noise", "-1", "image_noise")])
def test_out_of_range_options_are_refused_with_the_range(tmp_path, flag, value, name):
    with pytest.raises(SimError, match=f"{name} = .* out of range"):
        Simulation(parse(flag, value, "--link-dir", str(tmp_path)))


def test_the_world_waits_for_a_driver_that_falls_silent_but_not_forever(tmp_path, caplog):
    sim = Simulation(SimOptions(robots=("jimmy",), cameras=False, audio=False, link_dir=tmp_path, hold_max=0.2))
    sim.start()
    try:
        counters = sim.buses["jimmy"].counters
        for _ in range(100):
            sim.step()
        assert sim.lagging() is None  # no driver has ever talked: nothing to wait for
        counters.packets += 1
        assert sim.lagging() is None
        for _ in range(20):  # 0.1 s of sim time: within a driver's normal silence
            sim.step()
        assert sim.lagging() is None
        for _ in range(20):
            sim.step()
        assert sim.lagging() == "jimmy"  # 0.2 s silent: hold
        counters.packets += 1
        assert sim.lagging() is None  # it talked again: go on
        for _ in range(40):
            sim.step()
        assert sim.lagging() == "jimmy"
        time.sleep(0.25)
        assert sim.lagging() is None  # silent past hold_max: it is gone, the world runs on
        assert "silent" in caplog.text
    finally:
        sim.close()


def test_plot_draws_the_setting(tmp_path, capsys):
    out = tmp_path / "map.png"
    assert main(["sim", "--setting", "study-obj25", "--plot", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
