"""sound_detector: coin-rattle events from the microphone's audio chunks (Sect. 6.1).

Subscribes audio (playmates_msgs/AudioChunk), publishes sound_events (playmates_msgs/SoundEvent)
when energy in the pitch band stays over the adaptive noise floor long enough. The defaults
come from hw/audio.yaml (``audio_file`` names another); every threshold is a parameter that can
be changed while the node runs.
"""

from __future__ import annotations

import math
import sys
from dataclasses import fields
from typing import Any

import numpy as np
from playmates_msgs.msg import AudioChunk
from playmates_msgs.msg import SoundEvent as SoundEventMsg
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.time import Time

from playmates.perception import PerceptionError
from playmates.perception.sound import SoundDetector, load_audio_config
from playmates_ros.qos import AUDIO, EVENTS
from playmates_ros.spin import run


class SoundDetectorNode(Node):
    """audio -> sound_events."""

    def __init__(self) -> None:
        super().__init__("sound_detector")
        audio_file = self.declare_parameter("audio_file", "").value
        _mic, settings = load_audio_config(audio_file or None)
        values = {}
        for f in fields(settings):
            if f.name == "sample_rate":
                continue  # taken from the chunks themselves
            default = getattr(settings, f.name)
            values[f.name] = self.declare_parameter(f.name, default).value
        self.detector = SoundDetector(settings.with_values(**values))
        self.add_on_set_parameters_callback(self.on_parameters)
        self.events_pub = self.create_publisher(SoundEventMsg, "sound_events", EVENTS)
        self.create_subscription(AudioChunk, "audio", self.on_audio, AUDIO)
        self._warned = set()
        st = self.detector.settings
        self.get_logger().info(
            f"listening on {self.resolve_topic_name('audio')} for {st.band_low:.0f}-{st.band_high:.0f} Hz "
            f"{st.threshold_db:.0f} dB over the floor for {st.min_duration:.2f} s")

    def on_parameters(self, params: list[Any]) -> Any:
        known = {f.name for f in fields(self.detector.settings)} - {"sample_rate"}
        values = {}
        for p in params:
            if p.name in known:
                values[p.name] = p.value
        if values:
            try:
                self.detector.update(**values)
            except (PerceptionError, TypeError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            self.get_logger().info(f"detector settings changed: {values}")
        return SetParametersResult(successful=True)

    def on_audio(self, msg: Any) -> None:
        rate = int(msg.sample_rate)
        if rate != self.detector.settings.sample_rate:
            try:
                self.detector.update(sample_rate=rate)
            except PerceptionError as exc:
                self._warn_once(("rate", rate), f"ignoring audio at {rate} Hz: {exc}")
                return
            self.get_logger().info(f"audio arrives at {rate} Hz; detector restarted for that rate")
        stamp = Time.from_msg(msg.header.stamp).nanoseconds * 1e-9
        try:
            samples = msg.samples if isinstance(msg.samples, np.ndarray) else np.frombuffer(msg.samples, np.int16)
            events = self.detector.feed(samples, stamp=stamp, channels=max(1, int(msg.channels)))
        except PerceptionError as exc:
            self._warn_once(("chunk", str(exc)), f"dropped an audio chunk: {exc}")
            return
        for ev in events:
            out = SoundEventMsg()
            out.header.frame_id = msg.header.frame_id
            out.header.stamp = Time(nanoseconds=int(round(ev.onset * 1e9))).to_msg()
            out.duration = float(ev.duration)
            out.pitch = float(ev.pitch)
            out.level = float(ev.level)
            out.snr = float(ev.snr) if math.isfinite(ev.snr) else 0.0
            self.events_pub.publish(out)
            self.get_logger().info(f"sound at {ev.onset:.3f} s: {ev.duration:.2f} s, {ev.pitch:.0f} Hz, "
                                   f"{ev.level:.1f} dBFS, {ev.snr:.1f} dB over the floor")

    def _warn_once(self, key: Any, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text)


def main(args: list[str] | None = None) -> int:
    try:
        return run(SoundDetectorNode, args)
    except PerceptionError as exc:
        print(f"sound_detector: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
