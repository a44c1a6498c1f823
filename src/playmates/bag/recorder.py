"""Recording topics into a rosbag2 bag (MCAP storage) through rclpy's raw subscriptions.

rosbags 0.11.9's ``Writer`` has an MCAP storage plugin (``StoragePlugin.MCAP``) that writes
rosbag2's own layout (profile ``ros2``, one schema per type with the ``ros2msg`` definition, one
channel per topic with ``offered_qos_profiles``, metadata.yaml with RIHS01 type hashes), so the
bag is written with it rather than by hand with the ``mcap`` package.

Samples arrive as serialized CDR bytes and are written untouched, stamped with the time they
were received (rosbag2's default) or, with ``use_sim_time``, the /clock time (nothing is written
before the first /clock). rosbags keeps up to 1 MiB of messages in memory before it writes a
chunk; the recorder closes the pending chunk every ``flush_interval`` seconds so that a recorder
that is killed loses at most that much (``playmates bag reindex`` repairs the file).

Which topics are recorded follows rosbag2's RecordOptions (named topics, topic types, a regex,
all, and the exclusions on top); ``max_bag_size``/``max_bag_duration`` split the bag into
``<bag>_0.mcap``, ``<bag>_1.mcap``... as rosbag2 does (rosbags writes one file per Writer, so each
split is its own Writer and metadata.yaml is written for all of them at the end), and
``compression_mode`` file/message with zstd is rosbags' own.
"""

from __future__ import annotations

import logging
import re
import shutil
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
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
class RecordOptions:
    """What to record and how (rosbag2's RecordOptions and StorageOptions, as the CLI gives them)."""

    topics: Sequence[str] = ()
    all_topics: bool = False
    topic_types: Sequence[str] = ()
    regex: str = ""
    exclude_regex: str = ""
    exclude_topics: Sequence[str] = ()
    exclude_topic_types: Sequence[str] = ()
    include_hidden: bool = False
    include_unpublished: bool = False
    ignore_leaf_topics: bool = False
    max_bag_size: int = 0
    max_bag_duration: float = 0.0
    max_cache_size: int = 100 * 1024 * 1024
    compression_mode: str = "none"
    compression_format: str = ""
    use_sim_time: bool = False
    start_paused: bool = False
    custom_data: dict[str, str] = field(default_factory=dict)

    def selects_anything(self) -> bool:
        return bool(self.all_topics or self.topics or self.topic_types or self.regex)


@dataclass
class _Recorded:
    topic: str
    typename: str
    connection: Any
    subscription: Any
    msgdef: str = ""
    rihs01: str = ""
    offers: list[Any] = field(default_factory=list)
    count: int = 0


def _compile(pattern: str, flag: str) -> re.Pattern[str] | None:
    if not pattern:
        return None
    try:
        return re.compile(pattern)
    except re.error as exc:
        raise BagError(f"{flag} {pattern!r} is not a regular expression: {exc}") from None


class _SplitWriter:
    """One bag directory written as one or more MCAP files (rosbag2's splitting), through rosbags.

    Without splitting it is a plain rosbags Writer on the bag directory (one ``<bag>.mcap``).
    With splitting, each file is written by its own Writer in a hidden staging folder and moved
    to ``<bag>_<n>.mcap`` when it is closed; metadata.yaml then lists every file.
    """

    def __init__(self, output: Path, options: RecordOptions) -> None:
        self.output = output
        self.options = options
        self.split = bool(options.max_bag_size or options.max_bag_duration)
        self.writer: Writer | None = None
        self.index = 0
        self.files: list[dict[str, Any]] = []
        self.topics: dict[str, dict[str, Any]] = {}
        self._bytes = 0
        self._first_ns: int | None = None

    def _new_writer(self, path: Path) -> Writer:
        writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        mode = self.options.compression_mode.lower()
        if mode in ("file", "message"):
            writer.set_compression(CompressionMode[mode.upper()], CompressionFormat[self.options.compression_format.upper()])
        for key, value in self.options.custom_data.items():
            writer.set_custom_data(key, value)
        writer.open()
        return writer

    def open(self) -> None:
        if self.split:
            self.output.mkdir(parents=True)
            self.writer = self._new_writer(self._staging(0))
        else:
            self.writer = self._new_writer(self.output)

    def _staging(self, index: int) -> Path:
        return self.output / f".split-{index}"

    def add_connection(self, rec: _Recorded) -> Any:
        assert self.writer is not None
        return self.writer.add_connection(rec.topic, rec.typename, msgdef=rec.msgdef, rihs01=rec.rihs01,
                                          serialization_format="cdr",
                                          offered_qos_profiles=[to_rosbags(p) for p in rec.offers])

    def due(self, stamp: int, size: int) -> bool:
        """Whether this message starts a new file (the size or duration limit is reached)."""
        if not self.split or self._first_ns is None:
            return False
        if self.options.max_bag_size and self._bytes + size > self.options.max_bag_size:
            return True
        return bool(self.options.max_bag_duration) and stamp - self._first_ns >= self.options.max_bag_duration * 1e9

    def write(self, connection: Any, stamp: int, data: bytes) -> None:
        assert self.writer is not None
        self.writer.write(connection, stamp, data)
        self._bytes += len(data) + 31  # MCAP message record: opcode, length, header fields
        if self._first_ns is None:
            self._first_ns = stamp

    def rotate(self, recorded: Sequence[_Recorded]) -> None:
        """Close the current file and open the next one with the same topics."""
        self._close_current()
        self.index += 1
        self.writer = self._new_writer(self._staging(self.index))
        for rec in recorded:
            rec.connection = self.add_connection(rec)
        self._bytes, self._first_ns = 0, None
        log.info("split: now writing %s", self._name(self.index))

    def _name(self, index: int) -> str:
        return f"{self.output.name}_{index}.mcap"

    def _close_current(self) -> None:
        writer, self.writer = self.writer, None
        if writer is None:
            return
        writer.close()
        if not self.split:
            return
        staging = self._staging(self.index)
        meta = yaml.safe_load((staging / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        (produced,) = meta["relative_file_paths"]
        suffix = produced[len(staging.name) + len(".mcap"):]  # ".zstd" with file compression
        target = self._name(self.index) + suffix
        (staging / produced).replace(self.output / target)
        shutil.rmtree(staging)
        entry = dict(meta["files"][0], path=target)
        self.files.append(entry)
        for item in meta["topics_with_message_count"]:
            name = item["topic_metadata"]["name"]
            if name in self.topics:
                self.topics[name]["message_count"] += item["message_count"]
            else:
                self.topics[name] = item
        self._meta = meta

    @property
    def storage(self) -> Any:
        return getattr(self.writer, "storage", None)

    def close(self) -> None:
        self._close_current()
        if not self.split or not self.files:
            return
        starts = [f["starting_time"]["nanoseconds_since_epoch"] for f in self.files if f["message_count"]]
        ends = [f["starting_time"]["nanoseconds_since_epoch"] + f["duration"]["nanoseconds"]
                for f in self.files if f["message_count"]]
        start = min(starts) if starts else 0
        info = dict(self._meta)
        info.update(
            relative_file_paths=[f["path"] for f in self.files],
            files=self.files,
            starting_time={"nanoseconds_since_epoch": start},
            duration={"nanoseconds": (max(ends) - start) if ends else 0},
            message_count=sum(f["message_count"] for f in self.files),
            topics_with_message_count=list(self.topics.values()),
        )
        tmp = self.output / "metadata.yaml.tmp"
        tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
        tmp.replace(self.output / "metadata.yaml")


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
        options: RecordOptions | None = None,
        flush_interval: float = 1.0,
        on_message: Callable[[str], None] | None = None,
    ) -> None:
        if options is None:
            options = RecordOptions(topics=tuple(topics), all_topics=all_topics, exclude_regex=exclude or "",
                                    include_hidden=include_hidden)
        if not options.selects_anything():
            raise BagError("nothing to record: name topics, or pass -a for all topics")
        self.node = node
        self.output = Path(output)
        self.options = options
        self.wanted = [absolute(t) for t in options.topics]
        self.all_topics = options.all_topics
        self.regex = _compile(options.regex, "--regex")
        self.exclude = _compile(options.exclude_regex, "--exclude-regex")
        self.exclude_topics = {absolute(t) for t in options.exclude_topics}
        self.include_hidden = options.include_hidden
        self.flush_interval = flush_interval
        self.on_message = on_message
        self.recorded: dict[str, _Recorded] = {}
        self._skipped: set[str] = set()
        self._lock = threading.Lock()
        self._writer: _SplitWriter | None = None
        self._last_flush = time.monotonic()
        self._can_flush = True
        self.paused = options.start_paused
        #: Set when writing failed; the recording should stop (the CLI exits 1).
        self.error = ""

    # -- life cycle

    def open(self) -> None:
        """Create the bag directory (it must not exist yet)."""
        if self.output.exists():
            raise BagError(f"{self.output} exists already; choose another -o/--output (bags are never overwritten)")
        writer = _SplitWriter(self.output, self.options)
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

    def toggle_paused(self) -> None:
        """Pause a running recording or resume a paused one (rosbag2's SPACE key)."""
        self.paused = not self.paused
        log.info("Pausing recording." if self.paused else "Resuming recording.")

    # -- discovery

    def wants(self, topic: str, types: Sequence[str] = ()) -> bool:
        """Whether ``topic`` (of ``types``) is to be recorded, by rosbag2's topic filter rules."""
        opts = self.options
        if topic in self.exclude_topics or (self.exclude and self.exclude.search(topic)):
            return False
        if any(t in opts.exclude_topic_types for t in types):
            return False
        if topic in self.wanted:
            return True
        if is_hidden(topic) and not self.include_hidden:
            return False
        if self.all_topics:
            return True
        if any(t in opts.topic_types for t in types):
            return True
        return bool(self.regex and self.regex.search(topic))

    def discover(self) -> list[str]:
        """Subscribe to every wanted topic that has a publisher now; return the new ones."""
        new = []
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self.recorded or topic in self._skipped or not self.wants(topic, types):
                continue
            if self.options.ignore_leaf_topics and not self.node.count_subscribers(topic):
                continue
            if self._subscribe(topic, types):
                new.append(topic)
        return new

    def missing(self) -> list[str]:
        """Named topics not subscribed yet (no publisher seen)."""
        return [t for t in self.wanted if t not in self.recorded and t not in self._skipped]

    def _subscribe(self, topic: str, types: Sequence[str]) -> bool:
        infos = self.node.get_publishers_info_by_topic(topic)
        if not infos and not self.options.include_unpublished:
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
        rec = _Recorded(topic, typename, None, None, msgdef, rihs01, offers)
        with self._lock:
            rec.connection = self._writer.add_connection(rec)
        rec.subscription = self.node.create_subscription(
            msg_type, topic, lambda data, r=rec: self._write(r, data), profile, raw=True
        )
        self.recorded[topic] = rec
        log.info("subscribed to %s (%s) with QoS %s", topic, typename, describe(profile))
        return True

    # -- writing

    def _stamp(self) -> int | None:
        if not self.options.use_sim_time:
            return time.time_ns()
        clock = self.node.get_clock()
        now = clock.now().nanoseconds
        # rosbag2 writes nothing until the first /clock message arrived.
        return now if getattr(clock, "ros_time_is_active", False) and now > 0 else None

    def _write(self, rec: _Recorded, data: bytes) -> None:
        if self.paused:
            return
        stamp = self._stamp()
        if stamp is None:
            return
        with self._lock:
            if self._writer is None or self.error:
                return
            try:
                if self._writer.due(stamp, len(data)):
                    self._writer.rotate(list(self.recorded.values()))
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
        """Write the pending chunk to disk (called often): every ``flush_interval`` s, and as soon
        as it holds ``max_cache_size`` bytes (0: every call), so a kill loses little."""
        now = time.monotonic()
        if not self._can_flush:
            return
        with self._lock:
            storage = self._writer.storage if self._writer is not None else None
            if storage is None:
                return
            try:
                # rosbags' McapWriter: a chunk is only written when 1 MiB has accumulated.
                pending = storage.chunk.bio.tell()
                full = pending >= max(self.options.max_cache_size, 1)
                if not (force or full or now - self._last_flush >= self.flush_interval):
                    return
                self._last_flush = now
                if pending:
                    storage.close_chunk()
                    storage.bio.flush()
            except OSError as exc:
                self.error = f"cannot write to {self.output}: {exc}"
                log.error("%s; stopping the recording", self.error)
            except AttributeError:
                self._can_flush = False
                log.warning("this rosbags version has no McapWriter.close_chunk(); data is flushed only at the end")
