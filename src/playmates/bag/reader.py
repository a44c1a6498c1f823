"""Reading rosbag2 bags (MCAP storage): rosbags' reader, and a salvage path for damaged files.

An intact bag is read with ``rosbags.rosbag2.Reader``. Every chunk of an MCAP file is checked
first (:mod:`playmates.bag.chunks`): a chunk damaged in the middle of a file is skipped with a
warning that names it and what it held, every other chunk is read, and the counts shown are
the readable ones. A recorder that was killed (power cut, SIGKILL) leaves an MCAP file without
its summary and footer, and maybe no metadata.yaml; rosbags refuses such a file, so
:class:`BagReader` then walks the file record by record and keeps every readable chunk, skipping
damaged ones, with a warning that says how much was kept. metadata.yaml's counts are checked
against the MCAP file's (a ``message_count: -7`` is reported, and the file's count shown).
Anything that cannot be read at all is a :class:`BagError` naming the file and the problem.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from contextlib import suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2 import Reader
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.metadata import parse_qos

from playmates.bag.chunks import FileCheck, StreamScan, check_file, iter_messages, stream_file
from playmates.bag.errors import BagError

METADATA = "metadata.yaml"
_MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass
class TopicRecord:
    """One topic of a bag, as ``ros2 bag info`` lists it."""

    name: str
    type: str
    serialization_format: str = "cdr"
    offered_qos_profiles: list[Qos] = field(default_factory=list)
    type_hash: str = ""
    msgdef: str = ""
    count: int = 0

    @property
    def is_service_event(self) -> bool:
        """A service's event topic (``/srv/_service_event``, type ``pkg/srv/X_Event``), as rosbag2 tells them."""
        return "/srv/" in self.type and self.type.endswith("_Event") and self.name.endswith("/_service_event")

    @property
    def service_name(self) -> str:
        return self.name.removesuffix("/_service_event")

    @property
    def service_type(self) -> str:
        return self.type.removesuffix("_Event")


@dataclass
class BagInfo:
    """What a bag holds (``playmates bag info``)."""

    path: Path
    files: list[Path]
    storage_id: str
    ros_distro: str
    start_ns: int
    end_ns: int
    message_count: int
    topics: list[TopicRecord]
    warnings: list[str] = field(default_factory=list)

    @property
    def duration_ns(self) -> int:
        """From the first to the last message."""
        return max(0, self.end_ns - self.start_ns) if self.message_count else 0

    @property
    def size_bytes(self) -> int:
        """Bytes on disk of the storage files."""
        return sum(f.stat().st_size for f in self.files if f.exists())

    def topic(self, name: str) -> TopicRecord:
        """The topic called ``name``; BagError listing the topics if there is none."""
        for topic in self.topics:
            if topic.name == name:
                return topic
        raise BagError(
            f"topic {name} is not in the bag {self.path}; it has: {', '.join(t.name for t in self.topics) or 'no topics'}"
        )


# --------------------------------------------------------------------------- salvage


_Scan = StreamScan  # what walking one MCAP file found


def _stream_records(path: Path, scan: _Scan, want_messages: bool) -> Iterator[tuple[int, int, bytes]]:
    """Every readable message of ``path`` in file order as (channel id, log time, data).

    Damaged chunks are skipped and listed in ``scan.problems``; BagError when the file is not
    MCAP at all.
    """
    with path.open("rb") as stream:
        head = stream.read(len(_MCAP_MAGIC))
    if head != _MCAP_MAGIC:
        raise BagError(
            f"{path} is not an MCAP file (it starts with {head[:8]!r}, not the MCAP magic); "
            "the bag's storage file is corrupted or of another format"
        )
    yield from stream_file(path, scan, want_messages)


def _scan_topics(scan: _Scan) -> list[TopicRecord]:
    topics = []
    for cid, channel in sorted(scan.channels.items()):
        schema = scan.schemas.get(channel.schema_id)
        qos_text = channel.metadata.get("offered_qos_profiles", "")
        try:
            qos = parse_qos(qos_text) if qos_text else []
        except (ReaderError, KeyError, TypeError, ValueError, AttributeError, yaml.YAMLError):
            qos = []  # a garbled QoS text: the player then uses its default profile
        topics.append(
            TopicRecord(
                name=channel.topic,
                type=schema.name if schema else "",
                serialization_format=channel.message_encoding,
                offered_qos_profiles=qos,
                type_hash=channel.metadata.get("topic_type_hash", ""),
                msgdef=schema.data.decode("utf-8", errors="replace") if schema else "",
                count=scan.counts.get(cid, 0),
            )
        )
    return topics


# --------------------------------------------------------------------------- metadata


def _read_metadata(path: Path) -> dict[str, Any]:
    """metadata.yaml's ``rosbag2_bagfile_information``; BagError naming the file and the key."""
    meta = path / METADATA
    try:
        data = yaml.safe_load(meta.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise BagError(f"{meta} cannot be read: {exc}") from None
    except yaml.YAMLError as exc:
        raise BagError(
            f"{meta} is corrupted (not valid YAML: {' '.join(str(exc).split())}); "
            f"`playmates bag reindex {path}` rebuilds it from the MCAP file"
        ) from None
    info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagError(
            f"{meta} has no 'rosbag2_bagfile_information' mapping, so it is not rosbag2 metadata; "
            f"`playmates bag reindex {path}` rebuilds it from the MCAP file"
        )
    for key in ("version", "storage_identifier", "relative_file_paths", "topics_with_message_count"):
        if key not in info:
            raise BagError(f"{meta} lacks the key {key!r}; `playmates bag reindex {path}` rebuilds it from the MCAP file")
    files = info["relative_file_paths"]
    if not isinstance(files, list) or not files or not all(isinstance(f, str) for f in files):
        raise BagError(f"{meta}: 'relative_file_paths' must list the storage files, got {files!r}")
    if not isinstance(info["topics_with_message_count"], (list, type(None))):
        raise BagError(f"{meta}: 'topics_with_message_count' must be a list")
    if info["storage_identifier"] not in ("mcap", "sqlite3"):
        raise BagError(f"{meta}: storage {info['storage_identifier']!r} is not supported (mcap or sqlite3)")
    missing = [name for name in info["relative_file_paths"] if not (path / Path(name).name).exists()]
    if missing:
        raise BagError(f"{path}: the storage file(s) {', '.join(missing)} listed in {METADATA} are missing")
    return info


def _metadata_topics(info: dict[str, Any], meta: Path) -> dict[str, TopicRecord]:
    topics: dict[str, TopicRecord] = {}
    try:
        for item in info["topics_with_message_count"] or []:
            tm = item["topic_metadata"]
            topics[tm["name"]] = TopicRecord(
                name=tm["name"],
                type=tm["type"],
                serialization_format=tm.get("serialization_format", "cdr"),
                offered_qos_profiles=parse_qos(tm.get("offered_qos_profiles") or []),
                type_hash=tm.get("type_description_hash", "") or "",
                count=int(item.get("message_count", 0)),
            )
    except (KeyError, TypeError, ValueError, ReaderError) as exc:
        raise BagError(f"{meta}: a topic entry is malformed ({type(exc).__name__}: {exc})") from None
    return topics


def _metadata_count_problems(meta: dict[str, Any] | None, path: Path, stated: dict[str, int] | None) -> list[str]:
    """Warnings for metadata.yaml counts that are not counts, or not the MCAP file's counts."""
    if meta is None:
        return []
    where = path / METADATA
    fix = f"the counts shown are the MCAP file's; `playmates bag reindex {path}` rewrites {METADATA}"
    problems = []

    def bad(value: Any) -> bool:
        return isinstance(value, bool) or not isinstance(value, int) or value < 0

    total = meta.get("message_count")
    holds = f"; the MCAP file holds {sum(stated.values())}" if stated is not None else ""
    if "message_count" in meta and bad(total):
        problems.append(f"{where}: message_count {total!r} is not a count of messages{holds}; {fix}")
    elif stated is not None and isinstance(total, int) and total != sum(stated.values()):
        problems.append(f"{where}: message_count {total} differs from the MCAP file's {sum(stated.values())}; {fix}")
    for item in meta.get("topics_with_message_count") or []:
        if not isinstance(item, dict) or not isinstance(item.get("topic_metadata"), dict):
            continue
        name, count = item["topic_metadata"].get("name"), item.get("message_count", 0)
        if bad(count):
            problems.append(f"{where}: topic {name} has message_count {count!r}, not a count of messages; {fix}")
        elif stated is not None and name in stated and count != stated[name]:
            problems.append(f"{where}: topic {name} has message_count {count}, the MCAP file {stated[name]}; {fix}")
    return problems


# --------------------------------------------------------------------------- the reader


class BagReader:
    """A bag opened for info and playback; use as a context manager."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._reader: Reader | None = None
        self._salvage_files: list[Path] = []
        self._salvage_scans: dict[Path, _Scan] = {}
        self._salvage_checks: dict[Path, FileCheck] = {}
        self._checks: list[FileCheck] = []  # set when damaged chunks are read around
        self.info = self._open()

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Release the files."""
        if self._reader is not None:
            with suppress(Exception):
                self._reader.close()
            self._reader = None

    # -- opening

    def _open(self) -> BagInfo:
        path = self.path
        if not path.exists():
            raise BagError(f"bag {path} does not exist")
        if path.is_file():
            if path.suffix != ".mcap":
                raise BagError(f"{path} is neither a rosbag2 bag directory nor an .mcap file")
            if path.stat().st_size == 0:
                raise BagError(f"{path} is empty or missing: the bag holds no data")
            try:
                reader = Reader(path)
                reader.open()
            except (ReaderError, OSError, struct.error, ValueError, KeyError) as exc:
                return self._salvage(path, [path], None, f"rosbags cannot open it ({exc})")
            self._reader = reader
            topics = [
                TopicRecord(
                    name=c.topic,
                    type=c.msgtype,
                    serialization_format=getattr(c.ext, "serialization_format", "cdr"),
                    offered_qos_profiles=list(getattr(c.ext, "offered_qos_profiles", [])),
                    type_hash=c.digest or "",
                    msgdef=c.msgdef.data,
                    count=c.msgcount,
                )
                for c in reader.connections
            ]
            count = reader.message_count
            return self._checked(BagInfo(path, [path], "mcap", "", reader.start_time if count else 0,
                                         reader.end_time - 1 if count else 0, count, topics), None)  # fmt: skip
        meta = path / METADATA
        if not meta.exists():
            files = sorted(path.glob("*.mcap"))
            if not files:
                raise BagError(f"{path} is not a rosbag2 bag: it has neither {METADATA} nor an .mcap file")
            return self._salvage(
                path, files, None, f"{meta} is missing (the recorder did not finish); read the topics from the MCAP file"
            )
        info = _read_metadata(path)
        files = [path / Path(name).name for name in info["relative_file_paths"]]
        try:
            reader = Reader(path)
            reader.open()
        except (ReaderError, FileNotFoundError, OSError, struct.error, ValueError, KeyError) as exc:
            if info["storage_identifier"] != "mcap":
                raise BagError(f"{path}: cannot read the bag: {exc}") from None
            return self._salvage(path, files, info, f"rosbags cannot open it ({exc})")
        self._reader = reader
        topics_meta = _metadata_topics(info, meta)
        topics = []
        for conn in reader.connections:
            record = topics_meta.get(conn.topic) or TopicRecord(conn.topic, conn.msgtype)
            record.msgdef = conn.msgdef.data
            record.count = conn.msgcount
            topics.append(record)
        count = reader.message_count
        return self._checked(BagInfo(
            path=path,
            files=files,
            storage_id=str(info["storage_identifier"]),
            ros_distro=str(info.get("ros_distro") or ""),
            start_ns=reader.start_time if count else 0,
            end_ns=reader.end_time - 1 if count else 0,
            message_count=count,
            topics=topics,
        ), info)

    def _checked(self, info: BagInfo, meta: dict[str, Any] | None) -> BagInfo:
        """Check every chunk of the MCAP files: skip damaged ones, show the files' own counts."""
        if info.storage_id != "mcap":
            info.warnings += _metadata_count_problems(meta, info.path, None)
            return info
        checks = [check_file(file) for file in info.files]
        if any(check is None for check in checks):
            info.warnings += _metadata_count_problems(meta, info.path, None)
            return info
        stated: dict[str, int] = {}
        readable: dict[str, int] = {}
        for check in checks:
            for cid, channel in check.channels.items():
                stated[channel.topic] = stated.get(channel.topic, 0) + check.stated_counts.get(cid, 0)
                readable[channel.topic] = readable.get(channel.topic, 0) + check.counts.get(cid, 0)
        info.warnings += _metadata_count_problems(meta, info.path, stated)
        for topic in info.topics:
            topic.count = readable.get(topic.name, 0)
        info.message_count = sum(readable.values())
        bad = [(check, problem) for check in checks for problem in check.bad]
        if not bad:
            return info
        kept, total = info.message_count, sum(stated.values())
        info.warnings = [
            f"{info.path}: {len(bad)} corrupted chunk(s) skipped; kept {kept} of {total} message(s); "
            f"`playmates bag reindex {info.path}` rewrites the bag without them",
            *(problem.describe(check.topics) for check, problem in bad),
            *info.warnings,
        ]
        good = [check for check in checks if check.counts]
        info.start_ns = min((c.start_ns for c in good), default=0)
        info.end_ns = max((c.end_ns for c in good), default=0)
        self._checks = checks
        if self._reader is not None:
            with suppress(Exception):
                self._reader.close()
            self._reader = None
        return info

    def _salvage(self, path: Path, files: list[Path], info: dict[str, Any] | None, why: str) -> BagInfo:
        warnings = []
        topics: dict[str, TopicRecord] = {}
        start, end, count = 2**63 - 1, 0, 0
        for file in files:
            if not file.exists() or file.stat().st_size == 0:
                raise BagError(f"{file} is empty or missing: the bag holds no data")
            with file.open("rb") as stream:
                is_mcap = stream.read(len(_MCAP_MAGIC)) == _MCAP_MAGIC
            check = check_file(file) if is_mcap else None
            if check is not None:
                # The MCAP summary is intact (only metadata.yaml is gone): read chunk by chunk with
                # its schemas and channels, so a damaged first chunk does not untype the rest.
                self._salvage_checks[file] = check
                scan = _Scan(check.schemas, check.channels, check.counts, check.start_ns, check.end_ns,
                             [p.describe(check.topics) for p in check.bad])
            else:
                scan = _Scan()
                for _ in _stream_records(file, scan, want_messages=False):
                    pass
            self._salvage_scans[file] = scan
            warnings.extend(scan.problems)
            for topic in _scan_topics(scan):
                if topic.name in topics:
                    topics[topic.name].count += topic.count
                else:
                    topics[topic.name] = topic
            if scan.counts:
                start, end = min(start, scan.start_ns), max(end, scan.end_ns)
                count += sum(scan.counts.values())
        if info is not None:
            # metadata.yaml knows the QoS and hashes even when the MCAP summary is gone.
            for name, meta_topic in _metadata_topics(info, path / METADATA).items():
                if name in topics:
                    topics[name].offered_qos_profiles = meta_topic.offered_qos_profiles or topics[name].offered_qos_profiles
                    topics[name].type_hash = meta_topic.type_hash or topics[name].type_hash
        kept = f"kept {count} message(s) on {len(topics)} topic(s) that are readable"
        warnings.insert(0, f"{path}: {why}; {kept}")
        self._salvage_files = files
        return BagInfo(
            path=path,
            files=files,
            storage_id="mcap",
            ros_distro=str((info or {}).get("ros_distro") or ""),
            start_ns=start if count else 0,
            end_ns=end if count else 0,
            message_count=count,
            topics=list(topics.values()),
            warnings=warnings,
        )

    @property
    def salvaged(self) -> bool:
        """Whether the bag was read record by record because it is damaged or incomplete."""
        return bool(self._salvage_files)

    # -- messages

    def messages(self, topics: set[str] | None = None, start_ns: int | None = None) -> Iterator[tuple[str, int, bytes]]:
        """``(topic, timestamp_ns, cdr_bytes)`` in time order (file order for a salvaged bag)."""
        if self._checks:
            for check in self._checks:
                names = check.topics
                ids = None if topics is None else {cid for cid, name in names.items() if name in topics}
                for channel_id, log_time, data in iter_messages(check, ids, start_ns):
                    yield names[channel_id], log_time, data
            return
        if self._reader is not None:
            conns = [c for c in self._reader.connections if topics is None or c.topic in topics]
            if not conns:
                return
            try:
                for conn, timestamp, data in self._reader.messages(connections=conns, start=start_ns):
                    yield conn.topic, timestamp, bytes(data)
            except (ReaderError, struct.error, ValueError, OSError) as exc:
                raise BagError(f"{self.info.files[0]}: corrupted data while reading messages: {exc}") from None
            return
        for file in self._salvage_files:
            if file in self._salvage_checks:
                check = self._salvage_checks[file]
                names = check.topics
                ids = None if topics is None else {cid for cid, name in names.items() if name in topics}
                for channel_id, log_time, data in iter_messages(check, ids, start_ns):
                    yield names[channel_id], log_time, data
                continue
            scan = _Scan()
            for channel_id, log_time, data in _stream_records(file, scan, want_messages=True):
                topic = scan.channels[channel_id].topic
                if (topics is None or topic in topics) and (start_ns is None or log_time >= start_ns):
                    yield topic, log_time, bytes(data)
