"""The OCP's hand-assembled derivatives against CasADi's automatic ones, and the fast path against the plain one.

The structured path (`OCPSettings(derivatives="structured")`) builds the Lagrangian Hessian, the constraint
Jacobian and the objective gradient from one collocation point mapped over the grid; the plain path lets nlpsol
differentiate the whole NLP. On a 3-interval grid both are cheap, so every entry can be compared.
"""
import casadi as ca
import numpy as np
import pytest
from exomuscle.ocp import compile_cache
from exomuscle.ocp.engine import OCP
from exomuscle.ocp.study_models import OCPSettings, prepare_ocp

# The quick tier (make test-fast) checks the first variant; the others, ~1.5 s each, are marked slow (make test).
VARIANTS = [("amm", "wen", "inverse_dynamics"),
            *(pytest.param(*v, marks=pytest.mark.slow) for v in [("aom", "cr", "inverse_dynamics"),
                                                                 ("amm", "cr", "inverse_dynamics"),
                                                                 ("amm", "fo", "inverse_dynamics"),
                                                                 ("amm", "wen", "control")])]
WEIGHTS = {"aom": {"p_T": 6.3e3, "p_Q": 1.6e-5}, "cr": {"p_T": 7.3e3, "p_Q": 1.5e-5, "p_Mu": 8.9e-9},
           "fo": {"p_T": 7.8e3, "p_Q": 4.1e-5, "p_Mu": 8.0e-4}, "wen": {"p_T": 6.8e3, "p_Q": 3.4e-5, "p_Mu": 9.9e-9}}


def settings(model_name, cost, wen_torque="inverse_dynamics", **kw):
    """A 3-interval problem; Wen's term with its exact Hessian unless told (nlpsol's derivatives are exact)."""
    kw.setdefault("wen_hessian", "exact")
    return OCPSettings(model=model_name, cost=cost, n_intervals=3, wen_torque=wen_torque, **kw)


def build(model, data, *args, **kw) -> OCP:
    return prepare_ocp(model, data, settings(*args, **kw))


def automatic_derivatives(ocp: OCP) -> dict[str, ca.Function]:
    """CasADi's own derivatives of the plain NLP, in nlpsol's conventions."""
    x, p, f, g = (ocp.nlp[k] for k in ("x", "p", "f", "g"))
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.shape[0])
    return {"grad_f": ca.Function("grad_f", [x, p], [f, ca.gradient(f, x)]),
            "jac_g": ca.Function("jac_g", [x, p], [g, ca.jacobian(g, x)]),
            "hess_lag": ca.Function("hess_lag", [x, p, lam_f, lam_g],
                                    [ca.triu(ca.hessian(lam_f * f + ca.dot(lam_g, g), x)[0])])}


def relative_error(a, b) -> float:
    a, b = np.asarray(ca.densify(ca.DM(a))), np.asarray(ca.densify(ca.DM(b)))
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def random_point(ocp: OCP, rng):
    """A perturbed initial guess, positive weights, and random multipliers."""
    x = ocp.initial_guess() * (1 + 0.2 * rng.standard_normal(ocp.nlp_size[0])) + 0.01 * rng.standard_normal(
        ocp.nlp_size[0])
    n = len(ocp.weight_names)
    p = np.array([7e3, 2e-5, 1e-8 if ocp.problem.info["cost"] != "fo" else 1e-3, 1e-4])[:n] * rng.uniform(0.5, 2, n)
    return x, p, rng.uniform(0.5, 2), rng.standard_normal(ocp.nlp_size[1])


@pytest.mark.parametrize("model_name,cost,wen_torque", VARIANTS)
def test_structured_derivatives_equal_casadis(model, efe_data, rng, model_name, cost, wen_torque):
    fast = build(model, efe_data, model_name, cost, wen_torque, codegen=False)
    plain = build(model, efe_data, model_name, cost, wen_torque, derivatives="plain")
    assert fast.nlp_size == plain.nlp_size
    auto = automatic_derivatives(plain)
    ours = fast.derivative_fns
    assert ours["hess_lag"].sparsity_out(0).is_triu()
    for _ in range(3):
        x, p, lam_f, lam_g = random_point(fast, rng)
        assert relative_error(ours["hess_lag"](x, p, lam_f, lam_g), auto["hess_lag"](x, p, lam_f, lam_g)) < 1e-8
        for name in ("jac_g", "grad_f"):
            for a, b in zip(ours[name](x, p), auto[name](x, p)):
                assert relative_error(a, b) < 1e-8, name
        assert relative_error(list(fast.term_values(x).values()), list(plain.term_values(x).values())) < 1e-12


def test_compiled_point_functions_match_the_virtual_machine(model, efe_data, rng):
    """Compiled (cached) C and CasADi's VM evaluate the same instructions: equal to rounding."""
    compiled = build(model, efe_data, "amm", "cr")
    vm = build(model, efe_data, "amm", "cr", codegen=False)
    x, p, lam_f, lam_g = random_point(vm, rng)
    a, b = compiled.derivative_fns, vm.derivative_fns
    assert relative_error(a["hess_lag"](x, p, lam_f, lam_g), b["hess_lag"](x, p, lam_f, lam_g)) < 1e-13
    for name in ("jac_g", "grad_f"):
        for u, v in zip(a[name](x, p), b[name](x, p)):
            assert relative_error(u, v) < 1e-13


@pytest.mark.parametrize("model_name,cost", [("amm", "cr"), *(pytest.param(*v, marks=pytest.mark.slow)
                                                                for v in [("aom", "cr"), ("amm", "fo")])])
def test_fast_solve_equals_the_plain_expanded_solve(model, efe_data, model_name, cost):
    """Same NLP, same IPOPT options: the same iterates, hence the same solution and iteration count."""
    ipopt = {"tol": 1e-8}
    fast = build(model, efe_data, model_name, cost, codegen=False, ipopt=ipopt)
    plain = build(model, efe_data, model_name, cost, derivatives="plain", expand=True, ipopt=ipopt)
    weights = WEIGHTS[model_name if model_name == "aom" else cost]
    a, b = fast.solve(weights), plain.solve(weights)
    assert a.success and b.success, (a.status, b.status)
    assert abs(a.iterations - b.iterations) <= 1
    ua, ub = a.trajectory.matrices, b.trajectory.matrices
    scale = np.maximum(np.abs(ub["U"]).max(axis=1, keepdims=True), 1.0)
    assert np.abs((ua["U"] - ub["U"]) / scale).max() < 1e-6
    assert np.abs(ua["XC"] - ub["XC"]).max() < 1e-7


def test_warm_start_from_the_solution_converges_at_once(model, efe_data):
    """primal_dual is a complete warm start: from the solution itself, IPOPT stops within a few iterations."""
    ocp = build(model, efe_data, "amm", "cr", codegen=False, ipopt={"tol": 1e-8})
    cold = ocp.solve(WEIGHTS["cr"])
    warm = ocp.solve(WEIGHTS["cr"], warm_start=cold.primal_dual)
    assert warm.success and warm.iterations <= 3
    dQ = np.abs(warm.trajectory.controls["Q_H"] - cold.trajectory.controls["Q_H"])
    dF = np.abs(warm.trajectory.controls["F_M"] - cold.trajectory.controls["F_M"])
    assert dQ.max() < 1e-3  # N·m
    # the force sharing is flat (a 0.1 N change moves the objective by ~1e-9 of itself): per mille of F_max
    assert (dF / ocp.problem.context.fmax[:, None]).max() < 1e-3


@pytest.mark.parametrize("model_name,cost", [("amm", "cr"), ("amm", "wen"), ("aom", "cr")])
def test_derivatives_match_finite_differences(model, efe_data, rng, model_name, cost):
    """Directional central differences of f, g and ∇f against grad·v, J·v and H·v (independent of AD)."""
    ocp = build(model, efe_data, model_name, cost, codegen=False)
    d = ocp.derivative_fns
    x, p, lam_f, lam_g = random_point(ocp, rng)
    scale = np.maximum(np.abs(x), 1e-3)
    v = rng.standard_normal(x.size) * scale
    h = 1e-6

    def f_grad(y):
        f, g = d["grad_f"](y, p)
        return float(f), np.asarray(g).ravel()

    def g_of(y):
        return np.asarray(d["jac_g"](y, p)[0]).ravel()

    f0, grad = f_grad(x)
    fd_f = (f_grad(x + h * v)[0] - f_grad(x - h * v)[0]) / (2 * h)
    assert fd_f == pytest.approx(grad @ v, rel=1e-5, abs=1e-9 * abs(f0))
    J = d["jac_g"](x, p)[1]
    fd_g = (g_of(x + h * v) - g_of(x - h * v)) / (2 * h)
    assert relative_error(fd_g, J @ v) < 1e-5
    # the Lagrangian's Hessian (upper triangle stored) times v against differences of its gradient
    H = np.asarray(ca.densify(d["hess_lag"](x, p, lam_f, lam_g)))
    H = H + np.triu(H, 1).T

    def lagrangian_gradient(y):
        return lam_f * f_grad(y)[1] + np.asarray(ca.densify(d["jac_g"](y, p)[1])).T @ lam_g

    fd_h = (lagrangian_gradient(x + h * v) - lagrangian_gradient(x - h * v)) / (2 * h)
    assert relative_error(fd_h, H @ v) < 1e-4


def smooth_cbrt_derivatives(s, eps):
    """c' and c'' of c(s) = s (s² + ε²)^(-1/3), by hand."""
    u = s**2 + eps**2
    return u ** (-1 / 3) - 2 / 3 * s**2 * u ** (-4 / 3), -2 * s * u ** (-4 / 3) + 16 / 9 * s**3 * u ** (-7 / 3)


def force_indices(ocp: OCP) -> np.ndarray:
    """(P, 7): where each collocation point's muscle forces sit in the decision vector."""
    index = ocp.unpack(np.arange(ocp.nlp_size[0], dtype=float)).controls["F_M"].astype(int)
    return index.T[ocp.grid.control_of_point]


def test_wens_convex_newton_model_changes_only_the_force_curvature(model, efe_data, rng):
    """The convex model differs from the exact Hessian only in each point's force block, by exactly what it drops
    (a hand-written formula: |σ| for σ, no negative c''), and that block is positive semi-definite."""
    convex = build(model, efe_data, "amm", "wen", codegen=False, wen_hessian="convex")
    exact = build(model, efe_data, "amm", "wen", codegen=False)
    arm = convex.problem.context
    x, p, lam_f, lam_g = random_point(convex, rng)
    for name in ("grad_f", "jac_g"):
        for a, b in zip(convex.derivative_fns[name](x, p), exact.derivative_fns[name](x, p)):
            assert relative_error(a, b) == 0.0
    full = [np.asarray(ca.densify(o.derivative_fns["hess_lag"](x, p, lam_f, lam_g))) for o in (convex, exact)]
    Hc, He = (H + np.triu(H, 1).T for H in full)
    idx = force_indices(convex)
    tau = convex.sample["tau"][:, arm.elbow]
    quadrature = convex.grid.quadrature
    expected = np.zeros_like(He)
    for j, cols in enumerate(idx):
        sigma = (x[cols] - (6.67 * tau[j] + 7.57)) / arm.pcsa
        d1, d2 = smooth_cbrt_derivatives(np.sum(sigma**3), arm.settings.wen_epsilon)
        g = 3 * sigma**2 / arm.pcsa
        drop = d1 * np.diag(6 * (np.abs(sigma) - sigma) / arm.pcsa**2) + (max(d2, 0.0) - d2) * np.outer(g, g)
        expected[np.ix_(cols, cols)] = lam_f * p[2] * quadrature[j] * drop
        block = d1 * np.diag(6 * np.abs(sigma) / arm.pcsa**2) + max(d2, 0.0) * np.outer(g, g)
        assert np.linalg.eigvalsh(block).min() >= -1e-12 * np.abs(block).max()
    assert np.abs(expected).max() > 0  # the random point has muscles below their co-contraction force
    assert relative_error(Hc - He, expected) < 1e-8


def test_wens_convex_model_solves_the_exact_problem(model, efe_data):
    """The model changes IPOPT's steps, not the KKT conditions: from the convex model's primal-dual solution,
    IPOPT with the exact Hessian stops at once, where it started."""
    weights = WEIGHTS["wen"]
    convex, exact = (build(model, efe_data, "amm", "wen", codegen=False, wen_hessian=h, ipopt={"tol": 1e-8})
                     for h in ("convex", "exact"))
    sol = convex.solve(weights)
    assert sol.success, sol.status
    check = exact.solve(weights, warm_start=sol.primal_dual)
    assert check.success and check.iterations <= 2, (check.status, check.iterations)  # 5 from a neighbour
    dF = np.abs(check.trajectory.controls["F_M"] - sol.trajectory.controls["F_M"])
    assert (dF / exact.problem.context.fmax[:, None]).max() < 1e-3


def test_plain_derivatives_refuse_the_convex_model():
    with pytest.raises(ValueError, match="wen_hessian"):
        OCPSettings(model="amm", cost="wen", derivatives="plain", wen_hessian="convex")


def test_an_optimised_compile_over_its_cpu_limit_falls_back_to_O0(tmp_path, monkeypatch):
    """A compiler that spins at -Og is stopped by its CPU-time limit; the -O0 library is built and used, and the
    cache remembers not to try -Og again."""
    fake_cc = tmp_path / "cc"
    fake_cc.write_text('#!/bin/sh\ncase " $* " in *" -Og "*) while :; do :; done;; esac\nexec cc "$@"\n')
    fake_cc.chmod(0o755)
    monkeypatch.setattr(compile_cache, "OPTIMISED_CPU_LIMIT_S", 1)
    x = ca.SX.sym("x", 3)
    f = ca.Function("exo_test_fn", [x], [ca.sin(x) * ca.dot(x, x)])
    job = compile_cache.CompileJob(f, str(fake_cc), tmp_path / "cache", "-Og")
    job.compile()
    assert job.gave_up.exists() and job.cached() == job.libraries["-O0"]
    compiled = ca.external("exo_test_fn", str(job.cached()))
    assert np.allclose(np.asarray(compiled([0.3, -1.2, 2.0])), np.asarray(f([0.3, -1.2, 2.0])), rtol=0, atol=1e-15)
    again = compile_cache.CompileJob(f, str(fake_cc), tmp_path / "cache", "-Og")
    assert again.cached() == job.libraries["-O0"]
