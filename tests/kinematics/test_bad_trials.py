"""Bad task recordings at the kinematics stage's door (identify_trial, as rule inverse_kinematics calls it): a TRC
without a required marker's column stops with the file and the marker; a gap longer than ik.max_gap_frames is
kept missing, warned about and recorded in the gaps table, and its frames are identified from the other markers."""
from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from exomuscle.core.config import validate
from exomuscle.core.io import write_trc
from exomuscle.kinematics.stage import identify_trial
from exomuscle.model.numeric import marker_positions
from exomuscle.recordings.markers import MarkerData, MarkerFileError, MarkerGapWarning

IK = validate({})["kinematics"]["ik"]  # the default study's settings: max_gap_frames 10


@pytest.fixture(scope="module")
def files(model, tmp_path_factory):
    """model.json and 40 frames (100 Hz) of its markers in a slow elbow flexion, thorax at the lab origin."""
    d = tmp_path_factory.mktemp("bad_trials")
    model.to_json(d / "model.json")
    k = model.coordinate_names.index("elbow_flexion")
    frames = []
    for t in range(40):
        q = model.neutral.copy()
        q[k] = 0.5 + 0.01 * t
        frames.append(marker_positions(model, q, model.marker_names))
    data = MarkerData(model.marker_names, np.arange(40) / 100.0, np.stack(frames), 100.0, "mem")
    return d, data


def outputs(d, name):
    return [str(d / f"{name}_{x}.csv") for x in ("q_raw", "residuals", "thorax", "gaps")]


def test_a_trc_without_a_required_marker_column_names_the_file_and_marker(files):
    d, data = files
    kept = [n for n in data.names if n != "EPI_lat"]
    path = d / "no_epi_lat.trc"
    write_trc(path, data.subset(kept), units="mm")
    with pytest.raises(MarkerFileError, match=r"no_epi_lat\.trc: required marker\(s\) unusable; absent: EPI_lat$"):
        identify_trial({"path": str(path)}, str(d / "model.json"), IK, *outputs(d, "absent"))
    assert not (d / "absent_q_raw.csv").exists()  # nothing written for a trial that cannot be identified


def test_a_gap_longer_than_the_limit_is_kept_missing_warned_and_recorded(files, model):
    d, data = files
    xyz = data.xyz.copy()
    arm, delt = data.names.index("ARM"), data.names.index("DELT")
    xyz[5:20, arm] = np.nan    # 15 frames: longer than max_gap_frames=10
    xyz[25:28, delt] = np.nan  # 3 frames: interpolated
    path = d / "gappy.trc"
    write_trc(path, MarkerData(data.names, data.time, xyz, 100.0, "mem"), units="mm")
    out = outputs(d, "gappy")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        identify_trial({"path": str(path)}, str(d / "model.json"), IK, *out)
    messages = [str(w.message) for w in caught if issubclass(w.category, MarkerGapWarning)]
    assert messages == [f"{path}: marker ARM left missing, excluded from the fit: frames 5-19 (15 frames, "
                        f"t 0.050-0.190 s, longer than max_gap_frames=10)"]
    gaps = pd.read_csv(out[3])
    assert gaps.to_dict("records") == [  # in the marker set's order
        {"marker": "DELT", "start_frame": 25, "n_frames": 3, "action": "interpolated"},
        {"marker": "ARM", "start_frame": 5, "n_frames": 15, "action": "excluded"}]
    q_raw = pd.read_csv(out[0])
    assert len(q_raw) == 40  # every frame kept and identified
    n_markers = len(data.names)
    assert (q_raw["n_markers"].iloc[5:20] == n_markers - 1).all() and q_raw["n_markers"].iloc[25] == n_markers
    elbow = q_raw["elbow_flexion"].to_numpy()
    np.testing.assert_allclose(elbow, 0.5 + 0.01 * np.arange(40), atol=1e-4)
