"""MCAP files chunk by chunk: find the damaged chunks, read around them.

rosbags' reader trusts a file whose summary is intact: a chunk damaged in the middle is either
read as garbage or stops the whole read with an error, and the summary's counts are reported as
if nothing were wrong. The ``mcap`` package's readers stop at the first bad record too. Neither
reads *around* a bad chunk, so this module does, by hand, with the format's own redundancy:

- each chunk named by the summary's chunk index must be a chunk record of the indexed length
  and times, decompress to its stated size, match its CRC when it has one, and hold only
  well-formed schema, channel and message records whose log times lie in the chunk's range;
- each chunk's message index records (written after it) must name exactly the messages found
  in it, at the same offsets and times.

A chunk that fails is skipped, with a :class:`ChunkProblem` saying where it is and how many
messages its index says it held; every other chunk is read. Without a summary (a recorder that
was killed) :func:`stream_file` walks the records from the start, skips a chunk whose record
framing is intact but whose content is not, and after lost framing looks for the next chunk
record. What no check can see is a byte changed inside a message's payload of a chunk without a
CRC (rosbags writes CRC 0): only ``ros2 bag record``'s own files carry chunk CRCs.
"""

from __future__ import annotations

import heapq
import mmap
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import BinaryIO

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, ChunkIndex, Schema

__all__ = ["ChunkProblem", "FileCheck", "check_file", "iter_messages", "stream_file", "StreamScan"]

_MAGIC = b"\x89MCAP0\r\n"
_SCHEMA, _CHANNEL, _MESSAGE, _CHUNK, _MESSAGE_INDEX, _FOOTER, _DATA_END = 0x03, 0x04, 0x05, 0x06, 0x07, 0x02, 0x0F
_MAX_OPCODE = 0x0F
_CHUNK_FIXED = 8 + 8 + 8 + 4  # start, end, uncompressed size, crc


class _Bad(Exception):
    """A chunk that cannot be trusted (the message says why)."""


def _decompress(data: bytes, compression: str, size: int) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.decompress(data)
    raise _Bad(f"unknown compression {compression!r}")


@dataclass
class _Chunk:
    start_ns: int
    end_ns: int
    schemas: list[Schema]
    channels: list[Channel]
    #: (offset in the chunk's records, channel id, log time, data) in chunk order
    messages: list[tuple[int, int, int, bytes]]


def _parse_chunk_body(body: bytes, channel_ids: set[int]) -> _Chunk:
    """A chunk record's body (after opcode and length), checked strictly; _Bad if anything is off."""
    if len(body) < _CHUNK_FIXED + 4:
        raise _Bad("the chunk record is shorter than its header")
    start, end, size, crc = struct.unpack_from("<QQQI", body, 0)
    pos = _CHUNK_FIXED
    (clen,) = struct.unpack_from("<I", body, pos)
    pos += 4
    if clen > 16 or pos + clen + 8 > len(body):
        raise _Bad("the chunk's compression field is garbled")
    try:
        compression = body[pos:pos + clen].decode()
    except UnicodeDecodeError:
        raise _Bad("the chunk's compression field is garbled") from None
    pos += clen
    (records_len,) = struct.unpack_from("<Q", body, pos)
    pos += 8
    if pos + records_len != len(body):
        raise _Bad(f"the chunk says it holds {records_len} bytes of records, its record {len(body) - pos}")
    # (an empty chunk has start 2^63 - 1 and end 0; a message outside start..end is caught below)
    try:
        data = _decompress(body[pos:], compression, size)
    except _Bad:
        raise
    except Exception as exc:  # noqa: BLE001 - any decompressor error means damaged data
        raise _Bad(f"{compression} data does not decompress ({exc})") from None
    if len(data) != size:
        raise _Bad(f"the chunk decompresses to {len(data)} bytes, not the {size} it states")
    if crc and zlib.crc32(data) != crc:
        raise _Bad("the chunk's CRC does not match its content")
    chunk = _Chunk(start, end, [], [], [])
    known = set(channel_ids)
    at = 0
    while at < len(data):
        if at + 9 > len(data):
            raise _Bad(f"a record at chunk offset {at} is cut off")
        opcode = data[at]
        (length,) = struct.unpack_from("<Q", data, at + 1)
        payload_at = at + 9
        if payload_at + length > len(data):
            raise _Bad(f"a record at chunk offset {at} runs past the chunk's end")
        payload = data[payload_at:payload_at + length]
        if opcode == _MESSAGE:
            if length < 22:
                raise _Bad(f"a message record at chunk offset {at} is too short")
            channel_id, _seq, log_time, _pub = struct.unpack_from("<HIQQ", payload, 0)
            if channel_id not in known:
                raise _Bad(f"a message at chunk offset {at} names channel {channel_id}, which does not exist")
            if not start <= log_time <= end:
                raise _Bad(f"a message at chunk offset {at} has a log time outside the chunk's range")
            chunk.messages.append((at, channel_id, log_time, payload[22:]))
        elif opcode in (_SCHEMA, _CHANNEL):
            try:
                stream = ReadDataStream(BytesIO(payload))
                record = Schema.read(stream) if opcode == _SCHEMA else Channel.read(stream)
            except (McapError, struct.error, UnicodeDecodeError, ValueError) as exc:
                raise _Bad(f"a {'schema' if opcode == _SCHEMA else 'channel'} record at chunk offset {at} "
                           f"is garbled ({exc})") from None
            if opcode == _CHANNEL:
                chunk.channels.append(record)  # type: ignore[arg-type]
                known.add(record.id)  # type: ignore[union-attr]
            else:
                chunk.schemas.append(record)  # type: ignore[arg-type]
        else:
            raise _Bad(f"a record at chunk offset {at} has opcode 0x{opcode:02x}, which a chunk cannot hold")
        at = payload_at + length
    return chunk


def _read_message_index(f: BinaryIO, offset: int) -> tuple[int, list[tuple[int, int]]] | None:
    """(channel id, [(log time, offset)]) of the message index record at ``offset``; None if unreadable."""
    f.seek(offset)
    head = f.read(9)
    if len(head) < 9 or head[0] != _MESSAGE_INDEX:
        return None
    (length,) = struct.unpack_from("<Q", head, 1)
    body = f.read(length)
    if len(body) != length or length < 6:
        return None
    channel_id, n = struct.unpack_from("<HI", body, 0)
    if n % 16 or 6 + n > length:
        return None
    return channel_id, [struct.unpack_from("<QQ", body, 6 + 16 * i) for i in range(n // 16)]


@dataclass
class ChunkProblem:
    """A chunk that was skipped: where it is, what its index says it held, and why."""

    file: Path
    number: int          # 1-based, in file order
    of: int
    offset: int
    length: int
    start_ns: int
    end_ns: int
    lost: dict[int, int] | None  # messages per channel id per the message index (None: unknown)
    reason: str

    @property
    def lost_count(self) -> int | None:
        return None if self.lost is None else sum(self.lost.values())

    def describe(self, topics: dict[int, str]) -> str:
        if self.lost is None:
            what = "an unknown number of messages"
        else:
            per = ", ".join(f"{n} on {topics.get(c, f'channel {c}')}" for c, n in sorted(self.lost.items()))
            what = f"{self.lost_count} message(s) ({per})"
        return (
            f"{self.file.name}: chunk {self.number} of {self.of} (bytes {self.offset}..{self.offset + self.length}, "
            f"log times {self.start_ns / 1e9:.3f}..{self.end_ns / 1e9:.3f} s) is corrupted ({self.reason}); "
            f"its {what} are skipped, every other chunk is read"
        )


@dataclass
class FileCheck:
    """One MCAP file with a summary, every chunk checked."""

    path: Path
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    stated_counts: dict[int, int]    # per channel, from the summary's statistics
    counts: dict[int, int]           # per channel, readable messages
    start_ns: int
    end_ns: int
    good: list[ChunkIndex] = field(default_factory=list)
    bad: list[ChunkProblem] = field(default_factory=list)

    @property
    def topics(self) -> dict[int, str]:
        return {cid: ch.topic for cid, ch in self.channels.items()}


def check_file(path: Path) -> FileCheck | None:
    """Check every chunk of ``path``; None when the file has no readable summary (use stream_file)."""
    with path.open("rb") as f:
        try:
            summary = make_reader(f).get_summary()
        except (McapError, struct.error, ValueError, EOFError, UnicodeDecodeError, OSError, MemoryError):
            return None
        if summary is None or (not summary.chunk_indexes and summary.statistics
                               and summary.statistics.message_count):
            return None  # unchunked or no summary: the stream path reads it
        stated = dict(summary.statistics.channel_message_counts) if summary.statistics else {}
        check = FileCheck(path, dict(summary.schemas), dict(summary.channels), stated, {}, 2**63 - 1, 0)
        indexes = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
        for number, ci in enumerate(indexes, start=1):
            lost: dict[int, int] | None = {}
            expected: set[tuple[int, int, int]] = set()
            for cid, offset in ci.message_index_offsets.items():
                index = _read_message_index(f, offset)
                if index is None or index[0] != cid:
                    lost = None
                    break
                lost[cid] = len(index[1])
                expected.update((cid, t, o) for t, o in index[1])
            try:
                chunk = _read_indexed_chunk(f, ci, set(check.channels))
                found = {(cid, t, o) for o, cid, t, _ in chunk.messages}
                if lost is not None and found != expected:
                    raise _Bad("its message index does not match the messages it holds")
            except _Bad as exc:
                check.bad.append(ChunkProblem(path, number, len(indexes), ci.chunk_start_offset, ci.chunk_length,
                                              ci.message_start_time, ci.message_end_time, lost, str(exc)))
                continue
            check.good.append(ci)
            for _o, cid, t, _d in chunk.messages:
                check.counts[cid] = check.counts.get(cid, 0) + 1
                check.start_ns, check.end_ns = min(check.start_ns, t), max(check.end_ns, t)
        return check


def _read_indexed_chunk(f: BinaryIO, ci: ChunkIndex, channel_ids: set[int]) -> _Chunk:
    f.seek(ci.chunk_start_offset)
    head = f.read(9)
    if len(head) < 9:
        raise _Bad("the file ends before the chunk")
    if head[0] != _CHUNK:
        raise _Bad(f"the index points at a record with opcode 0x{head[0]:02x}, not a chunk")
    (length,) = struct.unpack_from("<Q", head, 1)
    if length != ci.chunk_length - 9:
        raise _Bad(f"its record length is {length}, the index says {ci.chunk_length - 9}")
    body = f.read(length)
    if len(body) != length:
        raise _Bad("the file ends inside the chunk")
    chunk = _parse_chunk_body(body, channel_ids)
    if (chunk.start_ns, chunk.end_ns) != (ci.message_start_time, ci.message_end_time):
        raise _Bad("its times differ from the index's")
    return chunk


def iter_messages(check: FileCheck, channel_ids: set[int] | None = None,
                  start_ns: int | None = None) -> Iterator[tuple[int, int, bytes]]:
    """``(channel id, log time, data)`` of the good chunks in log-time order (chunks may overlap)."""
    chunks = sorted(check.good, key=lambda c: (c.message_start_time, c.chunk_start_offset))
    heap: list[tuple[int, int, int, int, bytes]] = []
    serial = 0
    known = set(check.channels)
    with check.path.open("rb") as f:
        i = 0
        while i < len(chunks) or heap:
            # Load every chunk that may hold a message as early as the earliest one waiting.
            while i < len(chunks) and (not heap or chunks[i].message_start_time <= heap[0][0]):
                try:
                    chunk = _read_indexed_chunk(f, chunks[i], known)
                except _Bad:  # it was good when checked: the file changed under us
                    chunk = _Chunk(0, 0, [], [], [])
                for _o, cid, t, data in chunk.messages:
                    if (channel_ids is None or cid in channel_ids) and (start_ns is None or t >= start_ns):
                        heapq.heappush(heap, (t, i, serial, cid, data))
                        serial += 1
                i += 1
            if heap:
                t, _i, _s, cid, data = heapq.heappop(heap)
                yield cid, t, data


# --------------------------------------------------------------------------- without a summary


@dataclass
class StreamScan:
    """What walking a file from the start found."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start_ns: int = 2**63 - 1
    end_ns: int = 0
    problems: list[str] = field(default_factory=list)

    @property
    def problem(self) -> str:
        return "; ".join(self.problems)


def _chunk_shaped(data: mmap.mmap, at: int) -> bool:
    """Whether the record at ``at``, whatever its opcode byte says, has a chunk's framing: a known
    compression and a records length that add up to the record's length."""
    if at + 9 + _CHUNK_FIXED + 12 > len(data):
        return False
    (length,) = struct.unpack_from("<Q", data, at + 1)
    body_at = at + 9
    if body_at + length > len(data) or length < _CHUNK_FIXED + 12:
        return False
    (clen,) = struct.unpack_from("<I", data, body_at + _CHUNK_FIXED)
    if clen > 4 or body_at + _CHUNK_FIXED + 4 + clen + 8 > len(data):
        return False
    comp = data[body_at + _CHUNK_FIXED + 4: body_at + _CHUNK_FIXED + 4 + clen]
    (records_len,) = struct.unpack_from("<Q", data, body_at + _CHUNK_FIXED + 4 + clen)
    return comp in (b"", b"zstd", b"lz4") and _CHUNK_FIXED + 4 + clen + 8 + records_len == length


def _resync(data: mmap.mmap, start: int) -> int | None:
    """The offset of the next plausible chunk record at or after ``start``."""
    at = data.find(bytes([_CHUNK]), start)
    while at != -1:
        if _chunk_shaped(data, at):
            return at
        at = data.find(bytes([_CHUNK]), at + 1)
    return None


def stream_file(path: Path, scan: StreamScan, want_messages: bool) -> Iterator[tuple[int, int, bytes]]:
    """Every readable message of ``path`` in file order, skipping damaged chunks; fills ``scan``.

    Yields ``(channel id, log time, data)``. Records ``scan.problems`` for each skipped chunk,
    each stretch of unreadable bytes and an early end of the file.
    """
    with path.open("rb") as f:
        size = path.stat().st_size
        if size <= len(_MAGIC):
            scan.problems.append(f"{path} is truncated or corrupted near byte {size} of {size} (unexpected end of file)")
            return
        with mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as data:
            yield from _walk(path, data, size, scan, want_messages)


def _walk(path: Path, data: mmap.mmap, size: int, scan: StreamScan, want_messages: bool
          ) -> Iterator[tuple[int, int, bytes]]:
    at = len(_MAGIC)
    skipped_from: int | None = None

    def note_skip(until: int) -> None:
        nonlocal skipped_from
        if skipped_from is not None:
            scan.problems.append(f"{path} is corrupted at bytes {skipped_from}..{until} of {size}; skipped to the next chunk")
            skipped_from = None

    while at < size:
        if at + 9 > size:
            scan.problems.append(f"{path} is truncated or corrupted near byte {at} of {size} (unexpected end of file)")
            break
        opcode = data[at]
        (length,) = struct.unpack_from("<Q", data, at + 1)
        end = at + 9 + length
        if not 0x01 <= opcode <= _MAX_OPCODE or end > size:
            nxt = _resync(data, at + 1)
            if nxt is None:
                if skipped_from is None and 0x01 <= opcode <= _MAX_OPCODE:
                    scan.problems.append(f"{path} is truncated or corrupted near byte {at} of {size} "
                                         "(a record runs past the end of the file)")
                else:
                    scan.problems.append(f"{path} is corrupted from byte {skipped_from or at} of {size} "
                                         "to its end; nothing after that could be read")
                skipped_from = None
                break
            if skipped_from is None:
                skipped_from = at
            at = nxt
            continue
        note_skip(at)
        body = data[at + 9:end]
        if opcode != _CHUNK and _chunk_shaped(data, at):
            # One flipped bit turns a chunk's opcode 0x06 into a footer (0x02), a schema, a
            # message, ...: read by its opcode it would end the walk or vanish without a word.
            scan.problems.append(f"{path}: the record at byte {at} has opcode 0x{opcode:02x} but the framing of a "
                                 "chunk (its opcode byte is damaged); read as a chunk")
            opcode = _CHUNK
        if opcode == _FOOTER and length == 20 and end + len(_MAGIC) == size:
            break
        if opcode == _DATA_END and length == 4:
            break
        if opcode in (_FOOTER, _DATA_END):
            scan.problems.append(f"{path}: a record at byte {at} says it is the {'footer' if opcode == _FOOTER else 'data end'} "
                                 "but is not where or what one is; skipped")
            at = end
            continue
        if opcode == _CHUNK:
            try:
                chunk = _parse_chunk_body(body, set(scan.channels))
            except _Bad as exc:
                scan.problems.append(f"{path}: the chunk at byte {at} is corrupted ({exc}); its messages are skipped")
                # Its length field may be what is damaged: look for the next chunk from here.
                nxt = _resync(data, at + 1)
                if nxt is None:
                    break
                at = nxt
                continue
            for schema in chunk.schemas:
                scan.schemas[schema.id] = schema
            for channel in chunk.channels:
                scan.channels[channel.id] = channel
            messages = [(cid, t, d) for _o, cid, t, d in chunk.messages]
        elif opcode in (_SCHEMA, _CHANNEL, _MESSAGE):
            try:
                stream = ReadDataStream(BytesIO(body))
                if opcode == _SCHEMA:
                    schema = Schema.read(stream)
                    scan.schemas[schema.id] = schema
                    messages = []
                elif opcode == _CHANNEL:
                    channel = Channel.read(stream)
                    scan.channels[channel.id] = channel
                    messages = []
                else:
                    cid, _seq, t, _pub = struct.unpack_from("<HIQQ", body, 0)
                    messages = [(cid, t, body[22:])] if cid in scan.channels else []
            except (McapError, struct.error, UnicodeDecodeError, ValueError) as exc:
                scan.problems.append(f"{path}: a record at byte {at} is garbled ({exc}); skipped")
                messages = []
        else:
            messages = []
        for cid, t, payload in messages:
            scan.counts[cid] = scan.counts.get(cid, 0) + 1
            scan.start_ns, scan.end_ns = min(scan.start_ns, t), max(scan.end_ns, t)
            if want_messages:
                yield cid, t, payload
        at = end
