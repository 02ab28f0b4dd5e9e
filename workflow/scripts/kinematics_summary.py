"""Rule kinematics_summary: results/kinematics/<study>/summary.csv, one row per (task, coordinate)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.kinematics.stage import summary_rows, write_summary  # noqa: E402
from exomuscle.recordings.stage import coordinate_names  # noqa: E402

i, p = snakemake.input, snakemake.params
truth = list(i.truth) or [None] * len(p.tasks)
rows = []
for task, kin, res, tru in zip(p.tasks, i.kinematics, i.residuals, truth):
    rows += summary_rows(p.study, task, kin, res, coordinate_names(), tru)
write_summary(rows, snakemake.output.summary)
