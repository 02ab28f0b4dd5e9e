"""What OpenSim 4.6 makes of an exported model: poses, markers, muscle lengths and moment arms, mass properties.

Run in its own process (`python -m exomuscle.export.probe REQUEST.json OUT.json`), as
`exomuscle.muscles.reference` is: OpenSim's libcasadi cannot share a process with the pip casadi the rest of
exomuscle imports, and a crash inside OpenSim then cannot take the caller down. This module imports opensim,
numpy and the standard library only.

REQUEST.json: {"models": {label: path of an .osim}, "poses": {name: {coordinate: rad}},
"moment_arm_coordinates": [names],
"tables": [paths of .mot/.sto files to read back with TimeSeriesTable], optionally
"length_derivative_coordinates": [names] and "step" (rad) for -dL/dq by central differences of OpenSim's lengths}.
OUT.json: per model label, the model's coordinates, joints, bodies, muscles (class, parameters, path objects,
record labels), total mass, and per pose the marker positions in ground, the muscle lengths, moment arms and
whether a wrap object is on the path; per table its labels, times, values and header. One process serves several
models, so OpenSim is imported once.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def _opensim():
    import opensim as osim

    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    return osim


def _vec(v) -> list[float]:
    return [v.get(i) for i in range(v.size())]


def describe(osim, model, state) -> dict:
    coords = model.getCoordinateSet()
    bodies = model.getBodySet()
    muscles = model.getMuscles()
    out = {"name": model.getName(), "total_mass": model.getTotalMass(state),
           "gravity": _vec(model.getGravity()), "coordinates": {}, "bodies": {}, "muscles": {},
           "markers": [model.getMarkerSet().get(i).getName() for i in range(model.getMarkerSet().getSize())],
           "joints": {}}
    for i in range(coords.getSize()):
        c = coords.get(i)
        out["coordinates"][c.getName()] = {"range": [c.getRangeMin(), c.getRangeMax()],
                                           "default": c.getDefaultValue(), "joint": c.getJoint().getName(),
                                           "motion_type": str(c.getMotionType())}
    for i in range(model.getJointSet().getSize()):
        j = model.getJointSet().get(i)
        out["joints"][j.getName()] = {"class": j.getConcreteClassName(), "parent": j.getParentFrame().getName(),
                                      "child": j.getChildFrame().getName()}
    for i in range(bodies.getSize()):
        b = bodies.get(i)
        inertia = b.getInertia()
        out["bodies"][b.getName()] = {"mass": b.getMass(), "com": _vec(b.getMassCenter()),
                                      "moments": _vec(inertia.getMoments()), "products": _vec(inertia.getProducts())}
    for i in range(muscles.getSize()):
        m = muscles.get(i)
        gp = osim.GeometryPath.safeDownCast(m.getPath())
        pps = gp.getPathPointSet()
        labels = m.getRecordLabels()
        out["muscles"][m.getName()] = {
            "class": m.getConcreteClassName(), "max_isometric_force": m.getMaxIsometricForce(),
            "optimal_fiber_length": m.getOptimalFiberLength(), "tendon_slack_length": m.getTendonSlackLength(),
            "pennation_angle_at_optimal": m.getPennationAngleAtOptimalFiberLength(),
            "points": [[pps.get(k).getName(), pps.get(k).getConcreteClassName()] for k in range(pps.getSize())],
            "wraps": [gp.getWrapSet().get(k).getWrapObject().getName() for k in range(gp.getWrapSet().getSize())],
            "record_labels": [labels.get(k) for k in range(labels.getSize())],
            "outputs": list(m.getOutputNames()),
        }
    return out


def _set_pose(model, state, pose: dict[str, float]) -> None:
    coords = model.getCoordinateSet()
    for name, value in pose.items():
        coords.get(name).setValue(state, float(value), False)
    model.realizePosition(state)


def length_derivatives(model, state, pose: dict[str, float], coordinates: list[str], step: float) -> dict:
    """-dL/dq of every muscle by central differences of OpenSim's own lengths (rad step `step`)."""
    muscles = model.getMuscles()
    names = [muscles.get(i).getName() for i in range(muscles.getSize())]
    out = {m: {} for m in names}
    for c in coordinates:
        lengths = []
        for sign in (1.0, -1.0):
            _set_pose(model, state, {**pose, c: pose[c] + sign * step})
            lengths.append([muscles.get(i).getLength(state) for i in range(muscles.getSize())])
        for k, m in enumerate(names):
            out[m][c] = -(lengths[0][k] - lengths[1][k]) / (2 * step)
    _set_pose(model, state, pose)
    return out


def evaluate(osim, model, state, pose: dict[str, float], moment_arm_coordinates: list[str]) -> dict:
    coords = model.getCoordinateSet()
    _set_pose(model, state, pose)
    markers = model.getMarkerSet()
    out = {"q": {coords.get(i).getName(): coords.get(i).getValue(state) for i in range(coords.getSize())},
           "markers": {}, "lengths": {}, "moment_arms": {}, "wrapped": {}}
    for i in range(markers.getSize()):
        mk = markers.get(i)
        out["markers"][mk.getName()] = _vec(mk.getLocationInGround(state))
    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        m = muscles.get(i)
        out["lengths"][m.getName()] = m.getLength(state)
        out["moment_arms"][m.getName()] = {c: m.computeMomentArm(state, coords.get(c)) for c in moment_arm_coordinates}
        current = osim.GeometryPath.safeDownCast(m.getPath()).getCurrentPath(state)
        out["wrapped"][m.getName()] = any(osim.PathWrapPoint.safeDownCast(current.get(k)) is not None
                                          for k in range(current.getSize()))
    return out


def read_table(osim, path: str) -> dict:
    table = osim.TimeSeriesTable(path)
    labels = list(table.getColumnLabels())
    matrix = table.getMatrix()
    values = [[matrix.getElt(r, c) for c in range(matrix.ncol())] for r in range(matrix.nrow())]
    meta = {k: table.getTableMetaDataAsString(k) for k in table.getTableMetaDataKeys()}
    storage = osim.Storage(path)
    return {"labels": labels, "time": list(table.getIndependentColumn()), "values": values, "metadata": meta,
            "storage_in_degrees": storage.isInDegrees(), "storage_rows": storage.getSize()}


def probe_model(osim, model_path: str, request: dict) -> dict:
    model = osim.Model(str(model_path))
    state = model.initSystem()
    out = {"model": describe(osim, model, state), "poses": {}}
    for name, pose in request.get("poses", {}).items():
        out["poses"][name] = evaluate(osim, model, state, pose, request.get("moment_arm_coordinates", []))
        if request.get("length_derivative_coordinates"):
            out["poses"][name]["length_derivatives"] = length_derivatives(
                model, state, pose, request["length_derivative_coordinates"], request.get("step", 1e-6))
    return out


def probe(request: dict) -> dict:
    osim = _opensim()
    return {"opensim_version": osim.__version__,
            "models": {label: probe_model(osim, path, request) for label, path in request.get("models", {}).items()},
            "tables": {path: read_table(osim, path) for path in request.get("tables", [])}}


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        raise SystemExit("usage: python -m exomuscle.export.probe REQUEST.json OUT.json")
    request_path, out_path = argv
    Path(out_path).write_text(json.dumps(probe(json.loads(Path(request_path).read_text())), indent=1))


if __name__ == "__main__":
    main()
