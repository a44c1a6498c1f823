"""The audio synthesiser: levels, spectra and corpora are what they claim to be."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

from playmates_sim import SimError
from playmates_sim import audio_synth as synth

RATE = 16000


def band_share(x, low, high):
    spec = np.abs(np.fft.rfft(x)) ** 2
    f = np.fft.rfftfreq(len(x), 1 / RATE)
    return spec[(f >= low) & (f <= high)].sum() / spec[f > 20].sum()


def test_rattle_level_and_pitch_band():
    x = synth.rattle(np.random.default_rng(0), RATE, level_dbfs=-20.0, duration=0.5)
    assert len(x) == RATE // 2 and x.dtype == np.float32
    assert abs(synth.rms_dbfs(x) + 20.0) < 0.1
    assert band_share(x, *synth.RATTLE_BAND) > 0.8


def test_room_noise_is_low_heavy():
    x = synth.room_noise(np.random.default_rng(0), RATE, 5.0, level_dbfs=-50.0)
    assert abs(synth.rms_dbfs(x) + 50.0) < 0.1
    assert band_share(x, 20, 1000) > 5 * band_share(x, 3000, 7000)


def test_servo_whine_pitch_follows_speed():
    rng = np.random.default_rng(0)
    peaks = []
    for speed in (1.0, 5.0):
        x = synth.servo_whine(rng, RATE, 1.0, speed=speed)
        f = np.fft.rfftfreq(len(x), 1 / RATE)
        peaks.append(f[np.argmax(np.abs(np.fft.rfft(x)))])
    assert peaks[0] == pytest.approx(180 + 120 * 1.0, abs=10)
    assert peaks[1] == pytest.approx(180 + 120 * 5.0, abs=10)


def test_clap_is_short():
    x = synth.clap(np.random.default_rng(0), RATE)
    energy = np.cumsum(x.astype(np.float64) ** 2)
    assert np.searchsorted(energy, 0.95 * energy[-1]) < 0.04 * RATE


def test_speech_from_espeak_ng():
    x = synth.speech("Did you hear that sound?", RATE, level_dbfs=-25.0)
    assert 0.8 * RATE < len(x) < 4 * RATE
    assert abs(synth.rms_dbfs(x) + 25.0) < 0.1
    assert band_share(x, 80, 2500) > 0.5  # voiced speech: most power below the coins' band


def test_speech_without_espeak_ng_says_what_to_install(monkeypatch, tmp_path):
    # A PATH with no espeak-ng on it: the real lookup fails.
    monkeypatch.setenv("PATH", str(tmp_path))
    assert shutil.which("espeak-ng") is None
    with pytest.raises(SimError, match="apt-get install espeak-ng"):
        synth.speech("hello", RATE)
    assert os.environ["PATH"] == str(tmp_path)


def test_mix_at_snr_sets_the_ratio():
    rng = np.random.default_rng(1)
    noise = synth.room_noise(rng, RATE, 3.0, -50)
    r = synth.rattle(rng, RATE, duration=0.4)
    mixed = synth.mix_at_snr(noise, r, 6.0, 1.0, RATE)
    added = mixed - noise
    span = added[RATE:RATE + len(r)]
    snr = 10 * np.log10(np.mean(span.astype(np.float64) ** 2) / np.mean(noise.astype(np.float64) ** 2))
    assert snr == pytest.approx(6.0, abs=0.05)


def test_int16_chunks_clip_and_cover_everything():
    x = np.array([0.0, 0.5, -0.5, 2.0, -2.0], np.float32)
    pcm = synth.to_int16(x)
    assert pcm.tolist() == [0, 16384, -16384, 32767, -32768]
    blocks = list(synth.chunks(np.arange(1000, dtype=np.int16), 512))
    assert [len(b) for b in blocks] == [512, 488]


def test_distance_gain_falls_as_one_over_r():
    assert synth.distance_gain(0.4) == pytest.approx(0.5 * synth.distance_gain(0.2))
    with pytest.raises(SimError):
        synth.distance_gain(0.0)


def test_corpus_ground_truth_is_where_the_sounds_are():
    c = synth.make_corpus(np.random.default_rng(2), RATE, 20.0, rattles=4, snr_db=10.0,
                          distractors=["clap", "whine"], spacing=2.0)
    assert len(c.rattles) == 4 and [d[0] for d in c.distractors].count("clap") == 1
    starts = sorted([on for on, _ in c.rattles] + [on for _, on, _ in c.distractors])
    assert np.all(np.diff(starts) >= 1.3)
    background = synth.rms_dbfs(c.audio[: int(0.4 * RATE)])
    for onset, duration in c.rattles:
        span = c.audio[int(onset * RATE): int((onset + duration) * RATE)]
        assert synth.rms_dbfs(span) > background + 5
    with pytest.raises(SimError, match="do not fit"):
        synth.make_corpus(np.random.default_rng(0), RATE, 5.0, rattles=10)
