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
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{n} B"
        n /= 1024  # type: ignore[assignment]
    return f"{n} B"


def _stamp(ns: int) -> str:
    sec, nsec = divmod(ns, _S)
    return time.strftime("%b %e %Y %H:%M:%S", time.localtime(sec)) + f".{nsec:09d} ({sec}.{nsec:09d})"


def format_info(info: BagInfo) -> str:
    """The bag's summary, laid out like ``ros2 bag info``."""
    label = 20
    lines = [
        f"{'Files:':<{label}}{', '.join(f.name for f in info.files)}",
        f"{'Bag size:':<{label}}{_size(info.size_bytes)}",
        f"{'Storage id:':<{label}}{info.storage_id}",
        f"{'ROS Distro:':<{label}}{info.ros_distro or 'unknown'}",
        f"{'Duration:':<{label}}{info.duration_ns / _S:.9f}s",
        f"{'Start:':<{label}}{_stamp(info.start_ns) if info.message_count else '-'}",
        f"{'End:':<{label}}{_stamp(info.end_ns) if info.message_count else '-'}",
        f"{'Messages:':<{label}}{info.message_count}",
    ]
    if info.topics:
        width = max(len(t.name) for t in info.topics)
        twidth = max(len(t.type) for t in info.topics)
        first = True
        for topic in info.topics:
            head = "Topic information:" if first else ""
            lines.append(
                f"{head:<{label}}Topic: {topic.name:<{width}} | Type: {topic.type:<{twidth}} | "
                f"Count: {topic.count} | Serialization Format: {topic.serialization_format}"
            )
            first = False
    else:
        lines.append(f"{'Topic information:':<{label}}")
    lines.append(f"{'Service:':<{label}}0")
    lines.append(f"{'Service information:':<{label}}")
    return "\n".join(lines) + "\n"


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
