"""The world driven by the real Dynamixel driver through the servo pty, at several real-time factors.

The simulation steps in its own thread, paced at the real-time factor; the driver (the same
RobotDriver the dynamixel node runs) opens the pty link the simulation created and ticks on the
simulation's clock, as the node would on /clock. Outcomes come only from what the servos did.
"""

from __future__ import annotations

import sys
import threading
import time

import pytest

from playmates.dynamixel.driver import DONE, FAILED, RobotDriver
from playmates_sim.bridge import GIL_SWITCH_INTERVAL
from playmates_sim.faults import FaultSchedule, parse_spec
from playmates_sim.layout import Pose
from playmates_sim.simulation import SimOptions, Simulation

SIM_GRAPH_LATENCY_MS = 25.0  # ros_ws/src/playmates_ros/graphs/sim.yaml's latency_ms


class Running:
    """A Simulation stepping in a background thread at its real-time factor."""

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.outcomes = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        held = False
        while not self._stop.is_set():
            if self.sim.lagging() is not None:  # as the bridge does: wait for a late driver
                held = True
                time.sleep(0.0005)
                continue
            if held:
                held = False
                self.sim.clock.resync()
            out = self.sim.step()
            self.outcomes += out.outcomes
            self.sim.clock.pace()

    def __enter__(self) -> Running:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(5)

    @property
    def now(self) -> float:
        return self.sim.clock.now


def act(run: Running, driver: RobotDriver, primitive: str, parameter: str, request_id: int, timeout: float = 20.0):
    """Request an arm action and tick the driver on sim time until it is done; return new outcomes."""
    before = len(run.outcomes)
    driver.request(request_id, primitive, parameter)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        driver.tick(run.now)
        for event in driver.pop_events():
            if event.id == request_id and event.state == FAILED:
                raise AssertionError(f"{primitive} {parameter} failed: {event.reason}")
            if event.id == request_id and event.state == DONE:
                time.sleep(0.05)
                return run.outcomes[before:]
        time.sleep(0.01)
    raise AssertionError(f"{primitive} {parameter} did not finish within {timeout} s wall")


def drive_to(run: Running, driver: RobotDriver, x_target: float, speed: float = 0.08, timeout: float = 20.0) -> None:
    """Drive straight ahead on the driver's odometry until it has covered ``x_target`` m."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        driver.tick(run.now)
        if driver.odometry.x >= x_target:
            driver.set_twist(0.0, 0.0, run.now)
            for _ in range(5):
                driver.tick(run.now)
                time.sleep(0.01)
            return
        driver.set_twist(speed, 0.0, run.now)
        time.sleep(0.01)
    raise AssertionError("did not get there")


@pytest.fixture()
def simulation(tmp_path):
    # The simulation and the driver share this process here (in a run they are two processes):
    # hand the interpreter over as often as the bridge process does, so replies are not late.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(GIL_SWITCH_INTERVAL)
    made = []

    def make(setting: str, rtf: float, faults: FaultSchedule | None = None, at: tuple[float, float] | None = None):
        # The driver here ticks every 10 ms of wall time: hold the world after 0.05 s of sim time without it.
        sim = Simulation(SimOptions(setting=setting, robots=("jimmy",), rtf=rtf, link_dir=tmp_path, hold_after=0.05,
                                    cameras=False, audio=False), faults)
        sim.start()
        if at is not None:
            sim.world.robots["jimmy"].body.pose = Pose(at[0], at[1], 0.0)
        desc = sim.models["jimmy"].description
        # Reply timeouts planned as the sim graph plans them (latency_ms 25): a reply that a
        # loaded machine delivers after a shorter timeout would be counted as lost, not as what it was.
        driver = RobotDriver.open(desc, port=str(tmp_path / "jimmy" / "ttyDXL"), latency_ms=SIM_GRAPH_LATENCY_MS)
        assert driver.start() == []
        made.append((sim, driver))
        return sim, driver

    yield make
    for sim, driver in made:
        driver.close()
        sim.close()
    sys.setswitchinterval(interval)


def in_front(sim, object_id: str, distance: float) -> tuple[float, float]:
    obj = sim.world.layout.object(object_id)
    return obj.x - sim.models["jimmy"].base_front - distance, obj.y


@pytest.mark.parametrize("rtf", [1.5, 3.0])
def test_the_same_actions_give_the_same_outcomes_at_any_real_time_factor(simulation, rtf):
    sim, driver = simulation("act50-obj50", rtf)
    sim.world.robots["jimmy"].body.pose = Pose(*in_front(sim, "small-green", 0.10), 0.0)
    with Running(sim) as run:
        seen = []
        seen += act(run, driver, "poke", "fast", 1)
        seen += act(run, driver, "grasp", "medium", 2)
        seen += act(run, driver, "poke", "slow", 3)
    got = [(o.object_id, o.action(), o.sound) for o in seen]
    assert got == [
        ("small-green", "poke speed=fast distance=close", True),
        ("small-green", "grasp width=medium distance=close", False),  # act50: only poke sounds
        ("small-green", "poke speed=slow distance=close", True),
    ]


def test_stopping_at_each_distance_is_classified(simulation):
    # One approach, stopping at far, middle and close in turn and poking at each stop. The
    # driver's odometry decides where to stop (as the behaviour node's navigation does); the
    # world measures the distance at contact from the body it moved on the wheels.
    sim, driver = simulation("act50-obj50", 2.0)
    start_x, y = in_front(sim, "large-pink", 0.40)
    sim.world.robots["jimmy"].body.pose = Pose(start_x, y, 0.0)
    got = []
    with Running(sim) as run:
        for i, nominal in enumerate((0.24, 0.17, 0.10)):
            drive_to(run, driver, 0.40 - nominal, speed=0.05)
            got += [(o.object_id, o.parameters["distance"], o.distance_m) for o in act(run, driver, "poke", "medium", 7 + i)]
    assert [g[:2] for g in got] == [("large-pink", "far"), ("large-pink", "middle"), ("large-pink", "close")]
    assert [g[2] for g in got] == pytest.approx([0.24, 0.17, 0.10], abs=0.03)  # bins are 0.035 either side


def test_servo_faults_show_up_in_the_driver(simulation):
    faults = FaultSchedule([
        parse_spec("servo_lost_reply:jimmy:servo=right_shoulder_pitch:at=0.5:duration=1:probability=0.5"),
        parse_spec("servo_corrupt_checksum:jimmy:servo=left_elbow:at=0.5:duration=1:probability=0.5"),
        parse_spec("servo_overload:jimmy:servo=neck_tilt:at=0.2:duration=10"),
    ], seed=3)
    sim, driver = simulation("act50-obj50", 2.0, faults)
    desc = sim.models["jimmy"].description
    with Running(sim) as run:
        end = time.monotonic() + 5
        while run.now < 2.0 and time.monotonic() < end:
            driver.tick(run.now)
            time.sleep(0.01)
        # The neck's horn is held: moving it strains the servo into an overload alarm.
        driver.request(1, "neck", angle=0.0)
        failed = None
        end = time.monotonic() + 10
        while failed is None and time.monotonic() < end:
            driver.tick(run.now)
            failed = next((e for e in driver.pop_events() if e.id == 1 and e.state == FAILED), None)
            time.sleep(0.01)
    lost = driver.bus.stat(desc.joint("right_shoulder_pitch").id)
    counters = sim.buses["jimmy"].counters
    assert counters.dropped >= 1 and counters.corrupted >= 1
    assert lost.timeouts >= counters.dropped and lost.retries >= 1  # a loaded machine may add late replies
    assert driver.bus.stat(desc.joint("left_elbow").id).corrupt >= counters.corrupted
    assert failed is not None and "overload" in failed.reason
    fired = [e.split()[0] for _, e in faults.events]
    assert {"servo_lost_reply", "servo_corrupt_checksum", "servo_overload"} <= set(fired)
