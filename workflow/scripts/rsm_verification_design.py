"""Rule rsm_verification_design: the one-point design at the final desirability optimum."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.rsm.stage import write_verification_design  # noqa: E402

write_verification_design(snakemake.input.decision, snakemake.output.design)
