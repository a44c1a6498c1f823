"""Re-localising from the objects: synthetic frames from the real camera model, known pose back."""

from __future__ import annotations

import math

import numpy as np
import pytest

from playmates.behaviour.localisation import (
    Fix,
    Geometry,
    Localisation,
    Rejection,
    compose,
    corrected_origin,
    estimate,
    inverse,
)
from playmates.behaviour.navigation import to_odom, wrap
from playmates.behaviour.places import load_playground
from playmates.behaviour.signals import Blob, Pose2D
from playmates.perception.camera import load_camera

PLAYGROUND = load_playground()
CAMERA = load_camera()
SIZES = {"small": 0.06, "large": 0.12}
TILT = 0.3  # the home pose's neck tilt (hw/<robot>.yaml), from which the row of objects is in view
SETTINGS = Localisation(geometry=Geometry.from_camera(CAMERA, TILT))


def frame(pose: Pose2D, tilt: float = TILT, *, rng: np.random.Generator | None = None,
          pixel_noise: float = 0.0, moved: dict[str, tuple[float, float]] | None = None) -> list[Blob]:
    """What the blob detector reports from ``pose`` (playground frame): project, then locate.

    Each sphere centre is projected through the pinhole model into a pixel (plus noise), and the
    pixel is located back on the floor with CameraModel.locate_sphere, as the detector does.
    """
    blobs = []
    for place in PLAYGROUND.places:
        x, y = (moved or {}).get(place.id, (place.x, place.y))
        bx, by = to_odom(pose, x, y)
        diameter = SIZES[place.features["size"]]
        optical = CAMERA.base_to_optical(np.array([[bx, by, diameter / 2]]), tilt)
        if optical[0, 2] <= 0.05:
            continue
        (u, v), = CAMERA.project(optical)
        if rng is not None:
            u, v = u + rng.normal(0.0, pixel_noise), v + rng.normal(0.0, pixel_noise)
        if not (0 <= u < CAMERA.width and 0 <= v < CAMERA.height):
            continue
        radius = CAMERA.fx * diameter / 2 / optical[0, 2]
        found = CAMERA.locate_sphere(u, v, radius, tilt, diameter=diameter)
        assert found is not None
        blobs.append(Blob(place.features["colour"], place.features["size"], found.bearing, found.distance))
    return blobs


def off_by(fix: Fix, pose: Pose2D) -> tuple[float, float]:
    return math.hypot(fix.pose.x - pose.x, fix.pose.y - pose.y), abs(wrap(fix.pose.yaw - pose.yaw))


JIMMY, JENNY = PLAYGROUND.home("jimmy"), PLAYGROUND.home("jenny")


@pytest.mark.parametrize("true", [JIMMY, Pose2D(0.1, -0.15, 0.25), Pose2D(-0.2, 0.2, -0.3), JENNY,
                                  Pose2D(1.75, 0.1, math.pi - 0.35)])
def test_a_drifted_pose_is_recovered_from_the_objects_in_view(true):
    # Odometry is off by 0.3 m and 0.4 rad (what a loaded minute of driving does).
    prior = compose(true, Pose2D(0.2, -0.22, 0.4))
    blobs = frame(true)
    assert len(blobs) >= 2
    fix = estimate(blobs, PLAYGROUND.places, prior, SETTINGS)
    assert isinstance(fix, Fix), fix
    shift, turn = off_by(fix, true)
    assert shift < 0.005 and turn < 0.005, (fix, true)
    assert fix.rejected == () and not fix.heading_only


def test_with_pixel_noise_the_pose_is_within_a_couple_of_centimetres():
    rng = np.random.default_rng(4)
    true = Pose2D(0.05, 0.1, -0.2)
    worst = (0.0, 0.0)
    for _ in range(30):
        fix = estimate(frame(true, rng=rng, pixel_noise=1.5), PLAYGROUND.places, JIMMY, SETTINGS)
        assert isinstance(fix, Fix), fix
        shift, turn = off_by(fix, true)
        worst = (max(worst[0], shift), max(worst[1], turn))
    # Drift is 0.2-0.4 m and 0.2-0.7 rad; what is left after a fix is a tenth of that.
    assert worst[0] < 0.04 and worst[1] < 0.05, worst


def test_a_moved_object_is_rejected_as_an_outlier_and_the_rest_still_fix_the_pose():
    true = Pose2D(0.0, 0.0, 0.0)  # all four in view
    blobs = frame(true, moved={"large-pink": (0.95, 0.30)})  # knocked 0.23 m away from its place
    assert len(blobs) == 4
    fix = estimate(blobs, PLAYGROUND.places, Pose2D(0.05, -0.05, 0.1), SETTINGS)
    assert isinstance(fix, Fix), fix
    assert fix.rejected == ("large-pink",) and "large-pink" not in fix.used and len(fix.used) == 3
    assert off_by(fix, true)[0] < 0.005 and off_by(fix, true)[1] < 0.005
    assert "outliers large-pink" in fix.describe(Pose2D(0.05, -0.05, 0.1))


def test_one_landmark_fixes_the_heading_keeping_the_odometry_position():
    true = Pose2D(0.0, 0.0, 0.45)  # turned so far left that only small-green is in view
    blobs = [b for b in frame(true) if (b.colour, b.size_class) == ("green", "small")]
    fix = estimate(blobs, PLAYGROUND.places, Pose2D(0.0, 0.0, 0.0), SETTINGS)
    assert isinstance(fix, Fix) and fix.heading_only and fix.used == ("small-green",)
    assert abs(wrap(fix.pose.yaw - true.yaw)) < 0.005 and (fix.pose.x, fix.pose.y) == (0.0, 0.0)
    # Where the position is off too, one bearing cannot say how much of the error is heading.
    far = estimate(blobs, PLAYGROUND.places, Pose2D(-0.3, 0.0, 0.0), SETTINGS)
    assert isinstance(far, Rejection) and "position is off" in far.reason
    off = estimate(blobs, PLAYGROUND.places, Pose2D(0.0, 0.0, 0.0), Localisation(single_landmark=False))
    assert isinstance(off, Rejection)


def test_inconsistent_or_absent_landmarks_give_no_fix_rather_than_a_wrong_one():
    true = Pose2D(0.0, 0.0, 0.0)
    blobs = frame(true)
    assert isinstance(estimate([], PLAYGROUND.places, true, SETTINGS), Rejection)
    unknown = [Blob("blue", "small", 0.1, 0.5), Blob("green", "", 0.0, 0.6), Blob("pink", "small", 0.0, math.nan)]
    assert estimate(unknown, PLAYGROUND.places, true, SETTINGS).reason == "no known object in view"
    # Every colour swapped (a mis-trained colour template): two pairs agree with each other but
    # no majority agrees with one pose.
    swapped = [Blob("pink" if b.colour == "green" else "green", b.size_class, b.bearing, b.distance) for b in blobs]
    result = estimate(swapped, PLAYGROUND.places, true, SETTINGS)
    assert isinstance(result, Rejection), result
    # Two blobs whose separation the layout cannot have.
    two = [Blob("green", "small", 0.4, 0.7), Blob("pink", "large", -0.4, 0.7)]
    assert isinstance(estimate(two, PLAYGROUND.places, true, SETTINGS), Rejection)
    # A fix farther from odometry than drift can make is refused.
    far = estimate(blobs, PLAYGROUND.places, Pose2D(0.0, 0.0, 1.2), SETTINGS)
    assert isinstance(far, Rejection) and "beyond what drift" in far.reason


def test_a_look_alike_blob_is_resolved_by_the_odometry_guess():
    true = Pose2D(0.0, 0.0, 0.0)
    blobs = frame(true)
    # A second small green blob (a reflection) far from where small-green should be.
    blobs.append(Blob("green", "small", -0.05, 0.3))
    fix = estimate(blobs, PLAYGROUND.places, Pose2D(0.05, 0.0, 0.05), SETTINGS)
    assert isinstance(fix, Fix) and off_by(fix, true)[0] < 0.005 and fix.rejected == ()


def test_the_corrected_origin_maps_the_odometry_pose_onto_the_fix():
    origin = PLAYGROUND.home("jenny")
    odom = Pose2D(0.35, -0.1, 0.3)
    fix = Pose2D(1.2, 0.05, 2.9)
    new = corrected_origin(fix, odom)
    got = compose(new, odom)
    assert math.isclose(got.x, fix.x, abs_tol=1e-12) and math.isclose(got.y, fix.y, abs_tol=1e-12)
    assert abs(wrap(got.yaw - fix.yaw)) < 1e-12
    back = compose(inverse(origin), origin)
    assert abs(back.x) < 1e-12 and abs(back.y) < 1e-12 and abs(back.yaw) < 1e-12
    # to_odom (what navigation maps known places with) agrees with the composed frame.
    place = PLAYGROUND.place("small-pink")
    ox, oy = to_odom(new, place.x, place.y)
    inv = compose(inverse(new), Pose2D(place.x, place.y, 0.0))
    assert math.isclose(ox, inv.x, abs_tol=1e-12) and math.isclose(oy, inv.y, abs_tol=1e-12)


def test_bad_settings_are_named():
    from playmates.behaviour import BehaviourError

    with pytest.raises(BehaviourError, match="max_shift"):
        Localisation(max_shift=-1.0).check()
    with pytest.raises(BehaviourError, match="search"):
        Localisation(search=(4.0,)).check()
