"""Dynamixel protocol 1.0 packets: encoding, a streaming decoder, error bits.

The driver talks through ROBOTIS DynamixelSDK; this codec exists for the other side of the wire
(the virtual servos decode instruction packets and encode status packets) and for tests. It is
written by hand because the SDK only parses status packets inside its blocking receive loop and
has no reusable decoder for instruction packets.

Packet: ``FF FF ID LEN INST|ERR P1..Pn CHK`` with LEN = n + 2 and
CHK = ~(ID + LEN + INST + sum(P)) & 0xFF.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from playmates.dynamixel.errors import DynamixelError

HEADER = b"\xff\xff"
BROADCAST_ID = 0xFE
MAX_ID = 253
#: Longest packet the SDK sends or accepts (its TXPACKET_MAX_LEN); LEN is one byte anyway.
MAX_PACKET = 255 + 4

PING = 0x01
READ = 0x02
WRITE = 0x03
REG_WRITE = 0x04
ACTION = 0x05
RESET = 0x06
SYNC_WRITE = 0x83

INSTRUCTIONS = {
    PING: "PING",
    READ: "READ",
    WRITE: "WRITE",
    REG_WRITE: "REG_WRITE",
    ACTION: "ACTION",
    RESET: "RESET",
    SYNC_WRITE: "SYNC_WRITE",
}

#: Status error bits, in bit order (bit 7 is always 0).
ERR_VOLTAGE = 0x01
ERR_ANGLE_LIMIT = 0x02
ERR_OVERHEATING = 0x04
ERR_RANGE = 0x08
ERR_CHECKSUM = 0x10
ERR_OVERLOAD = 0x20
ERR_INSTRUCTION = 0x40

ERROR_BITS: tuple[tuple[int, str], ...] = (
    (ERR_VOLTAGE, "input_voltage"),
    (ERR_ANGLE_LIMIT, "angle_limit"),
    (ERR_OVERHEATING, "overheating"),
    (ERR_RANGE, "range"),
    (ERR_CHECKSUM, "checksum"),
    (ERR_OVERLOAD, "overload"),
    (ERR_INSTRUCTION, "instruction"),
)


def error_names(error: int) -> list[str]:
    """Return the names of the fault bits set in a status error byte, in bit order."""
    return [name for bit, name in ERROR_BITS if error & bit]


def checksum(body: bytes | bytearray | list[int]) -> int:
    """Return the checksum of ID, LEN, INST/ERR and parameters (everything after the header)."""
    return ~sum(body) & 0xFF


def _encode(dxl_id: int, code: int, params: bytes | bytearray | list[int]) -> bytes:
    if not 0 <= dxl_id <= BROADCAST_ID:
        raise DynamixelError(f"servo id {dxl_id} is out of range: use 0..{MAX_ID} or {BROADCAST_ID} (broadcast)")
    params = bytes(params)
    if len(params) > 253:
        raise DynamixelError(f"{len(params)} parameter bytes do not fit one packet (at most 253)")
    body = bytes((dxl_id, len(params) + 2, code)) + params
    return HEADER + body + bytes((checksum(body),))


def encode_instruction(dxl_id: int, instruction: int, params: bytes | bytearray | list[int] = b"") -> bytes:
    """Return the instruction packet ``FF FF ID LEN INST params CHK``."""
    return _encode(dxl_id, instruction, params)


def encode_status(dxl_id: int, error: int, params: bytes | bytearray | list[int] = b"") -> bytes:
    """Return the status packet a servo sends: ``FF FF ID LEN ERR params CHK``."""
    if not 0 <= error <= 0x7F:
        raise DynamixelError(f"status error byte 0x{error:02X} sets bit 7, which protocol 1.0 keeps 0")
    return _encode(dxl_id, error, params)


def encode_sync_write(address: int, length: int, data: dict[int, bytes]) -> bytes:
    """Return a SYNC_WRITE of ``length`` bytes at ``address`` to each id in ``data``."""
    params = bytearray((address, length))
    for dxl_id, chunk in data.items():
        if len(chunk) != length:
            raise DynamixelError(f"sync write to id {dxl_id}: {len(chunk)} bytes given, {length} expected")
        params.append(dxl_id)
        params += chunk
    return encode_instruction(BROADCAST_ID, SYNC_WRITE, params)


@dataclass(frozen=True)
class Packet:
    """One decoded packet; ``code`` is the instruction (instruction packet) or error byte (status)."""

    id: int
    code: int
    params: bytes = b""
    checksum_ok: bool = True

    @property
    def length(self) -> int:
        return len(self.params) + 2


@dataclass
class PacketDecoder:
    """Incremental decoder: feed bytes in any chunking, get whole packets out.

    Resynchronises on garbage: a byte that cannot start a packet is dropped and the search for
    ``FF FF`` continues from the next byte, so one bad packet never costs the packets after it.
    Packets with a wrong checksum are returned with ``checksum_ok=False`` (a servo answers them
    with the checksum error bit) unless ``keep_bad_checksums`` is False, and counted in ``errors``.
    """

    keep_bad_checksums: bool = True
    errors: dict[str, int] = field(default_factory=lambda: {"header": 0, "length": 0, "checksum": 0})
    _buffer: bytearray = field(default_factory=bytearray)

    def feed(self, data: bytes | bytearray) -> list[Packet]:
        """Add received bytes and return the packets they complete."""
        self._buffer += data
        packets: list[Packet] = []
        buf = self._buffer
        while True:
            start = buf.find(HEADER)
            if start < 0:
                # Keep a trailing FF: it may be the first half of the next header.
                dropped = len(buf) - (1 if buf.endswith(b"\xff") else 0)
                if dropped:
                    self.errors["header"] += 1
                    del buf[:dropped]
                break
            if start:
                self.errors["header"] += 1
                del buf[:start]
            # FF FF FF ...: the extra FF is the real header's first byte (id 0xFF is not valid).
            if len(buf) >= 3 and buf[2] == 0xFF:
                del buf[:1]
                continue
            if len(buf) < 4:
                break
            length = buf[3]
            if length < 2 or buf[2] > BROADCAST_ID:
                self.errors["length" if length < 2 else "header"] += 1
                del buf[:1]
                continue
            total = length + 4
            if len(buf) < total:
                break
            body = bytes(buf[2 : total - 1])
            ok = checksum(body) == buf[total - 1]
            if not ok:
                self.errors["checksum"] += 1
                if not self.keep_bad_checksums:
                    # The LEN byte may itself be the corruption: resync one byte on.
                    del buf[:1]
                    continue
            del buf[:total]
            packets.append(Packet(id=body[0], code=body[2], params=body[3:], checksum_ok=ok))
        return packets

    @property
    def pending(self) -> int:
        """Bytes held back waiting for the rest of a packet."""
        return len(self._buffer)

    def clear(self) -> None:
        """Drop a partial packet (after a bus timeout: a real servo forgets it too)."""
        self._buffer.clear()


def decode(data: bytes) -> Packet:
    """Decode exactly one whole packet; raise DynamixelError naming what is wrong otherwise."""
    if data[:2] != HEADER:
        raise DynamixelError(f"packet {data.hex(' ')!r} does not start with the header FF FF")
    if len(data) < 6:
        raise DynamixelError(f"packet {data.hex(' ')!r} is shorter than the 6 bytes of the smallest packet")
    if data[2] > BROADCAST_ID:
        raise DynamixelError(f"packet {data.hex(' ')!r} has id 0x{data[2]:02X}, above broadcast 0xFE")
    if data[3] + 4 != len(data):
        raise DynamixelError(
            f"packet {data.hex(' ')!r} has LEN {data[3]}, so {data[3] + 4} bytes, but {len(data)} were given"
        )
    body = data[2:-1]
    if checksum(body) != data[-1]:
        raise DynamixelError(
            f"packet {data.hex(' ')!r} has checksum 0x{data[-1]:02X}, 0x{checksum(body):02X} expected"
        )
    return Packet(id=body[0], code=body[2], params=bytes(body[3:]))


def wire_time(n_bytes: int, baudrate: int) -> float:
    """Seconds ``n_bytes`` take on the wire at ``baudrate`` (8N1: 10 bits per byte)."""
    return n_bytes * 10.0 / baudrate
