"""MocoInverse (in its own interpreter) on a pendulum whose static-optimisation answer is known in closed form
(tests/moco/pendulum.py): the route the comparison takes, muscles -> path actuators, reserves, prescribed q."""
import importlib.util

import numpy as np
import pytest
from exomuscle.core.io import write_mot
from exomuscle.moco.inverse import MocoSettings, build_request, run

import pendulum

pytestmark = pytest.mark.skipif(importlib.util.find_spec("opensim") is None, reason="needs opensim 4.6 (Moco)")
RESERVE = 20.0  # N·m: the reserve carries about 15 % of the torque, so its share is tested too


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("pendulum")
    model = pendulum.write_model(tmp / "pendulum.osim")
    t = np.arange(0, 201) / 100.0
    write_mot(tmp / "q.mot", t, {pendulum.COORDINATE: np.rad2deg(pendulum.motion(t)[0])}, in_degrees=True)
    settings = MocoSettings(mesh_intervals=20, convergence_tolerance=1e-6, constraint_tolerance=1e-6,
                            reserve_optimal_force_nm=RESERVE, reserve_overrides_nm={})
    request = build_request(model, tmp / "q.mot", [pendulum.COORDINATE], (0.0, 2.0), settings,
                            moment_arm_coordinates=[pendulum.COORDINATE])
    return run(request)


def test_converges_on_the_requested_grid(solved):
    assert solved.record["success"], solved.record["status"]
    assert solved.record["mesh_intervals"] == 20 and solved.time.size == 41  # Hermite-Simpson: nodes + midpoints
    np.testing.assert_allclose(solved.q[pendulum.COORDINATE], pendulum.motion(solved.time)[0], atol=1e-12)


def test_path_actuators_are_ideal_force_generators(solved):
    """tension = control x F_max (OpenSim's own actuation output), controls in [0, 1], reserve = control x R."""
    for m, (fmax, _, _) in pendulum.MUSCLES.items():
        assert solved.optimal_force[m] == fmax
        np.testing.assert_allclose(solved.forces[m], solved.controls[m] * fmax, rtol=0, atol=1e-12)
        assert solved.controls[m].min() >= -1e-8 and solved.controls[m].max() <= 1.0
        np.testing.assert_allclose(solved.moment_arms[pendulum.COORDINATE][m],
                                   pendulum.moment_arm(solved.q[pendulum.COORDINATE].to_numpy(), m), atol=1e-12)
    reserve = f"reserve_{pendulum.COORDINATE}"
    assert solved.optimal_force[reserve] == RESERVE
    np.testing.assert_allclose(solved.forces[reserve], solved.controls[reserve] * RESERVE, atol=1e-12)


def test_forces_are_the_closed_form_static_optimum(solved):
    """Away from the ends (where Moco's spline of q has free end conditions, so its q̈ is off by ~0.02 N·m of
    torque), the forces are the closed form at the analytic torque to 5e-3 N (of 41 N); at every time they are
    the closed form of the torque Moco's own dynamics required, and the extensor stays at zero."""
    closed = pendulum.closed_form(solved.time, RESERVE)
    inner = slice(1, -1)
    for name, expected in closed.items():
        np.testing.assert_allclose(solved.forces[name].to_numpy()[inner], expected[inner], rtol=0, atol=5e-3)
    required = solved.muscle_moment(pendulum.COORDINATE) + solved.forces[f"reserve_{pendulum.COORDINATE}"].to_numpy()
    q, _, qdd = pendulum.motion(solved.time)
    np.testing.assert_allclose(required[inner], pendulum.torque(q, qdd)[inner], atol=1e-3)
    d = {m: pendulum.moment_arm(q, m) for m in pendulum.MUSCLES}
    lam = required / (sum(d[m] ** 2 * pendulum.MUSCLES[m][0] ** 2 for m in ("flexor_a", "flexor_b")) + RESERVE**2)
    for m in ("flexor_a", "flexor_b"):
        np.testing.assert_allclose(solved.forces[m], lam * d[m] * pendulum.MUSCLES[m][0] ** 2, rtol=0, atol=5e-3)
    assert np.abs(solved.forces["extensor"]).max() < 1e-4
