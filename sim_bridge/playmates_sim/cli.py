"""``playmates sim``: start the simulated hardware of both robots."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from playmates_sim import SimError
from playmates_sim.simulation import DEFAULT_LINK_DIR, SimOptions

EPILOG = """\
Each robot's dynamixel node takes the printed link as its `port` parameter, e.g.
  playmates sim --setting act3-obj25 --rtf 2
  ... dynamixel node with port:=/tmp/playmates-sim/jimmy/ttyDXL, use_sim_time:=true
Faults: --faults FILE (see docs/sim.md) or --fault KIND:ROBOT[:key=value...], e.g.
  --fault dark_frames:jimmy:at=2:duration=1 --fault servo_lost_reply:jenny:servo=3:at=0:duration=5:probability=0.3
Ground truth (evaluation only) is on /sim/ground_truth/{objects,outcomes,faults,<robot>/pose}.
"""


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not WIDTHxHEIGHT, e.g. 320x240") from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096):
        raise argparse.ArgumentTypeError(f"{text!r}: width and height must lie in 16..4096")
    return w, h


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "sim",
        help="the simulated hardware for both robots (servo ptys, cameras, microphones, /clock)",
        description="Start the simulated-hardware bridge: virtual AX-12 servos behind one pty per robot, "
        "a virtual camera and microphone per robot, the world that decides outcomes, and /clock.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--setting", default="act50-obj50",
                   help="setting name in sim_bridge/worlds/ or a YAML path (default: act50-obj50); --list-settings lists them")
    p.add_argument("--list-settings", action="store_true", help="print the shipped settings and exit")
    p.add_argument("--plot", type=Path, metavar="FILE",
                   help="draw a map of the setting (objects, sound-makers, robots, acting distances) to FILE and exit")
    p.add_argument("--robots", nargs="+", default=["jimmy", "jenny"], metavar="ROBOT",
                   help="robots to simulate, each with hw/<robot>.yaml (default: jimmy jenny)")
    p.add_argument("--rtf", type=float, default=1.0,
                   help="real-time factor: sim seconds per wall second (default 1; 0 = as fast as possible)")
    p.add_argument("--step", type=float, default=0.005, help="physics step in sim seconds (default 0.005)")
    p.add_argument("--clock-rate", type=float, default=1.0 / SimOptions.clock_period,
                   help="/clock messages per sim second (default %(default)g: every node with use_sim_time receives each "
                   "one, so this is a cost paid 12 times; sim-time timers fire to within one period)")
    p.add_argument("--faults", type=Path, help="fault file (YAML, see docs/sim.md)")
    p.add_argument("--fault", action="append", default=[], metavar="SPEC",
                   help="one fault KIND:ROBOT[:key=value...]; repeatable")
    p.add_argument("--place", action="append", default=[], metavar="ROBOT=WHERE",
                   help="start a robot elsewhere than home: ROBOT=OBJECT:DISTANCE (facing that object, distance "
                   "close/middle/far or metres from the base front) or ROBOT=X,Y,YAW; repeatable")
    p.add_argument("--link-dir", type=Path, default=DEFAULT_LINK_DIR,
                   help=f"folder for the servo port links <dir>/<robot>/ttyDXL (default {DEFAULT_LINK_DIR})")
    p.add_argument("--duration", type=float, help="stop after this many sim seconds (default: run until Ctrl-C)")
    p.add_argument("--no-camera", action="store_true", help="no virtual cameras")
    p.add_argument("--no-audio", action="store_true", help="no virtual microphones")
    p.add_argument("--audio-block", type=int, default=0, metavar="N",
                   help="samples per published audio chunk (default hw/audio.yaml's block_size; the sound "
                        "detector analyses in its own blocks whatever the chunk size, so larger chunks only "
                        "cost fewer messages and up to one chunk of extra latency)")
    p.add_argument("--camera-size", type=_size, metavar="WxH", help="render at this resolution (default hw/camera.yaml's)")
    p.add_argument("--fps", type=float, default=0.0, help="camera frame rate in sim time (default hw/camera.yaml's)")
    p.add_argument("--lighting", type=float, default=1.0, help="light level, 1 = the calibration room, 0 = dark")
    p.add_argument("--image-noise", type=float, default=3.0, help="sensor noise, std in 8-bit units (default 3)")
    p.add_argument("--no-timing", action="store_true", help="servos answer at once (no return delay or byte time)")
    p.add_argument("--reply-spin", type=float, default=SimOptions.reply_spin, metavar="S",
                   help="a servo reply busy-waits the last S seconds before it is due, sleeping before that "
                   "(default %(default)g: a pty's reply timeout is >= 32 ms, so a late wake-up costs nothing)")
    p.add_argument("--render-inline", action="store_true",
                   help="draw camera frames in the bridge process instead of a worker process")
    p.add_argument("--no-hold", action="store_true",
                   help="never hold sim time for a dynamixel node that falls behind (default: hold while it is "
                   "silent for more than 0.15 sim s, at most 2 s)")
    p.add_argument("--seed", type=int, default=0, help="seed of noise, rattles and probabilistic faults")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="also log the info messages of the virtual servos and the runtime "
                        "(outcomes and faults are always logged)")
    p.set_defaults(func=main)


def options_from_args(args: argparse.Namespace) -> SimOptions:
    robots = tuple(r for item in args.robots for r in item.replace(",", " ").split())
    if not robots or len(set(robots)) != len(robots):
        raise SimError(f"--robots {' '.join(args.robots)}: give each robot once, e.g. --robots jimmy jenny")
    width, height = args.camera_size or (0, 0)
    placements = {}
    for spec in args.place:
        robot, sep, where = spec.partition("=")
        if not sep or robot not in robots:
            raise SimError(f"--place {spec!r}: write ROBOT=OBJECT:DISTANCE or ROBOT=X,Y,YAW for one of {', '.join(robots)}")
        if ":" in where:
            object_id, _, distance = where.partition(":")
            placements[robot] = (object_id, distance)
        else:
            try:
                x, y, yaw = (float(v) for v in where.split(","))
            except ValueError:
                raise SimError(f"--place {spec!r}: X,Y,YAW must be three numbers") from None
            placements[robot] = (x, y, yaw)
    return SimOptions(
        setting=str(args.setting), robots=robots, rtf=args.rtf, step=args.step, link_dir=args.link_dir,
        clock_period=1.0 / args.clock_rate if args.clock_rate > 0 else -1.0,
        cameras=not args.no_camera, camera_width=width, camera_height=height, fps=args.fps,
        lighting=args.lighting, image_noise=args.image_noise, audio=not args.no_audio, block_size=args.audio_block,
        emulate_timing=not args.no_timing, reply_spin=args.reply_spin, seed=args.seed, render_process=not args.render_inline,
        placements=placements, hold_for_drivers=not args.no_hold,
    )


def main(args: argparse.Namespace) -> int:
    from playmates_sim.faults import FaultSchedule, parse_spec
    from playmates_sim.settings import list_settings

    if args.list_settings:
        for name, description in list_settings():
            print(f"{name:14s} {description}")
        return 0
    if args.plot:
        from playmates_sim.bodies import load_robot
        from playmates_sim.plot import plot_setting
        from playmates_sim.settings import load_setting

        robots = tuple(r for item in args.robots for r in item.replace(",", " ").split())
        models = {r: load_robot(r) for r in robots}
        setting = load_setting(args.setting, table=models[robots[0]].table)
        print(plot_setting(setting, models, args.plot))
        return 0
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="[%(levelname)s] [%(name)s]: %(message)s")
    # Outcomes and faults are worth seeing even without -v: they are what a run is about.
    logging.getLogger("playmates_sim").setLevel(logging.INFO)
    options = options_from_args(args)
    robots = options.robots
    faults = FaultSchedule.load(args.faults, robots, args.seed) if args.faults else FaultSchedule(seed=args.seed)
    for spec in args.fault:
        faults.add(parse_spec(spec, robots))
    from playmates_sim.bridge import run

    return run(options, faults, args.duration, announce=lambda line: print(line, flush=True))
