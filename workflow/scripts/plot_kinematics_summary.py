"""Rule plot_kinematics_summary: accuracy of the identification over tasks and coordinates."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.kinematics import figures  # noqa: E402

figures.accuracy_summary(snakemake.input.summary, snakemake.output.figure, snakemake.params.report["dpi"])
