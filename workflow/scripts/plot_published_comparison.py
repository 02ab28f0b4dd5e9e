"""Rule plot_published_comparison: our elbow flexion against the authors', one panel per task."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.core.vocabulary import TASK_TITLES  # noqa: E402
from exomuscle.kinematics.published_angles import plot_elbow  # noqa: E402

plot_elbow(snakemake.input.aligned, snakemake.input.comparison, snakemake.output.figure, TASK_TITLES,
           snakemake.params.report["dpi"])
