"""One comparison row of the reproduction summary: a number of the study beside ours, whether they agree, and
why not when they do not.

Agreement is the study's own criterion where it has one: a relative difference below 10 % (the RSD threshold
of its verification, Tables 4.4 and 4.12), or a difference within half a unit of the last digit the study
printed (a table printed as 0.75 cannot be told from 0.7549). A refit of the study's own data (its Statistica
tables) must agree to the printed digits alone: there the data are the same, so any difference is a finding. A difference that is not small takes its
one-line reason from resources/report/differences.csv (the study's known typos, the via points it lacks, what
the synthetic recordings cannot show); a difference with no reason there says so, so it is never hidden.
"""
from __future__ import annotations

import fnmatch
import math
from dataclasses import asdict, dataclass

import pandas as pd

from exomuscle.core.resources import resource

AGREE_REL_PCT = 10.0
NO_REASON = "no reason recorded: a difference not yet explained"
COLUMNS = ["chapter", "item", "what", "case", "quantity", "unit", "study", "ours", "difference", "relative_pct",
           "agrees", "reason"]


@dataclass(frozen=True)
class Comparison:
    """A number of the study (`study`, as printed: a string keeps its digits) beside ours."""
    chapter: int
    item: str  # "Table 4.4", "Figure 5.3 (d_1)", ...
    what: str  # a few words: what the item shows
    case: str  # which row of the item: "aom", "es/cr", "BIClong", ...
    quantity: str
    unit: str
    study: str | float | None
    ours: float | None
    digits_only: bool = False  # agree only within the printed digits (a refit of the study's own data)

    @property
    def study_value(self) -> float | None:
        return _number(self.study)

    def difference(self) -> float | None:
        s = self.study_value
        return None if s is None or self.ours is None else float(self.ours) - s

    def relative_pct(self) -> float | None:
        d, s = self.difference(), self.study_value
        return None if d is None or not s else 100.0 * d / abs(s)

    def agrees(self) -> bool | None:
        d = self.difference()
        if d is None or not math.isfinite(d):
            return None
        rel = self.relative_pct()
        within_digits = abs(d) <= printed_half_unit(self.study) * (1 + 1e-9)
        return bool(within_digits or (not self.digits_only and rel is not None and abs(rel) < AGREE_REL_PCT))


def _number(value) -> float | None:
    if value is None:
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def printed_half_unit(printed) -> float:
    """Half a unit of the last digit of a number as printed ("0.75" -> 0.005, "1.2e2" -> 5, 7300 -> 0.5); a
    float given as such is taken at its repr's digits."""
    text = str(printed).strip().lower()
    mantissa, _, exponent = text.partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    if "." not in mantissa and not exponent:  # an integer: its last digit, trailing zeros included
        return 0.5
    return 0.5 * 10.0 ** (-decimals + (int(exponent) if exponent else 0))


@dataclass(frozen=True)
class Reason:
    item: str
    quantity: str
    case: str
    reason: str

    def matches(self, c: Comparison) -> bool:
        return (fnmatch.fnmatchcase(c.item, self.item) and fnmatch.fnmatchcase(c.quantity, self.quantity)
                and fnmatch.fnmatchcase(c.case, self.case))


def reasons(path=None) -> list[Reason]:
    """The committed reasons, first match wins (item, quantity and case are shell-style patterns)."""
    table = pd.read_csv(path or resource("report", "differences.csv"), comment="#", dtype=str, keep_default_na=False)
    missing = {"item", "quantity", "case", "reason"} - set(table.columns)
    if missing:
        raise ValueError(f"{path or 'resources/report/differences.csv'}: missing columns {sorted(missing)}")
    return [Reason(r.item, r.quantity, r.case, r.reason) for r in table.itertuples(index=False)]


def frame(comparisons: list[Comparison], known: list[Reason]) -> pd.DataFrame:
    """The rows of the summary table (COLUMNS), each with its reason if it does not agree."""
    rows = []
    for c in comparisons:
        agrees = c.agrees()
        reason = ""
        if agrees is False:
            reason = next((r.reason for r in known if r.matches(c)), NO_REASON)
        d = asdict(c)
        rows.append({**{k: d[k] for k in ("chapter", "item", "what", "case", "quantity", "unit", "study", "ours")},
                     "difference": c.difference(), "relative_pct": c.relative_pct(), "agrees": agrees,
                     "reason": reason})
    return pd.DataFrame(rows, columns=COLUMNS)
