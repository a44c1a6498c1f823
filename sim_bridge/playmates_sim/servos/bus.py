"""A pseudo-terminal with virtual AX-12As behind it: a Dynamixel bus the driver opens by path.

The driver opens ``bus.path`` (e.g. /dev/pts/7) exactly like /dev/ttyUSB0. A reader thread
decodes the instruction bytes (resynchronising after garbage), hands each packet to the servo
it addresses (SYNC_WRITE is split per id) and writes the status packet back, after the servo's
return delay and the wire time of the bytes at the baud rate, emulated in wall time
(``emulate_timing``). A servo whose baud rate register differs from the speed the host set on
the tty (more than 3 %) hears nothing, as on a real bus.

Motion is not advanced by the reader: the owner calls ``step(dt)`` with its clock (sim time,
possibly faster than real time), or ``start_clock()`` for a real-time stepping thread.
"""

from __future__ import annotations

import logging
import os
import random
import select
import termios
import threading
import time
import tty
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from playmates.dynamixel.port import sleep_until
from playmates.dynamixel.protocol import (
    BROADCAST_ID,
    SYNC_WRITE,
    Packet,
    PacketDecoder,
    encode_status,
    wire_time,
)
from playmates.dynamixel.robot import RobotDescription, load_robot
from playmates_sim import SimError
from playmates_sim.servos.servo import Reply, VirtualAX12

#: Spin only the last 0.2 ms before a reply is due: a pty's reply timeout is >= 32 ms
#: (playmates.dynamixel.port.PTY_LATENCY_MS), so a sleep that returns a little late costs
#: nothing, while spinning the whole return delay of every reply burnt a third of a core.
REPLY_SPIN = 0.0002

log = logging.getLogger(__name__)

#: termios speed constants -> bits per second (what the host asked the tty for).
_SPEEDS = {getattr(termios, f"B{b}"): b for b in (
    9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 576000, 921600, 1000000,
    1152000, 1500000, 2000000, 2500000, 3000000, 3500000, 4000000,
) if hasattr(termios, f"B{b}")}


@dataclass
class ReplyFaults:
    """Injected faults on one servo's replies: counts to drop or corrupt, or probabilities."""

    drop: int = 0
    corrupt: int = 0
    drop_probability: float = 0.0
    corrupt_probability: float = 0.0


@dataclass
class BusCounters:
    packets: int = 0
    replies: int = 0
    dropped: int = 0
    corrupted: int = 0
    ignored_baud: int = 0
    handler_errors: int = 0
    decoder_errors: dict[str, int] = field(default_factory=dict)


class VirtualBus:
    """N virtual AX-12As on one pseudo-terminal.

    ``servos``: VirtualAX12 objects (or ids). ``robot``: an optional RobotDescription, which
    enables the joint-level view (``joint_positions()``, ``wheel_speeds()``).
    """

    def __init__(
        self,
        servos: Iterable[VirtualAX12 | int],
        emulate_timing: bool = True,
        robot: RobotDescription | None = None,
        link: str | Path | None = None,
        seed: int | None = None,
        reply_spin: float = REPLY_SPIN,
    ) -> None:
        self.servos: list[VirtualAX12] = [s if isinstance(s, VirtualAX12) else VirtualAX12(s) for s in servos]
        self.emulate_timing = emulate_timing
        self.reply_spin = float(reply_spin)
        self.robot = robot
        self.counters = BusCounters()
        self.faults: dict[int, ReplyFaults] = {}
        self.lock = threading.RLock()
        self._random = random.Random(seed)
        self._decoder = PacketDecoder()
        self._wire_free = 0.0
        self._master, self._slave = os.openpty()
        # Raw on both ends: no echo, no CR/LF translation, every byte value passes.
        tty.setraw(self._master)
        tty.setraw(self._slave)
        self.path = os.ttyname(self._slave)
        self.link = Path(link) if link else None
        if self.link:
            if self.link.is_symlink() or self.link.exists():
                self.link.unlink()
            self.link.symlink_to(self.path)
        self._stop = threading.Event()
        self._reader = threading.Thread(target=self._serve, name=f"virtual-dxl {self.path}", daemon=True)
        self._clock: threading.Thread | None = None
        self._clock_stop = threading.Event()
        self.sim_time = 0.0
        self._reader.start()

    # -- construction from a robot description ---------------------------------------------

    @classmethod
    def for_robot(cls, robot: str | Path | RobotDescription, pose: str = "home", **kwargs) -> VirtualBus:
        """The servos of hw/<robot>.yaml, joints at the named pose, factory settings otherwise."""
        desc = robot if isinstance(robot, RobotDescription) else load_robot(robot)
        angles = desc.poses.get(pose, {})
        servos = [VirtualAX12(j.id, j.to_units(angles.get(j.name, 0.0))) for j in desc.joints]
        servos += [VirtualAX12(w.id) for w in desc.wheels]
        return cls(servos, robot=desc, **kwargs)

    # -- access -------------------------------------------------------------------------------

    def servo(self, dxl_id: int) -> VirtualAX12:
        """The servo that currently has id ``dxl_id`` (ids change with WRITE and RESET)."""
        for s in self.servos:
            if s.id == dxl_id:
                return s
        raise SimError(f"no virtual servo has id {dxl_id}; ids on {self.path}: {sorted(s.id for s in self.servos)}")

    def _spec_servo(self, name: str) -> tuple[object, VirtualAX12]:
        if self.robot is None:
            raise SimError("this virtual bus was not built from a robot description (use VirtualBus.for_robot)")
        try:
            spec = self.robot.joint(name)
        except Exception:
            spec = self.robot.wheel(name)
        return spec, self._by_original_id(spec.id)

    def _by_original_id(self, dxl_id: int) -> VirtualAX12:
        return self.servo(dxl_id)

    def joint_positions(self) -> dict[str, float]:
        """Joint angles (rad, the robot's convention of hw/<robot>.yaml) of every joint."""
        with self.lock:
            return {j.name: (self.servo(j.id).position - j.offset) * j.direction for j in self._joints()}

    def joint_velocities(self) -> dict[str, float]:
        """Joint speeds (rad/s, the robot's convention) of every joint."""
        with self.lock:
            return {j.name: self.servo(j.id).velocity * j.direction for j in self._joints()}

    def joint_moving(self) -> dict[str, bool]:
        with self.lock:
            return {j.name: self.servo(j.id).moving for j in self._joints()}

    def wheel_speeds(self) -> dict[str, float]:
        """Wheel speeds in rad/s, positive driving the robot forward (left_wheel, right_wheel)."""
        if self.robot is None:
            raise SimError("wheel_speeds() needs a bus built with VirtualBus.for_robot")
        with self.lock:
            return {w.name: self.servo(w.id).velocity * w.direction for w in self.robot.wheels}

    def _joints(self):
        if self.robot is None:
            raise SimError("joint views need a bus built with VirtualBus.for_robot")
        return self.robot.joints

    # -- faults ----------------------------------------------------------------------------------

    def drop_replies(self, dxl_id: int, count: int = 1, probability: float = 0.0) -> None:
        """Lose the next ``count`` replies of ``dxl_id`` (and each later one with ``probability``)."""
        f = self.faults.setdefault(dxl_id, ReplyFaults())
        f.drop += count
        f.drop_probability = probability

    def corrupt_replies(self, dxl_id: int, count: int = 1, probability: float = 0.0) -> None:
        """Send the next ``count`` replies of ``dxl_id`` with a wrong checksum."""
        f = self.faults.setdefault(dxl_id, ReplyFaults())
        f.corrupt += count
        f.corrupt_probability = probability

    def clear_faults(self) -> None:
        self.faults.clear()
        with self.lock:
            for s in self.servos:
                s.obstacle = False
                s.online = True

    def unplug(self, dxl_id: int) -> None:
        """The servo stops answering (cable off); ``plug`` brings it back."""
        with self.lock:
            self.servo(dxl_id).online = False

    def plug(self, dxl_id: int) -> None:
        with self.lock:
            self.servo(dxl_id).online = True

    def block(self, dxl_id: int, blocked: bool = True) -> None:
        """Hold the servo's horn (an obstacle): it strains and raises an overload alarm."""
        with self.lock:
            self.servo(dxl_id).obstacle = blocked

    def overheat(self, dxl_id: int, celsius: float = 80.0) -> None:
        """Heat the servo to ``celsius``; above its temperature limit it raises an overheating alarm."""
        with self.lock:
            self.servo(dxl_id).set_temperature(celsius)

    def set_voltage(self, dxl_id: int, volts: float) -> None:
        """Supply voltage at the servo; outside its limits (6.0..14.0 V) it reports input voltage."""
        with self.lock:
            self.servo(dxl_id).set_voltage(volts)

    def power_cycle(self, dxl_id: int) -> None:
        """Power off and on: RAM back to defaults (torque off, lock cleared), EEPROM kept."""
        with self.lock:
            self.servo(dxl_id).power_cycle()

    # -- clock -------------------------------------------------------------------------------------

    def step(self, dt: float) -> None:
        """Advance every servo by ``dt`` seconds of the owner's clock."""
        with self.lock:
            for s in self.servos:
                s.step(dt)
            self.sim_time += dt

    def start_clock(self, rate: float = 200.0, speed: float = 1.0) -> None:
        """Step in a background thread at ``rate`` Hz, ``speed`` x real time (standalone use)."""
        if self._clock is not None:
            return
        self._clock_stop.clear()

        def run() -> None:
            period = 1.0 / rate
            last = time.perf_counter()
            while not self._clock_stop.wait(period):
                now = time.perf_counter()
                self.step((now - last) * speed)
                last = now

        self._clock = threading.Thread(target=run, name="virtual-dxl clock", daemon=True)
        self._clock.start()

    def stop_clock(self) -> None:
        if self._clock is not None:
            self._clock_stop.set()
            self._clock.join(timeout=2.0)
            self._clock = None

    # -- the wire ---------------------------------------------------------------------------------

    def host_baudrate(self) -> int | None:
        """The speed the host set on the tty, or None if unknown."""
        try:
            speed = termios.tcgetattr(self._slave)[5]
        except termios.error:
            return None
        return _SPEEDS.get(speed)

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                ready, _, _ = select.select([self._master], [], [], 0.1)
                if not ready:
                    continue
                data = os.read(self._master, 4096)
            except OSError:
                if self._stop.is_set():
                    return
                time.sleep(0.01)  # no client has the slave open: EIO until one does
                continue
            arrived = time.perf_counter()
            for packet in self._decoder.feed(data):
                try:
                    self._dispatch(packet, arrived)
                except Exception:  # noqa: BLE001 - one bad packet must not silence the whole bus
                    self.counters.handler_errors += 1
                    log.exception("virtual bus %s: packet %r could not be handled", self.path, packet)

    def _dispatch(self, packet: Packet, arrived: float) -> None:
        self.counters.packets += 1
        host = self.host_baudrate()
        baud = host or 1_000_000
        # The instruction was on the wire for its length at the baud rate.
        end_of_instruction = max(arrived, self._wire_free) + wire_time(packet.length + 4, baud)
        self._wire_free = end_of_instruction
        with self.lock:
            if packet.id == BROADCAST_ID and packet.code == SYNC_WRITE and packet.checksum_ok:
                self._sync_write(packet, host)
                return
            targets = [s for s in self.servos if s.online and (packet.id == BROADCAST_ID or s.id == packet.id)]
            targets = [s for s in targets if self._hears(s, host)]
            replies = [(s, s.handle(packet)) for s in targets]
        for servo, reply in replies:
            if reply is not None:
                self._send(servo, reply, end_of_instruction, baud)

    def _hears(self, servo: VirtualAX12, host: int | None) -> bool:
        if host is None or abs(servo.baudrate - host) <= 0.03 * host:
            return True
        self.counters.ignored_baud += 1
        return False

    def _sync_write(self, packet: Packet, host: int | None) -> None:
        params = packet.params
        if len(params) < 2:
            return
        address, length = params[0], params[1]
        chunk = length + 1
        body = params[2:]
        for k in range(0, len(body) - chunk + 1, chunk):
            dxl_id, data = body[k], body[k + 1 : k + chunk]
            for s in self.servos:
                if s.online and s.id == dxl_id and self._hears(s, host):
                    s.write_block(address, data)

    def _send(self, servo: VirtualAX12, reply: Reply, after: float, baud: int) -> None:
        wire = encode_status(reply.id, reply.error & 0x7F, reply.params)
        fault = self.faults.get(reply.id)
        if fault is not None:
            if fault.drop > 0 or (fault.drop_probability and self._random.random() < fault.drop_probability):
                fault.drop = max(0, fault.drop - 1)
                self.counters.dropped += 1
                return
            if fault.corrupt > 0 or (fault.corrupt_probability and self._random.random() < fault.corrupt_probability):
                fault.corrupt = max(0, fault.corrupt - 1)
                wire = wire[:-1] + bytes(((wire[-1] + 0x5A) & 0xFF,))
                self.counters.corrupted += 1
        start = after + servo.return_delay
        done = start + wire_time(len(wire), baud)
        self._wire_free = done
        if self.emulate_timing:
            sleep_until(done, self.reply_spin)
        try:
            os.write(self._master, wire)
        except OSError:
            return
        self.counters.replies += 1

    # -- lifetime -----------------------------------------------------------------------------------

    def close(self) -> None:
        self.stop_clock()
        self._stop.set()
        self._reader.join(timeout=2.0)
        for fd in (self._master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.link and self.link.is_symlink():
            self.link.unlink()

    def __enter__(self) -> VirtualBus:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
