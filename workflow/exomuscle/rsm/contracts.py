"""The JSON files the weight calibration passes between jobs, one written contract each.

    file            written by                        read by
    space.json      rsm_design, rsm_bbd_design         rsm_fit
    decision.json   rsm_fit (the checkpoint)           the next rsm_design, rsm_pmu_bound, rsm_verification_design,
                                                       rsm_summary, and the rules' input functions (common.smk)
    pmu_bound.json  rsm_pmu_bound                      step 2's first rsm_design, rsm_summary
    final.json      rsm_summary                        rsm_bbd_design, rsm_bbd_compare, rsm_optimal_weights,
                                                       benchmarks/rsm_calibration.py

Each file is one frozen dataclass with one writer, `write(path)`, and one reader, `read(path)`. The reader
checks every required key and its type and raises a ValueError naming the file and the key (dotted for a
nested one: `optimum.coded.x_pT`); the writer checks its own output with the same reader before writing, so
a job never leaves behind a file the next job refuses. The keys, their order and the number formatting are
those the stage wrote as plain dicts before these contracts (json.dumps, indent 1; NaN written as null).

Weight spaces map a weight (p_T, p_Q, p_Mu) to its (low, high) bounds; the optimum's coded values are keyed by
the coded factors (x_pT, ...), its actual values by the weights.

The ratio parametrisation (beyond the study, exomuscle.rsm.ratio) writes the same files with a few more keys,
which the study's parametrisation leaves out (its files are unchanged): its spaces map a factor (r_Q, r_Mu: log10
of p_Q/p_T and p_Mu/p_T) to its bounds in decades, and space.json says so ("parametrisation"), with the weights
held fixed ("fixed": p_T) and, for its one-factor design, the number of levels; the optimum's actual values are
keyed by those factors, and its "weights" are the OCP's weights there; decision.json says on which scale each
response was modelled ("scales": linear or log10), and final.json names its parametrisation.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from exomuscle.core.io import write_text_atomic

Bounds = tuple[float, float]
WeightSpace = dict[str, Bounds]
SIMILAR_RSD_PCT = 10.0  # the study: predicted and solved responses are similar below 10 % RSD


# --- checking what a file holds ----------------------------------------------------------------------------
@dataclass(frozen=True)
class _At:
    """Where a value sits: its file and its dotted key ("" for the whole file)."""
    source: str
    key: str = ""

    def __truediv__(self, key: str) -> _At:
        return _At(self.source, f"{self.key}.{key}" if self.key else str(key))

    def fail(self, why: str) -> ValueError:
        return ValueError(f"{self.source}: {f'key {self.key!r}' if self.key else 'the file'} {why}")


def _show(value: Any) -> str:
    text = json.dumps(value) if isinstance(value, (str, int, float, bool, type(None))) else type(value).__name__
    return text if len(text) <= 60 else text[:57] + "..."


def _object(value: Any, at: _At) -> dict:
    if not isinstance(value, dict):
        raise at.fail(f"must be an object, got {_show(value)}")
    return value


def _get(obj: dict, at: _At, key: str, parse: Callable, *, nullable: bool = False):
    """obj[key] parsed; a missing key is an error, null only where `nullable`."""
    if key not in obj:
        raise (at / key).fail("is missing")
    return _maybe(obj[key], at / key, parse, nullable)


def _optional(obj: dict, at: _At, key: str, parse: Callable):
    """obj[key] parsed, or None when the key is absent or null."""
    return _maybe(obj.get(key), at / key, parse, True)


def _maybe(value: Any, at: _At, parse: Callable, nullable: bool):
    if value is None:
        if nullable:
            return None
        raise at.fail("must not be null")
    return parse(value, at)


def _str(value: Any, at: _At) -> str:
    if not isinstance(value, str):
        raise at.fail(f"must be a string, got {_show(value)}")
    return value


def _bool(value: Any, at: _At) -> bool:
    if not isinstance(value, bool):
        raise at.fail(f"must be true or false, got {_show(value)}")
    return value


def _int(value: Any, at: _At) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise at.fail(f"must be an integer, got {_show(value)}")
    return value


def _number(value: Any, at: _At) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise at.fail(f"must be a number, got {_show(value)}")
    return float(value)


def _bounds(value: Any, at: _At) -> Bounds:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise at.fail(f"must be [low, high], got {_show(value)}")
    return _number(value[0], at / "0"), _number(value[1], at / "1")


def _nullable(parse: Callable) -> Callable:
    return lambda value, at: _maybe(value, at, parse, True)


def _mapping(parse: Callable) -> Callable:
    """An object whose every value `parse` accepts (its keys are names: weights, factors, responses)."""
    return lambda value, at: {k: parse(v, at / k) for k, v in _object(value, at).items()}


_space = _mapping(_bounds)


def _r2(value: Any, at: _At) -> dict[str, float]:
    obj = _object(value, at)
    return {"r2": _get(obj, at, "r2", _number), "r2_adj": _get(obj, at, "r2_adj", _number)}


# --- writing -------------------------------------------------------------------------------------------------
def jsonable(x):
    """Plain JSON values: numpy scalars to Python, tuples to lists, NaN and infinities to None."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


class _Contract:
    """One writer and one reader of a JSON file; subclasses define `to_json` and `from_json`."""

    def to_json(self) -> dict:
        raise NotImplementedError

    @classmethod
    def from_json(cls, data: Any, source: str = "<memory>"):
        raise NotImplementedError

    def write(self, path: str | Path) -> None:
        data = jsonable(self.to_json())
        type(self).from_json(data, f"{path} (being written)")  # what is written can be read
        write_text_atomic(path, json.dumps(data, indent=1) + "\n")

    @classmethod
    def read(cls, path: str | Path):
        try:
            data = json.loads(Path(path).read_text())
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not JSON ({e})") from None
        return cls.from_json(data, str(path))


# --- space.json ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Space(_Contract):
    """An iteration's design space (space.json): the design kind, its centre points, the coding and the bounds
    of each factor; `origin` (the file's "from") and `iteration` say where the space comes from. The ratio
    parametrisation also writes its name, the weights it holds fixed (p_T) and its one-factor design's levels."""
    variant: str
    kind: str
    n_center: int
    coding: str
    space: WeightSpace
    origin: str | None = None
    iteration: int | None = None
    parametrisation: str = "weights"
    fixed: dict[str, float] | None = None
    levels: int | None = None

    def to_json(self) -> dict:
        out = {"variant": self.variant, "kind": self.kind, "n_center": self.n_center, "coding": self.coding,
               "space": {f: list(b) for f, b in self.space.items()}}
        if self.origin is not None:
            out["from"] = self.origin
        if self.iteration is not None:
            out["iteration"] = self.iteration
        if self.parametrisation != "weights":
            out["parametrisation"] = self.parametrisation
        if self.fixed is not None:
            out["fixed"] = self.fixed
        if self.levels is not None:
            out["levels"] = self.levels
        return out

    @classmethod
    def from_json(cls, data: Any, source: str = "<memory>") -> Space:
        at = _At(source)
        d = _object(data, at)
        return cls(variant=_get(d, at, "variant", _str), kind=_get(d, at, "kind", _str),
                   n_center=_get(d, at, "n_center", _int), coding=_get(d, at, "coding", _str),
                   space=_get(d, at, "space", _space), origin=_optional(d, at, "from", _str),
                   iteration=_optional(d, at, "iteration", _int),
                   parametrisation=_optional(d, at, "parametrisation", _str) or "weights",
                   fixed=_optional(d, at, "fixed", _mapping(_number)), levels=_optional(d, at, "levels", _int))


# --- decision.json -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Optimum:
    """The overall desirability's optimum of a fit: coded (x_pT, ...) and actual (p_T, ...) factors, D there, the
    predicted responses, which factors sit at a bound ("lower", "upper" or None), and the lowest D of the space.
    When the factors are not the weights themselves (the ratio parametrisation), `weights` holds the OCP's
    weights at the optimum; `ocp_weights` is what to solve in either case."""
    coded: dict[str, float]
    actual: dict[str, float]
    desirability: float
    predicted: dict[str, float | None]
    at_bound: dict[str, str | None]
    space_min_desirability: float | None
    weights: dict[str, float] | None = None

    @property
    def ocp_weights(self) -> dict[str, float]:
        return dict(self.actual if self.weights is None else self.weights)

    def to_json(self) -> dict:
        out = {"coded": self.coded, "actual": self.actual, "desirability": self.desirability,
               "predicted": self.predicted, "at_bound": self.at_bound,
               "space_min_desirability": self.space_min_desirability}
        if self.weights is not None:
            out["weights"] = self.weights
        return out

    @classmethod
    def from_json(cls, data: Any, at: _At) -> Optimum:
        d = _object(data, at)
        return cls(coded=_get(d, at, "coded", _mapping(_number)), actual=_get(d, at, "actual", _mapping(_number)),
                   desirability=_get(d, at, "desirability", _number),
                   predicted=_get(d, at, "predicted", _mapping(_nullable(_number))),
                   at_bound=_get(d, at, "at_bound", _mapping(_nullable(_str))),
                   space_min_desirability=_get(d, at, "space_min_desirability", _number, nullable=True),
                   weights=_optional(d, at, "weights", _mapping(_number)))

    @classmethod
    def of(cls, optimum, weights: dict[str, float] | None = None) -> Optimum:
        """From the fit's DesirabilityOptimum (exomuscle.rsm.surface), with the OCP's weights there when its
        factors are not the weights."""
        return cls(coded=dict(optimum.coded), actual=dict(optimum.actual), desirability=optimum.desirability,
                   predicted={r: v["predicted"] for r, v in optimum.responses.items()},
                   at_bound=dict(optimum.at_bound), space_min_desirability=optimum.space_min,
                   weights=None if weights is None else dict(weights))


def _optimum(value: Any, at: _At) -> Optimum:
    return Optimum.from_json(value, at)


# The keys a fitted iteration writes and a failed one (a solve that did not converge) leaves out.
_FITTED = ("reasons", "skipped_responses", "optimum", "fit", "lowest_pQ_Q")


@dataclass(frozen=True)
class Decision(_Contract):
    """One iteration's outcome (decision.json, the checkpoint's output): what was solved, whether the search
    stops (`final`) and why, and the next space. A fitted iteration also has the update rule's reason per
    weight (`reasons`), the responses left out of the desirability, the optimum, the R² per response and the
    lowest p_Q·Q of the design (the p_Mu bound search's threshold); an iteration whose solves failed has none
    of these (`optimum` None, `final` true, `converged` false). The ratio parametrisation's fitted iterations also
    say on which scale each fitted response was modelled (`scales`: linear or log10), and how many of their runs
    took an earlier iteration's solve (`n_reused`; `n_solved` counts the new solves only). `excluded` names the
    points whose solve failed (point id -> IPOPT status): left out of the fit, or the reason the search stopped.

    The ratio search confirms an inside optimum before it narrows the space: the fitted iteration says so
    (`confirm_next`, its `next_space` the narrowed one), and the next iteration, of kind "confirm", solves that
    optimum alone. Its decision repeats the fitted iteration's space, optimum and fit, and gives the RSD (%) of
    predicted against solved per response (`rsd_pct`, {} when the solve failed): below 10 % for every response,
    the search has converged on a verified optimum; otherwise it goes on in the narrowed space."""
    variant: str
    iteration: int
    kind: str
    space: WeightSpace
    n_runs: int
    n_solved: int
    solve_wall_s: float
    final: bool
    converged: bool
    next_space: WeightSpace | None
    reason: str
    reasons: dict[str, str] | None = None
    skipped_responses: dict[str, str] | None = None
    optimum: Optimum | None = None
    fit: dict[str, dict[str, float]] | None = None
    lowest_pQ_Q: float | None = None
    scales: dict[str, str] | None = None
    excluded: dict[str, str] | None = None
    n_reused: int | None = None
    confirm_next: bool = False
    rsd_pct: dict[str, float | None] | None = None

    def __post_init__(self):
        present = [k for k in _FITTED[:-1] if getattr(self, k) is not None]
        if present and len(present) != len(_FITTED) - 1:
            raise ValueError(f"decision of {self.variant} iteration {self.iteration}: a fitted iteration has all of "
                             f"{list(_FITTED[:-1])}, a failed one none; got {present}")

    @property
    def fitted(self) -> bool:
        return self.optimum is not None

    def to_json(self) -> dict:
        out = {"variant": self.variant, "iteration": self.iteration, "kind": self.kind, "space": self.space,
               "n_runs": self.n_runs, "n_solved": self.n_solved, "solve_wall_s": self.solve_wall_s,
               "final": self.final, "converged": self.converged, "next_space": self.next_space}
        if self.fitted:
            out.update(reasons=self.reasons, skipped_responses=self.skipped_responses)
        out["reason"] = self.reason
        if self.fitted:
            out.update(optimum=self.optimum.to_json(), fit=self.fit, lowest_pQ_Q=self.lowest_pQ_Q)
        if self.scales is not None:
            out["scales"] = self.scales
        if self.excluded is not None:
            out["excluded"] = self.excluded
        if self.n_reused is not None:
            out["n_reused"] = self.n_reused
        if self.confirm_next:
            out["confirm_next"] = True
        if self.rsd_pct is not None:
            out["rsd_pct"] = self.rsd_pct
        return out

    @classmethod
    def from_json(cls, data: Any, source: str = "<memory>") -> Decision:
        at = _At(source)
        d = _object(data, at)
        fitted = {}
        if d.get("optimum") is not None:
            fitted = {"reasons": _get(d, at, "reasons", _mapping(_str)),
                      "skipped_responses": _get(d, at, "skipped_responses", _mapping(_str)),
                      "optimum": _get(d, at, "optimum", _optimum), "fit": _get(d, at, "fit", _mapping(_r2)),
                      "lowest_pQ_Q": _get(d, at, "lowest_pQ_Q", _number, nullable=True)}
        return cls(variant=_get(d, at, "variant", _str), iteration=_get(d, at, "iteration", _int),
                   kind=_get(d, at, "kind", _str), space=_get(d, at, "space", _space),
                   n_runs=_get(d, at, "n_runs", _int), n_solved=_get(d, at, "n_solved", _int),
                   solve_wall_s=_get(d, at, "solve_wall_s", _number), final=_get(d, at, "final", _bool),
                   converged=_get(d, at, "converged", _bool),
                   next_space=_get(d, at, "next_space", _space, nullable=True),
                   reason=_get(d, at, "reason", _str), scales=_optional(d, at, "scales", _mapping(_str)),
                   excluded=_optional(d, at, "excluded", _mapping(_str)),
                   n_reused=_optional(d, at, "n_reused", _int),
                   confirm_next=_optional(d, at, "confirm_next", _bool) or False,
                   rsd_pct=_optional(d, at, "rsd_pct", _mapping(_nullable(_number))), **fitted)


# --- pmu_bound.json ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PmuBound(_Contract):
    """The p_Mu bound search (Table 4.6, pmu_bound.json): the step-1 weights it ran at, the threshold (step 1's
    lowest p_Q·Q), the bound found, step 2's initial p_Mu space [bound/100, bound] and the solves it took."""
    p_T: float
    p_Q: float
    threshold_pQ_Q: float
    p_Mu_upper: float
    initial_space: Bounds
    n_solves: int

    def to_json(self) -> dict:
        return {"p_T": self.p_T, "p_Q": self.p_Q, "threshold_pQ_Q": self.threshold_pQ_Q,
                "p_Mu_upper": self.p_Mu_upper, "initial_space": list(self.initial_space), "n_solves": self.n_solves}

    @classmethod
    def from_json(cls, data: Any, source: str = "<memory>") -> PmuBound:
        at = _At(source)
        d = _object(data, at)
        return cls(p_T=_get(d, at, "p_T", _number), p_Q=_get(d, at, "p_Q", _number),
                   threshold_pQ_Q=_get(d, at, "threshold_pQ_Q", _number),
                   p_Mu_upper=_get(d, at, "p_Mu_upper", _number),
                   initial_space=_get(d, at, "initial_space", _bounds), n_solves=_get(d, at, "n_solves", _int))


# --- final.json ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Verification:
    """The verification solve at the final optimum: its IPOPT status, success and wall time, and when it
    succeeded every response it gave (`responses`, also those the fit did not predict: a response that did not
    vary over the design is still a result at the optimum)."""
    status: str
    success: bool
    wall_s: float
    responses: dict[str, float | None] | None = None

    def to_json(self) -> dict:
        out = {"status": self.status, "success": self.success, "wall_s": self.wall_s}
        if self.responses is not None:
            out["responses"] = self.responses
        return out

    @classmethod
    def from_json(cls, data: Any, at: _At) -> Verification:
        d = _object(data, at)
        return cls(status=_get(d, at, "status", _str), success=_get(d, at, "success", _bool),
                   wall_s=_get(d, at, "wall_s", _number),
                   responses=_optional(d, at, "responses", _mapping(_nullable(_number))))


@dataclass(frozen=True)
class Final(_Contract):
    """A search's outcome (final.json): its last decision's space, optimum and reason, the solves it took; for
    step 2 the p_Mu bound and its solves; when it ended with an optimum, the verification solve and the RSD
    (%, Eq. 4.15) of predicted against solved per response ({} when the verification failed), and whether each
    agrees (`similar`: within 10 % RSD, or both at or below its target; files without it: the RSD alone). The
    ratio parametrisation's also names it."""
    variant: str
    iterations: int
    converged: bool
    reason: str
    final_space: WeightSpace
    optimum: Optimum | None
    lowest_pQ_Q: float | None
    n_solves: int
    solve_wall_s: float
    p_Mu_upper_bound: float | None = None
    n_solves_bound_search: int | None = None
    verification: Verification | None = None
    rsd_pct: dict[str, float | None] | None = None
    parametrisation: str = "weights"
    similar: dict[str, bool] | None = None

    @property
    def verified(self) -> bool:
        """The verification solve succeeded and its every predicted response agrees with the solve."""
        if not (self.verification and self.verification.success and self.rsd_pct):
            return False
        agreed = self.similar if self.similar is not None else {
            r: v is not None and v < SIMILAR_RSD_PCT for r, v in self.rsd_pct.items()}
        return all(agreed.values())

    def __post_init__(self):
        if (self.p_Mu_upper_bound is None) != (self.n_solves_bound_search is None):
            raise ValueError(f"final of {self.variant}: p_Mu_upper_bound and n_solves_bound_search go together")
        if (self.verification is None) != (self.rsd_pct is None):
            raise ValueError(f"final of {self.variant}: verification and rsd_pct go together")

    def to_json(self) -> dict:
        out = {"variant": self.variant, "iterations": self.iterations, "converged": self.converged,
               "reason": self.reason, "final_space": self.final_space,
               "optimum": None if self.optimum is None else self.optimum.to_json(), "lowest_pQ_Q": self.lowest_pQ_Q,
               "n_solves": self.n_solves, "solve_wall_s": self.solve_wall_s}
        if self.p_Mu_upper_bound is not None:
            out.update(p_Mu_upper_bound=self.p_Mu_upper_bound, n_solves_bound_search=self.n_solves_bound_search)
        if self.verification is not None:
            out.update(verification=self.verification.to_json(), rsd_pct=self.rsd_pct)
            if self.similar is not None:
                out["similar"] = self.similar
        if self.parametrisation != "weights":
            out["parametrisation"] = self.parametrisation
        return out

    @classmethod
    def from_json(cls, data: Any, source: str = "<memory>") -> Final:
        at = _At(source)
        d = _object(data, at)
        bound = {}
        if d.get("p_Mu_upper_bound") is not None:
            bound = {"p_Mu_upper_bound": _get(d, at, "p_Mu_upper_bound", _number),
                     "n_solves_bound_search": _get(d, at, "n_solves_bound_search", _int)}
        verification = {}
        if d.get("verification") is not None:
            verification = {"verification": _get(d, at, "verification", Verification.from_json),
                            "rsd_pct": _get(d, at, "rsd_pct", _mapping(_nullable(_number))),
                            "similar": _optional(d, at, "similar", _mapping(_bool))}
        return cls(variant=_get(d, at, "variant", _str), iterations=_get(d, at, "iterations", _int),
                   converged=_get(d, at, "converged", _bool), reason=_get(d, at, "reason", _str),
                   final_space=_get(d, at, "final_space", _space),
                   optimum=_get(d, at, "optimum", _optimum, nullable=True),
                   lowest_pQ_Q=_get(d, at, "lowest_pQ_Q", _number, nullable=True),
                   n_solves=_get(d, at, "n_solves", _int), solve_wall_s=_get(d, at, "solve_wall_s", _number),
                   parametrisation=_optional(d, at, "parametrisation", _str) or "weights", **bound, **verification)
