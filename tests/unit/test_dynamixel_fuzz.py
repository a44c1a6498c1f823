"""Random bytes into both parsers: the servo side's decoder and the driver's receive path.

No crash, no hang, and the next good packet still gets through (sync is never lost for good).
"""

from __future__ import annotations

import os
import select
import threading
import tty
from datetime import timedelta

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from playmates.dynamixel import Bus, DynamixelError
from playmates.dynamixel.port import open_port
from playmates.dynamixel.protocol import READ, PacketDecoder, encode_instruction, encode_status
from playmates_sim.servos import VirtualAX12

GOOD = encode_instruction(1, READ, [43, 1])
chunks = st.lists(st.binary(min_size=0, max_size=40), min_size=0, max_size=12)
# Bytes near the protocol's special values find more paths than uniform noise.
protocolish = st.lists(st.sampled_from([0xFF, 0xFF, 0xFE, 0x00, 0x01, 0x02, 0x04, 0x83, 0x7F]) | st.integers(0, 255),
                       max_size=120).map(bytes)


@settings(max_examples=300, deadline=None)
@given(chunks, protocolish)
def test_decoder_survives_noise_and_resynchronises(noise_chunks, noise):
    decoder = PacketDecoder(keep_bad_checksums=False)
    servo = VirtualAX12(1)
    for chunk in [*noise_chunks, noise]:
        for packet in decoder.feed(chunk):
            assert packet.checksum_ok and packet.id <= 0xFE and len(packet.params) <= 253
            servo.handle(packet)  # whatever the noise says, the servo must not crash
        assert decoder.pending < 260  # never hoards more than one packet's worth
    # A partial packet in the noise may swallow the next bytes, but never more than one
    # packet's worth: a good packet sent after at most 259 bytes of padding comes through.
    packets = decoder.feed(b"\x00" * 259 + GOOD + GOOD)
    assert any(p.id == 1 and p.code == READ and p.params == bytes([43, 1]) for p in packets)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 0xFE), st.integers(0, 0xFF), st.binary(max_size=60), st.booleans())
def test_virtual_servo_answers_any_instruction_with_a_valid_status(dxl_id, code, params, checksum_ok):
    from playmates.dynamixel.protocol import Packet

    servo = VirtualAX12(dxl_id if dxl_id != 0xFE else 1)
    reply = servo.handle(Packet(dxl_id, code, params, checksum_ok))
    if reply is not None:
        assert 0 <= reply.error <= 0x7F
        encode_status(reply.id, reply.error, reply.params)  # always encodable
    assert len(servo.memory) == 50 and servo.get("model_number") == 12  # read-only whatever was sent


class Responder:
    """The far end of a real pty that answers every instruction with the bytes it is given."""

    def __init__(self) -> None:
        self.master, slave = os.openpty()
        tty.setraw(self.master)
        tty.setraw(slave)
        self.path = os.ttyname(slave)
        self._slave = slave
        self.reply = b""
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self.master], [], [], 0.05)
            if ready:
                try:
                    os.read(self.master, 512)
                    os.write(self.master, self.reply)
                except OSError:
                    return

    def close(self) -> None:
        self._stop.set()
        self._thread.join(1.0)
        os.close(self.master)
        os.close(self._slave)


@pytest.fixture(scope="module")
def wire():
    responder = Responder()
    # Generous reply timeouts (~100 ms): the responder is a thread a loaded machine may not run soon.
    bus = Bus(open_port(responder.path, 1_000_000, latency_ms=50.0), retries=0)
    yield responder, bus
    bus.close()
    responder.close()


# "No hang": every example, a timed-out read included, must finish well inside the deadline.
@settings(max_examples=100, deadline=timedelta(seconds=5), suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(noise=protocolish)
def test_driver_receive_path_survives_noise_on_a_real_pty(wire, noise):
    responder, bus = wire
    responder.reply = noise
    try:
        error, data = bus.read_bytes(1, 43, 1, retries=0)
        assert len(data) == 1 or error  # either our one byte, or a status that says why not
    except DynamixelError as exc:
        assert "servo id 1" in str(exc)
    # The next clean exchange works: nothing of the noise is left to confuse it.
    responder.reply = encode_status(1, 0, b"\x21")
    assert bus.read_bytes(1, 43, 1, retries=5) == (0, b"\x21")


@pytest.fixture(scope="module")
def servo_bus():
    from playmates_sim.servos import VirtualBus

    bus = VirtualBus([1, 2], emulate_timing=False)
    port = open_port(bus.path, 1_000_000, latency_ms=25.0)
    yield bus, Bus(port, retries=2)
    port.closePort()
    bus.close()


@settings(max_examples=60, deadline=timedelta(seconds=10), suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(noise=protocolish)
def test_virtual_bus_keeps_answering_after_noise_on_the_wire(servo_bus, noise):
    bus, client = servo_bus
    with bus.lock:  # fresh servos: the noise may by chance be a valid RESET or id change
        bus.servos[:] = [VirtualAX12(1), VirtualAX12(2)]
    client.port.writePort(noise)  # garbage from the host side, e.g. a crashed program
    # Whatever the noise started, a packet's worth of padding ends it; then the servo answers.
    client.port.writePort(b"\x00" * 260)
    assert client.ping(2) == 12
    assert bus.counters.handler_errors == 0
