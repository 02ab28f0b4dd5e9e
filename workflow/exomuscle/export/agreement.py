"""How closely the exported .osim reproduces our model: markers, muscle lengths and moment arms at a few poses.

Ours come from `exomuscle.model.numeric` (markers) and `exomuscle.muscles.geometry` (CasADi lengths, moment arms
= -dL/dq); OpenSim's from `exomuscle.export.probe`, run in its own process. The poses stay far (> 40 deg) from
BRA's conditional threshold (46.6 deg), where our smooth blend and OpenSim's switch differ by design.

    python -m exomuscle.export.agreement [--model results/kinematics/<study>/calibration/<s>/model.json]
                                         [--variant corrected|wrapped|printed] [--json out.json]

prints the largest marker error and, per muscle, the largest length and moment-arm differences. OpenSim's
computeMomentArm about pro_sup misses part of the biceps' moving point (wrapped variant) by 1-2 mm, where its
own -dL/dq agrees with ours: the last column shows that.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.export.osim import write_osim
from exomuscle.model.definition import Model
from exomuscle.model.numeric import marker_positions

COLUMNS = ["pose", "quantity", "item", "coordinate", "ours", "opensim", "difference"]


def check_poses(model: Model) -> dict[str, np.ndarray]:
    """neutral, elbow 90 deg, and a shoulder-elevated pose that moves every coordinate (rad, model order)."""
    names = model.coordinate_names
    neutral = model.neutral.copy()

    def pose(**deg) -> np.ndarray:
        q = neutral.copy()
        for name, value in deg.items():
            q[names.index(name)] = np.deg2rad(value)
        return q

    return {
        "neutral": neutral,
        "elbow_90": pose(elbow_flexion=90.0),
        "shoulder_elevated": pose(sc_protraction=-15.0, sc_elevation=12.0, ac_protraction=5.0, ac_upward_rotation=25.0,
                                  ac_tilt=-8.0, shoulder_flexion=70.0, shoulder_abduction=35.0, shoulder_rotation=25.0,
                                  elbow_flexion=110.0, pro_sup=50.0, wrist_flexion=20.0, wrist_deviation=10.0),
        "pronated": pose(shoulder_flexion=30.0, shoulder_abduction=-20.0, shoulder_rotation=-40.0, elbow_flexion=130.0,
                         pro_sup=-70.0, wrist_flexion=-30.0, wrist_deviation=-15.0),
    }


def ours(model: Model, variant: str, poses: dict[str, np.ndarray], switch_width_deg: float = 2.0) -> dict:
    """Markers, lengths and moment arms (about every coordinate) from our own model code."""
    from exomuscle.model.symbolic import SymbolicModel
    from exomuscle.muscles.geometry import MuscleGeometry

    geometry = MuscleGeometry(SymbolicModel(model), variant, switch_width_deg)
    names = model.coordinate_names
    out = {}
    for pose, q in poses.items():
        L = np.asarray(geometry.lengths(q)).ravel()
        d = np.asarray(geometry.moment_arms(q))
        out[pose] = {"markers": dict(zip(model.marker_names, marker_positions(model, q).tolist())),
                     "lengths": dict(zip(geometry.names, L.tolist())),
                     "moment_arms": {m: dict(zip(names, d[k].tolist())) for k, m in enumerate(geometry.names)}}
    return out


def run_probe(request: dict, timeout_s: float = 300.0) -> dict:
    """OpenSim's view of request["models"] (see exomuscle.export.probe), computed in a separate interpreter: a
    crash inside OpenSim becomes a RuntimeError here, with OpenSim's output."""
    request = {**request, "models": {k: str(Path(v).resolve()) for k, v in request.get("models", {}).items()},
               "tables": [str(Path(t).resolve()) for t in request.get("tables", [])]}  # the probe runs elsewhere
    with tempfile.TemporaryDirectory(prefix="exomuscle_probe_") as tmp:
        req, out = Path(tmp) / "request.json", Path(tmp) / "out.json"
        req.write_text(json.dumps(request))
        proc = subprocess.run([sys.executable, "-m", "exomuscle.export.probe", str(req), str(out)],
                              capture_output=True, text=True, timeout=timeout_s, cwd=tmp)
        if proc.returncode != 0:
            raise RuntimeError(f"OpenSim probe of {list(request.get('models', {}).values())} failed "
                               f"(exit {proc.returncode}):\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}")
        return json.loads(out.read_text())


def pose_request(model: Model, models: dict[str, str | Path], poses: dict[str, np.ndarray], tables=(),
                 derivatives: list[str] = (), step: float = 1e-6) -> dict:
    """A probe request: every pose, moment arms about every coordinate, OpenSim's own -dL/dq about
    `derivatives` by central differences of step `step` (rad), and the tables to read back."""
    names = model.coordinate_names
    return {"models": {k: str(v) for k, v in models.items()},
            "poses": {p: dict(zip(names, map(float, q))) for p, q in poses.items()},
            "moment_arm_coordinates": names, "length_derivative_coordinates": list(derivatives), "step": step,
            "tables": [str(t) for t in tables]}


def compare(model: Model, mine: dict, theirs: dict) -> pd.DataFrame:
    """One row per (pose, marker) with the distance, and per (pose, muscle[, coordinate]) with the difference;
    `theirs` is one model's part of the probe's output."""
    rows = []
    for pose, a in mine.items():
        b = theirs["poses"][pose]
        for m, p in a["markers"].items():
            rows.append((pose, "marker", m, "", np.nan, np.nan,
                         float(np.linalg.norm(np.subtract(p, b["markers"][m])))))
        for m, L in a["lengths"].items():
            rows.append((pose, "length", m, "", L, b["lengths"][m], b["lengths"][m] - L))
            for c, d in a["moment_arms"][m].items():
                rows.append((pose, "moment_arm", m, c, d, b["moment_arms"][m][c], b["moment_arms"][m][c] - d))
            for c, fd in b.get("length_derivatives", {}).get(m, {}).items():
                d = a["moment_arms"][m][c]
                rows.append((pose, "minus_dL_dq", m, c, d, fd, fd - d))
    return pd.DataFrame(rows, columns=COLUMNS)


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per muscle: max |difference| of length, of the moment arm (OpenSim's computeMomentArm) about elbow_flexion,
    pro_sup and any coordinate, and of -dL/dq by central differences of OpenSim's lengths about pro_sup (m); the
    largest marker distance in attrs["marker_max_m"]."""
    df = df.assign(abs=df["difference"].abs())
    rows = []
    for m, g in df[df.quantity != "marker"].groupby("item", sort=False):
        arms = g[g.quantity == "moment_arm"]
        rows.append({"muscle": m, "length_m": g[g.quantity == "length"]["abs"].max(),
                     "moment_arm_elbow_flexion_m": arms[arms.coordinate == "elbow_flexion"]["abs"].max(),
                     "moment_arm_pro_sup_m": arms[arms.coordinate == "pro_sup"]["abs"].max(),
                     "moment_arm_any_m": arms["abs"].max(),
                     "minus_dL_dq_pro_sup_m": g[(g.quantity == "minus_dL_dq")
                                                & (g.coordinate == "pro_sup")]["abs"].max()})
    out = pd.DataFrame(rows)
    out.attrs["marker_max_m"] = float(df[df.quantity == "marker"]["abs"].max())
    return out


def measure(model: Model, variant: str = "corrected", out_dir: str | Path | None = None,
            switch_width_deg: float = 2.0) -> tuple[pd.DataFrame, dict]:
    """Export `model`, probe it in OpenSim and compare at `check_poses`; returns the rows and the probe output."""
    poses = check_poses(model)
    with tempfile.TemporaryDirectory(prefix="exomuscle_export_") as tmp:
        path = write_osim(model, Path(out_dir or tmp) / f"model_{variant}.osim", variant=variant)
        theirs = run_probe(pose_request(model, {variant: path}, poses, derivatives=["pro_sup"]))
    return compare(model, ours(model, variant, poses, switch_width_deg), theirs["models"][variant]), theirs


def default_model() -> Model:
    """The default study's subject (male, 90 kg, 1.93 m, marker set study_29), scaled by stature."""
    from exomuscle.model.scaling import Subject, build_model, height_scales
    from exomuscle.recordings.markerset import load_markerset

    subject = Subject("male", 90.0, 1.93, 25)
    return build_model(subject, height_scales(subject), load_markerset("study_29"))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Measure the exported .osim against our model at a few poses.")
    ap.add_argument("--model", help="a model.json (default: the default study's subject scaled by stature)")
    ap.add_argument("--variant", action="append", help="muscle variant(s) (default: corrected and wrapped)")
    ap.add_argument("--json", help="write every compared value here")
    args = ap.parse_args(argv)
    model = Model.from_json(args.model) if args.model else default_model()
    every = []
    for variant in args.variant or ["corrected", "wrapped"]:
        rows, theirs = measure(model, variant)
        s = summary(rows)
        print(f"variant {variant} (OpenSim {theirs['opensim_version']}, poses {', '.join(rows.pose.unique())}): "
              f"max marker error {s.attrs['marker_max_m']:.3g} m")
        print(s.to_string(index=False, float_format=lambda x: f"{x:.3g}"))
        every.append(rows.assign(variant=variant))
    if args.json:
        Path(args.json).write_text(pd.concat(every).to_json(orient="records", indent=1))


if __name__ == "__main__":
    main()
