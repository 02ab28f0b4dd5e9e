"""The optimal control engine: a declared problem (ocp.parts) on a task's motion, built once, solved many times.

The weights of the objective terms are NLP parameters (and after them the parts' constants, such as a bushing's
stiffness), so one build serves every design point, a warm start from a previous solution, or a process-pool worker
that solves point after point (each worker builds its own: CasADi objects are never pickled between processes).
IPOPT's options are, from the bottom up: ours (`DEFAULT_IPOPT`), the composition's (`Problem.ipopt`), the
warm-start ones, and the user's (`Transcription.ipopt`, the config's `ocp.ipopt`).
"""
from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import casadi as ca
import numpy as np

from exomuscle.ocp.compile_cache import compiled
from exomuscle.ocp.grid import CONTROL_LAYOUTS, RadauGrid
from exomuscle.ocp.layout import Layout, Trajectory
from exomuscle.ocp.parts import Problem
from exomuscle.ocp.task_data import TaskData
from exomuscle.ocp.transcription import Collocation, PointFunctions

log = logging.getLogger(__name__)
DERIVATIVES = ("structured", "plain")

# Measured on E.FE, N=50, study weights, against tol=1e-9 solutions (benchmarks/ocp_levers.py --sections options
# design): the adaptive barrier update takes 17 iterations instead of 18 (Cr) and 13 instead of 15 (Fo) and lands
# closer to the tight solution (max |dF| 2.7 N and 28 N, against 14 N and 72 N for the monotone update). Without
# the matching-based permutation MUMPS factorises faster (Cr 1.15 -> 0.87 s per solve). The objective is ~0.01:
# scaled by 1e3, tol 1e-6 lands on the tight optimum (max |dF| 0.05 N Cr, 0.29 N Fo; objectives 0.0101348 and
# 0.0158123, those of tol 1e-9) in 15 iterations, 0.6-0.7 s; and Wen, which unscaled stops in a flat region at
# 0.0222, goes on to 0.0128 (section wen).
DEFAULT_IPOPT = {"print_level": 0, "tol": 1e-6, "max_iter": 3000, "linear_solver": "mumps",
                 "mumps_scaling": 0, "mumps_pivot_order": 0, "mumps_permuting_scaling": 0, "mumps_pivtol": 1e-8,
                 "mumps_mem_percent": 100, "mu_strategy": "adaptive", "obj_scaling_factor": 1e3, "sb": "yes"}
# A primal-dual warm start: IPOPT takes the multipliers and does not push the point back into the interior.
WARM_START_IPOPT = {"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9, "warm_start_bound_frac": 1e-9,
                    "warm_start_slack_bound_push": 1e-9, "warm_start_slack_bound_frac": 1e-9,
                    "warm_start_mult_bound_push": 1e-9}


@dataclass
class Transcription:
    """How any problem is discretised and solved: the grid, IPOPT's options and the derivative path.

    `derivatives`: "structured" (assembled from one collocation point, transcription.Collocation) or "plain"
    (nlpsol differentiates the NLP itself; for tests; `expand` turns its MX graph into SX first). `codegen`
    compiles the structured point functions to C (cached in `cache_dir`, default $EXOMUSCLE_CACHE or
    ~/.cache/exomuscle). `fix_initial_state`: the first node at the states' initial guess (Radau's quadrature
    never sees t0, so a free first node is untracked: the solver would pick a start velocity that cancels the
    first intervals' torques; the motion starts where identification says). `fix_final_state`: the last node
    there too. Radau's last collocation point is the final state itself: nothing after it is tracked, so with a
    free end the solver buys a lower effort at that point (quadrature weight B_d h) with an acceleration there
    that no motion asks for; it moves the final velocity by B_d h q̈ and the final position by O(h²) only, so
    the tracking term hardly sees it. On the real-data E.FE, at the study's weights, it took the muscles' elbow
    torque at t_f to -0.3 N·m (Wen) and 0.0 (Crowninshield) where inverse dynamics gives 2.0, and made most of
    rRMSE_Q: 13.0 % free, 1.75 % fixed for Crowninshield (benchmarks/force_smoothing.py --sections end). The
    motion ends where identification says, as it starts."""

    n_intervals: int = 50
    degree: int = 3
    controls: str = "collocation"
    ipopt: dict = field(default_factory=dict)
    fix_initial_state: bool = True
    fix_final_state: bool = True
    expand: bool = True
    derivatives: str = "structured"
    codegen: bool = True
    cache_dir: str | None = None

    def __post_init__(self):
        if self.controls not in CONTROL_LAYOUTS:
            raise ValueError(f"controls {self.controls!r} is not one of {CONTROL_LAYOUTS}")
        if self.derivatives not in DERIVATIVES:
            raise ValueError(f"derivatives {self.derivatives!r} is not one of {DERIVATIVES}")


class OCP:
    """One problem on one motion and grid: build once, then `solve(weights)` as many times as needed."""

    def __init__(self, problem: Problem, data: TaskData, transcription: Transcription | None = None):
        t0 = time.perf_counter()
        self.problem, self.data = problem, data
        self.transcription = tr = transcription or Transcription()
        if list(data.names) != list(problem.coordinates):
            raise ValueError(f"task data coordinates {list(data.names)} differ from the problem's "
                             f"{list(problem.coordinates)}")
        if tr.derivatives == "plain" and any(t.newton_model for t in problem.terms):
            raise ValueError(f"problem {problem.name}: derivatives 'plain' let nlpsol differentiate the NLP, which "
                             "cannot use a term's Newton model (for Wen's cost set wen_hessian 'exact')")
        self.grid = RadauGrid(data.time[0], data.time[-1], tr.n_intervals, tr.degree, tr.controls)
        self.layout = Layout(problem, self.grid)
        self.sample = data.at(self.grid.t_points)  # the task data at the collocation points
        channels = {k: np.asarray(v) for k, v in self.sample.items() if k != "time"}
        self.point_functions = PointFunctions(problem, self.layout, {k: v.shape[1] for k, v in channels.items()})
        w = ca.MX.sym("w", self.layout.n_w)
        p = ca.MX.sym("p", len(problem.objective_terms) + sum(c.size for c in problem.constants))
        nlp = Collocation(problem, self.layout, self.grid, self.point_functions, channels, w, p)
        self.collocation = nlp
        opts = {"ipopt": self.ipopt_options(), "print_time": False, "record_time": True}
        if tr.derivatives == "plain":
            opts["expand"] = tr.expand
            self.derivative_fns = None
        else:
            point_fns = nlp.point_derivatives()
            if tr.codegen:
                point_fns = compiled(point_fns, dict(problem.optimise), tr.cache_dir)
            self.derivative_fns = nlp.derivatives(point_fns)
            # Compiled point functions have no derivatives, so nlpsol must not differentiate the oracle after the
            # solve (its `nlp_grad` recomputes f, g and lam_x; IPOPT's own values are returned instead).
            opts.update(expand=False, no_nlp_grad=True, calc_lam_p=False, calc_lam_x=False, calc_f=False,
                        calc_g=False, **self.derivative_fns)
        self.nlp = {"x": w, "p": p, "f": nlp.f, "g": nlp.g}
        self.nlp_size = (self.layout.n_w, nlp.n_g)
        self._opts = opts
        self.solver = ca.nlpsol("ocp", "ipopt", self.nlp, opts)
        self._warm_solver = None  # created on the first warm start (nlpsol options are fixed at creation)
        self._terms_fn = ca.Function("terms", [w, p], [nlp.terms])  # p for the constants (weights unused)
        self._initial = self.layout.initial_guess(data.at)
        first, last = self._initial.matrices["X"][:, 0], self._initial.matrices["X"][:, -1]
        lower, upper = (np.concatenate([getattr(b, k) for b in problem.states]) for k in ("lower", "upper"))
        self.lbx, self.ubx = self.layout.bounds(np.clip(first, lower, upper) if tr.fix_initial_state else None,
                                                np.clip(last, lower, upper) if tr.fix_final_state else None)
        self.build_s = time.perf_counter() - t0
        log.info("OCP %s built: %d variables, %d constraints, %.2f s", problem.name, *self.nlp_size, self.build_s)

    # --- what the problem is ------------------------------------------------------------------------------
    @property
    def weight_names(self) -> tuple[str, ...]:
        return self.problem.weights

    @property
    def constant_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.problem.constants)

    @property
    def term_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.problem.objective_terms)

    def ipopt_options(self, warm: bool = False) -> dict:
        """Ours, the composition's, the warm-start ones, then the user's on top."""
        return {**DEFAULT_IPOPT, **self.problem.ipopt, **(WARM_START_IPOPT if warm else {}),
                **self.transcription.ipopt}

    # --- vectors ----------------------------------------------------------------------------------------
    def initial_guess(self) -> np.ndarray:
        """Every block's declared initial guess, within the bounds (NLP units)."""
        return np.clip(self.layout.pack(self._initial), self.lbx, self.ubx)

    def unpack(self, w: np.ndarray) -> Trajectory:
        return self.layout.unpack(w)

    def pack(self, trajectory: Trajectory) -> np.ndarray:
        return self.layout.pack(trajectory)

    def term_values(self, w: np.ndarray, constants: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Each term's integral (unweighted) at a decision vector (and the constants, defaults where left out)."""
        p = np.r_[np.zeros(len(self.weight_names)), self.constant_values(constants)]
        return dict(zip(self.term_names, np.asarray(self._terms_fn(w, p), float).ravel().tolist()))

    def parameters(self, weights: Mapping[str, float], constants: Mapping[str, Any] | None = None) -> np.ndarray:
        """The NLP's parameter vector [weights, constants] from named weights and constants. A weight the problem
        has no term for must be 0 (a design table's p_Mu for the arm-only model); a missing one is an error, unless
        its term declares a default (Problem.weight_defaults: a rate term's weight from the settings, or following
        another weight). A constant left out takes its declared default."""
        weights = {**self.problem.weight_defaults(weights), **weights}
        missing = [k for k in self.weight_names if k not in weights]
        if missing:
            raise ValueError(f"problem {self.problem.name}: no value for weight(s) {missing}; its weights are "
                             f"{list(self.weight_names)}")
        stray = {k: v for k, v in weights.items() if k not in self.weight_names and v}
        if stray:
            raise ValueError(f"problem {self.problem.name} has no term weighted by {sorted(stray)}: they must be 0 "
                             f"or left out (its weights: {list(self.weight_names)})")
        return np.r_[[float(weights[k]) for k in self.weight_names], self.constant_values(constants)]

    def constant_values(self, constants: Mapping[str, Any] | None = None) -> np.ndarray:
        """The constants' part of the parameter vector: each given value, or its default."""
        constants = dict(constants or {})
        declared = {c.name: c for c in self.problem.constants}
        stray = sorted(set(constants) - set(declared))
        if stray:
            raise ValueError(f"problem {self.problem.name} has no constant(s) {stray} (its constants: "
                             f"{sorted(declared)})")
        values = []
        for name, c in declared.items():
            value = np.atleast_1d(np.asarray(constants.get(name, c.default), float)).ravel()
            if value.size != c.size or not np.all(np.isfinite(value)):
                raise ValueError(f"problem {self.problem.name}: constant {name} needs {c.size} finite values, got "
                                 f"{constants[name]!r}")
            values.append(value)
        return np.concatenate(values) if values else np.zeros(0)

    def fix_control(self, block: str, values: np.ndarray) -> None:
        """Hold the control block `block` at `values` (physical units, (size, columns) as Trajectory.controls holds
        it) in every later solve: both its bounds become the values, so IPOPT takes them as data. Why bounds and not
        another problem: a quantity that another solve decided (the exoskeleton's designed motor torques) then stays
        where every reader of a solution looks for it, its terms and constraints unchanged. Values outside the
        block's bounds are an error."""
        lower, upper = self.unpack(self.lbx), self.unpack(self.ubx)
        held = np.asarray(values, float)
        if held.shape != lower.controls[block].shape:
            raise ValueError(f"problem {self.problem.name}: control {block} is {lower.controls[block].shape} "
                             f"(size, columns), the values to hold it at are {held.shape}")
        outside = (held < lower.controls[block]) | (held > upper.controls[block])
        if outside.any():
            row, column = np.argwhere(outside)[0]
            raise ValueError(f"problem {self.problem.name}: control {block}[{row}] at column {column} would be held at "
                             f"{held[row, column]:.6g}, outside its bounds [{lower.controls[block][row, column]:.6g}, "
                             f"{upper.controls[block][row, column]:.6g}] ({int(outside.sum())} values outside)")
        lower.controls[block][...] = held
        upper.controls[block][...] = held
        self.lbx, self.ubx = self.layout.pack(lower), self.layout.pack(upper)

    # --- solving ----------------------------------------------------------------------------------------
    def solve(self, weights: Mapping[str, float], warm_start: dict | None = None,
              constants: Mapping[str, Any] | None = None) -> "Solution":
        """Solve for the weights (and `constants`, defaults where left out) from the declared initial guess or from
        `warm_start`: a Solution's `primal_dual` (x, lam_x, lam_g: a primal-dual start with IPOPT's warm-start
        options) or just {"x": ...}.

        Beware warm starts between design points at tol 1e-6: the force sharing is so flat that IPOPT may
        accept the neighbour's forces as optimal (benchmarks/ocp_levers.py --sections warm measures it)."""
        p = self.parameters(weights, constants)
        args = dict(x0=self.initial_guess(), p=p, lbx=self.lbx, ubx=self.ubx, lbg=self.collocation.lbg,
                    ubg=self.collocation.ubg)
        solver = self.solver
        if warm_start:
            args["x0"] = warm_start["x"]
            if "lam_x" in warm_start and "lam_g" in warm_start:
                args.update(lam_x0=warm_start["lam_x"], lam_g0=warm_start["lam_g"])
                solver = self._warm()
        t0 = time.perf_counter()
        sol = solver(**args)
        wall = time.perf_counter() - t0
        x = np.asarray(sol["x"]).ravel()
        weights = dict(zip(self.weight_names, p[:len(self.weight_names)].tolist()))
        constants = {name: p[rows].tolist() for name, rows in self.collocation.constant_rows.items()}
        return Solution(self, x, weights, solver.stats(), wall,
                        {"x": x, "lam_x": np.asarray(sol["lam_x"]).ravel(), "lam_g": np.asarray(sol["lam_g"]).ravel()},
                        constants)

    def _warm(self) -> ca.Function:
        """The same NLP with IPOPT's warm-start options (cheap to create: no derivatives are generated, except
        on the plain path, where nlpsol differentiates again)."""
        if self._warm_solver is None:
            self._warm_solver = ca.nlpsol("ocp_warm", "ipopt", self.nlp,
                                          {**self._opts, "ipopt": self.ipopt_options(warm=True)})
        return self._warm_solver


@dataclass
class Solution:
    ocp: OCP
    w: np.ndarray
    weights: dict[str, float]
    solver_stats: dict
    wall_s: float
    primal_dual: dict
    constants: dict = field(default_factory=dict)  # the constants' values of the solve, by name

    @property
    def success(self) -> bool:
        return bool(self.solver_stats.get("success", False))

    @property
    def status(self) -> str:
        return str(self.solver_stats.get("return_status", "unknown"))

    @property
    def iterations(self) -> int:
        return int(self.solver_stats.get("iter_count", -1))

    @cached_property
    def trajectory(self) -> Trajectory:
        """The solution by block, in physical units."""
        return self.ocp.unpack(self.w)

    @cached_property
    def terms(self) -> dict[str, float]:
        """Each objective term's integral (unweighted)."""
        return self.ocp.term_values(self.w, self.constants)
