"""Hostile records and bad parameters against the real nodes, over DDS (issue 13 items 1, 7, 8, 10).

Into a running relay (Jimmy's, partner Jenny) and a running learner (Jenny's, which journals
what arrives on /jenny/interactions), the test publishes real records with hostile ones mixed in:
a far-future sequence 4294967295, a record giving a parameter key twice, a "teapot" and a
"kick". The real records must keep flowing to /jimmy/partner/observation and be acknowledged;
each hostile one must be named by sequence in the logs (once, however often it is resent), the
learner must answer it as rejected (so its behaviour stops resending it), and the relay's
/diagnostics must count what it refused. Then bad parameters and params files, and damaged
state files, each one line and exit status 2, never a traceback.
"""

from __future__ import annotations

import pytest
from diagnostic_msgs.msg import KeyValue

from playmates_ros.qos import RECORDS
from playmates_ros.records import msg_from_record
from support.processes import TopicListener, TopicPublisher, start_node, wait_until

REAL = range(1, 7)


def record(seq: int, **changes) -> dict:
    base = {"robot": "jenny", "sequence": seq, "object_id": "small-green",
            "context": {"colour": "green", "size": "small"}, "action_type": "poke",
            "parameters": {"speed": "fast", "distance": "close"}, "sound": seq % 2 == 0,
            "strategy": "", "demonstration": "goal", "stamp": float(seq % 1000)}
    return {**base, **changes}


def hostile() -> list:
    wrapped = msg_from_record(record(4294967295))  # what a wrapped or uninitialised counter shows
    far = msg_from_record(record(4294967294))      # a valid sequence, but far beyond the relay's window
    twice = msg_from_record(record(3))  # a resend of #3, but with speed given twice
    twice.parameters = [KeyValue(key="speed", value="fast"), KeyValue(key="distance", value="close"),
                        KeyValue(key="speed", value="slow")]
    teapot = msg_from_record(record(4, object_id="teapot", context={}))
    kick = msg_from_record(record(5, action_type="kick", parameters={}))
    return [wrapped, far, twice, teapot, kick]


def spin(listeners, predicate, timeout, what):
    def step():
        for listener in listeners:
            listener.spin_for(0.02)
        return predicate()
    return wait_until(step, timeout, what=what)


def test_hostile_records_into_a_running_relay_and_learner_stop_nothing_and_are_named(tmp_path):
    journal = tmp_path / "jenny.jsonl"
    with TopicListener("/jimmy/partner/observation", "playmates_msgs/msg/Interaction", RECORDS) as observed, \
         TopicListener("/jenny/interactions/ack", "playmates_msgs/msg/InteractionAck", RECORDS) as acks, \
         TopicListener("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", 10) as diagnostics, \
         TopicPublisher("/jenny/interactions", "playmates_msgs/msg/Interaction", RECORDS) as pub, \
         start_node("partner_relay", "-r", "__ns:=/jimmy", "-p", "partner:=jenny") as relay, \
         start_node("learner", "-r", "__ns:=/jenny", "-p", "robot:=jenny", "-p", f"journal:={journal}") as learner:
        relay.wait_for_line("relaying", timeout=60)
        learner.wait_for_line("resumed with 0 interaction(s)", timeout=60)
        pub.wait_for_subscribers(2, timeout=30)
        bad = hostile()
        pub.publish(msg_from_record(record(1)))
        pub.publish(bad[0])                       # the far future, first of all
        pub.publish(bad[1])
        pub.publish(msg_from_record(record(2)))
        for msg in bad[2:]:
            pub.publish(msg)
        for seq in REAL[2:]:
            pub.publish(msg_from_record(record(seq)))
        for msg in bad:                           # resent, as a behaviour resends unacknowledged records
            pub.publish(msg)
        spin([observed, acks, diagnostics], lambda: len(observed.messages) >= len(REAL), 30, "every real record relayed")
        spin([observed, acks, diagnostics],
             lambda: {(a.sequence, a.rejected) for a in acks.messages} >= {*((s, False) for s in REAL),
                                                                           (4294967295, True), (4, True), (5, True)},
             30, "every real record acknowledged, the hostile ones answered as rejected")

        def relay_stats():
            for array in reversed(diagnostics.messages):
                for status in array.status:
                    if status.name == "jimmy/partner_relay":
                        return {kv.key: kv.value for kv in status.values}
            return None

        stats = spin([diagnostics], lambda: (s := relay_stats()) and int(s["rejected"]) >= 10 and s, 15,
                     "the relay's diagnostics counting the refusals")
    assert [m.sequence for m in observed.messages] == list(REAL)
    assert all(m.object_id == "small-green" for m in observed.messages)
    # 4294967294, sent twice, is held aside (4294967295 is no sequence at all); no gap, no resync
    assert (stats["rejected"], stats["far_future"], stats["held_ahead"]) == ("10", "2", "1")
    assert (stats["gaps"], stats["resyncs"], stats["conflicts"], stats["late"]) == ("0", "0", "0", "0")
    assert stats["released"] == str(len(REAL))

    relay_log, learner_log = relay.output, learner.output
    for log in (relay_log, learner_log):
        assert "Traceback" not in log
        assert log.count("jenny#4294967295 refused: 'sequence' must be 1..4294967294") + \
            log.count("jenny#4294967295 not journalled: 'sequence' must be 1..4294967294") >= 1
    assert "jenny#4294967294 refused: it is 4294967293 ahead of the next expected #1" in relay_log \
        or "jenny#4294967294 refused: it is 4294967292 ahead of the next expected #2" in relay_log
    assert "jenny#3 refused: 'parameters' gives 'speed' twice ('fast' and 'slow')" in relay_log
    assert "object 'teapot' is not in the physical domain" in relay_log
    assert "action 'kick' is not in the physical domain" in relay_log
    # The learner: each refused record logged once by sequence, however often it came.
    assert learner_log.count("jenny#4294967295 not journalled") == 1
    assert learner_log.count("jenny#3 not journalled: 'parameters' gives 'speed' twice") == 1
    assert learner_log.count("jenny#4 not journalled: object 'teapot' is not in the physical domain") == 1
    assert learner_log.count("jenny#5 not journalled: action 'kick' is not in the physical domain") == 1
    rejected = {a.sequence: a.reason for a in acks.messages if a.rejected}
    assert "teapot" in rejected[4] and "kick" in rejected[5] and "4294967294" in rejected[4294967295]
    # #3 twice-keyed is refused, but the journalled #3 stands and was acknowledged as journalled.
    assert (3, False) in {(a.sequence, a.rejected) for a in acks.messages}
    # The learner cannot tell a forged record with a valid sequence from a real one: #4294967294
    # is journalled (as the relay would forward it after a real jump); the real ones all are.
    from playmates.journal import InteractionJournal

    with InteractionJournal(journal) as kept:
        assert sorted(r["sequence"] for r in kept) == [*REAL, 4294967294] and not kept.rejections
    aside = (tmp_path / "jenny.jsonl.rejected").read_text()
    assert "jenny#4294967295" in aside and "teapot" in aside and "kick" in aside


def test_the_learner_names_what_its_journal_set_aside_at_start_up(tmp_path):
    from playmates.journal import InteractionJournal

    journal = tmp_path / "jimmy.jsonl"
    with InteractionJournal(journal) as j:
        j.append({**record(1), "robot": "jimmy"})
        j.append({**record(2), "robot": "jimmy"})
    lines = journal.read_bytes().split(b"\n")
    journal.write_bytes(lines[0] + b"\n" + lines[1].replace(b'"poke"', b'"pake"') + b"\n")  # CRC now wrong
    with start_node("learner", "-r", "__ns:=/jimmy", "-p", f"journal:={journal}") as node:
        node.wait_for_line("resumed with 1 interaction(s)", timeout=60)
    assert node.count_lines(r"\[jimmy\.learner\]: journal .*jimmy\.jsonl: jimmy#2 \(unverified\) not kept: "
                            r"line 2 of jimmy\.jsonl: damaged") == 1


PARAMETER_CASES = {
    "-p of the wrong type": (["-p", "threshold_db:=loud"],
                             "Trying to set parameter 'threshold_db' to 'loud' of type 'STRING', expecting type 'DOUBLE'"),
    "-p that is not YAML": (["-p", "threshold_db:=[1"], "Couldn't parse parameter override rule: '-p threshold_db:=[1'"),
    "params file not YAML": ("sound_detector:\n  ros__parameters: [1, 2\n", "Couldn't parse params file"),
    "params file not ROS 2 params": ("- threshold_db\n- 3\n", "Couldn't parse params file"),
    "params file of the wrong type": ("sound_detector:\n  ros__parameters:\n    threshold_db: loud\n",
                                      "Trying to set parameter 'threshold_db' to 'loud' of type 'STRING'"),
    "params file missing": (None, "Error opening YAML file"),
}


@pytest.mark.parametrize("case", list(PARAMETER_CASES))
def test_bad_parameters_and_params_files_end_a_node_with_one_line_and_status_2(tmp_path, case):
    given, message = PARAMETER_CASES[case]
    if isinstance(given, list):
        args = given
    else:
        path = tmp_path / "params.yaml"
        if given is not None:
            path.write_text(given)
        args = ["--params-file", str(path)]
    with start_node("sound_detector", *args) as node:
        assert node.wait_exit(60) == 2
    assert "Traceback" not in node.output
    errors = [line for line in node.lines if line.strip()]
    assert len(errors) == 1 and message in errors[0] and errors[0].startswith("sound_detector: error:"), node.output


def test_a_damaged_session_file_is_moved_aside_with_one_line_not_respawned_into_a_new_session(tmp_path):
    state = tmp_path / "jimmy-behaviour.json"
    state.write_text('{"format": "playmates-behaviour-session/1", "sequ')  # torn
    with start_node("behaviour", "-p", "robot:=jimmy", "-p", "role:=learner", "-p", "strategy:=random",
                    "-p", "partner:=jenny", "-p", f"state_file:={state}") as node:
        assert node.wait_exit(60) == 2
    assert "Traceback" not in node.output
    (line,) = [line for line in node.lines if line.strip() and not line.startswith("[INFO]")]
    assert line.startswith(f"behaviour: session file {state} is damaged") and f"moved it to {state}.corrupt" in line
    assert (tmp_path / "jimmy-behaviour.json.corrupt").is_file() and not state.exists()


def test_a_strategy_that_does_not_exist_ends_the_behaviour_with_the_choices(tmp_path):
    with start_node("behaviour", "-p", "robot:=jimmy", "-p", "role:=learner", "-p", "strategy:=nosuch",
                    "-p", "partner:=jenny", "-p", f"state_file:={tmp_path / 's.json'}") as node:
        assert node.wait_exit(60) == 2
    assert "Traceback" not in node.output
    assert "behaviour: strategy 'nosuch' is not one of random, goal-directed" in node.output
    assert "switch-sides" in node.output
