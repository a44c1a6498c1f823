"""Pitch thresholding on the microphone: one event per coin rattle (Sect. 6.1).

The stream is cut into analysis blocks. Per block a Hann-windowed FFT gives the power in the
configured pitch band and above ``low_cut``. A block is *active* when its band level is
``threshold_db`` over an adaptive noise floor AND the band holds at least
``min_band_fraction`` of the power (the pitch test: speech, servo whine and room rumble put
their power below the band). Active blocks, with gaps shorter than ``hangover`` (coins bounce),
make a candidate. The coins *strike*: a strike is a 4 ms band energy (``impact_window``, a
band-pass run along the stream) ``impact_rise`` times over its least in the ``impact_span``
before. A candidate whose first strike comes more than ``hangover`` after its first block was
started by something else (an "s" of speech that ran into the rattle): it starts at that
strike's block instead. It becomes an event when it has ``min_impacts`` strikes, spans
``min_duration``, holds ``min_peak_band_fraction`` of a block's power in the band (metal on
metal; a plosive or a clap spreads lower), its loudest 4 ms are ``min_impact_crest`` times its
median (the steady hiss of an "s" is not), and it is *tonal*: the median spectral flatness of
its blocks in the band (0.56 for noise, a hiss; far less for ringing partials) is at most
``max_flatness``, plus ``flatness_slope`` per unit of peak band fraction above 0.9, plus
``flatness_per_decade`` per decade of crest above ``min_impact_crest``. Samples at or over
``clip_level`` are clipped: how long a stretch stays clipped gives the amplitude it lost
(A = L / cos(c pi / 2) for a share c clipped at level L), which restores the strikes of a
rattle too loud for the microphone; an event with clipped samples must be tonal to
``clipped_flatness`` instead, with no credit for its (estimated) crest, because shouting clips
too. After an event ``refractory`` seconds pass before a new one can start. The floor follows
quiet blocks: it drops at once and rises at most ``floor_rise`` dB/s, and it holds still during
an event. ``SoundDetector.candidates`` (set it to a list) records every candidate and the test
it failed.

Events are reported when they end (so the duration is known): the latency is the event's
length plus ``hangover`` plus up to one block.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from playmates.perception import PerceptionError, hw_path

#: 10*log10 of the mean square of a full-scale sine: levels are dBFS re a full-scale sine.
_SINE_DB = 10 * math.log10(0.5)


@dataclass(frozen=True)
class SoundSettings:
    """The detector's thresholds (hw/audio.yaml ``detector:``); every field is a node parameter."""

    sample_rate: int = 16000
    block_size: int = 512
    band_low: float = 2500.0
    band_high: float = 7000.0
    threshold_db: float = 10.0
    min_band_fraction: float = 0.4
    low_cut: float = 150.0
    min_duration: float = 0.06
    max_duration: float = 3.0
    hangover: float = 0.1
    refractory: float = 0.6
    floor_rise: float = 3.0
    min_level_dbfs: float = -75.0
    min_impact_crest: float = 10.0
    min_peak_band_fraction: float = 0.8
    impact_window: float = 0.004
    min_impacts: int = 1
    impact_rise: float = 8.0
    impact_span: float = 0.02
    max_flatness: float = 0.22
    flatness_slope: float = 1.0
    flatness_per_decade: float = 0.12
    clipped_flatness: float = 0.2
    clip_level: float = 0.98

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> PerceptionError:
            return PerceptionError(f"sound detector: {name}={getattr(self, name)!r} {why}")

        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise bad(f.name, "must be a finite number")
        if not isinstance(self.sample_rate, int) or self.sample_rate < 4000:
            raise bad("sample_rate", "must be an integer >= 4000 Hz")
        if not isinstance(self.block_size, int) or not 64 <= self.block_size <= 16384:
            raise bad("block_size", "must be an integer in 64..16384 samples")
        nyquist = self.sample_rate / 2
        if not 0 < self.band_low < self.band_high <= nyquist:
            raise PerceptionError(f"sound detector: band {self.band_low}..{self.band_high} Hz must satisfy "
                                  f"0 < low < high <= {nyquist} Hz (half the sample rate)")
        if not 0 <= self.low_cut < self.band_low:
            raise bad("low_cut", f"must be in 0..band_low ({self.band_low} Hz)")
        for name in ("min_band_fraction", "min_peak_band_fraction", "max_flatness", "clipped_flatness"):
            if not 0 <= getattr(self, name) <= 1:
                raise bad(name, "must be in 0..1")
        if not 0 < self.clip_level <= 1:
            raise bad("clip_level", "must be in (0, 1] (a share of full scale)")
        if isinstance(self.min_impacts, bool) or not isinstance(self.min_impacts, int) or self.min_impacts < 0:
            raise bad("min_impacts", "must be an integer >= 0")
        if not self.impact_rise >= 1:
            raise bad("impact_rise", "must be >= 1")
        if not self.impact_span >= self.impact_window:
            raise bad("impact_span", f"must be at least impact_window ({self.impact_window} s)")
        if not self.sample_rate * self.impact_window >= 8 or self.impact_window * 2 > self.block_seconds:
            raise bad("impact_window", f"must hold >= 8 samples and fit twice in a block ({self.block_seconds:.4f} s)")
        for name in ("threshold_db", "min_duration", "hangover", "refractory", "floor_rise", "min_impact_crest",
                     "flatness_slope", "flatness_per_decade"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise bad(name, "must be a finite number >= 0")
        if not self.max_duration > self.min_duration:
            raise bad("max_duration", f"must be above min_duration ({self.min_duration} s)")

    @property
    def block_seconds(self) -> float:
        return self.block_size / self.sample_rate

    def with_values(self, **values: Any) -> SoundSettings:
        """A validated copy with some fields changed."""
        unknown = set(values) - {f.name for f in fields(self)}
        if unknown:
            raise PerceptionError(f"sound detector: unknown setting(s) {sorted(unknown)}")
        return replace(self, **values)


def settings_from_mapping(data: Mapping[str, Any], sample_rate: int = 16000, path: Path | str = "<audio>") -> SoundSettings:
    """Build settings from a ``detector:`` mapping of hw/audio.yaml."""
    values = dict(data)
    band = values.pop("band", None)
    if band is not None:
        if not (isinstance(band, (list, tuple)) and len(band) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in band)):
            raise PerceptionError(f"{path}: detector.band must be [low, high] in Hz, got {band!r}")
        values["band_low"], values["band_high"] = float(band[0]), float(band[1])
    known = {f.name for f in fields(SoundSettings)}
    unknown = set(values) - known
    if unknown:
        raise PerceptionError(f"{path}: unknown detector setting(s) {sorted(unknown)}; known: {sorted(known)}")
    values.setdefault("sample_rate", sample_rate)
    for name, value in values.items():
        if name in ("sample_rate", "block_size", "min_impacts"):
            if isinstance(value, bool) or not isinstance(value, int):
                raise PerceptionError(f"{path}: detector.{name} must be an integer, got {value!r}")
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            raise PerceptionError(f"{path}: detector.{name} must be a number, got {value!r}")
        else:
            values[name] = float(value)
    try:
        return SoundSettings(**values)
    except PerceptionError as exc:
        raise PerceptionError(f"{path}: {exc}") from None


#: The sections of an audio settings file and the keys of its microphone section.
AUDIO_SECTIONS = ("microphone", "detector")
MICROPHONE_KEYS = ("device", "sample_rate", "channels", "block_size")


def load_audio_config(path: Path | str | None = None, *, detector_required: bool = True
                      ) -> tuple[dict[str, Any], SoundSettings]:
    """Read hw/audio.yaml: the microphone section (a dict) and the detector settings.

    A file without a ``detector:`` section is refused (PerceptionError naming the file), not
    read as the built-in defaults: a detector tuned for other coins or another microphone would
    otherwise run on values nobody chose. ``detector: {}`` asks for the defaults explicitly.
    ``detector_required=False`` (the microphone, which needs only its own section) allows it.
    """
    path = Path(path) if path is not None else hw_path("audio.yaml")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except FileNotFoundError:
        raise PerceptionError(f"{path}: audio settings file not found (the source tree has hw/audio.yaml)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise PerceptionError(f"{path}: cannot be read ({exc})") from None
    except yaml.YAMLError as exc:
        raise PerceptionError(f"{path}: not valid YAML ({exc})") from None
    if not isinstance(data, Mapping):
        raise PerceptionError(f"{path}: expected a mapping with microphone: and detector:")
    unknown = sorted(str(k) for k in data if k not in AUDIO_SECTIONS)
    if unknown:
        raise PerceptionError(f"{path}: unknown section(s) {', '.join(unknown)}; an audio settings file has "
                              f"{' and '.join(AUDIO_SECTIONS)}")
    mic = data.get("microphone") or {}
    if not isinstance(mic, Mapping):
        raise PerceptionError(f"{path}: microphone: must be a mapping of {', '.join(MICROPHONE_KEYS)}")
    unknown = sorted(str(k) for k in mic if k not in MICROPHONE_KEYS)
    if unknown:
        raise PerceptionError(f"{path}: unknown microphone setting(s) {', '.join(unknown)}; known: "
                              f"{', '.join(MICROPHONE_KEYS)}")
    for key, low in (("sample_rate", 4000), ("channels", 1), ("block_size", 16)):
        value = mic.get(key, low)
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise PerceptionError(f"{path}: microphone.{key} must be a whole number >= {low}, got {value!r}")
    device = mic.get("device", "")
    if isinstance(device, bool) or not isinstance(device, (str, int)):
        raise PerceptionError(f"{path}: microphone.device must be a device name or index, got {device!r}")
    detector = data.get("detector")
    if detector is None:
        if detector_required:
            raise PerceptionError(
                f"{path}: no detector: section, so the sound detector's thresholds are unset; copy the "
                f"detector: section of hw/audio.yaml into it (or write 'detector: {{}}' for the built-in defaults)")
        detector = {}
    if not isinstance(detector, Mapping):
        raise PerceptionError(f"{path}: detector: must be a mapping of settings, got {detector!r}")
    rate = mic.get("sample_rate", 16000)
    return dict(mic), settings_from_mapping(detector, rate, path)


@dataclass(frozen=True)
class SoundEvent:
    """A detected sound: onset in stream seconds, duration (s), dominant pitch (Hz), level (dBFS), snr (dB)."""

    onset: float
    duration: float
    pitch: float
    level: float
    snr: float


@dataclass(frozen=True)
class Candidate:
    """A stretch of active blocks the detector weighed (``SoundDetector.candidates``), from its first strike."""

    onset: float
    duration: float
    peak_fraction: float  # most of a block's power in the band
    crest: float  # loudest 4 ms of band energy over the median
    flatness: float  # median spectral flatness in the band over its blocks
    strikes: int
    loud_flatness: float = math.nan  # spectral flatness in the band of its loudest block
    clipped: bool = False  # some of its samples reached clip_level
    rejected: str = ""  # the test it failed ("" = an event)


@dataclass(frozen=True)
class BlockFeatures:
    """What the detector measured in one block (for plots and tuning)."""

    time: float
    level: float  # dBFS in the band
    floor: float  # dBFS
    band_fraction: float
    crest: float
    active: bool


class SoundDetector:
    """Feed it audio blocks of any length; it returns the events that ended."""

    def __init__(self, settings: SoundSettings | None = None) -> None:
        self.settings = settings or SoundSettings()
        self.trace: list[BlockFeatures] | None = None  # set to [] to record per-block features
        self.candidates: list[Candidate] | None = None  # set to [] to record what was weighed and why
        self._prepare()
        self.reset()

    def _prepare(self) -> None:
        st = self.settings
        self._window = np.hanning(st.block_size).astype(np.float64)
        # Parseval for a windowed one-sided spectrum: mean square = 2 * sum|X|^2 / (N * sum w^2).
        self._norm = 2.0 / (st.block_size * float(np.sum(self._window ** 2)))
        freqs = np.fft.rfftfreq(st.block_size, 1.0 / st.sample_rate)
        self._freqs = freqs
        self._band = (freqs >= st.band_low) & (freqs <= st.band_high)
        self._above = freqs >= st.low_cut
        from scipy import signal as sps

        # The impact test needs the band's time course inside a block, which the FFT does not
        # give; a 4th-order Butterworth band-pass run along the stream does, cheaply.
        self._sos = sps.butter(4, [st.band_low, min(st.band_high, 0.49 * st.sample_rate)], btype="bandpass",
                               fs=st.sample_rate, output="sos")
        self._sosfilt = sps.sosfilt
        self._zi = np.zeros((self._sos.shape[0], 2))
        self._sub = max(8, int(round(st.impact_window * st.sample_rate)))

    def reset(self) -> None:
        """Forget the stream: buffer, time base, noise floor and any open event."""
        self._buf = np.zeros(0, np.float64)
        self._buf_t0: float | None = None
        self._floor: float | None = None
        self._event: dict[str, Any] | None = None
        self._last_sub: np.ndarray | None = None
        self._quiet_until = -math.inf
        if hasattr(self, "_zi"):
            self._zi[:] = 0.0

    def update(self, **values: Any) -> None:
        """Change settings while running (validated); a new block size or rate restarts the stream."""
        new = self.settings.with_values(**values)
        restart = (new.block_size, new.sample_rate) != (self.settings.block_size, self.settings.sample_rate)
        self.settings = new
        self._prepare()
        if restart:
            self.reset()

    @property
    def noise_floor(self) -> float | None:
        """The current noise floor in dBFS (None before the first block)."""
        return self._floor

    def feed(self, samples: np.ndarray, stamp: float | None = None, channels: int = 1) -> list[SoundEvent]:
        """Analyse more samples (int16 PCM or float in [-1, 1]); ``stamp`` is the first sample's time (s).

        Without stamps, time counts from 0 at the first sample. Multi-channel input is
        interleaved and averaged to mono. Returns the events that ended within these samples.
        """
        x = np.asarray(samples)
        if x.ndim != 1:
            raise PerceptionError(f"sound detector: expected a 1-D array of samples, got shape {x.shape}")
        if np.issubdtype(x.dtype, np.integer):
            x = x.astype(np.float64) / 32768.0
        else:
            x = x.astype(np.float64)
        if channels > 1:
            if len(x) % channels:
                raise PerceptionError(f"sound detector: {len(x)} samples is not a whole number of {channels}-channel frames")
            x = x.reshape(-1, channels).mean(axis=1)
        rate = self.settings.sample_rate
        if stamp is not None:
            predicted = None if self._buf_t0 is None else self._buf_t0 + len(self._buf) / rate
            if predicted is None or abs(stamp - predicted) > self.settings.block_seconds:
                # First data or a gap/jump in the stream: re-anchor; samples left over from
                # before the gap are not contiguous with these and are dropped.
                self._buf = np.zeros(0, np.float64)
                self._buf_t0 = stamp
        elif self._buf_t0 is None:
            self._buf_t0 = 0.0
        self._buf = np.concatenate((self._buf, x)) if len(self._buf) else x
        events: list[SoundEvent] = []
        n = self.settings.block_size
        blocks = len(self._buf) // n
        for i in range(blocks):
            event = self._block(self._buf[i * n:(i + 1) * n], self._buf_t0 + i * n / rate)
            if event is not None:
                events.append(event)
        if blocks:
            self._buf = self._buf[blocks * n:]
            self._buf_t0 += blocks * n / rate
        return events

    def flush(self) -> list[SoundEvent]:
        """End of stream: report an event still open (if long enough)."""
        if self._event is None:
            return []
        event = self._finish()
        return [event] if event else []

    # -- per block ----------------------------------------------------------------------------
    def _block(self, x: np.ndarray, t: float) -> SoundEvent | None:
        st = self.settings
        spectrum = np.abs(np.fft.rfft(x * self._window)) ** 2
        band_ms = float(spectrum[self._band].sum()) * self._norm
        above_ms = float(spectrum[self._above].sum()) * self._norm
        level = 10 * math.log10(max(band_ms, 1e-20)) - _SINE_DB
        fraction = band_ms / above_ms if above_ms > 0 else 0.0
        band = spectrum[self._band]
        # Spectral flatness in the band (geometric over arithmetic mean): about 0.56 for a hiss
        # (an "s"), far less for the ringing partials of struck metal.
        flatness = float(np.exp(np.mean(np.log(band + 1e-30))) / (np.mean(band) + 1e-30))
        y, self._zi = self._sosfilt(self._sos, x, zi=self._zi)
        m = (len(y) // self._sub) * self._sub
        sub = np.mean(np.square(y[:m]).reshape(-1, self._sub), axis=1)
        clipped = np.abs(x[:m]) >= st.clip_level
        if clipped.any():
            # A clipped stretch has lost its peaks, and with them its energy; how long a sine
            # stays clipped tells its amplitude: clipped share c of a sine of amplitude A at level
            # L means A = L / cos(c * pi / 2). That restores the strikes of a rattle too loud for
            # the microphone.
            share = clipped.reshape(-1, self._sub).mean(axis=1)
            amplitude = st.clip_level / np.cos(0.5 * math.pi * np.minimum(share, 0.98))
            sub = np.where(share > 0, np.maximum(sub, 0.5 * amplitude ** 2), sub)
        median = float(np.median(sub))
        crest = float(sub.max()) / median if median > 0 else 0.0
        if self._floor is None:
            self._floor = level
        active = (level - self._floor >= st.threshold_db and fraction >= st.min_band_fraction
                  and level >= st.min_level_dbfs)
        if self.trace is not None:
            self.trace.append(BlockFeatures(t, level, self._floor, fraction, crest, active))
        dt = st.block_seconds
        ended: SoundEvent | None = None
        ev = self._event
        block = (t, band_ms, spectrum, sub, fraction, flatness, bool(clipped.any()))
        if ev is not None:
            ev["blocks"].append(block)
            if active:
                ev["end"] = t + dt
                ev["kept"] = len(ev["blocks"])
                if ev["end"] - ev["onset"] >= st.max_duration:
                    ended = self._finish()
            elif t - ev["end"] >= st.hangover:
                ended = self._finish()
            if self._event is not None:
                self._last_sub = sub
                return ended
        elif active and t >= self._quiet_until:
            self._event = {"onset": t, "end": t + dt, "floor": self._floor, "blocks": [block], "kept": 1,
                           "before": self._last_sub}
            self._last_sub = sub
            return None
        self._last_sub = sub
        if not active:
            # Only quiet blocks teach the floor; it falls at once and climbs slowly.
            if level < self._floor:
                self._floor = level
            else:
                self._floor = min(level, self._floor + st.floor_rise * dt)
        return ended

    def _finish(self) -> SoundEvent | None:
        st = self.settings
        ev, self._event = self._event, None
        assert ev is not None
        blocks = ev["blocks"][: ev["kept"]]
        per = len(blocks[0][3])
        before = ev["before"] if ev["before"] is not None else np.zeros(0)
        subs = np.concatenate([before] + [b[3] for b in blocks])
        strikes = self._strikes(subs) - len(before)
        strikes = strikes[strikes >= 0]
        # An event whose first strike comes well after its first active block was started by
        # something else (speech, a hiss) that ran into the rattle: it starts at the block of
        # that strike instead.
        b0 = int(strikes[0]) // per if len(strikes) else 0
        if b0 * st.block_seconds < st.hangover:
            b0 = 0
        blocks = blocks[b0:]
        subs = subs[len(before) + b0 * per:]
        strikes = strikes[strikes >= b0 * per]
        onset = blocks[0][0]
        median = float(np.median(subs))
        loudest = max(blocks, key=lambda b: b[1])
        cand = Candidate(onset, ev["end"] - onset, max(b[4] for b in blocks),
                         float(subs.max()) / median if median > 0 else math.inf,
                         float(np.median([b[5] for b in blocks])), len(strikes), loudest[5],
                         any(b[6] for b in blocks))
        cand = replace(cand, rejected=self._gate(cand))
        if self.candidates is not None:
            self.candidates.append(cand)
        if cand.rejected:
            return None
        self._quiet_until = ev["end"] + st.refractory
        level = 10 * math.log10(max(float(np.mean([b[1] for b in blocks])), 1e-20)) - _SINE_DB
        band_spec = np.where(self._band, np.sum([b[2] for b in blocks], axis=0), 0.0)
        pitch = float(self._freqs[int(np.argmax(band_spec))])
        return SoundEvent(onset, cand.duration, pitch, level, level - ev["floor"])

    def _gate(self, c: Candidate) -> str:
        """The first test a candidate fails, or ""."""
        st = self.settings
        if c.strikes < st.min_impacts:
            return "strikes"
        if c.duration < st.min_duration:
            return "duration"
        if c.peak_fraction < st.min_peak_band_fraction:
            return "peak_band_fraction"
        if c.crest < st.min_impact_crest:
            return "impact_crest"
        # Ringing metal is tonal; the more of its power lies in the band, and the sharper its
        # strikes, the less that must show (a dense rattle of many coins rings at many pitches).
        # A clipped event's crest is an estimate, so it buys nothing there.
        allowed = (st.clipped_flatness if c.clipped else st.max_flatness) + st.flatness_slope * (c.peak_fraction - 0.9)
        if not c.clipped and st.min_impact_crest > 0 and c.crest > st.min_impact_crest:
            allowed += st.flatness_per_decade * math.log10(c.crest / st.min_impact_crest)
        if c.flatness > allowed:
            return "flatness"
        return ""

    def _strikes(self, subs: np.ndarray) -> np.ndarray:
        """Where the coins strike: indices of 4 ms band energies that rise ``impact_rise`` times
        over their least in the ``impact_span`` before, are a local peak, reach 5 % of the
        loudest, and come at least 3 sub-blocks after the last strike."""
        st = self.settings
        look = max(1, int(round(st.impact_span / st.impact_window)))
        if len(subs) <= look:
            return np.zeros(0, np.int64)
        from numpy.lib.stride_tricks import sliding_window_view

        before = sliding_window_view(subs[:-1], look).min(axis=1)  # before[i] = least of subs[i .. i+look-1]
        cand = subs[look:]
        nxt = np.append(subs[look + 1:], 0.0)
        hits = np.nonzero((cand >= st.impact_rise * np.maximum(before, 1e-30)) & (cand >= 0.05 * subs.max())
                          & (cand >= nxt))[0] + look
        # A rise takes a sub-block or two: the strike itself is where the energy leaves the floor.
        out, last = [], -10
        for i in hits:
            if i - last >= 3:
                j = i
                while j > 0 and subs[j - 1] >= st.impact_rise * before[max(i - look, 0)] and i - j < 2:
                    j -= 1
                out.append(j)
                last = i
        return np.asarray(out, np.int64)


def score(detected: list[SoundEvent], truth: list[tuple[float, float]], duration: float,
          tolerance: float = 0.15) -> dict[str, float]:
    """Match detections to true sounds (onset, duration): detection rate, false alarms per minute, onset errors.

    A detection matches a true sound when its onset falls within the sound's span widened by
    ``tolerance`` s on both sides; each sound matches at most one detection.
    """
    used = set()
    hits, errors = 0, []
    for onset, length in truth:
        for k, ev in enumerate(detected):
            if k not in used and onset - tolerance <= ev.onset <= onset + length + tolerance:
                used.add(k)
                hits += 1
                errors.append(ev.onset - onset)
                break
    false = len(detected) - len(used)
    return {
        "sounds": float(len(truth)),
        "detected": float(hits),
        "rate": hits / len(truth) if truth else math.nan,
        "false_alarms": float(false),
        "false_per_minute": false / (duration / 60.0) if duration > 0 else math.nan,
        "max_onset_error": float(max(np.abs(errors))) if errors else math.nan,
    }
