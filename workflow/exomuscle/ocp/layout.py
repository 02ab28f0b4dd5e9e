"""The one owner of the decision vector: where every block of the problem sits in the NLP's variables.

w = [vec X, vec XC, vec A, vec U, Z], column-major: X the states at the N+1 mesh nodes, XC the states at the P
collocation points, A the algebraic variables at the collocation points, U the controls at their columns, Z the
parameters (time-invariant, one column, last so that every point's local variables map monotonically onto w); in
each matrix the blocks are stacked in declaration order. Packing, unpacking, bounds, the initial guess and
the per-point index tables of the structured derivatives all come from here, so no other module computes an
offset. The NLP sees each block divided by its scale; everything outside it is in physical units.
"""
from __future__ import annotations

from collections.abc import Iterator, Mapping

import casadi as ca
import numpy as np

from exomuscle.ocp.grid import RadauGrid
from exomuscle.ocp.parts import Block, Problem

KINDS = ("X", "XC", "A", "U", "Z")


class _Blocks(Mapping):
    """Views (size, columns) of the blocks of one or two matrices, by block name: writable in place."""

    def __init__(self, matrices: dict[str, np.ndarray], rows: dict[str, tuple[str, slice]]):
        self._matrices, self._rows = matrices, rows

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._rows:
            raise KeyError(f"no block {name!r} here; blocks: {list(self._rows)}")
        kind, rows = self._rows[name]
        return self._matrices[kind][rows]

    def __iter__(self) -> Iterator[str]:
        return iter(self._rows)

    def __len__(self) -> int:
        return len(self._rows)


class Trajectory:
    """A decision vector in physical units, by block: `nodes` (states at the mesh nodes), `points` (states and
    algebraic variables at the collocation points), `controls` (at their columns), each (size, columns), and
    `parameters` (size, 1)."""

    def __init__(self, layout: "Layout", matrices: dict[str, np.ndarray]):
        self.layout = layout
        self.matrices = matrices
        self.nodes = _Blocks(matrices, {b.name: ("X", layout.rows[b.name]) for b in layout.problem.states})
        self.points = _Blocks(matrices, {**{b.name: ("XC", layout.rows[b.name]) for b in layout.problem.states},
                                         **{b.name: ("A", layout.rows[b.name]) for b in layout.problem.algebraic}})
        self.controls = _Blocks(matrices, {b.name: ("U", layout.rows[b.name]) for b in layout.problem.controls})
        self.parameters = _Blocks(matrices, {b.name: ("Z", layout.rows[b.name]) for b in layout.problem.parameters})

    def states_at_state_times(self, block: str) -> np.ndarray:
        """(size, 1 + P): the state at the first node and every collocation point (RadauGrid.state_times)."""
        return np.hstack([self.nodes[block][:, :1], self.points[block]])

    def controls_at_points(self, block: str) -> np.ndarray:
        """(size, P): the control acting at each collocation point."""
        return self.controls[block][:, self.layout.grid.control_of_point]

    def copy(self) -> "Trajectory":
        return Trajectory(self.layout, {k: m.copy() for k, m in self.matrices.items()})


class Layout:
    def __init__(self, problem: Problem, grid: RadauGrid):
        self.problem, self.grid = problem, grid
        N, P = grid.n_intervals, grid.n_points
        self.rows: dict[str, slice] = {}
        self.sizes = {}
        for kind, blocks in (("X", problem.states), ("A", problem.algebraic), ("U", problem.controls),
                             ("Z", problem.parameters)):
            start = 0
            for b in blocks:
                self.rows[b.name] = slice(start, start + b.size)
                start += b.size
            self.sizes[kind] = start
        self.sizes["XC"] = self.sizes["X"]
        self.nx, self.na, self.nu, self.nz = self.sizes["X"], self.sizes["A"], self.sizes["U"], self.sizes["Z"]
        self.shapes = {"X": (self.nx, N + 1), "XC": (self.nx, P), "A": (self.na, P), "U": (self.nu, grid.n_controls),
                       "Z": (self.nz, 1)}
        self.offsets, start = {}, 0
        for kind in KINDS:
            self.offsets[kind] = start
            start += int(np.prod(self.shapes[kind]))
        self.n_w = start
        self.scales = {"X": self._stack(problem.states, "scale"), "A": self._stack(problem.algebraic, "scale"),
                       "U": self._stack(problem.controls, "scale"), "Z": self._stack(problem.parameters, "scale")}
        self.scales["XC"] = self.scales["X"]
        self.scaled = any(b.scaled for b in self._blocks())

    @staticmethod
    def _stack(blocks: tuple[Block, ...], attribute: str) -> np.ndarray:
        return np.concatenate([getattr(b, attribute) for b in blocks]) if blocks else np.zeros(0)

    # --- vectors <-> blocks --------------------------------------------------------------------------------
    def unpack(self, w: np.ndarray) -> Trajectory:
        """The blocks of a decision vector, in physical units."""
        w = np.asarray(w, float).ravel()
        if w.size != self.n_w:
            raise ValueError(f"decision vector of size {w.size}, the problem has {self.n_w} variables")
        matrices = {}
        for kind in KINDS:
            start, shape = self.offsets[kind], self.shapes[kind]
            m = w[start:start + shape[0] * shape[1]].reshape(shape, order="F")
            matrices[kind] = m * self.scales[kind][:, None] if self.scaled else m.copy()
        return Trajectory(self, matrices)

    def pack(self, trajectory: Trajectory) -> np.ndarray:
        """The decision vector of a trajectory, the inverse of `unpack`."""
        parts = []
        for kind in KINDS:
            m = np.asarray(trajectory.matrices[kind], float)
            if m.shape != self.shapes[kind]:
                raise ValueError(f"{kind} has shape {m.shape}, expected {self.shapes[kind]}")
            parts.append((m / self.scales[kind][:, None] if self.scaled else m).ravel(order="F"))
        return np.concatenate(parts)

    def symbols(self, w: ca.MX) -> dict[str, ca.MX]:
        """The matrices X, XC, A, U as views of the symbolic decision vector (NLP units)."""
        out = {}
        for kind in KINDS:
            start, (rows, cols) = self.offsets[kind], self.shapes[kind]
            out[kind] = ca.reshape(w[start:start + rows * cols], rows, cols)
        return out

    def filled(self, per_block: Mapping[str, np.ndarray]) -> Trajectory:
        """A trajectory whose every block is given, in physical units, as (size, columns) or broadcastable."""
        matrices = {kind: np.zeros(self.shapes[kind]) for kind in KINDS}
        traj = Trajectory(self, matrices)
        for view in (traj.nodes, traj.points, traj.controls, traj.parameters):
            for name in view:
                key = (name, view is traj.nodes)
                view[name][:] = per_block[key] if key in per_block else per_block[name]
        return traj

    # --- bounds and the initial guess ---------------------------------------------------------------------
    def bounds(self, fixed_initial_state: np.ndarray | None = None, fixed_final_state: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """lbx, ubx (NLP units); with `fixed_initial_state` (physical, nx) the first node is fixed there, with
        `fixed_final_state` the last one."""
        lower = {b.name: b.lower[:, None] for b in self._blocks()}
        upper = {b.name: b.upper[:, None] for b in self._blocks()}
        lbx, ubx = self.pack(self.filled(lower)), self.pack(self.filled(upper))
        scale = self.scales["X"] if self.scaled else 1.0
        for node, state in ((0, fixed_initial_state), (self.grid.n_intervals, fixed_final_state)):
            if state is not None:
                rows = slice(self.offsets["X"] + self.nx * node, self.offsets["X"] + self.nx * (node + 1))
                lbx[rows] = ubx[rows] = state / scale
        return lbx, ubx

    def initial_guess(self, sample) -> Trajectory:
        """Every block's own initial guess from the task data (`sample(times)` -> dict of (times, k) arrays)."""
        g = self.grid
        at = {"nodes": sample(g.t_nodes), "points": sample(g.t_points), "controls": sample(g.control_times)}
        values = {}
        for b in self.problem.states:
            values[(b.name, True)] = _column_major(b, at["nodes"])
            values[(b.name, False)] = _column_major(b, at["points"])
        for b in self.problem.algebraic:
            values[b.name] = _column_major(b, at["points"])
        for b in self.problem.controls:
            values[b.name] = _column_major(b, at["controls"])
        first = sample(g.t_nodes[:1])
        for b in self.problem.parameters:
            values[b.name] = _column_major(b, first)
        return self.filled(values)

    def _blocks(self) -> tuple[Block, ...]:
        return self.problem.states + self.problem.algebraic + self.problem.controls + self.problem.parameters

    # --- index tables of the structured derivatives -------------------------------------------------------
    def point_columns(self) -> np.ndarray:
        """(P, nx + na + nu + nz): index in w of each variable y = [x, a, u, z] of every collocation point (z, the
        parameters, the same columns at every point). The local order maps monotonically onto w's (XC, A, U, Z)
        blocks, so an upper-triangular block stays upper-triangular."""
        pt = np.arange(self.grid.n_points)[:, None]
        o = self.offsets
        return np.hstack([o["XC"] + self.nx * pt + np.arange(self.nx), o["A"] + self.na * pt + np.arange(self.na),
                          o["U"] + self.nu * self.grid.control_of_point[:, None] + np.arange(self.nu),
                          np.broadcast_to(o["Z"] + np.arange(self.nz), (self.grid.n_points, self.nz))])

    def derivative_columns(self, point: int) -> tuple[np.ndarray, np.ndarray]:
        """For the nx state components at one collocation point: the index in w of each one's time derivative
        (a state at that point, or an algebraic variable there), and that variable's scale."""
        cols, scales = np.zeros(self.nx, int), np.ones(self.nx)
        for s in self.problem.states:
            target = self.problem.block(s.derivative)
            rows = np.arange(self.rows[s.name].start, self.rows[s.name].stop)
            t_rows = np.arange(self.rows[target.name].start, self.rows[target.name].stop)
            if target.name in {b.name for b in self.problem.states}:
                cols[rows] = self.offsets["XC"] + self.nx * point + t_rows
            else:
                cols[rows] = self.offsets["A"] + self.na * point + t_rows
            scales[rows] = target.scale
        return cols, scales


def _column_major(block: Block, sample: Mapping[str, np.ndarray]) -> np.ndarray:
    value = np.asarray(block.initial(sample), float)
    n = len(sample["time"])
    if value.shape != (n, block.size):
        raise ValueError(f"block {block.name}: initial guess of shape {value.shape}, expected {(n, block.size)}")
    return value.T
