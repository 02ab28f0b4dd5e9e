"""The box-lift recording's marker set: it covers the file, and the kinematics identify on it."""
from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from exomuscle.recordings.markers import MarkerGapWarning, read_markers
from exomuscle.recordings.markerset import load_markerset, required_markers

DATA_ROOT = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", Path(__file__).resolve().parents[2].parent / "shared"))
BOX_LIFT = DATA_ROOT / "motion" / "pyomeca_box_lift" / "markers_analogs.c3d"
needs_box_lift = pytest.mark.skipif(not BOX_LIFT.is_file(), reason=f"no box-lift recording under {DATA_ROOT}")
REST_S = [0.0, 0.3]  # arm hanging at rest, every marker seen, every marker within 2 mm of its mean


def test_marker_set_loads_with_its_landmarks():
    ms = load_markerset("pyomeca_box_lift")
    segments = {m["segment"] for m in ms["markers"].values()}
    assert segments == {"thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand"}
    landmarks = {n for n, m in ms["markers"].items() if m["landmark"]}
    assert {"STER", "XIPH", "T1", "T10", "EPICl", "EPICm", "STYLr", "STYLu"} <= landmarks
    assert not set(ms["ignored"]) & set(ms["markers"])


@pytest.mark.shared
@needs_box_lift
def test_marker_set_covers_the_recording():
    ms = load_markerset("pyomeca_box_lift")
    data = read_markers(BOX_LIFT)
    assert set(data.names) == set(ms["markers"]) | set(ms["ignored"])
    rest = data.window(*REST_S)
    for name in required_markers(ms):
        xyz = rest.marker(name)
        assert np.isfinite(xyz).all(), f"{name} missing in the rest window"
        assert np.abs(xyz - xyz.mean(axis=0)).max() < 0.005, f"{name} moves in the rest window"


@pytest.mark.slow
@pytest.mark.shared
@needs_box_lift
def test_box_lift_identifies(tmp_path):
    """Calibration on the rest window, IK of the start of the box handling: marker RMS as measured (12.6 mm
    over 1.56-4.05 s), every frame converged."""
    from exomuscle.kinematics.stage import calibrate_subject, identify_trial

    subject = {"id": "Daphnee", "sex": "female", "mass_kg": 62.0, "height_m": 1.63, "markerset": "pyomeca_box_lift"}
    calibration = {"scaling": "static", "glenohumeral_centre": "model", "elbow_axis": "model", "relocate_markers": True}
    ik = {"max_gap_frames": 10, "max_iterations": 100, "tolerance": 1e-10, "marker_weights": {}}
    out = {k: str(tmp_path / k) for k in ("model.json", "calibration.json", "q.csv", "res.csv", "th.csv", "gaps.csv")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MarkerGapWarning)
        calibrate_subject({"path": str(BOX_LIFT), "window_s": REST_S}, None, subject, "pyomeca_box_lift", calibration,
                          10, out["model.json"], out["calibration.json"])
        identify_trial({"path": str(BOX_LIFT), "window_s": [2.0, 2.3], "markerset": "pyomeca_box_lift"},
                       out["model.json"], ik, out["q.csv"], out["res.csv"], out["th.csv"], out["gaps.csv"])
    report = json.loads(Path(out["calibration.json"]).read_text())
    assert report["static_fit_rms_mm"] < 16.0
    assert report["group_scales"]["thorax"] == pytest.approx(1.0, abs=0.01)  # priors are this subject's thorax
    q = pd.read_csv(out["q.csv"])
    assert (q["ik_status"] > 0).all()
    residuals = pd.read_csv(out["res.csv"]).drop(columns="time").to_numpy()
    assert 1000 * np.sqrt(np.nanmean(residuals**2)) < 16.0
    elbow = np.rad2deg(q["elbow_flexion"].to_numpy())
    assert elbow[0] < elbow[-1] and 60 < elbow[-1] < 130  # the elbow flexes as the box is drawn in
