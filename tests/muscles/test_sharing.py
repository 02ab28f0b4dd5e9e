"""The force-sharing measures (exomuscle.muscles.sharing) on hand-computed cases, and the plausibility checks."""
import numpy as np
import pytest
from exomuscle.muscles import plausibility, sharing


def test_antagonist_share_of_a_flexor_against_an_extensor():
    """3 N·m of flexor moment against 1 N·m of extensor: the antagonist carries 1 of 4 N·m of absolute moment."""
    moments = np.array([[3.0, -1.0, 0.0]] * 4)
    assert sharing.antagonist_share_pct(moments) == pytest.approx(25.0)
    # the opposing side is the one against the net moment, whichever sign that is
    assert sharing.antagonist_share_pct(-moments) == pytest.approx(25.0)
    # muscles that all pull one way have no antagonist, and no moment is no share at all
    assert sharing.antagonist_share_pct(np.array([[2.0, 1.0, 0.5]])) == 0.0
    assert sharing.antagonist_share_pct(np.zeros((3, 3))) is None


def test_antagonist_share_weighs_instants_by_their_quadrature_weight():
    """Instant 1: 25 % (3 against 1), instant 2: 0 % (2 alone). Equal weights: (1 + 0)/(4 + 2); weights 3 and 1:
    3·1 / (3·4 + 1·2) = 3/14."""
    moments = np.array([[3.0, -1.0], [2.0, 0.0]])
    assert sharing.antagonist_share_pct(moments) == pytest.approx(100 / 6)
    assert sharing.antagonist_share_pct(moments, np.array([3.0, 1.0])) == pytest.approx(300 / 14)


def test_muscle_and_peak_shares():
    """Muscles give 1 N·m where 4 are delivered (and -1 of -2): RMS √1/√10 = 31.6 %; a reserve of 0.1 N·m at most
    where the joint's peak is 4 N·m: 2.5 %."""
    muscles, delivered = np.array([1.0, -1.0]), np.array([4.0, -2.0])
    assert sharing.muscle_share_pct(muscles, delivered) == pytest.approx(100 * np.sqrt(2 / 20))
    assert sharing.peak_share_pct(np.array([0.1, -0.05]), delivered) == pytest.approx(2.5)
    assert sharing.muscle_share_pct(muscles, np.zeros(2)) is None
    assert sharing.peak_share_pct(muscles, np.zeros(2)) is None


def test_peak_activation_names_its_muscle():
    forces = np.array([[100.0, 50.0], [300.0, 200.0]])  # (instants, muscles)
    assert sharing.peak_activation(forces, np.array([1000.0, 250.0])) == (pytest.approx(0.8), 1)


def test_checks_apply_to_their_costs_and_tasks_only():
    checks = plausibility.checks_from_config({"antagonist_share_pct": {"max": 5.0, "costs": ["cr"]},
                                              "peak_activation": {"max": 0.6, "tasks": ["es", "zc", "ar"]}})
    stats = {"antagonist_share_pct": 7.0, "peak_activation": 0.5}
    assert plausibility.judge(stats, "es", "cr", checks) == [
        {"check": "antagonist_share_pct <= 5", "value": 7.0, "limit": 5.0, "passed": False},
        {"check": "peak_activation <= 0.6", "value": 0.5, "limit": 0.6, "passed": True}]
    assert [r["check"] for r in plausibility.judge(stats, "efe", "fo", checks)] == []
    # a solve without muscles (no cost) has nothing to judge
    assert plausibility.judge(stats, "es", None, checks) == []
