"""The comparison table's arithmetic on a hand-made case (exomuscle.moco.comparison), and the settings' mapping."""
import math
from pathlib import Path

import numpy as np
import pytest
from exomuscle.core.config import load_config
from exomuscle.moco.comparison import Side, comparison_table
from exomuscle.moco.inverse import MocoSettings, build_request

E = "elbow_flexion"


def side(forces, moment, residual, **solver):
    return Side(np.asarray(forces, float), {E: np.asarray(moment, float)}, {E: np.asarray(residual, float)}, solver)


@pytest.fixture
def table():
    # five times; the first and last are ends (trim=1): the values there must not reach the other rows
    ours = side([[99, 0], [10, 0], [20, 0], [30, 0], [99, 0]], [9, 0.9, 1.8, 2.7, 9], [0, 0.1, 0.2, 0.3, 0],
                status="Solve_Succeeded", iterations=15, solve_s=1.5)
    moco = side([[-99, 0], [13, 0], [24, 0], [29, 0], [-99, 0]], [-9, 1.0, 2.0, 2.97, -9], [0, 0, 0, 0.03, 0],
                status="Solve_Succeeded", iterations=16, solve_s=5.0, solver_s=4.0)
    tau = {E: np.array([0.5, 1.0, 2.0, 3.0, 4.0])}
    t = comparison_table(["A", "B"], tau, ours, moco, fmax=[100.0, 200.0], pcsa_cm2=[1.0, 2.5])
    return t.set_index(["section", "item", "quantity"]).sort_index()


def test_muscle_rows(table):
    a = table.loc["muscle", "A"]
    assert a.loc["peak_force", ["ours", "moco", "value"]].tolist() == [30, 29, -1]
    assert a.loc["rms_difference_over_fmax", "value"] == pytest.approx(100 * math.sqrt((9 + 16 + 1) / 3) / 100)
    assert a.loc["correlation", "value"] == pytest.approx(np.corrcoef([10, 20, 30], [13, 24, 29])[0, 1])
    assert a.loc["rms_force", "ours"] == pytest.approx(math.sqrt((100 + 400 + 900) / 3))
    b = table.loc["muscle", "B"]
    assert b.loc["rms_difference_over_fmax", "value"] == 0 and math.isnan(b.loc["correlation", "value"])
    assert b.loc["fmax_over_pcsa", "value"] == 80.0 and a.loc["fmax_over_pcsa", "value"] == 100.0
    assert table.loc[("muscle", "all", "fmax_over_pcsa_spread"), "value"] == pytest.approx(100 * 20 / 90)


def test_torque_rows(table):
    e = table.loc[E]
    assert e.loc[("inverse_dynamics", "peak"), "value"] == 3.0  # the peak of the interior times
    rms_id = math.sqrt(14 / 3)
    assert e.loc[("muscles", "rms_vs_inverse_dynamics"), "ours"] == pytest.approx(math.sqrt(0.14 / 3))
    assert e.loc[("muscles", "rrmse_vs_inverse_dynamics"), "ours"] == pytest.approx(100 * math.sqrt(0.14 / 3) / rms_id)
    assert e.loc[("muscles", "rrmse_vs_inverse_dynamics"), "moco"] == pytest.approx(100 * 0.03 / math.sqrt(3) / rms_id)
    assert e.loc[("residual", "share_at_peak"), ["ours", "moco"]].tolist() == pytest.approx([10.0, 1.0])
    assert e.loc[("required", "rms_vs_inverse_dynamics"), ["ours", "moco"]].tolist() == pytest.approx([0, 0], abs=1e-12)
    assert e.loc[("muscles", "peak"), "value"] == pytest.approx(0.27)


def test_end_and_solver_rows(table):
    q = f"{E}_muscles_minus_inverse_dynamics"
    assert table.loc[("ends", "first_time", q), ["ours", "moco"]].tolist() == [8.5, -9.5]
    assert table.loc[("ends", "last_time", q), ["ours", "moco"]].tolist() == [5.0, -13.0]
    assert table.loc[("solver", "iterations", "value"), ["ours", "moco"]].tolist() == [15, 16]
    assert table.loc[("solver", "solver_s", "value"), "ours"] == ""


def test_settings_from_config():
    s = MocoSettings.from_config(load_config(Path(__file__).parents[2] / "config" / "config.yaml")["moco"])
    reserves = s.reserves(["shoulder_flexion", "elbow_flexion"])
    assert reserves == {"shoulder_flexion": 100.0, "elbow_flexion": 1.0}
    with pytest.raises(ValueError, match="not coordinates"):
        MocoSettings(reserve_overrides_nm={"knee": 1.0}).reserves(["elbow_flexion"])
    request = build_request("m.osim", "q.mot", ["elbow_flexion"], (0.0, 3.0), s)
    assert (request["mesh_intervals"], request["convergence_tolerance"], request["min_control"]) == (50, 1e-6, 0.0)
    with pytest.raises(ValueError, match="empty"):
        build_request("m.osim", "q.mot", ["elbow_flexion"], (1.0, 1.0), s)
