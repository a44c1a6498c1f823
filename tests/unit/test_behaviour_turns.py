"""The turn protocol: one holder at a time, lost messages only delay, repeated turns are resends."""

from __future__ import annotations

import random

import pytest

from playmates.behaviour import BehaviourError
from playmates.behaviour.signals import Turn
from playmates.behaviour.turns import TurnTaker


def test_hand_over_and_take():
    jimmy, jenny = TurnTaker("jimmy", "jenny", "jimmy"), TurnTaker("jenny", "jimmy", "jimmy")
    assert jimmy.mine and not jenny.mine
    turn = jimmy.hand_over(3, now=0.0)
    assert turn == Turn("jimmy", "jenny", 1, 3) and not jimmy.mine
    assert jenny.receive(turn, 0.1).kind == "taken" and jenny.mine
    assert jenny.receive(turn, 0.2).kind == "resend" and jenny.duplicates == 1  # a repeat changes nothing
    assert jenny.mine and jenny.number == 1


def test_hand_over_is_resent_until_the_other_sides_next_turn_is_seen():
    jimmy = TurnTaker("jimmy", "jenny", "jimmy", resend_period=1.0)
    turn = jimmy.hand_over(1, now=0.0)
    assert jimmy.due(0.5) is None
    assert jimmy.due(1.0) == turn and jimmy.due(1.5) is None and jimmy.due(2.0) == turn
    assert jimmy.receive(Turn("jenny", "jimmy", 2, 1), 2.1).kind == "taken"
    assert jimmy.due(10.0) is None  # answered: no more resends


def test_foreign_and_own_messages_are_ignored_and_a_misaddressed_turn_is_an_error():
    jenny = TurnTaker("jenny", "jimmy", "jimmy")
    assert jenny.receive(Turn("jenny", "jimmy", 1, 1), 0).kind == "ignored"  # our own echo
    assert jenny.receive(Turn("bob", "jenny", 1, 1), 0).kind == "ignored"
    with pytest.raises(BehaviourError, match="'partner' parameter"):
        jenny.receive(Turn("jimmy", "bob", 1, 1), 0)
    with pytest.raises(BehaviourError, match="it is jimmy's"):
        jenny.hand_over(0, 0)


def test_final_turn_is_repeated_only_when_the_other_side_shows_it_missed_it():
    jimmy, jenny = TurnTaker("jimmy", "jenny", "jimmy", 1.0), TurnTaker("jenny", "jimmy", "jimmy", 1.0)
    jenny.receive(jimmy.hand_over(1, 0), 0)
    handback = jenny.hand_over(1, 1)
    jimmy.receive(handback, 1)
    final = jimmy.hand_over(2, 2, end=True)
    assert final.next_robot == "" and jimmy.ended and jimmy.due(10) is None
    jimmy.receive(handback, 11)  # jenny resends: she did not get the final turn
    assert jimmy.due(12) == final and jimmy.due(14) is None
    assert jenny.receive(final, 12).kind == "ended" and jenny.ended and jenny.due(20) is None


@pytest.mark.parametrize("seed", range(5))
def test_lossy_duplicating_link_gives_strict_alternation(seed):
    rng = random.Random(seed)
    sides = {"jimmy": TurnTaker("jimmy", "jenny", "jimmy", 0.5), "jenny": TurnTaker("jenny", "jimmy", "jimmy", 0.5)}
    acted: list[str] = []
    in_flight: list[tuple[float, Turn]] = []
    now = 0.0
    while len(acted) < 20 and now < 500:
        now += 0.1
        for name, side in sides.items():
            if side.mine:
                acted.append(name)
                in_flight.append((now + rng.uniform(0.0, 0.3), side.hand_over(len(acted), now)))
            turn = side.due(now)
            if turn is not None:
                in_flight.append((now + rng.uniform(0.0, 0.3), turn))
        arrived = [m for m in in_flight if m[0] <= now]
        in_flight = [m for m in in_flight if m[0] > now]
        for _, turn in arrived:
            r = rng.random()
            copies = 0 if r < 0.35 else 2 if r < 0.5 else 1  # lost, duplicated, delivered
            for _ in range(copies):
                sides[turn.next_robot].receive(turn, now)
        assert not (sides["jimmy"].mine and sides["jenny"].mine)
    assert acted == ["jimmy", "jenny"] * 10
    assert sides["jimmy"].resends + sides["jenny"].resends > 0


def test_state_round_trips_and_resends_at_once_after_a_restart():
    jimmy = TurnTaker("jimmy", "jenny", "jimmy", 1.0)
    turn = jimmy.hand_over(4, now=100.0)
    again = TurnTaker("jimmy", "jenny", "jimmy", 1.0)
    again.restore(jimmy.state())
    assert again.number == 1 and not again.mine and again.due(0.0) == turn
    with pytest.raises(BehaviourError, match="bad turn state"):
        again.restore({"number": "x"})
