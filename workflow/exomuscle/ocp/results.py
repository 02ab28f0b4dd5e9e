"""What one solve produces: its trajectories (CSV and OpenSim .sto) and stats.json, all from the declarations.

stats.json holds the solver's status, iteration count and times, the weights and each objective term by name
(plain and weighted), and every response the problem's parts declare (for the study's models: RMSE_traj,
rRMSE_Q, rRMS_FM and the residual elbow torque, see ocp.study_models). A solve that did not converge keeps
every output, with `success: false` and IPOPT's status.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_sto, write_table_csv, write_text_atomic
from exomuscle.ocp.engine import OCP, Solution


def objective(sol: Solution) -> dict:
    """Each term's integral, weighted, and the total p · terms."""
    terms = sol.terms
    weighted = {name: sol.weights[t.weight] * terms[name] for name, t in zip(terms, sol.ocp.problem.objective_terms)}
    return {**terms, "weighted": weighted, "total": float(sum(weighted.values()))}


def responses(ocp: OCP, sol: Solution) -> dict:
    """The objective and every declared response of the problem's parts."""
    out = {"objective": objective(sol)}
    for response in ocp.problem.responses:
        out.update(response(sol))
    return out


def stats(ocp: OCP, sol: Solution, task: str, extra: dict | None = None) -> dict:
    s = sol.solver_stats
    tr = ocp.transcription
    return {
        "task": task, **ocp.problem.info, "problem": ocp.problem.name,
        "status": sol.status, "success": sol.success, "iter": sol.iterations,
        "wall_s": sol.wall_s, "ipopt_wall_s": float(s.get("t_wall_total", np.nan)), "build_s": ocp.build_s,
        "weights": dict(sol.weights), **({"constants": sol.constants} if sol.constants else {}),
        "n_intervals": tr.n_intervals, "degree": tr.degree, "controls": tr.controls,
        "n_variables": ocp.nlp_size[0], "n_constraints": ocp.nlp_size[1],
        **responses(ocp, sol), **(extra or {}),
    }


def state_table(ocp: OCP, sol: Solution) -> pd.DataFrame:
    """time, then every state block's CSV columns, at the first node and every collocation point."""
    columns = {"time": ocp.grid.state_times}
    for block in ocp.problem.states:
        if block.columns:
            values = sol.trajectory.states_at_state_times(block.name)
            columns.update(dict(zip(block.columns, values)))
    return pd.DataFrame(columns)


def control_table(ocp: OCP, sol: Solution) -> pd.DataFrame:
    """Where each control acts (the collocation point, or the interval's midpoint with its bounds), then every
    control block's CSV columns."""
    g = ocp.grid
    columns = {"time": g.control_times}
    if g.controls == "interval":
        columns.update(time_start=g.t_nodes[:-1], time_end=g.t_nodes[1:])
    for block in ocp.problem.controls:
        if block.columns:
            columns.update(dict(zip(block.columns, sol.trajectory.controls[block.name])))
    return pd.DataFrame(columns)


def acting_control(states: pd.DataFrame, controls: pd.DataFrame) -> np.ndarray:
    """Row of `controls` acting at each state time: the collocation point's own (the first node takes the first),
    or, for controls written with time_start/time_end, the interval's. A Radau interval's last point is its end
    node, so a node belongs to the interval it ends (a state time at most 1e-9 s past a control's time, CSV
    rounding, still belongs to it)."""
    acts_until = controls["time_end" if "time_end" in controls else "time"].to_numpy() + 1e-9
    return np.clip(np.searchsorted(acts_until, states["time"].to_numpy()), 0, len(controls) - 1)


def acting_controls(states: pd.DataFrame, controls: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    """time and the named control columns acting at each state time (e.g. the muscle forces, N)."""
    acting = controls[list(columns)].iloc[acting_control(states, controls)].reset_index(drop=True)
    return pd.concat([states[["time"]].reset_index(drop=True), acting], axis=1)


def write_solve(ocp: OCP, sol: Solution, out_dir: str | Path, task: str, extra: dict | None = None) -> dict:
    """states.csv/.sto, controls.csv/.sto and stats.json of one solve; returns the stats."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_table_csv(out / "states.csv", state_table(ocp, sol))
    traj = sol.trajectory
    states = {c: v for b in ocp.problem.states if b.sto_columns
              for c, v in zip(b.sto_columns, traj.states_at_state_times(b.name))}
    write_sto(out / "states.sto", ocp.grid.state_times, states, name="exomuscle_ocp_states")
    write_table_csv(out / "controls.csv", control_table(ocp, sol))
    controls = {c: v for b in ocp.problem.controls if b.sto_columns
                for c, v in zip(b.sto_columns, traj.controls[b.name])}
    write_sto(out / "controls.sto", ocp.grid.control_times, controls, name="exomuscle_ocp_controls")
    record = stats(ocp, sol, task, extra)
    write_text_atomic(out / "stats.json", json.dumps(record, indent=1))
    return record
