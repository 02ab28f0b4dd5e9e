"""Rule exo_validation_table: Tables 5.2-5.3 (and rRMS_FM, braces, spurious torques) beside the study's values."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.validation.table import validation_table  # noqa: E402

i, p = snakemake.input, snakemake.params
id_tables = dict(zip(p.tasks, i.id_tables))
cases = [{"task": t, "cost": c, "solve": s, "reference": r, "id_csv": id_tables[t], "device": p.devices[t]}
         for (t, c), s, r in zip(p.cases, i.solves, i.references)]
validation_table(cases, snakemake.output.table)
