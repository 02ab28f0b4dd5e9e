"""Rule ocp_gather: one responses table per design, from its batches."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.ocp.stage import gather  # noqa: E402

gather(list(snakemake.input.batches), snakemake.output.responses)
