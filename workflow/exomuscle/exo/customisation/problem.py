"""The geometric customisation (Eq. 5.1–5.3): the dimensions l_E and every frame's dependent coordinates q_v that
minimise Σ_frames p_loop·L_c + p_dist·D, L_c = ½ hᵀh, D = Σ α_i d_i, with collision gaps ≥ 0, the joints in their
ranges, the four-bar's cranks parallel and the gas spring within its stroke: one IPOPT problem over the frames of
several tasks together (CasADi, exact Hessian).

What L_c means for this device: its loops are square (14 coordinates, 14 equations) and close exactly wherever
h_v is regular and the joints are in range, so for any admissible l_E the penalty could be driven to zero. The
residual at the optimum is the closure the device gives up, with its joints held in range, to sit nearer the
body: the brace error the penalty formulation tolerates (the study's 5.70 mm). The exact closure of the customised
device (Newton, `loop.Loop`) is checked separately on every frame.

Continuity (the study's "continuity between specific exoskeleton joints", chapter 5.1.2): the frames of one task
follow each other, so each of `continuity_joints` may change by at most `continuity_max_step` (rad) between
consecutive frames of a task in the NLP. Every frame's q_v is otherwise free, and the redundant yaw chain (q2-q4)
could close a frame on another branch than its neighbours (a device that jumps between frames); the bound keeps
the chain on one branch along the task. Frames of different tasks are not tied.

A small regularisation p_reg Σ((l − l_ini)/l_ini)² keeps the dimensions nothing else sees (the forearm module's,
the four-bar's lengths away from the stroke's bounds) at their initial values, so the optimum is unique.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from exomuscle.exo.customisation.proximity import DISTANCES, BodyVolumes, Proximity
from exomuscle.exo.device.architecture import FOUR_BAR, parametric_device
from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.dimensions import DIMENSIONS, Alignment
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.model.definition import Model
from exomuscle.model.symbolic import SymbolicModel

DEFAULT_IPOPT = {"tol": 1e-8, "max_iter": 3000, "print_level": 0, "mumps_scaling": 0, "linear_solver": "mumps"}


@dataclass(frozen=True)
class CustomisationSettings:
    p_loop: float = 1.0e4
    p_dist: float = 1.0
    alpha: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0, 5.0, 5.0, 1.0)  # d1..d8; the shoulder axes' d6-7 at 5
    regularisation: float = 1.0e-6
    frames_per_task: int = 12
    dimension_bounds: tuple[float, float] = (0.5, 2.0)  # ratios of the initial dimensions
    fixed: tuple[str, ...] = ()  # dimensions held at their initial values
    yaw_reach_margin: float = 0.005  # m: yaw links longer than half the rail-to-bearing depth by at least this
    clearance: float = 0.0  # m: the NLP's frames keep every gap at least this, a margin for the frames between
    yaw_reach_fraction: float = 0.95  # on every frame, |P2 P4| (top view) at most this share of the links' reach
    gas_spring_length: tuple[float, float] = (0.0, np.inf)  # m, its admissible length (closed, extended)
    landmarks: dict = field(default_factory=lambda: {"c7": "C7", "ts": "SCAP_TS"})
    volumes: BodyVolumes = BodyVolumes()
    smoothing: float = 1.0e-5  # m, the ε of the distances' smooth norms
    continuity_joints: tuple[str, ...] = ("girdle_yaw_1", "girdle_yaw_2", "girdle_yaw_3")
    continuity_max_step: float = 0.5  # rad between consecutive frames of one task
    brace_error_max: float = np.inf  # m: the largest brace error any frame's penalised closure may keep
    refinement_rounds: int = 0  # times the frames over brace_error_max are added to the NLP and it is solved again
    ipopt: dict = field(default_factory=dict)

    def __post_init__(self):
        if len(self.alpha) != len(DISTANCES):
            raise ValueError(f"alpha needs {len(DISTANCES)} weights (d1..d8), got {len(self.alpha)}")
        unknown = set(self.fixed) - set(DIMENSIONS)
        if unknown:
            raise KeyError(f"fixed: unknown dimensions {sorted(unknown)}")
        if not self.brace_error_max > 0:
            raise ValueError(f"exo.customisation.brace_error_max_m must be > 0, got {self.brace_error_max}")
        if self.refinement_rounds < 0:
            raise ValueError(f"exo.customisation.refinement_rounds must be >= 0, got {self.refinement_rounds}")

    @classmethod
    def from_config(cls, cfg: dict) -> "CustomisationSettings":
        """The `exo.customisation` config section (SI units, lengths in m)."""
        cfg = dict(cfg)
        vol = cfg.pop("volumes", {})
        stroke = cfg.pop("gas_spring_length_m", None)
        out = dict(cfg)
        out["alpha"] = tuple(float(a) for a in cfg.get("alpha", cls.alpha))
        out["dimension_bounds"] = tuple(cfg.get("dimension_bounds", cls.dimension_bounds))
        out["fixed"] = tuple(cfg.get("fixed", ()))
        if "yaw_reach_margin_m" in out:
            out["yaw_reach_margin"] = out.pop("yaw_reach_margin_m")
        if "clearance_m" in out:
            out["clearance"] = out.pop("clearance_m")
        if "yaw_reach_fraction" in cfg:
            out["yaw_reach_fraction"] = float(cfg["yaw_reach_fraction"])
        if "smoothing_m" in out:
            out["smoothing"] = out.pop("smoothing_m")
        if "continuity_joints" in out:
            out["continuity_joints"] = tuple(out["continuity_joints"])
        if "continuity_max_step_rad" in out:
            out["continuity_max_step"] = float(out.pop("continuity_max_step_rad"))
        if "brace_error_max_m" in out:
            out["brace_error_max"] = float(out.pop("brace_error_max_m"))
        if stroke is not None:
            out["gas_spring_length"] = tuple(float(x) for x in stroke)
        vol = dict(vol)
        for key in ("link_radius", "motor_radius"):
            if f"{key}_m" in vol:
                vol[key] = vol.pop(f"{key}_m")
        out["volumes"] = BodyVolumes(**vol)
        return cls(**out)


class Customisation:
    """The per-frame terms of Eq. 5.1 as one CasADi function of (q_u, q_v, l), and the NLPs built from it."""

    def __init__(self, model: Model, user: SymbolicModel, settings: CustomisationSettings,
                 alignment: Alignment | None = None, flexion_drive: str = FOUR_BAR):
        self.model, self.user, self.settings = model, user, settings
        self.names = list(DIMENSIONS)
        self.l = ca.SX.sym("l_E", len(self.names))
        device, geometry = parametric_device(model, {n: self.l[i] for i, n in enumerate(self.names)}, alignment,
                                             flexion_drive)
        self.device: Device = device
        self.sdev = SymbolicDevice(device, user)
        self.proximity = Proximity(model, user, self.sdev, geometry, settings.volumes, settings.landmarks,
                                   settings.smoothing)
        q_u, q_v = user.q, self.sdev.q_v
        h = self.sdev.h_expr
        d = self.proximity.distances(smooth=True)
        gaps, self.gap_labels = self.proximity.gaps()
        alpha = ca.DM(settings.alpha)
        L_c = 0.5 * ca.dot(h, h)
        D = ca.dot(alpha, d)
        j = device.joint_index
        parallel = (q_v[j("shoulder_flexion_rear_crank")] - q_v[j("shoulder_flexion_crank")]
                    if flexion_drive == FOUR_BAR else ca.SX(0, 1))
        spring = device.tension_springs[0]
        spring_length = ca.norm_2(self.sdev.link_point(spring.link_a, spring.point_a)
                                  - self.sdev.link_point(spring.link_b, spring.point_b))
        # the yaw chain's stretch: the top-view span P2-P4 over the two links' reach, kept below
        # yaw_reach_fraction so the planar 3R never reaches its straight, singular, configuration between frames
        span = self.sdev.link_pose("aa_bracket")[1] - self.sdev.link_pose("shoulder_slider")[1]
        stretch = ca.sqrt(span[0] ** 2 + span[2] ** 2) / (2 * self.l[self.names.index("yaw_link_length")])
        self.n_gaps, self.n_parallel = gaps.numel(), parallel.numel()
        args = [q_u, q_v, self.l]
        self.terms = ca.Function("customisation_terms", args, [L_c, D, h, d, gaps, parallel, spring_length, stretch],
                                 ["q_u", "q_v", "l"],
                                 ["L_c", "D", "h", "d", "gaps", "parallel", "spring_length", "stretch"])
        self.exact_distances = ca.Function("distances", args, [self.proximity.distances(smooth=False)])
        self.lower, self.upper = device.lower, device.upper
        unknown = [n for n in settings.continuity_joints if n not in device.coordinate_names]
        if unknown:
            raise KeyError(f"exo.customisation.continuity_joints: no device joints {unknown}; joints: "
                           f"{device.coordinate_names}")
        if settings.continuity_max_step < 0:
            raise ValueError(f"exo.customisation.continuity_max_step_rad must be >= 0, got "
                             f"{settings.continuity_max_step}")
        self.continuity_rows = [device.joint_index(n) for n in settings.continuity_joints]

    # --- bounds on the dimensions ---------------------------------------------------------------------------
    def dimension_bounds(self, l0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.settings.dimension_bounds
        lb, ub = lo * l0, hi * l0
        for i, n in enumerate(self.names):
            if n in self.settings.fixed:
                lb[i] = ub[i] = l0[i]
        return lb, ub

    def _global_constraint(self):
        """yaw_link_length − rail_to_bearing_depth / 2 ≥ margin: the yaw links reach the bearing."""
        i, k = self.names.index("yaw_link_length"), self.names.index("rail_to_bearing_depth")
        return self.l[i] - self.l[k] / 2

    # --- the NLP ----------------------------------------------------------------------------------------------
    def continuity_pairs(self, segments: list[int] | None, n: int) -> list[tuple[int, int]]:
        """Consecutive frames (k, k+1) of each task, the frames stacked task after task (`segments`: each task's
        frame count; None: one task)."""
        segments = [n] if segments is None else list(segments)
        if sum(segments) != n or min(segments, default=1) < 1:
            raise ValueError(f"segments {segments} do not split the {n} frames into tasks")
        starts = np.concatenate([[0], np.cumsum(segments)[:-1]])
        return [(int(a) + k, int(a) + k + 1) for a, m in zip(starts, segments) for k in range(m - 1)]

    def solve(self, q_u: np.ndarray, q_v0: np.ndarray, l0: np.ndarray, segments: list[int] | None = None,
              l_start: np.ndarray | None = None) -> dict:
        """Eq. 5.1 over frames q_u (N, n_u) from q_v0 (N, n_v) and l0 (the initial dimensions, also the
        regularisation's centre and the bounds' reference; `l_start` starts l elsewhere, e.g. at an earlier
        round's optimum); `segments` splits the frames into tasks for the continuity bounds. Returns l, q_v, the
        objective's terms, IPOPT's record."""
        s = self.settings
        q_u, q_v0 = np.atleast_2d(q_u), np.atleast_2d(q_v0)
        n, nv, nl = q_u.shape[0], self.sdev.n_v, len(self.names)
        pairs = self.continuity_pairs(segments, n) if self.continuity_rows else []
        L = ca.MX.sym("l", nl)
        Qv = ca.MX.sym("q_v", nv, n)
        Qu = ca.MX.sym("q_u", q_u.shape[1], n)
        terms = self.terms.map(n, "serial")
        L_c, D, _, _, gaps, parallel, spring, stretch = terms(Qu, Qv, ca.repmat(L, 1, n))
        l0 = np.asarray(l0, float)
        reg = s.regularisation * ca.sumsqr((L - l0) / np.abs(l0))
        loop_term, dist_term = s.p_loop * ca.sum2(L_c), s.p_dist * ca.sum2(D)
        f = loop_term + dist_term + reg
        yaw = ca.Function("yaw", [self.l], [self._global_constraint()])(L)
        steps = [Qv[r, b] - Qv[r, a] for a, b in pairs for r in self.continuity_rows]
        g = ca.vertcat(ca.vec(gaps), ca.vec(parallel), ca.vec(spring), ca.vec(stretch), yaw, *steps)
        step = np.full(len(steps), s.continuity_max_step)
        lbg = np.concatenate([np.full(gaps.numel(), s.clearance), np.zeros(parallel.numel()),
                              np.full(n, s.gas_spring_length[0]), np.zeros(n), [s.yaw_reach_margin], -step])
        ubg = np.concatenate([np.full(gaps.numel(), np.inf), np.zeros(parallel.numel()),
                              np.full(n, s.gas_spring_length[1]), np.full(n, s.yaw_reach_fraction), [np.inf], step])
        lbl, ubl = self.dimension_bounds(l0.copy())
        x = ca.vertcat(L, ca.vec(Qv))
        lbx = np.concatenate([lbl, np.tile(self.lower, n)])
        ubx = np.concatenate([ubl, np.tile(self.upper, n)])
        # vec(Qv) stacks the columns of (n_v, N): frame after frame, as q_v0 (N, n_v) row by row
        start = l0 if l_start is None else np.asarray(l_start, float)
        x0 = np.concatenate([np.clip(start, lbl, ubl), np.asarray(q_v0, float).ravel()])
        opts = {"ipopt": {**DEFAULT_IPOPT, **s.ipopt}, "print_time": False}
        solver = ca.nlpsol("customisation", "ipopt", {"x": x, "p": ca.vec(Qu), "f": f, "g": g}, opts)
        parts = ca.Function("parts", [x, ca.vec(Qu)], [loop_term, dist_term, reg])
        t0 = time.perf_counter()
        sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=q_u.ravel())
        wall = time.perf_counter() - t0
        stats = solver.stats()
        xs = np.asarray(sol["x"]).ravel()
        loop_v, dist_v, reg_v = (float(v) for v in parts(xs, q_u.ravel()))
        return {"l": xs[:nl], "q_v": xs[nl:].reshape(n, nv), "objective": float(sol["f"]),
                "loop_term": loop_v, "distance_term": dist_v, "regularisation_term": reg_v,
                "status": stats["return_status"], "success": bool(stats["success"]),
                "iter_count": int(stats["iter_count"]), "wall_s": wall, "frames": n,
                "variables": int(x.numel()), "constraints": int(g.numel())}

    def frame_solver(self):
        """One frame's Eq. 5.1 at given dimensions (p = [q_u; l]): the penalised closure on any frame, warm-started
        from Newton's exact closure, with the NLP's per-frame constraints (gaps, parallel cranks, spring stroke,
        yaw stretch) and its continuity bound to the previous frame of the task (`previous`, the frame checked before
        it; None for a task's first). The customisation's problem decouples into these once l_E is fixed. Without
        the continuity bound IPOPT can leave the exact closure, where the yaw chain is nearly straight, for the
        chain's other branch: a worse local optimum, the brace opened by millimetres (the jump the NLP's bound
        forbids between its own frames)."""
        s = self.settings
        q_v = ca.SX.sym("q_v", self.sdev.n_v)
        p = ca.vertcat(self.user.q, self.l)
        L_c, D, _, _, gaps, parallel, spring, stretch = self.terms(self.user.q, q_v, self.l)
        g = ca.vertcat(gaps, parallel, spring, stretch)
        solver = ca.nlpsol("frame", "ipopt", {"x": q_v, "p": p, "f": s.p_loop * L_c + s.p_dist * D, "g": g},
                           {"ipopt": {**DEFAULT_IPOPT, **s.ipopt}, "print_time": False})
        lbg = np.concatenate([np.zeros(self.n_gaps), np.zeros(self.n_parallel), [s.gas_spring_length[0]], [0.0]])
        ubg = np.concatenate([np.full(self.n_gaps, np.inf), np.zeros(self.n_parallel), [s.gas_spring_length[1]],
                              [s.yaw_reach_fraction]])
        rows = self.continuity_rows

        def solve(q_u, l, q_v0, previous=None):
            lbx, ubx = self.lower.copy(), self.upper.copy()
            if previous is not None and rows:
                lbx[rows] = np.maximum(lbx[rows], previous[rows] - s.continuity_max_step)
                ubx[rows] = np.minimum(ubx[rows], previous[rows] + s.continuity_max_step)
            x0 = np.clip(q_v0, lbx, ubx)
            sol = solver(x0=x0, p=np.concatenate([q_u, l]), lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
            return np.asarray(sol["x"]).ravel(), solver.stats()["return_status"]

        return solve

    def evaluate(self, q_u: np.ndarray, q_v: np.ndarray, l: np.ndarray) -> dict[str, np.ndarray]:
        """Per frame: h (N, n_h), exact distances (N, 8), gaps (N, n_g), spring length (N,), L_c and D (N,)."""
        out = {k: [] for k in ("h", "d", "gaps", "spring_length", "L_c", "D", "parallel", "stretch")}
        for qu, qv in zip(np.atleast_2d(q_u), np.atleast_2d(q_v)):
            L_c, D, h, _, gaps, par, spring, stretch = (np.asarray(x).ravel() for x in self.terms(qu, qv, l))
            out["stretch"].append(float(stretch[0]))
            out["h"].append(h)
            out["d"].append(np.asarray(self.exact_distances(qu, qv, l)).ravel())
            out["gaps"].append(gaps)
            out["spring_length"].append(float(spring[0]))
            out["L_c"].append(float(L_c[0]))
            out["D"].append(float(D[0]))
            out["parallel"].append(par)
        return {k: np.array(v) for k, v in out.items()}


def cut_errors(device: Device, h: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
    """Per cut, from residual rows h (N, n_h): the position error (m, norm of its position equations) and, for a
    body cut, the orientation error (rad, asin of the norm of its sin-angle vector)."""
    out, row = {}, 0
    for cut in device.cuts:
        comps = np.array(cut.components)
        block = np.atleast_2d(h)[:, row:row + cut.n_equations]
        row += cut.n_equations
        pos = block[:, comps < 3]
        rot = block[:, comps >= 3]
        out[cut.name] = {"position": np.linalg.norm(pos, axis=1),
                         "orientation": np.arcsin(np.clip(np.linalg.norm(rot, axis=1), 0, 1)) if rot.size
                         else np.full(block.shape[0], np.nan)}
    return out
