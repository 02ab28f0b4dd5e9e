"""The linear envelope of a surface EMG: the field's standard processing, one function.

offset removal -> band-pass -> full-wave rectification -> low-pass -> normalisation -> resampling.

- Band-pass 20-450 Hz, Butterworth, applied forward and backward (`scipy.signal.sosfiltfilt`: zero lag, the
  gain squared). SENIAM (Hermens et al. 2000, J Electromyogr Kinesiol 10:361) and De Luca et al. (2010,
  J Biomech 43:1573) put the surface EMG's power in 20-500 Hz and movement artefact and cable motion below
  ~20 Hz; the upper edge is clipped to `nyquist_fraction` of the Nyquist frequency for slower recordings.
  Mains hum at 50/60 Hz lies inside the band and passes (no notch here).
- Low-pass 6 Hz, Butterworth, zero lag: Winter's linear envelope (Biomechanics and Motor Control of Human
  Movement, 4th ed. 2009, ch. 10: a 3-10 Hz low-pass of the rectified EMG); 6 Hz keeps the bandwidth of the
  muscle's force response to its excitation (twitch contraction times of 30-100 ms) and of arm movements like
  the box lift, and is the cut-off the kinematics' own smoothing is usually set near. Zero lag matters here:
  a causal filter would delay the envelope by tens of ms, which is the size of the timing being compared.
- Normalised to the trial's peak (at the analog rate), or to a given reference (e.g. an MVC envelope peak) in
  the signal's units.
- Resampled by linear interpolation at the kinematics' times *after* the low-pass: the envelope is then
  band-limited to a few Hz, far below a 100 Hz grid's 50 Hz Nyquist, so sampling it there aliases nothing;
  decimating the rectified signal (broadband up to the analog Nyquist) first would fold its high-frequency
  power onto the envelope.

Every parameter is a field of `EnvelopeSettings`, the one place with the defaults; `linear_envelope` takes
them as keyword arguments, so a config section can be passed as `**section`.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np
import pandas as pd
from scipy.signal import butter, sosfiltfilt


def settings_from_kwargs(cls, kwargs: dict, what: str):
    """A settings dataclass from keyword arguments (a config section); an unknown key is an error naming the known
    ones."""
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(kwargs) - known)
    if unknown:
        raise TypeError(f"unknown {what} setting(s) {unknown}; known: {sorted(known)}")
    return cls(**kwargs)


@dataclass(frozen=True)
class EnvelopeSettings:
    band_low_hz: float = 20.0        # band-pass lower edge (movement artefact below)
    band_high_hz: float = 450.0      # band-pass upper edge, clipped to nyquist_fraction * rate / 2
    band_order: int = 4              # Butterworth order of each edge (scipy `butter(N, [lo, hi], "band")`)
    lowpass_hz: float = 6.0          # linear-envelope cut-off (Winter 2009)
    lowpass_order: int = 4           # Butterworth order of the low-pass
    nyquist_fraction: float = 0.95   # the band's upper edge may not exceed this fraction of Nyquist
    reference: float | None = None   # normalise by this (signal units); None: the trial's envelope peak

    def __post_init__(self) -> None:
        if not 0 < self.band_low_hz < self.band_high_hz:
            raise ValueError(f"band-pass edges must satisfy 0 < low < high, got {self.band_low_hz}, "
                             f"{self.band_high_hz} Hz")
        if self.lowpass_hz <= 0 or self.band_order < 1 or self.lowpass_order < 1:
            raise ValueError("lowpass_hz must be positive and the filter orders at least 1")
        if not 0 < self.nyquist_fraction < 1:
            raise ValueError(f"nyquist_fraction must be in (0, 1), got {self.nyquist_fraction}")
        if self.reference is not None and not (np.isfinite(self.reference) and self.reference > 0):
            raise ValueError(f"reference must be a positive number or None, got {self.reference!r}")

    @classmethod
    def from_kwargs(cls, **kwargs) -> EnvelopeSettings:
        return settings_from_kwargs(cls, kwargs, "envelope")

    def band_hz(self, rate_hz: float) -> tuple[float, float]:
        """The band-pass edges used at this sampling rate (upper edge clipped below Nyquist)."""
        high = min(self.band_high_hz, self.nyquist_fraction * rate_hz / 2)
        if not self.band_low_hz < high:
            raise ValueError(f"at {rate_hz:g} Hz the band-pass upper edge is clipped to {high:g} Hz, not above "
                             f"its lower edge {self.band_low_hz:g} Hz")
        return self.band_low_hz, high


DEFAULTS = EnvelopeSettings()


@dataclass
class Envelope:
    """A normalised envelope at `time` (s), and the value it was divided by (signal units)."""

    time: np.ndarray
    values: np.ndarray
    reference: float
    settings: dict


def bandpass_sos(rate_hz: float, settings: EnvelopeSettings = DEFAULTS) -> np.ndarray:
    """Second-order sections of the band-pass (one pass; `sosfiltfilt` applies it twice)."""
    return butter(settings.band_order, settings.band_hz(rate_hz), btype="bandpass", fs=rate_hz, output="sos")


def lowpass_sos(rate_hz: float, settings: EnvelopeSettings = DEFAULTS) -> np.ndarray:
    if not settings.lowpass_hz < rate_hz / 2:
        raise ValueError(f"low-pass cut-off {settings.lowpass_hz:g} Hz is not below Nyquist ({rate_hz / 2:g} Hz)")
    return butter(settings.lowpass_order, settings.lowpass_hz, btype="lowpass", fs=rate_hz, output="sos")


def bandpassed(x: np.ndarray, rate_hz: float, settings: EnvelopeSettings = DEFAULTS) -> np.ndarray:
    """Offset removed (the mean), then band-passed with zero lag."""
    x = _checked(x)
    return sosfiltfilt(bandpass_sos(rate_hz, settings), x - x.mean())


def rectified_lowpassed(x: np.ndarray, rate_hz: float, settings: EnvelopeSettings = DEFAULTS) -> np.ndarray:
    """The unnormalised envelope at the signal's own rate, in its units."""
    rectified = np.abs(bandpassed(x, rate_hz, settings))
    return sosfiltfilt(lowpass_sos(rate_hz, settings), rectified)


def linear_envelope(x, rate_hz: float, time=None, out_time=None, **settings) -> Envelope:
    """The normalised linear envelope of one EMG channel sampled at rate_hz.

    time: the samples' times (s; default k / rate_hz); out_time: where to resample (s, inside `time`;
    default: no resampling). settings: fields of `EnvelopeSettings`.
    """
    cfg = EnvelopeSettings.from_kwargs(**settings)
    x = _checked(x)
    t = np.arange(x.size) / rate_hz if time is None else np.asarray(time, dtype=float)
    if t.shape != x.shape:
        raise ValueError(f"time has shape {t.shape}, the signal {x.shape}")
    env = rectified_lowpassed(x, rate_hz, cfg)
    reference = float(np.max(env)) if cfg.reference is None else float(cfg.reference)
    if not reference > 0:
        raise ValueError("the envelope is zero everywhere (a dead channel?): nothing to normalise by")
    env = env / reference
    if out_time is not None:
        t_out = np.asarray(out_time, dtype=float)
        if t_out.size and (t_out.min() < t[0] - 1e-9 or t_out.max() > t[-1] + 1e-9):
            raise ValueError(f"resampling times [{t_out.min():g}, {t_out.max():g}] s reach outside the signal "
                             f"[{t[0]:g}, {t[-1]:g}] s")
        env, t = np.interp(t_out, t, env), t_out
    return Envelope(time=t, values=env, reference=reference, settings=asdict(cfg))


def envelope_table(data, channels: dict[str, str], out_time, **settings) -> tuple[pd.DataFrame, dict[str, float]]:
    """Envelopes of several channels of one `AnalogData` at out_time (s): a table with `time` and one column
    per group (channels: group -> channel label or name, e.g. {"biceps": "Biceps.EMG4"}), and each group's
    normalisation reference in the channel's units. A `reference` setting applies to every channel."""
    columns, references = {"time": np.asarray(out_time, dtype=float)}, {}
    for group, channel in channels.items():
        env = linear_envelope(data.channel(channel), data.rate_hz, time=data.time, out_time=out_time, **settings)
        columns[group], references[group] = env.values, env.reference
    return pd.DataFrame(columns), references


def normalised(x, reference: float | None = None) -> tuple[np.ndarray, float]:
    """x / reference (default: x's peak), and the reference: the envelopes' normalisation for any signal."""
    x = _checked(x)
    ref = float(np.max(x)) if reference is None else float(reference)
    if not ref > 0:
        raise ValueError(f"cannot normalise by {ref!r}: the reference must be positive")
    return x / ref, ref


def _checked(x) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"expected a 1-D signal of at least 2 samples, got shape {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError(f"the signal has {int((~np.isfinite(x)).sum())} non-finite samples")
    return x
