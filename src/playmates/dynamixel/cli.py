"""``playmates dynamixel``: scan, ping, read and write a Dynamixel bus (real or virtual)."""

from __future__ import annotations

import argparse

from playmates.dynamixel.bus import Bus
from playmates.dynamixel.control_table import AX12A, baud_from_register
from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.port import effective_latency, serial_devices
from playmates.dynamixel.protocol import error_names
from playmates.dynamixel.robot import BAUD_RATES, load_robot


def servo_id(text: str) -> int:
    """An argparse type: a servo id 0..253 (254 is the broadcast id, which never answers)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a servo id (a whole number 0..253)") from None
    if not 0 <= value <= 253:
        raise argparse.ArgumentTypeError(f"id {value} is out of range 0..253 (254 is broadcast)")
    return value


def _retries(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if not 0 <= value <= 10:
        raise argparse.ArgumentTypeError(f"{value} must be 0..10 (nothing is retried forever)")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "dynamixel",
        help="scan and inspect a Dynamixel bus",
        description="Talk to AX-12A servos on a protocol-1.0 bus: find them, ping them, read or "
        "write their control table. --port takes a device (/dev/ttyUSB0) or a virtual bus's pty.",
    )
    sub = parser.add_subparsers(dest="dynamixel_command", metavar="ACTION", required=True)

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--port", help="serial device (default: bus.port of --robot, else /dev/ttyUSB0)")
        p.add_argument("--baud", help="baud rate (default: the robot's, else 1000000); scan also takes "
                       "a list '1000000,57600' or 'all'")
        p.add_argument("--robot", help="robot name or yaml (hw/<robot>.yaml) for port, baud and names")
        p.add_argument("--retries", type=_retries, default=1, help="retries per transaction, 0..10 (default 1)")

    scan = sub.add_parser("scan", help="ping ids and list the servos that answer",
                          description="Ping every id in --ids (default: the robot's ids, else 0..253). "
                          "Servos that do not answer at the expected baud rate may be at another: "
                          "--baud all tries every rate an AX-12A is commonly set to.")
    common(scan)
    scan.add_argument("--ids", help="ids to try: '1-10' or '1,2,5' (default: the robot's, else 0-253)")
    scan.set_defaults(func=_scan)

    ping = sub.add_parser("ping", help="ping one servo and print its model number")
    common(ping)
    ping.add_argument("id", type=servo_id, help="servo id, 0..253")
    ping.set_defaults(func=_ping)

    read = sub.add_parser("read", help="read control table items of one servo",
                          description=f"Items: {', '.join(AX12A.names)}.")
    common(read)
    read.add_argument("id", type=servo_id, help="servo id, 0..253")
    read.add_argument("items", nargs="*", help="item names (default: all)")
    read.set_defaults(func=_read)

    write = sub.add_parser("write", help="write one control table item of one servo")
    common(write)
    write.add_argument("id", type=servo_id, help="servo id, 0..253")
    write.add_argument("item", choices=AX12A.names, metavar="ITEM")
    write.add_argument("value", type=int)
    write.set_defaults(func=_write)

    ports = sub.add_parser("ports", help="list the serial devices present")
    ports.set_defaults(func=lambda args: print("\n".join(serial_devices()) or "no serial devices found") or 0)


#: The rates an AX-12A can be set to that DynamixelSDK can also open (registers 1, 3, 16, 34, 51, 103, 207).
COMMON_BAUDS = BAUD_RATES


def _bauds(text: str | None, robot) -> list[int]:
    if text is None:
        return [robot.bus["baudrate"] if robot else 1_000_000]
    if text.strip().lower() == "all":
        return list(COMMON_BAUDS)
    try:
        return [int(b) for b in text.split(",") if b.strip()]
    except ValueError:
        raise DynamixelError(f"--baud {text!r}: give a number, a comma-separated list or 'all'") from None


def _open(args: argparse.Namespace, baud: int | None = None) -> tuple[Bus, object]:
    robot = load_robot(args.robot) if args.robot else None
    port = args.port or (robot.bus["port"] if robot else "/dev/ttyUSB0")
    if baud is None:
        bauds = _bauds(args.baud, robot)
        if len(bauds) != 1:
            raise DynamixelError("only scan takes several baud rates")
        baud = bauds[0]
    latency = effective_latency(port, robot.bus["latency_ms"] if robot else 16.0)
    return Bus.open(port, baud, latency_ms=latency, retries=args.retries), robot


def _parse_ids(text: str) -> list[int]:
    ids: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                a, b = part.split("-", 1)
                if int(a) > int(b):
                    raise DynamixelError(f"--ids {text!r}: the range {part!r} runs backwards; write it low-high")
                ids.extend(range(int(a), int(b) + 1))
            elif part:
                ids.append(int(part))
        except ValueError:
            raise DynamixelError(f"--ids {text!r}: {part!r} is not an id or a range; give ids like '1-10' "
                                 "or '1,2,5' (0..253)") from None
    if not ids:
        raise DynamixelError(f"--ids {text!r} names no id; give ids like '1-10' or '1,2,5' (0..253)")
    bad = [i for i in ids if not 0 <= i <= 253]
    if bad:
        raise DynamixelError(f"ids {bad} are out of range 0..253")
    return ids


def _name(robot, dxl_id: int) -> str:
    if robot is None:
        return ""
    try:
        return robot.by_id(dxl_id).name
    except DynamixelError:
        return "(not in the robot description)"


def _scan(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot) if args.robot else None
    ids = _parse_ids(args.ids) if args.ids else (robot.ids if robot else list(range(254)))
    bauds = _bauds(args.baud, robot)
    missing = list(ids)
    for baud in bauds:
        bus, robot = _open(args, baud)
        with bus:
            found, missing = bus.scan(missing, retries=args.retries)
            for dxl_id, model in found.items():
                model_name = AX12A.model if model == AX12A.model_number else f"model {model}"
                print(f"id {dxl_id:3d}  {model_name:8s} {baud:8d} bps  {_name(robot, dxl_id)}")
            print(f"{len(found)} of {len(ids)} ids answered on {bus.port.port_name} at {baud} bps")
        if not missing:
            break
    if robot and missing:
        print("missing: " + ", ".join(f"{_name(robot, i)} (id {i})" for i in missing))
        return 1
    if len(missing) == len(ids):
        print("nothing answered: check power, the baud rate (--baud all tries them all), the cable, "
              "and that no other program has the port open")
        return 1
    return 0


def _ping(args: argparse.Namespace) -> int:
    bus, robot = _open(args)
    with bus:
        model = bus.ping(args.id)
        print(f"id {args.id}: model number {model} {_name(robot, args.id)}")
    return 0


def _read(args: argparse.Namespace) -> int:
    bus, _robot = _open(args)
    names = args.items or AX12A.names
    with bus:
        error, values = bus.read(args.id, *names)
        for name in names:
            value = values[name]
            extra = f"  ({baud_from_register(value)} bps)" if name == "baud_rate" else ""
            print(f"{name:24s} {value}{extra}")
        if error:
            print(f"status error: {', '.join(error_names(error))}")
    return 0


def _write(args: argparse.Namespace) -> int:
    bus, _robot = _open(args)
    with bus:
        error = bus.write(args.id, args.item, args.value)
        if error:
            print(f"status error: {', '.join(error_names(error))}")
            return 1
        print(f"id {args.id}: {args.item} = {args.value}")
    return 0
