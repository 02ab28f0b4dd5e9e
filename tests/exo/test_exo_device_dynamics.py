"""The device's symbolic functions that the validation's NLP differentiates, against independent formulations: the
recursive inverse dynamics against the projected Newton-Euler equations (Kane's form, written here from the link
poses' Jacobians), and the loop's directional derivatives against its explicit Jacobians and bias term."""
import casadi as ca
import numpy as np
from exo_fixtures import GRAVITY, study  # noqa: F401  (fixture)
from exomuscle.recordings.synthetic import joint_trajectory


def projected_newton_euler(sdev) -> ca.Function:
    """ID_e = Σ_links J_vᵀ m (a_G − g) + J_ωᵀ (I ω̇ + ω × I ω), every rate from differentiating the link poses."""
    q, n = sdev.q_v, sdev.n_v
    qd, qdd, g = ca.SX.sym("qd", n), ca.SX.sym("qdd", n), ca.SX.sym("g", 3)
    tau = ca.SX.zeros(n)
    for link, body in sdev.device.inertia.items():
        if body.mass == 0.0:
            continue
        R, p = sdev.link_pose(link)
        com = p + R @ ca.DM(body.com)
        J_v = ca.jacobian(com, q)
        a = ca.jtimes(J_v @ qd, q, qd) + J_v @ qdd
        W = ca.reshape(ca.jtimes(ca.vec(R), q, qd), 3, 3) @ R.T  # ω× in the thorax frame
        omega = ca.vertcat(W[2, 1], W[0, 2], W[1, 0])
        J_w = ca.jacobian(omega, qd)
        omega_dot = ca.jtimes(omega, q, qd) + J_w @ qdd
        inertia = R @ ca.DM(np.asarray(body.inertia)) @ R.T
        tau += J_v.T @ (body.mass * (a - g)) + J_w.T @ (inertia @ omega_dot + ca.cross(omega, inertia @ omega))
    return ca.Function("kane", [q, qd, qdd, g], [tau])


def device_states(study, model, rng, count=4):
    """Device configurations closed on ES's poses, with random velocities and accelerations of both sides."""
    _, _, loop = study
    _, q_task = joint_trajectory(model, "es", 100.0)
    q_u = q_task[::len(q_task) // count][:count]
    q_v = loop.solve_path(q_u, loop.from_reference(q_u[0]))
    n_u, n_v = q_u.shape[1], q_v.shape[1]
    return [(q_u[k], q_v[k], rng.normal(0, 1.5, n_u), rng.normal(0, 1.5, n_v), rng.normal(0, 8, n_u),
             rng.normal(0, 8, n_v)) for k in range(count)]


def test_recursive_inverse_dynamics_matches_the_projected_equations(study, model, rng):
    _, sdev, _ = study
    kane = projected_newton_euler(sdev)
    gravities = (GRAVITY, np.array([1.0, -9.0, 2.5]))  # gravity in any thorax direction
    for (_, q_v, _, qd_v, _, qdd_v), g in zip(device_states(study, model, rng), gravities * 2):
        ours = np.asarray(sdev.inverse_dynamics(q_v, qd_v, qdd_v, g)).ravel()
        reference = np.asarray(kane(q_v, qd_v, qdd_v, g)).ravel()
        assert np.abs(reference).max() > 1.0  # the case has velocity, acceleration and weight terms
        np.testing.assert_allclose(ours, reference, rtol=1e-11, atol=1e-11 * np.abs(reference).max())


def test_the_recursion_is_linear_in_the_links(study):
    """What makes it the NLP's form: an order of magnitude fewer instructions than the projected equations."""
    _, sdev, _ = study
    assert sdev.inverse_dynamics.n_instructions() < projected_newton_euler(sdev).n_instructions() / 5


def test_loop_rates_and_transposed_products_match_the_explicit_jacobians(study, model, rng):
    """ḣ = h_u q̇_u + h_v q̇_v, ḧ = h_u q̈_u + h_v q̈_v + γ and (h_uᵀλ, h_vᵀλ), from loop_jacobians and loop_bias."""
    _, sdev, _ = study
    for q_u, q_v, qd_u, qd_v, qdd_u, qdd_v in device_states(study, model, rng):
        _, h_u, h_v = (np.asarray(x) for x in sdev.loop_jacobians(q_u, q_v))
        gamma = np.asarray(sdev.loop_bias(q_u, q_v, qd_u, qd_v)).ravel()
        hdot, hddot = (np.asarray(x).ravel() for x in sdev.loop_rates(q_u, q_v, qd_u, qd_v, qdd_u, qdd_v))
        np.testing.assert_allclose(hdot, h_u @ qd_u + h_v @ qd_v, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(hddot, h_u @ qdd_u + h_v @ qdd_v + gamma, rtol=1e-11, atol=1e-11)
        lam = rng.normal(0, 10, sdev.n_h)
        on_u, on_v = (np.asarray(x).ravel() for x in sdev.loop_transposed(q_u, q_v, lam))
        np.testing.assert_allclose(on_u, h_u.T @ lam, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(on_v, h_v.T @ lam, rtol=1e-12, atol=1e-12)
