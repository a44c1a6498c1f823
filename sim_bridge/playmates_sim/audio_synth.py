"""The virtual microphone's sounds: coin rattles, room noise, servo whine, claps, speech; a mixer.

Pure numpy/scipy (speech through the espeak-ng program). Every generator returns float32
samples in [-1, 1] at the requested sample rate; ``to_int16`` and ``chunks`` turn them into
what playmates_msgs/AudioChunk carries. The sound detector's tests and the
``playmates perception snr-curve`` command build corpora with ``make_corpus``.

API::

    from playmates_sim import audio_synth as synth
    rng = np.random.default_rng(0)
    rattle = synth.rattle(rng, 16000, level_dbfs=-20)          # one struck sound-maker
    rattle *= synth.distance_gain(0.35)                         # quieter further away (1/r)
    room = synth.room_noise(rng, 16000, 5.0, level_dbfs=-50)   # pink/brown background
    whine = synth.servo_whine(rng, 16000, 1.0, speed=3.0)      # AX-12 whine; pitch with speed
    clap = synth.clap(rng, 16000)
    knock = synth.knock(rng, 16000, knocks=3)                  # knuckles on a wooden table
    fan = synth.fan_noise(rng, 16000, 5.0, level_dbfs=-40)     # a desk fan / computer fan
    speech = synth.speech("hello Jimmy", 16000)                 # needs espeak-ng
    audio = synth.mix_at(room, rattle, at=1.0, sample_rate=16000)
    for block in synth.chunks(synth.to_int16(audio), 512): ...

Levels are RMS in dBFS (a full-scale sine is 0 dBFS, -3 dB below a full-scale square). The SNR
of ``mix_at_snr``/``make_corpus`` is broadband: the power of the rattle over its own span
against the mean power of the background, which is why detection still works below 0 dB (room
noise sits mostly below the coins' pitch band).
"""

from __future__ import annotations

import io
import math
import shutil
import subprocess
import wave
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import signal as sps

from playmates_sim import SimError

#: The coins' metallic partials (Hz): keep in step with hw/audio.yaml's detector band.
RATTLE_BAND = (2800.0, 6500.0)


def db_to_rms(level_dbfs: float) -> float:
    """RMS amplitude of a level in dBFS (full-scale sine = 0 dBFS)."""
    return 10 ** (level_dbfs / 20) / math.sqrt(2)


def rms_dbfs(x: np.ndarray) -> float:
    """The RMS level of samples in dBFS."""
    ms = float(np.mean(np.square(x, dtype=np.float64))) if len(x) else 0.0
    return 10 * math.log10(max(ms, 1e-20)) + 3.0103


def _set_level(x: np.ndarray, level_dbfs: float) -> np.ndarray:
    rms = math.sqrt(float(np.mean(np.square(x, dtype=np.float64)))) or 1.0
    return (x * (db_to_rms(level_dbfs) / rms)).astype(np.float32)


def distance_gain(distance: float, reference: float = 0.2) -> float:
    """Amplitude factor of a source at ``distance`` m relative to ``reference`` m (free field, 1/r)."""
    if distance <= 0:
        raise SimError(f"audio: distance must be > 0 m, got {distance!r}")
    return reference / max(distance, 0.02)


def rattle(rng: np.random.Generator, sample_rate: int, level_dbfs: float = -20.0,
           duration: float | None = None, band: tuple[float, float] = RATTLE_BAND) -> np.ndarray:
    """A coin rattle: a train of impacts, each a few decaying metallic partials in ``band``.

    The first impact is the strike; the coins then bounce with shrinking gaps and strength.
    The RMS over the whole rattle is ``level_dbfs``.
    """
    duration = float(rng.uniform(0.25, 0.7)) if duration is None else duration
    n = int(duration * sample_rate)
    out = np.zeros(n + int(0.05 * sample_rate), np.float64)
    t_imp, strength = 0.0, 1.0
    tail = np.arange(int(0.04 * sample_rate)) / sample_rate
    hi = min(band[1], 0.45 * sample_rate)
    while t_imp < duration:
        start = int(t_imp * sample_rate)
        impact = np.zeros(len(tail))
        for _ in range(int(rng.integers(3, 7))):
            f = rng.uniform(band[0], hi)
            tau = rng.uniform(0.003, 0.012)
            impact += rng.uniform(0.4, 1.0) * np.sin(2 * np.pi * f * tail + rng.uniform(0, 2 * np.pi)) * np.exp(-tail / tau)
        click = min(len(tail), int(0.001 * sample_rate) + 1)
        impact[:click] += rng.normal(0, 0.5, click)
        end = min(len(out), start + len(impact))
        out[start:end] += strength * rng.uniform(0.5, 1.0) * impact[:end - start]
        t_imp += rng.exponential(0.03) + 0.008
        strength = math.exp(-t_imp / (0.5 * duration + 1e-3))
    out = out[:n]
    return _set_level(out, level_dbfs)


def room_noise(rng: np.random.Generator, sample_rate: int, duration: float, level_dbfs: float = -50.0,
               brown: float = 0.5) -> np.ndarray:
    """Room background: pink noise plus a share ``brown`` of brown (1/f^2) rumble."""
    n = int(duration * sample_rate)
    white = rng.normal(0.0, 1.0, n)
    # Paul Kellet's economy pink filter: a 3-pole/3-zero fit of 1/f, good within 1 dB.
    b = [0.049922035, -0.095993537, 0.050612699, -0.004408786]
    a = [1.0, -2.494956002, 2.017265875, -0.522189400]
    pink = sps.lfilter(b, a, white)
    # Leaky integration makes brown noise without drifting off to DC.
    rumble = sps.lfilter([1.0], [1.0, -0.995], rng.normal(0.0, 1.0, n))
    pink /= np.std(pink) or 1.0
    rumble /= np.std(rumble) or 1.0
    return _set_level(pink + brown * rumble, level_dbfs)


def servo_whine(rng: np.random.Generator, sample_rate: int, duration: float, speed: float | Sequence[float] = 3.0,
                level_dbfs: float = -35.0, base_hz: float = 180.0, hz_per_rad_s: float = 120.0) -> np.ndarray:
    """Gear and motor whine of a moving AX-12: a tone whose pitch follows the joint speed.

    ``speed`` (rad/s) is a constant or a sequence interpolated over the duration. Harmonics
    fall off as 1/k^1.5 and a little noise rides on them, like a real gearbox.
    """
    n = int(duration * sample_rate)
    t = np.arange(n) / sample_rate
    sp = np.asarray(speed, np.float64)
    sp = np.full(n, float(sp)) if sp.ndim == 0 else np.interp(t, np.linspace(0, duration, len(sp)), sp)
    f0 = base_hz + hz_per_rad_s * np.abs(sp) + 3.0 * np.sin(2 * np.pi * 7 * t)
    phase = 2 * np.pi * np.cumsum(f0) / sample_rate
    out = np.zeros(n)
    for k in range(1, 12):
        if np.max(k * f0) >= 0.45 * sample_rate:
            break
        out += np.sin(k * phase + rng.uniform(0, 2 * np.pi)) / k ** 1.5
    out += 0.05 * rng.normal(0, 1, n)
    ramp = min(n // 2, int(0.03 * sample_rate))
    if ramp:
        env = np.ones(n)
        env[:ramp] = np.linspace(0, 1, ramp)
        env[-ramp:] = np.linspace(1, 0, ramp)
        out *= env
    return _set_level(out, level_dbfs)


def clap(rng: np.random.Generator, sample_rate: int, level_dbfs: float = -20.0) -> np.ndarray:
    """A hand clap: a broadband burst of a few ms and a short room tail."""
    n = int(0.12 * sample_rate)
    t = np.arange(n) / sample_rate
    env = np.exp(-t / 0.006) + 0.05 * np.exp(-t / 0.04)
    env[: int(0.001 * sample_rate)] *= np.linspace(0, 1, int(0.001 * sample_rate))
    burst = rng.normal(0, 1, n) * env
    sos = sps.butter(2, [400, min(6000, 0.45 * sample_rate)], btype="bandpass", fs=sample_rate, output="sos")
    out = sps.sosfilt(sos, burst)
    # Level is set on the loud 30 ms, as one would measure a clap.
    head = out[: int(0.03 * sample_rate)]
    gain = db_to_rms(level_dbfs) / (math.sqrt(float(np.mean(head ** 2))) or 1.0)
    return (out * gain).astype(np.float32)


def knock(rng: np.random.Generator, sample_rate: int, knocks: int = 3, level_dbfs: float = -20.0) -> np.ndarray:
    """Knuckles on a wooden table: ``knocks`` thuds 0.12-0.25 s apart, each a few damped wood modes
    (150-900 Hz) and a short click; ``level_dbfs`` is the RMS of the loudest 30 ms of a thud."""
    gap = [float(rng.uniform(0.12, 0.25)) for _ in range(max(knocks - 1, 0))]
    n = int((sum(gap) + 0.15) * sample_rate)
    out = np.zeros(n, np.float64)
    tail = np.arange(int(0.12 * sample_rate)) / sample_rate
    t = 0.0
    for k in range(knocks):
        thud = np.zeros(len(tail))
        for _ in range(int(rng.integers(3, 6))):
            f = rng.uniform(150, 900)
            thud += (rng.uniform(0.3, 1.0) * np.sin(2 * np.pi * f * tail + rng.uniform(0, 2 * np.pi))
                     * np.exp(-tail / rng.uniform(0.008, 0.04)))
        click = int(0.0006 * sample_rate) + 1
        thud[:click] += rng.normal(0, 0.6, click)
        start = int(t * sample_rate)
        end = min(n, start + len(thud))
        out[start:end] += rng.uniform(0.7, 1.0) * thud[: end - start]
        if k < len(gap):
            t += gap[k]
    head = out[: int(0.03 * sample_rate)]
    gain = db_to_rms(level_dbfs) / (math.sqrt(float(np.mean(head ** 2))) or 1.0)
    return (out * gain).astype(np.float32)


def fan_noise(rng: np.random.Generator, sample_rate: int, duration: float, level_dbfs: float = -40.0,
              blade_hz: float | None = None) -> np.ndarray:
    """A fan: broadband air noise falling off above ~1.5 kHz, a blade-pass hum with harmonics, slow wobble."""
    n = int(duration * sample_rate)
    t = np.arange(n) / sample_rate
    air = sps.sosfilt(sps.butter(1, 1500.0, btype="lowpass", fs=sample_rate, output="sos"), rng.normal(0, 1, n))
    air /= np.std(air) or 1.0
    f0 = float(rng.uniform(60, 160)) if blade_hz is None else blade_hz
    hum = sum(np.sin(2 * np.pi * k * f0 * t + rng.uniform(0, 2 * np.pi)) / k for k in range(1, 6))
    wobble = 1.0 + 0.1 * np.sin(2 * np.pi * rng.uniform(0.2, 1.0) * t)
    return _set_level((air + 0.3 * hum) * wobble, level_dbfs)


SENTENCES = (
    "Jimmy, look at the green ball.",
    "Now it is your turn to try.",
    "Did you hear that sound?",
    "Pick up the small pink one, please.",
    "The robot is pushing the ball very fast.",
    "Let us see which toy makes a noise.",
    "Good job, that was the right choice.",
    "Sixty six sausages sizzle in a saucepan.",
)


def speech(text: str, sample_rate: int, level_dbfs: float = -25.0, voice: str = "en", words_per_minute: int = 160,
           pitch: int = 50) -> np.ndarray:
    """Speech from espeak-ng, resampled to ``sample_rate``; raises SimError if espeak-ng is missing."""
    exe = shutil.which("espeak-ng")
    if exe is None:
        raise SimError("speech synthesis needs the espeak-ng program: install it with "
                       "`apt-get install espeak-ng` (scripts/bootstrap.sh does this when run as root)")
    proc = subprocess.run([exe, "--stdout", "-v", voice, "-s", str(words_per_minute), "-p", str(pitch), text],
                          capture_output=True, timeout=30, check=False)
    if proc.returncode != 0 or not proc.stdout:
        raise SimError(f"espeak-ng failed ({proc.returncode}): {proc.stderr.decode(errors='replace').strip()}")
    with wave.open(io.BytesIO(proc.stdout)) as wav:
        rate = wav.getframerate()
        raw = wav.readframes(wav.getnframes())
    # espeak-ng writes a streaming header whose frame count may be bogus; trust the bytes.
    x = np.frombuffer(raw[: len(raw) // 2 * 2], "<i2").astype(np.float64) / 32768.0
    g = math.gcd(rate, sample_rate)
    x = sps.resample_poly(x, sample_rate // g, rate // g)
    return _set_level(x, level_dbfs)


def mix_at(base: np.ndarray, sound: np.ndarray, at: float, sample_rate: int, gain: float = 1.0) -> np.ndarray:
    """Add ``sound`` into a copy of ``base`` starting at ``at`` seconds (cut at its end)."""
    out = np.array(base, np.float32, copy=True)
    start = int(round(at * sample_rate))
    if start >= len(out) or start + len(sound) <= 0:
        return out
    s0 = max(0, -start)
    end = min(len(out), start + len(sound))
    out[max(start, 0):end] += gain * sound[s0:s0 + end - max(start, 0)]
    return out


def snr_gain(sound: np.ndarray, noise: np.ndarray, snr_db: float) -> float:
    """The gain that puts ``sound`` (over its own span) ``snr_db`` above the power of ``noise``."""
    ps = float(np.mean(np.square(sound, dtype=np.float64)))
    pn = float(np.mean(np.square(noise, dtype=np.float64)))
    if ps <= 0 or pn <= 0:
        raise SimError("audio: cannot set an SNR against silence")
    return math.sqrt(pn / ps * 10 ** (snr_db / 10))


def mix_at_snr(noise: np.ndarray, sound: np.ndarray, snr_db: float, at: float, sample_rate: int) -> np.ndarray:
    """Add ``sound`` into ``noise`` at ``at`` s, scaled to ``snr_db`` (broadband, see the module note)."""
    return mix_at(noise, sound, at, sample_rate, snr_gain(sound, noise, snr_db))


def to_int16(x: np.ndarray) -> np.ndarray:
    """Float samples in [-1, 1] to int16 PCM, clipping what is louder than full scale."""
    return np.clip(np.round(np.asarray(x) * 32767.0), -32768, 32767).astype(np.int16)


def chunks(x: np.ndarray, block_size: int) -> Iterator[np.ndarray]:
    """Consecutive blocks of ``block_size`` samples (the last one may be shorter)."""
    if block_size <= 0:
        raise SimError(f"audio: block_size must be > 0, got {block_size!r}")
    for i in range(0, len(x), block_size):
        yield x[i:i + block_size]


@dataclass
class Corpus:
    """Audio with its ground truth: the rattles (onset, duration) and the distractors (kind, onset, duration)."""

    audio: np.ndarray
    sample_rate: int
    rattles: list[tuple[float, float]] = field(default_factory=list)
    distractors: list[tuple[str, float, float]] = field(default_factory=list)

    @property
    def duration(self) -> float:
        return len(self.audio) / self.sample_rate


def make_corpus(rng: np.random.Generator, sample_rate: int = 16000, duration: float = 30.0, rattles: int = 8,
                snr_db: float | None = 0.0, noise_dbfs: float = -50.0, distractors: Sequence[str] = (),
                distractor_snr_db: float = 10.0, spacing: float = 2.0) -> Corpus:
    """A stretch of room noise with ``rattles`` rattles at random times and distractor sounds.

    Every rattle is at ``snr_db`` (None: random loudness from -15 to +10 dB); distractors
    ("speech", "whine", "clap") are placed in the gaps at ``distractor_snr_db``. No two sounds
    start within ``spacing`` s of each other, so each detection is attributable.
    """
    noise = room_noise(rng, sample_rate, duration, noise_dbfs)
    audio = noise.copy()
    kinds = [("rattle", None)] * rattles + [(d, None) for d in distractors]
    slots = int((duration - 1.5) // spacing)
    if len(kinds) > slots:
        raise SimError(f"audio corpus: {len(kinds)} sounds do not fit in {duration} s at {spacing} s spacing")
    starts = np.sort(rng.choice(slots, size=len(kinds), replace=False)) * spacing + 0.5
    order = rng.permutation(len(kinds))
    corpus = Corpus(audio, sample_rate)
    for slot, k in zip(starts, order, strict=True):
        kind = kinds[k][0]
        at = float(slot + rng.uniform(0, 0.3 * spacing))
        if kind == "rattle":
            sound = rattle(rng, sample_rate)
            snr = float(rng.uniform(-15, 10)) if snr_db is None else snr_db
            corpus.rattles.append((at, len(sound) / sample_rate))
        else:
            if kind == "speech":
                sound = speech(str(rng.choice(SENTENCES)), sample_rate, voice=str(rng.choice(["en", "en-us", "en-gb"])),
                               pitch=int(rng.integers(30, 80)))
            elif kind == "whine":
                sound = servo_whine(rng, sample_rate, float(rng.uniform(0.5, 1.5)), speed=rng.uniform(0.5, 6.0, 4))
            elif kind == "clap":
                sound = clap(rng, sample_rate)
            else:
                raise SimError(f"audio corpus: unknown distractor {kind!r}; use speech, whine or clap")
            snr = distractor_snr_db
            sound = sound[: int((spacing - 0.2) * sample_rate)]
            corpus.distractors.append((kind, at, len(sound) / sample_rate))
        corpus.audio = mix_at(corpus.audio, sound, at, sample_rate, snr_gain(sound, noise, snr))
    corpus.rattles.sort()
    corpus.distractors.sort(key=lambda d: d[1])
    return corpus
