"""``playmates perception``: calibrate colours, run the detectors on files, draw their figures.

Subcommands: ``calibrate`` (a colour template from marked example images), ``detect`` (blobs in
an image, with a debug image), ``render`` (a frame of the simulated playground, to try the
detector on), ``snr-curve`` (the sound detector's detection rate and false alarms against SNR
on generated corpora), ``devices`` (the cameras and microphones present). ``render`` and
``snr-curve`` use the simulated hardware's renderer and synthesiser (playmates_sim), imported
only when they run.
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
                    "marked counts against the template).",
        epilog="example: playmates perception calibrate --colour pink --sample room1.png:233,169,44 "
               "--sample room2.png:@pink_mask.png --out hw/colours.yaml")
    cal.add_argument("--colour", required=True, help="template name, e.g. pink")
    cal.add_argument("--sample", action="append", required=True, metavar="IMAGE:REGION",
                     help="an image and where the object is: cx,cy,r (circle), x,y,w,h (box) or @mask.png; repeat")
    cal.add_argument("--colours", type=Path, help="colours file to start from (default hw/colours.yaml)")
    cal.add_argument("--out", type=Path, help="where to write the result (default: print it only)")
    cal.add_argument("--hue-margin", type=int, default=3, help="hue units (degrees/2) added each side (default 3)")
    cal.add_argument("--percentile", type=float, default=1.0,
                     help="share of marked pixels (%%) left out each side as outliers (default 1)")
    cal.set_defaults(func=_calibrate)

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

    from playmates.perception.calibration import calibrate, load_sample
    from playmates.perception.templates import load_templates, save_templates

    templates = load_templates(args.colours)
    samples = [load_sample(spec) for spec in args.sample]
    result = calibrate(args.colour, samples, templates.colours.get(args.colour), hue_margin=args.hue_margin,
                       percentile=args.percentile)
    t = result.template
    print(f"{args.colour}: hue {t.hue_min}..{t.hue_max}{' (wraps)' if t.wraps else ''}, "
          f"saturation >= {t.saturation_min}, value >= {t.value_min}")
    print(f"  {result.pixels} marked pixels in {len(samples)} image(s); the template takes "
          f"{100 * result.coverage:.1f}% of them and {100 * result.false_positive:.2f}% of the rest")
    if result.false_positive > 0.005:
        print("  warning: it also takes unmarked pixels; mark every object of this colour, or use a "
              "smaller --hue-margin or a larger --percentile", file=sys.stderr)
    for other in templates.colours.values():
        if other.name != args.colour and _hue_overlap(t, other):
            print(f"  warning: its hue range overlaps {other.name}'s ({other.hue_min}..{other.hue_max})",
                  file=sys.stderr)
    updated = templates.replace_colour(t)
    if args.out:
        save_templates(updated, args.out)
        print(f"wrote {args.out}")
    else:
        print(yaml.safe_dump({args.colour: t.to_yaml()}, default_flow_style=None, sort_keys=False), end="")
    return 0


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
    for snr in tqdm(sweep, desc="SNR sweep", unit="level"):
        got = [score(run(c.audio), c.rattles, c.duration)
               for c in (synth.make_corpus(rng, settings.sample_rate, 30.0, rattles=8, snr_db=float(snr))
                         for _ in range(args.trials))]
        rows.append((float(snr), float(np.mean([g["rate"] for g in got])),
                     float(np.mean([g["false_per_minute"] for g in got]))))
    distractors = {}
    for kind in tqdm(("speech", "whine", "clap"), desc="distractors", unit="kind"):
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
