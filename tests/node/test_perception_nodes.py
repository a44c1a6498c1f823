"""The perception nodes as real processes over DDS, and the drivers' error paths for real."""

from __future__ import annotations

import math
import os

import cv2
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

from playmates.perception.camera import load_camera
from playmates.perception.images import fill_image, image_to_bgr
from playmates.tools.interfaces import get_message
from playmates_sim import audio_synth as synth
from playmates_sim.render import CameraPose, Lighting, Renderer, SceneObject
from support.processes import TopicListener, TopicPublisher, start_node, wait_until

CAMERA = load_camera()
PLAYGROUND = [SceneObject(0.80, 0.36, "green", 0.03, "small-green", "small"),
              SceneObject(0.80, 0.12, "pink", 0.06, "large-pink", "large"),
              SceneObject(0.80, -0.12, "pink", 0.03, "small-pink", "small"),
              SceneObject(0.80, -0.36, "green", 0.06, "large-green", "large")]
RELIABLE50 = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
RELIABLE10 = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def image_msg(image: np.ndarray, stamp_s: float):
    msg = fill_image(get_message("sensor_msgs/msg/Image")(), image)
    msg.header.stamp.sec = int(stamp_s)
    msg.header.stamp.nanosec = int(round((stamp_s % 1) * 1e9))
    msg.header.frame_id = "camera"
    return msg


def test_blob_detector_node_reports_the_playground_with_the_measured_neck_angle():
    tilt = 0.6
    frame = Renderer(CAMERA).render(PLAYGROUND, CameraPose(0, 0, 0, tilt), Lighting(0.9, 0.3), noise=3.0,
                                    rng=np.random.default_rng(0))
    joints = get_message("sensor_msgs/msg/JointState")(name=["torso_yaw", "neck_tilt"], position=[0.0, tilt])
    with start_node("blob_detector", "-r", "__ns:=/jimmy") as node, \
         TopicPublisher("/jimmy/camera/image_raw", "sensor_msgs/msg/Image", qos_profile_sensor_data) as images, \
         TopicPublisher("/jimmy/joint_states", "sensor_msgs/msg/JointState", qos_profile_sensor_data) as js, \
         TopicListener("/jimmy/blobs", "playmates_msgs/msg/BlobArray", qos_profile_sensor_data) as blobs:
        node.wait_for_line("detecting pink", timeout=40)
        images.wait_for_subscribers(1)
        js.wait_for_subscribers(1)
        blobs.wait_for_publishers(1)
        stamp = 1000.0

        def tick(debug=None) -> bool:
            nonlocal stamp
            js.publish(joints)
            js.spin_for(0.02)
            stamp += 0.1
            images.publish(image_msg(frame.image, stamp))
            blobs.spin_for(0.1)
            if debug is not None:
                debug.spin_for(0.01)
            return any(abs(m.neck_angle - tilt) < 1e-6 for m in blobs.messages) and (debug is None or bool(debug.messages))

        wait_until(tick, 15, interval=0.0, what="blobs computed with the measured neck angle")
        # Nobody looks at the debug image yet: it is not drawn.
        assert node.count_lines("publishing blobs/debug_image") == 0
        with TopicListener("/jimmy/blobs/debug_image", "sensor_msgs/msg/Image", qos_profile_sensor_data) as debug:
            debug.wait_for_publishers(1)
            wait_until(lambda: tick(debug), 15, interval=0.0, what="a debug image once subscribed")
        assert node.count_lines("publishing blobs/debug_image") == 1
    msg = next(m for m in blobs.messages if abs(m.neck_angle - tilt) < 1e-6)
    assert msg.header.frame_id == "camera"
    found = sorted((b.colour, b.size_class) for b in msg.blobs)
    assert found == [("green", "large"), ("green", "small"), ("pink", "large"), ("pink", "small")]
    for b in msg.blobs:
        truth = next(t for t in frame.truth if t.colour == b.colour and t.size_class == b.size_class)
        assert math.hypot(b.centroid_x - truth.visible_centroid[0], b.centroid_y - truth.visible_centroid[1]) < 3
        assert abs(b.distance - truth.distance) < 0.08 * truth.distance
    shown = image_to_bgr(debug.messages[-1])
    assert shown.shape == frame.image.shape and not np.array_equal(shown, frame.image)


def test_sound_detector_node_turns_audio_chunks_into_events():
    rate, block = 16000, 512
    rng = np.random.default_rng(3)
    audio = synth.room_noise(rng, rate, 8.0, -50)
    onsets = [1.0, 3.5, 6.0]
    for at in onsets:
        audio = synth.mix_at_snr(audio, synth.rattle(rng, rate, duration=0.4), 10.0, at, rate)
    pcm = synth.to_int16(audio)
    chunk_type = get_message("playmates_msgs/msg/AudioChunk")
    t0 = 500.0
    with start_node("sound_detector", "-r", "__ns:=/jimmy") as node, \
         TopicPublisher("/jimmy/audio", "playmates_msgs/msg/AudioChunk", RELIABLE50) as pub, \
         TopicListener("/jimmy/sound_events", "playmates_msgs/msg/SoundEvent", RELIABLE10) as events:
        node.wait_for_line("listening on /jimmy/audio", timeout=40)
        pub.wait_for_subscribers(1)
        events.wait_for_publishers(1)
        for i, samples in enumerate(synth.chunks(pcm, block)):
            msg = chunk_type(sample_rate=rate, channels=1, samples=samples)
            start = t0 + i * block / rate
            msg.header.stamp.sec, msg.header.stamp.nanosec = int(start), int(round((start % 1) * 1e9))
            pub.publish(msg)
            if i % 10 == 0:
                pub.spin_for(0.02)  # pace it: the reliable writer keeps only the last 50 chunks
        events.wait_for(3, timeout=15)
        node.wait_for_line("sound at", timeout=5)
    heard = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 - t0 for m in events.messages]
    assert len(heard) == 3
    for got, want in zip(heard, onsets, strict=True):
        assert abs(got - want) <= block / rate
    assert all(2500 <= m.pitch <= 7000 and m.snr >= 10 and 0.2 < m.duration < 1.0 for m in events.messages)


def test_camera_node_plays_a_device_and_reopens_it_when_it_goes_away(tmp_path):
    # A video file stands in for the webcam: at its end reads fail as when a camera is
    # unplugged; removing it makes reopening fail until it is back.
    video = tmp_path / "webcam.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 30, (320, 240))
    for k in range(8):
        frame = np.full((240, 320, 3), 40 + 20 * k, np.uint8)
        writer.write(frame)
    writer.release()
    spare = tmp_path / "spare.avi"
    os.link(video, spare)
    with start_node("camera", "-r", "__ns:=/jimmy", "-p", f"device:={video}", "-p", "fps:=30.0",
                    "-p", "width:=320", "-p", "height:=240", "-p", "reopen_min:=0.2", "-p", "reopen_max:=0.4") as cam, \
         TopicListener("/jimmy/camera/image_raw", "sensor_msgs/msg/Image", qos_profile_sensor_data) as images, \
         TopicListener("/jimmy/camera/camera_info", "sensor_msgs/msg/CameraInfo", qos_profile_sensor_data) as infos:
        cam.wait_for_line("open: 320x240", timeout=40)
        images.wait_for_publishers(1)
        # The first pass of the 8 frames may be over before the camera's writer has matched this
        # reader (best effort); the video plays again at every reopen while the file is there.
        images.wait_for(1, timeout=20)
        cam.wait_for_line("reopening in", timeout=15)
        video.unlink()
        cam.wait_for_line("still unavailable", timeout=10)
        images.spin_for(0.3)  # take in what was sent before it went away
        before = len(images.messages)
        assert before >= 1
        os.link(spare, video)
        wait_until(lambda: cam.count_lines("open: 320x240") >= 2, 15, what="the camera reopened")
        images.wait_for(before + 4, timeout=15)
        infos.spin_for(0.3)
    msg = images.messages[-1]
    assert (msg.width, msg.height, msg.encoding, msg.header.frame_id) == (320, 240, "bgr8", "jimmy/camera_optical_frame")
    # Beside each image its calibration: hw/camera.yaml's 640x480 intrinsics halved, same stamp and frame.
    info = {(i.header.stamp.sec, i.header.stamp.nanosec): i for i in infos.messages}[
        (msg.header.stamp.sec, msg.header.stamp.nanosec)]
    assert (info.width, info.height, info.header.frame_id, info.distortion_model) == (
        320, 240, "jimmy/camera_optical_frame", "plumb_bob")
    assert list(info.k) == pytest.approx([277.15, 0, 159.5, 0, 277.15, 119.5, 0, 0, 1])
    assert image_to_bgr(msg).shape == (240, 320, 3)


@pytest.mark.parametrize("device, message", [
    ("/dev/video_does_not_exist", "no camera at /dev/video_does_not_exist: the path does not exist; video devices present:"),
    ("/dev/null", "camera '/dev/null' cannot be opened"),
])
def test_camera_node_missing_device_lists_what_is_present(device, message):
    with start_node("camera", "-p", f"device:={device}") as cam:
        assert cam.wait_exit(40) == 1
    assert message in cam.output
    present = sorted(p for p in os.listdir("/dev") if p.startswith("video"))
    assert (", ".join(f"/dev/{p}" for p in present) if present else "none") in cam.output


def test_microphone_node_says_what_to_install_or_which_devices_exist():
    try:
        import sounddevice  # noqa: F401
        portaudio = True
    except OSError:
        portaudio = False
    with start_node("microphone", "-p", "device:=no-such-microphone") as mic:
        code = mic.wait_exit(40)
    if not portaudio:
        assert code == 1 and "apt-get install libportaudio2" in mic.output
    else:
        assert code == 1 and "no audio input device named like 'no-such-microphone'" in mic.output
        assert "devices that can record:" in mic.output


def test_run_time_parameters_change_the_running_detectors():
    # The parameter callbacks, with the nodes in this process (set_parameters is what the
    # parameter services call on a robot).
    import rclpy
    from rclpy.parameter import Parameter

    from playmates.perception.templates import load_templates
    from playmates_ros.blob_detector import BlobDetectorNode
    from playmates_ros.sound_detector import SoundDetectorNode

    rclpy.init(args=[])
    try:
        blob = BlobDetectorNode()
        ok = blob.set_parameters([Parameter("pink.hue_min", value=150), Parameter("pink.hue_max", value=155)])
        assert all(r.successful for r in ok)
        assert blob.detector.templates.colours["pink"].hue_max == 155
        bad = blob.set_parameters([Parameter("green.saturation_min", value=300)])
        assert not bad[0].successful and "saturation_min=300 is outside 0..255" in bad[0].reason
        shipped = load_templates().colours["green"].saturation_min  # unchanged by the refused value
        assert blob.detector.templates.colours["green"].saturation_min == shipped
        assert blob.get_parameter("green.saturation_min").value == shipped
        # The template field issue 16 added is a parameter too.
        assert blob.set_parameters([Parameter("orange.saturation_core", value=190)])[0].successful
        assert blob.detector.templates.colours["orange"].saturation_core == 190
        sound = SoundDetectorNode()
        assert sound.set_parameters([Parameter("threshold_db", value=14.0)])[0].successful
        assert sound.detector.settings.threshold_db == 14.0
        bad = sound.set_parameters([Parameter("band_high", value=9000.0)])
        assert not bad[0].successful and "half the sample rate" in bad[0].reason
        blob.destroy_node()
        sound.destroy_node()
    finally:
        rclpy.shutdown()
