"""One virtual AX-12A: its control table, the instructions it obeys, and its physics.

Behaviour follows the AX-12A e-manual (shared/reference/ax12a-protocol1.md):

* memory is the control table image of ``playmates.dynamixel.control_table.AX12A`` (EEPROM and
  RAM with their defaults); RESET restores it, id included (1);
* READ/WRITE/REG_WRITE/ACTION/PING/RESET (SYNC_WRITE is split per servo by the bus); status
  error bits: range (address or value out of range, read-only, locked EEPROM), angle limit
  (goal outside the CW/CCW limits; the goal is clamped), checksum, instruction (unknown
  instruction, malformed parameters, ACTION with nothing registered), overload, overheating,
  input voltage;
* alarm shutdown: a condition whose bit is in ``alarm_shutdown`` turns torque off, and torque
  stays off until torque enable is written 1 again;
* ``step(dt)`` moves toward the goal at the moving speed (0.111 rpm/unit, 0 = top speed), or in
  wheel mode (both angle limits 0) turns at moving-speed/1023 of top speed; present load follows
  effort, temperature follows load with a first-order thermal lag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from playmates.dynamixel.control_table import (
    AX12A,
    DIRECTION_BIT,
    MAX_SPEED_RAD_S,
    RAD_PER_POSITION_UNIT,
    RAD_S_PER_SPEED_UNIT,
    ControlTable,
    signed_from_direction_bit,
)
from playmates.dynamixel.protocol import (
    ACTION,
    ERR_ANGLE_LIMIT,
    ERR_CHECKSUM,
    ERR_INSTRUCTION,
    ERR_OVERHEATING,
    ERR_OVERLOAD,
    ERR_RANGE,
    ERR_VOLTAGE,
    PING,
    READ,
    REG_WRITE,
    RESET,
    WRITE,
    Packet,
)

#: Load (fraction of max torque) of a servo moving freely at top speed, and holding still.
FREE_LOAD_AT_TOP_SPEED = 0.35
HOLDING_LOAD = 0.04
#: Thermal model: steady state ambient + RISE_AT_FULL_LOAD * |load|, time constant THERMAL_TAU.
AMBIENT_C = 30.0
RISE_AT_FULL_LOAD_C = 55.0
THERMAL_TAU_S = 120.0
#: How long a stalled servo strains before it reports overload.
STALL_TIME_S = 0.2


@dataclass
class Reply:
    """What a servo sends back: the error byte and the parameters of its status packet."""

    error: int
    params: bytes = b""
    id: int = 1  #: the id the servo had when the instruction arrived (RESET and id writes change it)


class VirtualAX12:
    """A virtual AX-12A with id ``dxl_id`` at position ``position`` (units, 512 = centre)."""

    def __init__(self, dxl_id: int = 1, position: int = 512, table: ControlTable = AX12A) -> None:
        self.table = table
        self.memory = table.defaults()
        self.memory[table["id"].address] = dxl_id
        self._position = float(position)  # units, fractional between steps
        self._velocity = 0.0  # rad/s, signed (CCW = increasing position)
        self._load = 0.0  # signed fraction of max torque
        self._temperature = AMBIENT_C
        self._alarm_latched = False
        self._overload = False
        self._stall = 0.0
        self._registered: tuple[int, bytes] | None = None
        self.obstacle = False  #: injected: the horn is blocked, the servo cannot move
        self.voltage = 12.0  #: supply voltage (V), injectable
        self.online = True  #: False: the servo is unplugged and answers nothing
        self._sync_registers()

    # -- registers --------------------------------------------------------------------------

    def get(self, name: str) -> int:
        item = self.table[name]
        return int.from_bytes(self.memory[item.address : item.address + item.size], "little")

    def _set(self, name: str, value: int) -> None:
        item = self.table[name]
        self.memory[item.address : item.address + item.size] = int(value).to_bytes(item.size, "little")

    @property
    def id(self) -> int:
        return self.get("id")

    @property
    def baudrate(self) -> int:
        return int(round(2_000_000 / (self.get("baud_rate") + 1)))

    @property
    def return_delay(self) -> float:
        """Seconds the servo waits before answering."""
        return self.get("return_delay_time") * 2e-6

    @property
    def status_return_level(self) -> int:
        return self.get("status_return_level")

    # -- the state the world reads --------------------------------------------------------------

    @property
    def wheel_mode(self) -> bool:
        return self.get("cw_angle_limit") == 0 and self.get("ccw_angle_limit") == 0

    @property
    def torque_enabled(self) -> bool:
        return bool(self.get("torque_enable"))

    @property
    def position(self) -> float:
        """Present position in radians from the centre (CCW positive), continuous."""
        return (self._position - 512.0) * RAD_PER_POSITION_UNIT

    @property
    def position_units(self) -> float:
        return self._position

    @property
    def velocity(self) -> float:
        """Output shaft speed in rad/s (CCW positive), in either mode."""
        return self._velocity

    @property
    def moving(self) -> bool:
        return abs(self._velocity) > 1e-9

    @property
    def load(self) -> float:
        """Signed fraction of max torque the servo exerts."""
        return self._load

    @property
    def temperature(self) -> float:
        return self._temperature

    @property
    def error_state(self) -> int:
        """The condition bits every status packet carries (voltage, overheating, overload)."""
        bits = 0
        volts10 = self.voltage * 10.0
        if not self.get("min_voltage_limit") <= volts10 <= self.get("max_voltage_limit"):
            bits |= ERR_VOLTAGE
        if self._temperature > self.get("temperature_limit"):
            bits |= ERR_OVERHEATING
        if self._overload:
            bits |= ERR_OVERLOAD
        return bits

    # -- injectable faults ----------------------------------------------------------------------

    def set_temperature(self, celsius: float) -> None:
        """Force the temperature (e.g. above the limit to raise an overheating alarm)."""
        self._temperature = float(celsius)
        self._check_alarms()
        self._sync_registers()

    def set_voltage(self, volts: float) -> None:
        """Change the supply voltage (outside the voltage limits: the input voltage error bit)."""
        self.voltage = float(volts)
        self._check_alarms()
        self._sync_registers()

    # -- instructions ---------------------------------------------------------------------------

    def handle(self, packet: Packet) -> Reply | None:
        """Obey one instruction packet addressed to this servo (or broadcast); return the reply.

        Returns None when protocol 1.0 says nothing is sent (broadcast, status return level);
        the bus decides about the wire (timing, injected faults).
        """
        broadcast = packet.id == 0xFE
        # The reply follows the settings the instruction found, not the ones it wrote.
        level, dxl_id = self.status_return_level, self.id
        if not packet.checksum_ok:
            return None if broadcast else Reply(ERR_CHECKSUM | self.error_state, b"", dxl_id)
        code, params = packet.code, packet.params
        error = 0
        data = b""
        if code == PING:
            pass
        elif code == READ:
            if len(params) != 2:
                error |= ERR_INSTRUCTION
            else:
                address, length = params
                if address + length > len(self.memory) or length == 0:
                    error |= ERR_RANGE
                else:
                    data = bytes(self.memory[address : address + length])
        elif code == WRITE:
            error |= self._write(params) if params else ERR_INSTRUCTION
        elif code == REG_WRITE:
            if len(params) < 2:
                error |= ERR_INSTRUCTION
            else:
                self._registered = (params[0], bytes(params[1:]))
                self._set("registered", 1)
        elif code == ACTION:
            if self._registered is None:
                error |= ERR_INSTRUCTION
            else:
                address, payload = self._registered
                self._registered = None
                self._set("registered", 0)
                error |= self._write(bytes((address,)) + payload)
        elif code == RESET:
            reply = Reply(self.error_state, b"", dxl_id)
            self._factory_reset()
            return None if broadcast else self._filter(code, reply, level)
        else:
            error |= ERR_INSTRUCTION
        if broadcast:
            return None
        return self._filter(code, Reply(error | self.error_state, data, dxl_id), level)

    @staticmethod
    def _filter(code: int, reply: Reply, level: int) -> Reply | None:
        if code == PING or (code == READ and level >= 1) or level >= 2:
            return reply
        return None

    def write_block(self, address: int, data: bytes) -> int:
        """A write as SYNC_WRITE delivers it; returns the error bits (nobody hears them)."""
        return self._write(bytes((address,)) + data)

    def _write(self, params: bytes) -> int:
        address, data = params[0], params[1:]
        end = address + len(data)
        if not data or end > len(self.memory):
            return ERR_RANGE
        error = 0
        new = bytearray(self.memory)
        new[address:end] = data
        for item in self.table.covering(address, len(data)):
            value = int.from_bytes(new[item.address : item.address + item.size], "little")
            old = self.get(item.name)
            if value == old:
                if item.name == "goal_position":
                    self._written(item.name, value)  # the same goal still switches torque on
                continue
            locked = item.eeprom or item.name == "lock"  # lock itself clears only at power-off
            if not item.writable or (locked and self.get("lock")):
                error |= ERR_RANGE
                continue
            if not item.low <= value <= item.maximum:
                error |= ERR_RANGE
                continue
            if item.name == "goal_position" and not self.wheel_mode:
                lo, hi = self.get("cw_angle_limit"), self.get("ccw_angle_limit")
                if not lo <= value <= hi:
                    error |= ERR_ANGLE_LIMIT
                    value = min(hi, max(lo, value))
            self._set(item.name, value)
            self._written(item.name, value)
        # Bytes outside any item (reserved addresses) are ignored, as on the real servo.
        return error

    def _written(self, name: str, value: int) -> None:
        if name == "torque_enable":
            if value:
                self._alarm_latched = False
                self._overload = False
                self._stall = 0.0
                self._check_alarms()  # still hot: the alarm shuts it down again at once
        elif name == "goal_position" and not self._alarm_latched:
            # The AX-12 switches torque on when it is given a goal.
            self._set("torque_enable", 1)
        elif name == "max_torque":
            self._set("torque_limit", value)

    def power_cycle(self) -> None:
        """RAM area back to its defaults (EEPROM kept); torque limit from max torque."""
        eeprom = bytes(self.memory[:24])
        self.memory = self.table.defaults()
        self.memory[:24] = eeprom
        self._set("torque_limit", self.get("max_torque"))
        self._set("goal_position", max(0, min(1023, int(round(self._position)))))
        self._registered = None
        self._alarm_latched = False
        self._overload = False
        self._velocity = 0.0
        self._sync_registers()

    def _factory_reset(self) -> None:
        self.memory = self.table.defaults()
        self._registered = None
        self._alarm_latched = False
        self._overload = False
        self._sync_registers()

    # -- physics --------------------------------------------------------------------------------

    def step(self, dt: float) -> None:
        """Advance the servo by ``dt`` seconds of the owner's clock."""
        if dt <= 0:
            return
        torque = self.torque_enabled and self.online
        top = MAX_SPEED_RAD_S * min(1.0, self.voltage / 12.0)
        limit = self.get("torque_limit") / 1023.0
        if not torque:
            self._velocity = 0.0
            self._load = 0.0
        elif self.wheel_mode:
            command = signed_from_direction_bit(self.get("moving_speed")) / 1023.0
            # Wheel-mode speed is CCW for 0..1023 and CW with bit 10 set.
            self._velocity = 0.0 if self.obstacle else command * top
            self._position = (self._position + self._velocity * dt / RAD_PER_POSITION_UNIT) % 1024.0
            self._load = (limit if self.obstacle and command else abs(command) * FREE_LOAD_AT_TOP_SPEED) * (
                1 if command >= 0 else -1
            )
            self._strain(self.obstacle and command != 0, dt)
        else:
            goal = float(self.get("goal_position"))
            units = self.get("moving_speed") & 0x3FF
            speed = top if units == 0 else min(top, units * RAD_S_PER_SPEED_UNIT)
            error_units = goal - self._position
            margin = self.get("cw_compliance_margin") if error_units < 0 else self.get("ccw_compliance_margin")
            if self.obstacle and abs(error_units) > margin:
                self._velocity = 0.0
                self._load = math.copysign(limit, error_units)
                self._strain(True, dt)
            else:
                max_step = speed * dt / RAD_PER_POSITION_UNIT
                step = max(-max_step, min(max_step, error_units))
                self._position += step
                self._velocity = step * RAD_PER_POSITION_UNIT / dt
                effort = HOLDING_LOAD + FREE_LOAD_AT_TOP_SPEED * abs(self._velocity) / MAX_SPEED_RAD_S
                self._load = math.copysign(min(limit, effort), self._velocity or error_units or 1.0)
                self._strain(False, dt)
        target = AMBIENT_C + RISE_AT_FULL_LOAD_C * abs(self._load)
        self._temperature += (target - self._temperature) * (1.0 - math.exp(-dt / THERMAL_TAU_S))
        self._check_alarms()
        self._sync_registers()

    def _strain(self, stalled: bool, dt: float) -> None:
        self._stall = self._stall + dt if stalled else 0.0
        if self._stall >= STALL_TIME_S:
            self._overload = True

    def _check_alarms(self) -> None:
        bits = self.error_state
        if bits & self.get("alarm_shutdown") and self.torque_enabled:
            self._set("torque_enable", 0)
            self._alarm_latched = True
            self._velocity = 0.0
            self._load = 0.0
        self._set("led", 1 if bits & self.get("alarm_led") else self.get("led"))

    def _sync_registers(self) -> None:
        self._set("present_position",
                  max(0, min(1023, int(round(self._position)))) if not self.wheel_mode else int(self._position) % 1024)
        if self.wheel_mode:
            command = self.get("moving_speed") if self.torque_enabled and not self.obstacle else 0
            self._set("present_speed", command)
        else:
            units = min(1023, int(round(abs(self._velocity) / RAD_S_PER_SPEED_UNIT)))
            self._set("present_speed", units | (DIRECTION_BIT if self._velocity < 0 else 0))
        load = min(1023, int(round(abs(self._load) * 1023)))
        self._set("present_load", load | (DIRECTION_BIT if self._load < 0 else 0))
        self._set("present_voltage", int(round(self.voltage * 10)))
        self._set("present_temperature", max(0, min(255, int(round(self._temperature)))))
        self._set("moving", 1 if self.moving else 0)
