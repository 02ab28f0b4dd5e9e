"""The roughness of a control (ocp.roughness) on hand-computed sequences."""
import numpy as np
import pytest
from exomuscle.ocp.grid import RadauGrid
from exomuscle.ocp.roughness import roughness, second_difference


def test_a_straight_line_has_no_roughness_on_even_and_uneven_samples():
    assert roughness(3.0 + 2.0 * np.arange(10)) == pytest.approx(0.0, abs=1e-14)
    t = RadauGrid(0.0, 1.0, 4, 3).t_points  # Radau points: 0.155, 0.645, 1 of each interval
    assert roughness(1.0 + 5.0 * t, t) == pytest.approx(0.0, abs=1e-13)
    # the same line by sample index, on uneven times, is not a line in time
    assert roughness(1.0 + 5.0 * np.arange(t.size), t) > 0.01


def test_an_alternating_sequence_gives_four():
    """x = ±1: every interior second difference is ±4, the RMS of x is 1."""
    x = np.array([1.0, -1.0] * 6)
    assert second_difference(x).tolist() == [4.0, -4.0] * 5
    assert roughness(x) == pytest.approx(4.0, rel=1e-15)
    # on uneven samples each one is measured against the line through its neighbours, here 1: still ±4
    assert roughness(np.array([1.0, -1.0, 1.0]), np.array([0.0, 1.0, 3.0])) == pytest.approx(4.0)


def test_a_peak_on_uneven_samples():
    """x = (0, 1, 0) at t = (0, 1, 3): the line through the neighbours is 0 at t=1, Δ² = 2·(0 − 1) = −2, and
    RMS(x) = sqrt(1/3): roughness 2·sqrt(3)."""
    assert second_difference(np.array([0.0, 1.0, 0.0]), np.array([0.0, 1.0, 3.0])).tolist() == [-2.0]
    assert roughness(np.array([0.0, 1.0, 0.0]), np.array([0.0, 1.0, 3.0])) == pytest.approx(2 * np.sqrt(3))


def test_rows_zero_signals_and_short_sequences():
    x = np.vstack([np.arange(5.0), np.zeros(5), [1.0, -1.0, 1.0, -1.0, 1.0]])
    assert roughness(x).tolist() == pytest.approx([0.0, 0.0, 4.0])
    assert roughness(np.array([1.0, 2.0])) == 0.0
    with pytest.raises(ValueError, match="increasing"):
        roughness(np.ones(3), np.array([0.0, 2.0, 1.0]))


def test_a_smooth_force_on_the_study_grid_is_far_below_the_threshold():
    """One flexion cycle over 2.7 s sampled at the collocation points of 50 intervals: roughness of the order of
    (ω h / 3)², far below the 0.2 a chattering force exceeds."""
    t = RadauGrid(0.0, 2.7, 50, 3).t_points
    force = 100 + 80 * np.sin(2 * np.pi * t / 2.7)
    assert roughness(force, t) < 1e-3
    assert roughness(force + 10 * (-1.0) ** np.arange(t.size), t) > 0.2
