"""Rule rsm_optimal_weights: the calibrated weights (Table 4.13) and every figure beside the study's."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.rsm.stage import optimal_weights  # noqa: E402

p = snakemake.params
optimal_weights(dict(zip(p.variants, snakemake.input.finals)), p.study, snakemake.output.weights,
                snakemake.output.vs_thesis)
