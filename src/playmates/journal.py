"""The learner's durable journal of interactions.

An interaction is acknowledged only after it is on disk (written and fsync'ed), so a crash or a
restart of the learner loses none that it acknowledged, and a record sent again after a restart
is recognised by (robot, sequence) and not counted twice.

The format is JSON lines with a CRC32 per line, written by hand because no library offers an
append-only, fsync-per-record, torn-write-tolerant log this small. Nothing is ever dropped
silently; whatever is not kept goes verbatim to ``<journal>.rejected`` with a line that says
where it was and why, and is reported by robot and sequence: listed in
:attr:`InteractionJournal.rejections`, and logged when found on open or raised as
:class:`RecordRejected` on append (for the caller to report):

- on open, a complete, CRC-valid last record that lacks only its final newline is kept (the
  newline is added); a torn last line (the process died while writing it, so it was never
  acknowledged) and a damaged line anywhere are kept aside;
- every record, read back or appended, must pass :func:`playmates.records.check_record`
  (sequence 1..2^32-2, ``sound`` a boolean, each parameter key once, bounded sizes, and the
  journal's robot when it has one); a line whose JSON repeats a key is damaged;
- a second record with a journalled (robot, sequence) is a resend when it says the same
  thing (:func:`~playmates.records.same_interaction`; ``append`` returns False) and a conflict
  otherwise: the journalled one is kept and the newcomer kept aside, named.
"""

from __future__ import annotations

import json
import logging
import os
import time
import zlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from playmates.domain import Domain
from playmates.errors import PlaymatesError
from playmates.records import SUBSTANCE, RecordError, check_record, describe, same_interaction

__all__ = ["InteractionJournal", "JournalError", "RecordRejected", "Rejection"]

log = logging.getLogger(__name__)

#: Bytes of one refused *appended* record kept in ``.rejected`` (a damaged line read from the
#: journal is moved there whole: it was on disk already).
KEEP_BYTES = 64 * 1024
#: Refused appends kept aside per open journal; later ones are still refused and logged.
KEEP_APPENDS = 1000


class JournalError(PlaymatesError):
    """The journal cannot be opened or written."""


@dataclass(frozen=True)
class Rejection:
    """One thing the journal did not keep: where it was, which record, and why."""

    where: str   # "line 7 of journal.jsonl" or "append"
    record: str  # "jimmy#12", or "undecodable" when not even that can be read
    reason: str

    def __str__(self) -> str:
        return f"{self.record} ({self.where}): {self.reason}"


class RecordRejected(JournalError):
    """An appended record was refused (and kept aside); the message names it by sequence."""

    def __init__(self, rejection: Rejection, kept_in: Path) -> None:
        super().__init__(f"interaction {rejection.record} not journalled: {rejection.reason}; kept aside in {kept_in}")
        self.rejection = rejection


def _encode(record: Mapping[str, Any]) -> bytes:
    body = json.dumps(record, sort_keys=True, separators=(",", ":"), allow_nan=True)
    crc = zlib.crc32(body.encode()) & 0xFFFFFFFF
    return f"{crc:08x} {body}\n".encode()


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"the JSON gives {key!r} twice")
        out[key] = value
    return out


def _decode(line: bytes) -> dict[str, Any]:
    """The record of one journal line (without its newline); ValueError saying what is wrong."""
    text = line.decode()
    crc_text, _, body = text.partition(" ")
    try:
        crc = int(crc_text, 16) if len(crc_text) == 8 else -1
    except ValueError:
        crc = -1
    if crc != zlib.crc32(body.encode()) & 0xFFFFFFFF:
        raise ValueError("checksum mismatch")
    record = json.loads(body, object_pairs_hook=_unique_keys)
    if not isinstance(record, dict):
        raise ValueError(f"a line holds a JSON object, not {type(record).__name__}")
    return record


def _guess_name(line: bytes) -> str:
    """``jimmy#5 (unverified)`` from a damaged line when its JSON still reads, else ``undecodable``."""
    try:
        record = json.loads(line.decode("utf-8", "replace").partition(" ")[2])
    except ValueError:
        return "undecodable"
    if isinstance(record, dict) and "sequence" in record:
        return f"{describe(record)} (unverified)"
    return "undecodable"


def _difference(kept: Mapping[str, Any], other: Mapping[str, Any]) -> str:
    for key in SUBSTANCE:
        if kept.get(key) != other.get(key):
            return f"{key} {other.get(key)!r}, not {kept.get(key)!r}"
    return "different content"


class InteractionJournal:
    """An append-only, durable list of interaction records keyed by (robot, sequence).

    Args:
        path: the journal file (created with its directory).
        robot: the only robot whose records belong here (None: any).
        domain: refuse records whose object or action is not in it (None: shape only).
    """

    def __init__(self, path: str | os.PathLike[str], *, robot: str | None = None,
                 domain: Domain | None = None) -> None:
        self.path = Path(path)
        self.rejected_path = self.path.with_name(self.path.name + ".rejected")
        self.robot = robot or None
        self.domain = domain
        self.rejections: list[Rejection] = []
        self._records: list[dict[str, Any]] = []
        self._by_key: dict[tuple[str, int], dict[str, Any]] = {}
        self._kept_appends: set[int] = set()
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._load()
            self._file = open(self.path, "ab")  # noqa: SIM115  (kept open for appends)
        except OSError as exc:
            raise JournalError(
                f"cannot open the interaction journal {self.path}: {exc.strerror}; "
                "give the learner a writable 'journal' path"
            ) from exc

    # -- opening

    def _load(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        lines = data.split(b"\n")
        tail = lines.pop()  # bytes after the last newline: b"", a torn write, or a whole record
        entries = [(n, line, True) for n, line in enumerate(lines, start=1)]
        if tail:
            entries.append((len(lines) + 1, tail, False))
        good = bytearray()
        aside: list[tuple[Rejection, bytes]] = []
        changed = False
        for number, line, terminated in entries:
            where = f"line {number} of {self.path.name}"
            if not line.strip():
                changed = True  # an empty line holds nothing to keep
                continue
            try:
                record = _decode(line)
            except (ValueError, UnicodeDecodeError) as exc:
                reason = (f"a torn write ({len(line)} bytes, no newline: the learner stopped while "
                          "writing it, so it was never acknowledged)") if not terminated else f"damaged ({exc})"
                aside.append((Rejection(where, _guess_name(line), reason), line))
                continue
            try:
                check_record(record, robot=self.robot, domain=self.domain)
            except RecordError as exc:
                aside.append((Rejection(where, describe(record), exc.reason), line))
                continue
            key = (record["robot"], record["sequence"])
            if key in self._by_key:
                first = self._by_key[key]
                why = ("it repeats an earlier line" if same_interaction(first, record) else
                       f"it conflicts with an earlier line ({_difference(first, record)})")
                aside.append((Rejection(where, describe(record), f"{why}; the earlier one is kept"), line))
                continue
            self._remember(record)
            good += line + b"\n"
            if not terminated:
                changed = True
                log.warning("journal %s: the last record (%s) lacks only its final newline; kept, "
                            "newline added", self.path, describe(record))
        if aside:
            self._keep_aside(aside)
            for rejection, _ in aside:
                self.rejections.append(rejection)
                log.error("journal %s: %s not kept: %s; kept aside in %s",
                          self.path, rejection.record, f"{rejection.where}: {rejection.reason}", self.rejected_path)
        if aside or changed:
            # Rewrite atomically so the journal holds exactly the good records.
            tmp = self.path.with_name(self.path.name + ".tmp")
            with open(tmp, "wb") as out:
                out.write(good)
                out.flush()
                os.fsync(out.fileno())
            os.replace(tmp, self.path)

    def _keep_aside(self, items: list[tuple[Rejection, bytes]]) -> None:
        stamp = time.strftime("%Y-%m-%dT%H:%M:%S")
        with open(self.rejected_path, "ab") as out:
            for rejection, line in items:
                out.write(f"# {stamp} {rejection.where}: {rejection.record}: {rejection.reason}\n".encode())
                out.write(line + b"\n")
            out.flush()
            os.fsync(out.fileno())

    def _remember(self, record: dict[str, Any]) -> None:
        self._by_key[(record["robot"], record["sequence"])] = record
        self._records.append(record)

    # -- reading

    def __contains__(self, key: tuple[str, int]) -> bool:
        return key in self._by_key

    def __len__(self) -> int:
        return len(self._records)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(list(self._records))

    def last_sequence(self, robot: str) -> int:
        """Return the highest sequence journalled for ``robot`` (0 when none)."""
        return max((seq for who, seq in self._by_key if who == robot), default=0)

    # -- writing

    def _refuse(self, record: Any, reason: str) -> RecordRejected:
        rejection = Rejection("append", describe(record), reason)
        self.rejections.append(rejection)
        try:
            line = _encode(record)[:-1]
        except (TypeError, ValueError):
            line = repr(record).encode("utf-8", "backslashreplace")
        digest = zlib.crc32(line)
        if digest not in self._kept_appends and len(self._kept_appends) < KEEP_APPENDS:
            self._kept_appends.add(digest)
            if len(line) > KEEP_BYTES:
                rejection = Rejection("append", rejection.record,
                                      f"{reason} (first {KEEP_BYTES} of {len(line)} bytes kept)")
                line = line[:KEEP_BYTES]
            try:
                self._keep_aside([(rejection, line)])
            except OSError as exc:
                log.error("journal %s: cannot keep a refused record aside in %s: %s",
                          self.path, self.rejected_path, exc.strerror)
        # Not logged here: the caller reports the RecordRejected (the learner node once per
        # sequence, however often the record is resent).
        log.debug("journal %s: %s not journalled: %s", self.path, rejection.record, reason)
        return RecordRejected(rejection, self.rejected_path)

    def append(self, record: Mapping[str, Any]) -> bool:
        """Make ``record`` durable; return False when it is a resend of a journalled one.

        Returns only after the record is fsync'ed: acknowledge it after this call. Raises
        :class:`RecordRejected` (a JournalError naming the record by sequence) when the
        record is refused, and JournalError when the disk fails.
        """
        try:
            check_record(record, robot=self.robot, domain=self.domain)
        except RecordError as exc:
            raise self._refuse(record, exc.reason) from None
        key = (record["robot"], record["sequence"])
        if key in self._by_key:
            kept = self._by_key[key]
            if same_interaction(kept, record):
                return False
            raise self._refuse(record, f"it conflicts with the journalled {describe(kept)} "
                               f"({_difference(kept, record)}); the journalled one is kept")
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
