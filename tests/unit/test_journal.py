"""The learner's journal: durable before acknowledgement, no double counting, no silent loss."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from playmates.journal import InteractionJournal, JournalError


def record(seq: int, robot: str = "jenny", sound: bool = False) -> dict:
    return {"robot": robot, "sequence": seq, "object_id": "small-green", "action_type": "poke",
            "parameters": {"speed": "fast", "distance": "close"}, "sound": sound,
            "sound_level": float("nan")}


def test_records_survive_reopen_and_duplicates_are_refused(tmp_path):
    path = tmp_path / "learner" / "journal.jsonl"
    with InteractionJournal(path) as journal:
        assert journal.append(record(1))
        assert journal.append(record(2, sound=True))
        assert not journal.append(record(2, sound=True))
        assert journal.append(record(1, robot="jimmy"))
    reopened = InteractionJournal(path)
    assert len(reopened) == 3
    assert reopened.last_sequence("jenny") == 2 and reopened.last_sequence("jimmy") == 1
    assert ("jenny", 2) in reopened
    assert not reopened.append(record(1))
    first = next(iter(reopened))
    assert first["parameters"] == {"speed": "fast", "distance": "close"}
    assert math.isnan(first["sound_level"])


def test_killed_writer_loses_no_acknowledged_record(tmp_path):
    """A process SIGKILLed while appending: every record it acknowledged is still there."""
    path = tmp_path / "journal.jsonl"
    code = textwrap.dedent(f"""
        import sys
        from playmates.journal import InteractionJournal
        j = InteractionJournal({str(path)!r})
        seq = 0
        while True:
            seq += 1
            j.append({{"robot": "jenny", "sequence": seq, "object_id": "small-green",
                       "action_type": "poke", "sound": False, "pad": "x" * 4000}})
            print(seq, flush=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    acknowledged = 0
    deadline = time.monotonic() + 20
    while acknowledged < 50 and time.monotonic() < deadline:
        acknowledged = int(proc.stdout.readline())
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert acknowledged >= 50
    journal = InteractionJournal(path)
    assert journal.last_sequence("jenny") >= acknowledged
    sequences = [r["sequence"] for r in journal]
    assert sequences == list(range(1, len(sequences) + 1))


def test_torn_tail_is_dropped_and_damaged_line_is_kept_aside(tmp_path, caplog):
    path = tmp_path / "journal.jsonl"
    with InteractionJournal(path) as journal:
        for seq in (1, 2, 3):
            journal.append(record(seq))
    lines = path.read_bytes().split(b"\n")
    lines[1] = lines[1].replace(b"poke", b"pokE")  # bit rot in the middle
    path.write_bytes(b"\n".join(lines) + b'0badc0de {"robot": "jen')  # and a torn tail
    journal = InteractionJournal(path)
    assert [r["sequence"] for r in journal] == [1, 3]
    assert b"pokE" in journal.rejected_path.read_bytes()
    assert "damaged" in caplog.text and "torn write" in caplog.text
    assert journal.append(record(4))
    assert [r["sequence"] for r in InteractionJournal(path)] == [1, 3, 4]


def test_unwritable_path_names_the_parameter(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(JournalError, match="journal"):
        InteractionJournal(blocker / "journal.jsonl")


def test_record_without_sequence_is_refused(tmp_path):
    with InteractionJournal(tmp_path / "j.jsonl") as journal, pytest.raises(JournalError, match="sequence"):
        journal.append({"robot": "jenny"})
