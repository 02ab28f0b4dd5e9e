"""The reproduction summary as a reader sees it: an overview of every table of the study we reproduce (how many
of its numbers agree, the largest difference, why), then one section per chapter with every number and the
figures with their captions. Written twice from the same content: Markdown (results/report/<study>/summary.md,
for readers without a browser) and reStructuredText (the landing page of Snakemake's HTML report)."""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

CHAPTERS = {3: "Chapter 3: the model and its muscles", 4: "Chapter 4: optimal control, weight calibration, "
            "NSGA-II, functional tasks", 5: "Chapter 5: the exoskeleton"}


@dataclass(frozen=True)
class Figure:
    chapter: int
    path: str  # relative to the working directory (results/figures/...)
    study_counterpart: str  # "Figure 4.10", or "" when the study has none
    caption: str


def caption_text(rst_path: str) -> str:
    """A caption file's text on one line, its RST literals and emphasis stripped for Markdown."""
    text = " ".join(Path(rst_path).read_text().split())
    return re.sub(r"``([^`]*)``|\*\*([^*]*)\*\*|\*([^*]*)\*", lambda m: next(g for g in m.groups() if g is not None),
                  text)


def overview(rows: pd.DataFrame) -> pd.DataFrame:
    """One line per item: numbers compared, how many agree, the largest relative difference, the reasons."""
    out = []
    for (chapter, item, what), g in rows.groupby(["chapter", "item", "what"], sort=False):
        compared = g[g["agrees"].notna()]
        rel = compared["relative_pct"].abs().dropna()
        reasons = [r for r in dict.fromkeys(g.loc[g["agrees"] == False, "reason"]) if r]  # noqa: E712
        out.append({"chapter": chapter, "item": item, "what": what, "numbers": len(compared),
                    "agree": int((compared["agrees"] == True).sum()),  # noqa: E712
                    "largest_difference_pct": float(rel.max()) if len(rel) else None, "reasons": reasons})
    return pd.DataFrame(out)


def _fmt(x) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        return f"{x:.4g}"
    return str(x)


def _agrees(x) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else ("yes" if x else "**no**")


DETAIL = ["item", "case", "quantity", "unit", "study", "ours", "relative_pct", "agrees", "reason"]


def plausibility_lines(checks: pd.DataFrame | None) -> list[str]:
    """The functional-task solves that fail a stated check, each naming the check (config `plausibility`)."""
    if checks is None or not len(checks):
        return []
    failed = checks[~checks["passed"].astype(bool)]
    solves = checks.groupby(["task", "model", "cost"]).ngroups
    if not len(failed):
        return [f"Plausibility of the forces: every one of the {solves} functional-task solves passes every "
                f"stated check ({len(checks)} checks, results/tasks/<study>/checks.csv).", ""]
    lines = [f"Plausibility of the forces: {failed.groupby(['task', 'model', 'cost']).ngroups} of the {solves} "
             f"functional-task solves fail a stated check ({len(failed)} of {len(checks)} checks, "
             "results/tasks/<study>/checks.csv):", ""]
    for (task, cost), g in failed.groupby(["task", "cost"], sort=False):
        named = "; ".join(f"{c} ({'missing' if pd.isna(v) else f'{v:.3g}'})" for c, v in zip(g["check"], g["value"]))
        lines.append(f"- {task} {cost}: {named}")
    return lines + [""]


#: The cross-check's criterion: our forces within this RMS difference of Moco's, in % of F_max, for every muscle.
MOCO_AGREEMENT_PCT = 2.0


def moco_lines(moco: pd.DataFrame | None) -> list[str]:
    """OpenSim Moco's MocoInverse on the same motion (results/tasks/<study>/moco_comparison.csv): each muscle's RMS
    difference from ours over its F_max, against MOCO_AGREEMENT_PCT, and the muscles' share of the residual
    coordinates' torque in both."""
    if moco is None or not len(moco):
        return []
    rows = moco[(moco["section"] == "muscle") & (moco["quantity"] == "rms_difference_over_fmax")]
    diff = dict(zip(rows["item"], pd.to_numeric(rows["value"])))
    worst = max(diff, key=diff.get)
    over = [f"{m} {v:.2f} %" for m, v in diff.items() if v > MOCO_AGREEMENT_PCT]
    verdict = (f"every muscle within {MOCO_AGREEMENT_PCT:g} % of F_max (RMS) of Moco's, the largest {worst} "
               f"{diff[worst]:.2f} %" if not over else
               f"{len(over)} of {len(diff)} muscles beyond {MOCO_AGREEMENT_PCT:g} % of F_max (RMS) of Moco's: "
               + ", ".join(over))
    shares = moco[(moco["item"] == "residual") & (moco["quantity"] == "share_at_peak")
                  & (moco["section"] != "elbow_flexion")]
    said = "; ".join(f"{r.section}: residual at the peak {float(r.ours):.0f} % ours, {float(r.moco):.0f} % Moco's"
                     for r in shares.itertuples(index=False))
    return [f"OpenSim Moco's MocoInverse on the same motion (results/tasks/<study>/moco_comparison.csv): {verdict}"
            + (f"; {said}." if said else "."), ""]


def markdown(rows: pd.DataFrame, figures: list[Figure], study: str, sources: dict[str, str], folder: str,
             checks: pd.DataFrame | None = None, moco: pd.DataFrame | None = None) -> str:
    """`folder`: where the Markdown file is written (its figure links are relative to it); `checks`: the
    functional tasks' plausibility checks (their failures are listed after the overview), `moco` the Moco
    cross-check's table (its verdict follows)."""
    ov = overview(rows)
    lines = [f"# Reproduction summary: study `{study}`", "",
             "Every number of the study this pipeline reproduces, beside ours. A number agrees when it is within 10 % "
             "(the study's own similarity criterion, RSD < 10 %) or within half a unit of the last digit the study "
             "printed. Each difference that is not small has a one-line reason (resources/report/differences.csv); "
             "one without is marked as not yet explained.", "",
             "| chapter | item | what | numbers | agree | largest difference | why the others differ |",
             "|---|---|---|---|---|---|---|"]
    for r in ov.itertuples(index=False):
        largest = "" if r.largest_difference_pct is None else f"{r.largest_difference_pct:.3g} %"
        lines.append(f"| {r.chapter} | {r.item} | {r.what} | {r.numbers} | {r.agree} | {largest} | "
                     f"{'; '.join(r.reasons)} |")
    lines += ["", *plausibility_lines(checks), *moco_lines(moco),
              "Sources: " + ", ".join(f"`{p}`" for p in sources.values()), ""]
    for chapter, title in CHAPTERS.items():
        g = rows[rows["chapter"] == chapter]
        figs = [f for f in figures if f.chapter == chapter]
        if g.empty and not figs:
            continue
        lines += [f"## {title}", ""]
        if not g.empty:
            lines += ["| " + " | ".join(DETAIL) + " |", "|" + "---|" * len(DETAIL)]
            for r in g.to_dict("records"):
                cells = [_fmt(r[c]) if c != "agrees" else _agrees(r[c]) for c in DETAIL]
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
        for f in figs:
            counterpart = f" (the study's {f.study_counterpart})" if f.study_counterpart else ""
            name, link = Path(f.path).name, Path(os.path.relpath(f.path, folder)).as_posix()
            lines += [f"![{name}]({link})", "", f"*{name}*{counterpart}: {f.caption}", ""]
    return "\n".join(lines)


def _rst_cell(x: str) -> str:
    return '"' + str(x).replace('"', '""').replace("{", "(").replace("}", ")") + '"'


def _csv_table(header: list[str], body: list[list[str]], title: str = "") -> list[str]:
    lines = [f".. csv-table:: {title}".rstrip(), "   :header: " + ", ".join(_rst_cell(h) for h in header),
             "   :class: summary-table", ""]
    lines += ["   " + ", ".join(_rst_cell(c) for c in row) for row in body]
    return lines + [""]


def restructuredtext(rows: pd.DataFrame, figures: list[Figure], study: str, linkable: set[str],
                     checks: pd.DataFrame | None = None, moco: pd.DataFrame | None = None) -> str:
    """The report's landing page. `linkable` are the figure file names the report holds once (Snakemake links a
    result by its file name: `name.png`_ opens it); `checks` and `moco` as for `markdown`."""
    ov = overview(rows)
    title = f"Reproduction summary: study {study}"
    lines = [title, "=" * len(title), "",
             "Every number of the study this pipeline reproduces, beside ours: agreeing within 10 % (the study's own "
             "criterion) or within half a unit of the last digit printed; each difference that is not small has a "
             "one-line reason. The same content is in summary.md beside this report.", ""]
    body = [[str(r.chapter), r.item, r.what, str(r.numbers), str(r.agree),
             "" if r.largest_difference_pct is None else f"{r.largest_difference_pct:.3g} %", "; ".join(r.reasons)]
            for r in ov.itertuples(index=False)]
    lines += _csv_table(["chapter", "item", "what", "numbers", "agree", "largest difference",
                         "why the others differ"], body, "The study's tables beside ours")
    lines += [line.replace("{", "(").replace("}", ")") for line in [*plausibility_lines(checks), *moco_lines(moco)]]
    for chapter, heading in CHAPTERS.items():
        g = rows[rows["chapter"] == chapter]
        figs = [f for f in figures if f.chapter == chapter]
        if g.empty and not figs:
            continue
        lines += [heading, "-" * len(heading), ""]
        if not g.empty:
            lines += _csv_table(DETAIL, [[_fmt(r[c]) if c != "agrees" else _agrees(r[c]).strip("*") for c in DETAIL]
                                         for r in g.to_dict("records")])
        for f in figs:
            name = Path(f.path).name
            ref = f"`{name}`_" if name in linkable else f"``{name}``"
            counterpart = f" (the study's {f.study_counterpart})" if f.study_counterpart else ""
            lines += [f"- {ref}{counterpart}: {f.caption}".replace("{", "(").replace("}", ")"), ""]
    return "\n".join(lines)
