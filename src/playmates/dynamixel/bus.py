"""The bus driver: transactions on one port with retries, counters and decoded faults.

Built on ROBOTIS DynamixelSDK (Protocol1PacketHandler, GroupSyncWrite) over ``port.Port``.
Addresses and sizes come from the control table (``control_table.AX12A``), never from literals
here. One lock per port serialises every transaction, so threads sharing a bus never see the
SDK's "Port is in use!" and never interleave packets.

Retries are bounded (``retries`` per transaction); a servo whose transactions keep failing is
the caller's to report (``ServoStats.consecutive_failures``), not this layer's to retry forever.
"""

from __future__ import annotations

import logging
import os
import termios
import threading
import time
from collections.abc import Iterable
from contextlib import contextmanager
from dataclasses import dataclass, field

from dynamixel_sdk import (
    COMM_RX_CORRUPT,
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    GroupSyncWrite,
    PacketHandler,
)

from playmates.dynamixel.control_table import AX12A, ControlTable, Item
from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.port import Port, open_port
from playmates.dynamixel.protocol import BROADCAST_ID, PING, error_names

log = logging.getLogger(__name__)


_PORT_LOCKS: dict[str, threading.RLock] = {}
_PORT_LOCKS_GUARD = threading.Lock()


def port_lock(path: str) -> threading.RLock:
    """The one lock of a serial device (by its real path), shared by every Bus on it."""
    key = os.path.realpath(path)
    with _PORT_LOCKS_GUARD:
        return _PORT_LOCKS.setdefault(key, threading.RLock())


@dataclass
class ServoStats:
    """Error counters of one servo id (what /diagnostics reports)."""

    transactions: int = 0
    timeouts: int = 0
    corrupt: int = 0
    retries: int = 0
    failures: int = 0  # transactions that failed after every retry
    consecutive_failures: int = 0
    last_error: int = 0  # the status error byte of the last reply
    fault_counts: dict[str, int] = field(default_factory=dict)

    @property
    def faults(self) -> list[str]:
        return error_names(self.last_error)


class Bus:
    """Protocol-1.0 transactions on an open port; thread-safe."""

    def __init__(self, port: Port, retries: int = 2, table: ControlTable = AX12A) -> None:
        self.port = port
        self.retries = retries
        self.table = table
        self.packet = PacketHandler(1.0)
        self.lock = port_lock(port.port_name)
        self.stats: dict[int, ServoStats] = {}
        #: ids whose status return level is below 2 (writes get no reply).
        self.silent_writes: set[int] = set()

    @classmethod
    def open(cls, path: str, baudrate: int = 1_000_000, latency_ms: float = 16.0, retries: int = 2) -> Bus:
        return cls(open_port(path, baudrate, latency_ms), retries=retries)

    def close(self) -> None:
        with self.lock:
            if self.port.is_open:
                self.port.closePort()

    def __enter__(self) -> Bus:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def baudrate(self) -> int:
        return self.port.baudrate

    def stat(self, dxl_id: int) -> ServoStats:
        return self.stats.setdefault(dxl_id, ServoStats())

    # -- transactions ------------------------------------------------------------------------

    @contextmanager
    def _port_errors(self):
        """The port itself failing (unplugged, or the simulated bus gone) is a DynamixelError too."""
        try:
            yield
        except (OSError, termios.error) as exc:
            raise DynamixelError(f"the port {self.port.port_name} failed: {exc} (unplugged?)") from None

    def _transact(self, dxl_id: int, what: str, call, retries: int | None = None):
        """Run ``call() -> (result, error, value)`` with bounded retries; return (error, value)."""
        stats = self.stat(dxl_id)
        tries = 1 + (self.retries if retries is None else retries)
        last = COMM_RX_TIMEOUT
        with self.lock:
            for attempt in range(tries):
                stats.transactions += 1
                if attempt:
                    stats.retries += 1
                self._release_sdk_flag()
                try:
                    with self._port_errors():
                        result, error, value = call()
                except DynamixelError:
                    stats.failures += 1  # counted as a missed reply: the servo is reported missing
                    stats.consecutive_failures += 1
                    raise
                except (IndexError, TypeError):
                    # The SDK indexes a reply it did not check the length of (a late reply of an
                    # earlier instruction with the same id): that is a corrupt reply, not a crash.
                    result, error, value = COMM_RX_CORRUPT, 0, None
                if result == COMM_SUCCESS:
                    stats.consecutive_failures = 0
                    stats.last_error = error
                    for name in error_names(error):
                        stats.fault_counts[name] = stats.fault_counts.get(name, 0) + 1
                    return error, value
                last = result
                if result == COMM_RX_TIMEOUT:
                    stats.timeouts += 1
                elif result == COMM_RX_CORRUPT:
                    stats.corrupt += 1
                else:
                    break
                # A late or half-sent reply must not be taken for the retry's.
                self._drain()
            stats.failures += 1
            stats.consecutive_failures += 1
        raise DynamixelError(
            f"servo id {dxl_id}: {what} failed after {tries} attempt(s): "
            f"{self.packet.getTxRxResult(last).removeprefix('[TxRxResult] ')} "
            f"(check the id, baud rate {self.baudrate}, power and cabling)",
        )

    def _drain(self) -> None:
        if hasattr(self.port, "drain"):
            self.port.drain()
        else:  # DynamixelSDK's own PortHandler
            time.sleep(0.001)
            self.port.clearPort()

    def ping(self, dxl_id: int, retries: int | None = None) -> int:
        """Return the model number of ``dxl_id``; DynamixelError if it does not answer."""

        def call():
            # The SDK's ping() also reads the model number without checking the reply's length;
            # a bare PING plus a checked read does the same safely.
            _, result, error = self.packet.txRxPacket(self.port, [0xFF, 0xFF, dxl_id, 2, PING, 0])
            return result, error, None

        self._transact(dxl_id, "ping", call, retries)
        error, data = self.read_bytes(dxl_id, self.table["model_number"].address, 2, retries)
        return int.from_bytes(data, "little") if len(data) == 2 else 0

    def scan(self, ids: Iterable[int], retries: int | None = None) -> tuple[dict[int, int], list[int]]:
        """Ping every id (with retries); return ({id: model number}, [missing ids])."""
        found: dict[int, int] = {}
        missing: list[int] = []
        for dxl_id in ids:
            try:
                found[dxl_id] = self.ping(dxl_id, retries)
            except DynamixelError:
                missing.append(dxl_id)
        return found, missing

    def read_bytes(self, dxl_id: int, address: int, length: int, retries: int | None = None) -> tuple[int, bytes]:
        """Read ``length`` bytes from ``address``; return (status error byte, data)."""

        def call():
            data, result, error = self.packet.readTxRx(self.port, dxl_id, address, length)
            if result == COMM_SUCCESS and len(data) != length:
                # A reply of the wrong length (a foreign packet, a range error) is not our data.
                if error:
                    return COMM_SUCCESS, error, b""
                return COMM_RX_CORRUPT, 0, b""
            return result, error, bytes(data)

        return self._transact(dxl_id, f"read of {length} byte(s) at {address}", call, retries)

    def read(self, dxl_id: int, *names: str) -> tuple[int, dict[str, int]]:
        """Read control table items (one transaction over their span); return (error, values)."""
        items = [self.table[n] for n in names]
        start = min(i.address for i in items)
        end = max(i.address + i.size for i in items)
        error, data = self.read_bytes(dxl_id, start, end - start)
        if len(data) != end - start:
            raise DynamixelError(
                f"servo id {dxl_id} refused the read of {', '.join(names)}: {', '.join(error_names(error))}"
            )
        return error, {i.name: int.from_bytes(data[i.address - start : i.address - start + i.size], "little") for i in items}

    def read_item(self, dxl_id: int, name: str) -> int:
        return self.read(dxl_id, name)[1][name]

    def write(self, dxl_id: int, name: str, value: int) -> int:
        """Write one item; return the status error byte (0 when the servo does not reply)."""
        item = self.table[name]
        self._check(item, value)
        return self.write_bytes(dxl_id, item.address, int(value).to_bytes(item.size, "little"), what=name)

    def write_bytes(self, dxl_id: int, address: int, data: bytes, what: str = "") -> int:
        label = f"write of {what or f'{len(data)} byte(s) at {address}'}"
        if dxl_id == BROADCAST_ID or dxl_id in self.silent_writes:
            with self.lock:
                self._release_sdk_flag()
                result = self.packet.writeTxOnly(self.port, dxl_id, address, len(data), list(data))
            if result != COMM_SUCCESS:
                raise DynamixelError(f"servo id {dxl_id}: {label} could not be sent: {self.packet.getTxRxResult(result)}")
            return 0

        def call():
            result, error = self.packet.writeTxRx(self.port, dxl_id, address, len(data), list(data))
            return result, error, None

        return self._transact(dxl_id, label, call)[0]

    def sync_write(self, names: tuple[str, ...] | str, values: dict[int, tuple[int, ...] | int]) -> None:
        """One SYNC_WRITE of consecutive items (e.g. goal_position + moving_speed) to many ids."""
        names = (names,) if isinstance(names, str) else names
        items = [self.table[n] for n in names]
        for a, b in zip(items, items[1:]):
            if a.address + a.size != b.address:
                raise DynamixelError(f"sync write items {a.name} and {b.name} are not consecutive in the control table")
        start, length = items[0].address, sum(i.size for i in items)
        group = GroupSyncWrite(self.port, self.packet, start, length)
        for dxl_id, vals in values.items():
            vals = (vals,) if isinstance(vals, int) else tuple(vals)
            chunk = bytearray()
            for item, v in zip(items, vals, strict=True):
                self._check(item, v)
                chunk += int(v).to_bytes(item.size, "little")
            group.addParam(dxl_id, list(chunk))
        with self.lock, self._port_errors():
            self._release_sdk_flag()
            result = group.txPacket()
        if result != COMM_SUCCESS:
            raise DynamixelError(f"sync write of {', '.join(names)} could not be sent: {self.packet.getTxRxResult(result)}")

    def register_write(self, dxl_id: int, name: str, value: int) -> int:
        """REG_WRITE: held by the servo until ``action()``."""
        item = self.table[name]
        self._check(item, value)
        data = list(int(value).to_bytes(item.size, "little"))

        def call():
            result, error = self.packet.regWriteTxRx(self.port, dxl_id, item.address, item.size, data)
            return result, error, None

        return self._transact(dxl_id, f"registered write of {name}", call)[0]

    def action(self, dxl_id: int = BROADCAST_ID) -> None:
        """ACTION: every servo (broadcast) executes its registered write at once."""
        with self.lock:
            self._release_sdk_flag()
            self.packet.action(self.port, dxl_id)

    def _release_sdk_flag(self) -> None:
        """Clear the SDK's own "port in use" flag before a transaction (caller holds the lock).

        The SDK sets ``is_using`` in txPacket and clears it at the end of rxPacket; a reply it
        chokes on (IndexError on a short packet, caught in _transact) leaves it set, and from
        then on every transaction fails with "Port is in use!" for good. Our lock is what keeps
        transactions apart, so the flag is redundant here and is reset.
        """
        self.port.is_using = False

    @staticmethod
    def _check(item: Item, value: int) -> None:
        if not item.writable:
            raise DynamixelError(f"control table item {item.name} (address {item.address}) is read-only")
        if not item.low <= int(value) <= item.maximum:
            raise DynamixelError(f"{item.name} = {value} is out of range {item.low}..{item.maximum}")
