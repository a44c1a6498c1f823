"""The learner's journal against hostile records and torn or corrupted files (issue 13, items 2 and 7).

Two properties, over hypothesis-drawn cases:

- appends: the robot's real records 1..n, resent identically and reordered, mixed with hostile
  ones (another robot's, sequence 0 / -1 / 1.5 / 2^32 - 1, sound "false", a parameter key
  twice, 100 KB-20 MB strings, a different record under a journalled sequence): every real
  record is journalled once and survives a reopen, every hostile one is refused with an error
  naming it by sequence and kept aside in ``.rejected``;
- damaged files: a journal of real records cut anywhere, with bytes flipped or inserted, its
  last newline removed, lines repeated, and CRC-valid hostile lines mixed in: every real
  record whose line is intact is kept (the last one too when only its newline is gone), every
  byte of every line that is not kept is in ``.rejected``, each rejection names the record,
  and a second open finds nothing more to reject.
"""

from __future__ import annotations

import json
import zlib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from playmates.domain import physical_domain
from playmates.journal import InteractionJournal, JournalError, RecordRejected
from playmates.records import describe

DOMAIN = physical_domain()
ROBOT = "jimmy"
EXAMPLES = 300
FAST = settings(max_examples=EXAMPLES, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def real(seq: int, pick: int = 0, robot: str = ROBOT) -> dict:
    obj = DOMAIN.objects[pick % DOMAIN.n_objects]
    action = DOMAIN.actions[(pick // 4) % DOMAIN.n_actions]
    return {"robot": robot, "sequence": seq, "object_id": obj.id, "context": dict(obj.features),
            "action_type": action.action_type, "parameters": dict(action.parameters),
            "sound": bool(pick % 3 == 0), "sound_level": -20.5 if pick % 3 == 0 else None,
            "strategy": "random", "demonstration": "", "stamp": float(seq)}


def _set(record: dict, key: str, value) -> dict:
    out = dict(record)
    out[key] = value
    return out


SPOILERS = [
    lambda r: _set(r, "robot", "jenny"),
    lambda r: _set(r, "sequence", 0),
    lambda r: _set(r, "sequence", -3),
    lambda r: _set(r, "sequence", 2.5),
    lambda r: _set(r, "sequence", 2**32 - 1),
    lambda r: _set(r, "sequence", "7"),
    lambda r: _set(r, "sound", "false"),
    lambda r: _set(r, "sound", None),
    lambda r: _set(r, "parameters", [*r["parameters"].items(), next(iter(r["parameters"].items()))]),
    lambda r: _set(r, "object_id", "z" * 100_000),
    lambda r: _set(r, "strategy", "s" * 2_000_000),
    lambda r: _set(r, "context", {"colour": 3}),
    lambda r: {k: v for k, v in r.items() if k != "object_id"},
]


@st.composite
def append_case(draw):
    n = draw(st.integers(1, 25))
    records = [real(s, draw(st.integers(0, 500))) for s in range(1, n + 1)]
    resent = draw(st.lists(st.integers(0, n - 1), max_size=n))
    order = draw(st.permutations([("real", r) for r in records] + [("resend", records[i]) for i in resent]))
    for _ in range(draw(st.integers(0, 15))):
        if draw(st.booleans()):
            spoilt = draw(st.sampled_from(SPOILERS))(real(draw(st.integers(1, n)), draw(st.integers(0, 500))))
            order.insert(draw(st.integers(0, len(order))), ("hostile", spoilt))
        else:  # a different record under a sequence already journalled
            seq = draw(st.integers(1, n))
            first = next(i for i, (k, r) in enumerate(order) if k in ("real", "resend") and r["sequence"] == seq)
            other = _set(records[seq - 1], "sound", not records[seq - 1]["sound"])
            order.insert(draw(st.integers(first + 1, len(order))), ("hostile", other))
    return records, order


@FAST
@given(append_case())
def test_appends_keep_every_real_record_and_name_every_hostile_one(tmp_path_factory, case):
    records, order = case
    path = tmp_path_factory.mktemp("journal") / "journal.jsonl"
    journalled = set()
    hostile = 0
    with InteractionJournal(path, robot=ROBOT) as journal:
        for kind, record in order:
            if kind == "hostile":
                hostile += 1
                with pytest.raises(RecordRejected) as refused:
                    journal.append(record)
                assert describe(record) in str(refused.value)
                assert "kept aside in" in str(refused.value)
            else:
                new = journal.append(record)
                assert new == (record["sequence"] not in journalled)
                journalled.add(record["sequence"])
        assert len(journal.rejections) == hostile
    again = InteractionJournal(path, robot=ROBOT)
    assert sorted(again, key=lambda r: r["sequence"]) == records
    assert again.rejections == []
    if hostile:
        kept = journal.rejected_path.read_bytes()
        assert kept.count(b"\n# ") + kept.startswith(b"# ") <= hostile  # resent refusals are kept once
        for kind, record in order:
            if kind == "hostile":
                assert f": {describe(record)}: ".encode() in kept
        assert b"not journalled" not in kept  # the reasons, not the log lines
    again.close()


def crc_line(body: str) -> bytes:
    return f"{zlib.crc32(body.encode()) & 0xFFFFFFFF:08x} {body}".encode()


def line_of(record: dict) -> bytes:
    return crc_line(json.dumps(record, sort_keys=True, separators=(",", ":")))


#: CRC-valid lines that must not be kept, and the name each rejection must give.
HOSTILE_LINES = [
    (lambda r: line_of(_set(r, "sound", "false")), True),
    (lambda r: line_of(_set(r, "sequence", -1)), True),
    (lambda r: line_of(_set(r, "sequence", 1.5)), True),
    (lambda r: line_of(_set(r, "sequence", 0)), True),
    (lambda r: line_of(_set(r, "robot", "jenny")), True),
    (lambda r: line_of(_set(r, "object_id", "q" * 300_000)), True),
    (lambda r: crc_line(json.dumps(r)[:-1] + ',"sound":false}'), False),  # a key twice in the JSON
    (lambda r: crc_line('["not", "a", "record"]'), False),
    (lambda r: crc_line("{not json"), False),
]


@st.composite
def damaged_file(draw):
    n = draw(st.integers(1, 20))
    records = [real(s, draw(st.integers(0, 500))) for s in range(1, n + 1)]
    lines = [line_of(r) for r in records]
    forged: list[dict] = []  # valid records that conflict with a real one (placed after it)
    # Line-level damage first (so it can be placed relative to the real lines) ...
    for _ in range(draw(st.integers(0, 4))):
        i = draw(st.integers(0, n - 1))
        kind = draw(st.sampled_from(["hostile", "repeat", "conflict", "blank"]))
        at = draw(st.integers(lines.index(line_of(records[i])) + 1, len(lines)))
        if kind == "hostile":
            make, _named = draw(st.sampled_from(HOSTILE_LINES))
            lines.insert(at, make(records[i]))
        elif kind == "repeat":
            lines.insert(at, line_of(records[i]))
        elif kind == "conflict":
            forged.append(_set(records[i], "sound", not records[i]["sound"]))
            lines.insert(at, line_of(forged[-1]))
        else:
            lines.insert(at, b"")
    data = bytearray(b"\n".join(lines) + b"\n")
    # ... then byte-level damage anywhere.
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["flip", "insert", "cut", "no-newline"]))
        if not data:
            break
        pos = draw(st.integers(0, len(data) - 1))
        if kind == "flip":
            data[pos] ^= draw(st.integers(1, 255))
        elif kind == "insert":
            data[pos:pos] = draw(st.binary(min_size=1, max_size=12))
        elif kind == "cut":
            del data[pos:]
        elif data.endswith(b"\n"):
            del data[-1]
    return records, forged, bytes(data)


@FAST
@given(damaged_file())
def test_a_damaged_journal_keeps_every_intact_record_and_sets_aside_the_rest(tmp_path_factory, case):
    records, forged, data = case
    path = tmp_path_factory.mktemp("journal") / "journal.jsonl"
    path.write_bytes(data)
    damaged_lines = [line for line in data.split(b"\n") if line.strip()]
    journal = InteractionJournal(path, robot=ROBOT)
    kept = list(journal)
    rejected = journal.rejected_path.read_bytes() if journal.rejected_path.exists() else b""
    # 1. Every real record whose line is intact is kept (the last line even without its newline),
    #    unless its own line was damaged and a valid forgery of it came before an intact repeat:
    #    a CRC is not a signature, so the earlier valid line stands and the real one is set aside.
    for record in records:
        if line_of(record) in damaged_lines and record not in kept:
            first_intact = damaged_lines.index(line_of(record))
            assert any(f in kept and line_of(f) in damaged_lines[:first_intact] for f in forged
                       if f["sequence"] == record["sequence"]), f"{describe(record)} was intact but not kept"
            assert line_of(record) in rejected
    # 2. Nothing kept is invented, and nothing is kept twice.
    assert all(r in records or r in forged for r in kept)
    assert len({r["sequence"] for r in kept}) == len(kept)
    # 3. Every line not kept is verbatim in .rejected, with a rejection naming it.
    journal_lines = path.read_bytes().split(b"\n")
    aside = [line for line in damaged_lines if line not in journal_lines]
    for line in aside:
        assert line in rejected
    assert len(journal.rejections) == len(damaged_lines) - len(kept)
    for rejection in journal.rejections:
        assert rejection.record == "undecodable" or "#" in rejection.record
        assert rejection.where.startswith("line ")
    # 4. The rewritten journal is clean: a second open rejects nothing and keeps the same.
    assert path.read_bytes().endswith(b"\n") or not kept
    journal.close()
    again = InteractionJournal(path, robot=ROBOT)
    assert list(again) == kept and again.rejections == []
    assert again.append(real(len(records) + 1))
    again.close()


def test_issue_13_item_2_a_record_missing_only_its_newline_is_kept(tmp_path):
    path = tmp_path / "journal.jsonl"
    with InteractionJournal(path) as journal:
        for seq in (1, 2, 3):
            journal.append(real(seq))
    path.write_bytes(path.read_bytes()[:-1])  # complete, CRC-valid, acknowledged: only the "\n" is gone
    journal = InteractionJournal(path)
    assert [r["sequence"] for r in journal] == [1, 2, 3]
    assert journal.rejections == [] and not journal.rejected_path.exists()
    assert path.read_bytes().endswith(b"\n")
    assert journal.append(real(4))
    journal.close()
    assert [r["sequence"] for r in InteractionJournal(path)] == [1, 2, 3, 4]


def test_a_torn_tail_is_kept_aside_and_named(tmp_path, caplog):
    path = tmp_path / "journal.jsonl"
    with InteractionJournal(path) as journal:
        journal.append(real(1))
        journal.append(real(2))
    whole = path.read_bytes()
    path.write_bytes(whole[:-30])  # the learner died while writing #2
    journal = InteractionJournal(path)
    assert [r["sequence"] for r in journal] == [1]
    (rejection,) = journal.rejections
    assert rejection.record == "undecodable" and "torn write" in rejection.reason
    assert whole.split(b"\n")[1][:-29] in journal.rejected_path.read_bytes()
    assert "torn write" in caplog.text and "kept aside in" in caplog.text


@pytest.mark.parametrize(("spoil", "message"), [
    (lambda r: _set(r, "sequence", 0), r"jimmy#0 not journalled: 'sequence' must be 1\.\.4294967294, got 0"),
    (lambda r: _set(r, "sequence", 2**32 - 1), r"jimmy#4294967295 not journalled: 'sequence' must be 1\.\.4294967294"),
    (lambda r: _set(r, "sequence", -1), r"jimmy#-1 not journalled"),
    (lambda r: _set(r, "sequence", 1.5), r"jimmy#1\.5 not journalled: 'sequence' must be an integer, got 1\.5"),
    (lambda r: _set(r, "sound", "false"), r"jimmy#1 not journalled: 'sound' must be true or false \(a boolean\), got 'false'"),
    (lambda r: _set(r, "parameters", [("speed", "fast"), ("distance", "close"), ("speed", "slow")]),
     r"jimmy#1 not journalled: 'parameters' gives 'speed' twice \('fast' and 'slow'\)"),
    (lambda r: _set(r, "object_id", "x" * 100_000),
     r"jimmy#1 not journalled: 'object_id' is 100000 characters long; at most 256"),
    (lambda r: _set(r, "strategy", "x" * 20_000_000), r"jimmy#1 not journalled: 'strategy' is 20000000 characters long"),
    (lambda r: _set(r, "robot", "jenny"), r"jenny#1 not journalled: it is 'jenny''s record; only 'jimmy''s are taken here"),
])
def test_each_bad_record_is_refused_by_sequence_and_kept_aside(tmp_path, spoil, message):
    """Item 7: each of the reported bad records gets a clear refusal, none a traceback."""
    path = tmp_path / "journal.jsonl"
    with InteractionJournal(path, robot=ROBOT) as journal:
        with pytest.raises(RecordRejected, match=message):
            journal.append(spoil(real(1)))
        assert journal.append(real(1)) and len(journal) == 1
    assert path.stat().st_size < 1000  # a 20 MB string never reaches the journal
    assert journal.rejected_path.stat().st_size < 70_000  # and only its head is kept aside


def test_a_different_record_under_a_journalled_sequence_is_refused(tmp_path):
    with InteractionJournal(tmp_path / "j.jsonl") as journal:
        assert journal.append(real(5, pick=0))
        assert not journal.append(real(5, pick=0))  # a resend
        with pytest.raises(RecordRejected, match=r"jimmy#5 not journalled: it conflicts with the journalled "
                                                 r"jimmy#5 \(sound False, not True\); the journalled one is kept"):
            journal.append(_set(real(5, pick=0), "sound", False))
        assert [r["sound"] for r in journal] == [True]


def test_bad_lines_on_disk_are_named_by_sequence(tmp_path):
    """CRC-valid lines with sound "false", a negative or fractional sequence, another robot's record."""
    path = tmp_path / "journal.jsonl"
    lines = [line_of(real(1)), line_of(_set(real(2), "sound", "false")), line_of(_set(real(3), "sequence", -3)),
             line_of(_set(real(4), "sequence", 4.5)), line_of(real(5, robot="jenny")), line_of(real(6)),
             line_of(_set(real(6), "sound", not real(6)["sound"]))]
    path.write_bytes(b"\n".join(lines) + b"\n")
    journal = InteractionJournal(path, robot=ROBOT)
    assert [r["sequence"] for r in journal] == [1, 6]
    assert [(r.where, r.record) for r in journal.rejections] == [
        ("line 2 of journal.jsonl", "jimmy#2"), ("line 3 of journal.jsonl", "jimmy#-3"),
        ("line 4 of journal.jsonl", "jimmy#4.5"), ("line 5 of journal.jsonl", "jenny#5"),
        ("line 7 of journal.jsonl", "jimmy#6")]
    assert "'sound' must be true or false" in journal.rejections[0].reason
    assert "conflicts with an earlier line (sound" in journal.rejections[-1].reason
    aside = journal.rejected_path.read_bytes()
    assert all(line in aside for line in lines[1:5] + lines[6:])
    assert b"# " in aside and b"line 2 of journal.jsonl: jimmy#2:" in aside


def test_a_damaged_line_is_named_by_its_sequence_when_its_json_still_reads(tmp_path):
    path = tmp_path / "journal.jsonl"
    path.write_bytes(line_of(real(1)) + b"\n" + line_of(real(2)).replace(b"random", b"randoM") + b"\n")
    journal = InteractionJournal(path)
    (rejection,) = journal.rejections
    assert rejection.record == "jimmy#2 (unverified)" and rejection.reason == "damaged (checksum mismatch)"


def test_unwritable_rejected_file_does_not_lose_the_refusal(tmp_path, caplog):
    path = tmp_path / "journal.jsonl"
    with InteractionJournal(path) as journal:
        (tmp_path / "journal.jsonl.rejected").mkdir()  # .rejected cannot be written
        with pytest.raises(JournalError, match="jimmy#0 not journalled"):
            journal.append(_set(real(1), "sequence", 0))
    assert "cannot keep a refused record aside" in caplog.text
