"""The bus layer (DynamixelSDK underneath) against virtual servos on a pty."""

from __future__ import annotations

import threading

import pytest

from playmates.dynamixel import Bus, DynamixelError
from playmates.dynamixel.protocol import ERR_RANGE
from playmates_sim.servos import VirtualBus


@pytest.fixture()
def rig():
    servos = VirtualBus([1, 2, 3], emulate_timing=False)
    bus = Bus.open(servos.path, latency_ms=25.0, retries=2)  # generous: a loaded machine
    yield servos, bus
    bus.close()
    servos.close()


def test_items_by_name_and_one_transaction_per_span(rig):
    servos, bus = rig
    error, values = bus.read(2, "present_position", "present_temperature", "moving")
    assert error == 0 and values == {"present_position": 512, "present_temperature": 30, "moving": 0}
    assert bus.stat(2).transactions == 1
    assert bus.write(2, "led", 1) == 0 and servos.servo(2).get("led") == 1
    with pytest.raises(DynamixelError, match="present_position .* is read-only"):
        bus.write(2, "present_position", 5)
    with pytest.raises(DynamixelError, match="torque_limit = 2000 is out of range 0..1023"):
        bus.write(2, "torque_limit", 2000)
    assert bus.write_bytes(2, 30, bytes([0xFF, 0x07])) == ERR_RANGE  # the servo refuses it too
    assert bus.stat(2).fault_counts == {"range": 1}


def test_sync_write_and_registered_writes(rig):
    servos, bus = rig
    bus.sync_write(("goal_position", "moving_speed"), {1: (600, 50), 2: (400, 60), 3: (512, 0)})
    bus.read_item(1, "id")  # a round trip: the sync write has been handled
    assert [(servos.servo(i).get("goal_position"), servos.servo(i).get("moving_speed")) for i in (1, 2, 3)] == [
        (600, 50), (400, 60), (512, 0)]
    with pytest.raises(DynamixelError, match="not consecutive"):
        bus.sync_write(("goal_position", "torque_limit"), {1: (1, 2)})
    bus.register_write(1, "goal_position", 700)
    bus.register_write(2, "goal_position", 300)
    assert servos.servo(1).get("goal_position") == 600
    bus.action()
    assert bus.read_item(1, "goal_position") == 700 and bus.read_item(2, "goal_position") == 300


def test_silent_writes_when_status_return_level_is_one(rig):
    servos, bus = rig
    bus.write(3, "status_return_level", 1)
    bus.silent_writes.add(3)
    before = bus.stat(3).transactions
    assert bus.write(3, "goal_position", 800) == 0  # sent without waiting for a reply
    assert bus.stat(3).transactions == before
    assert bus.read_item(3, "goal_position") == 800


def test_failures_are_bounded_and_counted(rig):
    servos, bus = rig
    servos.unplug(1)
    with pytest.raises(DynamixelError, match="servo id 1: read of 1 byte.* failed after 3 attempt"):
        bus.read_item(1, "id")
    stats = bus.stat(1)
    assert (stats.transactions, stats.timeouts, stats.retries, stats.failures, stats.consecutive_failures) == (3, 3, 2, 1, 1)
    found, missing = bus.scan([1, 2, 3, 4], retries=0)
    assert found == {2: 12, 3: 12} and missing == [1, 4]


def test_threads_sharing_a_port_never_collide(rig):
    servos, bus = rig
    other = Bus(bus.port, retries=2)  # a second Bus object on the same device: same lock
    assert other.lock is bus.lock
    errors = []

    def hammer(b, dxl_id):
        try:
            for _ in range(40):
                assert b.read_item(dxl_id, "id") == dxl_id
        except (AssertionError, DynamixelError) as exc:
            errors.append(exc)

    threads = [threading.Thread(target=hammer, args=(b, i)) for b, i in ((bus, 1), (other, 2), (bus, 3))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
