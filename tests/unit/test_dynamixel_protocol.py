"""Protocol 1.0 codec and the AX-12A control table, against the reference's worked examples."""

from __future__ import annotations

import math

import pytest

from playmates.dynamixel import AX12A, DynamixelError
from playmates.dynamixel import control_table as ct
from playmates.dynamixel.protocol import (
    PING,
    READ,
    SYNC_WRITE,
    WRITE,
    PacketDecoder,
    checksum,
    decode,
    encode_instruction,
    encode_status,
    encode_sync_write,
    error_names,
    wire_time,
)


def test_worked_examples_of_the_reference():
    assert encode_instruction(1, PING) == bytes.fromhex("FF FF 01 02 01 FB")
    assert encode_status(1, 0) == bytes.fromhex("FF FF 01 02 00 FC")
    assert encode_instruction(1, READ, [43, 1]) == bytes.fromhex("FF FF 01 04 02 2B 01 CC")
    write = encode_instruction(1, WRITE, [0x0C, 0x64, 0xAA])
    assert write[3] == 5 and write[-1] == 0xDC
    assert checksum([0x01, 0x05, 0x03, 0x0C, 0x64, 0xAA]) == 0xDC


def test_sync_write_length_follows_the_formula():
    data = {1: bytes([0, 2, 100, 0]), 2: bytes([0, 3, 50, 0]), 3: bytes([255, 3, 0, 0])}
    packet = encode_sync_write(30, 4, data)
    assert packet[2] == 0xFE and packet[4] == SYNC_WRITE
    assert packet[3] == (4 + 1) * 3 + 4
    assert decode(packet).params == bytes([30, 4, 1, 0, 2, 100, 0, 2, 0, 3, 50, 0, 3, 255, 3, 0, 0])


def test_decode_round_trip_and_named_rejections():
    packet = decode(bytes.fromhex("FF FF 01 02 00 FC"))
    assert (packet.id, packet.code, packet.params) == (1, 0, b"")
    with pytest.raises(DynamixelError, match="header"):
        decode(bytes.fromhex("FF FE 01 02 00 FC"))
    with pytest.raises(DynamixelError, match="LEN 3"):
        decode(bytes.fromhex("FF FF 01 03 00 FC"))
    with pytest.raises(DynamixelError, match="checksum 0xFD, 0xFC expected"):
        decode(bytes.fromhex("FF FF 01 02 00 FD"))


def test_decoder_resynchronises_after_garbage_bad_length_and_bad_checksum():
    ping = encode_instruction(1, PING)
    read = encode_instruction(2, READ, [36, 2])
    bad_checksum = bytearray(encode_instruction(3, PING))
    bad_checksum[-1] ^= 0x55
    stream = (
        b"\x00\x12\xff"  # noise, ending in a lone FF
        + ping
        + b"\xff\xff\x05\x00"  # bad length (LEN 0)
        + bytes(bad_checksum)
        + b"\xff\xff\xff"  # extra FF before a real header
        + read
    )
    decoder = PacketDecoder(keep_bad_checksums=False)
    got = []
    for i in range(0, len(stream), 3):  # arbitrary chunking
        got += decoder.feed(stream[i : i + 3])
    assert [(p.id, p.code, p.params) for p in got] == [(1, PING, b""), (2, READ, bytes([36, 2]))]
    assert decoder.errors["length"] >= 1 and decoder.errors["checksum"] == 1 and decoder.errors["header"] >= 1
    assert decoder.pending == 0


def test_decoder_keeps_bad_checksums_for_the_servo_to_answer():
    bad = bytearray(encode_instruction(4, PING))
    bad[-1] ^= 1
    (packet,) = PacketDecoder().feed(bytes(bad) + b"")
    assert packet.id == 4 and not packet.checksum_ok


def test_encoding_rejects_what_cannot_be_sent():
    with pytest.raises(DynamixelError, match="servo id 300"):
        encode_instruction(300, PING)
    with pytest.raises(DynamixelError, match="bit 7"):
        encode_status(1, 0x80)
    with pytest.raises(DynamixelError, match="3 bytes given, 4 expected"):
        encode_sync_write(30, 4, {1: b"\x00\x00\x00"})


def test_error_bits_have_names_in_bit_order():
    assert error_names(0) == []
    assert error_names(0x24) == ["overheating", "overload"]
    assert error_names(0x7F) == [
        "input_voltage", "angle_limit", "overheating", "range", "checksum", "overload", "instruction",
    ]


def test_control_table_defaults_match_the_reference():
    memory = AX12A.defaults()
    word = lambda a: memory[a] | memory[a + 1] << 8  # noqa: E731
    assert word(0) == 12 and memory[3] == 1 and memory[4] == 1 and memory[5] == 250
    assert word(6) == 0 and word(8) == 1023 and memory[11] == 70 and memory[12] == 60 and memory[13] == 140
    assert word(14) == 1023 and memory[16] == 2 and memory[17] == 36 and memory[18] == 36
    assert memory[24] == 0 and memory[26] == memory[27] == 1 and memory[28] == memory[29] == 32
    assert word(48) == 32
    assert AX12A["goal_position"].address == 30 and not AX12A["present_position"].writable
    assert AX12A["baud_rate"].eeprom and not AX12A["torque_enable"].eeprom
    with pytest.raises(DynamixelError, match="no control table item 'goal'"):
        AX12A["goal"]


def test_unit_conversions():
    assert ct.baud_from_register(1) == 1_000_000 and ct.baud_from_register(207) == 9615
    assert ct.register_from_baud(57600) == 34 and ct.register_from_baud(1_000_000) == 1
    assert ct.rad_to_position(0.0) == 512 and ct.rad_to_position(10.0) == 1023
    assert ct.position_to_rad(1023) == pytest.approx(math.radians(150), abs=0.01)
    assert ct.speed_to_units(6.0) == 516 and ct.speed_to_units(0.0) == 1  # never 0 = uncontrolled
    assert ct.signed_from_direction_bit(1024 + 100) == -100 and ct.direction_bit_from_signed(-100) == 1124
    assert ct.present_speed_to_rad_s(100) == pytest.approx(100 * 0.111 * 2 * math.pi / 60)
    assert wire_time(10, 1_000_000) == pytest.approx(100e-6)
