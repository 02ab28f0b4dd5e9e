"""The study's numbers beside ours, read from each stage's own comparison artifacts (its *_vs_thesis.csv and
summaries), one collector per stage. A collector only reads: every number it puts beside the study's was
written by the stage that computed it, so the summary cannot disagree with the stage's tables."""
from __future__ import annotations

import pandas as pd

from exomuscle.core.vocabulary import ARM_ONLY
from exomuscle.rsm import surface, thesis
from exomuscle.summary.rows import Comparison

MUSCLE_QUANTITIES = {"Table 3.2": (("length_rmse_cm", "cm"), ("length_rrmse_pct", "%")),
                     "Table 3.3": (("moment_arm_rmse_cm", "cm"), ("moment_arm_rrmse_pct", "%"))}
TRI_BIC = {"TRIlong": "TRI", "TRIlat": "TRI", "TRImed": "TRI", "BIClong": "BIC", "BICshort": "BIC"}


def _num(x):
    return None if pd.isna(x) else float(x)


def muscles(validation_csv: str, variant: str) -> list[Comparison]:
    """Tables 3.2-3.3: our muscles (the paths the later stages use) against the Holzbaur models, beside the
    study's RMSE and rRMSE. The study prints one moment-arm row for BIC and one for TRI: each head is compared
    with it."""
    t = pd.read_csv(validation_csv)
    t = t[t["variant"] == variant]
    out = []
    for r in t.itertuples(index=False):
        for item, quantities in MUSCLE_QUANTITIES.items():
            what = ("musculotendon length against Holzbaur's model" if item == "Table 3.2"
                    else "elbow moment arm against Holzbaur's model")
            for q, unit in quantities:
                out.append(Comparison(3, item, what, f"{variant}/{r.reference}/{r.muscle}", q, unit,
                                      _num(getattr(r, f"study_{q}")), _num(getattr(r, q))))
    return out


def study_weights(vs_thesis_csv: str) -> list[Comparison]:
    """Tables 4.4 (arm-only) and 4.12 (arm and muscles), OCP column: our solves at the study's optimal weights."""
    out = []
    for r in pd.read_csv(vs_thesis_csv).itertuples(index=False):
        item = f"Table {r.thesis_table}"
        for q, unit in (("rmse_traj_mm", "mm"), ("iter", ""), ("rrmse_q_pct", "%")):
            study = _num(getattr(r, f"thesis_{q}"))
            if study is not None:
                out.append(Comparison(4, item, "OCP solved at the study's optimal weights", r.variant, q, unit,
                                      study, _num(getattr(r, q))))
    return out


def statistica(variants: list[str]) -> list[Comparison]:
    """Tables 4.3, 4.10 (R²) and Eq. 4.18-4.19, Table 4.11 (coded coefficients): our regression of the study's
    own final designs (Tables 4.1, 4.7-4.9, as resources/thesis transcribes them), beside what Statistica
    printed. These need no solve: they test the fit, not the OCP."""
    out = []
    for variant in variants:
        design = thesis.final_design(variant)
        factors = [c for c in ("x_pT", "x_pQ", "x_pMu") if c in design]
        r2 = thesis.r_squared(variant).set_index("response")
        coefficients = thesis.coefficients(variant)
        fits = surface.fit_responses(design, factors, list(r2.index))
        r2_item = "Table 4.3" if variant == ARM_ONLY else "Table 4.10"
        coef_item = "Eq. 4.18-4.19" if variant == ARM_ONLY else "Table 4.11"
        for response, fit in fits.items():
            for q, ours in (("r2_pct", 100 * fit.r2), ("r2_adj_pct", 100 * fit.r2_adj)):
                out.append(Comparison(4, r2_item, "R² of the study's final design, refitted", f"{variant}/{response}",
                                      q, "%", str(r2.loc[response, q]), ours, digits_only=True))
            ours_coef = fit.coefficients().set_index("term")["estimate"]
            for c in coefficients[coefficients["response"] == response].itertuples(index=False):
                printed = str(c.estimate).replace("*", "").strip()
                out.append(Comparison(4, coef_item, "coded coefficient of the study's final design, refitted",
                                      f"{variant}/{response}", c.term, "", printed, float(ours_coef[c.term]),
                                      digits_only=True))
    return out


def calibration(vs_thesis_csv: str) -> list[Comparison]:
    """Table 4.13 (the optimal weights) and Tables 4.4/4.12 (predicted responses and the verification's RSD):
    our calibration on this study's recordings beside the study's."""
    out = []
    for r in pd.read_csv(vs_thesis_csv).to_dict("records"):
        v = r["variant"]
        for w in ("p_T", "p_Q", "p_Mu"):
            if _num(r.get(f"thesis_{w}")) and _num(r.get(w)) is not None:
                out.append(Comparison(4, "Table 4.13", "optimal weights of the calibration", v, w, "",
                                      r[f"thesis_{w}"], r[w]))
        item = "Table 4.4" if v == ARM_ONLY else "Table 4.12"
        for q, unit in (("rmse_traj_mm", "mm"), ("iter", ""), ("rrmse_q_pct", "%")):
            for kind, col, u in (("predicted", f"predicted_{q}", unit), ("RSD", f"rsd_{q}_pct", "%")):
                if col in r and _num(r.get(f"thesis_{col}")) is not None:
                    out.append(Comparison(4, item, f"{kind} at the calibration's optimum", v, col, u,
                                          r[f"thesis_{col}"], _num(r[col])))
    return out


def weight_selection(comparison_csv: str, pareto_csv: str | None) -> list[Comparison]:
    """Table 4.5 and the study's run times: our NSGA-II search and response-surface calibration beside the
    study's (its GA took 8.8 days, its RSM about one day)."""
    t = pd.read_csv(comparison_csv).set_index("method")
    out = []
    pairs = (("nsga2", "thesis_ga", "Table 4.5", "NSGA-II optimum"), ("rsm_study", "thesis_rsm", "Table 4.4",
                                                                         "run time of the RSM calibration"))
    for ours, theirs, item, what in pairs:
        if ours not in t.index or theirs not in t.index:
            continue
        quantities = (("p_T", ""), ("p_Q", ""), ("rmse_traj_mm", "mm"), ("iter", ""), ("wall_s", "s"))
        if ours == "rsm_study":  # its weights and responses are the calibration's rows (Tables 4.4, 4.13)
            quantities = (("wall_s", "s"),)
        for q, unit in quantities:
            out.append(Comparison(4, item, what, ours, q, unit, _num(t.loc[theirs, q]), _num(t.loc[ours, q])))
    if pareto_csv is None:  # ga.enabled false: no search, no front
        return out
    front = pd.read_csv(pareto_csv)
    ours_front = front[front["source"] == "ours"]
    theirs = front[front["source"] != "ours"]
    out.append(Comparison(4, "Table 4.5", "NSGA-II front", "nsga2", "front_points", "", float(len(theirs)),
                          float(len(ours_front.drop_duplicates(["p_T", "p_Q"])))))
    return out


def tasks(summary_csv: str) -> list[Comparison]:
    """Tables 4.14-4.16: rRMS_FM per muscle, RMSE_traj, iter and rRMSE_Q per task and cost."""
    t = pd.read_csv(summary_csv)
    t = t[t["study_value"].notna() & (t["model"] == "amm")]
    out = []
    for r in t.itertuples(index=False):
        if r.quantity == "rrms_fm_pct":
            item = "Table 4.14" if r.task == "efe" else "Table 4.16"
            case, what = f"{r.task}/{r.cost}/{r.muscle}", "muscle force's rRMS between costs"
        else:
            item = "Table 4.12" if r.task == "efe" else "Table 4.15"
            case, what = f"{r.task}/{r.cost}", "OCP of the functional task at the calibrated weights"
        unit = {"rmse_traj_mm": "mm", "iter": ""}.get(r.quantity, "%")
        out.append(Comparison(4, item, what, case, r.quantity, unit, float(r.study_value), float(r.value)))
    return out


STUDY_WORST_LOOP_MM = 5.70  # chapter 5.1: the worst loop-closure error, at the humerus brace


def exo_fit(loop_closure_csv: str) -> list[Comparison]:
    """Chapter 5.1: the customised device's worst loop-closure error (the study's 5.70 mm, humerus brace)."""
    t = pd.read_csv(loop_closure_csv)
    worst = t.groupby("brace")["error_mm"].max()
    brace = "upper_arm_brace" if "upper_arm_brace" in worst.index else worst.idxmax()
    return [Comparison(5, "Section 5.1", "worst loop-closure error of the customised device", brace, "error_mm",
                       "mm", "5.70", float(worst[brace]))]


STUDY_SIZING_MIN_REDUCTION_PCT = "97.8"  # chapter 5.1.4.2: every user joint's torque lowered by at least this


def exo_sizing(sizing_csv: str) -> list[Comparison]:
    """Table 5.1: the last trial of the sizing by selection (the study's S2), whether it meets the three conditions
    of success (1 yes, 0 no: the study's S2 did) and the smallest reduction of a user joint's RMS torque over the
    tasks (the study's 97.8 %)."""
    t = pd.read_csv(sizing_csv)
    selected = t[t["select"] == "motors"]
    last = (selected if len(selected) else t).iloc[-1]
    what = "the sizing by selection's last trial against the Control"
    return [Comparison(5, "Table 5.1", what, str(last["trial"]), "success", "", "1", float(bool(last["success"]))),
            Comparison(5, "Table 5.1", what, str(last["trial"]), "min_reduction_pct", "%",
                       STUDY_SIZING_MIN_REDUCTION_PCT, float(last["min_reduction_pct"]))]


def exo_misalignment(against_thesis_csv: str) -> list[Comparison]:
    """Beyond the study (its chapter 5 names misalignment as what may keep its C above Li's): along each line of the
    sweep, C at the largest offset beside the study's C of that task and cost (Table 5.3). Agreement says the swept
    misalignment accounts for the study's C; the offset that reaches it is in misalignment_vs_thesis.csv."""
    t = pd.read_csv(against_thesis_csv)
    return [Comparison(5, "Table 5.3 (misaligned)", f"C at the largest offset of the sweep ({r['largest_offset']:g} "
                       f"{r['unit']})", f"{r['braces']}/{r['axis']}/{r['line']}/{r['task']}/{r['cost']}",
                       "c_at_largest_pct", "%", _num(r["thesis_c_pct"]), _num(r["c_at_largest_pct"]))
            for r in t.to_dict("records") if _num(r["thesis_c_pct"]) is not None]


def exo_validation(validation_csv: str) -> list[Comparison]:
    """Tables 5.2-5.3: the user's elbow torque without and with the device, and the user torque ratio C."""
    out = []
    for r in pd.read_csv(validation_csv).to_dict("records"):
        for q, item, unit in (("rms_qh_elbow_without_nm", "Table 5.2", "N·m"),
                              ("rms_qh_elbow_with_nm", "Table 5.2", "N·m"), ("variation_pct", "Table 5.2", "%"),
                              ("c_pct", "Table 5.3", "%")):
            study = r.get(f"thesis_{q}")
            if q in r and _num(study) is not None:
                out.append(Comparison(5, item, "the user wearing the device", f"{r['task']}/{r['cost']}", q, unit,
                                      study, _num(r[q])))
    return out
