"""The exoskeleton's validation (exo.validation): the user torque ratio C (Eq. 5.7) on hand-computed series,
Table 5.2's inverse dynamics with the device by hand on the planar elbow, the motor selection's errors, the
spurious torques of the forearm motors (zero on an aligned device, not on a misaligned one), and with the device
attached to the arm-and-muscles OCP, Crowninshield's forces falling toward zero as the motor weight falls."""
import dataclasses

import numpy as np
import pandas as pd
import pytest
from exo_fixtures import GRAVITY, planar, study  # noqa: F401  (fixture)
from exomuscle.exo.device.dimensions import Alignment, AxisOffset
from exomuscle.exo.validation.solve import (
    inverse_dynamics_with_device,
    motor_on_user,
    spurious_torques,
    user_torque_ratio_pct,
    with_motors,
)
from exomuscle.exo.validation.table import inverse_dynamics_row, pricing_differences
from exomuscle.ocp.task_data import TaskData
from exomuscle.recordings.synthetic import joint_trajectory
from test_exo_loop import FOREARM_LINK, about_elbow


def test_the_user_torque_ratio_of_hand_computed_series():
    # RMS(3, 4) = sqrt(12.5) = 3.5355..., RMS(5, -5) = 5: C = 70.71 %
    assert user_torque_ratio_pct([3.0, 4.0], [5.0, -5.0]) == pytest.approx(100 * np.sqrt(12.5) / 5, rel=1e-12)
    assert user_torque_ratio_pct([0.5, -0.5, 0.5], [2.0, 2.0, -2.0]) == pytest.approx(25.0, rel=1e-12)
    assert user_torque_ratio_pct(np.zeros(4), np.ones(4)) == 0.0
    with pytest.raises(ValueError, match="zero RMS"):
        user_torque_ratio_pct([1.0], [0.0])


def test_table_5_2_row_of_hand_computed_series():
    table = pd.DataFrame({"elbow_flexion_without_nm": [2.0, -2.0], "elbow_flexion_with_nm": [2.5, -2.5]})
    row = inverse_dynamics_row(table)
    assert row == pytest.approx({"rms_qh_elbow_without_nm": 2.0, "rms_qh_elbow_with_nm": 2.5, "variation_pct": 25.0})


def test_c_compares_like_with_like_and_names_what_differs():
    """Two solves' stats: the device's p_A and a weight at zero on one side only are no difference; another p_Q,
    another pricing of the generalised forces or another grid are, each named."""
    reference = {"weights": {"p_T": 1e3, "p_Q": 1e-2, "p_Mu": 1.0}, "pricing": "study", "cost": "cr",
                 "generalised_forces": {"elbow_flexion": {"role": "reserve", "beta": 1e3}}, "n_intervals": 50,
                 "degree": 3, "controls": "collocation", "muscle_variant": "via_points"}
    device = {**reference, "weights": {**reference["weights"], "p_A": 1e-6, "p_dF": 0.0}}
    assert pricing_differences(device, reference) == []
    changed = {**device, "weights": {**device["weights"], "p_Q": 2e-2}, "pricing": "optimal_force",
               "n_intervals": 40}
    assert pricing_differences(changed, reference) == ["weights", "pricing", "n_intervals"]


def test_inverse_dynamics_with_the_device_adds_its_weight_and_inertia_by_hand():
    """Planar elbow, one-joint device with a 0.4 kg forearm link: the with-device torque is ID_h + I_E q̈ + g m r_x."""
    user, sym, device, sdev, loop = planar(True, {"forearm_link": FOREARM_LINK})
    t = np.array([0.0, 0.1])
    q, qd, qdd = np.array([[0.7], [1.2]]), np.array([[0.5], [-0.3]]), np.array([[1.3], [0.4]])
    tau = np.array([np.asarray(sym.inverse_dynamics(q[k], qd[k], qdd[k], GRAVITY)).ravel() for k in range(2)])
    data = TaskData(t, q, qd, qdd, tau, np.tile(GRAVITY, (2, 1)), ["elbow_flexion"])
    table = inverse_dynamics_with_device(loop, data)
    for k in range(2):
        I_E, m_rx = about_elbow(device, {"forearm_link": FOREARM_LINK}, q[k, 0])
        assert table["elbow_flexion_without_nm"][k] == pytest.approx(tau[k, 0], rel=1e-12)
        assert table["elbow_flexion_with_nm"][k] == pytest.approx(tau[k, 0] + I_E * qdd[k, 0] + 9.81 * m_rx,
                                                                  rel=1e-12)


def test_the_motor_selection_replaces_models_and_names_bad_keys(study):
    device, _, _ = study
    changed = with_motors(device, {"elbow_flexion": "XM540-W270", "shoulder_flexion_rear": "XH540-W150"})
    models = {m.name: m.catalogue_model for m in changed.motors}
    assert models["elbow_flexion"] == "XM540-W270" and models["shoulder_flexion_rear"] == "XH540-W150"
    assert models["pro_sup"] == "XM430-W350"  # not named: the device's own
    with pytest.raises(ValueError, match="wrist_motor.*not a motor of the device"):
        with_motors(device, {"wrist_motor": "XH540-W270"})
    with pytest.raises(ValueError, match="XH999.*motors.csv"):
        with_motors(device, {"elbow_flexion": "XH999"})
    direct = dataclasses.replace(device, motors=tuple(m for m in device.motors if m.name != "shoulder_flexion_rear"))
    assert len(with_motors(direct, {"shoulder_flexion_rear": "XH540-W270"}).motors) == 4  # passed over


def test_an_aligned_device_has_no_spurious_torque_and_a_misaligned_one_has(model, sym):
    """Along E.FE at rest, unit torques on every motor: aligned, the forearm motors reach only their own coordinates
    (zero spurious torque to Newton's tolerance) and the elbow motor's 1 N·m reaches the elbow as 1 N·m; 5 mm and 5°
    off the elbow axis, the pro-sup motor loads the elbow."""
    from exomuscle.exo.device.architecture import study_device
    from exomuscle.exo.device.loop import Loop
    from exomuscle.exo.device.symbolic import SymbolicDevice

    _, q = joint_trajectory(model, "efe", 100.0)
    q = q[::20]
    names = model.coordinate_names
    elbow = model.coordinate_index("elbow_flexion")
    offset = AxisOffset(translation=(0.0, 0.005, 0.0), rotation=(np.deg2rad(5.0), 0.0, 0.0))
    spurious = {}
    for label, alignment in (("aligned", Alignment()), ("misaligned", Alignment({"elbow_flexion": offset}))):
        sdev = SymbolicDevice(study_device(model, alignment=alignment), sym)
        q_v = Loop(sdev).solve_path(q)
        tau = np.ones((len(q), len(sdev.device.motors)))
        spurious[label] = np.abs(spurious_torques(sdev, q, q_v, tau, names)).max()
        if label == "aligned":
            on_user = motor_on_user(sdev, q, q_v, tau[:, 0] * 0 + 1.0, "elbow_flexion")
            np.testing.assert_allclose(on_user[:, elbow], 1.0, atol=1e-9)
            assert np.abs(np.delete(on_user, elbow, axis=1)).max() < 1e-9
    assert spurious["aligned"] < 1e-9
    assert spurious["misaligned"] > 1e-2


@pytest.mark.slow
def test_crowninshields_forces_fall_toward_zero_as_the_motor_weight_falls(study, model, efe_data):
    """The study's device, aligned, on the arm-and-muscles model (E.FE, 4 intervals, Table 4.13's Cr weights), its
    motors free (100 N·m, 100 rad/s: with the study's XH540-W270 the torque-speed line stops the elbow motor on
    E.FE's fast flexion and the forces level off at 41 % of their first value): as p_A falls the motors take the
    elbow torque and the muscle forces fall, monotonically, toward zero (Cr never pays for a force the motors can
    replace); the spurious torques stay at the solver's tolerance."""
    from exomuscle.exo.device.motors import MotorSpec
    from exomuscle.exo.device.part import device_part
    from exomuscle.exo.validation.solve import solution_series, spurious_torque_rms_nm
    from exomuscle.ocp.engine import OCP
    from exomuscle.ocp.study_models import OCPSettings, StudyModel

    _, sdev, _ = study
    settings = OCPSettings(model="amm", cost="cr", n_intervals=4, codegen=False, ipopt={"tol": 1e-8})
    arm = StudyModel(model, settings)
    free = {m.catalogue_model: MotorSpec(m.catalogue_model, 100.0, 100.0, 12.0, 0.1, 1.0, 50.0)
            for m in sdev.device.motors}
    ocp = OCP(arm.problem().with_part(device_part(sdev, catalogue=free)), efe_data, settings.transcription())
    weights = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}
    total, spurious = [], []
    for p_a in (1e-1, 1e-3, 1e-4, 1e-5, 1e-7):
        sol = ocp.solve({**weights, "p_A": p_a})
        assert sol.success, (p_a, sol.status)
        total.append(float(np.sum(np.sqrt(np.mean(sol.trajectory.controls["F_M"] ** 2, axis=1)))))
        motors, _ = solution_series(ocp, sol, sdev)
        spurious.append(spurious_torque_rms_nm(motors, model.coordinate_names))
    print("sum of RMS forces (N) as p_A falls:", np.round(total, 4), "spurious (N·m):", spurious)
    steps = np.diff(total)  # strictly down while the muscles carry a share, then at zero (the barrier's distance)
    assert np.all(steps[np.array(total[:-1]) > 1e-3] < 0) and np.all(steps < 1e-6), total
    assert total[-1] < 1e-3 * total[0] and total[-1] < 0.5
    assert max(spurious) < 1e-6


def _solve_folder(path, biceps, triceps, rrms, extra=None):
    """A solve's folder: BIClong's and TRIlat's elbow moments (the other muscles' zero), rrms for every muscle."""
    import json

    from exomuscle.muscles.definition import MUSCLES

    path.mkdir(parents=True)
    moments = pd.DataFrame({"time": np.arange(len(biceps)) * 0.1, **{m: 0.0 for m in MUSCLES}})
    moments["BIClong"], moments["TRIlat"] = biceps, triceps
    moments["net"] = moments[list(MUSCLES)].sum(axis=1)
    moments.to_csv(path / "elbow_moments.csv", index=False)
    stats = {"status": "Solve_Succeeded", "success": True, "iter": 12, "wall_s": 1.0, "rmse_traj_mm": 0.1,
             "rrmse_q_pct": 2.0, "rrms_fm_pct": {m: rrms for m in MUSCLES}, **(extra or {})}
    (path / "stats.json").write_text(json.dumps(stats))
    return str(path)


def test_the_validation_table_puts_the_study_beside_hand_computed_rows(tmp_path):
    """One (task, cost) from files: Table 5.2 from the series, C from the two solves' elbow moments, the study's
    ES/Cr values beside (7.0 %, 2.1 and 2.6 N·m, 22.9 %)."""
    from exomuscle.exo.validation.table import validation_table

    device = {"elbow_motor_torque_rms_nm": 1.5, "spurious_torque_rms_nm": 0.0,
              "brace_force_rms_n": {"forearm_brace": 12.0, "upper_arm_brace": 20.0},
              "brace_moment_rms_nm": {"forearm_brace": 0.5, "upper_arm_brace": 1.0}}
    solve = _solve_folder(tmp_path / "with", [0.5, 0.0], [-0.2, -0.4], 4.0, device)  # net 0.3, -0.4: RMS sqrt(0.125)
    reference = _solve_folder(tmp_path / "without", [2.0, 0.0], [0.0, -2.0], 1.0)     # net 2, -2: RMS 2
    id_csv = tmp_path / "id.csv"
    pd.DataFrame({"time": [0.0, 0.1], "elbow_flexion_without_nm": [2.0, 2.0],
                  "elbow_flexion_with_nm": [2.4, 2.4]}).to_csv(id_csv, index=False)
    table = validation_table([{"task": "es", "cost": "cr", "solve": solve, "reference": reference,
                               "id_csv": str(id_csv)}], str(tmp_path / "validation.csv"))
    row = table.iloc[0]
    assert list(table.columns[:10]) == ["task", "cost", "rms_qh_elbow_without_nm", "thesis_rms_qh_elbow_without_nm",
                                        "rms_qh_elbow_with_nm", "thesis_rms_qh_elbow_with_nm", "variation_pct",
                                        "thesis_variation_pct", "rms_qm_elbow_without_nm", "rms_qm_elbow_with_nm"]
    assert row["variation_pct"] == pytest.approx(20.0)
    assert row["c_pct"] == pytest.approx(100 * np.sqrt(0.125) / 2.0)
    assert row[["thesis_c_pct", "thesis_rms_qh_elbow_without_nm", "thesis_rms_qh_elbow_with_nm",
                "thesis_variation_pct"]].tolist() == [7.0, 2.1, 2.6, 22.9]
    assert row["rrms_fm_BIClong_with_pct"] == 4.0 and row["rrms_fm_BIClong_without_pct"] == 1.0
    assert row["sum_rrms_fm_with_pct"] == pytest.approx(28.0)
    assert row["forearm_brace_force_rms_n"] == 12.0
    # the antagonists: TRIlat's 0.2 against a net 0.3 at the first instant, of 0.7 + 0.4 absolute (trapezoid)
    assert row["antagonist_share_with_pct"] == pytest.approx(100 * 0.2 / 1.1)
    assert row["antagonist_share_without_pct"] == 0.0
    assert pd.read_csv(tmp_path / "validation.csv").shape == table.shape
