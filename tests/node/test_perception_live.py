"""Re-calibrating from a running camera: `playmates perception calibrate --camera-topic`.

The simulated camera (playmates sim) publishes rendered frames over DDS; the calibrate command
takes its frames from that topic, marks the objects the current template still finds and
prints the template it derives. Without a camera it says there is no publisher.
"""

from __future__ import annotations

from support.processes import start_playmates, wait_for_topic


def test_calibrate_takes_its_frames_from_a_running_camera_topic(tmp_path):
    with start_playmates("sim", "--robots", "jimmy", "--no-audio", "--link-dir", str(tmp_path / "links"),
                         "--camera-size", "320x240") as sim:
        wait_for_topic("/jimmy/camera/image_raw", "sensor_msgs/msg/Image", timeout=60)
        with start_playmates("perception", "calibrate", "--colour", "pink", "--from-detector",
                             "--camera-topic", "/jimmy/camera/image_raw", "--limit", "3",
                             "--frame-timeout", "30") as calibrate:
            code = calibrate.wait_exit(120)
        assert sim.returncode is None, sim.output
    assert code == 0, calibrate.output
    assert "took 3 frame(s) from /jimmy/camera/image_raw" in calibrate.output
    assert "marked pink where the current template finds it" in calibrate.output
    assert "pink:" in calibrate.output  # the derived template is printed


def test_calibrate_from_a_topic_nobody_publishes_says_so(tmp_path):
    with start_playmates("perception", "calibrate", "--colour", "pink", "--from-detector",
                         "--camera-topic", "/nobody/camera/image_raw", "--frame-timeout", "2") as calibrate:
        code = calibrate.wait_exit(60)
    assert code == 1, calibrate.output
    assert "no frame on /nobody/camera/image_raw within 2 s: no publisher" in calibrate.output
    assert "Traceback" not in calibrate.output
