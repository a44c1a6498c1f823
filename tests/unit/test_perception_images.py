"""Image message conversion and the camera driver's helpers, without DDS."""

from __future__ import annotations

import numpy as np
import pytest

from playmates.perception import PerceptionError
from playmates.perception.devices import Backoff, parse_device
from playmates.perception.images import fill_image, image_to_bgr
from playmates.tools.interfaces import get_message

Image = get_message("sensor_msgs/msg/Image")


def test_round_trip_and_other_encodings():
    bgr = np.random.default_rng(0).integers(0, 255, (6, 5, 3), dtype=np.uint8)
    msg = fill_image(Image(), bgr)
    assert (msg.width, msg.height, msg.step, msg.encoding) == (5, 6, 15, "bgr8")
    assert np.array_equal(image_to_bgr(msg), bgr)
    rgb = Image(height=6, width=5, encoding="rgb8", step=15, data=bgr[..., ::-1].tobytes())
    assert np.array_equal(image_to_bgr(rgb), bgr)
    mono = Image(height=2, width=2, encoding="mono8", step=4, data=bytes([1, 2, 0, 0, 3, 4, 0, 0]))  # padded rows
    assert image_to_bgr(mono)[:, :, 0].tolist() == [[1, 2], [3, 4]]


def test_bad_images_are_named():
    with pytest.raises(PerceptionError, match="encoding '16UC1' is not supported"):
        image_to_bgr(Image(height=1, width=1, encoding="16UC1", step=2, data=bytes(2)))
    with pytest.raises(PerceptionError, match="malformed image: 4x4 bgr8 step 12 with 10 bytes"):
        image_to_bgr(Image(height=4, width=4, encoding="bgr8", step=12, data=bytes(10)))


def test_backoff_doubles_to_its_maximum_and_resets():
    b = Backoff(0.5, 3.0)
    assert [b.delay() for _ in range(5)] == [0.5, 1.0, 2.0, 3.0, 3.0]
    b.reset()
    assert b.delay() == 0.5
    with pytest.raises(PerceptionError):
        Backoff(0.0, 1.0)


def test_device_parameter():
    assert parse_device("0") == 0 and parse_device("/dev/video2") == "/dev/video2"
    with pytest.raises(PerceptionError, match="camera device is empty"):
        parse_device(" ")
