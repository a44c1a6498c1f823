"""``playmates perception``: calibrate colours, run the detectors on files, draw their figures.

Subcommands: ``calibrate`` (a colour template from marked example images and background
frames, or from what the current templates find in a video or bag), ``check`` (which templates
fire on what in a recorded frame), ``detect`` (blobs in an image, with a debug image),
``render`` (a frame of the simulated playground, to try the detector on), ``evaluate``
(precision/recall of both detectors on a generated corpus), ``snr-curve`` (the sound detector's
detection rate and false alarms against SNR on generated corpora), ``devices`` (the cameras and
microphones present). ``render``, ``evaluate`` and ``snr-curve`` use the simulated hardware's
renderer and synthesiser (playmates_sim), imported only when they run.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from playmates.perception import PerceptionError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``perception`` and its subcommands."""
    parser = subparsers.add_parser(
        "perception", help="colour calibration and perception tools",
        description="Colour-blob and sound detection tools (docs/perception.md).")
    sub = parser.add_subparsers(dest="perception_command", metavar="SUBCOMMAND")
    parser.set_defaults(func=lambda _args: (parser.print_help(), 2)[1])

    cal = sub.add_parser(
        "calibrate", help="derive a colour template from example images and marked regions",
        description="Derive a colour template from example images in which the object is marked, and write "
                    "it into a colours file. Mark every object of that colour in each image (a region not "
                    "marked counts against the template), and give frames of the empty table or floor with "
                    "--background. The template is made to hold under darker and brighter light and a white "
                    "balance off by 10 %, is tightened when it would take the background, and is refused "
                    "when it still gives false blobs (docs/perception.md).",
        epilog="examples: playmates perception calibrate --colour pink --sample room1.png:233,169,44 "
               "--sample room2.png:@pink_mask.png --background table.png --out hw/colours.yaml\n"
               "  playmates perception calibrate --colour orange --from-detector --frames session_bag/ "
               "--topic /jimmy/camera/image_raw --out hw/colours.yaml\n"
               "  playmates perception calibrate --colour orange --from-detector --camera-topic "
               "/jimmy/camera/image_raw --neck-tilt 0.6 --limit 10 --out hw/colours.yaml",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    cal.add_argument("--colour", required=True, help="template name, e.g. pink")
    cal.add_argument("--sample", action="append", default=[], metavar="IMAGE:REGION",
                     help="an image and where the object is: cx,cy,r (circle), x,y,w,h (box) or @mask.png; several "
                          "regions joined by ';'; repeat for more images")
    cal.add_argument("--background", action="append", default=[], metavar="IMAGE",
                     help="a frame without any object of this colour (the empty table): all of it counts against "
                          "the template; repeat")
    cal.add_argument("--frames", metavar="SOURCE",
                     help="with --from-detector: images, a directory, a video or a rosbag2 bag to re-calibrate from")
    cal.add_argument("--topic", help="the sensor_msgs/Image topic in a bag (default: its only image topic)")
    cal.add_argument("--camera-topic", metavar="TOPIC",
                     help="with --from-detector: take the frames from a running camera instead, e.g. "
                          "/jimmy/camera/image_raw (sensor_msgs/Image over ROS 2)")
    cal.add_argument("--frame-timeout", type=float, default=10.0,
                     help="with --camera-topic: seconds to wait for each frame (default 10)")
    cal.add_argument("--limit", type=int, default=20, help="frames to take from --frames (default 20)")
    cal.add_argument("--every", type=int, default=1, help="take every n-th frame of --frames (default 1)")
    cal.add_argument("--from-detector", action="store_true",
                     help="mark the objects where the current template still finds round blobs (new light, "
                          "same room): no marking by hand")
    cal.add_argument("--neck-tilt", type=float, default=None,
                     help="with --from-detector: the neck tilt of the frames (rad), to keep only sized blobs")
    cal.add_argument("--colours", type=Path, help="colours file to start from (default hw/colours.yaml)")
    cal.add_argument("--out", type=Path, help="where to write the result (default: print it only)")
    cal.add_argument("--hue-margin", type=int, default=2, help="hue units (degrees/2) added each side (default 2)")
    cal.add_argument("--percentile", type=float, default=1.0,
                     help="share of marked pixels (%%) left out each side as outliers (default 1)")
    cal.add_argument("--min-coverage", type=float, default=0.9,
                     help="tightening keeps at least this share of the marked pixels (default 0.9)")
    cal.add_argument("--max-background", type=float, default=0.002,
                     help="share of the background pixels the template may take before it is tightened (default 0.002)")
    cal.add_argument("--same-light", action="store_true",
                     help="do not make the template hold under other light levels and white balance")
    cal.add_argument("--white-balance", choices=("none", "grey_world", "patch"),
                     help="turn white balance on (or off) in the written file; its reference is this room's")
    cal.add_argument("--force", action="store_true", help="write the template even when it is refused")
    cal.set_defaults(func=_calibrate)

    chk = sub.add_parser("check", help="show which colour templates fire on what in a recorded frame",
                         description="For a frame (an image, or the n-th frame of a video or bag), report per colour "
                                     "template the share of the frame it takes, its largest regions with their "
                                     "mean HSV, the blobs that come of them, and warnings when a template lights up "
                                     "the background.")
    chk.add_argument("frame", help="an image, a video, a directory of images or a rosbag2 bag")
    chk.add_argument("--index", type=int, default=0, help="which frame of a video/bag/directory (default 0)")
    chk.add_argument("--topic", help="the sensor_msgs/Image topic in a bag")
    chk.add_argument("--neck-tilt", type=float, default=None, help="neck tilt in rad (default hw/camera.yaml's)")
    chk.add_argument("--colours", type=Path, help="colours file (default hw/colours.yaml)")
    chk.add_argument("--camera", type=Path, help="camera model (default hw/camera.yaml)")
    chk.add_argument("--out", type=Path, help="write the frame with each template's pixels tinted (PNG)")
    chk.add_argument("--json", action="store_true", help="print JSON")
    chk.set_defaults(func=_check)

    ev = sub.add_parser(
        "evaluate", help="precision/recall of the blob and sound detectors on a generated corpus",
        description="Render a seeded corpus of frames (tables of wood and patterns, books, cardboard, hands, "
                    "light levels, white balance, neck tilts, blur, JPEG) and score the blob detector with "
                    "the shipped templates and after one calibration (four frames of one light); generate a "
                    "seeded audio corpus (rattles over room, fan, servo and speech noise, under speech, "
                    "clipped; speech, claps, knocks, servo whine and fans alone) and score the sound "
                    "detector. Prints the tables docs/perception.md shows.")
    ev.add_argument("--frames-per-cell", type=int, default=6, help="frames per table x light level (default 6)")
    ev.add_argument("--tables", help="comma-separated tables to render (default all: floor, oak, walnut, cherry, check, print)")
    ev.add_argument("--lights", help="comma-separated light levels (default 0.5,0.75,1.0,1.3)")
    ev.add_argument("--seed", type=int, default=1)
    ev.add_argument("--colours", type=Path, help="shipped colours file (default hw/colours.yaml)")
    ev.add_argument("--audio", type=Path, help="audio settings (default hw/audio.yaml)")
    ev.add_argument("--rattles-per-cell", type=int, default=10,
                    help="rattle clips per noise kind x SNR (default 10)")
    ev.add_argument("--speech-minutes", type=float, default=10.0,
                    help="minutes of speech per loudness to count false alarms on (default 10)")
    ev.add_argument("--other-minutes", type=float, default=2.0,
                    help="minutes of each other non-rattle sound (default 2)")
    ev.add_argument("--no-blobs", action="store_true", help="skip the blob detector")
    ev.add_argument("--no-sound", action="store_true", help="skip the sound detector")
    ev.add_argument("--strong-white-balance", action="store_true",
                    help="also score casts of +-30 %% with and without grey-world white balance")
    ev.add_argument("--plot", type=Path, help="write a PNG of precision/recall per table and light level")
    ev.add_argument("--json", type=Path, help="write every figure as JSON")
    ev.set_defaults(func=_evaluate)

    det = sub.add_parser("detect", help="detect colour blobs in an image file",
                         description="Run the blob detector on an image and print the blobs.")
    det.add_argument("image", type=Path)
    det.add_argument("--neck-tilt", type=float, default=None,
                     help="neck tilt in rad (positive down) for bearing/distance/size; default hw/camera.yaml's")
    det.add_argument("--colours", type=Path, help="colours file (default hw/colours.yaml)")
    det.add_argument("--camera", type=Path, help="camera model (default hw/camera.yaml)")
    det.add_argument("--debug-out", type=Path, help="write the image with the blobs drawn (PNG)")
    det.add_argument("--json", action="store_true", help="print JSON instead of a table")
    det.set_defaults(func=_detect)

    ren = sub.add_parser("render", help="render the simulated playground as a robot sees it",
                         description="Render hw/playground.yaml's objects (plus distractors) through the camera model.")
    ren.add_argument("--out", type=Path, required=True, help="PNG to write")
    ren.add_argument("--neck-tilt", type=float, default=None, help="rad, positive down")
    ren.add_argument("--light", type=float, default=1.0, help="light level (1 = calibration light)")
    ren.add_argument("--gradient", type=float, default=0.0, help="uneven light: gain from 1-g (left) to 1+g (right)")
    ren.add_argument("--noise", type=float, default=0.0, help="sensor noise std in 8-bit units")
    ren.add_argument("--distractors", action="store_true", help="add red, yellow and purple spheres and a pole")
    ren.add_argument("--seed", type=int, default=0)
    ren.set_defaults(func=_render)

    snr = sub.add_parser("snr-curve", help="detection rate and false alarms vs SNR on generated audio",
                         description="Generate rattle corpora at a sweep of SNRs (and distractor corpora), run the "
                                     "sound detector and plot detection rate and false alarms per minute.")
    snr.add_argument("--out", type=Path, required=True, help="PNG to write")
    snr.add_argument("--snr", default="-15:20:2.5",
                     help="start:stop:step in dB; write --snr=-10:20:5 when it starts with a minus (default -15:20:2.5)")
    snr.add_argument("--trials", type=int, default=4, help="30 s corpora (8 rattles each) per SNR (default 4)")
    snr.add_argument("--audio", type=Path, help="audio settings (default hw/audio.yaml)")
    snr.add_argument("--csv", type=Path, help="also write the numbers as CSV")
    snr.add_argument("--seed", type=int, default=0)
    snr.set_defaults(func=_snr_curve)

    dev = sub.add_parser("devices", help="list the cameras and microphones present")
    dev.set_defaults(func=_devices)


def _calibrate(args: argparse.Namespace) -> int:
    import yaml

    from playmates.perception.calibration import (
        CalibrationRefused,
        calibrate,
        describe,
        load_background,
        load_sample,
        marks_from_detector,
        read_frames,
    )
    from playmates.perception.settings import WhiteBalance
    from playmates.perception.templates import load_templates, save_templates

    templates = load_templates(args.colours)
    if args.white_balance is not None:
        from dataclasses import replace

        templates = replace(templates, white_balance=WhiteBalance(args.white_balance, templates.white_balance.region))
    if args.from_detector:
        if not args.frames and not args.camera_topic:
            raise PerceptionError("--from-detector needs --frames SOURCE (images, a directory, a video or a bag) "
                                  "or --camera-topic TOPIC (a running camera)")
        if args.frames and args.camera_topic:
            raise PerceptionError("give --frames or --camera-topic, not both")
        if args.colour not in templates.colours:
            raise PerceptionError(f"--from-detector: {args.colour!r} is not a template of the colours file "
                                  f"({', '.join(templates.colours)}); mark it by hand with --sample")
        from playmates.perception.blobs import BlobDetector
        from playmates.perception.camera import load_camera

        if args.camera_topic:
            from playmates.tools.camera import CameraTopic

            if not args.frame_timeout > 0:
                raise PerceptionError(f"--frame-timeout must be a positive number of seconds, got {args.frame_timeout}")
            with CameraTopic(args.camera_topic, timeout=args.frame_timeout) as camera:
                try:
                    frames = read_frames(camera, limit=args.limit, every=args.every)
                except PerceptionError:
                    camera.check()  # no frame at all: say why
                    raise
            print(f"took {len(frames)} frame(s) from {args.camera_topic}")
        else:
            frames = read_frames(args.frames, topic=args.topic, limit=args.limit, every=args.every)
        samples = marks_from_detector(frames, BlobDetector(templates, load_camera()), args.colour, args.neck_tilt)
        if not samples:
            raise PerceptionError(f"the current {args.colour} template finds no round {args.colour} blob in the "
                                  f"{len(frames)} frame(s) of {args.frames or args.camera_topic}: "
                                  "mark the objects by hand with --sample")
        print(f"marked {args.colour} where the current template finds it: {len(samples)} of {len(frames)} frame(s)")
    else:
        if not args.sample:
            raise PerceptionError("give --sample IMAGE:REGION (or --from-detector --frames SOURCE)")
        samples = [load_sample(spec) for spec in args.sample]
    backgrounds = [load_background(b) for b in args.background]
    extra = {"exposures": (1.0,), "casts": ((1.0, 1.0, 1.0),)} if args.same_light else {}
    result = calibrate(args.colour, samples, templates.colours.get(args.colour), backgrounds,
                       hue_margin=args.hue_margin, percentile=args.percentile, templates=templates,
                       min_coverage=args.min_coverage, max_background=args.max_background, **extra)
    for line in describe(result):
        print(line)
    t = result.template
    if result.false_positive > args.max_background:
        print(f"  warning: {t.name} still takes {100 * result.false_positive:.2f}% of the background pixels "
              f"(the detector turns {result.false_blobs} of them into blobs); mark every object of this colour, "
              "or give more --background frames", file=sys.stderr)
    for other in templates.colours.values():
        if other.name != args.colour and _hue_overlap(t, other):
            print(f"  warning: its hue range overlaps {other.name}'s ({other.hue_min}..{other.hue_max})",
                  file=sys.stderr)
    if result.refused and not args.force:
        raise CalibrationRefused(f"{result.refused}; not written. Give --background frames of what it takes, "
                                 "lower --min-coverage, or --force to write it anyway", result)
    updated = templates.replace_colour(t)
    if result.white_balance is not None:
        from dataclasses import replace

        updated = replace(updated, white_balance=result.white_balance)
    if args.out:
        save_templates(updated, args.out)
        print(f"wrote {args.out}")
    else:
        print(yaml.safe_dump({args.colour: t.to_yaml()}, default_flow_style=None, sort_keys=False), end="")
    return 0


def _check(args: argparse.Namespace) -> int:
    import cv2

    from playmates.perception.blobs import BlobDetector
    from playmates.perception.calibration import read_frames
    from playmates.perception.camera import load_camera
    from playmates.perception.check import check_frame, format_reports, overlay
    from playmates.perception.templates import load_templates

    if args.index < 0:
        raise PerceptionError("--index must be >= 0")
    frames = read_frames(args.frame, topic=args.topic, limit=args.index + 1)
    if len(frames) <= args.index:
        raise PerceptionError(f"{args.frame} has only {len(frames)} frame(s); --index {args.index} is past its end")
    image = frames[args.index]
    templates = load_templates(args.colours)
    camera = load_camera(args.camera)
    tilt = camera.neck_default if args.neck_tilt is None else args.neck_tilt
    detector = BlobDetector(templates, camera)
    reports = check_frame(detector, image, tilt)
    if args.json:
        print(json.dumps([{"colour": r.colour, "share": r.share, "warnings": r.warnings,
                           "blobs": [{**b.__dict__, "bbox": list(b.bbox)} for b in r.blobs],
                           "regions": [{**g.__dict__, "bbox": list(g.bbox), "hsv": list(g.hsv)} for g in r.regions]}
                          for r in reports], default=float, indent=1))
    else:
        gains = detector.gains
        wb = "" if gains == (1.0, 1.0, 1.0) else f", white balance gains B {gains[0]:.2f} G {gains[1]:.2f} R {gains[2]:.2f}"
        print(f"{args.frame} frame {args.index} ({image.shape[1]}x{image.shape[0]}, neck tilt {tilt:.2f} rad{wb})")
        print(format_reports(reports))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(args.out), overlay(detector, image, reports)):
            raise PerceptionError(f"{args.out}: could not write the image (use a .png name)")
        print(f"wrote {args.out}")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from tqdm import tqdm

    from playmates.perception import evaluate as ev
    from playmates.perception.blobs import BlobDetector
    from playmates.perception.calibration import describe
    from playmates.perception.camera import load_camera
    from playmates.perception.settings import WhiteBalance
    from playmates.perception.sound import load_audio_config
    from playmates.perception.templates import load_templates
    from playmates_sim import corpus

    if args.frames_per_cell < 1 or args.rattles_per_cell < 1:
        raise PerceptionError("--frames-per-cell and --rattles-per-cell must be at least 1")
    tables = tuple(t.strip() for t in args.tables.split(",")) if args.tables else tuple(corpus.TABLES)
    unknown = [t for t in tables if t not in corpus.TABLES]
    if unknown:
        raise PerceptionError(f"--tables: unknown table(s) {', '.join(unknown)}; known: {', '.join(corpus.TABLES)}")
    try:
        lights = tuple(float(v) for v in args.lights.split(",")) if args.lights else corpus.LIGHT_LEVELS
    except ValueError:
        raise PerceptionError(f"--lights {args.lights!r}: expected comma-separated numbers, e.g. 0.5,1.0") from None
    if not all(0 < v <= 3 for v in lights):
        raise PerceptionError("--lights: light levels must lie in (0, 3] (1 = the calibration light)")
    results: dict = {"seed": args.seed}
    figures: dict = {}
    if not args.no_blobs:
        camera = load_camera()
        shipped = load_templates(args.colours)
        n = len(tables) * len(lights) * args.frames_per_cell
        print(f"scene corpus: {len(tables)} tables x {len(lights)} light levels x "
              f"{args.frames_per_cell} frames = {n} frames (seed {args.seed}); neck tilt from "
              f"{', '.join(f'{t:g}' for t in corpus.NECK_TILTS)} rad, white balance "
              f"{', '.join(corpus.WHITE_BALANCE)} per frame")
        frames = list(tqdm(corpus.scene_corpus(camera, args.seed, tables, lights, per_cell=args.frames_per_cell), total=n,
                           desc="rendering", unit="frame", disable=None))
        cal_frames = corpus.calibration_frames(camera, seed=args.seed + 1000)
        print(f"one calibration: {len(cal_frames)} frames at light 1.0, neutral white balance, neck tilt 0.45 rad, "
              f"tables {', '.join(sorted({f.conditions['table'] for f in cal_frames}))}; every object marked")
        calibrated, cals = ev.calibrate_from_frames(cal_frames, shipped, corpus.marked_samples)
        for c in cals:
            for line in describe(c):
                print("  " + line)
        runs = {"shipped": shipped, "calibrated": calibrated}
        for name, templates in runs.items():
            scored = ev.score_blobs(BlobDetector(templates, camera), frames)
            print(f"\nblobs, {name} templates (speed: benchmarks/perception.py):")
            block = {}
            for by in ("table", "light", "white_balance", "tilt"):
                rows = ev.blob_table(scored, by)
                if by != "table":
                    rows.pop("all")
                print(ev.format_blob_rows(rows))
                block[by] = {k: t.row() for k, t in rows.items()}
            total = ev.blob_table(scored, "table")["all"]
            background = ev.background_false_positives(total)
            print(f"false positives on tables, books, cardboard, hands and the room: {background}")
            if total.false_on:
                print("false positives: " + "; ".join(f"{k} {v}" for k, v in total.false_on.most_common()))
            block["background_false_positives"] = background
            block["false_on"] = dict(total.false_on)
            results[f"blobs_{name}"] = block
            figures[name] = block
        if args.strong_white_balance:
            renderer, rng = corpus.Renderer(camera), np.random.default_rng(args.seed + 7)
            cells = [(t, light, cast) for t in tables for light in (0.75, 1.0) for cast in corpus.STRONG_WHITE_BALANCE]
            strong = [corpus.scene_frame(renderer, rng, t, light, float(rng.choice(corpus.NECK_TILTS)), cast)
                      for t, light, cast in tqdm(cells, desc="strong casts", unit="frame", disable=None)]
            grey = replace(shipped, white_balance=WhiteBalance("grey_world"))
            grey_cal, _ = ev.calibrate_from_frames(cal_frames, grey, corpus.marked_samples)
            for name, templates in (("calibrated, no white balance", calibrated), ("calibrated, grey world", grey_cal)):
                total = ev.blob_table(ev.score_blobs(BlobDetector(templates, camera), strong), "table")["all"]
                r = total.row()
                print(f"casts {', '.join(corpus.STRONG_WHITE_BALANCE)} ({len(strong)} frames), {name}: precision "
                      f"{r['precision']:.3f} recall {r['recall']:.3f} size {r['size_class']:.3f}")
                results[f"strong_white_balance {name}"] = r
    if not args.no_sound:
        _mic, settings = load_audio_config(args.audio)
        clips = list(tqdm(corpus.sound_corpus(args.seed, settings.sample_rate, per_cell=args.rattles_per_cell,
                                              clipped=3 * args.rattles_per_cell,
                                              non_rattle_seconds=60 * args.other_minutes,
                                              speech_seconds=60 * args.speech_minutes),
                          desc="audio corpus", unit="clip", disable=None))
        tallies = ev.score_sound(settings, clips)
        print(f"\nsound (seed {args.seed}): rattles over room, fan, servo and speech noise, SNR against all of the "
              "background over the rattle; clipped rattles peak 1.5-16x over full scale")
        print(f"{'':26} {'rattles':>7} {'heard':>6} {'rate':>6} {'false':>6}")
        heard = ev.SoundTally()
        for key in sorted(k for k, t in tallies.items() if t.rattles):
            t = tallies[key]
            heard.rattles += t.rattles
            heard.detected += t.detected
            print(f"{key:26} {t.rattles:7d} {t.detected:6d} {t.rate:6.2f} {t.false_alarms:6d}")
        print(f"{'all, >= 5 dB':26} {heard.rattles:7d} {heard.detected:6d} {heard.rate:6.3f}")
        print(f"{'':26} {'minutes':>7} {'false alarms':>13} {'per 10 min':>11}")
        for key in sorted(k for k, t in tallies.items() if not t.rattles):
            t = tallies[key]
            print(f"{key:26} {t.seconds / 60:7.1f} {t.false_alarms:13d} {t.false_per_10_minutes:11.2f}")
        results["sound"] = {k: {"rattles": t.rattles, "detected": t.detected, "false_alarms": t.false_alarms,
                                "seconds": t.seconds} for k, t in tallies.items()}
        results["sound_rate"] = heard.rate
        figures["sound"] = tallies
    if args.plot:
        _evaluation_plot(args.plot, figures)
        print(f"wrote {args.plot}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1, default=float), encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


def _evaluation_plot(path: Path, figures: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [k for k in ("shipped", "calibrated") if k in figures]
    fig, axes = plt.subplots(1, len(panels) + ("sound" in figures), figsize=(5.2 * (len(panels) + 1), 4.2),
                             squeeze=False)
    for ax, name in zip(axes[0], panels, strict=False):
        rows = {**{k: v for k, v in figures[name]["table"].items() if k != "all"},
                **figures[name]["light"]}
        labels = [k.split("=", 1)[1] if "=" in k else k for k in rows]
        x = np.arange(len(rows))
        for offset, key, colour in ((-0.27, "precision", "tab:blue"), (0.0, "recall", "tab:green"),
                                    (0.27, "size_class", "tab:orange")):
            ax.bar(x + offset, [r[key] for r in rows.values()], 0.27, label=key.replace("_", " "), color=colour)
        ax.axhline(0.95, color="0.3", lw=0.8, ls="--")
        ax.set_xticks(x, labels, rotation=45, ha="right", fontsize=8)
        ax.set_ylim(0.8, 1.01)
        n_tables = len(figures[name]["table"]) - 1
        ax.axvline(n_tables - 0.5, color="0.6", lw=0.8)
        ax.set_title(f"blobs, {name} templates: tables | light levels", fontsize=9)
        ax.legend(fontsize=7, loc="lower left")
    if "sound" in figures:
        ax = axes[0][-1]
        tallies = figures["sound"]
        keys = sorted(k for k, t in tallies.items() if t.rattles)
        ax.barh(np.arange(len(keys)), [tallies[k].rate for k in keys], color="tab:blue")
        ax.set_yticks(np.arange(len(keys)), keys, fontsize=7)
        ax.axvline(0.95, color="0.3", lw=0.8, ls="--")
        ax.set_xlim(0.5, 1.01)
        fa = ", ".join(f"{k} {tallies[k].false_alarms}" for k in sorted(tallies) if not tallies[k].rattles)
        ax.set_title("sound: rattles heard; false alarms: " + fa, fontsize=7, wrap=True)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _hue_overlap(a, b) -> bool:
    def hues(t):
        return set(range(t.hue_min, 180)) | set(range(0, t.hue_max + 1)) if t.wraps else set(range(t.hue_min, t.hue_max + 1))

    return bool(hues(a) & hues(b))


def _detect(args: argparse.Namespace) -> int:
    import cv2

    from playmates.perception.blobs import BlobDetector, draw_blobs
    from playmates.perception.camera import load_camera
    from playmates.perception.templates import load_templates

    image = cv2.imread(str(args.image), cv2.IMREAD_COLOR)
    if image is None:
        raise PerceptionError(f"{args.image}: missing or not an image OpenCV can read")
    templates = load_templates(args.colours)
    camera = load_camera(args.camera)
    tilt = camera.neck_default if args.neck_tilt is None else args.neck_tilt
    detector = BlobDetector(templates, camera)
    blobs = detector.detect(image, tilt)
    if args.json:
        print(json.dumps([{**b.__dict__, "bbox": list(b.bbox)} for b in blobs], default=float, indent=1))
    else:
        print(f"{len(blobs)} blob(s) in {args.image} ({image.shape[1]}x{image.shape[0]}, neck tilt {tilt:.2f} rad)")
        print(f"{'colour':8} {'size':6} {'centroid':>15} {'area':>7} {'diameter':>9} {'distance':>9} {'bearing':>8}")
        for b in blobs:
            print(f"{b.colour:8} {b.size_class or '-':6} {b.centroid_x:7.1f},{b.centroid_y:7.1f} {b.area:7d} "
                  f"{_m(b.diameter):>9} {_m(b.distance):>9} {math.degrees(b.bearing):7.1f}°")
    if args.debug_out:
        args.debug_out.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(args.debug_out), draw_blobs(image, blobs, templates)):
            raise PerceptionError(f"{args.debug_out}: could not write the debug image (use a .png name)")
        print(f"wrote {args.debug_out}")
    return 0


def _m(value: float) -> str:
    return f"{value:.3f} m" if math.isfinite(value) else "-"


def _render(args: argparse.Namespace) -> int:
    import cv2
    import yaml

    from playmates.perception import hw_path
    from playmates.perception.camera import load_camera
    from playmates_sim.render import CameraPose, Lighting, Occluder, Renderer, SceneObject

    camera = load_camera()
    layout = yaml.safe_load(hw_path("playground.yaml").read_text(encoding="utf-8"))
    sizes = layout.get("sizes", {"small": 0.06, "large": 0.12})
    objects = [SceneObject(o["position"][0], o["position"][1], o["colour"], sizes[o["size"]] / 2, o["id"], o["size"])
               for o in layout["objects"]]
    occluders = []
    if args.distractors:
        objects += [SceneObject(0.55, 0.25, "red", 0.05), SceneObject(0.5, -0.22, "yellow", 0.04),
                    SceneObject(0.6, 0.0, "purple", 0.03)]
        occluders.append(Occluder(0.65, -0.295, 0.02, 0.4))
    # The simulated camera's ranges (playmates_sim.simulation.SimOptions.validate).
    for name, value, low, high in (("--light", args.light, 0.0, 3.0), ("--gradient", args.gradient, 0.0, 1.0),
                                   ("--noise", args.noise, 0.0, 80.0)):
        if not low <= value <= high:
            raise PerceptionError(f"{name} {value:g} is out of range; use {low:g} .. {high:g}")
    tilt = camera.neck_default if args.neck_tilt is None else args.neck_tilt
    if not math.isfinite(tilt):
        raise PerceptionError(f"--neck-tilt {tilt} is not a number of radians")
    frame = Renderer(camera).render(objects, CameraPose(0.0, 0.0, 0.0, tilt), Lighting(args.light, args.gradient),
                                    noise=args.noise, occluders=occluders, rng=np.random.default_rng(args.seed))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(args.out), frame.image):
        raise PerceptionError(f"{args.out}: could not write the image (use a .png name)")
    for t in frame.truth:
        if t.id:
            print(f"{t.id:12} centre {t.projected[0]:6.1f},{t.projected[1]:6.1f} visible {100 * t.visible_fraction:5.1f}% "
                  f"distance {t.distance:.3f} m bearing {math.degrees(t.bearing):+.1f}°")
    print(f"wrote {args.out} (neck tilt {tilt:.2f} rad)")
    return 0


def _parse_sweep(text: str) -> np.ndarray:
    try:
        start, stop, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise PerceptionError(f"--snr {text!r}: expected start:stop:step in dB, e.g. -15:20:2.5") from None
    if step <= 0 or stop < start:
        raise PerceptionError(f"--snr {text!r}: need step > 0 and stop >= start")
    return np.arange(start, stop + step / 2, step)


def _snr_curve(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from playmates.perception.sound import SoundDetector, load_audio_config, score
    from playmates_sim import audio_synth as synth

    _mic, settings = load_audio_config(args.audio)
    sweep = _parse_sweep(args.snr)
    if args.trials < 1:
        raise PerceptionError("--trials must be at least 1")

    def run(audio: np.ndarray) -> list:
        detector = SoundDetector(settings)
        events = []
        for block in synth.chunks(synth.to_int16(audio), settings.block_size):
            events += detector.feed(block)
        return events + detector.flush()

    rng = np.random.default_rng(args.seed)
    rows = []
    for snr in tqdm(sweep, desc="SNR sweep", unit="level", disable=None):
        got = [score(run(c.audio), c.rattles, c.duration)
               for c in (synth.make_corpus(rng, settings.sample_rate, 30.0, rattles=8, snr_db=float(snr))
                         for _ in range(args.trials))]
        rows.append((float(snr), float(np.mean([g["rate"] for g in got])),
                     float(np.mean([g["false_per_minute"] for g in got]))))
    distractors = {}
    for kind in tqdm(("speech", "whine", "clap"), desc="distractors", unit="kind", disable=None):
        for level in (10.0, 20.0):
            c = synth.make_corpus(rng, settings.sample_rate, 60.0, rattles=0, distractors=[kind] * 20,
                                  distractor_snr_db=level, spacing=2.5)
            distractors[(kind, level)] = score(run(c.audio), [], c.duration)["false_per_minute"]

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    snrs = [r[0] for r in rows]
    ax.plot(snrs, [r[1] for r in rows], "o-", color="tab:blue", label="detection rate (rattles)")
    ax.set_xlabel("rattle SNR against room noise, broadband (dB)")
    ax.set_ylabel("detection rate")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(snrs, [r[2] for r in rows], "s--", color="tab:red", label="false alarms / min (rattle corpora)")
    ax2.set_ylabel("false alarms per minute", color="tab:red")
    ax2.set_ylim(0, max(2.0, max(distractors.values()) * 1.2))
    text = "distractors, false alarms/min at +10 / +20 dB:\n" + "\n".join(
        f"  {k}: {distractors[(k, 10.0)]:.1f} / {distractors[(k, 20.0)]:.1f}" for k in ("speech", "whine", "clap"))
    ax.text(0.98, 0.04, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=8,
            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.8"})
    lines = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax.legend(lines, [ln.get_label() for ln in lines], loc="upper left", fontsize=8)
    ax.set_title(f"Sound detector: {settings.band_low:.0f}-{settings.band_high:.0f} Hz band, "
                 f"{settings.threshold_db:.0f} dB over the floor, {args.trials}x8 rattles per level", fontsize=9)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    plt.close(fig)
    print(f"{'SNR dB':>7} {'rate':>6} {'FA/min':>7}")
    for snr, rate, fa in rows:
        print(f"{snr:7.1f} {rate:6.2f} {fa:7.2f}")
    for (kind, level), fa in distractors.items():
        print(f"{kind} at {level:+.0f} dB: {fa:.1f} false alarms/min")
    if args.csv:
        args.csv.write_text("snr_db,detection_rate,false_alarms_per_minute\n"
                            + "".join(f"{s},{r},{f}\n" for s, r, f in rows), encoding="utf-8")
    print(f"wrote {args.out}")
    return 0


def _devices(_args: argparse.Namespace) -> int:
    from playmates.perception.devices import import_sounddevice, input_devices, list_cameras

    cams = list_cameras()
    print("cameras: " + (", ".join(cams) if cams else "none"))
    try:
        sd = import_sounddevice()
    except PerceptionError as exc:
        print(f"microphones: unknown ({exc})")
        return 0
    mics = input_devices(sd)
    print("microphones: " + ("; ".join(f"[{i}] {n} ({c} ch, {r:.0f} Hz)" for i, n, c, r in mics) if mics else "none"))
    return 0
