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
    # Three of them: two agree with each other, the third does not; two alone are not trusted.
    result = estimate(swapped[:3], PLAYGROUND.places, true, SETTINGS)
    assert isinstance(result, Rejection) and "only 2 of 3" in result.reason, result
    # Two alone, swapped: they agree on a pose 0.48 m to the side, more than two are trusted with.
    result = estimate(swapped[:2], PLAYGROUND.places, true, SETTINGS)
    assert isinstance(result, Rejection) and "two objects alone" in result.reason, result
    # Two blobs whose separation the layout cannot have.
    two = [Blob("green", "small", 0.4, 0.7), Blob("pink", "large", -0.4, 0.7)]
    assert isinstance(estimate(two, PLAYGROUND.places, true, SETTINGS), Rejection)
    # A fix farther from odometry than drift can make is refused.
    far = estimate(blobs, PLAYGROUND.places, Pose2D(0.0, 0.0, 1.6), SETTINGS)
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


# ---- in the behaviour machine: a scripted world whose odometry drifts -----------------------
from dataclasses import dataclass  # noqa: E402

from behaviour_rig import Rig  # noqa: E402
from behaviour_rig import settings as rig_settings  # noqa: E402

from playmates.behaviour.adapters import LearnerRole  # noqa: E402
from playmates.behaviour.fsm import Behaviour  # noqa: E402
from playmates.behaviour.roles import Choice  # noqa: E402
from playmates.behaviour.signals import ArmCommand  # noqa: E402

#: The rig's detector measures bearing from the base centre and distance from its front at 0.09 m.
RIG_GEOMETRY = Geometry(base_front=0.09, camera_x=0.0)


@dataclass
class DriftRig(Rig):
    """A rig whose wheel odometry drifts: turns read too large, straight drives read as turning.

    ``pose`` stays the truth (what the camera sees); the machine gets ``odom``.
    """

    odom: Pose2D = Pose2D(0.0, 0.0, 0.0)
    turn_scale: float = 1.0  # odometry yaw rate / true yaw rate
    curl: float = 0.0  # rad of false yaw per metre driven

    def step(self, dt: float = 0.05) -> None:
        v, w = self.velocity.linear, self.velocity.angular
        self.odometry = False
        super().step(dt)
        yaw = self.odom.yaw + w * dt * self.turn_scale + self.curl * abs(v) * dt
        self.odom = Pose2D(self.odom.x + v * dt * math.cos(yaw), self.odom.y + v * dt * math.sin(yaw), yaw)
        self.feed(self.fsm.on_odom(self.odom, self.now))


class FixedChoices(LearnerRole):
    """A learner whose choices are given, one after the other."""

    def __init__(self, choices: list[Choice]) -> None:
        from playmates.domain import physical_domain
        from playmates.strategies import Strategy

        super().__init__(Strategy("random"), physical_domain(), [p.id for p in PLAYGROUND.places], 0)
        self.choices = list(choices)

    def choose(self) -> Choice:
        return self.choices.pop(0) if len(self.choices) > 1 else self.choices[0]


CHOICES = [Choice("small-green", "poke", {"speed": "fast", "distance": "far"}),
           Choice("large-green", "grasp", {"width": "large", "distance": "middle"}),
           Choice("large-pink", "poke", {"speed": "slow", "distance": "far"}),
           Choice("small-pink", "grasp", {"width": "small", "distance": "middle"}),
           Choice("small-green", "grasp", {"width": "small", "distance": "far"})]


def drift_rig(localisation: Localisation | None, **kw) -> DriftRig:
    role = FixedChoices(CHOICES)
    s = rig_settings("jimmy", budget=len(CHOICES), max_retries=0, max_skips=0, localisation=localisation)
    return DriftRig(Behaviour(s, role, PLAYGROUND), **kw)


def where_it_acts(rig: DriftRig) -> list[tuple[str, float, float]]:
    """(object, distance to it along the heading from the base front, lateral offset) at each act."""
    acts: list[tuple[str, float, float]] = []
    original = rig._arm

    def arm(cmd: ArmCommand) -> None:
        if cmd.primitive in ("poke", "grasp"):
            place = PLAYGROUND.place(rig.fsm.attempt.choice.object_id)
            bx, by = to_odom(rig.pose, *to_odom(rig.fsm.home, place.x, place.y))
            acts.append((place.id, bx - 0.09, by))
        original(cmd)

    rig._arm = arm
    return acts


def test_drifting_odometry_is_corrected_from_the_objects_and_every_act_is_on_the_right_object(caplog):
    caplog.set_level("INFO", logger="playmates.behaviour.fsm")
    rig = drift_rig(Localisation(geometry=RIG_GEOMETRY), turn_scale=1.25, curl=0.25)
    acts = where_it_acts(rig)
    rig.start()
    rig.run_until(lambda: rig.fsm.state in ("done", "failed"), limit=400)
    assert rig.fsm.state == "done" and rig.failures() == [], rig.reports()[-3:]
    assert [a[0] for a in acts] == [c.object_id for c in CHOICES]
    nominal = {"close": 0.10, "middle": 0.17, "far": 0.24}
    for (object_id, ahead, aside), choice in zip(acts, CHOICES, strict=True):
        assert abs(ahead - nominal[choice.distance]) < 0.03 and abs(aside) < 0.04, (object_id, ahead, aside)
    corrections = [r.getMessage() for r in caplog.records if "re-localised" in r.getMessage()]
    assert corrections and rig.fsm.corrections == len(corrections)
    # Raw odometry ends far off; the corrected frame only carries the last trip home's drift.
    believed = compose(rig.fsm.origin, rig.odom)
    raw = compose(rig.fsm.home, rig.odom)
    error, raw_error = (math.hypot(p.x - rig.pose.x, p.y - rig.pose.y) for p in (believed, raw))
    assert raw_error > 0.25 and error < raw_error / 2, (error, raw_error)


def test_without_relocalisation_the_same_drift_fails_the_session():
    rig = drift_rig(None, turn_scale=1.25, curl=0.25)
    rig.start()
    rig.run_until(lambda: rig.fsm.state in ("done", "failed"), limit=400)
    assert rig.fsm.state == "failed"


def test_nothing_known_in_view_turns_in_place_to_search_then_relocalises():
    rig = drift_rig(Localisation(geometry=RIG_GEOMETRY))
    rig.pose = Pose2D(0.0, 0.0, -1.2)  # truly turned far right; odometry believes it faces the row
    acts = where_it_acts(rig)
    rig.start()
    rig.run_until(lambda: len(acts) >= 1 or rig.fsm.state in ("done", "failed"), limit=120)
    searches = [r for r in rig.reports() if r.state == "observe" and "to search" in r.detail]
    assert searches and "(1/4)" in searches[0].detail
    # Found two objects, knew from them where it stood, turned to the chosen one's known place.
    assert any("turning to its known place" in r.detail for r in rig.reports())
    assert acts and acts[0][0] == CHOICES[0].object_id and abs(acts[0][2]) < 0.04, acts


def test_search_is_bounded_then_object_not_seen():
    rig = drift_rig(Localisation(geometry=RIG_GEOMETRY, search=(0.5, -0.5)))
    rig.pose = Pose2D(0.0, 0.0, math.pi)  # facing away: nothing in view from any search heading
    rig.start()
    rig.run_until(lambda: rig.fsm.state in ("done", "failed"), limit=120)
    assert rig.failures() == ["object_not_seen"]
    assert "after 2 search turns" in next(r for r in rig.reports() if r.failure).detail


def test_turned_away_at_the_checkpoint_it_looks_around_relocalises_and_acts_on_the_right_object(caplog):
    caplog.set_level("INFO", logger="playmates.behaviour.fsm")
    rig = drift_rig(Localisation(geometry=RIG_GEOMETRY))
    acts = where_it_acts(rig)
    slipped = False
    rig.start()
    while not acts and rig.now < 120:
        rig.step()
        attempt = rig.fsm.attempt
        if not slipped and attempt is not None and attempt.phase == "check":
            # The wheels slipped on the way: truly turned 0.9 rad left, odometry none the wiser.
            slipped = True
            rig.pose = Pose2D(rig.pose.x, rig.pose.y, rig.pose.yaw + 0.9)
    assert slipped and acts, rig.reports()[-3:]
    messages = [r.getMessage() for r in caplog.records]
    assert any("no fix at the checkpoint" in m and "to look (1/4)" in m for m in messages), messages
    assert any("re-localised (approach" in m for m in messages)
    object_id, ahead, aside = acts[0]
    assert object_id == CHOICES[0].object_id and abs(ahead - 0.24) < 0.03 and abs(aside) < 0.04, acts


def test_wheels_that_do_not_turn_while_odometry_counts_are_named(caplog):
    caplog.set_level("INFO", logger="playmates.behaviour.fsm")

    @dataclass
    class StuckRig(DriftRig):
        """Odometry integrates what was commanded; the robot itself never moves."""

        def step(self, dt: float = 0.05) -> None:
            stay = self.pose
            super().step(dt)
            self.pose = stay

    rig = StuckRig(drift_rig(Localisation(geometry=RIG_GEOMETRY)).fsm)
    rig.start()
    rig.run_until(lambda: any("wheels turning" in r.getMessage() for r in caplog.records), limit=60)
    message = next(r.getMessage() for r in caplog.records if "wheels turning" in r.getMessage())
    assert "moved 0.00 m" in message
