"""The real-time factor the simulated-hardware bridge sustains for two robots.

Runs the bridge's loop (playmates_sim.simulation.Simulation) as fast as it can (real-time factor
0: no pacing) for a stretch of sim time and prints sim seconds per wall second, for:

* baseline: both robots' virtual servos and the world (bodies, contacts), no sensors;
* sensors, still: plus a camera per robot at 15 fps (640x480 by default) and a microphone per
  robot at 16 kHz, robots standing still;
* sensors, moving: the same while the robots drive and an arm swings (servo whine in the
  microphones, the view changing with the pose), as during an approach and an action;
* sensors, neck nodding: the worst case, the necks never still, so every frame misses the
  renderer's cache of the empty room (a full-frame ray cast);
* with --dds: the moving case again with the bridge node publishing every frame, audio block,
  /clock tick and ground-truth pose over Fast DDS (rclpy; serialisation and writes included); and
  once more as ``playmates sim`` runs, frames drawn and published by the render worker process
  on the other core (here the loop waits for the worker rather than dropping frames, so every
  frame is drawn and the figure is what the bridge sustains without dropping any).

Each line gives the ratio to the baseline of the same run. The figure to read is the moving
case (with DDS when --dds is given): a real-time factor above 1 means CI can run the simulated
world faster than real time.
The servo ptys emulate no wire timing here (nobody talks to them), so the numbers bound the
world's own cost; a driver on the bus adds its own process's load, not the bridge's.

Usage: python benchmarks/sim_rtf.py [--seconds 20] [--size 640x480] [--dds]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

from tqdm import tqdm

from playmates.dynamixel.control_table import AX12A, direction_bit_from_signed, speed_to_units
from playmates_sim.render_worker import MAX_PENDING
from playmates_sim.simulation import SimOptions, Simulation


def _write(bus, dxl_id: int, name: str, value: int) -> None:
    item = AX12A[name]
    bus.servo(dxl_id).write_block(item.address, int(value).to_bytes(item.size, "little"))


def _animate(sim: Simulation, t: float, nod: bool) -> None:
    """Every 0.5 s of sim time: new arm (and with ``nod`` neck) goals, wheels turning in a slow circle."""
    for robot, bus in sim.buses.items():
        d = sim.models[robot].description
        neck = d.joint("neck_tilt")
        arm = d.joint(d.actions["poke"]["joint"])
        phase = math.sin(t * 1.3)
        if nod:
            _write(bus, neck.id, "moving_speed", speed_to_units(0.5))
            _write(bus, neck.id, "goal_position", neck.to_units(-0.3 + 0.15 * phase))
        _write(bus, arm.id, "moving_speed", speed_to_units(3.0))
        _write(bus, arm.id, "goal_position", arm.to_units(0.6 + 0.6 * phase))
        for w, units in zip(d.wheels, (200, 260)):
            _write(bus, w.id, "cw_angle_limit", 0)
            _write(bus, w.id, "ccw_angle_limit", 0)
            _write(bus, w.id, "torque_enable", 1)
            _write(bus, w.id, "moving_speed", direction_bit_from_signed(w.direction * units))


def run_case(name: str, seconds: float, options: SimOptions, moving: bool, dds: bool, nod: bool = False) -> float:
    with tempfile.TemporaryDirectory(prefix="sim-rtf-") as tmp:
        options.link_dir = Path(tmp)
        sim = Simulation(options)
        sim.start()
        node = None
        try:
            if dds:
                import rclpy

                from playmates_sim.bridge import SimBridgeNode

                rclpy.init()
                node = SimBridgeNode(sim)
            steps = int(round(seconds / options.step))
            next_animation = 0.0
            frames = chunks = 0
            wall0 = time.perf_counter()
            for _ in tqdm(range(steps), desc=name, unit="step", leave=False, mininterval=0.5, disable=None):
                if moving and sim.clock.now >= next_animation:
                    _animate(sim, sim.clock.now, nod)
                    next_animation += 0.5
                worker = sim.render_worker
                if worker is not None:
                    # Draw every frame: wait for the worker instead of letting it drop frames,
                    # so the figure is the factor sustained with all of them drawn.
                    while any(sent - done >= MAX_PENDING for sent, done in zip(worker.sent, worker.done)):
                        time.sleep(0.0005)
                out = sim.step()
                frames += len(out.frames)
                chunks += len(out.chunks)
                if node is not None:
                    node.publish_step(out)
            wall = time.perf_counter() - wall0
            overruns = sim.render_worker.overruns if sim.render_worker is not None else 0
        finally:
            if node is not None:
                import rclpy

                node.destroy_node()
                rclpy.shutdown()
            sim.close()
    rtf = seconds / wall
    if options.render_process:
        planned = frames_planned(seconds, options)
        frames = planned - overruns  # drawn in the worker, not returned by step()
        print(f"{'':22s} render worker drew {planned - overruns} of about {planned} planned frames "
              f"({overruns} dropped)")
    extra = (f", {frames / seconds:.1f} frames/s and {chunks * options_block(options) / seconds:.0f} audio samples/s "
             "(both robots) per sim second") if frames or chunks else ""
    print(f"{name:22s} real-time factor {rtf:6.2f}  ({seconds:.0f} sim s in {wall:.2f} wall s{extra})", flush=True)
    return rtf


def frames_planned(seconds: float, options: SimOptions) -> int:
    return int(round(seconds * options.fps)) * len(options.robots)


def options_block(options: SimOptions) -> int:
    return options.block_size or 512


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="sim seconds per case (default 20)")
    parser.add_argument("--size", default="640x480", help="camera resolution WxH (default 640x480)")
    parser.add_argument("--fps", type=float, default=15.0, help="camera frame rate (default 15)")
    parser.add_argument("--dds", action="store_true", help="also run the moving case publishing over DDS")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))
    print(f"sim_rtf: two robots, cameras {width}x{height} at {args.fps:g} fps, audio 16 kHz; "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} (other work on the machine slows every case)")

    def options(sensors: bool) -> SimOptions:
        return SimOptions(setting="act50-obj50", rtf=0.0, cameras=sensors, audio=sensors, camera_width=width,
                          camera_height=height, fps=args.fps, sample_rate=16000, emulate_timing=False)

    base = run_case("baseline (no sensors)", args.seconds, options(False), True, False)
    still = run_case("sensors, still", args.seconds, options(True), False, False)
    moving = run_case("sensors, moving", args.seconds, options(True), True, False)
    nodding = run_case("sensors, neck nodding", args.seconds, options(True), True, False, nod=True)
    print(f"ratio to baseline: sensors still {still / base:.3f}, moving {moving / base:.3f}, "
          f"neck nodding {nodding / base:.3f}")
    if args.dds:
        from playmates.launch.dds import local_environment

        for key, value in local_environment().items():
            os.environ.setdefault(key, value)
        dds = run_case("sensors, moving + DDS", args.seconds, options(True), True, True)
        print(f"ratio to baseline: sensors moving with DDS publishing {dds / base:.3f}")
        worker_options = options(True)
        worker_options.render_process = True
        worker = run_case("as the bridge runs", args.seconds, worker_options, True, True)
        print(f"ratio to baseline: the bridge as it runs (render worker process + DDS) {worker / base:.3f}")
        moving = worker
    print(f"sustained real-time factor (two robots, cameras {args.fps:g} fps, audio 16 kHz): {moving:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
