"""Timing: correlation, lag sign convention, on/off of hand-made pulses, onset errors, muscle groups."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from exomuscle.emg.timing import (
    MUSCLE_GROUPS,
    best_lag,
    group_forces,
    normalised_groups,
    on_common_times,
    on_off,
    pearson,
    timing_error,
)
from exomuscle.muscles.definition import MUSCLES

DT = 0.01


def bump(t, centre, width=0.15):
    return np.exp(-0.5 * ((t - centre) / width) ** 2)


def test_pearson_of_itself_and_its_negation():
    t = np.arange(0, 3, DT)
    x = bump(t, 1.2) + 0.3 * np.sin(7 * t)
    assert pearson(x, x) == pytest.approx(1.0)
    assert pearson(x, -x) == pytest.approx(-1.0)
    assert pearson(x, 5 * x + 2) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="constant"):
        pearson(x, np.ones_like(x))


@pytest.mark.parametrize("shift", [7, -7, 12, -3])
def test_lag_is_the_shift_with_its_sign(shift):
    """second(t) = first(t - shift dt): the second lags by shift samples, so the lag is +shift dt."""
    t = np.arange(0, 4, DT)
    first = bump(t, 1.5) + 0.6 * bump(t, 2.6, 0.1)
    second = bump(t - shift * DT, 1.5) + 0.6 * bump(t - shift * DT, 2.6, 0.1)
    lag = best_lag(first, second, DT, max_lag_s=0.25)
    assert lag.lag_s == pytest.approx(shift * DT, abs=1e-3)
    assert lag.r == pytest.approx(1.0, abs=1e-6) and not lag.at_bound


def test_lag_beyond_the_window_is_flagged():
    t = np.arange(0, 4, DT)
    lag = best_lag(bump(t, 1.5), bump(t, 1.9), DT, max_lag_s=0.2)
    assert lag.at_bound and lag.lag_s == pytest.approx(0.2)
    with pytest.raises(ValueError, match="constant"):
        best_lag(bump(t, 1.5), np.ones_like(t), DT)


def test_common_times_over_the_overlap():
    t_a = np.arange(0, 2.0001, 0.0005)
    t_b = np.arange(0.5, 3.0, 0.01)
    t, a, b = on_common_times(t_a, 2 * t_a, t_b, 3 * t_b)
    assert t[0] == 0.5 and t[-1] == pytest.approx(2.0) and np.diff(t) == pytest.approx(0.01)
    np.testing.assert_allclose(a, 2 * t)
    np.testing.assert_allclose(b, 3 * t)
    with pytest.raises(ValueError, match="do not overlap"):
        on_common_times([0, 1], [0, 1], [2, 3], [0, 1])


def rectangle(t, on, off):
    return ((t >= on - 1e-9) & (t < off - 1e-9)).astype(float)


def test_on_off_of_a_rectangle_pulse():
    """Samples 100..179 are 1: crossings of the 0.5 level interpolate half a sample before each edge's sample
    above and after the last one."""
    t = np.arange(0, 3, DT)
    x = rectangle(t, 1.0, 1.8)
    assert on_off(t, x) == [(pytest.approx(0.995), pytest.approx(1.795))]
    assert on_off(t, x, threshold=0.25) == [(pytest.approx(0.9925), pytest.approx(1.7975))]


def test_on_off_rejects_spikes_and_bridges_short_gaps():
    t = np.arange(0, 3, DT)
    x = rectangle(t, 0.5, 1.0) + rectangle(t, 1.03, 1.5) + rectangle(t, 2.0, 2.03) + rectangle(t, 2.5, 2.9)
    bursts = on_off(t, x)  # the 30 ms dip at 1.0 s is bridged, the 30 ms spike at 2.0 s rejected
    assert bursts == [(pytest.approx(0.495), pytest.approx(1.495)), (pytest.approx(2.495), pytest.approx(2.895))]
    assert len(on_off(t, x, min_gap_s=0.0)) == 3
    assert len(on_off(t, x, min_duration_s=0.0)) == 3
    assert on_off(t, np.ones_like(t)) == []
    with pytest.raises(TypeError, match="known"):
        on_off(t, x, treshold=0.3)


def test_onset_error_of_a_delayed_pulse():
    t = np.arange(0, 3, DT)
    error = timing_error(t, rectangle(t, 1.0, 1.8), rectangle(t, 1.06, 1.9))
    assert error.onset_error_s == pytest.approx(0.06) and error.offset_error_s == pytest.approx(0.1)
    silent = timing_error(t, rectangle(t, 1.0, 1.8), np.zeros_like(t))
    assert np.isnan(silent.onset_error_s) and silent.bursts_second == []


def test_group_sums_and_their_normalisation():
    rng = np.random.default_rng(3)
    forces = pd.DataFrame(rng.uniform(0, 100, (20, len(MUSCLES))), columns=list(MUSCLES))
    forces["time"] = np.arange(20) * DT
    groups = group_forces(forces)
    assert list(groups.columns) == ["biceps", "triceps"]
    np.testing.assert_allclose(groups["biceps"], forces["BIClong"] + forces["BICshort"])
    np.testing.assert_allclose(groups["triceps"], forces["TRIlong"] + forces["TRIlat"] + forces["TRImed"])
    assert set(MUSCLE_GROUPS["biceps"] + MUSCLE_GROUPS["triceps"]) <= set(MUSCLES)
    norm = normalised_groups(forces)
    assert norm.max().to_dict() == {"biceps": pytest.approx(1.0), "triceps": pytest.approx(1.0)}
    np.testing.assert_allclose(normalised_groups(forces, references={"biceps": 400.0})["biceps"],
                               groups["biceps"] / 400.0)
    with pytest.raises(KeyError, match="TRImed"):
        group_forces(forces.drop(columns="TRImed"))
