"""Rule ocp_study_design: the one-point design of the study's optimal weights (Table 4.13)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.ocp.stage import study_design  # noqa: E402

study_design(snakemake.params.weights, snakemake.output.design)
