"""The turn-taking protocol: the two robots act in turns so their sounds never mix.

Turns are numbered by one counter shared by both robots. The holder of turn ``n`` acts once, then
hands over by publishing turn ``n + 1`` naming the other robot (with the sequence of its last
interaction, so the receiver knows which record belongs to the turn). A hand-over is resent
periodically until the other side's next turn is seen, which is the proof that it arrived; so a
lost message only delays the exchange. A turn number already seen is a resend and changes nothing.
``next_robot == ""`` ends the session.

Written by hand: the protocol is ours (no library implements it) and small.
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass
from typing import Any

from playmates.behaviour import BehaviourError
from playmates.behaviour.signals import Turn

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Received:
    """What an arriving turn message meant."""

    kind: str  # "taken", "ended", "resend", "ignored"
    turn: Turn


class TurnTaker:
    """One robot's side of the protocol."""

    def __init__(self, me: str, other: str, first: str, resend_period: float = 1.0) -> None:
        if not me or not other or me == other:
            raise BehaviourError(f"turn taking needs two different robot names, got {me!r} and {other!r}")
        if first not in (me, other):
            raise BehaviourError(f"the first turn must go to {me!r} or {other!r}, not {first!r}")
        if not resend_period > 0:
            raise BehaviourError(f"turn_resend must be a positive number of seconds, got {resend_period}")
        self.me = me
        self.other = other
        self.resend_period = resend_period
        self.number = 0  # the latest turn number seen or sent
        self.holder = first
        self.ended = False
        self.pending: Turn | None = None  # our latest hand-over, resent until answered
        self._sent_at = -float("inf")
        self._answer = False
        self.resends = 0
        self.duplicates = 0

    @property
    def mine(self) -> bool:
        return self.holder == self.me and not self.ended

    def hand_over(self, last_sequence: int, now: float, *, end: bool = False) -> Turn:
        """Give the turn to the other robot (or end the session); return the message to publish."""
        if not self.mine:
            raise BehaviourError(f"{self.me} cannot hand over turn {self.number}: it is {self.holder}'s")
        self.number += 1
        turn = Turn(self.me, "" if end else self.other, self.number, last_sequence)
        self.holder = turn.next_robot
        self.ended = end
        self.pending = turn
        self._sent_at = now
        return turn

    def receive(self, turn: Turn, now: float) -> Received:
        """Take an arriving turn message (our own echoes and foreign robots are ignored)."""
        if turn.robot != self.other:
            return Received("ignored", turn)
        if turn.turn <= self.number:
            self.duplicates += 1
            if self.ended and self.pending is not None:
                self._answer = True  # the other side missed our final turn: repeat it once
            return Received("resend", turn)
        if turn.turn > self.number + 1:
            # We missed turns: only happens when our session file is older than the other's
            # progress. The newest turn is authoritative; say so loudly.
            log.warning("%s: turn jumped from %d to %d (from %s); resynchronising",
                        self.me, self.number, turn.turn, turn.robot)
        self.number = turn.turn
        self.pending = None  # the other side has moved past our hand-over: it arrived
        if turn.next_robot == "":
            self.ended = True
            self.holder = ""
            return Received("ended", turn)
        if turn.next_robot != self.me:
            raise BehaviourError(
                f"{turn.robot} handed turn {turn.turn} to {turn.next_robot!r}; expected {self.me!r}: "
                "check the 'partner' parameter of both behaviour nodes"
            )
        self.holder = self.me
        return Received("taken", turn)

    def due(self, now: float) -> Turn | None:
        """Return our hand-over again when it has gone unanswered for a resend period."""
        if self.pending is None or now - self._sent_at < self.resend_period:
            return None
        if self.pending.next_robot == "" and not self._answer:
            return None  # a final turn has no answer to wait for; repeated only when asked
        self._answer = False
        self._sent_at = now
        self.resends += 1
        return self.pending

    def acknowledge_end(self) -> None:
        """Stop resending a final turn (the other side has finished too)."""
        self.pending = None

    # ---- persistence ----
    def state(self) -> dict[str, Any]:
        return {"number": self.number, "holder": self.holder, "ended": self.ended,
                "pending": asdict(self.pending) if self.pending else None}

    def restore(self, state: dict[str, Any]) -> None:
        try:
            self.number = int(state["number"])
            self.holder = str(state["holder"])
            self.ended = bool(state["ended"])
            pending = state.get("pending")
            self.pending = Turn(**pending) if pending else None
        except (KeyError, TypeError, ValueError) as exc:
            raise BehaviourError(f"session file: bad turn state {state!r} ({exc})") from exc
        self._sent_at = -float("inf")  # resend right away after a restart
