"""The partner relay against hostile, duplicated, reordered and far-future records (issue 13, items 1 and 8).

The property: whatever is mixed into the partner's real stream, the relay forwards every real
record exactly once and in order, reports no false gap, and refuses each hostile record with a
RelayError that names it by sequence. Real records are the partner's 1..n, each sent at least
once, resent identically at random and arbitrarily reordered (within the gap timeout). Hostile
ones are another robot's, malformed (sequence 0, -1, 1.5, 2^32 - 1, "3", true; sound "false";
repeated parameter keys; huge strings), outside the domain ("teapot", "kick"), far beyond the
window (up to 4294967294), or a different record under a sequence already taken.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from playmates.domain import physical_domain
from playmates.records import MAX_SEQUENCE, describe
from playmates.relay import DEFAULT_WINDOW, PartnerRelay, RelayError

DOMAIN = physical_domain()
PARTNER = "jenny"
EXAMPLES = 400


def real(seq: int, pick: int = 0, robot: str = PARTNER) -> dict:
    """A valid record of the physical domain; ``pick`` chooses the object, action and outcome."""
    obj = DOMAIN.objects[pick % DOMAIN.n_objects]
    action = DOMAIN.actions[(pick // 4) % DOMAIN.n_actions]
    return {"robot": robot, "sequence": seq, "object_id": obj.id, "context": dict(obj.features),
            "action_type": action.action_type, "parameters": dict(action.parameters),
            "sound": bool(pick % 3 == 0), "strategy": "goal-only", "demonstration": "goal",
            "sound_level": None, "stamp": float(seq)}


def _set(record: dict, key: str, value) -> dict:
    out = dict(record)
    out[key] = value
    return out


#: Ways to spoil a valid record; each must be refused, naming it.
SPOILERS = [
    lambda r: _set(r, "robot", "jimmy"),
    lambda r: _set(r, "robot", "mallory"),
    lambda r: _set(r, "sequence", 0),
    lambda r: _set(r, "sequence", -1),
    lambda r: _set(r, "sequence", 1.5),
    lambda r: _set(r, "sequence", 2**32 - 1),
    lambda r: _set(r, "sequence", 2**32),
    lambda r: _set(r, "sequence", "3"),
    lambda r: _set(r, "sequence", True),
    lambda r: _set(r, "sound", "false"),
    lambda r: _set(r, "sound", 1),
    lambda r: _set(r, "object_id", "teapot"),
    lambda r: _set(r, "action_type", "kick"),
    lambda r: _set(r, "parameters", {**r["parameters"], "speed" if r["action_type"] == "poke" else "width": "warp"}),
    lambda r: _set(r, "parameters", [*r["parameters"].items(), next(iter(r["parameters"].items()))]),
    lambda r: _set(r, "parameters", {}),
    lambda r: _set(r, "context", {"colour": "blue" if r["context"]["colour"] != "blue" else "pink"}),
    lambda r: _set(r, "object_id", "x" * 100_000),
    lambda r: _set(r, "strategy", "y" * 300_000),
    lambda r: _set(r, "stamp", float("nan")),
    lambda r: {k: v for k, v in r.items() if k != "sound"},
    lambda r: {k: v for k, v in r.items() if k != "sequence"},
]


@st.composite
def hostile(draw, n: int) -> tuple[str, dict]:
    kind = draw(st.sampled_from(["spoilt", "far", "conflict"]))
    seq = draw(st.integers(1, n))
    pick = draw(st.integers(0, 500))
    if kind == "spoilt":
        return kind, draw(st.sampled_from(SPOILERS))(real(seq, pick))
    if kind == "far":
        far = draw(st.integers(n + 1 + DEFAULT_WINDOW, MAX_SEQUENCE) | st.just(MAX_SEQUENCE))
        return kind, real(far, pick)
    return kind, seq  # type: ignore[return-value]  # a conflict: filled in once the real one is known


@st.composite
def scenario(draw) -> tuple[list[dict], list[tuple[str, dict]]]:
    """(the real records, the arrivals in order as (kind, record))."""
    n = draw(st.integers(1, 30))
    picks = draw(st.lists(st.integers(0, 500), min_size=n, max_size=n))
    records = [real(s, p) for s, p in zip(range(1, n + 1), picks)]
    resent = draw(st.lists(st.integers(0, n - 1), max_size=n))
    arrivals = draw(st.permutations([("real", r) for r in records] + [("real", records[i]) for i in resent]))
    for kind, item in draw(st.lists(hostile(n), max_size=25)):
        if kind == "conflict":
            # A different record under a sequence the relay already took: after the real one.
            first = next(i for i, (k, r) in enumerate(arrivals) if k == "real" and r["sequence"] == item)
            where = draw(st.integers(first + 1, len(arrivals)))
            other = dict(records[item - 1])
            other["sound"] = not other["sound"]
            arrivals.insert(where, ("conflict", other))
        else:
            arrivals.insert(draw(st.integers(0, len(arrivals))), (kind, item))
    return records, arrivals


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario())
def test_no_real_record_is_lost_and_every_hostile_one_is_named(case):
    records, arrivals = case
    relay = PartnerRelay(PARTNER, gap_timeout=5.0)
    out: list[dict] = []
    for step, (kind, record) in enumerate(arrivals):
        now = step * 0.001
        if kind == "real":
            out += relay.offer(record, now)
        else:
            with pytest.raises(RelayError) as refused:
                relay.offer(record, now)
            assert describe(record) in str(refused.value), (kind, str(refused.value))
        out += relay.poll(now)
    out += relay.poll(now + 5.5)  # past the gap timeout, short of a resync: nothing is missing
    assert [r["sequence"] for r in out] == [r["sequence"] for r in records]
    assert out == records
    assert relay.stats.gaps == [] and relay.pending == 0
    assert relay.stats.rejected == sum(kind != "real" for kind, _ in arrivals)


@st.composite
def slow_stream(draw) -> tuple[list[dict], list[tuple[float, str, dict]]]:
    """Real records in order, far apart in time; far-future singletons (never 3 in a row) between them."""
    n = draw(st.integers(1, 20))
    records = [real(s, draw(st.integers(0, 500))) for s in range(1, n + 1)]
    events: list[tuple[float, str, dict]] = []
    t = 0.0
    for record in records:
        for _ in range(draw(st.integers(0, 3))):
            far = n + 1 + DEFAULT_WINDOW + 2 * draw(st.integers(0, 10**6))  # even offsets: no run
            t += draw(st.floats(0.0, 40.0))
            events.append((t, "far", real(far, 7)))
        t += draw(st.floats(0.0, 40.0))  # longer than both the gap timeout and resync_after
        events.append((t, "real", record))
    return records, events


@settings(max_examples=EXAMPLES, deadline=None)
@given(slow_stream())
def test_far_future_records_never_stall_a_slow_real_stream(case):
    records, events = case
    relay = PartnerRelay(PARTNER, gap_timeout=5.0)
    out: list[dict] = []
    last = 0.0
    for t, kind, record in events:
        while last + 0.2 < t:  # the node polls every 0.2 s
            last += 0.2
            out += relay.poll(last)
        if kind == "real":
            out += relay.offer(record, t)
        else:
            with pytest.raises(RelayError, match=rf"{PARTNER}#{record['sequence']} refused: it is \d+ ahead"):
                relay.offer(record, t)
    out += relay.poll(last + 100.0)
    assert out == records
    assert relay.stats.gaps == [] and relay.stats.resyncs == 0


def test_issue_13_item_1_one_record_at_2_32_minus_1_stops_nothing():
    """The reported case: after 1..3, sequence 4294967295 (then 4294967294) arrives; 4..10 still flow."""
    relay = PartnerRelay(PARTNER, gap_timeout=1.0)
    out = []
    for seq in (1, 2, 3):
        out += relay.offer(real(seq), now=seq)
    with pytest.raises(RelayError, match=r"jenny#4294967295 refused: 'sequence' must be 1\.\.4294967294"):
        relay.offer(real(2**32 - 1), now=3.5)
    with pytest.raises(RelayError, match=r"jenny#4294967294 refused: it is 4294967290 ahead of the next expected #4"):
        relay.offer(real(2**32 - 2), now=3.6)
    out += relay.poll(now=6.0)  # the partner is slow to act: the gap timeout passes
    for seq in range(4, 11):
        out += relay.offer(real(seq), now=3 + seq)
        out += relay.poll(now=3.5 + seq)
    out += relay.poll(now=100.0)
    assert [r["sequence"] for r in out] == list(range(1, 11))
    assert relay.stats.gaps == [] and relay.stats.far_future == 1 and relay.stats.rejected == 2


@settings(max_examples=100, deadline=None)
@given(st.integers(DEFAULT_WINDOW + 2, MAX_SEQUENCE - 50), st.integers(3, 40))
def test_a_real_jump_resynchronises_the_window_and_reports_the_gap(start, m):
    """A relay restarted while the partner was far along: the window moves to the partner's run."""
    relay = PartnerRelay(PARTNER, gap_timeout=5.0)
    out = []
    for i, seq in enumerate(range(start, start + m)):
        with pytest.raises(RelayError, match=rf"jenny#{seq} refused: it is {seq - 1} ahead"):
            relay.offer(real(seq), now=0.1 * i)
        out += relay.poll(0.1 * i)
    assert out == [] and relay.held_ahead == m
    out += relay.poll(14.0)  # resync_after is 3 x gap_timeout = 15 s of nothing in the window
    assert out == []
    out += relay.poll(20.0)
    assert [r["sequence"] for r in out] == list(range(start, start + m))
    assert [str(g) for g in relay.stats.gaps] == [f"jenny interaction(s) 1..{start - 1} never arrived"]
    assert relay.stats.resyncs == 1
    # The stream then goes on from there; the old start is now behind the window.
    assert [r["sequence"] for r in relay.offer(real(start + m), now=21.0)] == [start + m]


def test_a_record_in_the_window_keeps_the_window_where_it_is():
    # Real traffic in the window within resync_after keeps a far-away run from moving it.
    relay = PartnerRelay(PARTNER, gap_timeout=5.0)
    far = 10_000
    out = []
    for i in range(3):
        with pytest.raises(RelayError):
            relay.offer(real(far + i), now=float(i))
    for t in range(1, 60):
        if t % 10 == 0:
            out += relay.offer(real(t // 10), now=float(t))
        out += relay.poll(float(t))
    assert [r["sequence"] for r in out] == [1, 2, 3, 4, 5]
    assert relay.stats.resyncs == 0 and relay.held_ahead == 3


def test_objects_and_actions_outside_the_domain_are_refused_by_name():
    """Item 8: "teapot" and "kick" are not forwarded; the relay checks the domain by default."""
    relay = PartnerRelay(PARTNER)
    with pytest.raises(RelayError, match=r"jenny#1 refused: object 'teapot' is not in the physical domain; objects: small-green"):
        relay.offer(_set(real(1), "object_id", "teapot"), now=0)
    with pytest.raises(RelayError, match=r"jenny#1 refused: action 'kick' is not in the physical domain; actions: poke, grasp"):
        relay.offer(_set(real(1), "action_type", "kick"), now=0)
    with pytest.raises(RelayError, match=r"jenny#1 refused: poke speed 'warp' is not one of slow, medium, fast"):
        relay.offer(_set(real(1, pick=0), "parameters", {"speed": "warp", "distance": "close"}), now=0)
    with pytest.raises(RelayError, match=r"jenny#1 refused: 'parameters' gives 'speed' twice \('fast' and 'slow'\)"):
        relay.offer(_set(real(1), "parameters", [("speed", "fast"), ("distance", "close"), ("speed", "slow")]), now=0)
    assert relay.stats.rejected == 4 and relay.offer(real(1), now=0) == [real(1)]
    # domain=None: the shape only (a study-domain object then passes).
    assert PartnerRelay(PARTNER, domain=None).offer(_set(real(1), "object_id", "small-pink-cube"), now=0)


def test_conflicting_resend_is_reported_not_counted_as_a_duplicate():
    relay = PartnerRelay(PARTNER)
    assert relay.offer(real(1), now=0) == [real(1)]
    assert relay.offer(real(1), now=0) == [] and relay.stats.duplicates == 1
    with pytest.raises(RelayError, match=r"jenny#1 refused: it differs from the #1 already forwarded"):
        relay.offer(_set(real(1), "sound", not real(1)["sound"]), now=0)
    assert relay.offer(real(3), now=0) == []
    with pytest.raises(RelayError, match=r"jenny#3 refused: it differs from the #3 already waiting"):
        relay.offer(_set(real(3), "object_id", "large-pink") | {"context": {}}, now=0)
    assert relay.stats.conflicts == 2


def test_bad_relay_settings_are_refused():
    for kwargs, message in (({"window": 0}, "window must be"), ({"resync_run": 1}, "resync_run must be"),
                            ({"gap_timeout": float("nan")}, "gap_timeout must be"),
                            ({"resync_after": -1.0}, "resync_after must be")):
        with pytest.raises(RelayError, match=message):
            PartnerRelay(PARTNER, **kwargs)
    with pytest.raises(RelayError, match="partner's robot name"):
        PartnerRelay("")


def test_a_record_older_than_the_relay_remembers_is_named_not_dropped_silently():
    relay = PartnerRelay(PARTNER, window=4)
    out = []
    for seq in range(1, 11):
        out += relay.offer(real(seq), now=seq)
    assert [r["sequence"] for r in out] == list(range(1, 11))
    assert relay.offer(real(8), now=11) == []  # remembered: a resend
    with pytest.raises(RelayError, match=r"jenny#2 refused: it is older than the last 4 records forwarded"):
        relay.offer(real(2), now=12)
