"""A behaviour session file that is damaged or lies: a clear error, the file kept, never a traceback.

A session file is written by the behaviour core itself, so damage means a disk fault or a hand
edit. The real file of a session is mutated value by value (text, nan, inf, -1, 10^12, lists,
mappings, null, true, deletions); resuming from each must start or raise BehaviourError.
"""

from __future__ import annotations

import copy
import json
import math

import pytest
from behaviour_rig import PLAYGROUND, learner_role, make_rig, settings
from test_bad_input_files import BAD_VALUES, _leaves

from playmates.behaviour import BehaviourError
from playmates.behaviour.fsm import Behaviour
from playmates.behaviour.persistence import SessionStore
from playmates.errors import PlaymatesError


def session_of_one_interaction(tmp_path):
    path = tmp_path / "jimmy.json"
    rig = make_rig(learner_role("goal-directed", seed=3), state_file=path, budget=2)
    rig.start()
    rig.run_until(lambda: rig.fsm.completed >= 1)
    return json.loads(path.read_text())


def resume(path):
    Behaviour(settings(budget=2), learner_role("goal-directed", seed=3), PLAYGROUND, SessionStore(path)).start(0.0)


def test_every_mutation_of_a_session_file_resumes_or_is_a_clear_error(tmp_path):
    base = session_of_one_interaction(tmp_path)
    path = tmp_path / "mutated.json"
    tried = 0
    for where in _leaves(base):
        for value in [*BAD_VALUES, "<delete>"]:
            data = copy.deepcopy(base)
            node = data
            for p in where[:-1]:
                node = node[p]
            if value == "<delete>":
                del node[where[-1]]
            else:
                node[where[-1]] = value
            path.write_text(json.dumps(data))
            tried += 1
            try:
                resume(path)
            except PlaymatesError:
                continue
            except Exception as exc:  # noqa: BLE001 - the point: nothing else may escape
                pytest.fail(f"{'.'.join(map(str, where))} = {value!r}: {type(exc).__name__}: {exc}")
    assert tried > 200


@pytest.mark.parametrize(("key", "value", "message"), [
    ("sequence", math.inf, r"'sequence': inf is not a count"),
    ("sequence", 1.5, r"'sequence': 1\.5 is not a count"),
    ("completed", -1, r"'completed': -1 is not a count"),
    ("next_action_id", "7", r"'next_action_id': '7' is not a count"),
])
def test_a_count_that_is_not_a_count_is_named(tmp_path, key, value, message):
    data = session_of_one_interaction(tmp_path)
    data[key] = value
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(data))
    with pytest.raises(BehaviourError, match=rf"session file .*edited.json lacks or mangles {message}; remove it"):
        resume(path)


def test_an_unacknowledged_record_that_is_not_a_record_is_named(tmp_path):
    data = session_of_one_interaction(tmp_path)
    assert data["unacked"], "the rig acknowledges nothing, so the record is still unacknowledged"
    data["unacked"][0]["sound"] = "false"
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(data))
    with pytest.raises(BehaviourError, match=r"interaction jimmy#1 refused: 'sound' must be true or false"):
        resume(path)


def test_a_torn_session_file_is_moved_aside_with_a_clear_message(tmp_path):
    path = tmp_path / "jimmy.json"
    path.write_text(json.dumps(session_of_one_interaction(tmp_path))[:-40])
    with pytest.raises(BehaviourError, match=r"jimmy.json is damaged .*moved it to .*jimmy.json.corrupt"):
        resume(path)
    assert (tmp_path / "jimmy.json.corrupt").exists() and not path.exists()


def test_the_session_file_is_read_once_and_before_the_first_tick(tmp_path):
    # The node reads it while it is built (a damaged one stops it before it spins); start()
    # does not read it again, nor resume twice.
    good = tmp_path / "jimmy.json"
    good.write_text(json.dumps(session_of_one_interaction(tmp_path)))
    fsm = Behaviour(settings(budget=2), learner_role("goal-directed", seed=3), PLAYGROUND, SessionStore(good))
    assert fsm.load() is True and fsm.completed == 1
    good.write_text("{not json")  # were it read again, this would now be refused
    fsm.start(0.0)
    assert fsm.completed == 1 and fsm.load() is True
    torn = tmp_path / "torn.json"
    torn.write_text('{"format": "playmates-behaviour-session/1", "seq')
    with pytest.raises(BehaviourError, match="torn.json is damaged"):
        Behaviour(settings(budget=2), learner_role(), PLAYGROUND, SessionStore(torn)).load()
