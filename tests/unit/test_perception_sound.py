"""The sound detector on generated corpora with known ground truth (playmates_sim.audio_synth)."""

from __future__ import annotations

import numpy as np
import pytest

from playmates.perception import PerceptionError
from playmates.perception.sound import SoundDetector, SoundSettings, load_audio_config, score
from playmates_sim import audio_synth as synth

MIC, SETTINGS = load_audio_config()
RATE, BLOCK = SETTINGS.sample_rate, SETTINGS.block_size


def run(audio: np.ndarray, settings: SoundSettings = SETTINGS, chunk: int = 512):
    detector = SoundDetector(settings)
    events = []
    for block in synth.chunks(synth.to_int16(audio), chunk):
        events += detector.feed(block)
    return events + detector.flush()


#: (SNR dB, least detection rate): the curve docs/perception.md plots, as a floor.
SWEEP = [(-10.0, 0.0), (0.0, 0.6), (5.0, 0.9), (10.0, 1.0), (20.0, 1.0)]


@pytest.mark.parametrize("snr, least_rate", SWEEP, ids=[f"{s:+.0f}dB" for s, _ in SWEEP])
def test_rattles_against_room_noise_across_snr(snr, least_rate):
    results = [score(run(c.audio), c.rattles, c.duration)
               for c in (synth.make_corpus(np.random.default_rng(seed), RATE, 30.0, rattles=8, snr_db=snr)
                         for seed in (1, 2))]
    rate = np.mean([r["rate"] for r in results])
    false_per_minute = np.mean([r["false_per_minute"] for r in results])
    assert rate >= least_rate, f"detection rate {rate:.2f} at {snr:+} dB"
    if snr <= -10:
        assert rate <= 0.3, "rattles far below the noise should mostly go unheard"
    assert false_per_minute <= 0.5
    if rate > 0:
        # Onset within one analysis block of the true strike.
        assert max(r["max_onset_error"] for r in results if r["detected"]) <= BLOCK / RATE


def test_louder_rattles_come_out_louder():
    rng = np.random.default_rng(4)
    noise = synth.room_noise(rng, RATE, 4.0, -50)
    levels = []
    for level in (-40.0, -30.0, -20.0):
        audio = synth.mix_at(noise, synth.rattle(np.random.default_rng(9), RATE, level), 1.0, RATE)
        (event,) = run(audio)
        assert SETTINGS.band_low <= event.pitch <= SETTINGS.band_high
        assert event.snr >= SETTINGS.threshold_db
        assert 0.2 <= event.duration <= 1.0
        levels.append(event.level)
    assert np.all(np.diff(levels) > 7), f"event levels {levels} should rise ~10 dB per step"


#: False alarms per minute allowed in a minute of back-to-back distractors (20 of them). Loud
#: speech (20 dB over the room) once gave a few (6 allowed here); since the strike and
#: tonality tests of issue 16 it gives none.
DISTRACTOR_BOUNDS = [("speech", 10.0, 0.0), ("speech", 20.0, 0.0), ("whine", 10.0, 0.0), ("whine", 20.0, 0.0),
                     ("clap", 10.0, 0.0), ("clap", 20.0, 0.0)]


@pytest.mark.parametrize("kind, level_snr, bound", DISTRACTOR_BOUNDS,
                         ids=[f"{k}{s:+.0f}dB" for k, s, _ in DISTRACTOR_BOUNDS])
def test_distractors_raise_few_false_alarms(kind, level_snr, bound):
    corpus = synth.make_corpus(np.random.default_rng(21), RATE, 60.0, rattles=0, distractors=[kind] * 20,
                               distractor_snr_db=level_snr, spacing=2.5)
    result = score(run(corpus.audio), [], corpus.duration)
    assert result["false_per_minute"] <= bound, f"{kind}: {result['false_alarms']:.0f} false alarms in a minute"


def test_rattles_heard_among_distractors():
    corpus = synth.make_corpus(np.random.default_rng(8), RATE, 60.0, rattles=10, snr_db=5.0,
                               distractors=["speech", "whine", "clap"] * 4, distractor_snr_db=10.0, spacing=2.2)
    result = score(run(corpus.audio), corpus.rattles, corpus.duration)
    assert result["rate"] >= 0.9
    assert result["false_per_minute"] <= 1.0


def test_rattle_during_servo_whine_is_heard():
    # The robot's own arm whines while it pokes the sound-maker; the rattle is about as loud
    # (a much louder whine hides it: docs/perception.md, "Known limits").
    for seed in range(3):
        rng = np.random.default_rng(seed)
        noise = synth.room_noise(rng, RATE, 4.0, -50)
        whine = synth.servo_whine(rng, RATE, 2.0, speed=[1.0, 6.0, 6.0, 1.0])
        audio = synth.mix_at(noise, whine, 0.8, RATE, synth.snr_gain(whine, noise, 10.0))
        audio = synth.mix_at_snr(audio, synth.rattle(rng, RATE), 10.0, 1.5, RATE)
        events = run(audio)
        assert len(events) == 1 and abs(events[0].onset - 1.5) <= BLOCK / RATE


def test_one_rattle_one_event_and_refractory():
    rng = np.random.default_rng(6)
    noise = synth.room_noise(rng, RATE, 5.0, -50)
    first = synth.rattle(rng, RATE, duration=0.5)
    audio = synth.mix_at_snr(noise, first, 10.0, 1.0, RATE)
    # A second strike 0.2 s after the first one ends falls in the refractory period...
    audio = synth.mix_at_snr(audio, synth.rattle(rng, RATE, duration=0.3), 10.0, 1.7, RATE)
    # ...one 1.5 s later does not.
    audio = synth.mix_at_snr(audio, synth.rattle(rng, RATE, duration=0.3), 10.0, 3.5, RATE)
    onsets = [round(e.onset, 1) for e in run(audio)]
    assert len(onsets) == 2 and abs(onsets[0] - 1.0) <= 0.05 and abs(onsets[1] - 3.5) <= 0.05


def test_chunk_size_and_stamps_do_not_change_the_answer():
    corpus = synth.make_corpus(np.random.default_rng(3), RATE, 20.0, rattles=5, snr_db=5.0)
    pcm = synth.to_int16(corpus.audio)
    baseline = run(corpus.audio)
    detector = SoundDetector(SETTINGS)
    stamped = []
    for i in range(0, len(pcm), 700):
        stamped += detector.feed(pcm[i:i + 700], stamp=100.0 + i / RATE)
    stamped += detector.flush()
    assert len(stamped) == len(baseline) == 5
    for a, b in zip(baseline, stamped, strict=True):
        assert abs((b.onset - 100.0) - a.onset) < 1e-6


def test_stereo_is_averaged():
    rng = np.random.default_rng(2)
    mono = synth.mix_at_snr(synth.room_noise(rng, RATE, 3.0, -50), synth.rattle(rng, RATE), 10.0, 1.0, RATE)
    stereo = np.repeat(synth.to_int16(mono), 2)
    detector = SoundDetector(SETTINGS)
    events = detector.feed(stereo, channels=2) + detector.flush()
    assert len(events) == 1


def test_run_time_threshold_change():
    rng = np.random.default_rng(7)
    audio = synth.mix_at_snr(synth.room_noise(rng, RATE, 3.0, -50), synth.rattle(rng, RATE), 5.0, 1.0, RATE)
    detector = SoundDetector(SETTINGS)
    detector.update(threshold_db=60.0)
    events = detector.feed(synth.to_int16(audio)) + detector.flush()
    assert events == []


@pytest.mark.parametrize("values, message", [
    ({"band_low": 9000.0, "band_high": 9500.0}, "half the sample rate"),
    ({"threshold_db": -1.0}, "threshold_db"),
    ({"block_size": 10}, "block_size"),
    ({"colour": 3}, "unknown setting"),
])
def test_bad_settings_are_named(values, message):
    with pytest.raises(PerceptionError, match=message):
        SETTINGS.with_values(**values)


def test_bad_audio_config_file(tmp_path):
    bad = tmp_path / "audio.yaml"
    bad.write_text("detector:\n  band: [3000]\n")
    with pytest.raises(PerceptionError, match=r"audio.yaml: detector.band must be \[low, high\]"):
        load_audio_config(bad)


# -- issue 16: rattles under speech and clipped at full scale; no new false alarms -----------------

from playmates.perception.evaluate import SoundTally  # noqa: E402
from playmates_sim import corpus  # noqa: E402


def heard(clip) -> list[float]:
    return [e.onset for e in run(clip.audio)]


@pytest.mark.parametrize("snr", [5.0, 10.0, 20.0])
def test_rattle_with_speech_under_it_is_heard(snr):
    # Speech running through the rattle; SNR against all of the background (room + speech) over
    # the rattle's span. Once missed: voiced speech dilutes the band fraction, and the event began
    # with the speech before it.
    rng = np.random.default_rng(160 + int(snr))
    tally = SoundTally()
    for _ in range(6):
        clip = corpus.rattle_clip(rng, RATE, "speech", snr)
        tally.add(heard(clip), clip.rattles, clip.duration)
    assert tally.rate >= 5 / 6 and tally.false_alarms == 0, (tally.detected, tally.false_alarms)


def test_rattle_clipped_at_full_scale_is_heard_with_its_onset():
    rng = np.random.default_rng(161)
    tally = SoundTally()
    for _ in range(8):
        clip = corpus.rattle_clip(rng, RATE, str(rng.choice(corpus.NOISES)), float("nan"), clipped=True)
        assert np.abs(clip.audio).max() > 1.4  # well over full scale: to_int16 clips it
        events = run(clip.audio)
        tally.add([e.onset for e in events], clip.rattles, clip.duration)
        if events:
            assert abs(events[0].onset - clip.rattles[0][0]) <= BLOCK / RATE
    assert tally.rate >= 7 / 8 and tally.false_alarms == 0


def test_a_hiss_just_before_a_rattle_does_not_move_its_onset():
    rng = np.random.default_rng(162)
    noise = synth.room_noise(rng, RATE, 4.0, -50)
    hiss = np.asarray(synth.sps.sosfilt(synth.sps.butter(4, [3000, 7000], btype="bandpass", fs=RATE, output="sos"),
                                        rng.normal(0, 1, int(0.4 * RATE))), np.float32)
    audio = synth.mix_at_snr(noise, hiss, 15.0, 1.0, RATE)  # an "s" that runs into the rattle
    audio = synth.mix_at_snr(audio, synth.rattle(rng, RATE, duration=0.4), 15.0, 1.38, RATE)
    events = run(audio)
    assert len(events) == 1 and abs(events[0].onset - 1.38) <= BLOCK / RATE


@pytest.mark.parametrize("kind", ["speech", "loud speech", "clipped speech", "clap", "knock", "servo", "fan"])
def test_no_false_alarms_on_what_is_not_a_rattle(kind):
    seconds = 45.0 if "speech" in kind else 20.0
    rng = np.random.default_rng(170 + corpus.NON_RATTLES.index(kind))
    clip = corpus.non_rattle_clip(rng, RATE, kind, seconds)
    assert clip.kind == kind and not clip.rattles
    assert heard(clip) == []


def test_candidates_say_which_test_they_failed():
    rng = np.random.default_rng(163)
    clip = corpus.non_rattle_clip(rng, RATE, "loud speech", 20.0)
    detector = SoundDetector(SETTINGS)
    detector.candidates = []
    for block in synth.chunks(synth.to_int16(clip.audio), BLOCK):
        detector.feed(block)
    detector.flush()
    reasons = {c.rejected for c in detector.candidates}
    assert detector.candidates and "" not in reasons
    assert reasons <= {"strikes", "duration", "peak_band_fraction", "impact_crest", "flatness"}


def test_new_settings_are_checked():
    with pytest.raises(PerceptionError, match="clip_level"):
        SETTINGS.with_values(clip_level=1.5)
    with pytest.raises(PerceptionError, match="min_impacts"):
        SETTINGS.with_values(min_impacts=-1)
    with pytest.raises(PerceptionError, match="impact_span"):
        SETTINGS.with_values(impact_span=0.001)
