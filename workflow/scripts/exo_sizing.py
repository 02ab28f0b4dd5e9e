"""Rule exo_sizing: the trials' records -> sizing.csv (one row per trial), sizing_tasks.csv and sizing.png."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.sizing.figure import sizing_figure  # noqa: E402
from exomuscle.exo.sizing.stage import sizing_table  # noqa: E402

p = snakemake.params
sizing_table(list(snakemake.input.records), p.reference, p.user_joints, snakemake.output.sizing,
             snakemake.output.tasks)
sizing_figure(snakemake.output.sizing, snakemake.output.tasks, p.reference, p.user_joints, snakemake.output.figure)
