"""``playmates bag info`` (the layout of ``ros2 bag info``) and ``playmates bag reindex``."""

from __future__ import annotations

import shutil
import time
from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.errors import WriterError

from playmates.bag.errors import BagError
from playmates.bag.reader import BagInfo, BagReader, TopicRecord
from playmates.bag.recorder import BAG_VERSION

_S = 1_000_000_000


def _size(n: int) -> str:
    """rosbag2's format_file_size: B without decimals, then KiB, MiB, GiB, TiB with one."""
    size, index = float(n), 0
    units = ("B", "KiB", "MiB", "GiB", "TiB")
    while size >= 1024 and index < 4:
        size /= 1024
        index += 1
    return f"{size:.{0 if index == 0 else 1}f} {units[index]}"


def _seconds(ns: int) -> str:
    sec, nsec = divmod(ns, _S)
    return f"{sec}.{nsec:09d}"


def _stamp(ns: int) -> str:
    sec, nsec = divmod(ns, _S)
    return time.strftime("%b %e %Y %H:%M:%S", time.localtime(sec)) + f".{nsec:09d} ({_seconds(ns)})"


#: rosbag2's indentation: the longest label ("Topic information: ") less one.
_INDENT = 19


def format_info(info: BagInfo, only_topic: bool = False) -> str:
    """The bag's summary as ``ros2 bag info`` prints it (rosbag2_py's format_bag_meta_data).

    It starts with an empty line and ends with ``Service information: `` (or, with
    ``only_topic``, after the topics), as there; print() it.
    """
    services = [t for t in info.topics if t.is_service_event]
    topics = [t for t in info.topics if not t.is_service_event]
    pad = " " * _INDENT
    out = ["", "Files:             " + (f"\n{pad}".join(f.name for f in info.files))]
    start = info.start_ns if info.message_count else 0
    out += [
        f"Bag size:          {_size(info.size_bytes)}",
        f"Storage id:        {info.storage_id}",
        f"ROS Distro:        {info.ros_distro or 'unknown'}",
        f"Duration:          {_seconds(info.duration_ns)}s",
        f"Start:             {_stamp(start)}",
        f"End:               {_stamp(start + info.duration_ns)}",
        f"Messages:          {info.message_count - sum(s.count for s in services)}",
    ]
    lines = [f"Topic: {t.name} | Type: {t.type} | Count: {t.count} | Serialization Format: {t.serialization_format}"
             for t in topics]
    out.append("Topic information: " + f"\n{pad}".join(lines))
    text = "\n".join(out) + "\n"
    if only_topic:
        return text
    text += f"Service:           {len(services)}\nService information: "
    if services:
        text += f"\n{pad}  ".join(
            f"Service: {s.service_name} | Type: {s.service_type} | Event Count: {s.count} | "
            f"Serialization Format: {s.serialization_format}" for s in services) + "\n"
    return text


def format_service_info(services: list[TopicRecord]) -> str:
    """``ros2 bag info -v``'s service part (rosbag2_py's format_service_info); print() it."""
    label = "Service information: "
    text = f"Service:           {len(services)}\n{label}"
    if services:
        text += ("\n" + " " * len(label)).join(
            f"Service: {s.service_name} | Type: {s.service_type} | Request Count: {s.count} | Response Count: 0 | "
            f"Serialization Format: {s.serialization_format}" for s in services) + "\n"
    return text


def _type_hash(topic: TopicRecord) -> str:
    if topic.type_hash:
        return topic.type_hash
    try:
        from playmates.bag.types import type_hash

        return type_hash(topic.type)
    except Exception:  # noqa: BLE001 - an unknown type: derive it from the stored definition
        from rosbags.typesys import Stores, get_types_from_msg, get_typestore

        store = get_typestore(Stores.EMPTY)
        store.register(get_types_from_msg(topic.msgdef, topic.type))
        return store.hash_rihs01(topic.type)


def reindex(path: str | Path) -> BagInfo:
    """Rewrite a bag from what is readable: a complete MCAP file and metadata.yaml.

    The original storage files and metadata.yaml are kept beside the new ones as ``<name>.damaged``. Use it after
    a recorder was killed (no metadata.yaml, no MCAP summary) or when a file was truncated.
    """
    path = Path(path)
    with BagReader(path) as bag:
        if not path.is_dir():
            raise BagError(f"{path}: reindex works on a bag directory")
        staging = path.parent / f".{path.name}.reindex"
        if staging.exists():
            shutil.rmtree(staging)
        staging.mkdir()
        target = staging / path.name
        writer = Writer(target, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        try:
            writer.open()
            conns = {}
            for topic in bag.info.topics:
                if not topic.msgdef:
                    raise BagError(f"{path}: topic {topic.name} has no message definition in the MCAP file; cannot rebuild it")
                conns[topic.name] = writer.add_connection(
                    topic.name,
                    topic.type,
                    msgdef=topic.msgdef,
                    rihs01=_type_hash(topic),
                    serialization_format=topic.serialization_format,
                    offered_qos_profiles=topic.offered_qos_profiles,
                )
            for name, stamp, data in bag.messages():
                writer.write(conns[name], stamp, data)
            writer.close()
        except (WriterError, OSError) as exc:
            shutil.rmtree(staging, ignore_errors=True)
            raise BagError(f"cannot rebuild {path}: {exc}") from None
        old_files = list(bag.info.files)
    for file in [*old_files, path / "metadata.yaml"]:
        if file.exists():
            file.rename(file.with_name(file.name + ".damaged"))
    for item in target.iterdir():
        item.replace(path / item.name)
    shutil.rmtree(staging, ignore_errors=True)
    with BagReader(path) as fixed:
        return fixed.info
