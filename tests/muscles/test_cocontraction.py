"""The elbow's co-contraction measures (exomuscle.muscles.cocontraction) on hand-computed moment and force tables."""
import numpy as np
import pandas as pd
import pytest
from exomuscle.muscles import cocontraction
from exomuscle.muscles.definition import MUSCLES


def moment_table(time, values: dict[str, np.ndarray]) -> pd.DataFrame:
    m = pd.DataFrame({mu: np.broadcast_to(values.get(mu, 0.0), np.shape(time)).astype(float) for mu in MUSCLES})
    m.insert(0, "time", time)
    m["net"] = m[list(MUSCLES)].sum(axis=1)
    return m


def test_no_opposing_moment_is_no_cocontraction():
    m = moment_table(np.linspace(0, 1, 11), {"BIClong": 2.0, "BRA": 1.0})
    assert cocontraction.antagonist_share_pct(m) == 0.0


def test_antagonist_share_hand_computed():
    """Flexors 3 N·m against a triceps -1 N·m: the antagonist carries 1 of 4 N·m, 25 %; the same with the roles
    swapped halfway (an extension phase) is still 25 %, the antagonist being the biceps there."""
    t = np.linspace(0, 1, 101)
    assert cocontraction.antagonist_share_pct(moment_table(t, {"BIClong": 3.0, "TRIlong": -1.0})) == pytest.approx(25.0)
    flexing = t < 0.5
    swapped = moment_table(t, {"BIClong": np.where(flexing, 3.0, 1.0), "TRIlong": np.where(flexing, -1.0, -3.0)})
    assert cocontraction.antagonist_share_pct(swapped) == pytest.approx(25.0)
    assert cocontraction.antagonist_share_pct(moment_table(t, {})) is None


def test_triceps_force_while_the_muscles_flex_the_elbow():
    t = np.linspace(0, 1, 5)  # net moment flexes at the first three samples (0, 0.25, 0.5 s)
    m = moment_table(t, {"BIClong": [3.0, 3.0, 3.0, 0.0, 0.0], "TRIlong": [-1.0, -1.0, -1.0, -2.0, -2.0]})
    forces = pd.DataFrame({"time": t, **{mu: 0.0 for mu in MUSCLES}})
    forces["TRIlong"], forces["TRImed"] = [30.0, 40.0, 0.0, 99.0, 99.0], [0.0, 0.0, 50.0, 0.0, 0.0]
    out = cocontraction.triceps_in_flexion(m, forces)
    assert out["triceps_rms_in_flexion_n"] == pytest.approx(np.sqrt((30**2 + 40**2 + 50**2) / 3))
    # flexion at 0-0.5 s and, by the trapezoid rule, half of the 0.5-0.75 s interval: 0.625 of 1 s
    assert out["flexion_time_fraction"] == pytest.approx(0.625)
