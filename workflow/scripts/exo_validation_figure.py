"""Rule exo_validation_figure: one task's figure shaped like the study's Figures 5.5-5.7."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.validation.figures import validation_figure  # noqa: E402

i, p = snakemake.input, snakemake.params
validation_figure(snakemake.wildcards.task, dict(zip(p.costs, i.solves)), dict(zip(p.costs, i.references)),
                  i.id_table, snakemake.output.figure, p.report["dpi"])
