"""The virtual camera and microphone, read by the project's own detectors, and their faults."""

from __future__ import annotations

import numpy as np
import pytest

from playmates.perception.blobs import BlobDetector
from playmates.perception.camera import load_camera
from playmates.perception.sound import SoundDetector, load_audio_config
from playmates.perception.templates import load_templates
from playmates_sim import SimError
from playmates_sim.bodies import Body, load_robot
from playmates_sim.camera import VirtualCamera, camera_tilt
from playmates_sim.faults import FaultSchedule, parse_spec
from playmates_sim.layout import Pose, load_layout
from playmates_sim.microphone import VirtualMicrophone

LAYOUT = load_layout("playground")


@pytest.fixture(scope="module")
def detector():
    return BlobDetector(load_templates(), load_camera())


@pytest.mark.parametrize("robot", ["jimmy", "jenny"])
@pytest.mark.parametrize("neck", [0.15, 0.3, 0.45, 0.6])
def test_blob_detector_finds_every_visible_object_from_home(detector, robot, neck):
    body = Body(load_robot(robot), LAYOUT.homes[robot], {"neck_tilt": neck})
    camera = VirtualCamera(robot, seed=1)
    result = camera.render(body, LAYOUT.objects)
    visible = sorted(f"{t.size_class}-{t.colour}" for t in result.truth if t.visible_fraction > 0.5)
    assert len(visible) == 4  # the playground is laid out so that both robots see all four from home
    blobs = detector.detect(result.image, camera_tilt(body))
    assert sorted(f"{b.size_class}-{b.colour}" for b in blobs) == visible
    for truth in result.truth:
        match = [b for b in blobs if f"{b.size_class}-{b.colour}" == truth.id]
        assert abs(match[0].centroid_x - truth.visible_centroid[0]) < 4
        assert abs(match[0].centroid_y - truth.visible_centroid[1]) < 4


def test_looking_up_past_the_objects_sees_none(detector):
    body = Body(load_robot("jimmy"), LAYOUT.homes["jimmy"], {"neck_tilt": -0.5})
    result = VirtualCamera("jimmy").render(body, LAYOUT.objects)
    assert detector.detect(result.image, camera_tilt(body)) == []


def test_frames_follow_the_frame_rate_in_sim_time():
    camera = VirtualCamera("jimmy", fps=15)
    body = Body(load_robot("jimmy"), LAYOUT.homes["jimmy"], {"neck_tilt": 0.3})
    stamps = []
    for step in range(1, 401):  # 2 s in 5 ms steps
        now = step * 5_000_000
        if camera.due(now):
            stamps.append(camera.capture(now, body, LAYOUT.objects).stamp_ns)
    assert len(stamps) == 30
    assert np.allclose(np.diff(stamps), 1e9 / 15, atol=5e6)


def test_dark_drop_and_freeze_faults_fire_where_they_should(detector):
    faults = FaultSchedule([parse_spec("dark_frames:jimmy:at=1:duration=0.5"),
                            parse_spec("drop_frames:jimmy:at=2:duration=0.5"),
                            parse_spec("camera_freeze:jimmy:at=3:duration=0.5")])
    camera = VirtualCamera("jimmy", fps=10, faults=faults)
    body = Body(load_robot("jimmy"), LAYOUT.homes["jimmy"], {"neck_tilt": 0.3})
    frames = {}
    for step in range(1, 801):
        now = step * 5_000_000
        if camera.due(now):
            frames[round(now / 1e9, 2)] = camera.capture(now, body, LAYOUT.objects)
    dark = [f for t, f in frames.items() if 1.0 <= t < 1.5]
    assert dark and all(f.fault == "dark" and detector.detect(f.image, 0.3) == [] for f in dark)
    assert all(frames[t] is None for t in frames if 2.0 <= t < 2.5)
    frozen = [f for t, f in frames.items() if 3.0 <= t < 3.5]
    assert frozen and all(f.fault == "frozen" and f.image is frames[2.9].image for f in frozen)
    normal = [f for t, f in frames.items() if t >= 3.5]
    assert len(detector.detect(normal[0].image, 0.3)) == 4
    kinds = {e.split()[0] for _, e in faults.events}
    assert kinds == {"dark_frames", "drop_frames", "camera_freeze"}


def record(mic, seconds, speed=0.0):
    """``seconds`` more of the microphone's stream, in 5 ms sim steps."""
    blocks = []
    now = mic.next_index * 1_000_000_000 // mic.sample_rate
    end = now + seconds * 1e9
    while now < end:
        now += 5_000_000
        while mic.due(now):
            blocks.append(mic.block(speed))
    return blocks


def detect(blocks):
    _, settings = load_audio_config()
    det = SoundDetector(settings)
    events = []
    for b in blocks:
        events += det.feed(b.samples, b.stamp_ns / 1e9)
    return events + det.flush()


def test_a_rattle_is_heard_louder_by_the_closer_robot():
    near, far = VirtualMicrophone("jimmy", seed=1), VirtualMicrophone("jenny", seed=2)
    near.sound(1.0, 0.2)
    far.sound(1.0, 1.0)
    events_near, events_far = detect(record(near, 3.0)), detect(record(far, 3.0))
    assert len(events_near) == 1 and len(events_far) == 1
    assert abs(events_near[0].onset - 1.0) < 0.07
    assert events_near[0].level > events_far[0].level + 10  # 1/r: five times closer, ~14 dB


def test_background_and_servo_whine_alone_are_not_a_rattle():
    mic = VirtualMicrophone("jimmy", seed=3)
    blocks = record(mic, 2.0, speed=0.0) + record(mic, 2.0, speed=6.0)
    assert detect(blocks) == []
    quiet = np.concatenate([b.samples for b in blocks[:40]]).astype(float)
    whine = np.concatenate([b.samples for b in blocks[-40:]]).astype(float)
    assert np.std(whine) > 3 * np.std(quiet)  # the whine is there while the servos move
    stamps = [b.stamp_ns for b in blocks]
    assert np.allclose(np.diff(stamps), 512 / 16000 * 1e9, atol=1)


def test_clipping_and_noise_burst_faults():
    faults = FaultSchedule([parse_spec("audio_clipping:jimmy:at=0.5:duration=0.5:gain=4000"),
                            parse_spec("noise_burst:jimmy:at=1.5:duration=0.3:level=-6")])
    mic = VirtualMicrophone("jimmy", faults=faults, seed=4)
    blocks = record(mic, 2.5)
    clipped = [b for b in blocks if b.fault == "clipped"]
    assert clipped and all(np.max(np.abs(b.samples.astype(int))) >= 32767 for b in clipped)
    burst = [b for b in blocks if b.fault == "noise_burst"]
    assert 8 <= len(burst) <= 11
    assert np.std(burst[0].samples) > 30 * np.std(blocks[0].samples)
    assert [k.split()[0] for _, k in faults.events][:1] == ["audio_clipping"]


def test_fault_specs_and_files_are_validated(tmp_path):
    with pytest.raises(SimError, match="kind"):
        parse_spec("blackout:jimmy")
    with pytest.raises(SimError, match="robot"):
        parse_spec("dark_frames:bob")
    with pytest.raises(SimError, match="servo"):
        parse_spec("servo_overload:jimmy:at=1")
    with pytest.raises(SimError, match="probability"):
        parse_spec("drop_frames:jimmy:probability=2")
    path = tmp_path / "faults.yaml"
    path.write_text("faults:\n  - {kind: servo_lost_reply, robot: jenny, servo: right_shoulder_pitch, at: 1, duration: 2, "
                    "probability: 0.5}\n")
    schedule = FaultSchedule.load(path)
    assert schedule.faults[0].servo == "right_shoulder_pitch"
    path.write_text("faults: {kind: dark_frames}\n")
    with pytest.raises(SimError, match="list"):
        FaultSchedule.load(path)


def test_partner_robot_stands_in_the_picture(detector):
    # Jenny right in front of Jimmy hides the two middle objects from him.
    jimmy = Body(load_robot("jimmy"), LAYOUT.homes["jimmy"], {"neck_tilt": 0.3})
    jenny = Body(load_robot("jenny"), Pose(0.45, 0.0, 3.14159), {})
    result = VirtualCamera("jimmy").render(jimmy, LAYOUT.objects, [jenny])
    hidden = sorted(t.id for t in result.truth if t.visible_fraction < 0.2)
    assert hidden == ["large-pink", "small-pink"]


def test_shipped_fault_files_load():
    from playmates_sim.layout import worlds_dir

    kinds = set()
    for path in sorted(worlds_dir().glob("faults-*.yaml")):
        kinds |= {f.kind for f in FaultSchedule.load(path).faults}
    from playmates_sim.faults import KINDS

    assert kinds == set(KINDS)  # between them, every kind of fault
