"""The partner-observation relay: what one robot learns of the other's interactions.

Records arrive over the network in any order, sometimes twice, sometimes not at all. The relay
accepts only records of the configured partner that pass validation, drops duplicates, releases
them strictly in sequence order, and when a sequence number stays missing for longer than the gap
timeout it reports the gap and moves on, so the learner is never stalled forever by one lost
message and never silently misses one.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from playmates.errors import PlaymatesError


class RelayError(PlaymatesError):
    """A record was rejected by the relay (the message names why)."""


Record = Mapping[str, Any]
Validator = Callable[[Record], None]


@dataclass
class Gap:
    """Sequence numbers ``first``..``last`` of ``robot`` that never arrived."""

    robot: str
    first: int
    last: int

    def __str__(self) -> str:
        span = f"{self.first}" if self.first == self.last else f"{self.first}..{self.last}"
        return f"{self.robot} interaction(s) {span} never arrived"


@dataclass
class RelayStats:
    """Counters a user reads to judge the link."""

    accepted: int = 0
    released: int = 0
    duplicates: int = 0
    reordered: int = 0
    rejected: int = 0
    gaps: list[Gap] = field(default_factory=list)


def validate_shape(record: Record) -> None:
    """Check the fields every interaction record must carry, whatever the domain."""
    for key, kind in (("robot", str), ("sequence", int), ("object_id", str),
                      ("action_type", str), ("sound", bool)):
        if key not in record:
            raise RelayError(f"interaction record lacks '{key}'")
        if not isinstance(record[key], kind) or (kind is int and isinstance(record[key], bool)):
            raise RelayError(f"interaction field '{key}' must be {kind.__name__}, got {record[key]!r}")
    if record["sequence"] < 1:
        raise RelayError(f"interaction sequence must start at 1, got {record['sequence']}")
    for key in ("context", "parameters"):
        value = record.get(key, {})
        if not isinstance(value, Mapping) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in value.items()
        ):
            raise RelayError(f"interaction field '{key}' must map names to value names, got {value!r}")


class PartnerRelay:
    """Validate, de-duplicate and order one partner's interaction records."""

    def __init__(
        self,
        partner: str,
        *,
        validator: Validator | None = None,
        gap_timeout: float = 5.0,
        first_sequence: int = 1,
    ) -> None:
        if not partner:
            raise RelayError("the relay needs the partner's robot name (parameter 'partner')")
        if not (gap_timeout > 0 and math.isfinite(gap_timeout)):
            raise RelayError(f"gap_timeout must be a positive number of seconds, got {gap_timeout}")
        self.partner = partner
        self.validator = validator
        self.gap_timeout = gap_timeout
        self.next_sequence = first_sequence
        self.stats = RelayStats()
        self._pending: dict[int, Record] = {}
        self._waiting_since: float | None = None

    def offer(self, record: Record, now: float) -> list[Record]:
        """Take one arriving record; return the records now releasable, in order.

        Raises RelayError for a record from another robot or one that fails validation (the
        caller logs it); duplicates are counted and dropped silently.
        """
        robot = record.get("robot")
        if robot != self.partner:
            self.stats.rejected += 1
            raise RelayError(f"record from {robot!r} ignored: the configured partner is {self.partner!r}")
        try:
            validate_shape(record)
            if self.validator is not None:
                self.validator(record)
        except RelayError:
            self.stats.rejected += 1
            raise
        sequence = int(record["sequence"])
        if sequence < self.next_sequence or sequence in self._pending:
            self.stats.duplicates += 1
            return []
        self.stats.accepted += 1
        if sequence != self.next_sequence:
            self.stats.reordered += 1
        self._pending[sequence] = record
        return self._release(now)

    def poll(self, now: float) -> list[Record]:
        """Give up on a missing sequence once it has been missing for ``gap_timeout``."""
        if not self._pending or self._waiting_since is None:
            return []
        if now - self._waiting_since < self.gap_timeout:
            return []
        first_present = min(self._pending)
        gap = Gap(self.partner, self.next_sequence, first_present - 1)
        self.stats.gaps.append(gap)
        self.next_sequence = first_present
        self._waiting_since = None
        return self._release(now)

    def _release(self, now: float) -> list[Record]:
        out: list[Record] = []
        while self.next_sequence in self._pending:
            out.append(self._pending.pop(self.next_sequence))
            self.next_sequence += 1
        self.stats.released += len(out)
        if self._pending:
            if out or self._waiting_since is None:
                self._waiting_since = now
        else:
            self._waiting_since = None
        return out

    @property
    def pending(self) -> int:
        """Records held back waiting for an earlier sequence."""
        return len(self._pending)
