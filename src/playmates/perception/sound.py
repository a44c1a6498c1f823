"""Pitch thresholding on the microphone: one event per coin rattle (Sect. 6.1).

The stream is cut into analysis blocks. Per block a Hann-windowed FFT gives the power in the
configured pitch band and above ``low_cut``. A block is *active* when its band level is
``threshold_db`` over an adaptive noise floor AND the band holds at least
``min_band_fraction`` of the power (the pitch test: speech, servo whine and room rumble put
their power below the band). Active blocks, with gaps shorter than ``hangover`` (coins bounce),
make an event once they span ``min_duration`` and hold sharp impacts: the band energy of the
event's loudest ``impact_window`` is ``min_impact_crest`` times the median over the event
(coins strike and bounce; the steady hiss of an "s" in speech, also in the band, does not),
and in at least one block the band holds ``min_peak_band_fraction`` of the power (the strike
of metal on metal is almost all in the band; a plosive or a clap spreads lower).
After an event ``refractory`` seconds pass before a new one can start. The floor follows quiet blocks: it drops at once and rises at most
``floor_rise`` dB/s, and it holds still during an event.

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
    min_duration: float = 0.09
    max_duration: float = 3.0
    hangover: float = 0.1
    refractory: float = 0.5
    floor_rise: float = 3.0
    min_level_dbfs: float = -75.0
    min_impact_crest: float = 8.0
    min_peak_band_fraction: float = 0.8
    impact_window: float = 0.004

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
        for name in ("min_band_fraction", "min_peak_band_fraction"):
            if not 0 <= getattr(self, name) <= 1:
                raise bad(name, "must be in 0..1")
        if not self.sample_rate * self.impact_window >= 8 or self.impact_window * 2 > self.block_seconds:
            raise bad("impact_window", f"must hold >= 8 samples and fit twice in a block ({self.block_seconds:.4f} s)")
        for name in ("threshold_db", "min_duration", "hangover", "refractory", "floor_rise", "min_impact_crest"):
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
        if name in ("sample_rate", "block_size"):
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
        y, self._zi = self._sosfilt(self._sos, x, zi=self._zi)
        m = (len(y) // self._sub) * self._sub
        sub = np.mean(np.square(y[:m]).reshape(-1, self._sub), axis=1)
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
        if ev is not None:
            if active:
                ev["end"] = t + dt
                ev["power"] += band_ms
                ev["blocks"] += 1
                ev["spectrum"] += spectrum
                ev["subs"].append(sub)
                ev["kept"] = len(ev["subs"])
                ev["fraction"] = max(ev["fraction"], fraction)
                if ev["end"] - ev["onset"] >= st.max_duration:
                    ended = self._finish()
            elif t - ev["end"] >= st.hangover:
                ended = self._finish()
            else:
                ev["subs"].append(sub)
            if self._event is not None:
                return ended
        elif active and t >= self._quiet_until:
            self._event = {"onset": t, "end": t + dt, "power": band_ms, "blocks": 1,
                           "spectrum": spectrum.copy(), "floor": self._floor, "subs": [sub], "kept": 1,
                           "fraction": fraction}
            return None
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
        duration = ev["end"] - ev["onset"]
        if duration < st.min_duration or ev["fraction"] < st.min_peak_band_fraction:
            return None
        subs = np.concatenate(ev["subs"][: ev["kept"]])
        median = float(np.median(subs))
        if (float(subs.max()) / median if median > 0 else math.inf) < st.min_impact_crest:
            return None
        self._quiet_until = ev["end"] + st.refractory
        level = 10 * math.log10(max(ev["power"] / ev["blocks"], 1e-20)) - _SINE_DB
        band_spec = np.where(self._band, ev["spectrum"], 0.0)
        pitch = float(self._freqs[int(np.argmax(band_spec))])
        return SoundEvent(ev["onset"], duration, pitch, level, level - ev["floor"])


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
