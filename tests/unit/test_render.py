"""The scene renderer: its ground truth agrees with the camera model and with its own pixels."""

from __future__ import annotations

import math

import numpy as np
import pytest

from playmates.perception.camera import load_camera
from playmates_sim.render import PALETTE, CameraPose, Lighting, Occluder, Renderer, SceneObject

CAMERA = load_camera()
BALL = SceneObject(0.7, 0.1, "pink", 0.06, "large-pink", "large")


@pytest.fixture(scope="module")
def renderer():
    return Renderer(CAMERA)


def test_truth_matches_the_camera_model_and_the_pixels(renderer):
    pose = CameraPose(0, 0, 0, 0.5)
    frame = renderer.render([BALL], pose)
    (t,) = frame.truth
    expected = CAMERA.project(CAMERA.base_to_optical(np.array([[0.7, 0.1, 0.06]]), 0.5))[0]
    assert t.projected == pytest.approx(tuple(expected), abs=1e-6)
    assert t.visible_fraction == 1.0 and t.visible_pixels == t.silhouette_pixels == np.count_nonzero(frame.labels == 0)
    ys, xs = np.nonzero(frame.labels == 0)
    assert t.visible_centroid == pytest.approx((xs.mean(), ys.mean()))
    assert math.hypot(t.visible_centroid[0] - expected[0], t.visible_centroid[1] - expected[1]) < 2
    assert t.distance == pytest.approx(0.7 - CAMERA.base_front)
    # The silhouette's area is that of the sphere's projected disc (small-angle check).
    rng = math.dist((0.7, 0.1, 0.06), CAMERA.camera_position(0.5))
    disc = math.pi * (CAMERA.fx * 0.06 / rng) ** 2
    assert t.silhouette_pixels == pytest.approx(disc, rel=0.08)
    hue_pixel = frame.image[int(t.projected[1]), int(t.projected[0])]
    assert hue_pixel[2] > hue_pixel[1]  # pink: red above green


def test_pose_in_the_world_frame(renderer):
    # Standing at (1, 0) facing back (yaw = pi), the ball at world (0.3, -0.1) is 0.7 ahead and 0.1 left.
    moved = renderer.render([SceneObject(0.3, -0.1, "pink", 0.06)], CameraPose(1.0, 0.0, math.pi, 0.5))
    home = renderer.render([BALL], CameraPose(0, 0, 0, 0.5))
    assert moved.truth[0].projected == pytest.approx(home.truth[0].projected, abs=1e-6)
    assert moved.truth[0].bearing == pytest.approx(home.truth[0].bearing, abs=1e-9)
    # Turning left moves the ball to the right of the image.
    turned = renderer.render([BALL], CameraPose(0, 0, 0.2, 0.5))
    assert turned.truth[0].projected[0] > home.truth[0].projected[0] + 50


def test_occluder_hides_part_and_truth_says_how_much(renderer):
    pose = CameraPose(0, 0, 0, 0.5)
    t_ball = renderer.render([BALL], pose).truth[0]
    bx, by = 0.7, 0.1
    for width, fraction_range in ((0.02, (0.55, 0.95)), (0.2, (0.0, 0.05))):
        frame = renderer.render([BALL], pose, occluders=[Occluder(bx - 0.2, by * (bx - 0.2) / bx, width, 0.5)])
        t = frame.truth[0]
        assert fraction_range[0] <= t.visible_fraction <= fraction_range[1]
        assert t.silhouette_pixels == t_ball.silhouette_pixels
        assert np.count_nonzero(frame.labels == -2) > 0
    # Behind the ball, a board hides nothing.
    frame = renderer.render([BALL], pose, occluders=[Occluder(bx + 0.2, by, 0.05, 0.5)])
    assert frame.truth[0].visible_fraction == 1.0


def test_light_level_gradient_and_noise(renderer):
    pose = CameraPose(0, 0, 0, 0.5)
    normal = renderer.render([], pose).image.astype(float)
    dim = renderer.render([], pose, Lighting(level=0.5)).image.astype(float)
    assert dim.mean() == pytest.approx(0.5 * normal.mean(), rel=0.02)
    uneven = renderer.render([], pose, Lighting(level=1.0, gradient=0.5)).image.astype(float)
    left, right = uneven[:, :100].mean(), uneven[:, -100:].mean()
    assert right > 2 * left
    noisy = renderer.render([], pose, noise=5.0, rng=np.random.default_rng(0)).image.astype(float)
    assert np.std(noisy - normal) == pytest.approx(5.0, rel=0.1)
    dark = renderer.render([BALL], pose, Lighting(level=0.0)).image
    assert dark.max() == 0


def test_objects_out_of_view_or_behind(renderer):
    pose = CameraPose(0, 0, 0, 0.5)
    frame = renderer.render([SceneObject(-0.5, 0.0, "green", 0.03), SceneObject(0.7, 2.0, "green", 0.03)], pose)
    assert [t.visible_pixels for t in frame.truth] == [0, 0]
    assert frame.truth[0].projected is None
    assert np.all(frame.labels == -1)


def test_nearer_object_hides_the_farther(renderer):
    pose = CameraPose(0, 0, 0, 0.5)
    near = SceneObject(0.6, 0.0, "green", 0.10)
    far = SceneObject(0.9, 0.0, "pink", 0.06)
    frame = renderer.render([far, near], pose)
    assert frame.truth[0].visible_fraction < 0.9 and frame.truth[1].visible_fraction == 1.0


def test_palette_and_resolution():
    small = Renderer(CAMERA.scaled(320, 240)).render([BALL], CameraPose(0, 0, 0, 0.5))
    assert small.image.shape == (240, 320, 3) and small.labels.shape == (240, 320)
    assert {"pink", "blue", "green", "orange"} <= set(PALETTE)
    bgr = Renderer(CAMERA).render([SceneObject(0.7, 0.0, (10, 200, 10), 0.06)], CameraPose(0, 0, 0, 0.5))
    assert bgr.truth[0].colour == "" and bgr.truth[0].visible_pixels > 0


def test_surfaces_lie_on_the_floor_in_the_world_frame(renderer):
    from playmates_sim.render import SURFACE_LABEL, Surface, Texture

    pose = CameraPose(0, 0, 0, 0.5)
    book = Surface(0.7, 0.1, 0.2, 0.15, Texture("plain", (50, 80, 125)), name="book")
    frame = renderer.render([BALL], pose, surfaces=[book])
    on_book = frame.labels == SURFACE_LABEL
    assert on_book.any() and not np.any(frame.labels[on_book] >= 0)
    # The ball rests on the book: it hides part of it, and the book's pixels carry its colour.
    assert np.count_nonzero(frame.labels == 0) == renderer.render([BALL], pose).truth[0].visible_pixels
    mean = frame.image[on_book].mean(axis=0)
    assert mean[2] > mean[1] > mean[0]  # brown: red over green over blue
    # Turning the robot moves the book through the image as the world would.
    turned = renderer.render([], CameraPose(0, 0, 0.2, 0.5), surfaces=[book])
    cols = np.nonzero((turned.labels == SURFACE_LABEL).any(axis=0))[0]
    assert cols.mean() > np.nonzero(on_book.any(axis=0))[0].mean() + 50


def test_textures_tint_and_vignette(renderer):
    from playmates_sim.render import Surface, Texture, camera_effects

    pose = CameraPose(0, 0, 0, 0.5)
    wood = Surface(0.9, 0.0, 2.0, 2.0, Texture("wood", (105, 155, 200), (75, 120, 170), 0.008, seed=1))
    table = renderer.render([], pose, surfaces=[wood]).image
    again = Renderer(CAMERA).render([], pose, surfaces=[wood]).image
    assert np.array_equal(table, again)  # the grain comes from the seed
    assert table[300:, :, 2].std() > 4  # grain, not a flat colour
    warm = renderer.render([], pose, Lighting(tint=(0.9, 1.0, 1.1)), surfaces=[wood]).image.astype(float)
    ratio = warm.reshape(-1, 3).mean(axis=0) / table.astype(float).reshape(-1, 3).mean(axis=0)
    assert ratio[0] == pytest.approx(0.9, abs=0.02) and ratio[2] > 1.05
    vignetted = renderer.render([], pose, Lighting(vignette=0.4)).image.astype(float)
    plain = renderer.render([], pose).image.astype(float)
    assert vignetted[:40, :40].mean() < 0.8 * plain[:40, :40].mean()
    assert vignetted[230:250, 310:330].mean() == pytest.approx(plain[230:250, 310:330].mean(), rel=0.02)
    jpeg = camera_effects(table, blur=0.8, jpeg_quality=80)
    assert jpeg.shape == table.shape and 0 < np.abs(jpeg.astype(int) - table).mean() < 6


def test_default_frames_do_not_change_with_the_new_options():
    pose = CameraPose(0.1, 0.05, 0.1, 0.45)
    a = Renderer(CAMERA).render([BALL], pose, Lighting(0.8, 0.3), noise=3.0, occluders=[Occluder(0.5, 0.05, 0.02, 0.4)],
                        rng=np.random.default_rng(1))
    b = Renderer(CAMERA).render([BALL], pose, Lighting(0.8, 0.3, tint=(1.0, 1.0, 1.0), vignette=0.0), noise=3.0,
                        occluders=[Occluder(0.5, 0.05, 0.02, 0.4)], rng=np.random.default_rng(1), surfaces=())
    assert np.array_equal(a.image, b.image) and np.array_equal(a.labels, b.labels)
