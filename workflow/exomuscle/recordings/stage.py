"""Recordings stage: generate the synthetic trials, or locate and read the real ones named in config."""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_mot, write_table_csv, write_trc
from exomuscle.model.definition import load_skeleton
from exomuscle.model.scaling import Subject
from exomuscle.recordings.markers import MarkerData, MarkerUnitError, read_markers
from exomuscle.recordings.markerset import add_virtual_markers, load_markerset
from exomuscle.recordings.segment_lengths import check_segment_lengths
from exomuscle.recordings.synthetic import SyntheticSettings, synthesize, synthetic_trial_index_of

log = logging.getLogger(__name__)


def coordinate_names() -> list[str]:
    return [c["name"] for j in load_skeleton()["joints"] for c in j["coordinates"]]


def write_synthetic_trial(trial: str, subject_cfg: dict, synthetic_cfg: dict, out_trc: str, out_truth_mot: str,
                          out_truth_csv: str, out_record: str) -> None:
    """One synthetic trial: markers (TRC, mm, lab frame) and the true joint angles beside them."""
    subject = Subject.from_config(subject_cfg)
    markerset = load_markerset(synthetic_cfg["markerset"])
    settings = SyntheticSettings.from_config(synthetic_cfg)
    data, q, record = synthesize(subject, markerset, trial, settings, synthetic_trial_index_of(trial))
    write_trc(out_trc, data, units="mm")
    names = coordinate_names()
    write_mot(out_truth_mot, data.time, {n: np.rad2deg(q[:, k]) for k, n in enumerate(names)}, in_degrees=True,
              name=f"truth_{trial}")
    write_table_csv(out_truth_csv, pd.DataFrame({"time": data.time, **{n: q[:, k] for k, n in enumerate(names)}}))
    Path(out_record).write_text(json.dumps({
        "trial": trial, "seed": settings.seed, "generating_group_scales": record["group_scales"],
        "settings": settings.__dict__, "subject": subject_cfg, "n_frames": int(data.time.size),
        "duration_s": float(data.time[-1] - data.time[0]), "markers": data.names,
        "thorax_origin_lab_m_mean": np.mean(record["thorax_p_lab"], axis=0).tolist(),
    }, indent=1))
    log.info("synthetic %s: %d frames, %d markers", trial, data.time.size, len(data.names))


def read_trial(path: str | Path, window_s=None, units: str | None = None,
               markerset: dict | None = None) -> MarkerData:
    """A recording in metres, cut to its configured window, with the marker set's virtual markers added.

    With a marker set, the segment lengths its markers imply are checked (a wrong unit names the segment and the
    length found); that message replaces the reader's coarser one on inter-marker distances when both fire."""
    try:
        data = read_markers(path, units=units)
    except MarkerUnitError:
        if markerset:
            check_segment_lengths(_windowed(read_markers(path, units=units, check_unit=False), window_s), markerset)
        raise
    data = _windowed(data, window_s)
    if markerset:
        check_segment_lengths(data, markerset)
    return add_virtual_markers(data, markerset) if markerset else data


def _windowed(data: MarkerData, window_s) -> MarkerData:
    return data.window(*window_s) if window_s else data
