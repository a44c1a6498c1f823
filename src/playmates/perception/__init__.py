"""Perception of Sect. 6.1: colour-blob detection on the webcam image, pitch thresholding on its microphone.

One concern per module: ``templates`` (colour templates as data, hw/colours.yaml), ``camera``
(the pinhole model on the neck, hw/camera.yaml: bearing, distance and physical size of a blob),
``blobs`` (threshold, connected components, fragment merging, size class), ``calibration``
(derive a template from marked example images), ``sound`` (block-wise band energy over an
adaptive noise floor; one event per rattle), ``images`` (sensor_msgs/Image <-> numpy by field
name), ``devices`` (opening the webcam and its microphone, with errors that list what exists),
``cli`` (``playmates perception ...``). Nothing here imports ROS; the nodes in playmates_ros are
thin wrappers. docs/perception.md describes it.
"""

from __future__ import annotations

import os
from pathlib import Path

from playmates.errors import PlaymatesError


class PerceptionError(PlaymatesError):
    """A perception file, parameter, image, audio block or device that cannot be used; says which and the fix."""


#: The source tree's hw/ folder; PLAYMATES_HW_DIR overrides it (installed robots, tests).
_ROOT = Path(__file__).resolve().parents[3]


def hw_path(name: str) -> Path:
    """Return the path of a hardware description file, e.g. ``hw_path("colours.yaml")``."""
    base = os.environ.get("PLAYMATES_HW_DIR")
    return (Path(base) if base else _ROOT / "hw") / name


__all__ = ["PerceptionError", "hw_path"]
