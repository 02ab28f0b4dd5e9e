"""Rule exo_misalignment_table: misalignment.csv (one row per brace model, offset, task, cost) and the offsets
reaching the study's C (misalignment_vs_thesis.csv)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
import pandas as pd  # noqa: E402

from exomuscle.exo.misalignment.sweep import against_thesis, misalignment_table, point_named  # noqa: E402

i, p, o = snakemake.input, snakemake.params, snakemake.output
cases = [{"point": point_named(axis, offset), "task": t, "cost": c, "braces": b, "solve": s, "reference": r}
         for (axis, offset, t, c, b), s, r in zip(p.cases, i.solves, i.references)]
table = misalignment_table(cases, o.table)
against_thesis(table, pd.read_csv(i.thesis, comment="#"), o.thesis)
