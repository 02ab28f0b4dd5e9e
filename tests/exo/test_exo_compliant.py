"""Compliant braces (exo.device.compliant): the four-bar's linear coupling, the bushings' forces as the gradient of
their potential (finite differences), and, as the bushings stiffen, the user's load tending to the rigid coordinate
partitioning's Bᵀ(ID_e − S Q_A − Q_springs) (exo.device.loop, an independent implementation)."""
import dataclasses

import casadi as ca
import numpy as np
import pytest
from exo_fixtures import GRAVITY, study  # noqa: F401  (fixture)
from exomuscle.exo.device.architecture import DIRECT, study_device
from exomuscle.exo.device.compliant import STIFFNESS, Bushing, CompliantBraces, internal_coupling, rotation_deg
from exomuscle.exo.device.loop import Loop
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.ocp.parts import APPLIED, Point
from exomuscle.recordings.synthetic import joint_trajectory

SCHIEBL = Bushing((3700.0, 2250.0, 3150.0), (10.6, 2.0, 12.0))


def test_the_four_bar_is_a_parallelogram_rear_crank_with_the_front_coupler_against_it(study):
    device, sdev, _ = study
    T, independent = internal_coupling(sdev)
    names = device.coordinate_names
    front, rear, coupler = (names.index(n) for n in ("shoulder_flexion_crank", "shoulder_flexion_rear_crank",
                                                     "four_bar_coupler"))
    assert rear not in independent and coupler not in independent and len(independent) == 12
    column = independent.index(front)
    np.testing.assert_allclose(T[rear], np.eye(12)[column], atol=1e-12)     # q7 = q6
    np.testing.assert_allclose(T[coupler], -np.eye(12)[column], atol=1e-12)  # q8 = −q6


def test_the_direct_drive_has_no_internal_loop(model, sym):
    sdev = SymbolicDevice(study_device(model, flexion_drive=DIRECT), sym)
    T, independent = internal_coupling(sdev)
    np.testing.assert_array_equal(T, np.eye(sdev.n_v))
    assert independent == list(range(sdev.n_v))


def test_bushing_config_names_the_bad_key():
    good = {"translational_stiffness_n_per_m": [1, 2, 3], "rotational_stiffness_nm_per_rad": [1, 1, 1]}
    assert Bushing.from_config(good).stiffness.tolist() == [1, 2, 3, 1, 1, 1]
    with pytest.raises(KeyError, match="stiff"):
        Bushing.from_config({**good, "stiff": [1, 1, 1]})
    with pytest.raises(ValueError, match="translational_stiffness_n_per_m"):
        Bushing.from_config({**good, "translational_stiffness_n_per_m": [1, -2, 3]})
    with pytest.raises(ValueError, match="> 0"):
        Bushing.from_config({**good, "rotational_stiffness_nm_per_rad": [0, 1, 1]})
    assert Bushing.from_config({**good, "continuation": [100, 10]}).continuation == (100.0, 10.0)
    assert Bushing.from_config({**good, "continuation": [100, 10]}).scaled(2.0).stiffness.tolist() == [2, 4, 6, 2, 2, 2]
    for bad in ([10, 100], [100, 1], [0.5]):
        with pytest.raises(ValueError, match="exo.bushing.continuation"):
            Bushing.from_config({**good, "continuation": bad})


def _independent(sdev):
    return internal_coupling(sdev)[1]


@pytest.fixture(scope="module")
def pose(model, study):
    """A user pose of ES, the rigid braces' device coordinates there, and a small deflection of them."""
    _, _, loop = study
    _, q_task = joint_trajectory(model, "es", 100.0)
    q = q_task[200]
    q_v = loop.from_reference(q)
    return q, q_v


def test_the_bushing_forces_are_the_gradient_of_their_potential(study, pose):
    """−∂V/∂q_u and −∂V/∂z by central differences of V = ½ δᵀ K δ against −h_uᵀ w and −Tᵀ h_vᵀ w."""
    _, sdev, _ = study
    braces = CompliantBraces(sdev, SCHIEBL)
    q, q_v = pose
    rng = np.random.default_rng(1)
    z = q_v[braces.independent] + rng.normal(scale=0.01, size=len(braces.independent))
    K = braces.K

    def potential(q_u, z_):
        delta = np.asarray(braces.deflection(q_u, braces.full(z_))[0]).ravel()
        return 0.5 * delta @ (K * delta)

    w, h_u, h_v = (np.asarray(x) for x in braces.wrench(q, z))
    assert np.abs(w).max() > 1.0, "the deflection loads the braces"
    step = 1e-6
    grad_u = [(potential(q + step * e, z) - potential(q - step * e, z)) / (2 * step) for e in np.eye(len(q))]
    grad_z = [(potential(q, z + step * e) - potential(q, z - step * e)) / (2 * step) for e in np.eye(len(z))]
    np.testing.assert_allclose(-h_u.T @ w.ravel(), -np.array(grad_u), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(-(braces.T.T @ h_v.T @ w.ravel()), -np.array(grad_z), rtol=1e-6, atol=1e-6)


def test_stiff_bushings_carry_to_the_user_what_the_rigid_partitioning_does(study, pose):
    """At rest, with motor torques applied, solve the device's static equilibrium on the bushings (Newton on the
    part's own equations of motion); the user's load −h_uᵀ w tends to Bᵀ(ID_e − S Q_A − Q_s) as K grows, and the
    deflection shrinks as 1/K."""
    device, sdev, loop = study
    q, q_v = pose
    zeros = np.zeros(len(q))
    state = loop.kinematics(q[None], zeros[None], zeros[None], q_v0=q_v)
    tau = np.array([1.0, -0.5, 0.5, 2.0, 0.3])
    rigid = loop.device_forces(state, GRAVITY, tau[None])["user"][0]
    errors, deflections = [], []
    z_eq = q_v[_independent(sdev)]
    for scale in (10000.0, 100.0, 1.0):  # continuation from the stiffest, where the rigid solution is close
        bushing = Bushing(tuple(scale * SCHIEBL.stiffness[:3]), tuple(scale * SCHIEBL.stiffness[3:]))
        braces = CompliantBraces(sdev, bushing)
        part = braces.part()
        n_z = len(braces.independent)
        symbols = {"q": ca.SX.sym("q", 12), "q_E": ca.SX.sym("z", n_z), "qd_E": ca.SX.sym("zd", n_z),
                   "qdd_E": ca.SX.sym("zdd", n_z), "Q_A": ca.SX.sym("Q_A", 5)}
        pt = Point(symbols, {"gravity": 3}, ca.SX.sym("w"), {STIFFNESS: braces.K.size})
        eom = next(c for c in part.constraints if c.name == "device_equations_of_motion").expression(pt)
        on_user = next(d for d in part.dynamics if d.kind == APPLIED).force(pt)
        z = symbols["q_E"]
        values = {"q": q, "qd_E": np.zeros(n_z), "qdd_E": np.zeros(n_z), "Q_A": tau, "gravity": GRAVITY,
                  STIFFNESS: braces.K}
        others = [symbols[k] for k in values if k in symbols] + [pt.data("gravity"), pt.constant(STIFFNESS)]
        newton = ca.rootfinder("equilibrium", "newton", {"x": z, "p": ca.vertcat(*others), "g": eom},
                               {"abstol": 1e-7, "max_iter": 100, "error_on_fail": False})
        p = np.concatenate(list(values.values()))
        z_eq = np.asarray(newton(z_eq, p)).ravel()
        load = np.asarray(ca.Function("f", [z, *others], [on_user])(z_eq, *values.values())).ravel()
        errors.append(np.abs(-load - rigid).max())  # applied to the user = −(what the device adds to its equation)
        deflections.append(np.abs(np.asarray(braces.deflection(q, braces.full(z_eq))[0])).max())
    errors, deflections = errors[::-1], deflections[::-1]
    print("stiffness ×1, ×100, ×1e4: |user load − rigid|∞ (N·m)", errors, "max |δ|", deflections)
    assert deflections[0] > 1e-4
    assert deflections[2] < 2e-4 * deflections[0]
    assert errors[2] < 1e-3 * np.abs(rigid).max()
    assert errors[2] < errors[1] < errors[0] or errors[0] < 1e-6


@pytest.mark.slow
def test_in_the_ocp_stiff_bushings_give_the_rigid_braces_solution(study, model, efe_data):
    """AOM + the device on E.FE (4 intervals): with bushings 1000 times the measured stiffness the user's torques and
    the motor torques are the rigid braces' to within 0.1 % of their RMS (the quasi-static bushings tend to the rigid
    body cuts); with the measured stiffness the solve converges too, and the braces deflect by millimetres."""
    from exomuscle.exo.device.part import device_part
    from exomuscle.ocp.engine import OCP
    from exomuscle.ocp.study_models import OCPSettings, StudyModel

    _, sdev, _ = study
    settings = OCPSettings(model="aom", n_intervals=4, codegen=False, ipopt={"tol": 1e-8})
    arm = StudyModel(model, settings)
    weights = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_A": 1e-6}
    rigid = OCP(arm.problem().with_part(device_part(sdev)), efe_data, settings.transcription()).solve(weights)
    assert rigid.success, rigid.status
    results = {}
    for scale in (1000.0, 1.0):
        bushing = Bushing(tuple(scale * SCHIEBL.stiffness[:3]), tuple(scale * SCHIEBL.stiffness[3:]))
        braces = CompliantBraces(sdev, bushing)
        sol = OCP(arm.problem().with_part(braces.part()), efe_data, settings.transcription()).solve(weights)
        assert sol.success, (scale, sol.status)
        results[scale] = (sol, braces.deflection_responses(sol))
    sol, deflection = results[1000.0]
    for block in ("Q_H", "Q_A"):
        a, b = rigid.trajectory.controls[block], sol.trajectory.controls[block]
        print(block, "max |stiff − rigid| over the block's RMS", np.abs(a - b).max() / np.sqrt(np.mean(a**2)))
        assert np.abs(a - b).max() < 1e-3 * np.sqrt(np.mean(a**2)), block
    assert max(deflection["brace_deflection_rms_mm"].values()) < 0.05
    soft = results[1.0][1]
    print("measured stiffness: deflection RMS (mm)", soft["brace_deflection_rms_mm"], "rotation (°)",
          soft["brace_rotation_rms_deg"])
    assert 0.05 < max(soft["brace_deflection_rms_mm"].values()) < 30.0
    # where the twist comes from: cheap motors twist the cuffs about the segments' own axes (the softest, 2 N·m/rad);
    # with the motors off (p_A 1e-2) only the device's weight loads them: the upper-arm cuff sags along the
    # humerus (y) and hardly twists
    braces = CompliantBraces(sdev, SCHIEBL)
    ocp = OCP(arm.problem().with_part(braces.part()), efe_data, settings.transcription())
    for p_a in (1e-6, 1e-2):
        sol = ocp.solve({**weights, "p_A": p_a})
        assert sol.success, (p_a, sol.status)
        delta = braces.by_brace(braces.wrenches(sol)[1])
        rms = {b: np.sqrt(np.mean(d**2, axis=0)) for b, d in delta.items()}
        print(f"p_A {p_a:g}: RMS deflection per component (x, y, z in mm; rotation about x, y, z as 2 tan(θ/2))",
              {b: np.round(r * [1e3, 1e3, 1e3, 1, 1, 1], 3).tolist() for b, r in rms.items()})
        upper = rms["upper_arm_brace"]
        if p_a == 1e-6:
            assert upper[4] == max(upper[3:]) and rms["forearm_brace"][4] == max(rms["forearm_brace"][3:])
        else:
            assert 2e-3 < upper[1] < 2e-2 and upper[1] == max(upper[:3]) and max(upper[3:]) < 0.2


@pytest.mark.slow
def test_the_rigid_braces_solution_starts_the_compliant_one_at_its_better_optimum(study, model, efe_data):
    """AMM, Crowninshield, the study's weights, E.FE on 6 intervals, measured stiffness, the force-rate term on first
    differences, where this case has two optima: started from the rigid braces' solution (CompliantBraces.warm_start,
    what the pipeline does) IPOPT ends at one (C 48 %) in fewer iterations than from the declared initial guess, which
    ends at the other. Which of the two is lower is a matter of rounding (it flipped when the device's inverse dynamics
    became recursive), so the test does not pin it: the cross-starts must keep the lower, whichever it is."""
    from exomuscle.exo.device.part import device_part
    from exomuscle.ocp.engine import OCP
    from exomuscle.ocp.strategies import best_of
    from exomuscle.ocp.study_models import OCPSettings, StudyModel

    _, sdev, _ = study
    settings = OCPSettings(model="amm", cost="cr", n_intervals=6, codegen=False, force_rate_order=1)
    arm = StudyModel(model, settings)
    weights = {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9, "p_A": 1e-6}
    reference = OCP(arm.problem(), efe_data, settings.transcription()).solve(
        {k: weights[k] for k in ("p_T", "p_Q", "p_Mu")})
    rigid = OCP(arm.problem().with_part(device_part(sdev)), efe_data, settings.transcription()).solve(weights)
    braces = CompliantBraces(sdev, SCHIEBL)
    ocp = OCP(arm.problem().with_part(braces.part()), efe_data, settings.transcription())
    cold = ocp.solve(weights)
    warm = ocp.solve(weights, warm_start=braces.warm_start(ocp, rigid))
    assert reference.success and rigid.success and cold.success and warm.success

    def c_pct(sol):
        return 100 * np.sqrt(np.mean(arm.muscle_elbow_torque(sol)[0] ** 2) /
                             np.mean(arm.muscle_elbow_torque(reference)[0] ** 2))

    def objective(sol):
        t = sol.terms
        return 7.3e3 * t["T"] + 1.5e-5 * t["Q"] + 8.9e-9 * t["Mu"] + 1e-6 * t["A"] + 1e-3 * t["dF"]

    print(f"C: rigid {c_pct(rigid):.2f} %, compliant from the guess {c_pct(cold):.2f} % ({cold.iterations} it, "
          f"objective {objective(cold):.6g}), from the rigid solution {c_pct(warm):.2f} % ({warm.iterations} it, "
          f"{objective(warm):.6g})")
    assert abs(objective(warm) - objective(cold)) > 1e-3 * objective(warm)  # two optima
    assert warm.iterations < cold.iterations
    assert c_pct(warm) == pytest.approx(48.1, abs=1.0)
    # what the pipeline does (exo.bushing.continuation [100, 10]): the stiffness, an NLP parameter of this one build,
    # stepped down from the rigid solution, each step primal-dual from the last; it ends at the same optimum
    stepped = CompliantBraces(sdev, dataclasses.replace(SCHIEBL, continuation=(100.0, 10.0)))
    sol, steps = stepped.solve(ocp, weights, rigid)
    print("continuation ×100, ×10, ×1:", [(s["stiffness_factor"], s["iterations"]) for s in steps],
          f"C {c_pct(sol):.2f} %, objective {objective(sol):.6g}")
    assert [s["stiffness_factor"] for s in steps] == [100.0, 10.0, 1.0] and all(s["success"] for s in steps)
    assert sol.constants == {STIFFNESS: SCHIEBL.stiffness.tolist() * 2}
    assert objective(sol) == pytest.approx(objective(warm), rel=1e-5)
    assert c_pct(sol) == pytest.approx(c_pct(warm), abs=0.1)
    # the cross-starts (exo.misalignment.cross_starts): solved from each optimum, the lower is kept, each start stays
    # at its own optimum, and re-solving from a solution costs a few iterations
    starts = {"guess": cold.primal_dual, "rigid": warm.primal_dual}
    best, kept, tried = best_of(ocp, weights, starts, braces.stiffness())
    print("cross-starts:", [(t["start"], t["iterations"], f"{t['objective']:.6g}") for t in tried])
    assert [t["start"] for t in tried] == ["guess", "rigid"] and all(t["success"] for t in tried)
    assert tried[0]["objective"] == pytest.approx(objective(cold), rel=1e-6)
    assert tried[1]["objective"] == pytest.approx(objective(warm), rel=1e-6)
    assert kept == ("rigid" if objective(warm) < objective(cold) else "guess")
    assert objective(best) == pytest.approx(min(objective(cold), objective(warm)), rel=1e-6)
    assert max(t["iterations"] for t in tried) <= 5
    with pytest.raises(ValueError, match="'short'.*not the same layout"):
        best_of(ocp, weights, {"short": {"x": np.zeros(3)}})



def test_the_spurious_load_of_a_misaligned_elbow_motor_grows_with_its_offset(model, sym):
    """The study's device, massless, on compliant braces at a pose of ES, its elbow motor pushing 2 N·m: the device
    settles where ½ δᵀ K δ − τ q_motor is least (its static equilibrium on the bushings). Its elbow axis moved
    0-20 mm along the humerus (the sweep's direction), the load the braces put on the user's coordinates other than
    elbow flexion (what the motor should not do) grows with the offset. Aligned it is not zero, as with rigid braces,
    but a fraction of a per cent of the motor's torque: the deflected braces turn the device a little off the
    user. The hand-sized case of the sweep's claim."""
    from exomuscle.exo.device.dimensions import Alignment, AxisOffset

    _, q_task = joint_trajectory(model, "es", 100.0)
    q = q_task[200]
    elbow = model.coordinate_index("elbow_flexion")
    tau = 2.0
    spurious = {}
    for e_mm in (0.0, 5.0, 10.0, 20.0):
        alignment = Alignment({"elbow_flexion": AxisOffset(translation=(0.0, 1e-3 * e_mm, 0.0))})
        sdev = SymbolicDevice(study_device(model, alignment=alignment, inertia={}), sym)
        braces = CompliantBraces(sdev, SCHIEBL)
        motor = [m.name for m in sdev.device.motors].index("elbow_flexion")
        z = ca.SX.sym("z", len(braces.independent))
        q_e = braces.full(z)
        delta = braces.deflection(q, q_e)[0]
        energy = 0.5 * ca.dot(delta, ca.DM(braces.K) * delta) - tau * ca.dot(ca.DM(sdev.motor_selection[:, motor]), q_e)
        solver = ca.nlpsol("settle", "ipopt", {"x": z, "f": energy},
                           {"ipopt": {"print_level": 0, "tol": 1e-12}, "print_time": False})
        start = Loop(sdev).from_reference(q)[braces.independent]
        z_eq = np.asarray(solver(x0=start)["x"]).ravel()
        assert solver.stats()["success"], (e_mm, solver.stats()["return_status"])
        w, h_u, _ = (np.asarray(x) for x in braces.wrench(q, z_eq))
        on_user = -h_u.T @ w.ravel()
        assert on_user[elbow] == pytest.approx(tau, rel=0.15), e_mm  # the motor assists the elbow either way
        spurious[e_mm] = float(np.linalg.norm(np.delete(on_user, elbow)))
    print("spurious load on the user (N·m) by elbow axis offset (mm):", spurious)
    assert spurious[0.0] < 5e-3 * tau
    assert spurious[0.0] < spurious[5.0] < spurious[10.0] < spurious[20.0]
    assert spurious[20.0] - spurious[0.0] > 0.1 * spurious[0.0]
