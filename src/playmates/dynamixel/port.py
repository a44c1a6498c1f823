"""Serial port handling: opening the device with errors that say what to do, and a faster wait.

``Port`` is DynamixelSDK's PortHandler with two changes, both about the reply wait:

* the SDK's receive loop polls a non-blocking read in a busy loop (it holds the GIL and a CPU
  core while it waits); ``readPort`` here waits in ``select`` until the bytes arrive or the
  packet timeout expires, so other threads (a node's executor, a virtual bus) keep running;
* the SDK's reply timeout assumes the FTDI default latency timer of 16 ms (a lost reply then
  costs 34 ms); ``latency_ms`` sets what the adapter really has (1 ms with
  hw/99-playmates-dynamixel.rules installed).
"""

from __future__ import annotations

import errno
import glob
import grp
import os
import select
import time

import serial
from dynamixel_sdk import PortHandler

from playmates.dynamixel.errors import DynamixelError

#: Where serial adapters show up on Linux (USB2Dynamixel, U2D2, FTDI, CH340, on-board UARTs).
SERIAL_GLOBS = ("/dev/ttyUSB*", "/dev/ttyACM*", "/dev/serial/by-id/*", "/dev/ttyAMA*", "/dev/ttyS[0-3]")


def serial_devices() -> list[str]:
    """Return the serial devices present, for error messages and ``playmates dynamixel scan``."""
    found: list[str] = []
    for pattern in SERIAL_GLOBS:
        found.extend(sorted(glob.glob(pattern)))
    return found


class Port(PortHandler):
    """A DynamixelSDK port with a select-based reply wait and a configurable latency timer."""

    def __init__(self, port_name: str, latency_ms: float = 16.0) -> None:
        super().__init__(port_name)
        self.latency_ms = latency_ms

    def setPacketTimeout(self, packet_length: int) -> None:  # noqa: N802 (SDK name)
        self.packet_start_time = self.getCurrentTime()
        self.packet_timeout = self.tx_time_per_byte * packet_length + self.latency_ms * 2.0 + 2.0

    def readPort(self, length: int) -> bytes:  # noqa: N802 (SDK name)
        fd = self.ser.fileno()
        data = bytearray()
        while len(data) < length:
            remaining_ms = self.packet_timeout - self.getTimeSinceStart()
            if remaining_ms <= 0:
                break
            ready, _, _ = select.select([fd], [], [], remaining_ms / 1000.0)
            if not ready:
                break
            try:
                chunk = os.read(fd, length - len(data))
            except OSError as exc:
                raise DynamixelError(f"serial port {self.port_name} failed while reading: {exc}") from exc
            if not chunk:
                break
            data += chunk
        return bytes(data)


    def drain(self, quiet: float = 0.001, limit: float = 0.02) -> int:
        """Discard bytes until the line has been quiet for ``quiet`` s (at most ``limit`` s).

        After a timeout a late reply may still be on its way; taken for the next instruction's
        reply it would corrupt that one too.
        """
        fd = self.ser.fileno()
        dropped = 0
        deadline = time.perf_counter() + limit
        while (left := deadline - time.perf_counter()) > 0:
            ready, _, _ = select.select([fd], [], [], min(quiet, left))
            if not ready:
                break
            try:
                dropped += len(os.read(fd, 4096))
            except OSError:
                break
        return dropped


#: Reply wait on a pseudo-terminal (simulated servos): there is no FTDI latency timer, but the
#: far end is a process that a loaded machine may not schedule within the 4 ms a 1 ms timer
#: allows (measured: mostly under 10 ms, up to 70 ms, at a load of 16 on 2 cores); at 15 ms a
#: lost reply costs ~32 ms, a compromise between spurious timeouts and the cost of real ones.
PTY_LATENCY_MS = 15.0


def effective_latency(path: str, latency_ms: float) -> float:
    """The latency to plan reply timeouts with: ``latency_ms``, at least PTY_LATENCY_MS on a pty."""
    if os.path.realpath(path).startswith("/dev/pts/"):
        return max(latency_ms, PTY_LATENCY_MS)
    return latency_ms


def open_port(path: str, baudrate: int, latency_ms: float = 16.0) -> Port:
    """Open ``path`` at ``baudrate``; raise DynamixelError that says how to fix a failure."""
    port = Port(path, latency_ms=latency_ms)
    if port.getCFlagBaud(baudrate) <= 0:
        raise DynamixelError(
            f"baud rate {baudrate} is not one DynamixelSDK can set; use 1000000 (the AX-12 default), "
            "500000, 115200, 57600 or 9600"
        )
    port.baudrate = baudrate
    try:
        port.setupPort(baudrate)
    except serial.SerialException as exc:
        raise _explain(path, exc) from exc
    except OSError as exc:
        raise _explain(path, exc) from exc
    return port


def _explain(path: str, exc: Exception) -> DynamixelError:
    code = getattr(exc, "errno", None)
    text = str(exc)
    if code == errno.EACCES or "Permission denied" in text:
        group = _device_group(path)
        owner = "" if group == "dialout" else f" (this device belongs to group {group!r}: join that one for it)"
        return DynamixelError(
            f"no permission to open {path}: serial adapters belong to the 'dialout' group; join it "
            f"(sudo usermod -aG dialout $USER, then log out and in){owner}, and install "
            "hw/99-playmates-dynamixel.rules into /etc/udev/rules.d/"
        )
    if code == errno.ENOENT or "No such file" in text or not os.path.exists(path):
        present = serial_devices()
        listing = ", ".join(present) if present else "none (is the USB2Dynamixel/U2D2 plugged in?)"
        return DynamixelError(f"serial device {path} does not exist; serial devices present: {listing}")
    if code == errno.EBUSY or "busy" in text.lower():
        return DynamixelError(f"serial device {path} is in use by another process (fuser {path} shows which)")
    return DynamixelError(f"cannot open serial device {path}: {text}")


def _device_group(path: str) -> str:
    try:
        return grp.getgrgid(os.stat(path).st_gid).gr_name
    except (OSError, KeyError):
        return "dialout"


def sleep_until(deadline: float, spin: float) -> None:
    """Wait until ``time.perf_counter()`` reaches ``deadline``: sleep, but spin the last ``spin`` s.

    A short sleep can return late on a busy machine; the spin bounds how late the caller (an
    emulated servo's reply) may be, at the cost of the CPU it burns.
    """
    while True:
        left = deadline - time.perf_counter()
        if left <= 0:
            return
        if left > spin + 0.0005:
            time.sleep(left - spin)
