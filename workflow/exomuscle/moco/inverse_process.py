"""OpenSim Moco's MocoInverse on an exported model, with the muscles made ideal force generators.

Run in its own process (`python -m exomuscle.moco.inverse_process REQUEST.json OUT.json`), as
`exomuscle.export.probe` is: OpenSim's libcasadi cannot share a process with the pip casadi the rest of exomuscle
imports. This module imports opensim and the standard library only.

The problem, each choice a request field (exomuscle.moco.request documents and checks them):
- the model: `ModOpReplaceMusclesWithPathActuators` turns each muscle into a `PathActuator` on the same path
  (rigid, no activation dynamics, no force-length-velocity, no passive force) with optimal force = the muscle's
  F_max, so its tension is control x F_max and Moco's effort Σ control² is Σ (F/F_max)². Their control bounds
  become [min_control, 1] (the muscles' own lower bound is Millard's 0.01; ours is 0);
- a reserve `CoordinateActuator` named `reserve_<coordinate>` on every coordinate, optimal force per coordinate
  (N·m per unit control), controls unbounded; MocoInverse weighs their control² by `reserves_weight` (kept at 1);
- the kinematics: the table's columns are coordinate names (`TabOpUseAbsoluteStateNames`), prescribed through
  MocoInverse's PositionMotion (a quintic spline of the table, whose derivatives give q̇, q̈);
- the time window, the number of mesh intervals (mesh_interval = window / intervals), the convergence and
  constraint tolerances, the iteration cap; everything else is MocoInverse's own (CasADi, Hermite-Simpson,
  implicit multibody dynamics, a limited-memory Hessian, forward finite differences).

REQUEST.json: {"model", "kinematics", "initial_time", "final_time", "mesh_intervals", "convergence_tolerance",
"constraint_tolerance", "max_iterations" (or null), "min_control", "reserves": {coordinate: optimal force},
"moment_arm_coordinates": [names], "solution" (optional .sto path for the MocoSolution)}.
OUT.json: {"opensim_version", "status", "success", "iterations", "objective", "solver_s" (Moco's own solver
duration), "solve_s" (wall time of MocoInverse.solve, its set-up included), "mesh_intervals", "time",
"actuators": {name: {"kind": "muscle"|"reserve", "coordinate", "optimal_force", "min_control", "max_control",
"control": [...], "actuation": [...] (OpenSim's own `actuation` output), "moment_arms": {coordinate: [...]}}},
"q": {coordinate: [...] rad}}.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

RESERVE_PREFIX = "reserve_"


def _opensim():
    import opensim as osim

    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    return osim


def ideal_model(osim, request: dict):
    """The exported model with path actuators for the muscles and a reserve on every coordinate named in
    request["reserves"] (each must exist; every coordinate of the model must be named)."""
    processor = osim.ModelProcessor(str(request["model"]))
    processor.append(osim.ModOpReplaceMusclesWithPathActuators())
    model = processor.process()
    model.initSystem()
    for i in range(model.getForceSet().getSize()):
        actuator = osim.PathActuator.safeDownCast(model.getForceSet().get(i))
        if actuator is not None:
            actuator.setMinControl(float(request["min_control"]))
            actuator.setMaxControl(1.0)
    coordinates = model.getCoordinateSet()
    names = [coordinates.get(i).getName() for i in range(coordinates.getSize())]
    reserves = request["reserves"]
    if sorted(reserves) != sorted(names):
        raise ValueError(f"reserves name {sorted(reserves)}, the model's coordinates are {sorted(names)}")
    for name in names:
        reserve = osim.CoordinateActuator(name)
        reserve.setName(RESERVE_PREFIX + name)
        reserve.setOptimalForce(float(reserves[name]))
        reserve.setMinControl(-float("inf"))
        reserve.setMaxControl(float("inf"))
        model.addForce(reserve)
    model.finalizeConnections()
    model.initSystem()
    return model


def inverse_problem(osim, model, request: dict):
    inverse = osim.MocoInverse()
    inverse.setModel(osim.ModelProcessor(model))
    table = osim.TableProcessor(str(request["kinematics"]))
    table.append(osim.TabOpUseAbsoluteStateNames())
    inverse.setKinematics(table)
    inverse.set_kinematics_allow_extra_columns(False)
    t0, tf = float(request["initial_time"]), float(request["final_time"])
    inverse.set_initial_time(t0)
    inverse.set_final_time(tf)
    # Moco takes ceil(window / mesh_interval) intervals: a hair over the exact quotient keeps rounding from adding one
    inverse.set_mesh_interval((tf - t0) / int(request["mesh_intervals"]) * (1 + 1e-9))
    inverse.set_convergence_tolerance(float(request["convergence_tolerance"]))
    inverse.set_constraint_tolerance(float(request["constraint_tolerance"]))
    if request.get("max_iterations") is not None:
        inverse.set_max_iterations(int(request["max_iterations"]))
    inverse.append_output_paths(".*\\|actuation")
    return inverse


def _column(table, label: str) -> list[float]:
    return [float(v) for v in table.getDependentColumn(label).to_numpy()]


def moment_arms(osim, model, solution, names: list[str], coordinates: list[str]) -> dict:
    """Each actuator's moment arm about each coordinate along the solution (OpenSim's computeMomentArm)."""
    state = model.initSystem()
    coordinate_set = model.getCoordinateSet()
    q_labels = {c: f"{coordinate_set.get(c).getAbsolutePathString()}/value" for c in
                [coordinate_set.get(i).getName() for i in range(coordinate_set.getSize())]}
    states = solution.exportToStatesTable()
    q = {c: _column(states, label) for c, label in q_labels.items()}
    out = {n: {c: [] for c in coordinates} for n in names}
    for k in range(states.getNumRows()):
        for c, values in q.items():
            coordinate_set.get(c).setValue(state, values[k], False)
        model.realizePosition(state)
        for n in names:
            actuator = osim.PathActuator.safeDownCast(model.getForceSet().get(n))
            for c in coordinates:
                out[n][c].append(actuator.computeMomentArm(state, coordinate_set.get(c)))
    return out, q


def solve(request: dict) -> dict:
    osim = _opensim()
    model = ideal_model(osim, request)
    inverse = inverse_problem(osim, model, request)
    start = time.perf_counter()
    result = inverse.solve()
    solve_s = time.perf_counter() - start
    solution = result.getMocoSolution()
    solution.unseal()
    if request.get("solution"):
        solution.write(str(request["solution"]))
    outputs = result.getOutputs()
    times = [float(t) for t in solution.getTimeMat()]
    forces = model.getForceSet()
    actuators = {}
    for i in range(forces.getSize()):
        force = forces.get(i)
        path = osim.PathActuator.safeDownCast(force)
        reserve = osim.CoordinateActuator.safeDownCast(force)
        if path is None and reserve is None:
            continue
        actuator = path if path is not None else reserve
        name = actuator.getName()
        actuators[name] = {
            "kind": "muscle" if path is not None else "reserve",
            "coordinate": reserve.getCoordinate().getName() if reserve is not None else None,
            "optimal_force": actuator.getOptimalForce(), "min_control": actuator.getMinControl(),
            "max_control": actuator.getMaxControl(),
            "control": [float(v) for v in solution.getControlMat(actuator.getAbsolutePathString())],
            "actuation": _column(outputs, f"{actuator.getAbsolutePathString()}|actuation"),
        }
    muscles = [n for n, a in actuators.items() if a["kind"] == "muscle"]
    arms, q = moment_arms(osim, model, solution, muscles, list(request.get("moment_arm_coordinates", [])))
    for n in muscles:
        actuators[n]["moment_arms"] = arms[n]
    return {"opensim_version": osim.__version__, "status": solution.getStatus(), "success": solution.success(),
            "iterations": solution.getNumIterations(), "objective": solution.getObjective(),
            "solver_s": solution.getSolverDuration(), "solve_s": solve_s, "mesh_intervals": len(times) // 2,
            "time": times, "actuators": actuators, "q": q}


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        raise SystemExit("usage: python -m exomuscle.moco.inverse_process REQUEST.json OUT.json")
    request_path, out_path = argv
    Path(out_path).write_text(json.dumps(solve(json.loads(Path(request_path).read_text()))))


if __name__ == "__main__":
    main()
