"""Linear envelope: the band-pass as designed, rectified means, onsets of noise bursts, settings."""
from __future__ import annotations

import numpy as np
import pytest
from exomuscle.emg.envelope import (
    DEFAULTS,
    EnvelopeSettings,
    bandpass_sos,
    bandpassed,
    linear_envelope,
    normalised,
)
from exomuscle.emg.timing import on_off
from scipy.signal import sosfreqz

FS = 2000.0


def butterworth_bandpass_gain(f, low, high, order, fs):
    """|H| of the digital Butterworth band-pass from the analog prototype through the bilinear transform:
    frequencies pre-warped, Omega = 2 fs tan(pi f / fs); |H|^2 = 1 / (1 + ((W^2 - W0^2) / (W B))^(2N))."""
    warp = lambda x: 2 * fs * np.tan(np.pi * np.asarray(x, float) / fs)  # noqa: E731
    w, w1, w2 = warp(f), warp(low), warp(high)
    ratio = (w**2 - w1 * w2) / (w * (w2 - w1))
    return 1 / np.sqrt(1 + ratio ** (2 * order))


def test_bandpass_magnitude_is_the_analytic_butterworth():
    f = np.array([1.0, 5.0, 10.0, 20.0, 50.0, 100.0, 300.0, 450.0, 600.0, 900.0])
    _, h = sosfreqz(bandpass_sos(FS), worN=f, fs=FS)
    expected = butterworth_bandpass_gain(f, 20.0, 450.0, 4, FS)
    np.testing.assert_allclose(np.abs(h), expected, rtol=1e-6, atol=1e-12)
    assert np.abs(h[3]) == pytest.approx(np.sqrt(0.5), rel=1e-6)  # -3 dB at the edge, per pass


def test_bandpass_removes_the_offset_and_low_frequencies_as_designed():
    """Zero lag: the forward-backward gain is |H|^2. DC goes; 5 Hz (motion artefact) drops to |H(5)|^2; 50
    and 100 Hz pass (mains hum is in the band: there is no notch)."""
    t = np.arange(0, 4, 1 / FS)
    mid = (t > 1) & (t < 3)  # away from the ends' transients
    for f in (5.0, 10.0, 50.0, 100.0, 300.0, 600.0):
        y = bandpassed(3.0 + np.sin(2 * np.pi * f * t), FS)
        gain = np.sqrt(2) * np.std(y[mid])
        assert gain == pytest.approx(butterworth_bandpass_gain(f, 20, 450, 4, FS) ** 2, rel=2e-3, abs=1e-6)
        assert abs(np.mean(y[mid])) < 1e-3  # the 3.0 offset is gone
    assert butterworth_bandpass_gain(5.0, 20, 450, 4, FS) ** 2 < 1e-4
    assert butterworth_bandpass_gain(50.0, 20, 450, 4, FS) ** 2 > 0.99


def test_band_edge_clipped_below_nyquist():
    assert EnvelopeSettings().band_hz(2000.0) == (20.0, 450.0)
    assert EnvelopeSettings().band_hz(600.0) == (20.0, pytest.approx(0.95 * 300.0))
    with pytest.raises(ValueError, match="clipped"):
        EnvelopeSettings().band_hz(40.0)


def test_sinusoid_envelope_is_its_rectified_mean():
    """|A sin| averages 2A/pi; the 6 Hz low-pass leaves just that (reference=1: no scaling). The frequency is
    incommensurate with the sampling rate: at exactly 20 samples a period the samples' mean of |sin| is
    cot(pi/20)/10, 0.8 % below 2/pi."""
    t = np.arange(0, 3, 1 / FS)
    amplitude, f_sine = 0.7, 97.3
    env = linear_envelope(amplitude * np.sin(2 * np.pi * f_sine * t), FS, time=t, reference=1.0)
    mid = (env.time > 0.8) & (env.time < 2.2)
    gain = butterworth_bandpass_gain(f_sine, 20, 450, 4, FS) ** 2
    np.testing.assert_allclose(env.values[mid], 2 * amplitude * gain / np.pi, rtol=1e-3)
    assert env.reference == 1.0


def burst(seed: int, onset_s: float, t: np.ndarray) -> np.ndarray:
    """White-noise carrier switched on at onset_s for 1 s, over a 2 % noise floor."""
    rng = np.random.default_rng(seed)
    on = (t >= onset_s) & (t < onset_s + 1.0)
    return rng.standard_normal(t.size) * on + 0.02 * rng.standard_normal(t.size)


def test_burst_onset_recovered_within_one_sample_at_100_hz():
    """The envelope resampled at 100 Hz, on/off at its defaults (half the range): over 40 realisations of the
    noise the onset error is unbiased to within one 10 ms sample (a single realisation scatters by ~6 ms)."""
    t = np.arange(0, 3, 1 / FS)
    t_kin = np.arange(0.05, 2.95, 0.01)
    onset = 1.003
    errors = []
    for seed in range(40):
        env = linear_envelope(burst(seed, onset, t), FS, time=t, out_time=t_kin)
        bursts = on_off(env.time, env.values)
        assert len(bursts) == 1
        errors.append(bursts[0][0] - onset)
        assert bursts[0][1] - bursts[0][0] == pytest.approx(1.0, abs=0.04)
    errors = np.array(errors)
    assert abs(errors.mean()) < 0.01 and np.median(np.abs(errors)) < 0.01
    assert np.abs(errors).max() < 0.03


def test_envelope_peak_normalised_and_resampled_inside_the_signal():
    t = np.arange(0, 3, 1 / FS)
    env = linear_envelope(burst(1, 1.0, t), FS, time=t)
    assert env.values.max() == pytest.approx(1.0) and env.values.min() > -0.05
    assert env.settings["lowpass_hz"] == DEFAULTS.lowpass_hz == 6.0
    with pytest.raises(ValueError, match="outside the signal"):
        linear_envelope(burst(1, 1.0, t), FS, time=t, out_time=[0.0, 3.5])


def test_settings_pass_as_keywords_and_unknown_ones_fail():
    t = np.arange(0, 2, 1 / FS)
    section = {"band_low_hz": 30.0, "lowpass_hz": 4.0, "reference": 2.0}
    env = linear_envelope(burst(2, 0.5, t), FS, **section)
    assert env.settings["band_low_hz"] == 30.0 and env.reference == 2.0
    with pytest.raises(TypeError, match="lowpas_hz"):
        linear_envelope(burst(2, 0.5, t), FS, lowpas_hz=4.0)
    with pytest.raises(ValueError, match="non-finite"):
        linear_envelope(np.r_[np.nan, np.ones(10)], FS)


def test_normalised():
    y, ref = normalised([0.0, 2.0, 4.0])
    assert ref == 4.0 and list(y) == [0.0, 0.5, 1.0]
    assert list(normalised([0.0, 2.0], 8.0)[0]) == [0.0, 0.25]
    with pytest.raises(ValueError, match="positive"):
        normalised([0.0, 0.0])
