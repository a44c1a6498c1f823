"""The bridge process over real DDS: /clock, cameras, microphones, ground truth, faults."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from playmates.perception.blobs import BlobDetector
from playmates.perception.camera import load_camera
from playmates.perception.templates import load_templates
from support.processes import TopicListener, start_playmates

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def image_array(msg) -> np.ndarray:
    return np.frombuffer(bytes(msg.data), np.uint8).reshape(msg.height, msg.width, 3)


def stamp(msg_time) -> float:
    return msg_time.sec + msg_time.nanosec * 1e-9


def test_bridge_publishes_clock_cameras_audio_and_the_object_table(tmp_path):
    with start_playmates("sim", "--rtf", "2", "--link-dir", str(tmp_path), "--setting", "act50-obj25",
                         "--fault", "dark_frames:jenny:at=0:duration=1000") as sim:
        sim.wait_for_line("jenny: servo port", timeout=45)
        assert (tmp_path / "jimmy" / "ttyDXL").is_symlink()
        with TopicListener("/clock", "rosgraph_msgs/msg/Clock",
                           QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)) as clock, \
             TopicListener("/jimmy/camera/image_raw", "sensor_msgs/msg/Image", qos_profile_sensor_data) as jimmy_cam, \
             TopicListener("/jenny/camera/image_raw", "sensor_msgs/msg/Image", qos_profile_sensor_data) as jenny_cam, \
             TopicListener("/jimmy/audio", "playmates_msgs/msg/AudioChunk", QoSProfile(depth=50)) as audio, \
             TopicListener("/sim/ground_truth/objects", "playmates_msgs/msg/GroundTruthObjects", LATCHED) as table:
            for listener in (clock, jimmy_cam, jenny_cam, audio, table):
                listener.wait_for_publishers(1)
            objects = table.wait_for(1, timeout=20)[0]
            frames = jimmy_cam.wait_for(6, timeout=30)
            dark = jenny_cam.wait_for(2, timeout=30)
            # Fresh, while spinning without pause: a reader left unspun overflows its history.
            audio.spin_for(0.2)
            audio.messages.clear()
            chunks = audio.wait_for(40, timeout=30)
            ticks = clock.wait_for(20, timeout=10)
    assert objects.setting == "act50-obj25"
    assert {o.id: o.sound_maker for o in objects.objects} == {
        "small-green": True, "large-pink": False, "small-pink": False, "large-green": False}
    # Sim time runs on: clock ticks increase, frames are 1/15 s apart in sim time.
    times = [stamp(t.clock) for t in ticks]
    assert all(b > a for a, b in zip(times, times[1:]))
    # Frames are 1/15 s apart in sim time; on a loaded machine the render worker may drop some
    # (logged), never draw extra ones: every gap is a whole number of frame periods.
    gaps = np.diff([stamp(f.header.stamp) for f in frames]) * 15
    assert np.all(gaps > 0.9) and np.allclose(gaps, np.round(gaps), atol=0.08), gaps
    detector = BlobDetector(load_templates(), load_camera())
    first = frames[-1]
    assert (first.width, first.height, first.encoding) == (640, 480, "bgr8")
    assert len(detector.detect(image_array(first), 0.3)) == 4  # jimmy's home view: every object
    # The dark-frame fault reaches jenny's topic and leaves nothing to detect.
    assert all(detector.detect(image_array(f), 0.3) == [] for f in dark)
    assert image_array(dark[-1]).mean() < 10
    # Audio: 512-sample blocks at 16 kHz, back to back in sim time.
    assert {(c.sample_rate, c.channels, len(c.samples)) for c in chunks} == {(16000, 1, 512)}
    starts = [stamp(c.header.stamp) for c in chunks]
    assert np.allclose(np.diff(starts), 0.032, atol=1e-6)
    assert "fault fired" in sim.output and "dark_frames on jenny" in sim.output


def test_real_time_factor_and_lighting_are_parameters_changeable_while_running(tmp_path):
    import rclpy
    from rclpy.parameter import Parameter

    from playmates_sim.bridge import SimBridgeNode
    from playmates_sim.simulation import SimOptions, Simulation

    sim = Simulation(SimOptions(robots=("jimmy",), rtf=1.0, link_dir=tmp_path, audio=False))
    sim.start()
    rclpy.init()
    node = SimBridgeNode(sim)
    try:
        assert node.get_parameter("real_time_factor").value == 1.0
        [ok] = node.set_parameters([Parameter("real_time_factor", value=3.0)])
        assert ok.successful and sim.clock.rtf == 3.0
        [bad] = node.set_parameters([Parameter("real_time_factor", value=-2.0)])
        assert not bad.successful and "real-time factor" in bad.reason and sim.clock.rtf == 3.0
        [ok] = node.set_parameters([Parameter("lighting", value=0.0)])
        assert ok.successful
        frame = sim.cameras["jimmy"].capture(10**9, sim.world.robots["jimmy"].body, sim.world.objects)
        assert frame.image.mean() < 10  # the lights are off
        [fixed] = node.set_parameters([Parameter("setting", value="act3-obj25")])
        assert not fixed.successful and "restart" in fixed.reason
    finally:
        node.destroy_node()
        rclpy.shutdown()
        sim.close()


@pytest.mark.parametrize("where", ["render worker", "inline"])
def test_each_simulated_image_has_its_camera_info_in_the_optical_frame(tmp_path, where):
    """Both camera paths (the render worker process, and the bridge drawing inline) publish
    sensor_msgs/CameraInfo beside every image: same stamp, <robot>/camera_optical_frame, hw/camera.yaml's K."""
    flags = ["--render-inline"] if where == "inline" else []
    with start_playmates("sim", "--rtf", "2", "--link-dir", str(tmp_path), "--camera-size", "320x240", *flags) as sim:
        sim.wait_for_line("jenny: servo port", timeout=45)
        with TopicListener("/jimmy/camera/image_raw", "sensor_msgs/msg/Image", qos_profile_sensor_data) as images, \
             TopicListener("/jimmy/camera/camera_info", "sensor_msgs/msg/CameraInfo", qos_profile_sensor_data) as infos:
            images.wait_for(4, timeout=45)
            infos.wait_for(4, timeout=30)
            images.spin_for(0.3)
    by_stamp = {(i.header.stamp.sec, i.header.stamp.nanosec): i for i in infos.messages}
    paired = [by_stamp[(m.header.stamp.sec, m.header.stamp.nanosec)] for m in images.messages
              if (m.header.stamp.sec, m.header.stamp.nanosec) in by_stamp]
    assert len(paired) >= 3
    assert {m.header.frame_id for m in images.messages} == {"jimmy/camera_optical_frame"}
    info = paired[-1]
    assert (info.header.frame_id, info.width, info.height, info.distortion_model) == (
        "jimmy/camera_optical_frame", 320, 240, "plumb_bob")
    assert list(info.k) == pytest.approx([277.15, 0, 159.5, 0, 277.15, 119.5, 0, 0, 1])
    assert list(info.d) == [0.0] * 5 and list(info.p)[:3] == pytest.approx([277.15, 0, 159.5])
