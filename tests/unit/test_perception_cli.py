"""``playmates perception``: the commands a user runs, end to end on files."""

from __future__ import annotations

import re

import cv2
import yaml

from playmates.cli import main


def test_render_then_detect_writes_a_debug_image(tmp_path, capsys):
    scene, debug = tmp_path / "scene.png", tmp_path / "out" / "debug.png"
    assert main(["perception", "render", "--out", str(scene), "--distractors", "--gradient", "0.4", "--noise", "4"]) == 0
    assert main(["perception", "detect", str(scene), "--debug-out", str(debug)]) == 0
    out = capsys.readouterr().out
    assert "4 blob(s)" in out
    for colour, size in (("pink", "large"), ("pink", "small"), ("green", "large"), ("green", "small")):
        assert any(line.split()[:2] == [colour, size] for line in out.splitlines())
    image = cv2.imread(str(debug))
    assert image is not None and image.shape == (480, 640, 3)


def test_detect_reports_a_missing_image(tmp_path, capsys):
    assert main(["perception", "detect", str(tmp_path / "none.png")]) == 1
    assert "none.png: missing or not an image" in capsys.readouterr().err


def test_calibrate_writes_a_colours_file(tmp_path, capsys):
    scene = tmp_path / "scene.png"
    main(["perception", "render", "--out", str(scene)])
    lines = capsys.readouterr().out.splitlines()
    centres = {}
    for ln in lines:
        m = re.match(r"(\S+)\s+centre\s+([\d.]+),\s*([\d.]+)", ln)
        if m:
            centres[m.group(1)] = f"{m.group(2)},{m.group(3)}"
    out = tmp_path / "colours.yaml"
    regions = ";".join(f"{centres[name]},{radius}" for name, radius in (("large-pink", 30), ("small-pink", 14)))
    # Both pinks of the frame are marked in one sample (issue 16: an unmarked pink counts against
    # the template, and a template that then gives false blobs is refused).
    assert main(["perception", "calibrate", "--colour", "pink", "--out", str(out), "--sample", f"{scene}:{regions}"]) == 0
    report = capsys.readouterr().out
    assert "the template takes" in report and f"wrote {out}" in report
    assert "0 false blob(s)" in report
    data = yaml.safe_load(out.read_text())
    h0, h1 = data["colours"]["pink"]["hue"]
    assert 140 <= h0 <= 164 <= h1 <= 179
    assert set(data["colours"]) == {"pink", "blue", "green", "orange"}
    assert data["detector"]["scale"] == 2 and data["white_balance"] == {"mode": "none"}


def test_calibrate_refuses_a_template_that_takes_the_background(tmp_path, capsys):
    scene = tmp_path / "scene.png"
    main(["perception", "render", "--out", str(scene)])
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("large-pink"))
    centre = ",".join(re.match(r"\S+\s+centre\s+([\d.]+),\s*([\d.]+)", line).groups())
    out = tmp_path / "colours.yaml"
    # Only one of the two pinks is marked: the other is background the template takes.
    args = ["perception", "calibrate", "--colour", "pink", "--out", str(out), "--sample", f"{scene}:{centre},30"]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "pink: the template still gives" in err and "false blob(s)" in err and "not written" in err
    assert not out.exists()
    assert main(args + ["--force"]) == 0 and out.exists()


def test_snr_curve_draws_the_plot(tmp_path, capsys):
    png, csv = tmp_path / "snr.png", tmp_path / "snr.csv"
    assert main(["perception", "snr-curve", "--out", str(png), "--snr=-10:10:10", "--trials", "1",
                 "--csv", str(csv)]) == 0
    rows = csv.read_text().splitlines()
    assert rows[0] == "snr_db,detection_rate,false_alarms_per_minute" and len(rows) == 4
    rates = [float(r.split(",")[1]) for r in rows[1:]]
    assert rates[0] < rates[-1] and rates[-1] >= 0.85
    assert cv2.imread(str(png)) is not None
    assert "speech at +20 dB" in capsys.readouterr().out


def test_bad_sweep_is_explained(tmp_path, capsys):
    assert main(["perception", "snr-curve", "--out", str(tmp_path / "x.png"), "--snr", "10:0:1"]) == 1
    assert "need step > 0 and stop >= start" in capsys.readouterr().err


def test_devices_lists_cameras_and_microphones(capsys):
    assert main(["perception", "devices"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("cameras: ") and "\nmicrophones: " in out


def test_check_says_which_template_lights_up_a_wooden_table(tmp_path, capsys):
    import numpy as np

    from playmates.perception.templates import load_templates, save_templates
    from playmates_sim import corpus
    from playmates_sim.render import Renderer

    frame = corpus.scene_frame(Renderer(__import__("playmates.perception.camera", fromlist=["x"]).load_camera()),
                               np.random.default_rng(3), "oak", 1.0, 0.7, "warm")
    image = tmp_path / "room.png"
    cv2.imwrite(str(image), frame.image)
    old = load_templates()
    old = old.replace_colour(old.colours["orange"].with_values(hue_min=6, hue_max=20, saturation_min=110,
                                                              saturation_core=0))
    colours = tmp_path / "old.yaml"
    save_templates(old, colours)
    overlay = tmp_path / "check.png"
    assert main(["perception", "check", str(image), "--colours", str(colours), "--neck-tilt", "0.7",
                 "--out", str(overlay)]) == 0
    out = capsys.readouterr().out
    orange = next(line for line in out.splitlines() if line.startswith("orange: takes"))
    assert float(orange.split()[2].rstrip("%")) > 30
    assert "warning: orange takes" in out and "--background" in out and "warning: pink" not in out
    assert cv2.imread(str(overlay)).shape == (480, 640, 3)
    # With the shipped templates the same frame is clean.
    assert main(["perception", "check", str(image), "--neck-tilt", "0.7", "--json"]) == 0
    import json

    reports = {r["colour"]: r for r in json.loads(capsys.readouterr().out)}
    assert reports["orange"]["share"] < 0.02 and not reports["orange"]["warnings"]


def test_evaluate_prints_precision_recall_and_sound(tmp_path, capsys):
    plot, data = tmp_path / "ev.png", tmp_path / "ev.json"
    assert main(["perception", "evaluate", "--tables", "oak", "--lights", "0.5,1.3", "--frames-per-cell", "1",
                 "--rattles-per-cell", "1", "--speech-minutes", "0.2", "--other-minutes", "0.1",
                 "--plot", str(plot), "--json", str(data)]) == 0
    out = capsys.readouterr().out
    assert "blobs, shipped templates" in out and "blobs, calibrated templates" in out
    assert "false positives on tables, books, cardboard, hands and the room: 0" in out
    assert "rattle/clipped" in out and "all, >= 5 dB" in out and "loud speech" in out
    import json

    result = json.loads(data.read_text())
    assert result["blobs_calibrated"]["table"]["all"]["frames"] == 2
    assert cv2.imread(str(plot)) is not None
    assert main(["perception", "evaluate", "--tables", "marble"]) == 1
    assert "unknown table(s) marble" in capsys.readouterr().err
