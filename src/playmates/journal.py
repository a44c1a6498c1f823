"""The learner's durable journal of interactions.

An interaction is acknowledged only after it is on disk (written and fsync'ed), so a crash or a
restart of the learner loses none that it acknowledged, and a record sent again after a restart
is recognised by (robot, sequence) and not counted twice.

The format is JSON lines with a CRC32 per line, written by hand because no library offers an
append-only, fsync-per-record, torn-write-tolerant log this small: a torn last line (the process
died while writing it, so it was never acknowledged) is dropped on open; a damaged line elsewhere
is kept verbatim in ``<journal>.rejected`` and reported, never silently lost.
"""

from __future__ import annotations

import json
import logging
import os
import zlib
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from playmates.errors import PlaymatesError

log = logging.getLogger(__name__)


class JournalError(PlaymatesError):
    """The journal cannot be opened or written."""


def _encode(record: Mapping[str, Any]) -> bytes:
    body = json.dumps(record, sort_keys=True, separators=(",", ":"), allow_nan=True)
    crc = zlib.crc32(body.encode()) & 0xFFFFFFFF
    return f"{crc:08x} {body}\n".encode()


def _decode(line: bytes) -> dict[str, Any]:
    text = line.decode()
    crc_text, _, body = text.rstrip("\n").partition(" ")
    if len(crc_text) != 8 or int(crc_text, 16) != zlib.crc32(body.encode()) & 0xFFFFFFFF:
        raise ValueError("checksum mismatch")
    record = json.loads(body)
    if not isinstance(record, dict) or "robot" not in record or "sequence" not in record:
        raise ValueError("record lacks robot or sequence")
    return record


class InteractionJournal:
    """An append-only, durable list of interaction records keyed by (robot, sequence)."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.rejected_path = self.path.with_name(self.path.name + ".rejected")
        self._records: list[dict[str, Any]] = []
        self._keys: set[tuple[str, int]] = set()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._load()
            self._file = open(self.path, "ab")  # noqa: SIM115  (kept open for appends)
        except OSError as exc:
            raise JournalError(
                f"cannot open the interaction journal {self.path}: {exc.strerror}; "
                "give the learner a writable 'journal' path"
            ) from exc

    def _load(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        lines = data.split(b"\n")
        tail = lines.pop()  # bytes after the last newline: a torn write, or b""
        good = bytearray()
        rejected: list[bytes] = []
        for number, line in enumerate(lines, start=1):
            try:
                record = _decode(line + b"\n")
            except (ValueError, UnicodeDecodeError) as exc:
                rejected.append(line + b"\n")
                log.error("journal %s line %d is damaged (%s); kept in %s",
                          self.path, number, exc, self.rejected_path)
                continue
            good += line + b"\n"
            self._remember(record)
        if tail:
            log.warning("journal %s ends in a torn write of %d bytes (never acknowledged); dropped",
                        self.path, len(tail))
        if rejected:
            with open(self.rejected_path, "ab") as out:
                out.writelines(rejected)
                out.flush()
                os.fsync(out.fileno())
        if tail or rejected:
            # Rewrite atomically so the journal holds exactly the good records.
            tmp = self.path.with_name(self.path.name + ".tmp")
            with open(tmp, "wb") as out:
                out.write(good)
                out.flush()
                os.fsync(out.fileno())
            os.replace(tmp, self.path)

    def _remember(self, record: dict[str, Any]) -> None:
        key = (str(record["robot"]), int(record["sequence"]))
        if key not in self._keys:
            self._keys.add(key)
            self._records.append(record)

    def __contains__(self, key: tuple[str, int]) -> bool:
        return key in self._keys

    def __len__(self) -> int:
        return len(self._records)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(list(self._records))

    def last_sequence(self, robot: str) -> int:
        """Return the highest sequence journalled for ``robot`` (0 when none)."""
        return max((seq for who, seq in self._keys if who == robot), default=0)

    def append(self, record: Mapping[str, Any]) -> bool:
        """Make ``record`` durable; return False when (robot, sequence) is already journalled.

        Returns only after the record is fsync'ed: acknowledge it after this call.
        """
        try:
            key = (str(record["robot"]), int(record["sequence"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise JournalError(f"interaction record needs 'robot' and an integer 'sequence': {exc}") from exc
        if key in self._keys:
            return False
        line = _encode(record)
        try:
            self._file.write(line)
            self._file.flush()
            os.fsync(self._file.fileno())
        except OSError as exc:
            raise JournalError(f"cannot write to the interaction journal {self.path}: {exc.strerror}") from exc
        self._remember(dict(record))
        return True

    def close(self) -> None:
        """Close the file; the journal stays valid on disk."""
        if not self._file.closed:
            self._file.close()

    def __enter__(self) -> InteractionJournal:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
