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
    args = ["perception", "calibrate", "--colour", "pink", "--out", str(out)]
    for name, radius in (("large-pink", 30), ("small-pink", 14)):
        x, y = centres[name].split(",")
        args += ["--sample", f"{scene}:{x},{y},{radius}"]
    assert main(args) == 0
    report = capsys.readouterr().out
    assert "the template takes" in report and f"wrote {out}" in report
    data = yaml.safe_load(out.read_text())
    h0, h1 = data["colours"]["pink"]["hue"]
    assert 140 <= h0 <= 164 <= h1 <= 179
    assert set(data["colours"]) == {"pink", "blue", "green", "orange"}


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
