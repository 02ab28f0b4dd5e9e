"""OpenSim 4.6 on an exported subject-with-device model: set the coordinates, hold the user's, assemble, and
report every body's pose in ground. Run in its own process (`python -m exomuscle.export.probe_device REQUEST.json
OUT.json`), as exomuscle.export.probe is (OpenSim's libcasadi cannot share a process with casadi); imports
opensim and the standard library only.

REQUEST.json: {"model": path, "coordinates": {name: value}, "locked": [names held during assembly], "free":
[names free to satisfy the constraints (no goal to stay at their start)],
"bodies": [names], "assemble": true (false: the constraints disabled, the tree at the coordinates)}. OUT.json: {"bodies": {name: {"R": 3x3 row-major, "p": [3]}}, "coordinates": {name: value}
after assembly, "n_constraints": int, "assembled": bool, "error": message if assembly failed}.
"""
from __future__ import annotations

import json
import sys


def run(request: dict) -> dict:
    import opensim as osim

    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("error")
    model = osim.Model(request["model"])
    coords = model.getCoordinateSet()
    # defaults and locks before the system is built: a locked coordinate then holds its default in the assembly
    for name, value in request["coordinates"].items():
        coords.get(name).set_default_value(float(value))
    if not request.get("assemble", True):  # the tree at the given coordinates: no constraint enforced
        for i in range(model.getConstraintSet().getSize()):
            model.getConstraintSet().get(i).set_isEnforced(False)
    for name in request.get("locked", []):
        coords.get(name).set_locked(True)
    # OpenSim's assembler keeps every coordinate near its start (a weighted goal) unless it is free to satisfy the
    # constraints: the device's are, so the user's stay where they are set and the device closes on them
    for name in request.get("free", []):
        coords.get(name).set_is_free_to_satisfy_constraints(True)
    out = {"n_constraints": model.getConstraintSet().getSize(), "assembled": True}
    try:
        state = model.initSystem()  # assembles from the defaults
        if request.get("assemble", True):
            model.assemble(state)
    except Exception as e:  # noqa: BLE001  (OpenSim raises its own exception types through SWIG)
        out.update(assembled=False, error=str(e))
        state = model.getWorkingState()
    model.realizePosition(state)
    out["coordinates"] = {coords.get(i).getName(): coords.get(i).getValue(state) for i in range(coords.getSize())}
    out["bodies"] = {}
    for name in request["bodies"]:
        X = model.getBodySet().get(name).getTransformInGround(state)
        R, p = X.R(), X.p()
        out["bodies"][name] = {"R": [[R.get(i, j) for j in range(3)] for i in range(3)], "p": [p.get(i) for i in range(3)]}
    return out


def main(argv: list[str] | None = None) -> None:
    args = sys.argv[1:] if argv is None else argv
    with open(args[0]) as f:
        request = json.load(f)
    with open(args[1], "w") as f:
        json.dump(run(request), f)


if __name__ == "__main__":
    main()
