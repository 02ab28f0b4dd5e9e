"""RSM stage: the study's weight calibration (ch. 4.1.2), one iteration of the design-space search at a time.

Step 1 calibrates (p_T, p_Q) with the arm-only model; step 2, for each muscle cost, (p_T, p_Q, p_Mu) with the
arm-and-muscles model, p_T and p_Q on step 1's final space and p_Mu from the bound search of Table 4.6. An
iteration is: a design over the current space (`write_design`), its solves (the OCP stage, one job per batch of
points), a fit with its desirability optimum and the study's update rule (`fit_iteration`, whose decision.json
says whether the search goes on). Snakemake plans the next iteration from that decision (a checkpoint). The JSON
files passed between these jobs have one writer and one reader each: exomuscle.rsm.contracts.

Replicated centre points are identical deterministic solves: the OCP stage solves the first centre point only
and the design table keeps the replicates, which take its responses (pure error 0, as in the study).

Two parametrisations run through the same functions: "weights", the study's (the factors are the weights, coded
by rsm.coding), and "ratio" (beyond the study: log10 of the weights' ratios to a fixed p_T, responses optionally
on a log scale; exomuscle.rsm.ratio). Each has its own folder (results/rsm/<study>/<parametrisation>/) and its own
OCP designs (`ocp_design`).
"""
from __future__ import annotations

import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd

from exomuscle.core.io import write_table_csv
from exomuscle.core.resources import resource
from exomuscle.muscles import sharing
from exomuscle.rsm import doe, ratio, thesis
from exomuscle.rsm import surface as rsm
from exomuscle.rsm.contracts import SIMILAR_RSD_PCT, Decision, Final, Optimum, PmuBound, Space, Verification

log = logging.getLogger(__name__)
STEP1_VARIANT = "aom"
RESPONSES = {"aom": ("rmse_traj_mm", "iter")}
STUDY_RESPONSES = ("rmse_traj_mm", "iter", "rrmse_q_pct")  # step 2's in the study (Tables 4.7-4.12)
#: Step 2 also judges the forces themselves: how they share the joints' torque (muscles.sharing), each response
#: against the target config/README.md states (rsm.desirability.responses.<response>.target).
MUSCLE_RESPONSES = (*STUDY_RESPONSES, *sharing.RESPONSES)
CONFIRM = "confirm"  # the kind of the ratio search's one-point iteration that checks an inside optimum
SOLVE_COLUMNS = ["status", "success", "iter", "wall_s", "rmse_traj_mm", "rrmse_q_pct", *sharing.RESPONSES,
                 "T", "Q", "Mu", "objective"]
WEIGHTS = "weights"  # the study's parametrisation
#: The OCP designs of each parametrisation: <prefix>-it<i>, <prefix>-verify (and the study's rsm-bbd).
OCP_DESIGN_PREFIX = {WEIGHTS: "rsm", ratio.NAME: "rsm-ratio"}


def ocp_design(parametrisation: str, what: str) -> str:
    """The OCP design name of an iteration ("it3"), of the verification ("verify") or of the Box-Behnken
    comparison ("bbd") of a parametrisation: rsm-it3, rsm-ratio-verify, ..."""
    return f"{OCP_DESIGN_PREFIX[parametrisation]}-{what}"


def factors_of(variant: str, parametrisation: str = WEIGHTS) -> tuple[str, ...]:
    if parametrisation == ratio.NAME:
        return ratio.factors_of(variant)
    return ("p_T", "p_Q") if variant == STEP1_VARIANT else ("p_T", "p_Q", "p_Mu")


def responses_of(variant: str) -> tuple[str, ...]:
    return RESPONSES.get(variant, MUSCLE_RESPONSES)


def response_targets(variant: str, rsm_cfg: dict, parametrisation: str = WEIGHTS) -> dict[str, float | None]:
    """Each response's good-enough value: rsm.desirability.responses.<response>.target, or in the ratio search
    rsm.ratio.targets where it names one."""
    targets = {r: rsm_cfg["desirability"]["responses"][r].get("target") for r in responses_of(variant)}
    if parametrisation == ratio.NAME:
        targets.update({r: v for r, v in rsm_cfg["ratio"]["targets"].items() if v is not None and r in targets})
    return targets


def agreement(predicted: float, solved: float, target: float | None) -> tuple[float, bool]:
    """|RSD| (%) of a prediction against its solve (Eq. 4.15; a quadratic can predict below zero, which makes the
    RSD negative) and whether the two agree: within the study's 10 %, or both at or below the response's target.
    Where a response is as good as it needs to be its RSD measures noise: an antagonist share predicted at 0.3 %
    and solved at 0.1 % is 100 % RSD, and the same verdict on the forces."""
    spread = abs(rsm.rsd(predicted, solved))
    both_met = target is not None and predicted <= target and solved <= target
    return spread, bool(spread < SIMILAR_RSD_PCT or both_met)


def design_kind(variant: str, rsm_cfg: dict, parametrisation: str = WEIGHTS) -> str:
    """Step 1 has two factors: always the face-centred design (Box-Behnken needs three). The ratio
    parametrisation: one factor in step 1 (levels), two in step 2 (face-centred)."""
    if parametrisation == ratio.NAME:
        return ratio.design_kind(variant)
    return "fcd" if variant == STEP1_VARIANT else rsm_cfg["step2"]["design"]


def solved_points(kind: str, k: int) -> int:
    """Points a design solves: its non-centre points and one centre point (the replicates are copies)."""
    coded = doe.face_centred_ccd(k, 1) if kind == "fcd" else doe.box_behnken(k, 1)
    return len(coded)


def iteration_points(variant: str, rsm_cfg: dict) -> int:
    """Points one iteration of a variant's search in the study's parametrisation solves (known from its
    rsm_params before the design exists; the ratio search's depend on its earlier iterations: rsm.smk reads
    them from its design)."""
    return solved_points(design_kind(variant, rsm_cfg), len(factors_of(variant)))


# --- designs -----------------------------------------------------------------------------------------------
def write_design(space: dict[str, tuple[float, float]], kind: str, n_center: int, variant: str, full_csv: str,
                 ocp_csv: str, space_json: str, origin: dict, coding: str = "linear",
                 ratio_cfg: dict | None = None, solved_before: pd.DataFrame | None = None,
                 reused_csv: str | None = None) -> pd.DataFrame:
    """The design over `space` (full, with its replicates, in the study's run order) and the points to solve.
    `origin` says where the space comes from, written into space.json: {"from": why, "iteration": i}, either
    or both left out. With `ratio_cfg` (rsm.ratio: p_T, levels) the space is one of the ratio parametrisation's
    (`kind` and `coding` are then its own: ratio.design_kind, linear in the log10 ratios), and its points that
    an earlier iteration solved (`solved_before`, from `earlier_solves`) are not solved again: the design names
    them (`reused_from`), takes the earlier weights exactly, and `reused_csv` holds their responses."""
    unknown = set(origin) - {"from", "iteration"}
    if unknown:
        raise ValueError(f"origin of a design space: unknown keys {sorted(unknown)} (allowed: from, iteration)")
    extra = {}
    if ratio_cfg is not None:
        factors = {f: tuple(space[f]) for f in ratio.factors_of(variant)}
        kind, coding = ratio.design_kind(variant), "linear"
        levels = ratio_cfg.get("levels", 5) if kind == "line" else None
        table = ratio.design_table(variant, factors, n_center, ratio_cfg["p_T"], levels or 5)
        extra = dict(parametrisation=ratio.NAME, fixed={"p_T": float(ratio_cfg["p_T"])}, levels=levels)
        table = _take_earlier_solves(table, tuple(factors), solved_before, reused_csv)
    else:
        factors = {f: tuple(space[f]) for f in factors_of(variant)}
        fixed = {} if "p_Mu" in factors else {"p_Mu": 0.0}
        table = doe.design_table(kind, factors, n_center, fixed=fixed, coding=coding)
    write_table_csv(full_csv, table)
    write_table_csv(ocp_csv, table[to_solve(table)][["point_id", "p_T", "p_Q", "p_Mu"]])
    Space(variant=variant, kind=kind, n_center=n_center, coding=coding, space=factors, origin=origin.get("from"),
          iteration=origin.get("iteration"), **extra).write(space_json)
    return table


def write_confirmation_design(previous: Decision, variant: str, full_csv: str, ocp_csv: str, space_json: str,
                              origin: dict, ratio_cfg: dict, solved_before: pd.DataFrame | None = None,
                              reused_csv: str | None = None) -> pd.DataFrame:
    """The ratio search's confirmation (kind "confirm"): the previous fit's optimum alone, in its space, taken
    from an earlier solve if one was at the same ratios (as `write_design` does)."""
    if not previous.confirm_next or previous.optimum is None:
        raise ValueError(f"{variant} iteration {previous.iteration}: its decision asks for no confirmation")
    space = dict(previous.space)
    table = ratio.confirmation_table(variant, space, previous.optimum.actual, ratio_cfg["p_T"])
    table = _take_earlier_solves(table, ratio.factors_of(variant), solved_before, reused_csv)
    write_table_csv(full_csv, table)
    write_table_csv(ocp_csv, table[to_solve(table)][["point_id", "p_T", "p_Q", "p_Mu"]])
    Space(variant=variant, kind=CONFIRM, n_center=0, coding="linear", space=space, origin=origin.get("from"),
          iteration=origin.get("iteration"), parametrisation=ratio.NAME, fixed={"p_T": float(ratio_cfg["p_T"])}
          ).write(space_json)
    return table


def _take_earlier_solves(table: pd.DataFrame, factors: tuple[str, ...], solved_before: pd.DataFrame | None,
                         reused_csv: str | None) -> pd.DataFrame:
    """A ratio design with the points an earlier iteration solved taken from it (`_with_reused`); their
    responses written to `reused_csv`."""
    taken = ratio.reuse(table, pd.DataFrame() if solved_before is None else solved_before, tuple(factors))
    if reused_csv is not None:
        columns = ["point_id", "from_iteration", "from_point", *SOLVE_COLUMNS]
        write_table_csv(reused_csv, taken[columns] if len(taken) else pd.DataFrame(columns=columns))
    return _with_reused(table, taken, [*factors, "p_T", "p_Q", "p_Mu"])


def reused(table: pd.DataFrame) -> pd.Series:
    """The design's runs that take an earlier iteration's solve (`reused_from` set; read back, "" is NaN)."""
    if "reused_from" not in table:
        return pd.Series(False, index=table.index)
    return table["reused_from"].notna() & table["reused_from"].astype(object).ne("")


def to_solve(table: pd.DataFrame) -> pd.Series:
    """The design's runs its OCP design solves: neither a replicate nor a point an earlier iteration solved."""
    return table["replicate_of"].isna() & ~reused(table)


def _with_reused(table: pd.DataFrame, taken: pd.DataFrame, exact: list[str]) -> pd.DataFrame:
    """The design with `reused_from` ("it<j> point <p>", "" for a point to solve) and, on a reused point, the
    earlier point's exact factors and weights (they agree to 1e-9 decades; the table shows what was solved)."""
    out = table.copy()
    out.insert(out.columns.get_loc("replicate_of") + 1, "reused_from", "")
    for _, row in taken.iterrows():
        at = out.index[out["point_id"] == row["point_id"]]
        out.loc[at, "reused_from"] = f"it{int(row['from_iteration'])} point {int(row['from_point'])}"
        out.loc[at, exact] = row[exact].to_numpy(dtype=float)
    return out


def earlier_solves(design_responses_csvs: list[str]) -> pd.DataFrame:
    """The points earlier iterations of a search solved, from their fits' design_responses.csv given in
    iteration order: one row per solve (replicates and points those iterations reused left out), with its
    iteration."""
    frames = []
    for j, path in enumerate(design_responses_csvs):
        table = pd.read_csv(path)
        own = to_solve(table)
        frames.append(table[own].drop(columns=["replicate_of", "reused_from"], errors="ignore").assign(iteration=j))
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def first_space(variant: str, rsm_cfg: dict, step1_last: Decision | None, pmu_bound: PmuBound | None,
                parametrisation: str = WEIGHTS) -> dict:
    """Iteration 0: step 1 from the config; step 2 on the (p_T, p_Q) space of step 1's last iteration (its
    decision.json) and [bound/100, bound] (for the ratio parametrisation: ratio.first_space)."""
    if parametrisation == ratio.NAME:
        optimum = None if step1_last is None or step1_last.optimum is None else step1_last.optimum.actual
        return ratio.first_space(variant, rsm_cfg["ratio"], None if step1_last is None else step1_last.space,
                                 None if pmu_bound is None else pmu_bound.p_Mu_upper, optimum)
    if variant == STEP1_VARIANT:
        return {f: tuple(rsm_cfg["step1"][f]) for f in ("p_T", "p_Q")}
    if step1_last is None or pmu_bound is None:
        raise ValueError(f"{variant}: step 2 needs step 1's last decision and the p_Mu bound")
    bound = pmu_bound.p_Mu_upper
    return {"p_T": tuple(step1_last.space["p_T"]), "p_Q": tuple(step1_last.space["p_Q"]),
            "p_Mu": (bound / 100.0, bound)}


# --- one iteration's fit and decision ----------------------------------------------------------------------
def with_responses(design: pd.DataFrame, solved: pd.DataFrame, taken: pd.DataFrame | None = None) -> pd.DataFrame:
    """The full design with every run's responses; replicates take those of the point they replicate, and a
    reused point those of the earlier solve (`taken`, the design's reused.csv)."""
    if taken is not None and len(taken):
        solved = pd.concat([solved, taken.drop(columns=["from_iteration", "from_point"])], ignore_index=True)
    solved = solved.set_index("point_id")
    source = design["replicate_of"].fillna(design["point_id"]).astype(int)
    missing = sorted(set(source) - set(solved.index))
    if missing:
        raise ValueError(f"no solve for design points {missing}")
    out = design.copy()
    for col in SOLVE_COLUMNS:
        out[col] = solved.loc[source, col].to_numpy()
    return out


def desirability_specs(table: pd.DataFrame, responses: tuple[str, ...], cfg: dict,
                       targets: dict[str, float | None] | None = None,
                       indifference_pct: dict[str, float | None] | None = None) -> tuple[dict, dict]:
    """Per response: its Desirability (low/high from the config, else the observed range; a target, the ratio
    parametrisation's rsm.ratio.targets, caps low: see surface.Desirability), or the reason it is left out (a
    response that does not vary carries no information: d would be 1 everywhere). An indifference
    (rsm.ratio.indifference_pct) is a target relative to the design's best run: best x (1 + pct/100), the
    larger of the two when both are given."""
    specs, skipped = {}, {}
    for r in responses:
        c = cfg["responses"][r]
        if table[r].nunique() == 1:
            skipped[r] = f"{r} is {table[r].iloc[0]:g} at every run: not fitted, left out of the desirability"
            continue
        low = table[r].min() if c.get("low") is None else c["low"]
        high = table[r].max() if c.get("high") is None else c["high"]
        if not high > low:
            raise ValueError(f"rsm.desirability.responses.{r}: high ({high:g}) must exceed low ({low:g})")
        target = (targets or {}).get(r)
        pct = (indifference_pct or {}).get(r)
        if pct is not None:
            band = float(table[r].min()) * (1.0 + pct / 100.0)
            target = band if target is None else max(float(target), band)
        specs[r] = rsm.Desirability(low=float(low), high=float(high), s=c["shape"], weight=c["weight"],
                                    target=None if target is None else float(target)).resolved(table[r])
    return specs, skipped


def _limit_breaches(space: dict, new_space: dict, limits: dict[str, list[float]]) -> dict[str, str]:
    """The factors whose next space would leave the ratio search's limits (rsm.ratio.limits), and why."""
    out = {}
    for f, (low, high) in new_space.items():
        lo, hi = limits.get(f, (-math.inf, math.inf))
        if tuple(new_space[f]) != tuple(space[f]) and (low < lo or high > hi):
            out[f] = (f"{f}'s optimum sits at a bound of [{space[f][0]:g}, {space[f][1]:g}] and the next space "
                      f"[{low:g}, {high:g}] leaves its limits [{lo:g}, {hi:g}] (rsm.ratio.limits)")
    return out


def solved_design(design_csv: str, responses_csv: str, out: Path,
                  reused_csv: str | None = None) -> tuple[pd.DataFrame, dict[int, str]]:
    """The design with its responses (written to out/design_responses.csv) and the points whose solve failed
    (point_id -> IPOPT status). A failed solve's run is kept, flagged `excluded` with its reason, and left out of
    the regression: a non-converged iterate is no response. A replicate of a failed point goes with it, and so
    does a reused point whose earlier solve failed (the same weights fail the same way)."""
    out.mkdir(parents=True, exist_ok=True)
    taken = pd.read_csv(reused_csv) if reused_csv else None
    table = with_responses(pd.read_csv(design_csv), pd.read_csv(responses_csv), taken)
    source = table["replicate_of"].fillna(table["point_id"]).astype(int)
    failed_runs = ~table["success"].astype(bool)
    table["excluded"] = failed_runs
    table["exclusion_reason"] = [
        "" if not bad else (f"its solve did not converge ({status})" if pid == src else
                            f"replicate of point {src}, whose solve did not converge ({status})")
        for bad, pid, src, status in zip(failed_runs, table["point_id"], source, table["status"])]
    write_table_csv(out / "design_responses.csv", table)
    failed = table[failed_runs & table["replicate_of"].isna()]
    return table, dict(zip(failed["point_id"].astype(int), failed["status"].astype(str)))


def unfittable(table: pd.DataFrame, factors: list[str]) -> str | None:
    """Why the quadratic of Eq. 4.12 cannot be fitted to these runs (None if it can): it needs more runs than
    terms and a model matrix of full rank, so that every term stays estimable without the excluded points."""
    terms = rsm.quadratic_terms(len(factors))
    coded = table[factors].to_numpy(dtype=float)
    matrix = np.column_stack([np.prod(coded[:, list(t)], axis=1) if t else np.ones(len(coded)) for t in terms])
    if len(coded) <= len(terms):
        return f"{len(coded)} runs are left, and the quadratic has {len(terms)} terms"
    rank = np.linalg.matrix_rank(matrix)
    if rank < len(terms):
        return f"the runs left determine only {rank} of the quadratic's {len(terms)} terms"
    return None


def fit_design(table: pd.DataFrame, space: dict, variant: str, rsm_cfg: dict, out: Path,
               scales: dict[str, str] | None = None, targets: dict[str, float | None] | None = None,
               indifference_pct: dict[str, float | None] | None = None):
    """Quadratic fits of the responses that vary (written to out) and their desirability specifications.
    `scales` (the ratio parametrisation's rsm.ratio.scales) models a response on the log10 scale ("log10"), on
    its own ("linear") or on the one its residuals call for ("auto": response_scales); the decisions, with the
    evidence, are written to out/scales.csv and returned as a fourth value (None without `scales`). `targets`
    (rsm.ratio.targets) are the responses' good-enough values, `indifference_pct` (rsm.ratio.indifference_pct)
    their bands above the best run (desirability_specs)."""
    specs, skipped = desirability_specs(table, responses_of(variant), rsm_cfg["desirability"], targets,
                                        indifference_pct)
    if not specs:
        raise ValueError(f"{variant}: no response varies over the design")
    factors = [doe.coded_name(f) for f in space]
    chosen = None
    if scales is not None:
        evidence = response_scales(table, factors, list(specs), scales)
        write_table_csv(out / "scales.csv", evidence)
        chosen = dict(zip(evidence["response"], evidence["scale"]))
    fits = rsm.fit_responses(table, factors, list(specs), chosen)
    rsm.write_fit(fits, out)
    return fits, specs, skipped, chosen


def response_scales(table: pd.DataFrame, factors: list[str], responses: list[str],
                    scales: dict[str, str]) -> pd.DataFrame:
    """The scale each response is modelled on, and why: "log10" or "linear" as configured, or for "auto" the
    one Box and Cox's comparison of the residuals prefers (surface.log_scale_evidence: the log scale when the
    quadratic fitted to ln y, its residual SS scaled by the squared geometric mean of y, leaves less than the
    quadratic fitted to y). The evidence is computed for every response, whatever is configured."""
    rows = []
    for r in responses:
        setting = scales.get(r, "linear")
        e = rsm.log_scale_evidence(table, factors, r)
        if setting == "auto":
            scale = "log10" if e["prefers_log"] else "linear"
            why = (f"auto: Box-Cox scaled residual SS {e['ss_log_scaled']:.3g} (log) against {e['ss_linear']:.3g} "
                   f"(linear)" if e["ss_log_scaled"] is not None else "auto: a value <= 0 has no log scale")
        else:
            scale, why = setting, f"configured ({setting})"
        rows.append({"response": r, "setting": setting, "scale": scale, "ss_linear": e["ss_linear"],
                     "ss_log_scaled": e["ss_log_scaled"], "residuals_prefer_log": e["prefers_log"],
                     "y_max_over_min": e["y_max_over_min"], "why": why})
    return pd.DataFrame(rows)


def fit_iteration(design_csv: str, responses_csv: str, space_json: str, variant: str, iteration: int,
                  rsm_cfg: dict, fit_dir: str, decision_json: str, reused_csv: str | None = None,
                  earlier_spaces: list[dict] | None = None, previous: Decision | None = None) -> dict:
    """Fit, optimise the desirability, apply the update rule; decision.json says what happens next. Returns the
    decision as written (its JSON mapping). The ratio parametrisation also takes its design's reused points
    (`reused_csv`) and the spaces its earlier iterations searched (`earlier_spaces`): a factor the update rule
    moves back to bounds searched already is centred on the optimum instead (ratio.recentred), and the search
    stops converged if the space that gives was searched too.

    A failed solve (max_iter, a restoration failure, ...) is excluded from the fit and named in the decision
    (`excluded`: point -> status) and in design_responses.csv. Only when the runs left cannot determine the
    quadratic does the search stop: no optimum, `final` true and `converged` false.

    An iteration of kind "confirm" (the ratio search's check of the `previous` decision's inside optimum) has
    nothing to fit: `confirm_iteration`."""
    out = Path(fit_dir)
    space_info = Space.read(space_json)
    if space_info.kind == CONFIRM:
        if previous is None or not previous.confirm_next:
            raise ValueError(f"{space_json}: a confirmation needs the decision that asked for it")
        return confirm_iteration(design_csv, responses_csv, variant, iteration, rsm_cfg, out, decision_json,
                                 previous, reused_csv)
    space = dict(space_info.space)
    table, failed = solved_design(design_csv, responses_csv, out, reused_csv)
    fresh = to_solve(table)
    solved = dict(variant=variant, iteration=iteration, kind=space_info.kind, space=space, n_runs=len(table),
                  n_solved=int(fresh.sum()), solve_wall_s=float(table.loc[fresh, "wall_s"].sum()))
    if "reused_from" in table:
        solved["n_reused"] = int(reused(table).sum())
    named = ", ".join(f"point {p} ({s})" for p, s in failed.items())
    kept = table[~table["excluded"]]
    cannot = unfittable(kept, [doe.coded_name(f) for f in space]) if failed else None
    if cannot:
        why = f"solves failed: {named}; without them {cannot}: the search stops"
        log.error("%s iteration %d: %s", variant, iteration, why)
        return _write_decision(decision_json, Decision(**solved, final=True, converged=False, next_space=None,
                                                       reason=why, excluded={str(p): s for p, s in failed.items()}))
    if failed:
        log.warning("%s iteration %d: solves failed: %s; excluded from the fit (design_responses.csv says why)",
                    variant, iteration, named)
    excluded_note = f"; excluded from the fit: {named}" if failed else ""
    table = kept
    by_ratio = space_info.parametrisation == ratio.NAME
    scales = rsm_cfg["ratio"]["scales"] if by_ratio else None
    targets = response_targets(variant, rsm_cfg, space_info.parametrisation)
    indifference = rsm_cfg["ratio"].get("indifference_pct") if by_ratio else None
    fits, specs, skipped, chosen = fit_design(table, space, variant, rsm_cfg, out, scales, targets, indifference)
    coding = space_info.coding
    optimum = rsm.optimize_desirability(fits, specs, space, coding=coding)
    weights = ratio.weights(optimum.actual, space_info.fixed["p_T"]) if by_ratio else None
    write_table_csv(out / "optimum.csv", optimum.to_frame() if weights is None else
                    optimum.to_frame().assign(**weights))
    rsm.plot_profiles(fits, optimum, out / "profiles.png")
    _, both = rsm.full_vs_reduced(fits, specs, space, coding=coding)
    write_table_csv(out / "full_vs_reduced.csv", both)
    new_space, reasons = rsm.update_space(space, optimum, rsm_cfg["desirability"]["threshold"],
                                          scope=rsm_cfg["desirability"]["scope"],
                                          shift=ratio.SHIFT_DECADES if by_ratio else None)
    converged = all(tuple(new_space[f]) == tuple(space[f]) for f in space)
    narrowing, recentring, cycled = {}, {}, None
    if by_ratio:  # an inside optimum is confirmed before the space narrows: see confirm_next below
        levels = ratio.levels_of(variant, space_info.levels or 3)
        if converged:
            new_space, narrowing = ratio.narrowed(space, optimum.actual, rsm_cfg["ratio"]["narrow_to_decades"],
                                                  levels)
            reasons = {**reasons, **narrowing}
            converged = not narrowing
        else:
            new_space, recentring = ratio.recentred(space, new_space, optimum.actual, [*(earlier_spaces or ()), space],
                                                    levels)
            reasons = {**reasons, **recentring}
            if recentring and any(ratio.same_space(new_space, seen) for seen in [*(earlier_spaces or ()), space]):
                cycled = "the space centred on the optimum was searched too"
                converged, new_space = True, dict(space)
    last = iteration + 1 >= rsm_cfg["max_iterations"]
    breaches = _limit_breaches(space, new_space, rsm_cfg["ratio"]["limits"]) if by_ratio else {}
    banded = {r for r, pct in (indifference or {}).items() if pct is not None}
    met = "".join(f"; {r} meets its target ({specs[r].target:g}"
                  f"{f', at most {indifference[r]:g} % above the best run' if r in banded else ''}) at every run: "
                  f"d = 1 everywhere" for r in specs if specs[r].met)
    if cycled:
        why = f"the update rule goes back to bounds searched already and {cycled}: the search has converged"
    elif converged:
        why = "no factor changes: the search has converged"
    elif breaches:
        why = "; ".join(breaches.values()) + ": stopped unconverged"
    elif last:
        why = f"max_iterations ({rsm_cfg['max_iterations']}) reached before convergence"
    elif narrowing:
        why = ("the optimum sits inside the space: one solve there checks its prediction before the space "
               "narrows around it, next iteration")
    elif recentring:
        why = "the update rule goes back to bounds searched already: centred on the optimum instead, next iteration"
    else:
        why = "a factor's optimum sits at a bound: next iteration"
    decision = Decision(
        **solved, final=converged or last or bool(breaches), converged=converged,
        next_space=None if converged or breaches else new_space, reasons=reasons, skipped_responses=skipped,
        reason=why + met + excluded_note,
        optimum=Optimum.of(optimum, weights), fit={r: {"r2": f.r2, "r2_adj": f.r2_adj} for r, f in fits.items()},
        lowest_pQ_Q=float((table["p_Q"] * table["Q"]).min()), scales=chosen,
        excluded={str(p): s for p, s in failed.items()} or None,
        confirm_next=bool(narrowing) and not (last or breaches))
    log.info("%s iteration %d: D = %.3f at %s; %s", variant, iteration, optimum.desirability, optimum.actual,
             decision.reason)
    return _write_decision(decision_json, decision)


def confirm_iteration(design_csv: str, responses_csv: str, variant: str, iteration: int, rsm_cfg: dict,
                      out: Path, decision_json: str, previous: Decision, reused_csv: str | None = None) -> dict:
    """The ratio search's confirmation: the previous fit's inside optimum, solved alone, against its prediction.
    Within 10 % RSD for every predicted response (the study's verification criterion), the search has converged
    and this solve is its verification; otherwise, or if the solve failed, it goes on in the narrowed space the
    previous decision planned. The decision repeats the previous fit's space, optimum and fit."""
    table, failed = solved_design(design_csv, responses_csv, out, reused_csv)
    point = table.iloc[0]
    targets = response_targets(variant, rsm_cfg, ratio.NAME)
    checked = {} if failed else {r: agreement(p, float(point[r]), targets.get(r))
                                 for r, p in previous.optimum.predicted.items() if p is not None}
    rsd_pct = {r: spread for r, (spread, _) in checked.items()}
    verified = not failed and all(agree for _, agree in checked.values())
    last = iteration + 1 >= rsm_cfg["max_iterations"]
    shown = ", ".join(f"{r} {v:.2g} %" for r, v in rsd_pct.items())
    if verified:
        why = f"the optimum's prediction holds (RSD {shown}): the search has converged"
    else:
        why = (f"the confirmation solve did not converge ({next(iter(failed.values()))})" if failed else
               f"the optimum's prediction misses (RSD {shown}; {SIMILAR_RSD_PCT:g} % allowed, or both at or "
               f"below the response's target)")
        why += (f"; max_iterations ({rsm_cfg['max_iterations']}) reached before convergence" if last else
                ": the space narrows around it, next iteration")
    fresh = to_solve(table)
    decision = Decision(
        variant=variant, iteration=iteration, kind=CONFIRM, space=previous.space, n_runs=len(table),
        n_solved=int(fresh.sum()), solve_wall_s=float(table.loc[fresh, "wall_s"].sum()),
        final=verified or last, converged=verified, next_space=None if verified or last else previous.next_space,
        reason=why, reasons=previous.reasons, skipped_responses=previous.skipped_responses,
        optimum=previous.optimum, fit=previous.fit, lowest_pQ_Q=previous.lowest_pQ_Q, scales=previous.scales,
        excluded={str(p): s for p, s in failed.items()} or None, n_reused=int(reused(table).sum()),
        rsd_pct=rsd_pct)
    log.info("%s iteration %d: confirmation at %s; %s", variant, iteration, previous.optimum.actual, why)
    return _write_decision(decision_json, decision)


def _write_decision(path: str, decision: Decision) -> dict:
    decision.write(path)
    return decision.to_json()


# --- the verification run and the summary of a search ------------------------------------------------------
def write_verification_design(decision_json: str, out_csv: str) -> None:
    """One point at the final desirability optimum."""
    d = Decision.read(decision_json)
    if d.optimum is None:
        raise ValueError(f"{decision_json}: the search ended without an optimum ({d.reason})")
    w = {"p_Mu": 0.0, **d.optimum.ocp_weights}
    write_table_csv(out_csv, pd.DataFrame([{"point_id": 0, "p_T": w["p_T"], "p_Q": w["p_Q"], "p_Mu": w["p_Mu"]}]))


def summarise(decision_jsons: list[str], verification_csv: str | None, variant: str, out_json: str,
              history_csv: str, verification_out: str, pmu_bound_json: str | None = None,
              parametrisation: str = WEIGHTS, targets: dict[str, float | None] | None = None) -> dict:
    """final.json (final space, optimum, RSD of the verification), history.csv (one row per iteration) and
    verification.csv (predicted beside solved, as Tables 4.4 and 4.12; `similar` within 10 % RSD or both at or
    below the response's `targets`: see agreement). Returns final.json's JSON mapping.

    A ratio search that ends on a confirmation (kind "confirm") has solved its optimum already: that solve, in
    the confirmation's fit/design_responses.csv, is the verification, and `verification_csv` is not given."""
    decisions = [Decision.read(p) for p in decision_jsons]
    last = decisions[-1]
    confirmed = last.kind == CONFIRM
    if confirmed:
        if verification_csv is not None:
            raise ValueError(f"{decision_jsons[-1]}: a search that ends on a confirmation has its verification")
        verification_csv = str(Path(decision_jsons[-1]).parent / "fit" / "design_responses.csv")
    rows = []
    for d in decisions:
        row = {"iteration": d.iteration, "kind": d.kind, "n_runs": d.n_runs, "n_solved": d.n_solved,
               **({} if d.n_reused is None else {"n_reused": d.n_reused}),
               "n_failed": len(d.excluded or {}), "solve_wall_s": d.solve_wall_s, "decision": d.reason}
        for f, (lo, hi) in d.space.items():
            row[f"{f}_low"], row[f"{f}_high"] = lo, hi
        if d.optimum:
            row["desirability"] = d.optimum.desirability
            row.update({f"{f}_opt": v for f, v in d.optimum.actual.items()})
            if d.optimum.weights is not None:
                row.update({f"{f}_opt": v for f, v in d.optimum.weights.items()})
            row.update({f"{f}_reason": r for f, r in d.reasons.items()})
            if d.scales is not None:
                row.update({f"{r}_scale": v for r, v in d.scales.items()})
        if d.rsd_pct is not None:
            row.update({f"rsd_{r}_pct": v for r, v in d.rsd_pct.items()})
        rows.append(row)
    write_table_csv(history_csv, pd.DataFrame(rows))
    bound = PmuBound.read(pmu_bound_json) if pmu_bound_json else None
    n_solves = int(sum(d.n_solved for d in decisions))
    verification, rsd_pct, similar, ver_rows = None, None, None, []
    if verification_csv and last.optimum:
        solved = pd.read_csv(verification_csv).iloc[0]
        success = bool(solved["success"])
        verification = Verification(status=str(solved["status"]), success=success, wall_s=float(solved["wall_s"]),
                                    responses={r: float(solved[r]) for r in responses_of(variant)}
                                    if success else None)
        n_solves += 0 if confirmed else 1  # a confirmation's solve is counted with its iteration
        if not verification.success:  # its responses are no verification: recorded, not compared
            log.error("%s: the verification solve failed (%s)", variant, verification.status)
        for r, predicted in (last.optimum.predicted.items() if verification.success else ()):
            value = float(solved[r])
            target = (targets or {}).get(r)
            spread, agree = agreement(predicted, value, target)
            ver_rows.append({"response": r, "predicted": predicted, "solved": value, "target": target,
                             "rsd_pct": spread, "similar": agree})
        rsd_pct = {row["response"]: row["rsd_pct"] for row in ver_rows}
        similar = {row["response"]: row["similar"] for row in ver_rows}
    write_table_csv(verification_out, pd.DataFrame(ver_rows, columns=["response", "predicted", "solved", "target",
                                                                      "rsd_pct", "similar"]))
    final = Final(variant=variant, iterations=len(decisions), converged=last.converged, reason=last.reason,
                  final_space=last.space, optimum=last.optimum, lowest_pQ_Q=last.lowest_pQ_Q, n_solves=n_solves,
                  solve_wall_s=float(sum(d.solve_wall_s for d in decisions)),
                  p_Mu_upper_bound=bound.p_Mu_upper if bound else None,
                  n_solves_bound_search=bound.n_solves if bound else None, verification=verification,
                  rsd_pct=rsd_pct, parametrisation=parametrisation, similar=similar)
    final.write(out_json)
    return final.to_json()


def final_beside_thesis(variant: str, fit_dir: str, design_out: str, coefficients_out: str, r2_out: str) -> None:
    """Our final iteration beside the study's: run by run (same coded point, Tables 4.1/4.7-4.9), coefficient by
    coefficient (Eq. 4.18-4.19 / Table 4.11) and R² (Tables 4.3 / 4.10). Empty tables when the search ended
    without a fit (a failed solve: see decision.json)."""
    fit = Path(fit_dir)
    responses = list(responses_of(variant))
    factors = [doe.coded_name(f) for f in factors_of(variant)]
    if not (fit / "design_responses.csv").exists():
        for path, cols in ((design_out, ["run"]), (coefficients_out, ["response", "term"]), (r2_out, ["response"])):
            write_table_csv(path, pd.DataFrame(columns=cols))
        return
    ours = pd.read_csv(fit / "design_responses.csv")
    study = thesis.final_design(variant)
    # matched by coded point (the k-th replicate of a point with the k-th), not by run number: the study's
    # Table 4.1 prints runs 5-8 in another order than its regression used
    keys = [*factors, "replicate"]
    ours["replicate"] = ours.groupby(factors).cumcount()
    study["replicate"] = study.groupby(factors).cumcount()
    reported = [r for r in responses if r in study]  # the study has none of the sharing responses
    study = study[[*keys, "run", *factors_of(variant), *reported]].rename(
        columns={c: f"thesis_{c}" for c in ["run", *factors_of(variant), *reported]})
    merged = ours[["run", "type", *keys, *factors_of(variant), *responses]].merge(study, on=keys, how="outer")
    write_table_csv(design_out, merged.drop(columns="replicate").sort_values("run"))
    coefficients = pd.read_csv(fit / "coefficients.csv").merge(
        thesis.coefficients(variant).rename(columns={"estimate": "thesis_estimate"}), on=["response", "term"],
        how="outer")
    write_table_csv(coefficients_out, coefficients)
    summary = json.loads((fit / "fit.json").read_text())
    r2 = pd.DataFrame([{"response": r, "r2_pct": 100 * v["r2"], "r2_adj_pct": 100 * v["r2_adj"]}
                       for r, v in summary.items()])
    r2 = r2.merge(thesis.r_squared(variant).add_prefix("thesis_"), left_on="response", right_on="thesis_response",
                  how="outer")
    r2["response"] = r2["response"].fillna(r2["thesis_response"])
    write_table_csv(r2_out, r2.drop(columns="thesis_response"))


# --- the p_Mu bound (Table 4.6) ----------------------------------------------------------------------------
def search_pmu_bound(ocp, p_T: float, p_Q: float, threshold: float, first_exponent: int, last_exponent: int,
                     out_csv: str, out_json: str, predicted: bool = False) -> dict:
    """p_Mu = 10^e, e = first, first + 1, ...: the first e whose p_Mu·Mu reaches in magnitude the lowest p_Q·Q of
    step 1's final design is the upper bound of p_Mu's initial space (the study's rule, which speaks of the
    magnitude: Wen's cost is negative when the muscles work below their co-contraction force; p_T and p_Q at
    step 1's optimum).

    `predicted` (the ratio parametrisation's rsm.ratio.pmu_search) finds the same bound with fewer solves. The
    optimal Mu cannot rise as its weight p_Mu rises, so from the first solve's Mu no exponent below
    e* = ceil(log10(threshold / |Mu|)) can reach the threshold: the search solves e* - 1 (it must not reach it,
    the evidence that the bound is the first exponent that does) and goes on upward from e*. Should e* - 1 reach
    it after all (a local optimum, or Wen's sign change), every exponent from first + 1 is solved as without the
    prediction. A failed solve is recorded and the search goes on; no bound found is an error naming the range
    tried. Returns pmu_bound.json's JSON mapping."""
    rows, tried = [], {}

    def attempt(e: int) -> bool:
        p_mu = 10.0 ** e
        sol = ocp.solve({"p_T": p_T, "p_Q": p_Q, "p_Mu": p_mu})
        mu = sol.terms["Mu"]
        reached = bool(sol.success and abs(p_mu * mu) >= threshold)
        rows.append({"p_Mu": p_mu, "Mu": mu, "p_Mu_Mu": p_mu * mu, "threshold_pQ_Q": threshold,
                     "status": sol.status, "success": sol.success, "iter": sol.iterations,
                     "wall_s": sol.wall_s, "reached": reached})
        tried[e] = (reached, sol.success, mu)
        log.info("p_Mu 1e%d: p_Mu·Mu = %.3g (threshold %.3g), %s", e, p_mu * mu, threshold, sol.status)
        return reached

    def first_reached(exponents) -> int | None:
        return next((e for e in exponents if (tried[e][0] if e in tried else attempt(e))), None)

    found = None if first_exponent > last_exponent else first_reached([first_exponent])
    start = first_exponent + 1
    _, first_ok, mu = tried.get(first_exponent, (False, False, 0.0))
    if found is None and predicted and first_ok and mu != 0:
        jump = min(max(math.ceil(math.log10(threshold / abs(mu))), first_exponent + 1), last_exponent)
        if jump - 1 > first_exponent and attempt(jump - 1):
            log.warning("p_Mu 1e%d reaches the threshold below the predicted 1e%d: every exponent from 1e%d is "
                        "solved", jump - 1, jump, first_exponent + 1)
        else:
            start = jump
    if found is None:
        found = first_reached(range(start, last_exponent + 1))
    write_table_csv(out_csv, pd.DataFrame(rows).sort_values("p_Mu", kind="stable"))  # a fallback solves out of order
    if found is None:
        raise ValueError(f"no p_Mu in 1e{first_exponent}..1e{last_exponent} reaches |p_Mu·Mu| >= {threshold:.3g}: "
                         "widen rsm.step2.pmu_search")
    bound = 10.0 ** found
    result = PmuBound(p_T=p_T, p_Q=p_Q, threshold_pQ_Q=threshold, p_Mu_upper=bound,
                      initial_space=(bound / 100.0, bound), n_solves=len(rows))
    result.write(out_json)
    return result.to_json()


# --- Box-Behnken against the face-centred design -----------------------------------------------------------
def compare_designs(bbd_design_csv: str, bbd_responses_csv: str, final_json: str, variant: str, rsm_cfg: dict,
                    fit_dir: str, comparison_csv: str) -> pd.DataFrame:
    """Fit the Box-Behnken design on the FCD's final space; its optimum beside the FCD's (same desirability
    settings), and what it cost in solves. A row without an optimum says why (a failed solve, or a search that
    ended without one)."""
    out = Path(fit_dir)
    final = Final.read(final_json)
    space = dict(final.final_space)
    table, failed = solved_design(bbd_design_csv, bbd_responses_csv, out)
    named = ", ".join(f"point {p} ({s})" for p, s in failed.items())
    kept = table[~table["excluded"]]
    cannot = unfittable(kept, [doe.coded_name(f) for f in space]) if failed else None
    fcd = final.optimum
    rows = [{"design": "fcd", "runs": doe.face_centred_ccd(len(space), rsm_cfg["n_center"]).shape[0],
             "solves": solved_points("fcd", len(space)), "note": "" if fcd else final.reason,
             **(_optimum_columns(fcd.desirability, fcd.actual, fcd.coded, fcd.predicted) if fcd else {})},
            {"design": "bbd", "runs": len(table), "solves": int(table["replicate_of"].isna().sum()),
             "note": (f"solves failed: {named}; " + (f"without them {cannot}: not fitted" if cannot else
                                                      "excluded from the fit")) if failed else ""}]
    if failed:
        log.error("%s Box-Behnken: %s", variant, rows[1]["note"])
    if not cannot:
        fits, specs, _, _ = fit_design(kept, space, variant, rsm_cfg, out)
        o = rsm.optimize_desirability(fits, specs, space, coding=rsm_cfg["coding"])
        rows[1].update(_optimum_columns(o.desirability, o.actual, o.coded,
                                        {r: v["predicted"] for r, v in o.responses.items()}))
    df = pd.DataFrame(rows)
    write_table_csv(comparison_csv, df)
    return df


def _optimum_columns(desirability: float, actual: dict, coded: dict, predicted: dict) -> dict:
    return {"desirability": desirability, **actual, **{f"{f}_coded": v for f, v in coded.items()},
            **{f"{r}_predicted": v for r, v in predicted.items()}}


# --- the calibrated weights beside the study's -------------------------------------------------------------
OPTIMAL_WEIGHT_COLUMNS = ["model", "cost", "p_T", "p_Q", "p_Mu", "desirability", "rsd_rmse_traj_pct", "rsd_iter_pct",
                          "rsd_rrmse_q_pct", *(f"rsd_{r}_pct" for r in sharing.RESPONSES), "verified"]


def optimal_weights(final_jsons: dict[str, str], study: str, out_csv: str, vs_thesis_csv: str) -> pd.DataFrame:
    """results/rsm/<study>/optimal_weights.csv (our Table 4.13 with the verification RSDs of Tables 4.4/4.12), and
    every number of the calibration beside the study's (resources/ocp/thesis_calibration.csv)."""
    thesis = pd.read_csv(resource("ocp", "thesis_calibration.csv")).set_index("variant")
    rows, compare = [], []
    for variant, path in final_jsons.items():
        final = Final.read(path)
        opt = final.optimum
        w = {"p_Mu": 0.0, **(opt.ocp_weights if opt else {})}
        coded = opt.coded if opt else {}
        predicted = opt.predicted if opt else {}
        rsd = final.rsd_pct or {}
        model, _, cost = variant.partition("-")
        row = {"model": model, "cost": cost, "p_T": w.get("p_T"), "p_Q": w.get("p_Q"), "p_Mu": w["p_Mu"],
               "desirability": opt.desirability if opt else None, "rsd_rmse_traj_pct": rsd.get("rmse_traj_mm"),
               "rsd_iter_pct": rsd.get("iter"), "rsd_rrmse_q_pct": rsd.get("rrmse_q_pct"),
               **{f"rsd_{r}_pct": rsd.get(r) for r in sharing.RESPONSES}, "verified": final.verified,
               "converged": final.converged, "iterations": final.iterations, "n_solves": final.n_solves,
               "study": study}
        rows.append(row)
        t = thesis.loc[variant]
        pair = {"variant": variant, "converged": final.converged, "iterations": final.iterations}
        for f in ("p_T", "p_Q", "p_Mu"):
            pair[f], pair[f"thesis_{f}"] = w.get(f), t[f]
            pair[f"x_{f.replace('_', '')}"], pair[f"thesis_x_{f.replace('_', '')}"] = \
                coded.get(doe.coded_name(f)), t[f"x_{f.replace('_', '')}"]
            lo_hi = final.final_space.get(f)
            pair[f"{f}_space"] = None if lo_hi is None else f"[{lo_hi[0]:.3g}, {lo_hi[1]:.3g}]"
            pair[f"thesis_{f}_space"] = None if pd.isna(t[f"{f}_low"]) else f"[{t[f'{f}_low']:.3g}, {t[f'{f}_high']:.3g}]"
        pair["p_Mu_upper_bound"], pair["thesis_p_Mu_upper_bound"] = final.p_Mu_upper_bound, t["p_Mu_upper_bound"]
        for r in STUDY_RESPONSES:
            pair[f"predicted_{r}"] = predicted.get(r)
            pair[f"thesis_predicted_{r}"] = t[f"predicted_{r}"]
            key = {"rmse_traj_mm": "rmse_traj", "iter": "iter", "rrmse_q_pct": "rrmse_q"}[r]
            pair[f"rsd_{key}_pct"], pair[f"thesis_rsd_{key}_pct"] = rsd.get(r), t[f"rsd_{key}_pct"]
        compare.append(pair)
    df = pd.DataFrame(rows)
    write_table_csv(out_csv, df[OPTIMAL_WEIGHT_COLUMNS + ["converged", "iterations", "n_solves", "study"]])
    write_table_csv(vs_thesis_csv, pd.DataFrame(compare))
    return df


# --- the parametrisations side by side ---------------------------------------------------------------------
def compare_parametrisations(runs: list[dict], out_csv: str) -> pd.DataFrame:
    """results/rsm/<study>/parametrisation_comparison.csv: per (variant, parametrisation), the search's outcome,
    its optimum (weights, and their log10 ratios to p_T), predicted beside solved responses at the verification
    with their RSD (Eq. 4.15), whether it verifies (the solve succeeded and every predicted response is within
    the study's 10 % RSD), and what it cost: solves of the designs and the verification, of the p_Mu bound search,
    and their wall times. `runs`: one {"parametrisation", "variant", "final": final.json, "verification":
    verification.csv, "pmu_bound": pmu_bound.csv or None} per search."""
    rows = []
    for run in runs:
        final = Final.read(run["final"])
        opt = final.optimum
        w = {"p_Mu": 0.0, **opt.ocp_weights} if opt else {}
        r = ratio.ratios(w) if w else {}
        ver = pd.read_csv(run["verification"]).set_index("response")
        row = {"variant": run["variant"], "parametrisation": run["parametrisation"], "converged": final.converged,
               "iterations": final.iterations, "p_T": w.get("p_T"), "p_Q": w.get("p_Q"),
               "p_Mu": w.get("p_Mu") if run["variant"] != STEP1_VARIANT else None,
               "r_Q": r.get("r_Q"), "r_Mu": r.get("r_Mu"), "desirability": opt.desirability if opt else None}
        for resp in MUSCLE_RESPONSES:
            here = resp in ver.index
            row[f"predicted_{resp}"] = float(ver.loc[resp, "predicted"]) if here else None
            row[f"solved_{resp}"] = float(ver.loc[resp, "solved"]) if here else None
            row[f"rsd_{resp}_pct"] = float(ver.loc[resp, "rsd_pct"]) if here else None
        compared = [resp for resp in responses_of(run["variant"]) if resp in ver.index]
        success = bool(final.verification and final.verification.success)
        row["verification_status"] = final.verification.status if final.verification else None
        row["not_compared"] = ", ".join(resp for resp in responses_of(run["variant"]) if resp not in compared)
        row["verified"] = bool(success and compared and final.verified)
        row["n_solves"] = final.n_solves
        row["n_solves_bound_search"] = final.n_solves_bound_search
        row["solve_wall_s"] = final.solve_wall_s + (final.verification.wall_s if final.verification else 0.0)
        row["bound_search_wall_s"] = (float(pd.read_csv(run["pmu_bound"])["wall_s"].sum())
                                      if run.get("pmu_bound") else None)
        rows.append(row)
    df = pd.DataFrame(rows)
    write_table_csv(out_csv, df)
    return df
