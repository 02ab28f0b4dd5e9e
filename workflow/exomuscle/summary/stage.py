"""Rule reproduction_summary: every table of the study we reproduce, the study's number beside ours, for the
report's landing page (landing.rst), summary.md and summary.csv. Callable by keyword outside Snakemake.

Which comparisons appear follows from which stage artifacts are given (`sources`: name -> path; a stage that
is not part of the run is simply absent): the summary never runs anything itself. `task_checks`, the functional
tasks' plausibility checks, and `moco`, the OpenSim Moco cross-check, are no comparisons with the study: the checks'
failures and Moco's verdict are listed after the overview.
"""
from __future__ import annotations

import logging
import re
from collections import Counter
from pathlib import Path

import pandas as pd

from exomuscle.core.io import write_table_csv, write_text_atomic
from exomuscle.core.vocabulary import ARM_ONLY, variant_of
from exomuscle.summary import collect, document, rows

log = logging.getLogger(__name__)

#: source name -> how its comparisons are collected (the rule's input names).
COLLECTORS = {
    "muscles": lambda p, s: collect.muscles(p, s["muscles_variant"]),
    "study_weights": lambda p, s: collect.study_weights(p),
    "calibration": lambda p, s: collect.calibration(p),
    "weights": lambda p, s: collect.weight_selection(p, s["sources"].get("ga_pareto")),
    "tasks": lambda p, s: collect.tasks(p),
    "exo_fit": lambda p, s: collect.exo_fit(p),
    "exo_sizing": lambda p, s: collect.exo_sizing(p),
    "exo_validation": lambda p, s: collect.exo_validation(p),
    "exo_misalignment": lambda p, s: collect.exo_misalignment(p),
}


def comparisons(sources: dict[str, str], muscles_variant: str, costs: list[str]) -> list[rows.Comparison]:
    """The comparisons of every stage present, in the study's order (chapter 3, then 4, then 5), with the
    refit of the study's own designs (Tables 4.3, 4.10, 4.11, Eq. 4.18-4.19), which needs no stage."""
    settings = {"muscles_variant": muscles_variant, "sources": sources}
    out: list[rows.Comparison] = []
    for name, collector in COLLECTORS.items():
        if name in sources:
            out += collector(sources[name], settings)
        if name == "study_weights":
            out += collect.statistica([ARM_ONLY] + [variant_of("amm", c) for c in costs])
    return sorted(out, key=lambda c: item_order(c.item))


def item_order(item: str) -> tuple[int, ...]:
    """"Table 4.12" after "Table 4.4", "Eq. 4.18-4.19" at 4.18: the study's own order."""
    return tuple(int(n) for n in re.findall(r"\d+", item)[:2])


def write_summary(study: str, sources: dict[str, str], muscles_variant: str, costs: list[str],
                  figures: list[dict], summary_csv: str, summary_md: str, landing_rst: str,
                  reasons_csv: str | None = None) -> pd.DataFrame:
    """figures: [{chapter, path, study_counterpart, caption (an .rst file)}] in the order they are shown."""
    table = rows.frame(comparisons(sources, muscles_variant, costs), rows.reasons(reasons_csv))
    figs = [document.Figure(int(f["chapter"]), f["path"], f.get("study_counterpart", ""),
                            document.caption_text(f["caption"])) for f in figures]
    missing = [f.path for f in figs if not Path(f.path).exists()]
    if missing:
        raise FileNotFoundError(f"reproduction summary: figures missing: {missing}")
    names = Counter(Path(f.path).name for f in figs)
    unexplained = table[(table["agrees"] == False) & (table["reason"] == rows.NO_REASON)]  # noqa: E712
    if len(unexplained):
        log.warning("%d differences have no reason recorded: %s", len(unexplained),
                    sorted(set(unexplained["item"] + " " + unexplained["quantity"])))
    checks = pd.read_csv(sources["task_checks"]) if "task_checks" in sources else None
    moco = pd.read_csv(sources["moco"]) if "moco" in sources else None
    write_table_csv(summary_csv, table)
    write_text_atomic(summary_md, document.markdown(table, figs, study, sources,
                                                       str(Path(summary_md).parent), checks, moco))
    write_text_atomic(landing_rst, document.restructuredtext(table, figs, study, {n for n, k in names.items() if k == 1},
                                                             checks, moco))
    log.info("summary: %d numbers of %d items, %d agree", int(table["agrees"].notna().sum()),
             table["item"].nunique(), int((table["agrees"] == True).sum()))  # noqa: E712
    return table
