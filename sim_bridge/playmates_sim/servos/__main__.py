"""Run a robot's virtual servos in real time: ``python -m playmates_sim.servos --robot jimmy``."""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from playmates_sim.servos.bus import VirtualBus


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m playmates_sim.servos",
        description="Virtual AX-12A servos of a robot behind a pseudo-terminal, stepped in real time. "
        "Prints the device path on the first line; open it like /dev/ttyUSB0.",
    )
    parser.add_argument("--robot", default="jimmy", help="robot name (hw/<robot>.yaml) or path to a yaml file")
    parser.add_argument("--link", help="also make this symlink to the pty (e.g. /tmp/jimmy-dxl)")
    parser.add_argument("--no-timing", action="store_true", help="answer at once (no return delay, no wire time)")
    parser.add_argument("--rate", type=float, default=200.0, help="physics steps per second (default 200)")
    args = parser.parse_args(argv)
    bus = VirtualBus.for_robot(args.robot, link=args.link, emulate_timing=not args.no_timing)
    bus.start_clock(rate=args.rate)
    print(bus.path, flush=True)
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    try:
        done.wait()
    except KeyboardInterrupt:
        pass
    finally:
        bus.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
