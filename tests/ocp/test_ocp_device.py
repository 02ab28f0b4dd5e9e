"""An exoskeleton-like device added to the arm-and-muscles model from outside ocp/: one more part.

The device is one elbow motor: a torque T_d (control block), its own cost term p_D ∫ T_d² dt, and the torque
applied to the arm's coordinates through a constant Jacobian (Jᵀ T_d, J selecting elbow_flexion). Nothing in
the engine knows about it. Expected physics: with a costly motor (high p_D) the muscles carry the elbow torque
as without the device; with a cheap one (low p_D) the motor does; in between the muscles' share of the elbow
torque falls monotonically as p_D falls, and the elbow balance Σ d_k F_k + T_d = ID_elbow holds throughout.
"""
import casadi as ca
import numpy as np
import pandas as pd
import pytest
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.parts import APPLIED, ControlBlock, Dynamics, Part, Term
from exomuscle.ocp.records import response_row, write_responses
from exomuscle.ocp.results import write_solve
from exomuscle.ocp.study_models import OCPSettings, StudyModel

STUDY_CR = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9}  # Table 4.13
# p_D (N⁻² m⁻² s⁻¹), from far above the muscles' cost to far below it
P_D = (1e1, 1e-1, 1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 1e-5, 1e-7)
MOTOR_LIMIT_NM = 50.0


def elbow_motor(arm: StudyModel) -> Part:
    jacobian = np.zeros((arm.n, 1))
    jacobian[arm.elbow, 0] = 1.0  # the motor's axis is the anatomical elbow axis (an aligned device)
    torque = ControlBlock("T_device", ("elbow_motor",), -MOTOR_LIMIT_NM, MOTOR_LIMIT_NM,
                          lambda sample: np.zeros((len(sample["time"]), 1)),
                          columns=("elbow_motor_torque",), sto_columns=("elbow_motor_moment",))

    def motor_share(sol) -> dict:
        tau_id = sol.ocp.sample["tau"][:, arm.elbow]
        motor = sol.trajectory.controls_at_points("T_device")[0]
        return {"motor_torque_ratio_pct": float(100 * np.sqrt(np.mean(motor**2)) / np.sqrt(np.mean(tau_id**2)))}

    return Part("elbow_device", controls=(torque,),
                terms=(Term("D", "p_D", lambda pt: ca.sumsqr(pt["T_device"])),),
                dynamics=(Dynamics("elbow_motor", APPLIED, lambda pt: ca.DM(jacobian) @ pt["T_device"]),),
                responses=(motor_share,))


@pytest.fixture(scope="module")
def device_solves(model, efe_data):
    settings = OCPSettings(model="amm", cost="cr", n_intervals=10, codegen=False, ipopt={"tol": 1e-8})
    arm = StudyModel(model, settings)
    problem = arm.problem().with_part(elbow_motor(arm), name="amm+elbow_motor")
    ocp = OCP(problem, efe_data, settings.transcription())
    return arm, ocp, {p_d: ocp.solve({**STUDY_CR, "p_D": p_d}) for p_d in P_D}


def muscle_share(arm, ocp, sol) -> float:
    """RMS of the muscles' elbow torque over RMS of the inverse-dynamics elbow torque."""
    tau_muscles, _ = arm.muscle_elbow_torque(sol)
    tau_id = ocp.sample["tau"][:, arm.elbow]
    return float(np.sqrt(np.mean(tau_muscles**2)) / np.sqrt(np.mean(tau_id**2)))


def test_the_device_adds_a_block_a_weight_and_a_term(device_solves):
    _, ocp, _ = device_solves
    # the point terms in declaration order, then the muscles' force-rate term (its weight has a default)
    assert ocp.weight_names == ("p_T", "p_Q", "p_Mu", "p_D", "p_dF")
    assert ocp.term_names == ("T", "Q", "Mu", "D", "dF")
    assert ocp.layout.nu == 12 + 7 + 1
    with pytest.raises(ValueError, match="p_D"):
        ocp.solve(STUDY_CR)  # the device's weight must be given


def test_a_costly_motor_leaves_the_muscles_the_torque_and_a_cheap_one_takes_it(device_solves):
    arm, ocp, sols = device_solves
    assert all(s.success for s in sols.values()), {k: s.status for k, s in sols.items()}
    shares = [muscle_share(arm, ocp, sols[p]) for p in P_D]
    motor = [sols[p].trajectory.controls["T_device"] for p in P_D]
    tau_id_rms = np.sqrt(np.mean(ocp.sample["tau"][:, arm.elbow] ** 2))
    for p_d, share, m in zip(P_D, shares, motor):  # shown with pytest -s
        print(f"p_D {p_d:g}: muscles {100 * share:.1f} %, motor {100 * np.sqrt(np.mean(m**2)) / tau_id_rms:.1f} % "
              "of the inverse-dynamics elbow torque RMS")
    assert shares[0] > 0.99 and np.sqrt(np.mean(motor[0] ** 2)) < 0.01 * tau_id_rms
    assert shares[-1] < 1e-6 and np.sqrt(np.mean(motor[-1] ** 2)) > 0.99 * tau_id_rms
    # falls monotonically as p_D falls: strictly while the muscles still carry a share, then it stays at zero
    # (within the interior point's distance to the forces' zero bound)
    steps = np.diff(shares)
    assert np.all(steps[np.array(shares[:-1]) > 1e-6] < 0) and np.all(steps < 1e-8), shares


def test_the_elbow_balance_holds_with_the_motor(device_solves):
    """Σ d_k F_k + T_d + Q_H,elbow = ID_elbow at every collocation point (the imposed dynamics)."""
    arm, ocp, sols = device_solves
    for sol in sols.values():
        tau_muscles, _ = arm.muscle_elbow_torque(sol)
        motor = sol.trajectory.controls_at_points("T_device")[0]
        residual = sol.trajectory.controls_at_points("Q_H")[arm.elbow]
        tau_id_solution = np.asarray(arm.sym.inverse_dynamics.map(ocp.grid.n_points)(
            sol.trajectory.points["q"], sol.trajectory.points["qd"], sol.trajectory.points["qdd"],
            ocp.sample["gravity"].T))[arm.elbow]
        assert np.abs(tau_muscles + motor + residual - tau_id_solution).max() < 1e-6


def test_outputs_follow_from_the_declarations(device_solves, tmp_path):
    _, ocp, sols = device_solves
    sol = sols[1e-3]
    stats = write_solve(ocp, sol, tmp_path / "point", "efe")
    assert stats["weights"]["p_D"] == 1e-3 and "D" in stats["objective"]
    assert stats["objective"]["weighted"]["D"] == pytest.approx(1e-3 * stats["objective"]["D"])
    assert 0 < stats["motor_torque_ratio_pct"] < 100
    controls = pd.read_csv(tmp_path / "point" / "controls.csv")
    assert "elbow_motor_torque" in controls and len(controls) == ocp.grid.n_controls
    assert "elbow_motor_moment" in (tmp_path / "point" / "controls.sto").read_text()
    table = write_responses(tmp_path / "responses.csv", [response_row(stats, 0, {**STUDY_CR})], ocp.term_names)
    assert table.loc[0, "D"] == pytest.approx(stats["objective"]["D"])
