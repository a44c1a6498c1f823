"""Perception speed: the blob detector beside a plain baseline, the renderer, the sound detector.

Run: /work/venv/bin/python benchmarks/perception.py [--frames N]

Prints ms per 640x480 frame for the blob detector (as configured: HSV once, half-resolution
components, fragment merging, camera model) next to a straightforward baseline measured in the
same run (per colour: HSV conversion, cv2.inRange and cv2.connectedComponentsWithStats at full
resolution, no merging), on three sets of frames: the playground, rooms of the perception corpus
(wooden and patterned tables, books, hands; playmates_sim.corpus), and those rooms with an orange
template that lights up the wooden tables (the one hw/colours.yaml shipped before issue 16:
saturation >= 110) so that one template takes up to the whole frame; then the renderer's ms per
frame (the virtual camera's cost); and the sound detector's CPU seconds per second of audio and
its detection latency (true onset -> the event is returned, in stream time). Floors from issues 4
and 16: blobs <= 3 ms/frame, also when a template fires on a large area; audio far faster than
real time. Timings are CPU time (medians of several rounds), which a shared machine disturbs
less than wall time.
"""

from __future__ import annotations

import argparse
import statistics
import time

import cv2
import numpy as np

from playmates.perception.blobs import BlobDetector
from playmates.perception.camera import load_camera
from playmates.perception.sound import SoundDetector, load_audio_config
from playmates.perception.templates import load_templates
from playmates_sim import audio_synth as synth
from playmates_sim.render import CameraPose, Lighting, Occluder, Renderer, SceneObject


def baseline(image: np.ndarray, templates) -> list:
    """Per colour: threshold and label at full resolution, keep components in the area range."""
    out = []
    for t in templates.colours.values():
        hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
        mask = np.zeros(image.shape[:2], np.uint8)
        for lo, hi in t.bounds():
            mask |= cv2.inRange(hsv, lo, hi)
        n, _labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        for i in range(1, n):
            if t.area_min <= stats[i, cv2.CC_STAT_AREA] <= t.area_max:
                out.append((t.name, centroids[i]))
    return out


def baseline_hsv_once(image: np.ndarray, templates) -> list:
    """The baseline with the HSV conversion shared by the colours (still full resolution)."""
    out = []
    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    for t in templates.colours.values():
        mask = np.zeros(image.shape[:2], np.uint8)
        for lo, hi in t.bounds():
            mask |= cv2.inRange(hsv, lo, hi)
        n, _labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        for i in range(1, n):
            if t.area_min <= stats[i, cv2.CC_STAT_AREA] <= t.area_max:
                out.append((t.name, centroids[i]))
    return out


def per_call_ms(fn, items, rounds: int = 5) -> float:
    """Median over rounds of CPU ms per call (process time: steadier than wall time when the
    machine is shared; OpenCV runs single-threaded here, so the two agree on an idle machine)."""
    times = []
    for _ in range(rounds):
        start = time.process_time()
        for item in items:
            fn(item)
        times.append((time.process_time() - start) / len(items) * 1e3)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=40, help="frames per round (default 40)")
    args = parser.parse_args()
    cv2.setNumThreads(1)  # one core per node on the robot; also steadier figures here
    # numpy's BLAS too: the renderer's large products otherwise leave its worker threads spinning
    # on the second core while the detector is timed, which inflated the detector's CPU time 1.5-2x.
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    camera = load_camera()
    templates = load_templates()
    renderer = Renderer(camera)
    rng = np.random.default_rng(0)
    objects = [SceneObject(0.8, 0.36, "green", 0.03), SceneObject(0.8, 0.12, "pink", 0.06),
               SceneObject(0.8, -0.12, "pink", 0.03), SceneObject(0.8, -0.36, "green", 0.06),
               SceneObject(0.55, 0.25, "red", 0.05), SceneObject(0.5, -0.22, "yellow", 0.04)]
    pole = [Occluder(0.65, -0.295, 0.02, 0.4)]
    frames = [renderer.render(objects, CameraPose(0, 0, 0, 0.45 + 0.01 * (k % 5)), Lighting(0.8 + 0.01 * k, 0.3),
                              noise=4.0, occluders=pole, rng=rng).image for k in range(args.frames)]
    detector = BlobDetector(templates, camera)
    ours = per_call_ms(lambda im: detector.detect(im, 0.45), frames)
    base = per_call_ms(lambda im: baseline(im, templates), frames)
    once = per_call_ms(lambda im: baseline_hsv_once(im, templates), frames)
    print("blob detector, 640x480 BGR, 4 colour templates, 6 objects + pole, noise 4 (cv2 threads: 1)")
    print("  (CPU ms per frame)")
    print(f"  detector (HSV once, scale 2, merging, camera model): {ours:6.2f} ms/frame  ({1e3 / ours:5.0f} fps)")
    print(f"  baseline (per colour HSV + inRange + components):    {base:6.2f} ms/frame  ({1e3 / base:5.0f} fps)")
    print(f"  baseline with one shared HSV conversion:            {once:6.2f} ms/frame  ({1e3 / once:5.0f} fps)")
    print(f"  ratio baseline/detector: {base / ours:.2f}x   floor <= 3 ms: {'met' if ours <= 3 else 'NOT met'}")

    from playmates_sim import corpus

    rooms = [(f.image, f.tilt) for f in corpus.scene_corpus(camera, 5, per_cell=max(1, args.frames // 24))]
    leaky = templates.replace_colour(templates.colours["orange"].with_values(
        hue_min=6, hue_max=20, saturation_min=110, saturation_core=0))
    leaky_detector = BlobDetector(leaky, camera)
    wooden = [(f.image, f.tilt) for f in corpus.scene_corpus(camera, 6, tables=("oak", "walnut", "cherry"),
                                                             per_cell=max(1, args.frames // 12))]
    shares = []
    for image, tilt in wooden:
        leaky_detector.detect(image, tilt)
        shares.append(leaky_detector.coverage["orange"].fraction)
    for title, det, items, tmpl in (
            (f"corpus rooms ({len(rooms)} frames: 6 tables, 4 light levels, books, hands, JPEG), shipped templates",
             detector, rooms, templates),
            (f"wooden tables ({len(wooden)} frames), orange saturation >= 110: it takes {100 * np.median(shares):.0f}% "
             f"of a frame (median, up to {100 * max(shares):.0f}%)", leaky_detector, wooden, leaky)):
        ms = per_call_ms(lambda it, det=det: det.detect(it[0], it[1]), items)
        # The costliest frame's own cost: the best of 5 rounds on it (a shared machine only adds).
        worst = max(min(per_call_ms(lambda it, det=det: det.detect(it[0], it[1]), [it], rounds=1) for _ in range(5))
                    for it in items)
        b = per_call_ms(lambda it, tmpl=tmpl: baseline(it[0], tmpl), items)
        print(title)
        print(f"  detector: {ms:6.2f} ms/frame   baseline: {b:6.2f} ms/frame   ratio {b / ms:.2f}x   "
              f"floor <= 3 ms: {'met' if ms <= 3 else 'NOT met'}")
        print(f"  costliest frame: {worst:.2f} ms (best of 5 rounds on it; {'within' if worst <= 3 else 'over'} 3 ms)")

    poses = [CameraPose(0, 0, 0.01 * k, 0.45) for k in range(args.frames)]
    for cam in (camera, camera.scaled(320, 240)):
        r = Renderer(cam)
        ms = per_call_ms(lambda p, r=r: r.render(objects[:4], p, Lighting(1.0, 0.3), noise=4.0, rng=rng), poses)
        print(f"renderer {cam.width}x{cam.height}, playground (4 spheres), noise: {ms:6.2f} ms/frame "
              f"(2 robots at 15 fps need {2 * 15 * ms / 10:.0f}% of one core)")

    _mic, settings = load_audio_config()
    corpus = synth.make_corpus(np.random.default_rng(1), settings.sample_rate, 60.0, rattles=20, snr_db=5.0, spacing=2.5)
    pcm = synth.to_int16(corpus.audio)
    blocks = list(synth.chunks(pcm, settings.block_size))
    cpu = []
    latencies: list[float] = []
    for _ in range(3):
        det = SoundDetector(settings)
        latencies = []
        start = time.process_time()
        t = 0.0
        for block in blocks:
            t += len(block) / settings.sample_rate
            for ev in det.feed(block):
                latencies.append(t - ev.onset)
        cpu.append(time.process_time() - start)
    per_second = statistics.median(cpu) / corpus.duration
    print(f"sound detector, {settings.sample_rate} Hz, {settings.block_size}-sample blocks, 60 s with 20 rattles at +5 dB")
    print(f"  CPU: {per_second * 1e3:.2f} ms per second of audio ({1 / per_second:.0f}x real time)")
    if latencies:
        print(f"  latency onset -> event: median {statistics.median(latencies) * 1e3:.0f} ms, "
              f"max {max(latencies) * 1e3:.0f} ms ({len(latencies)} events; an event is reported when the "
              f"rattle has ended + {settings.hangover * 1e3:.0f} ms hangover)")


if __name__ == "__main__":
    main()
