"""microphone: the webcam's microphone as playmates_msgs/AudioChunk on audio.

Parameters: ``device`` (sounddevice name substring or index; "" = default input),
``sample_rate``, ``channels``, ``block_size`` (samples per chunk), ``frame_id``; defaults from
hw/audio.yaml (``audio_file`` names another). A missing PortAudio library, a missing device or
an unsupported rate is an error that says what to install or which devices exist.
"""

from __future__ import annotations

import array
import queue
import sys
from typing import Any

import numpy as np
from playmates_msgs.msg import AudioChunk
from rclpy.duration import Duration
from rclpy.node import Node

from playmates.perception import PerceptionError
from playmates.perception.devices import import_sounddevice, resolve_microphone
from playmates.perception.sound import load_audio_config
from playmates_ros.qos import AUDIO
from playmates_ros.spin import run


class MicrophoneNode(Node):
    """Record blocks in PortAudio's thread, publish them from the executor's."""

    def __init__(self) -> None:
        super().__init__("microphone")
        audio_file = self.declare_parameter("audio_file", "").value
        mic, _settings = load_audio_config(audio_file or None, detector_required=False)
        self.device = str(self.declare_parameter("device", str(mic.get("device", ""))).value)
        self.rate = int(self.declare_parameter("sample_rate", int(mic.get("sample_rate", 16000))).value)
        self.channels = int(self.declare_parameter("channels", int(mic.get("channels", 1))).value)
        self.block = int(self.declare_parameter("block_size", int(mic.get("block_size", 512))).value)
        self.frame_id = str(self.declare_parameter("frame_id", "microphone").value)
        if self.rate <= 0 or self.channels <= 0 or self.block <= 0:
            raise PerceptionError(f"microphone: sample_rate, channels and block_size must be > 0, got "
                                  f"{self.rate}, {self.channels}, {self.block}")
        sd = import_sounddevice()
        index = resolve_microphone(sd, self.device, self.rate, self.channels)
        self.pub = self.create_publisher(AudioChunk, "audio", AUDIO)
        # PortAudio calls back in its own thread; a queue hands blocks to the executor thread.
        self.blocks: queue.Queue[tuple[np.ndarray, Any]] = queue.Queue(maxsize=200)
        self.overflows = 0
        self._reported = 0
        self.stream = sd.InputStream(device=index, samplerate=self.rate, channels=self.channels, dtype="int16",
                                     blocksize=self.block, callback=self._on_block)
        self.stream.start()
        self.create_timer(0.5 * self.block / self.rate, self.on_tick)
        self.get_logger().info(f"recording {self.device or 'default input'} at {self.rate} Hz, "
                               f"{self.channels} ch, {self.block} samples per chunk")

    def _on_block(self, data: np.ndarray, frames: int, _time: Any, status: Any) -> None:
        if status:
            self.overflows += 1
        stamp = self.get_clock().now() - Duration(nanoseconds=int(frames * 1e9 / self.rate))
        try:
            self.blocks.put_nowait((data.copy().reshape(-1), stamp))
        except queue.Full:
            self.overflows += 1

    def on_tick(self) -> None:
        if self.overflows > self._reported:
            self.get_logger().warning(f"audio overflow: {self.overflows - self._reported} block(s) lost or late "
                                      f"({self.overflows} so far); the machine is too busy or block_size too small")
            self._reported = self.overflows
        while True:
            try:
                samples, stamp = self.blocks.get_nowait()
            except queue.Empty:
                return
            msg = AudioChunk()
            msg.header.stamp = stamp.to_msg()
            msg.header.frame_id = self.frame_id
            msg.sample_rate = self.rate
            msg.channels = self.channels
            # array.array: what rclpy's int16[] setter takes without a per-element check.
            msg.samples = array.array("h", samples.astype(np.int16, copy=False).tobytes())
            self.pub.publish(msg)

    def destroy_node(self) -> Any:
        stream = getattr(self, "stream", None)
        if stream is not None:
            stream.stop()
            stream.close()
        return super().destroy_node()


def main(args: list[str] | None = None) -> int:
    try:
        return run(MicrophoneNode, args)
    except PerceptionError as exc:
        print(f"microphone: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
