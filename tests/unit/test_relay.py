"""The relay releases the partner's records complete and in order, or reports the gap."""

from __future__ import annotations

import random

import pytest

from playmates.relay import PartnerRelay, RelayError


def record(seq: int, robot: str = "jenny") -> dict:
    return {"robot": robot, "sequence": seq, "object_id": "small-green", "action_type": "poke",
            "context": {"colour": "green", "size": "small"},
            "parameters": {"speed": "fast", "distance": "close"}, "sound": True}


def test_shuffled_and_duplicated_stream_comes_out_complete_and_in_order():
    rng = random.Random(4)
    arrivals = [record(s) for s in range(1, 41)] * 2
    rng.shuffle(arrivals)
    relay = PartnerRelay("jenny", gap_timeout=1.0)
    out = []
    for t, rec in enumerate(arrivals):
        out += relay.offer(rec, now=t * 0.01)
    assert [r["sequence"] for r in out] == list(range(1, 41))
    assert relay.stats.duplicates == 40 and relay.stats.gaps == [] and relay.pending == 0


def test_lost_record_is_reported_as_a_gap_after_the_timeout():
    relay = PartnerRelay("jenny", gap_timeout=2.0)
    assert [r["sequence"] for r in relay.offer(record(1), now=0.0)] == [1]
    assert relay.offer(record(3), now=0.5) == []
    assert relay.offer(record(4), now=0.6) == []
    assert relay.poll(now=2.0) == []          # not yet: missing for 1.5 s
    released = relay.poll(now=2.6)
    assert [r["sequence"] for r in released] == [3, 4]
    assert [str(g) for g in relay.stats.gaps] == ["jenny interaction(s) 2 never arrived"]
    with pytest.raises(RelayError, match=r"jenny#2 refused: it arrived after its gap was reported"):
        relay.offer(record(2), now=3.0)  # too late: named, not re-released out of order
    assert relay.stats.late == 1 and relay.stats.duplicates == 0


def test_records_from_others_or_malformed_are_rejected_with_a_reason():
    relay = PartnerRelay("jenny")
    with pytest.raises(RelayError, match="configured partner is 'jenny'"):
        relay.offer(record(1, robot="jimmy"), now=0)
    bad = record(1)
    bad["sound"] = "yes"
    with pytest.raises(RelayError, match=r"jenny#1 refused: 'sound' must be true or false \(a boolean\), got 'yes'"):
        relay.offer(bad, now=0)
    bad = record(0)
    with pytest.raises(RelayError, match=r"jenny#0 refused: 'sequence' must be 1\.\.4294967294, got 0"):
        relay.offer(bad, now=0)
    def domain_check(rec):
        if rec["action_type"] not in ("poke", "grasp"):
            raise RelayError(f"unknown action type {rec['action_type']!r}")
    relay = PartnerRelay("jenny", validator=domain_check)
    bad = record(1)
    bad["action_type"] = "kick"
    with pytest.raises(RelayError, match="kick"):
        relay.offer(bad, now=0)
    assert relay.stats.rejected == 1
    assert [r["sequence"] for r in relay.offer(record(1), now=0)] == [1]
