"""The partner-observation relay: what one robot learns of the other's interactions.

Records arrive over the network in any order, sometimes twice, sometimes not at all, and now
and then hostile. The relay accepts only records of the configured partner that pass
:func:`playmates.records.check_record` against the domain, drops exact resends, releases the
rest strictly in sequence order, and when a sequence number stays missing for longer than the
gap timeout it reports the gap and moves on, so the learner is never stalled forever by one
lost message and never silently misses one.

The sequence window: only sequences ``next .. next + window - 1`` are taken into the order
buffer. A record further ahead (``4294967294`` after ``3``) is refused by sequence and held
aside, so it can neither open a gap of four billion nor make every real record look like a
duplicate. The window moves to the held records only on evidence of a real jump (the relay
restarted while the partner was far along): ``resync_run`` consecutive sequences held aside
while nothing at all arrived in the window for ``resync_after`` seconds. Then the gap up to
them is reported like any other and they are released.

What the relay cannot do is tell a forged record with a plausible sequence from a real one;
anyone who may publish on the partner's topic may also send those (DDS Security is the answer
to forgery). What it does guarantee: every record it refuses is refused by sequence with a
reason, a second record with a released or pending sequence but different content is reported
as a conflict (the first one stands), and no number or order of refused records stops real
records in the window from flowing.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from playmates.domain import Domain, physical_domain
from playmates.records import RecordError, check_record, describe, same_interaction

__all__ = ["DEFAULT_WINDOW", "Gap", "PartnerRelay", "RelayError", "RelayStats", "validate_shape"]

#: Sequences ahead of the next expected one that the relay takes into its order buffer.
DEFAULT_WINDOW = 1024


class RelayError(RecordError):
    """A record was refused by the relay (the message names it by sequence and says why)."""


Record = Mapping[str, Any]
Validator = Callable[[Record], None]
_PHYSICAL = object()  # default domain marker: the robots' physical domain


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
    far_future: int = 0
    conflicts: int = 0
    late: int = 0
    resyncs: int = 0
    gaps: list[Gap] = field(default_factory=list)


def validate_shape(record: Record) -> None:
    """Check the fields every interaction record must carry, whatever the domain."""
    try:
        check_record(record)
    except RecordError as exc:
        raise RelayError(str(exc), exc.robot, exc.sequence) from None


class PartnerRelay:
    """Validate, de-duplicate and order one partner's interaction records.

    Args:
        partner: the partner robot's name; records of any other robot are refused.
        validator: an extra check of each record (raise RelayError to refuse it).
        domain: objects and actions must exist in it (default: the physical domain; None
            checks the shape only).
        gap_timeout: seconds a missing sequence may hold back later ones.
        first_sequence: the sequence expected first.
        window: sequences ahead of the next expected one that are taken (see the module
            docstring).
        resync_run, resync_after: the evidence that moves the window to records held aside.
    """

    def __init__(
        self,
        partner: str,
        *,
        validator: Validator | None = None,
        domain: Domain | None | object = _PHYSICAL,
        gap_timeout: float = 5.0,
        first_sequence: int = 1,
        window: int = DEFAULT_WINDOW,
        resync_run: int = 3,
        resync_after: float | None = None,
    ) -> None:
        if not partner:
            raise RelayError("the relay needs the partner's robot name (parameter 'partner')")
        if not (gap_timeout > 0 and math.isfinite(gap_timeout)):
            raise RelayError(f"gap_timeout must be a positive number of seconds, got {gap_timeout}")
        if isinstance(window, bool) or not isinstance(window, int) or window < 1:
            raise RelayError(f"window must be a whole number of sequences >= 1, got {window!r}")
        if isinstance(resync_run, bool) or not isinstance(resync_run, int) or not 2 <= resync_run <= window:
            raise RelayError(f"resync_run must be 2..window ({window}), got {resync_run!r}")
        resync_after = 3.0 * gap_timeout if resync_after is None else resync_after
        if not (resync_after > 0 and math.isfinite(resync_after)):
            raise RelayError(f"resync_after must be a positive number of seconds, got {resync_after}")
        self.partner = partner
        self.validator = validator
        self.domain: Domain | None = physical_domain() if domain is _PHYSICAL else domain  # type: ignore[assignment]
        self.gap_timeout = gap_timeout
        self.window = window
        self.resync_run = resync_run
        self.resync_after = float(resync_after)
        self.next_sequence = first_sequence
        self.stats = RelayStats()
        self._pending: dict[int, Record] = {}
        self._waiting_since: float | None = None
        #: recently released records by sequence (for telling resends from conflicts)
        self._released: OrderedDict[int, Record] = OrderedDict()
        #: records too far ahead, held in arrival order until a resync or eviction
        self._ahead: OrderedDict[int, Record] = OrderedDict()
        self._last_progress: float | None = None  # last time a record was taken into the window
        self._searched = -1  # len(_ahead) when it was last searched for a run in vain

    # -- taking records

    def _refuse(self, record: Record, why: str) -> RelayError:
        self.stats.rejected += 1
        return RelayError(f"interaction {describe(record)} refused: {why}", str(record.get("robot")),
                          record.get("sequence"))

    def offer(self, record: Record, now: float) -> list[Record]:
        """Take one arriving record; return the records now releasable, in order.

        Raises RelayError naming the record by sequence when it is refused: another robot's,
        malformed, outside the domain, too far ahead, in conflict with one already taken, or
        arriving after its gap was reported. Exact resends are counted and dropped.
        """
        if self._last_progress is None:
            self._last_progress = now
        if not isinstance(record, Mapping):
            self.stats.rejected += 1
            raise RelayError(f"interaction {describe(record)} refused: a record is a mapping of fields")
        robot = record.get("robot")
        if robot != self.partner:
            self.stats.rejected += 1
            raise RelayError(
                f"interaction {describe(record)} refused: record from {robot!r} ignored: "
                f"the configured partner is {self.partner!r}",
                str(robot), record.get("sequence"))
        try:
            check_record(record, domain=self.domain)
            if self.validator is not None:
                self.validator(record)
        except RecordError as exc:
            self.stats.rejected += 1
            raise RelayError(str(exc), exc.robot, exc.sequence) from None
        sequence = record["sequence"]
        if sequence < self.next_sequence:
            return self._behind(record, sequence)
        if sequence in self._pending:
            if same_interaction(self._pending[sequence], record):
                self.stats.duplicates += 1
                return []
            self.stats.conflicts += 1
            raise self._refuse(record, f"it differs from the #{sequence} already waiting to be "
                               "forwarded (that one is kept)")
        if sequence >= self.next_sequence + self.window:
            return self._far(record, sequence, now)
        self.stats.accepted += 1
        self._last_progress = now
        if sequence != self.next_sequence:
            self.stats.reordered += 1
        self._pending[sequence] = record
        return self._release(now)

    def _behind(self, record: Record, sequence: int) -> list[Record]:
        released = self._released.get(sequence)
        if released is not None:
            if same_interaction(released, record):
                self.stats.duplicates += 1
                return []
            self.stats.conflicts += 1
            raise self._refuse(record, f"it differs from the #{sequence} already forwarded (that one "
                               f"stands; did {self.partner}'s session restart?)")
        if any(g.first <= sequence <= g.last for g in self.stats.gaps[-64:]):
            self.stats.late += 1
            raise self._refuse(record, f"it arrived after its gap was reported; the relay is at "
                               f"#{self.next_sequence} and forwards in order only")
        self.stats.rejected += 1
        self.stats.late += 1
        raise RelayError(
            f"interaction {describe(record)} refused: it is older than the last {self.window} records "
            f"forwarded (the relay is at #{self.next_sequence}), so it cannot be told from a resend; "
            "not forwarded again", str(record.get("robot")), sequence)

    def _far(self, record: Record, sequence: int, now: float) -> list[Record]:
        # Refused every time it comes, resends included: none of them is forwarded (yet).
        self.stats.far_future += 1
        if sequence not in self._ahead:
            self._ahead[sequence] = record
            self._searched = -1
            while len(self._ahead) > self.window:
                self._ahead.popitem(last=False)
        raise self._refuse(
            record,
            f"it is {sequence - self.next_sequence} ahead of the next expected #{self.next_sequence} "
            f"(the window is {self.window}); held aside, not forwarded unless {self.resync_run} "
            f"consecutive records arrive there while nothing arrives in the window for {self.resync_after:g} s",
        )

    # -- time

    def poll(self, now: float) -> list[Record]:
        """Give up on a missing sequence once it has been missing for ``gap_timeout``; resync."""
        if self._last_progress is None:
            self._last_progress = now
        if not self._pending:
            return self._maybe_resync(now)
        if self._waiting_since is None or now - self._waiting_since < self.gap_timeout:
            return []
        first_present = min(self._pending)
        self._gap(self.next_sequence, first_present - 1)
        self.next_sequence = first_present
        self._waiting_since = None
        return self._release(now)

    def _gap(self, first: int, last: int) -> None:
        # Not trimmed: callers report gaps by their index in this list. One gap needs
        # gap_timeout seconds, so the list grows slowly whatever arrives.
        self.stats.gaps.append(Gap(self.partner, first, last))

    def _maybe_resync(self, now: float) -> list[Record]:
        since = now if self._last_progress is None else self._last_progress
        if not self._ahead or self._searched == len(self._ahead) or now - since < self.resync_after:
            return []
        start = next((s for s in sorted(self._ahead)
                      if all(s + k in self._ahead for k in range(1, self.resync_run))), None)
        if start is None:
            self._searched = len(self._ahead)  # no run: look again only when more are held
            return []
        self._searched = -1
        self._gap(self.next_sequence, start - 1)
        self.stats.resyncs += 1
        self.next_sequence = start
        held, self._ahead = self._ahead, OrderedDict()
        for sequence, record in held.items():
            if start <= sequence < start + self.window:
                self._pending[sequence] = record
                self.stats.accepted += 1
            elif sequence >= start + self.window:
                self._ahead[sequence] = record
            # below the run: refused when it came and now behind the window; let go
        self._last_progress = now
        return self._release(now)

    def _release(self, now: float) -> list[Record]:
        out: list[Record] = []
        while self.next_sequence in self._pending:
            record = self._pending.pop(self.next_sequence)
            out.append(record)
            self._released[self.next_sequence] = record
            self.next_sequence += 1
        while len(self._released) > self.window:
            self._released.popitem(last=False)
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

    @property
    def held_ahead(self) -> int:
        """Records held aside because they are too far ahead of the window."""
        return len(self._ahead)
