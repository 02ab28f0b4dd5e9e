"""Rule tasks_summary: the functional tasks' responses and forces beside the study's Tables 4.14-4.16."""
from pathlib import Path

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.tasks.summary import write_summary  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
stats = {(task, variant): str(Path(folder) / "stats.json") for (task, variant), folder in zip(p.solved, i.solves)}
write_summary(stats, p.study, o.summary, o.wide, o.extremes, o.comparisons, o.checks, p.plausibility)
