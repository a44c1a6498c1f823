"""The AX-12A control table as data, and the unit conversions of its items.

Every address, size, default and range the driver and the virtual servos use comes from
``AX12A`` below, so a servo model with another table (AX-18A, MX in protocol 1.0) is a new
table, not new code. Values: ROBOTIS e-manual, AX-12A page (where the old AX-12 manual differs,
the e-manual wins; see shared/reference/ax12a-protocol1.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from playmates.dynamixel.errors import DynamixelError


@dataclass(frozen=True)
class Item:
    """One control table entry."""

    name: str
    address: int
    size: int
    default: int
    writable: bool
    low: int = 0
    high: int | None = None  # None: the full range of ``size`` bytes

    @property
    def maximum(self) -> int:
        return (1 << (8 * self.size)) - 1 if self.high is None else self.high

    @property
    def eeprom(self) -> bool:
        return self.address < EEPROM_END


#: Addresses below this are EEPROM (kept over power cycles, locked by ``lock``).
EEPROM_END = 24


@dataclass(frozen=True)
class ControlTable:
    """A servo model's control table: items by name and address."""

    model: str
    model_number: int
    items: tuple[Item, ...]
    size: int

    def __getitem__(self, name: str) -> Item:
        for item in self.items:
            if item.name == name:
                return item
        raise DynamixelError(f"{self.model} has no control table item {name!r}; items: {', '.join(self.names)}")

    @property
    def names(self) -> list[str]:
        return [item.name for item in self.items]

    def at(self, address: int) -> Item | None:
        """Return the item that starts at ``address``, or None."""
        for item in self.items:
            if item.address == address:
                return item
        return None

    def covering(self, address: int, length: int) -> list[Item]:
        """Return the items that overlap ``length`` bytes from ``address``."""
        end = address + length
        return [it for it in self.items if it.address < end and address < it.address + it.size]

    def defaults(self) -> bytearray:
        """Return the power-on memory image (unassigned addresses read 0)."""
        memory = bytearray(self.size)
        for item in self.items:
            memory[item.address : item.address + item.size] = item.default.to_bytes(item.size, "little")
        return memory


AX12A = ControlTable(
    model="AX-12A",
    model_number=12,
    size=50,
    items=(
        Item("model_number", 0, 2, 12, False),
        Item("firmware_version", 2, 1, 24, False),
        Item("id", 3, 1, 1, True, 0, 253),
        Item("baud_rate", 4, 1, 1, True, 0, 254),
        Item("return_delay_time", 5, 1, 250, True, 0, 254),
        Item("cw_angle_limit", 6, 2, 0, True, 0, 1023),
        Item("ccw_angle_limit", 8, 2, 1023, True, 0, 1023),
        Item("temperature_limit", 11, 1, 70, True, 0, 150),
        Item("min_voltage_limit", 12, 1, 60, True, 50, 250),
        Item("max_voltage_limit", 13, 1, 140, True, 50, 250),
        Item("max_torque", 14, 2, 1023, True, 0, 1023),
        Item("status_return_level", 16, 1, 2, True, 0, 2),
        Item("alarm_led", 17, 1, 36, True, 0, 127),
        Item("alarm_shutdown", 18, 1, 36, True, 0, 127),
        Item("torque_enable", 24, 1, 0, True, 0, 1),
        Item("led", 25, 1, 0, True, 0, 1),
        Item("cw_compliance_margin", 26, 1, 1, True),
        Item("ccw_compliance_margin", 27, 1, 1, True),
        Item("cw_compliance_slope", 28, 1, 32, True, 0, 254),
        Item("ccw_compliance_slope", 29, 1, 32, True, 0, 254),
        Item("goal_position", 30, 2, 512, True, 0, 1023),
        Item("moving_speed", 32, 2, 0, True, 0, 2047),
        Item("torque_limit", 34, 2, 1023, True, 0, 1023),
        Item("present_position", 36, 2, 512, False),
        Item("present_speed", 38, 2, 0, False),
        Item("present_load", 40, 2, 0, False),
        Item("present_voltage", 42, 1, 120, False),
        Item("present_temperature", 43, 1, 30, False),
        Item("registered", 44, 1, 0, False),
        Item("moving", 46, 1, 0, False),
        Item("lock", 47, 1, 0, True, 0, 1),
        Item("punch", 48, 2, 32, True, 32, 1023),
    ),
)

#: Position: 0..1023 over 300 degrees, centre 512.
POSITION_RANGE_RAD = math.radians(300.0)
RAD_PER_POSITION_UNIT = POSITION_RANGE_RAD / 1023.0
POSITION_CENTRE = 512
#: Joint-mode speed: about 0.111 rpm per unit; 0 means "as fast as it can".
RPM_PER_SPEED_UNIT = 0.111
RAD_S_PER_SPEED_UNIT = RPM_PER_SPEED_UNIT * 2.0 * math.pi / 60.0
#: AX-12A no-load speed at 12 V (e-manual: 59 rpm); what moving speed 0 gives.
MAX_SPEED_RAD_S = 59.0 * 2.0 * math.pi / 60.0
DIRECTION_BIT = 1 << 10


def position_to_rad(units: int) -> float:
    """Servo position units to radians from the centre (512)."""
    return (units - POSITION_CENTRE) * RAD_PER_POSITION_UNIT


def rad_to_position(angle: float) -> int:
    """Radians from the centre to position units, clamped to 0..1023."""
    return max(0, min(1023, int(round(POSITION_CENTRE + angle / RAD_PER_POSITION_UNIT))))


def speed_to_units(rad_s: float) -> int:
    """Joint-mode moving speed for ``rad_s`` (at least 1: 0 would mean "uncontrolled maximum")."""
    return max(1, min(1023, int(round(abs(rad_s) / RAD_S_PER_SPEED_UNIT))))


def signed_from_direction_bit(value: int) -> int:
    """Present speed/load (bit 10 = CW) to a signed count (CW negative)."""
    magnitude = value & 0x3FF
    return -magnitude if value & DIRECTION_BIT else magnitude


def direction_bit_from_signed(value: int) -> int:
    """A signed count (negative = CW) to the 0..2047 wheel-mode encoding."""
    magnitude = min(1023, abs(int(value)))
    return magnitude | DIRECTION_BIT if value < 0 else magnitude


def present_speed_to_rad_s(value: int) -> float:
    """Present speed register to rad/s (signed, CCW positive)."""
    return signed_from_direction_bit(value) * RAD_S_PER_SPEED_UNIT


def load_to_fraction(value: int) -> float:
    """Present load register to a signed fraction of maximum torque (CW negative)."""
    return signed_from_direction_bit(value) / 1023.0


def baud_from_register(value: int) -> int:
    """Baud rate register to bits per second: 2,000,000 / (value + 1)."""
    return int(round(2_000_000 / (value + 1)))


def register_from_baud(baudrate: int) -> int:
    """Bits per second to the baud rate register value (nearest)."""
    value = int(round(2_000_000 / baudrate)) - 1
    if not 0 <= value <= 254:
        raise DynamixelError(f"baud rate {baudrate} is not reachable by an AX-12 (2,000,000/(n+1), n 0..254)")
    return value
