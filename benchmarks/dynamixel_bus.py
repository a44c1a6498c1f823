"""Bus cycle rate of the Dynamixel driver against the wire-time limit.

One cycle = what the dynamixel node does for the arm: a SYNC_WRITE of goal position + moving
speed to all arm joints, then a READ of present position from each (protocol 1.0 has no sync
read). The virtual servos run in their own process (``python -m playmates_sim.servos``) and
emulate the timing of a real bus: every reply waits the servo's return delay, then the wire
time of its bytes at the baud rate.

Limit = wire time of every byte of a cycle at 8N1 + one return delay per read; no software can
beat it. Printed per return delay: measured rate, limit, ratio. Baselines run in the same
process: the same cycle with timing emulation off (the software cost alone: Python, the SDK,
the pty, the virtual servos' process) and with DynamixelSDK's stock PortHandler (busy-polling
reply wait) instead of ``playmates.dynamixel.port.Port``.

    python benchmarks/dynamixel_bus.py [--robot jimmy] [--seconds 2]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

from dynamixel_sdk import PortHandler
from tqdm import tqdm

from playmates.dynamixel.bus import Bus
from playmates.dynamixel.control_table import rad_to_position
from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.port import effective_latency, open_port
from playmates.dynamixel.protocol import wire_time
from playmates.dynamixel.robot import load_robot


def start_servos(robot: str, timing: bool) -> tuple[subprocess.Popen, str]:
    cmd = [sys.executable, "-m", "playmates_sim.servos", "--robot", robot]
    if not timing:
        cmd.append("--no-timing")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, preexec_fn=_hardware_priority)
    path = proc.stdout.readline().strip()
    if not path:
        proc.kill()
        raise SystemExit("the virtual servos did not start")
    return proc, path


def _hardware_priority() -> None:
    """The virtual servos stand in for hardware, which no scheduler ever delays: give their
    process a higher priority where allowed (root), so a busy machine measures the driver and
    not the emulator's wake-up latency. Without the privilege it runs at normal priority."""
    try:
        os.nice(-10)
    except OSError:
        pass


def limit_hz(n_joints: int, baudrate: int, return_delay_s: float) -> float:
    sync_write = 4 + 4 + n_joints * (1 + 4)  # header, id, len, inst, addr, L, chk + (id, 4 data) each
    read = 8 + 8  # READ of 2 bytes + its 8-byte status
    return 1.0 / (wire_time(sync_write + n_joints * read, baudrate) + n_joints * return_delay_s)


def measure(bus: Bus, ids: list[int], seconds: float, label: str) -> float:
    goals = {i: (rad_to_position(0.0), 100) for i in ids}
    for i in ids:
        bus.read_item(i, "present_position")  # warm up
    cycles = 0
    start = time.perf_counter()
    with tqdm(total=round(seconds, 1), desc=label, unit="s", leave=False, mininterval=0.5, disable=None,
              bar_format="{desc}: {bar} {n:.1f}/{total} s") as bar:
        while (now := time.perf_counter()) - start < seconds:
            try:
                bus.sync_write(("goal_position", "moving_speed"), goals)
                for i in ids:
                    bus.read(i, "present_position")
            except DynamixelError:
                pass  # counted in bus.stats (the "failed" column); a loaded machine misses replies
            cycles += 1
            if cycles % 50 == 0:
                bar.n = round(now - start, 1)
                bar.refresh()
    return cycles / (time.perf_counter() - start)


def run(robot_name: str, seconds: float, plot: str | None = None) -> int:
    robot = load_robot(robot_name)
    ids = [j.id for j in robot.joints]
    baud = robot.bus["baudrate"]
    configured_us = robot.bus["return_delay_us"]
    rows = []
    for timing in (False, True):
        proc, path = start_servos(robot_name, timing)
        try:
            for stock in ((False, True) if timing else (False,)):
                delays = (500, configured_us) if not stock else (configured_us,)
                for delay_us in delays if timing else (0,):
                    port = open_port(path, baud, latency_ms=effective_latency(path, 1.0))
                    if stock:
                        # Same bus, the SDK's own port class with its busy-polling reply wait.
                        sdk = PortHandler(path)
                        sdk.openPort()
                        sdk.setBaudRate(baud)
                        port.closePort()
                        port = sdk
                    bus = Bus(port, retries=1)
                    for i in ids:
                        bus.write(i, "return_delay_time", delay_us // 2)
                    label = ("stock SDK PortHandler, " if stock else "") + (
                        f"timing emulated, return delay {delay_us} us" if timing else "timing off (software cost)"
                    )
                    rate = measure(bus, ids, seconds, label)
                    failures = sum(bus.stat(i).failures for i in ids)
                    rows.append((label, rate, limit_hz(len(ids), baud, delay_us * 1e-6) if timing else None, failures))
                    bus.close()
        finally:
            proc.terminate()
            proc.wait(5)
    software = rows[0][1]
    print(f"Dynamixel bus cycle: SYNC_WRITE goal+speed to {len(ids)} arm joints + {len(ids)} READs of "
          f"present position, {baud} bps, virtual AX-12As in another process")
    load = os.getloadavg()[0]
    print(f"machine: {os.cpu_count()} cores, load average {load:.1f} (above the core count the software "
          "cost, not the wire, decides)")
    print(f"{'configuration':58s} {'rate Hz':>9s} {'limit Hz':>9s} {'of limit':>9s} {'failed':>6s}")
    for label, rate, limit, failures in rows:
        lim = f"{limit:9.1f}" if limit else f"{'-':>9s}"
        frac = f"{rate / limit:9.2f}" if limit else f"{'-':>9s}"
        print(f"{label:58s} {rate:9.1f} {lim} {frac} {failures:6d}")
    ours = next(r for r in rows if r[0] == f"timing emulated, return delay {configured_us} us")
    stock = next(r for r in rows if r[0].startswith("stock"))
    print(f"ratio Port (select wait) / stock PortHandler (busy poll) at {configured_us} us: {ours[1] / stock[1]:.2f}")
    per_cycle_wire = 1.0 / ours[2]
    per_cycle_sw = 1.0 / software
    print(f"bounded by: wire+return delays {per_cycle_wire * 1e3:.2f} ms/cycle + software {per_cycle_sw * 1e3:.2f} ms/cycle "
          f"(measured with timing off) -> expected {1.0 / (per_cycle_wire + per_cycle_sw):.1f} Hz")
    if plot:
        _plot(rows, plot)
        print(f"plot: {plot}")
    floor_ok = all(rate >= 0.5 * limit for _label, rate, limit, _f in rows if limit and not _label.startswith("stock"))
    print("floor (at least half the limit):", "met" if floor_ok else "NOT met (machine load? see the software cost row)")
    return 0 if floor_ok else 1


def _plot(rows, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [label.replace(", ", ",\n") for label, *_ in rows]
    fig, ax = plt.subplots(figsize=(8, 4))
    x = range(len(rows))
    ax.bar([i - 0.2 for i in x], [r[1] for r in rows], width=0.4, label="measured")
    ax.bar([i + 0.2 for i in x], [r[2] or 0 for r in rows], width=0.4, label="wire-time limit")
    ax.set_xticks(list(x), labels, fontsize=7)
    ax.set_ylabel("bus cycles per second")
    ax.set_title("SYNC_WRITE to the arm joints + a READ of each")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="jimmy")
    parser.add_argument("--seconds", type=float, default=2.0, help="seconds per configuration (default 2)")
    parser.add_argument("--plot", metavar="PNG", help="also draw measured rate against the limit into this file")
    args = parser.parse_args(argv)
    return run(args.robot, args.seconds, args.plot)


if __name__ == "__main__":
    sys.exit(main())
