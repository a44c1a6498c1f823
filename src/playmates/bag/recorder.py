"""Recording topics into a rosbag2 bag (MCAP storage) through rclpy's raw subscriptions.

rosbags 0.11.9's ``Writer`` has an MCAP storage plugin (``StoragePlugin.MCAP``) that writes
rosbag2's own layout (profile ``ros2``, one schema per type with the ``ros2msg`` definition, one
channel per topic with ``offered_qos_profiles``, metadata.yaml with RIHS01 type hashes), so the
bag is written with it rather than by hand with the ``mcap`` package.

Samples arrive as serialized CDR bytes and are written untouched, stamped with the time they
were received (rosbag2's default). rosbags keeps up to 1 MiB of messages in memory before it
writes a chunk; the recorder closes the pending chunk every ``flush_interval`` seconds so that a
recorder that is killed loses at most that much (``playmates bag reindex`` repairs the file).
"""

from __future__ import annotations

import logging
import re
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.errors import WriterError

from playmates.bag.errors import BagError
from playmates.bag.qos import (
    describe,
    endpoint_profile,
    subscription_profile,
    to_rosbags,
)
from playmates.bag.types import message_definition, type_hash
from playmates.tools.errors import ToolError
from playmates.tools.interfaces import get_message

log = logging.getLogger("playmates.bag")

#: rosbag2 writes metadata version 9 in Jazzy.
BAG_VERSION = 9


def absolute(topic: str) -> str:
    """``chatter`` -> ``/chatter`` (bags store fully qualified names)."""
    return topic if topic.startswith("/") else "/" + topic


def is_hidden(topic: str) -> bool:
    """ROS 2's rule: any name token starting with ``_``."""
    return any(token.startswith("_") for token in topic.split("/"))


@dataclass
class _Recorded:
    topic: str
    typename: str
    connection: Any
    subscription: Any
    count: int = 0


class Recorder:
    """Subscribes to topics as they appear and writes what arrives into one bag."""

    def __init__(
        self,
        node: Any,
        output: str | Path,
        topics: Sequence[str] = (),
        *,
        all_topics: bool = False,
        exclude: str | None = None,
        include_hidden: bool = False,
        flush_interval: float = 1.0,
        on_message: Callable[[str], None] | None = None,
    ) -> None:
        if not all_topics and not topics:
            raise BagError("nothing to record: name topics, or pass -a for all topics")
        self.node = node
        self.output = Path(output)
        self.wanted = [absolute(t) for t in topics]
        self.all_topics = all_topics
        try:
            self.exclude = re.compile(exclude) if exclude else None
        except re.error as exc:
            raise BagError(f"--exclude {exclude!r} is not a regular expression: {exc}") from None
        self.include_hidden = include_hidden
        self.flush_interval = flush_interval
        self.on_message = on_message
        self.recorded: dict[str, _Recorded] = {}
        self._skipped: set[str] = set()
        self._lock = threading.Lock()
        self._writer: Writer | None = None
        self._last_flush = time.monotonic()
        self._can_flush = True
        #: Set when writing failed; the recording should stop (the CLI exits 1).
        self.error = ""

    # -- life cycle

    def open(self) -> None:
        """Create the bag directory (it must not exist yet)."""
        if self.output.exists():
            raise BagError(f"{self.output} exists already; choose another -o/--output (bags are never overwritten)")
        writer = Writer(self.output, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        try:
            writer.open()
        except (WriterError, OSError) as exc:
            raise BagError(f"cannot create the bag {self.output}: {exc}") from None
        self._writer = writer
        log.info("recording to %s", self.output)

    def close(self) -> None:
        """Stop the subscriptions, write the MCAP summary and metadata.yaml."""
        for rec in self.recorded.values():
            try:
                self.node.destroy_subscription(rec.subscription)
            except Exception:  # noqa: BLE001 - the node may be half torn down already on shutdown
                pass
        with self._lock:
            writer, self._writer = self._writer, None
            if writer is not None:
                try:
                    writer.close()
                except (WriterError, OSError) as exc:
                    raise BagError(f"cannot finish the bag {self.output}: {exc}") from None
        log.info("wrote %s: %d message(s) on %d topic(s)", self.output, self.message_count, len(self.recorded))

    def __enter__(self) -> Recorder:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(r.count for r in self.recorded.values())

    # -- discovery

    def wants(self, topic: str) -> bool:
        """Whether ``topic`` is to be recorded."""
        if topic in self.wanted:
            return True
        if not self.all_topics:
            return False
        if is_hidden(topic) and not self.include_hidden:
            return False
        return not (self.exclude and self.exclude.search(topic))

    def discover(self) -> list[str]:
        """Subscribe to every wanted topic that has a publisher now; return the new ones."""
        new = []
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.recorded or topic in self._skipped or not self.wants(topic):
                continue
            if self._subscribe(topic, types):
                new.append(topic)
        return new

    def missing(self) -> list[str]:
        """Named topics not subscribed yet (no publisher seen)."""
        return [t for t in self.wanted if t not in self.recorded and t not in self._skipped]

    def _subscribe(self, topic: str, types: Sequence[str]) -> bool:
        infos = self.node.get_publishers_info_by_topic(topic)
        if not infos:
            return False  # only subscribers so far: wait, so the QoS can follow the publishers
        typename = types[0]
        if len(types) > 1:
            log.warning("%s carries several types %s; recording %s only", topic, list(types), typename)
        try:
            msg_type = get_message(typename)
            msgdef = message_definition(typename)
            rihs01 = type_hash(typename)
        except (BagError, ToolError) as exc:
            self._skipped.add(topic)
            log.warning("not recording %s: %s", topic, exc)
            return False
        offers = [p for p in (endpoint_profile(i) for i in infos) if p is not None]
        profile = subscription_profile(offers)
        assert self._writer is not None
        with self._lock:
            connection = self._writer.add_connection(
                topic,
                typename,
                msgdef=msgdef,
                rihs01=rihs01,
                serialization_format="cdr",
                offered_qos_profiles=[to_rosbags(p) for p in offers],
            )
        rec = _Recorded(topic, typename, connection, None)
        rec.subscription = self.node.create_subscription(
            msg_type, topic, lambda data, r=rec: self._write(r, data), profile, raw=True
        )
        self.recorded[topic] = rec
        log.info("subscribed to %s (%s) with QoS %s", topic, typename, describe(profile))
        return True

    # -- writing

    def _write(self, rec: _Recorded, data: bytes) -> None:
        stamp = time.time_ns()
        with self._lock:
            if self._writer is None or self.error:
                return
            try:
                self._writer.write(rec.connection, stamp, data)
            except (WriterError, OSError) as exc:
                # Disk full or similar: stop taking data, but keep (and finish) what is written.
                self.error = f"cannot write to {self.output}: {exc}"
                log.error("%s; stopping the recording", self.error)
                return
            rec.count += 1
        if self.on_message is not None:
            self.on_message(rec.topic)

    def flush(self, force: bool = False) -> None:
        """Write the pending chunk to disk (called periodically), so a kill loses little."""
        now = time.monotonic()
        if not self._can_flush or (not force and now - self._last_flush < self.flush_interval):
            return
        self._last_flush = now
        with self._lock:
            storage = getattr(self._writer, "storage", None)
            if storage is None:
                return
            try:
                # rosbags' McapWriter: a chunk is only written when 1 MiB has accumulated.
                if storage.chunk.bio.tell():
                    storage.close_chunk()
                    storage.bio.flush()
            except OSError as exc:
                self.error = f"cannot write to {self.output}: {exc}"
                log.error("%s; stopping the recording", self.error)
            except AttributeError:
                self._can_flush = False
                log.warning("this rosbags version has no McapWriter.close_chunk(); data is flushed only at the end")
