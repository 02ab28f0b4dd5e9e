"""Forces against EMG on synthetic cases whose answers are known: a force that is a shifted, scaled copy of its
envelope, a silent antagonist, known co-contraction, and the stage's tables and sentences from solve folders."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from exomuscle.emg.comparison import (ComparisonSettings, cocontraction, group_rows, rank_costs, torque_correlations,
                                      variation_per_s)
from exomuscle.emg.stage import compare, ranking_verdict
from exomuscle.muscles.definition import MUSCLES, load_parameters

DT = 0.01
TIME = np.round(np.arange(0.0, 3.0 + DT / 2, DT), 10)
SHIFT_S = 0.08  # 8 samples
SETTINGS = ComparisonSettings(max_lag_s=0.3, onoff={"threshold": 0.5, "min_duration_s": 0.05, "min_gap_s": 0.05},
                              cocontraction_threshold=0.2, silent_fraction=0.01)
FMAX = {m: p.peak_force for m, p in load_parameters().items()}


def burst(t, start, stop, floor=0.05):
    """A raised-cosine burst from start to stop on a small floor (an envelope's shape, peak 1)."""
    x = np.where((t >= start) & (t <= stop), 0.5 * (1 - np.cos(2 * np.pi * (t - start) / (stop - start))), 0.0)
    return floor + (1 - floor) * x


def envelopes(biceps=(0.8, 1.6), triceps=(1.8, 2.6)) -> pd.DataFrame:
    return pd.DataFrame({"time": TIME, "biceps": burst(TIME, *biceps), "triceps": burst(TIME, *triceps)})


def forces_from(emg: pd.DataFrame, shift_s: float, scale: dict[str, float], silent=()) -> pd.DataFrame:
    """Group forces = scale x the envelope delayed by shift_s, shared among the group's muscles."""
    delayed = {g: np.interp(TIME - shift_s, TIME, emg[g].to_numpy()) for g in ("biceps", "triceps")}
    shares = {"BIClong": ("biceps", 0.6), "BICshort": ("biceps", 0.4), "TRIlong": ("triceps", 0.5),
              "TRIlat": ("triceps", 0.3), "TRImed": ("triceps", 0.2)}
    out = {"time": TIME}
    for m in MUSCLES:
        group, share = shares.get(m, (None, 0.0))
        out[m] = (0.0 if group in silent or group is None else share * scale[group]) * (
            delayed[group] if group else 0.0) + (1e-4 if group in silent else 0.0) * np.sin(TIME)
    return pd.DataFrame(out)


def test_a_scaled_copy_correlates_exactly():
    emg = envelopes()
    rows = {r["muscle_group"]: r for r in group_rows(emg, forces_from(emg, 0.0, {"biceps": 300, "triceps": 500}),
                                                     FMAX, SETTINGS)}
    for group, peak in (("biceps", 300), ("triceps", 500)):
        r = rows[group]
        assert r["correlation"] == pytest.approx(1.0, abs=1e-12)
        assert r["lag_s"] == pytest.approx(0.0, abs=1e-9) and r["onset_error_s"] == pytest.approx(0.0, abs=1e-9)
        assert r["force_peak_n"] == pytest.approx(peak) and not r["force_silent"]
        assert r["n_samples"] == TIME.size


def test_a_shifted_scaled_copy_gives_the_lag_and_the_onset_error():
    emg = envelopes()
    rows = {r["muscle_group"]: r for r in group_rows(emg, forces_from(emg, SHIFT_S, {"biceps": 300, "triceps": 500}),
                                                     FMAX, SETTINGS)}
    for r in rows.values():
        assert r["lag_r"] == pytest.approx(1.0, abs=1e-9)          # a perfect match once shifted back
        assert r["lag_s"] == pytest.approx(SHIFT_S, abs=2e-3)      # the force after the EMG: positive
        assert r["onset_error_s"] == pytest.approx(SHIFT_S, abs=1e-9)
        assert r["offset_error_s"] == pytest.approx(SHIFT_S, abs=1e-9)
        assert r["force_onset_s"] - r["emg_onset_s"] == pytest.approx(SHIFT_S, abs=1e-9)
        assert r["correlation"] < 0.99                              # unshifted, the copy no longer matches
    # the half-range crossings of the raised cosine on its floor: at a quarter and three quarters of the burst
    assert rows["biceps"]["emg_onset_s"] == pytest.approx(0.8 + 0.8 / 4, abs=1e-3)
    assert rows["triceps"]["emg_offset_s"] == pytest.approx(1.8 + 0.8 * 3 / 4, abs=1e-3)


def test_a_force_leading_its_emg_gives_a_negative_lag():
    emg = envelopes()
    (b, _) = group_rows(emg, forces_from(emg, -0.05, {"biceps": 300, "triceps": 500}), FMAX, SETTINGS)
    assert b["lag_s"] == pytest.approx(-0.05, abs=2e-3) and b["onset_error_s"] == pytest.approx(-0.05, abs=1e-9)


def test_a_silent_group_is_flagged_not_timed():
    emg = envelopes()
    rows = {r["muscle_group"]: r for r in group_rows(emg, forces_from(emg, 0.0, {"biceps": 300, "triceps": 0.0},
                                                                      silent=("triceps",)), FMAX, SETTINGS)}
    t = rows["triceps"]
    assert t["force_silent"] and t["force_peak_n"] < 1e-3
    assert np.isnan(t["correlation"]) and np.isnan(t["lag_s"]) and np.isnan(t["onset_error_s"])
    assert t["emg_onset_s"] == pytest.approx(1.8 + 0.2, abs=1e-3)  # a quarter into 1.8-2.6 s  # the EMG's own timing is still given
    assert not rows["biceps"]["force_silent"]


def test_cocontraction_overlap_and_antagonist_levels():
    # bursts 0.8-1.6 and 1.2-2.0 s: each above 0.2 of its range from start + 0.1476 x length to stop - 0.1476 x length
    emg = envelopes(biceps=(0.8, 1.6), triceps=(1.2, 2.0))
    c = cocontraction(emg["time"], emg["biceps"], emg["triceps"], SETTINGS)
    half_width = np.arccos(1 - 2 * 0.2) / (2 * np.pi) * 0.8  # where the raised cosine reaches 0.2 of its range
    assert c["overlap_s"] == pytest.approx((1.6 - half_width) - (1.2 + half_width), abs=2e-3)
    assert c["overlap_intervals_s"][0][0] == pytest.approx(1.2 + half_width, abs=2e-3)
    assert c["overlap_s"] > 0.15
    apart = cocontraction(TIME, burst(TIME, 0.8, 1.6), burst(TIME, 1.8, 2.6), SETTINGS)
    assert apart["overlap_s"] == 0.0
    assert apart["triceps_during_biceps"] == pytest.approx(0.05, abs=1e-9)  # only its floor, normalised to peak 1
    silent = cocontraction(TIME, burst(TIME, 0.8, 1.6), burst(TIME, 1.4, 2.2), SETTINGS, silent={"triceps": True})
    assert silent["overlap_s"] == 0.0 and silent["triceps_during_biceps"] == 0.0
    assert np.isnan(silent["biceps_during_triceps"])  # a silent group has no bursts to look into


def _solve_folder(path, forces: pd.DataFrame, success=True):
    path.mkdir(parents=True)
    forces[["time"]].assign(elbow_flexion=0.0).to_csv(path / "states.csv", index=False)
    forces.to_csv(path / "controls.csv", index=False)
    (path / "stats.json").write_text(json.dumps({"success": success, "status": "Solve_Succeeded" if success else
                                                 "Maximum_Iterations_Exceeded", "iter": 10, "rmse_traj_mm": 0.5,
                                                 "rrmse_q_pct": 3.0, "weights_source": "test",
                                                 "weights": {"p_T": 1e3}, "tracking": {
                                                     "rule": "torque_scaled", "torque_scale": 1.0,
                                                     "p_T_factor": 1.0, "p_Mu_factor": 1.0}}))
    return str(path)


def test_the_stage_tables_rank_and_say_it(tmp_path):
    emg = envelopes(biceps=(0.8, 1.6), triceps=(1.2, 2.0))  # co-contracting EMG
    emg.to_csv(tmp_path / "envelopes.csv", index=False)
    peaks = {g: {"channel": f"{g}.EMG", "unit": "V", "peak": 1e-4, "peak_mV": 0.1, "rate_hz": 2000.0}
             for g in ("biceps", "triceps")}
    (tmp_path / "envelopes.json").write_text(json.dumps({"groups": peaks}))
    pd.DataFrame({"time": TIME, "elbow_flexion": np.linspace(-0.5, 0.9, TIME.size)}).to_csv(tmp_path / "tau.csv",
                                                                                             index=False)
    scale = {"biceps": 300, "triceps": 500}
    solves = [{"cost": "fo", "hand_load_kg": 0.0, "folder": _solve_folder(tmp_path / "fo", forces_from(emg, SHIFT_S,
                                                                                                        scale))},
              {"cost": "cr", "hand_load_kg": 0.0, "folder": _solve_folder(
                  tmp_path / "cr", forces_from(emg, SHIFT_S, {"biceps": 300, "triceps": 0.0}, silent=("triceps",)))},
              {"cost": "wen", "hand_load_kg": 0.0, "folder": _solve_folder(
                  tmp_path / "wen", forces_from(emg, 0.0, scale), success=False)}]
    cfg = {"max_lag_s": 0.3, "onoff": SETTINGS.onoff, "cocontraction_threshold": 0.2, "silent_fraction": 0.01}
    out = {k: str(tmp_path / k) for k in ("comparison.csv", "cocontraction.csv", "comparison.md")}
    table = compare(solves, str(tmp_path / "envelopes.csv"), str(tmp_path / "envelopes.json"),
                    {0.0: str(tmp_path / "tau.csv")}, cfg, out["comparison.csv"], out["cocontraction.csv"],
                    out["comparison.md"], "synthetic")
    written = pd.read_csv(out["comparison.csv"])
    assert list(written.columns[:6]) == ["cost", "hand_load_kg", "muscle_group", "correlation", "lag_s",
                                         "onset_error_s"]
    assert len(written) == 6 and set(written["emg_peak_mV"]) == {0.1}
    fo = written[written["cost"] == "fo"].set_index("muscle_group")
    assert fo.loc["biceps", "onset_error_s"] == pytest.approx(SHIFT_S, abs=1e-9)
    assert fo.loc["triceps", "lag_s"] == pytest.approx(SHIFT_S, abs=2e-3)
    wen = written[written["cost"] == "wen"]
    assert (~wen["solve_success"]).all() and (wen["correlation"] > 1 - 1e-9).all()  # compared, flagged
    ranked = rank_costs(table)
    assert list(ranked["cost"]) == ["fo", "cr"]  # Wen left out: not converged; Cr's silent triceps counts as 0
    assert ranked.set_index("cost").loc["cr", "silent_groups"] == 1
    md = open(out["comparison.md"]).read()
    assert "**Forster's forces follow the EMG best**" in md and "sit at the search bound" not in md
    assert "Wen at 0 kg (Maximum_Iterations_Exceeded)" in md
    assert "The EMG co-contracts" in md
    assert "appears in the forces of Forster and not in those of Crowninshield" in md
    assert "0 kg -0.50 to 0.90" in md and "Chattering" not in md
    assert "Inverse dynamics' elbow torque against the EMG" in md  # a ramp follows neither burst: r below 0.5
    assert "cannot follow the EMG, whatever its cost" in md
    assert written["inverse_dynamics_correlation"].notna().all()
    assert "s the load's torque scale (emg.tracking: torque_scaled; p_T times s²" in md and "s 1 at 0 kg" in md
    coco = pd.read_csv(out["cocontraction.csv"])
    assert list(coco["source"]) == ["emg", "forces", "forces", "forces"]
    fo_pair = coco[(coco["cost"] == "fo")].iloc[0]
    assert fo_pair["overlap_s"] == pytest.approx(coco.iloc[0]["overlap_s"], abs=1e-6)  # shifted together


def test_a_ranking_of_poor_correlations_names_no_follower():
    table = pd.DataFrame({"cost": ["cr", "cr", "fo", "fo"], "muscle_group": ["biceps", "triceps"] * 2,
                          "correlation": [0.2, -0.1, 0.4, 0.3], "lag_s": [0.3, 0.1, -0.3, 0.0],
                          "lag_at_bound": [True, False, True, False], "onset_error_s": [0.1, 0.2, 0.3, 0.4],
                          "force_silent": [False] * 4, "solve_success": [True] * 4})
    ranked = rank_costs(table)
    assert list(ranked["cost"]) == ["fo", "cr"] and ranked["mean_correlation"].iloc[0] == pytest.approx(0.35)
    sentence = ranking_verdict(ranked, table)
    assert sentence.startswith("**No cost follows the EMG**: the best mean r is Forster's, 0.350, against "
                               "Crowninshield 0.050")
    assert "2 of 4 best lags sit at the search bound" in sentence


def test_variation_per_s_tells_a_burst_from_chatter():
    smooth = burst(TIME, 0.8, 1.6, floor=0.0)
    assert variation_per_s(TIME, smooth) == pytest.approx(2 / 3.0, rel=1e-3)  # up 1 and down 1 over 3 s
    chatter = smooth * (np.arange(TIME.size) % 2)  # every other sample at zero
    assert variation_per_s(TIME, chatter) > 20 * variation_per_s(TIME, smooth)
    assert variation_per_s(TIME, np.zeros_like(TIME)) == 0.0


def test_inverse_dynamics_torque_against_the_envelopes():
    """A flexion torque shaped like the biceps burst and an extension one like the triceps' correlate exactly with
    their own envelopes; flipping the torque's sign swaps which group it follows."""
    emg = envelopes()
    tau = pd.DataFrame({"time": TIME, "elbow_flexion": 2.0 * (emg["biceps"] - 0.05) - 3.0 * (emg["triceps"] - 0.05)})
    r = torque_correlations(emg, tau)
    assert r["biceps"] == pytest.approx(1.0) and r["triceps"] == pytest.approx(1.0)
    flipped = torque_correlations(emg, tau.assign(elbow_flexion=-tau["elbow_flexion"]))
    assert flipped["biceps"] < 0 and flipped["triceps"] < 0
    only_flexion = torque_correlations(emg, tau.assign(elbow_flexion=np.abs(tau["elbow_flexion"]) + 0.1))
    assert np.isnan(only_flexion["triceps"])  # no extension part at all: undefined, not 0


def test_the_ceiling_sentence_says_what_the_torque_allows():
    from exomuscle.emg.stage import ceiling_sentence
    assert "could follow the EMG" in ceiling_sentence({3.0: {"biceps": 0.8, "triceps": 0.6}})
    low = ceiling_sentence({0.0: {"biceps": 0.04, "triceps": -0.15}, 6.0: {"biceps": 0.06, "triceps": -0.11}})
    assert "biceps 0.04 to 0.06; triceps -0.15 to -0.11" in low and "cannot follow the EMG" in low
    assert "says nothing" in ceiling_sentence({0.0: {"biceps": np.nan, "triceps": np.nan}})
