"""The webcam and its microphone as devices: opening them, and errors that say what exists.

The camera goes through OpenCV's VideoCapture (a V4L2 device index or path, or a video file),
the microphone through sounddevice (PortAudio). Both fail with a PerceptionError that names
the device asked for and lists the ones present, or says what to install.
"""

from __future__ import annotations

import glob
import os
from dataclasses import dataclass
from typing import Any

from playmates.perception import PerceptionError


def list_cameras() -> list[str]:
    """The video devices present (/dev/video*), sorted."""
    return sorted(glob.glob("/dev/video*"), key=lambda p: (len(p), p))


def _present() -> str:
    found = list_cameras()
    return ", ".join(found) if found else "none (is the webcam plugged in? `ls /dev/video*`)"


def parse_device(device: str | int) -> str | int:
    """A device parameter as VideoCapture wants it: an index for "0", a path otherwise."""
    if isinstance(device, int):
        return device
    text = str(device).strip()
    if not text:
        raise PerceptionError(f"camera device is empty; give an index (0) or a path; present: {_present()}")
    return int(text) if text.isdigit() else text


def open_camera(device: str | int, width: int, height: int, fps: float) -> tuple[Any, tuple[int, int, float]]:
    """Open a camera and ask for a resolution and frame rate; returns (capture, (w, h, fps) granted)."""
    import cv2

    dev = parse_device(device)
    if isinstance(dev, str) and not os.path.exists(dev):
        raise PerceptionError(f"no camera at {dev}: the path does not exist; video devices present: {_present()}")
    cap = cv2.VideoCapture(dev)
    if not cap.isOpened():
        cap.release()
        raise PerceptionError(f"camera {dev!r} cannot be opened (busy, not a video device, or no permission: "
                              f"is the user in group 'video'?); video devices present: {_present()}")
    cap.set(cv2.CAP_PROP_FRAME_WIDTH, width)
    cap.set(cv2.CAP_PROP_FRAME_HEIGHT, height)
    cap.set(cv2.CAP_PROP_FPS, fps)
    granted = (int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT)),
               float(cap.get(cv2.CAP_PROP_FPS)))
    return cap, granted


@dataclass
class Backoff:
    """Exponential reopen delays: first, first*2, ... up to ``maximum``; reset on success."""

    first: float = 0.5
    maximum: float = 5.0
    _next: float = 0.0

    def __post_init__(self) -> None:
        if not 0 < self.first <= self.maximum:
            raise PerceptionError(f"reopen backoff: need 0 < first ({self.first}) <= maximum ({self.maximum})")
        self._next = self.first

    def delay(self) -> float:
        """The delay before the next attempt (and double the one after)."""
        d = self._next
        self._next = min(self.maximum, self._next * 2)
        return d

    def reset(self) -> None:
        self._next = self.first


def import_sounddevice() -> Any:
    """Import sounddevice, turning a missing PortAudio into an error that says what to install."""
    try:
        import sounddevice
    except OSError as exc:  # sounddevice raises OSError when libportaudio cannot be loaded
        raise PerceptionError(f"the PortAudio library is missing ({exc}); install it with "
                              "`apt-get install libportaudio2` (scripts/bootstrap.sh does this when run as root)") from None
    return sounddevice


def input_devices(sd: Any) -> list[tuple[int, str, int, float]]:
    """(index, name, input channels, default rate) of every device that can record."""
    return [(i, d["name"], int(d["max_input_channels"]), float(d["default_samplerate"]))
            for i, d in enumerate(sd.query_devices()) if d["max_input_channels"] > 0]


def _listing(devices: list[tuple[int, str, int, float]]) -> str:
    if not devices:
        return "none (no sound card with an input: is the webcam plugged in? `arecord -l`)"
    return "; ".join(f"[{i}] {name} ({ch} ch, {rate:.0f} Hz)" for i, name, ch, rate in devices)


def resolve_microphone(sd: Any, device: str | int, sample_rate: int, channels: int) -> int | None:
    """The sounddevice index for a device parameter ("" = default); checks rate and channels."""
    devices = input_devices(sd)
    text = str(device).strip()
    index: int | None
    if text == "":
        index = None
        if not devices:
            raise PerceptionError(f"no audio input device; devices that can record: {_listing(devices)}")
    elif text.isdigit():
        index = int(text)
        if index not in [d[0] for d in devices]:
            raise PerceptionError(f"audio device {index} does not exist or cannot record; "
                                  f"devices that can record: {_listing(devices)}")
    else:
        matches = [d for d in devices if text.lower() in d[1].lower()]
        if not matches:
            raise PerceptionError(f"no audio input device named like {text!r}; devices that can record: {_listing(devices)}")
        index = matches[0][0]
    try:
        sd.check_input_settings(device=index, samplerate=sample_rate, channels=channels, dtype="int16")
    except Exception as exc:  # sounddevice raises PortAudioError/ValueError with PortAudio's text
        raise PerceptionError(f"audio device {device or 'default'!s} cannot record {channels} ch int16 at "
                              f"{sample_rate} Hz ({exc}); devices that can record: {_listing(devices)}") from None
    return index
