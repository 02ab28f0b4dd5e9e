"""The EMG stage: the box lift's muscle forces, solved with each cost at each hand load, against the recorded EMG.

The jobs (workflow/rules/emg.smk): the subject's model with each hand load (`loaded_model`), inverse dynamics
with it (exomuscle.kinematics.stage.trial_dynamics), one OCP per (cost, hand load) (exomuscle.tasks.stage.
solve_task), the envelopes at the kinematics' times (`write_envelopes`), then `compare` writes comparison.csv
(one row per cost, hand load and muscle group), cocontraction.csv (one row per signal pair: the EMG and every
solve) and comparison.md, which says which cost follows the EMG best and where co-contraction shows.
"""
from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.vocabulary import COST_NAMES
from exomuscle.emg.comparison import (GROUPS, ComparisonSettings, cocontraction, group_rows, rank_costs,
                                      torque_correlations)
from exomuscle.emg.envelope import envelope_table
from exomuscle.emg.timing import MUSCLE_GROUPS
from exomuscle.model.definition import Model
from exomuscle.model.hand_load import with_hand_load
from exomuscle.muscles.definition import MUSCLES, load_parameters
from exomuscle.ocp.results import acting_controls
from exomuscle.recordings.analogs import read_analogs

log = logging.getLogger(__name__)
ELBOW = "elbow_flexion"


def load_label(mass_kg: float) -> str:
    """The folder-name form of a hand load: 0 -> "0", 1.5 -> "1.5" (a wildcard value; float() reads it back)."""
    return f"{float(mass_kg):g}"


def loaded_model(model_json: str, mass_kg: float, grip_markers: list[str], out_json: str) -> None:
    """The calibrated subject's model holding mass_kg at the grip point."""
    loaded = with_hand_load(Model.from_json(model_json), mass_kg, grip_markers)
    loaded.to_json(out_json)
    log.info("hand load %g kg at %s (hand frame, m): hand mass %.3f kg", mass_kg,
             loaded.info["hand_load"]["grip_point_m"], loaded.inertia["hand"].mass)


def write_envelopes(recording: str, channels: dict[str, str], kinematics_csv: str, envelope_cfg: dict,
                    out_csv: str, out_json: str) -> None:
    """Each group's linear envelope of the whole recording, normalised to its peak there, sampled at the identified
    kinematics' times; the peaks (V and mV) and channel labels in out_json."""
    data = read_analogs(recording, list(channels.values()))
    time = pd.read_csv(kinematics_csv)["time"].to_numpy()
    table, references = envelope_table(data, channels, time, **envelope_cfg)
    write_table_csv(out_csv, table)
    info = {g: {"channel": data.label_of(c), "unit": data.unit(c), "peak": references[g],
                "peak_mV": 1000 * references[g] if data.unit(c) == "V" else None, "rate_hz": data.rate_hz}
            for g, c in channels.items()}
    Path(out_json).write_text(json.dumps({"groups": info, "settings": envelope_cfg}, indent=1))


def solve_forces(folder: str | Path) -> tuple[pd.DataFrame, dict]:
    """The muscle forces acting at each state time of a solve (time, one column per muscle, N) and its stats."""
    folder = Path(folder)
    forces = acting_controls(pd.read_csv(folder / "states.csv"), pd.read_csv(folder / "controls.csv"), list(MUSCLES))
    return forces, json.loads((folder / "stats.json").read_text())


def compare(solves: list[dict], envelopes_csv: str, envelopes_json: str, torques: dict[float, str], cfg: dict,
            out_csv: str, out_cocontraction: str, out_md: str, study: str) -> pd.DataFrame:
    """solves: [{"cost", "hand_load_kg", "folder"}]; torques: hand load -> its inverse-dynamics torques.csv.

    A solve that did not converge is compared all the same, its rows flagged (solve_success false, status), and
    left out of the ranking in comparison.md."""
    settings = ComparisonSettings.from_config(cfg)
    emg = pd.read_csv(envelopes_csv)
    peaks = json.loads(Path(envelopes_json).read_text())["groups"]
    fmax = {m: p.peak_force for m, p in load_parameters().items()}
    ceiling = {float(load): torque_correlations(emg, pd.read_csv(path)) for load, path in torques.items()}
    rows, pairs = [], [dict(source="emg", cost="", hand_load_kg=np.nan, solve_success=True,
                            **_flat(cocontraction(emg["time"], emg["biceps"], emg["triceps"], settings)))]
    for s in sorted(solves, key=lambda s: (s["cost"], s["hand_load_kg"])):
        forces, stats = solve_forces(s["folder"])
        head = {"cost": s["cost"], "hand_load_kg": float(s["hand_load_kg"]), "solve_success": bool(stats["success"]),
                "solve_status": stats["status"], "iter": stats["iter"], "rmse_traj_mm": stats["rmse_traj_mm"],
                "rrmse_q_pct": stats.get("rrmse_q_pct"), "weights_source": stats.get("weights_source"),
                "p_T": stats["weights"]["p_T"], "tracking": (stats.get("tracking") or {}).get("rule"),
                "p_T_factor": (stats.get("tracking") or {}).get("p_T_factor"),
                "p_Mu_factor": (stats.get("tracking") or {}).get("p_Mu_factor")}
        group = group_rows(emg, forces, fmax, settings)
        rows += [dict(head, **r, emg_peak_mV=peaks[r["muscle_group"]]["peak_mV"],
                      inverse_dynamics_correlation=ceiling.get(float(s["hand_load_kg"]), {}).get(r["muscle_group"]))
                 for r in group]
        on_emg_times = _on_times(emg["time"].to_numpy(), forces)
        t = on_emg_times["time"].to_numpy()
        summed = {g: on_emg_times[list(m)].sum(axis=1).to_numpy() for g, m in MUSCLE_GROUPS.items()}
        silent = {r["muscle_group"]: r["force_silent"] for r in group}
        pairs.append(dict(source="forces", cost=s["cost"], hand_load_kg=float(s["hand_load_kg"]),
                          solve_success=bool(stats["success"]),
                          **_flat(cocontraction(t, summed["biceps"], summed["triceps"], settings, silent))))
        if not stats["success"]:
            log.warning("%s at %g kg did not converge (%s): compared, flagged", s["cost"], s["hand_load_kg"],
                        stats["status"])
    table = pd.DataFrame(rows)
    first = ["cost", "hand_load_kg", "muscle_group", "correlation", "lag_s", "onset_error_s"]
    table = table[first + [c for c in table.columns if c not in first]]
    write_table_csv(out_csv, table)
    coco = pd.DataFrame(pairs)
    write_table_csv(out_cocontraction, coco)
    Path(out_md).write_text(summary_markdown(table, coco, _torque_ranges(torques), peaks, settings, study, ceiling))
    return table


def _on_times(emg_time: np.ndarray, forces: pd.DataFrame) -> pd.DataFrame:
    """The forces linearly interpolated at the envelope's times inside the solve's span."""
    ft = forces["time"].to_numpy()
    t = emg_time[(emg_time >= ft[0] - 1e-9) & (emg_time <= ft[-1] + 1e-9)]
    return pd.DataFrame({"time": t, **{m: np.interp(t, ft, forces[m].to_numpy()) for m in MUSCLES}})


def _flat(c: dict) -> dict:
    out = dict(c)
    out["overlap_intervals_s"] = "; ".join(f"{a:.3f}-{b:.3f}" for a, b in c["overlap_intervals_s"])
    return out


def _torque_ranges(torques: dict[float, str]) -> dict[float, tuple[float, float]]:
    out = {}
    for load, path in torques.items():
        tau = pd.read_csv(path)[ELBOW].to_numpy()
        out[float(load)] = (float(tau.min()), float(tau.max()))
    return out


def summary_markdown(table: pd.DataFrame, coco: pd.DataFrame, torque_ranges: dict, peaks: dict,
                     settings: ComparisonSettings, study: str, ceiling: dict | None = None) -> str:
    """comparison.md: which cost follows the EMG best, and whether the EMG's co-contraction shows in each cost."""
    ranked = rank_costs(table)
    lines = [f"# Muscle forces against EMG ({study})", ""]
    lines += ["Envelope peaks over the whole recording: " + ", ".join(
        f"{g} {peaks[g]['peak_mV']:.3f} mV ({peaks[g]['channel']})" for g in GROUPS if peaks[g]["peak_mV"]) + ".",
        "Elbow flexion torque from inverse dynamics (N·m, min to max): " + ", ".join(
            f"{load:g} kg {lo:.2f} to {hi:.2f}" for load, (lo, hi) in sorted(torque_ranges.items())) + ".", ""]
    solves = table.drop_duplicates(["cost", "hand_load_kg"])
    lines += ["How well each cost's solves carry the load (over the hand loads): " + "; ".join(
        f"{COST_NAMES[c]} rRMSE_Q {g['rrmse_q_pct'].min():.0f}-{g['rrmse_q_pct'].max():.0f} % (the muscles' elbow "
        f"torque against inverse dynamics), RMSE_traj {g['rmse_traj_mm'].min():.2f}-{g['rmse_traj_mm'].max():.2f} mm"
        if c == solves["cost"].iloc[0] else
        f"{COST_NAMES[c]} {g['rrmse_q_pct'].min():.0f}-{g['rrmse_q_pct'].max():.0f} %, "
        f"{g['rmse_traj_mm'].min():.2f}-{g['rmse_traj_mm'].max():.2f} mm"
        for c, g in solves.groupby("cost", sort=False)) + f"; weights: {solves['weights_source'].iloc[0]}"
        + _tracking_words(solves) + ".", ""]
    if ceiling:
        lines += [ceiling_sentence(ceiling), ""]
    rough = table[table["force_variation_per_s"] > CHATTER_RATIO * table["emg_variation_per_s"]]
    if len(rough):
        lines += [f"Chattering forces (total variation per second over {CHATTER_RATIO:g} times their envelope's; "
                  "read their timing with care): " + ", ".join(
                      f"{COST_NAMES[c]} {g} at {m:g} kg ({v:.0f}/s against {e:.1f}/s)" for c, m, g, v, e in
                      zip(rough["cost"], rough["hand_load_kg"], rough["muscle_group"], rough["force_variation_per_s"],
                          rough["emg_variation_per_s"])) + ".", ""]
    failed = table[~table["solve_success"]].drop_duplicates(["cost", "hand_load_kg"])
    if len(failed):
        lines += ["Not converged (kept in comparison.csv, flagged, left out of the ranking): " + ", ".join(
            f"{COST_NAMES[c]} at {m:g} kg ({s})" for c, m, s in
            zip(failed["cost"], failed["hand_load_kg"], failed["solve_status"])) + ".", ""]
    lines += ["## Which cost follows the EMG best", "",
              "Mean Pearson r of the summed group force against its envelope, over both groups and every hand load "
              "(a silent group counts as r = 0):", "",
              "| cost | mean r | lowest r | mean abs lag (s) | mean abs onset error (s) | silent groups |",
              "|---|---|---|---|---|---|"]
    for _, r in ranked.iterrows():
        lines.append(f"| {COST_NAMES[r['cost']]} | {r['mean_correlation']:.3f} | {r['min_correlation']:.3f} | "
                     f"{_num(r['mean_abs_lag_s'])} | {_num(r['mean_abs_onset_error_s'])} | {int(r['silent_groups'])} |")
    if len(ranked):
        lines += ["", ranking_verdict(ranked, table)]
        per_load = (table[table["solve_success"]].assign(r=lambda d: d["correlation"].where(~d["force_silent"], 0.0))
                    .groupby(["hand_load_kg", "cost"])["r"].mean().reset_index())
        best_per_load = per_load.loc[per_load.groupby("hand_load_kg")["r"].idxmax()]
        lines.append("Best per hand load: " + ", ".join(f"{m:g} kg {COST_NAMES[c]} (r {r:.3f})" for m, c, r in
                                                       zip(best_per_load["hand_load_kg"], best_per_load["cost"],
                                                           best_per_load["r"])) + ".")
    lines += ["", "## Co-contraction", "",
              f"Both groups above {settings.cocontraction_threshold:g} of their own range at once (overlap), and each "
              f"group's peak-normalised level during the other's bursts (above {_threshold(settings):g} of its range):",
              "", "| signals | hand load (kg) | overlap (s) | triceps during biceps bursts | "
                  "biceps during triceps bursts |", "|---|---|---|---|---|"]
    for _, c in coco.iterrows():
        who = "EMG" if c["source"] == "emg" else f"{COST_NAMES[c['cost']]} forces" + (
            "" if c["solve_success"] else " (not converged)")
        load = "" if c["source"] == "emg" else f"{c['hand_load_kg']:g}"
        lines.append(f"| {who} | {load} | {c['overlap_s']:.3f} | {_num(c['triceps_during_biceps'])} | "
                     f"{_num(c['biceps_during_triceps'])} |")
    lines += ["", cocontraction_verdict(coco)]
    return "\n".join(lines) + "\n"


def _tracking_words(solves: pd.DataFrame) -> str:
    """How the solves priced their terms against the load (emg.tracking), when their stats say."""
    if "tracking" not in solves or solves["tracking"].isna().all():
        return ""
    factors = solves.drop_duplicates("hand_load_kg").sort_values("hand_load_kg")
    if (solves["tracking"] == "calibrated").all():
        return ", p_T as calibrated at every hand load (emg.tracking: calibrated)"
    return ("; each weight times s^(2 - its term's degree in the forces), s the load's torque scale (emg.tracking: "
            "torque_scaled; p_T times s², Crowninshield's and Wen's p_Mu times s): " + ", ".join(
                f"s {np.sqrt(f):.3g} at {m:g} kg" for m, f in zip(factors["hand_load_kg"], factors["p_T_factor"])))


def ceiling_sentence(ceiling: dict[float, dict[str, float]]) -> str:
    """What a solve that carries the load can reach: inverse dynamics' elbow torque against each envelope."""
    loads = sorted(ceiling)
    words = "; ".join(f"{g} {min(ceiling[m][g] for m in loads):.2f} to {max(ceiling[m][g] for m in loads):.2f}"
                      for g in GROUPS if all(np.isfinite(ceiling[m][g]) for m in loads))
    best = max((v for m in loads for v in ceiling[m].values() if np.isfinite(v)), default=np.nan)
    if not np.isfinite(best):
        verdict = "so it says nothing of what a solve could follow"
    elif best < FOLLOWS_R:
        verdict = ("so a solve that carries this load model cannot follow the EMG, whatever its cost: the forces "
                   "acting on the hand are what disagrees with it")
    else:
        verdict = "so a solve that carries the load could follow the EMG"
    return (f"Inverse dynamics' elbow torque against the EMG, over the hand loads (Pearson r of its flexion part with "
            f"the biceps envelope and of its extension part with the triceps'; a solve that carries the load without "
            f"co-contraction gives each group a force in proportion to its part): {words or 'none defined'}; "
            f"{verdict}.")


FOLLOWS_R = 0.5  # below this mean r, "best" would only name the least bad
CHATTER_RATIO = 5.0  # a force varying this many times more than its envelope chatters


def ranking_verdict(ranked: pd.DataFrame, table: pd.DataFrame) -> str:
    """A plain sentence: which cost follows the EMG best, or that none does, and how many lags found no alignment."""
    best = ranked.iloc[0]
    others = ", ".join(f"{COST_NAMES[c]} {v:.3f}" for c, v in zip(ranked["cost"][1:], ranked["mean_correlation"][1:]))
    against = f", against {others}" if others else ""
    timed = table[table["solve_success"] & ~table["force_silent"]]
    at_bound = int(timed["lag_at_bound"].astype(bool).sum())
    bound = (f" {at_bound} of {len(timed)} best lags sit at the search bound (±max_lag_s): within it the "
             f"cross-correlation finds no alignment of those forces with their EMG." if at_bound else "")
    if best["mean_correlation"] >= FOLLOWS_R:
        return (f"**{COST_NAMES[best['cost']]}'s forces follow the EMG best** (mean r "
                f"{best['mean_correlation']:.3f}{against}).{bound}")
    return (f"**No cost follows the EMG**: the best mean r is {COST_NAMES[best['cost']]}'s, "
            f"{best['mean_correlation']:.3f}{against}; all are below {FOLLOWS_R:g}, so the ranking only names the "
            f"least bad.{bound}")


def cocontraction_verdict(coco: pd.DataFrame) -> str:
    """A plain sentence: is there co-contraction in the EMG, and in which costs' forces (any hand load)?"""
    emg = coco[coco["source"] == "emg"].iloc[0]
    forces = coco[(coco["source"] == "forces") & coco["solve_success"]]
    shown = {c: bool((g["overlap_s"] > 0).any()) for c, g in forces.groupby("cost")}
    emg_says = (f"The EMG co-contracts: both envelopes are above threshold together for {emg['overlap_s']:.2f} s"
                if emg["overlap_s"] > 0 else "The EMG shows no co-contraction at this threshold (no overlap)")
    with_ = [COST_NAMES[c] for c, v in shown.items() if v]
    without = [COST_NAMES[c] for c, v in shown.items() if not v]
    sizes = "; ".join(
        f"{COST_NAMES[c]} {g['overlap_s'].min():.2f}-{g['overlap_s'].max():.2f} s, antagonist "
        f"{np.nanmin(g[['triceps_during_biceps', 'biceps_during_triceps']].to_numpy()):.2f}-"
        f"{np.nanmax(g[['triceps_during_biceps', 'biceps_during_triceps']].to_numpy()):.2f}"
        for c, g in forces.groupby("cost") if shown[c] and g[["triceps_during_biceps", "biceps_during_triceps"]]
        .notna().any().any())
    return (f"{emg_says}, with the antagonist at {emg['triceps_during_biceps']:.2f} (triceps) and "
            f"{emg['biceps_during_triceps']:.2f} (biceps) of its peak during the other's bursts. "
            f"Overlapping activity appears in the forces of {' and '.join(with_) or 'no cost'}"
            f"{'' if not without else ' and not in those of ' + ' and '.join(without)} (at one hand load at least)"
            + (f"; over the hand loads: {sizes}." if sizes else "."))


def _threshold(settings: ComparisonSettings) -> float:
    return (settings.onoff or {}).get("threshold", 0.5)


def _num(x) -> str:
    return "" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.3f}"
