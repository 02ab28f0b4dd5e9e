"""Fitting the wrap corrections: the excess of OpenSim's wrapped path over the straight via-point path, as a
polynomial of the coordinates the muscle crosses (the field's answer where a surface's wrapping cannot be
written smoothly in CasADi: OpenSim 4.5's FunctionBasedPath, Rankin & Neptune's fits of MoBL-ARMS paths).

Per muscle, on the training poses only (the Latin hypercube over the tasks' box; the tasks' frames are kept
for validation):
- samples where OpenSim's path is broken are left out (definition.broken_reference: no length, a wrap
  flipped to the far side of its surface, a central difference across such a jump);
- if fewer than MIN_USABLE_SHARE of the samples are usable, nothing is fitted (the muscle keeps its via
  points: a fit would describe too little of the range);
- if the straight via points alone meet the validation goal on those samples, the muscle keeps them alone;
- otherwise the correction is a full polynomial of total degree DEGREES in the validated coordinates (the
  degree chosen on the last quarter of the training sample, held out), plus linear terms in the girdle
  coordinates the muscle crosses, fitted by least squares to the length and moment-arm residuals together.

Run `python -m exomuscle.muscles.shoulder.fit --reference-dir resources/shoulder` to rewrite
resources/shoulder/corrections.csv and its provenance.
"""
from __future__ import annotations

import argparse
import itertools
import json
import logging
from pathlib import Path

import casadi as ca
import numpy as np
import pandas as pd

from exomuscle.model.symbolic import SymbolicModel
from exomuscle.muscles.reference import sha256
from exomuscle.muscles.shoulder.definition import (
    GIRDLE_COORDINATES,
    GLENOHUMERAL,
    MAX_PLAUSIBLE_ARM_M,
    MAX_WRAP_EXCESS_M,
    MUSCLES,
    Correction,
    broken_reference,
    corrections_from_table,
    reference_model,
    validated_coordinates,
    via_points,
)
from exomuscle.muscles.shoulder.geometry import ShoulderGeometry
from exomuscle.muscles.shoulder.validation import LENGTH_GOAL_PCT, MOMENT_ARM_GOAL_PCT
from exomuscle.muscles.validation import relative_rmse_pct

log = logging.getLogger("exomuscle.muscles.shoulder.fit")

DEGREES = (2, 3, 4, 5)
HOLDOUT_SHARE = 0.25
MIN_USABLE_SHARE = 0.5  # below this share of usable training poses the reference is not fitted at all
MOMENT_ARM_WEIGHT = 1.0  # m/rad against m: the two residuals have the same size on these muscles


def crossed_girdle(geometry: ShoulderGeometry, muscle: str) -> tuple[str, ...]:
    """Girdle coordinates on which the straight path structurally depends (a point on thorax or clavicle)."""
    J = ca.jacobian(geometry.via_length(muscle), geometry.sym.q)
    names = geometry.sym.model.coordinate_names
    return tuple(c for c in GIRDLE_COORDINATES if J.sparsity().has_nz(0, names.index(c)))


def exponents(n_primary: int, degree: int, n_linear: int) -> list[tuple[int, ...]]:
    """Monomials of total degree <= degree in the primary coordinates, then for each secondary coordinate a
    linear term and its products with each primary coordinate."""
    full = [e for d in range(degree + 1) for e in itertools.product(range(d + 1), repeat=n_primary) if sum(e) == d]
    full = sorted(set(full), key=lambda e: (sum(e), tuple(-x for x in e)))
    out = [e + (0,) * n_linear for e in full]
    for k in range(n_linear):
        secondary = tuple(int(i == k) for i in range(n_linear))
        out.append((0,) * n_primary + secondary)
        out += [tuple(int(i == j) for i in range(n_primary)) + secondary for j in range(n_primary)]
    return out


def design(X: np.ndarray, exps: list[tuple[int, ...]], primary: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Value rows and, for each primary coordinate, derivative rows of the monomials at X (N, n_coords)."""
    E = np.array(exps)
    value = np.prod(X[:, None, :] ** E[None], axis=2)
    derivs = []
    for k in range(primary):
        Ek = E.copy()
        coef = Ek[:, k].astype(float)
        Ek[:, k] = np.maximum(Ek[:, k] - 1, 0)
        derivs.append(coef[None] * np.prod(X[:, None, :] ** Ek[None], axis=2))
    return value, derivs


def solve(value, derivs, r_length, r_arms) -> np.ndarray:
    """Least squares on length residuals and -dP/dq = moment-arm residuals."""
    A = np.vstack([value, *[-MOMENT_ARM_WEIGHT * D for D in derivs]])
    b = np.concatenate([r_length, *[MOMENT_ARM_WEIGHT * r for r in r_arms]])
    coef, *_ = np.linalg.lstsq(A, b, rcond=None)
    return coef


def _errors(value, derivs, coef, r_length, r_arms) -> float:
    """Worst of length RMSE and moment-arm RMSEs (m) of a fit."""
    return max([np.sqrt(np.mean((value @ coef - r_length) ** 2))]
               + [np.sqrt(np.mean((-D @ coef - r) ** 2)) for D, r in zip(derivs, r_arms)])


def fit_muscle(muscle: str, geometry: ShoulderGeometry, q: np.ndarray, ref: pd.DataFrame) -> tuple[Correction | None, dict]:
    """The muscle's correction (None: via points alone) and what the fit saw."""
    model = geometry.sym.model
    names = model.coordinate_names
    coords = validated_coordinates(muscle)
    girdle = crossed_girdle(geometry, muscle) if muscle in GLENOHUMERAL else ()
    all_coords = coords + girdle
    idx = [names.index(c) for c in all_coords]
    f_L = ca.Function("L", [geometry.sym.q], [geometry.via_length(muscle)])
    f_d = ca.Function("d", [geometry.sym.q], [-ca.jacobian(geometry.via_length(muscle), geometry.sym.q)])
    L_via = np.asarray(f_L.map(q.shape[0])(q.T)).ravel()
    d_via = np.asarray(f_d.map(q.shape[0])(q.T)).reshape(q.shape[0], -1)
    L_ref = ref["length_m"].to_numpy()
    d_ref = np.column_stack([ref[f"moment_arm_{c}_m"].to_numpy() for c in coords])
    arms_via = d_via[:, [names.index(c) for c in coords]]
    ok = ~broken_reference(ref, muscle)
    info = {"coordinates": list(coords), "girdle_linear": list(girdle), "n_train": int(q.shape[0]),
            "n_broken_reference": int((~ok).sum())}
    centre = q[ok][:, idx].mean(axis=0)
    X = q[:, idx] - centre
    r_L, r_d = L_ref - L_via, d_ref - arms_via
    n_fit = int(np.floor((1 - HOLDOUT_SHARE) * q.shape[0]))
    fit_rows, hold_rows = np.arange(q.shape[0]) < n_fit, np.arange(q.shape[0]) >= n_fit

    def run(rows, degree):
        exps = exponents(len(coords), degree, len(girdle))
        V, D = design(X[rows], exps, len(coords))
        return exps, solve(V, D, r_L[rows], [r_d[rows, k] for k in range(len(coords))])

    via_only = {"length_rrmse_pct": relative_rmse_pct(L_via[ok], L_ref[ok]),
                **{f"moment_arm_{c}_rrmse_pct": relative_rmse_pct(arms_via[ok, k], d_ref[ok, k])
                   for k, c in enumerate(coords)}}
    info["via_points_alone_train"] = via_only
    if ok.mean() < MIN_USABLE_SHARE:
        info["choice"] = "via points (reference broken on most poses: not fitted)"
        return None, info
    if via_only["length_rrmse_pct"] <= LENGTH_GOAL_PCT and all(
            via_only[f"moment_arm_{c}_rrmse_pct"] <= MOMENT_ARM_GOAL_PCT for c in coords):
        info["choice"] = "via points"
        return None, info
    held = {}
    for degree in DEGREES:
        exps, coef = run(ok & fit_rows, degree)
        V, D = design(X[ok & hold_rows], exps, len(coords))
        held[degree] = _errors(V, D, coef, r_L[ok & hold_rows], [r_d[ok & hold_rows, k] for k in range(len(coords))])
    degree = min(held, key=held.get)
    exps, coef = run(ok, degree)
    # a polynomial is only known where it was fitted: the OCP must keep these coordinates inside this range
    info["fitted_range_rad"] = {c: [float(q[ok, i].min()), float(q[ok, i].max())] for c, i in zip(all_coords, idx)}
    info.update(choice=f"via points + polynomial of degree {degree}", degree=degree,
                holdout_worst_rmse_mm={d: round(1000 * e, 4) for d, e in held.items()})
    scale_body = "humerus" if muscle in GLENOHUMERAL else "radius"
    return Correction(all_coords, tuple(map(float, centre)), tuple(exps), tuple(map(float, coef)), scale_body), info


def corrections_table(corrections: dict[str, Correction]) -> pd.DataFrame:
    rows = []
    for muscle, c in corrections.items():
        for e, coef in zip(c.exponents, c.coefficients):
            rows.append({"muscle": muscle, "coordinates": ";".join(c.coordinates),
                         "centre_rad": ";".join(f"{x:.12g}" for x in c.centre), "exponents": ";".join(map(str, e)),
                         "coefficient_m": coef, "scale_body": c.scale_body})
    return pd.DataFrame(rows, columns=["muscle", "coordinates", "centre_rad", "exponents", "coefficient_m", "scale_body"])


def fit_corrections(reference_dir: str | Path) -> tuple[pd.DataFrame, dict]:
    from exomuscle.muscles.shoulder.reference import read_reference

    reference_dir = Path(reference_dir)
    poses, reference = read_reference(reference_dir)
    model = reference_model()
    geometry = ShoulderGeometry(SymbolicModel(model), via_points(reference_dir), {})
    train = poses[poses["set"] == "train"].sort_values("pose")
    q = train[model.coordinate_names].to_numpy()
    corrections, infos = {}, {}
    for muscle in MUSCLES:
        ref = reference[reference["muscle"] == muscle].set_index("pose").loc[train["pose"]]
        correction, infos[muscle] = fit_muscle(muscle, geometry, q, ref)
        if correction is not None:
            corrections[muscle] = correction
        log.info("%s: %s", muscle, infos[muscle]["choice"])
    table = corrections_table(corrections)
    assert corrections_from_table(table).keys() == corrections.keys()
    provenance = {"generator": "exomuscle.muscles.shoulder.fit (python -m exomuscle.muscles.shoulder.fit)",
                  "reference": {n: sha256(reference_dir / n) for n in ("poses.csv", "reference.csv", "via_points.csv")},
                  "settings": {"max_plausible_arm_m": MAX_PLAUSIBLE_ARM_M, "max_wrap_excess_m": MAX_WRAP_EXCESS_M,
                               "degrees": list(DEGREES), "holdout_share": HOLDOUT_SHARE,
                               "min_usable_share": MIN_USABLE_SHARE,
                               "moment_arm_weight": MOMENT_ARM_WEIGHT, "length_goal_pct": LENGTH_GOAL_PCT,
                               "moment_arm_goal_pct": MOMENT_ARM_GOAL_PCT},
                  "muscles": infos}
    return table, provenance


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference-dir", default="resources/shoulder")
    ap.add_argument("--out-dir", default=None, help="default: the reference folder")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    out = Path(args.out_dir or args.reference_dir)
    table, provenance = fit_corrections(args.reference_dir)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "corrections.csv", index=False, float_format="%.12g", lineterminator="\n")
    (out / "corrections.provenance.json").write_text(json.dumps(provenance, indent=2) + "\n")


if __name__ == "__main__":
    main()
