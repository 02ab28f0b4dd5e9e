"""Response surface methodology for the weight calibration (thesis ch. 4.1.2, Eq. 4.12-4.15).

One full quadratic model (Eq. 4.12) per response in *coded* units, fitted by statsmodels OLS (formula API);
ANOVA with the lack-of-fit / pure-error split; R² and adjusted R² (Eq. 4.13-4.14); residual diagnostics
(Figure 4.4); a hierarchical reduced model; Derringer-Suich desirability maximised over [-1, 1]^k (what
Statistica's "Response Desirability Profiling" does, Figures 4.5, 4.7-4.9); the study's design-space update
rule; and the RSD check of Eq. 4.15 (Tables 4.4, 4.12).

Conventions checked against the study's tables (tests/rsm/test_rsm.py):
- ANOVA term SS are Type III (partial: each term adjusted for all others, F = t² of its coefficient). They
  reproduce Table 4.2 (e.g. iter p_T^2: 3.72e4; the sequential Type I SS would be 4.61e4), and their p-values
  are those of the coefficients' t-tests. For the FCDs of the study, Type II gives the same numbers.
- The "Model" row is the regression SS with the overall F test. Table 4.2's "Model" row is instead the sum of
  the Type III term SS (iter: 1.27e5 against a regression SS of 1.36e5; they differ because x_i^2 columns are
  not orthogonal); R² of Table 4.3 is computed from the regression SS, as here.
- R²_adj is statsmodels' 1 - (n-1)/(n-p-1)(1-R²) with p predictors besides the constant: Eq. 4.14 prints n-p,
  but the study's numbers (Tables 4.3, 4.10) follow n-p-1.
- RSD (Eq. 4.15) uses the sample standard deviation (ddof=1) of the two values: 90 vs 100 -> 7.4 % (Table 4.4);
  ddof=0 would give 5.3 %.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
import statsmodels.api as sm
import statsmodels.formula.api as smf
from scipy import optimize, stats

from exomuscle.core.io import write_table_csv, write_text_atomic
from exomuscle.rsm.doe import code_to_actual, coded_name

Term = tuple[int, ...]  # () intercept, (i,) linear, (i, i) quadratic, (i, j) interaction (i < j)

#: ANOVA note when replicated centre points are identical (deterministic OCP solves): the study's remark.
PURE_ERROR_ZERO = ("pure error is 0 (replicated centre points are identical deterministic solves): lack-of-fit "
                   "F undefined, not tested; judge the fit by R² and adjusted R²")
BOUND_TOL = 1e-3  # coded distance below which an optimum counts as "at a bound" (the study prints 2 decimals)


def quadratic_terms(k: int) -> list[Term]:
    """Terms of Eq. 4.12 in the order of Table 4.11: Intercept, x1, x1^2, x2, x2^2, ..., x1:x2, x1:x3, x2:x3."""
    terms: list[Term] = [()]
    for i in range(k):
        terms += [(i,), (i, i)]
    return terms + [(i, j) for i in range(k) for j in range(i + 1, k)]


def term_name(term: Term, factors: Sequence[str]) -> str:
    if not term:
        return "Intercept"
    if len(term) == 1:
        return factors[term[0]]
    i, j = term
    return f"{factors[i]}^2" if i == j else f"{factors[i]}:{factors[j]}"


def _formula_piece(term: Term) -> str:
    """The term as statsmodels names it, on the internal columns f0, f1, ... (any factor name is then safe)."""
    if len(term) == 1:
        return f"f{term[0]}"
    i, j = term
    return f"I(f{i} ** 2)" if i == j else f"f{i}:f{j}"


def term_matrix(coded: np.ndarray, terms: Sequence[Term]) -> np.ndarray:
    """Columns of the model matrix for `terms` at coded points (n, k): fast prediction on dense grids."""
    coded = np.atleast_2d(np.asarray(coded, dtype=float))
    return np.column_stack([np.prod(coded[:, list(t)], axis=1) if t else np.ones(len(coded)) for t in terms])


def _contains(higher: Term, lower: Term) -> bool:
    """True if `higher` is a higher-order term built on the factors of `lower` (x1 is in x1^2 and x1:x2)."""
    return len(higher) > len(lower) and set(lower) <= set(higher)


@dataclass
class QuadraticFit:
    """One response's second-order model in coded units; `result` is the statsmodels OLS result."""
    response: str
    factors: tuple[str, ...]
    terms: tuple[Term, ...]
    coded: np.ndarray
    y: np.ndarray
    result: object = field(repr=False)

    @property
    def names(self) -> list[str]:
        return [term_name(t, self.factors) for t in self.terms]

    @property
    def params(self) -> np.ndarray:
        return np.array([self.result.params["Intercept" if not t else _formula_piece(t)] for t in self.terms])

    @property
    def r2(self) -> float:
        """Eq. 4.13, with SS_model the regression SS."""
        return float(self.result.rsquared)

    @property
    def r2_adj(self) -> float:
        """Eq. 4.14 with n - p - 1 residual degrees of freedom (what the study's tables use)."""
        return float(self.result.rsquared_adj)

    def predict(self, coded) -> np.ndarray:
        return term_matrix(coded, self.terms) @ self.params

    def coefficients(self) -> pd.DataFrame:
        r = self.result
        keys = ["Intercept" if not t else _formula_piece(t) for t in self.terms]
        return pd.DataFrame({"response": self.response, "term": self.names,
                             "estimate": r.params[keys].to_numpy(), "std_err": r.bse[keys].to_numpy(),
                             "t": r.tvalues[keys].to_numpy(), "p_value": r.pvalues[keys].to_numpy()})

    def pvalues(self) -> dict[Term, float]:
        return dict(zip(self.terms, self.coefficients()["p_value"]))


def fit_quadratic(data: pd.DataFrame, factors: Sequence[str], response: str,
                  terms: Sequence[Term] | None = None) -> QuadraticFit:
    """Fit Eq. 4.12 (or the given subset of its terms; the intercept is always kept) by OLS on coded factors."""
    factors = tuple(factors)
    for col in (*factors, response):
        if col not in data:
            raise ValueError(f"column {col!r} not in the table (columns: {list(data.columns)})")
    coded = data[list(factors)].to_numpy(dtype=float)
    y = data[response].to_numpy(dtype=float)
    if not np.isfinite(y).all():
        raise ValueError(f"response {response!r} has missing or non-finite values: a failed solve must not "
                         "enter a regression")
    terms = tuple(quadratic_terms(len(factors)) if terms is None else [()] + [t for t in terms if t])
    if len(y) <= len(terms):
        raise ValueError(f"{len(y)} runs cannot fit {len(terms)} terms of {response!r}")
    frame = pd.DataFrame(coded, columns=[f"f{i}" for i in range(len(factors))]).assign(y=y)
    rhs = " + ".join(_formula_piece(t) for t in terms if t) or "1"
    result = smf.ols(f"y ~ {rhs}", frame).fit()
    return QuadraticFit(response, factors, terms, coded, y, result)


def fit_responses(data: pd.DataFrame, factors: Sequence[str], responses: Sequence[str],
                  scales: Mapping[str, str] | None = None) -> dict[str, QuadraticFit]:
    """One model per response: Eq. 4.12 on the response itself, or on its log10 where `scales` says "log10"
    (a Log10Fit, beyond the study)."""
    scales = dict(scales or {})
    unknown = set(scales.values()) - set(SCALES)
    if unknown:
        raise ValueError(f"response scales must be one of {SCALES}, got {sorted(unknown)}")
    return {r: fit_log10(data, factors, r) if scales.get(r) == "log10" else fit_quadratic(data, factors, r)
            for r in responses}


# --- responses modelled on a log scale (beyond the study) --------------------------------------------------
SCALES = ("linear", "log10")


def log_name(response: str) -> str:
    return f"log10({response})"


@dataclass
class Log10Fit:
    """A response modelled on a log scale: Eq. 4.12 fitted to log10 y (`model`, whose response is named
    "log10(<response>)": its coefficients, ANOVA and residuals are on that scale), predictions back on the
    response's own scale (10^model), where the desirability and the verification's RSD are computed. `y` is the
    observed response on its own scale."""
    response: str
    model: QuadraticFit = field(repr=False)
    y: np.ndarray = field(repr=False)

    @property
    def factors(self) -> tuple[str, ...]:
        return self.model.factors

    @property
    def coded(self) -> np.ndarray:
        return self.model.coded

    @property
    def r2(self) -> float:
        """R² of the model as fitted, on the log scale."""
        return self.model.r2

    @property
    def r2_adj(self) -> float:
        return self.model.r2_adj

    def predict(self, coded) -> np.ndarray:
        return 10.0 ** self.model.predict(coded)


def fit_log10(data: pd.DataFrame, factors: Sequence[str], response: str,
              terms: Sequence[Term] | None = None) -> Log10Fit:
    """Eq. 4.12 fitted to log10 of a positive response."""
    if response not in data:
        raise ValueError(f"column {response!r} not in the table (columns: {list(data.columns)})")
    y = data[response].to_numpy(dtype=float)
    if not np.isfinite(y).all() or (y <= 0).any():
        raise ValueError(f"response {response!r} cannot be modelled on a log scale: it has values <= 0 or "
                         f"non-finite ones ({np.sort(y)[:3].tolist()}...)")
    frame = data[list(factors)].assign(**{log_name(response): np.log10(y)})
    return Log10Fit(response, fit_quadratic(frame, factors, log_name(response), terms), y)


def model_of(fit) -> QuadraticFit:
    """The quadratic model as fitted (on the log scale for a Log10Fit)."""
    return fit.model if isinstance(fit, Log10Fit) else fit


def log_scale_evidence(data: pd.DataFrame, factors: Sequence[str], response: str) -> dict:
    """Whether the residuals call for modelling `response` on a log scale: Box and Cox's (1964) comparison of
    the transformations lambda = 1 (the response itself) and lambda = 0 (its logarithm). Both fits of Eq. 4.12 are
    made; the residual SS of the log fit, times the squared geometric mean of y, is on the scale of the response
    and comparable with the linear fit's (that scaling makes the two likelihoods comparable: the profile
    log-likelihood is -n/2 ln SS). The log scale is preferred when its scaled SS is the smaller. A response with a
    value <= 0 has no log scale.

    Beware a design with three levels per factor (the face-centred ones): the quadratic then passes through the
    three levels' means along each axis, and a curvature between them is invisible to any residual."""
    y = data[response].to_numpy(dtype=float)
    linear = fit_quadratic(data, factors, response)
    out = {"response": response, "ss_linear": float(linear.result.ssr), "ss_log_scaled": None,
           "prefers_log": False, "y_max_over_min": None}
    if (y <= 0).any():
        return out
    g = float(np.exp(np.mean(np.log(y))))
    logged = fit_quadratic(data[list(factors)].assign(**{response: np.log(y)}), factors, response)
    out.update(ss_log_scaled=float(g ** 2 * logged.result.ssr), y_max_over_min=float(y.max() / y.min()))
    out["prefers_log"] = bool(out["ss_log_scaled"] < out["ss_linear"])
    return out


def pure_error(fit: QuadraticFit) -> tuple[float, int]:
    """SS and df of pure error: scatter of the responses around the mean of each replicated design point."""
    groups = pd.DataFrame(fit.coded).assign(y=fit.y).groupby(list(range(fit.coded.shape[1])))["y"]
    ss = float(((fit.y - groups.transform("mean").to_numpy()) ** 2).sum())
    return ss, int(len(fit.y) - groups.ngroups)


def anova(fit: QuadraticFit) -> pd.DataFrame:
    """ANOVA table: Model (regression SS, overall F), Type III SS per term, Residual, Lack of Fit, Pure Error, Total.

    The lack-of-fit F needs a pure error: with no replicates it is not testable, and with replicates that are
    identical (deterministic solves: pure error 0) it is undefined. Both cases leave F/p empty and say why in
    the `note` column instead of printing inf or NaN without explanation.
    """
    r = fit.result
    type3 = sm.stats.anova_lm(r, typ=3)
    rows = [("Model", r.ess, r.df_model, r.fvalue, r.f_pvalue, "")]
    for t in fit.terms[1:]:
        row = type3.loc[_formula_piece(t)]
        rows.append((term_name(t, fit.factors), row["sum_sq"], row["df"], row["F"], row["PR(>F)"], ""))
    rows.append(("Residual", r.ssr, r.df_resid, np.nan, np.nan, ""))
    ss_pe, df_pe = pure_error(fit)
    ss_lof, df_lof = r.ssr - ss_pe, r.df_resid - df_pe
    f_lof = p_lof = np.nan
    if df_pe == 0:
        note = "no replicated design points: lack of fit not testable"
    elif df_lof <= 0:
        note = "no degrees of freedom left for lack of fit"
    elif ss_pe <= 1e-12 * max(r.centered_tss, np.finfo(float).tiny):
        ss_pe, ss_lof, note = 0.0, r.ssr, PURE_ERROR_ZERO
    else:
        f_lof = (ss_lof / df_lof) / (ss_pe / df_pe)
        p_lof, note = float(stats.f.sf(f_lof, df_lof, df_pe)), ""
    rows += [("Lack of Fit", ss_lof, df_lof, f_lof, p_lof, note), ("Pure Error", ss_pe, df_pe, np.nan, np.nan, ""),
             ("Total", r.centered_tss, len(fit.y) - 1, np.nan, np.nan, "")]
    table = pd.DataFrame(rows, columns=["source", "SS", "df", "F", "p_value", "note"])
    table.insert(3, "MS", [ss / df if df > 0 else np.nan for ss, df in zip(table["SS"], table["df"])])
    table.loc[table["source"] == "Total", "MS"] = np.nan
    table["df"] = table["df"].astype(int)
    table.insert(0, "response", fit.response)
    return table


def residual_diagnostics(fit: QuadraticFit) -> pd.DataFrame:
    """Per run: observed, predicted, residual and its expected normal value for the normal probability plot.

    Expected normal values use Blom's plotting positions (rank - 3/8)/(n + 1/4), as Statistica's normal
    probability plot does; ties (identical centre points) get consecutive ranks so every run is a dot.
    """
    resid = fit.y - fit.predict(fit.coded)
    n = len(resid)
    ranks = np.empty(n)
    ranks[np.argsort(resid, kind="stable")] = np.arange(1, n + 1)
    return pd.DataFrame({"response": fit.response, "run": np.arange(1, n + 1), "observed": fit.y,
                         "predicted": fit.y - resid, "residual": resid,
                         "normal_quantile": stats.norm.ppf((ranks - 0.375) / (n + 0.25))})


def plot_residuals(fits: Sequence[QuadraticFit], path) -> None:
    """Figure 4.4: normal probability plot of residuals (top row), residuals vs predicted (bottom), per response."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fits = list(fits)
    fig, axes = plt.subplots(2, len(fits), figsize=(4 * len(fits), 7), squeeze=False)
    for col, fit in enumerate(fits):
        d = residual_diagnostics(fit)
        top, bottom = axes[0, col], axes[1, col]
        top.scatter(d["residual"], d["normal_quantile"], s=18)
        lo, hi = d["residual"].min(), d["residual"].max()
        sd = d["residual"].std(ddof=1)
        if sd > 0:
            line = np.linspace(lo, hi, 2)
            top.plot(line, (line - d["residual"].mean()) / sd, "r-", lw=1)
        top.set(title=fit.response, xlabel="residual", ylabel="expected normal value")
        bottom.scatter(d["predicted"], d["residual"], s=18)
        bottom.axhline(0, color="r", lw=1)
        bottom.set(xlabel="predicted", ylabel="residual")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def reduce_model(fit: QuadraticFit, alpha: float = 0.05) -> QuadraticFit:
    """Backward elimination of terms with p > alpha, one at a time (p-values change after each removal).

    Hierarchy is kept: a term stays while a higher-order term containing it stays (x1 stays with x1^2 or x1:x2).
    A Log10Fit is reduced on its log scale.
    """
    if isinstance(fit, Log10Fit):
        return Log10Fit(fit.response, reduce_model(fit.model, alpha), fit.y)
    terms = list(fit.terms)
    while True:
        current = fit_quadratic(_frame(fit), fit.factors, fit.response, terms)
        p = current.pvalues()
        removable = [t for t in terms if t and p[t] > alpha and not any(_contains(u, t) for u in terms)]
        if not removable:
            return current
        terms.remove(max(removable, key=lambda t: p[t]))


def _frame(fit: QuadraticFit) -> pd.DataFrame:
    return pd.DataFrame(fit.coded, columns=list(fit.factors)).assign(**{fit.response: fit.y})


@dataclass(frozen=True)
class Desirability:
    """Derringer-Suich desirability of one response.

    goal "min": d = 1 at or below `low`, 0 at or above `high`, ((high - y)/(high - low))^s between ("max" mirrors
    it). `low`/`high` default to the observed min/max of the response (Statistica's default); `weight` is the
    exponent of this response in the overall weighted geometric mean.

    `target` (goal "min" only, beyond Statistica) is a value good enough that anything below it is as good: `low`
    never falls below it, and a response whose every observed value meets it is fully desirable everywhere
    (`met`, d = 1). Without it, observed ranges make the best run fully desirable however good all the runs
    are, so a response that keeps improving as a factor moves keeps pulling the optimum to a bound.
    """
    low: float | None = None
    high: float | None = None
    s: float = 1.0
    weight: float = 1.0
    goal: str = "min"
    target: float | None = None

    def resolved(self, observed: np.ndarray) -> "Desirability":
        low = float(np.min(observed)) if self.low is None else float(self.low)
        high = float(np.max(observed)) if self.high is None else float(self.high)
        if self.target is not None:
            if self.goal != "min":
                raise ValueError(f"a desirability target needs goal 'min', got {self.goal!r}")
            low = max(low, float(self.target))
            if not high > low:  # every observed value meets the target
                return replace(self, low=low, high=low)
        if not high > low:
            raise ValueError(f"desirability needs high > low, got low={low}, high={high}")
        if not self.weight > 0 or not self.s > 0:
            raise ValueError(f"desirability weight and shape must be positive, got {self.weight}, {self.s}")
        if self.goal not in ("min", "max"):
            raise ValueError(f"desirability goal must be 'min' or 'max', got {self.goal!r}")
        return replace(self, low=low, high=high)

    @property
    def met(self) -> bool:
        """Resolved on responses that all meet the target: d = 1 everywhere."""
        return self.target is not None and self.low is not None and self.high == self.low

    def __call__(self, y):
        if self.low is None or self.high is None:
            raise ValueError("unresolved desirability: call resolved(observed) first")
        y = np.asarray(y, dtype=float)
        if self.met:
            return np.ones_like(y)
        frac = (self.high - y) if self.goal == "min" else (y - self.low)
        return np.clip(frac / (self.high - self.low), 0.0, 1.0) ** self.s


def overall_desirability(fits: Sequence[QuadraticFit], specs: Sequence[Desirability], coded) -> np.ndarray:
    """Weighted geometric mean (prod d_i^w_i)^(1/sum w_i) of the responses' desirabilities at coded points."""
    weights = np.array([s.weight for s in specs], dtype=float)
    d = np.column_stack([s(f.predict(coded)) for f, s in zip(fits, specs)])
    with np.errstate(divide="ignore"):
        return np.exp((np.log(d) * weights).sum(axis=1) / weights.sum())


@dataclass
class DesirabilityOptimum:
    factors: tuple[str, ...]
    coded: dict[str, float]
    actual: dict[str, float] | None
    desirability: float
    responses: dict[str, dict[str, float]]  # response -> {"predicted", "desirability"}
    at_bound: dict[str, str | None]         # factor -> "lower" / "upper" / None
    profile_min: dict[str, float]           # min of D along each factor, the others at the optimum
    space_min: float                        # min of D over the whole grid of [-1, 1]^k
    specs: dict[str, Desirability]

    def to_frame(self) -> pd.DataFrame:
        row = {f"{f}_coded": v for f, v in self.coded.items()}
        row.update(self.actual or {})
        row["desirability"] = self.desirability
        for name, r in self.responses.items():
            row[f"{name}_predicted"], row[f"{name}_d"] = r["predicted"], r["desirability"]
        return pd.DataFrame([row])


def _as_list(fits) -> list[QuadraticFit]:
    fits = list(fits.values()) if isinstance(fits, Mapping) else list(fits)
    if not fits or any(f.factors != fits[0].factors for f in fits):
        raise ValueError("desirability needs at least one fit, all on the same factors")
    return fits


def _space_by_factor(space: Mapping[str, tuple[float, float]] | None, factors: Sequence[str]):
    """Map bounds keyed by factor name ('x_pT') or by actual name ('p_T', whose coded name is x_pT)."""
    if space is None:
        return None
    out = {}
    for name, bounds in space.items():
        factor = name if name in factors else coded_name(name)
        if factor not in factors:
            raise ValueError(f"design-space entry {name!r} matches no factor of {list(factors)}")
        out[factor] = (name, bounds)
    missing = set(factors) - set(out)
    if missing:
        raise ValueError(f"design space lacks bounds for factors {sorted(missing)}")
    return out


def optimize_desirability(fits, specs: Mapping[str, Desirability] | None = None,
                          space: Mapping[str, tuple[float, float]] | None = None,
                          n_grid: int | None = None, coding: str = "linear") -> DesirabilityOptimum:
    """Maximise the overall desirability over [-1, 1]^k: dense grid, then bounded L-BFGS-B from the best point.

    Clipped desirabilities often make a plateau D = 1; among grid points within 1e-9 of the best, the one
    nearest the design centre is taken (least extrapolation; deterministic). `space` (bounds per factor, keyed
    by factor or by actual weight name) gives the optimum in actual units too (Eq. 4.10).
    """
    fits = _as_list(fits)
    factors, k = fits[0].factors, len(fits[0].factors)
    unknown = set(specs or {}) - {f.response for f in fits}
    if unknown:
        raise ValueError(f"desirability given for responses {sorted(unknown)} that have no fit")
    specs = {f.response: (specs or {}).get(f.response, Desirability()).resolved(f.y) for f in fits}
    spec_list = [specs[f.response] for f in fits]
    n_grid = n_grid or {1: 2001, 2: 201, 3: 51}.get(k, 11)
    axis = np.linspace(-1.0, 1.0, n_grid)
    grid = np.stack(np.meshgrid(*[axis] * k, indexing="ij"), axis=-1).reshape(-1, k)
    d_grid = overall_desirability(fits, spec_list, grid)
    best = d_grid.max()
    candidates = grid[d_grid >= best - 1e-9]
    x0 = candidates[np.argmin(np.linalg.norm(candidates, axis=1))]
    refined = optimize.minimize(lambda x: -overall_desirability(fits, spec_list, x[None])[0], x0,
                                method="L-BFGS-B", bounds=[(-1.0, 1.0)] * k)
    x = refined.x if -refined.fun > best + 1e-12 else x0
    x = np.clip(x, -1.0, 1.0)
    d_opt = float(overall_desirability(fits, spec_list, x[None])[0])
    at_bound = {f: "upper" if v >= 1 - BOUND_TOL else "lower" if v <= -1 + BOUND_TOL else None
                for f, v in zip(factors, x)}
    line = np.linspace(-1.0, 1.0, 201)
    profile_min = {}
    for i, f in enumerate(factors):
        pts = np.repeat(x[None], len(line), axis=0)
        pts[:, i] = line
        profile_min[f] = float(overall_desirability(fits, spec_list, pts).min())
    mapped = _space_by_factor(space, factors)
    actual = None if mapped is None else {
        mapped[f][0]: float(code_to_actual(v, *mapped[f][1], coding=coding)) for f, v in zip(factors, x)}
    responses = {}
    for fit in fits:
        y = float(fit.predict(x[None])[0])
        responses[fit.response] = {"predicted": y, "desirability": float(specs[fit.response](y))}
    return DesirabilityOptimum(factors, dict(zip(factors, map(float, x))), actual, d_opt, responses, at_bound,
                               profile_min, float(d_grid.min()), specs)


def full_vs_reduced(fits, specs=None, space=None, alpha: float = 0.05, coding: str = "linear"):
    """Optimum of the full models beside that of the hierarchical reduced models: (reduced fits, table)."""
    fits = _as_list(fits)
    reduced = [reduce_model(f, alpha) for f in fits]
    rows = [optimize_desirability(m, specs, space, coding=coding).to_frame().assign(model=name)
            for name, m in (("full", fits), ("reduced", reduced))]
    table = pd.concat(rows, ignore_index=True)
    return {f.response: f for f in reduced}, table[["model"] + [c for c in table if c != "model"]]


def plot_profiles(fits, optimum: DesirabilityOptimum, path, n: int = 101) -> None:
    """Figures 4.5/4.7-4.9: predicted response vs each factor (others at the optimum), one row per response,
    a right column with each response's desirability function, and a bottom row with the overall D.
    Red: factor value at the optimum; blue: predicted value at the optimum."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fits = _as_list(fits)
    factors, k = optimum.factors, len(optimum.factors)
    x = np.array([optimum.coded[f] for f in factors])
    specs = [optimum.specs[f.response] for f in fits]
    line = np.linspace(-1.0, 1.0, n)
    fig, axes = plt.subplots(len(fits) + 1, k + 1, figsize=(3 * (k + 1), 2.4 * (len(fits) + 1)), squeeze=False)
    for j, factor in enumerate(factors):
        pts = np.repeat(x[None], n, axis=0)
        pts[:, j] = line
        for i, fit in enumerate(fits):
            ax = axes[i, j]
            ax.plot(line, fit.predict(pts), "k-")
            ax.axvline(x[j], color="r", lw=1)
            ax.axhline(optimum.responses[fit.response]["predicted"], color="b", lw=1)
            ax.set(xlim=(-1, 1), xlabel=factor if i == len(fits) - 1 else None,
                   ylabel=fit.response if j == 0 else None)
        ax = axes[-1, j]
        ax.plot(line, overall_desirability(fits, specs, pts), "k-")
        ax.axvline(x[j], color="r", lw=1)
        ax.set(xlim=(-1, 1), ylim=(-0.05, 1.05), xlabel=factor, ylabel="desirability" if j == 0 else None)
    for i, (fit, spec) in enumerate(zip(fits, specs)):
        ax = axes[i, -1]
        span = spec.high - spec.low
        y = np.linspace(spec.low - 0.1 * span, spec.high + 0.1 * span, n)
        ax.plot(spec(y), y, "k-")
        ax.set(xlim=(-0.05, 1.05), xlabel="desirability" if i == len(fits) - 1 else None)
    axes[-1, -1].axis("off")
    fig.suptitle(f"overall desirability {optimum.desirability:.3f}")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def update_space(space: Mapping[str, tuple[float, float]], optimum: DesirabilityOptimum,
                 threshold: float = 0.9, factor: float = 10.0, scope: str = "space", shift: float | None = None):
    """The study's design-space rule (ch. 4.1.2.1.1), per factor: optimum inside -> keep; at the upper bound ->
    bounds x 10; at the lower bound -> bounds / 10; unless the desirability exceeds `threshold` everywhere ->
    keep (the response does not care where the weight sits).

    "Everywhere" is the whole coded box (scope="space", the default) or the factor's own profile with the
    other factors at the optimum (scope="profile", the trace Statistica's profiler shows per factor).
    With `shift` (factors that are already logarithms, as log10 of a weight ratio), the bounds move up or down
    by `shift` instead of being multiplied: x 10 on a ratio is +1 on its log10.
    Returns (new space, reason per factor); the new space equals the old one when the search has converged.
    """
    if scope not in ("space", "profile"):
        raise ValueError(f"scope must be 'space' or 'profile', got {scope!r}")
    mapped = _space_by_factor(space, optimum.factors)
    new, reasons = {}, {}
    for f in optimum.factors:
        name, (low, high) = mapped[f]
        where, coded = optimum.at_bound[f], optimum.coded[f]
        flat = (optimum.space_min if scope == "space" else optimum.profile_min[f]) > threshold
        if where is None:
            new[name], reasons[name] = (low, high), f"optimum inside the space (coded {coded:+.2f}): kept"
        elif flat:
            new[name] = (low, high)
            reasons[name] = (f"optimum at the {where} bound (coded {coded:+.2f}) but the desirability exceeds "
                             f"{threshold} everywhere in the {scope}: kept")
        elif shift is not None:
            step = shift if where == "upper" else -shift
            new[name] = (low + step, high + step)
            reasons[name] = (f"optimum at the {where} bound (coded {coded:+.2f}): [{low:.3g}, {high:.3g}] "
                             f"shifted by {step:+g} -> [{new[name][0]:.3g}, {new[name][1]:.3g}]")
        else:
            scale = factor if where == "upper" else 1.0 / factor
            new[name] = (low * scale, high * scale)
            verb = "multiplied" if where == "upper" else "divided"
            reasons[name] = (f"optimum at the {where} bound (coded {coded:+.2f}): [{low:.3g}, {high:.3g}] "
                             f"{verb} by {factor:g} -> [{new[name][0]:.3g}, {new[name][1]:.3g}]")
    return new, reasons


def rsd(predicted, solved):
    """Eq. 4.15 in %: sample standard deviation (ddof=1) of the two values over their mean (Tables 4.4, 4.12)."""
    a, b = np.asarray(predicted, dtype=float), np.asarray(solved, dtype=float)
    out = 100.0 * np.std(np.stack([a, b]), axis=0, ddof=1) / ((a + b) / 2.0)
    return float(out) if out.ndim == 0 else out


def fit_summary(fits) -> dict[str, dict]:
    """R², adjusted R², n, and the lack-of-fit verdict per response (for fit.json), keyed by the response as
    fitted ("log10(<response>)" for a Log10Fit)."""
    out = {}
    for fit in map(model_of, _as_list(fits)):
        lof = anova(fit).set_index("source").loc["Lack of Fit"]
        out[fit.response] = {"r2": fit.r2, "r2_adj": fit.r2_adj, "n": int(len(fit.y)), "terms": fit.names,
                             "lack_of_fit": {"F": None if math.isnan(lof["F"]) else float(lof["F"]),
                                             "p_value": None if math.isnan(lof["p_value"]) else float(lof["p_value"]),
                                             "note": lof["note"]}}
    return out


def write_fit(fits: dict, out) -> None:
    """coefficients.csv, anova.csv, residuals.csv, fit.json and residuals.png of a set of fits."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    models = [model_of(f) for f in fits.values()]  # a Log10Fit's tables are those of its log-scale model
    coefficients = pd.concat([f.coefficients() for f in models], ignore_index=True)
    write_table_csv(out / "coefficients.csv", coefficients[["response", "term", "estimate", "std_err", "p_value"]])
    write_table_csv(out / "anova.csv", pd.concat([anova(f) for f in models], ignore_index=True))
    write_table_csv(out / "residuals.csv", pd.concat([residual_diagnostics(f) for f in models], ignore_index=True))
    write_text_atomic(out / "fit.json", json.dumps(fit_summary(fits), indent=1) + "\n")
    plot_residuals(models, out / "residuals.png")
