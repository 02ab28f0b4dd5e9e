"""Rule rsm_bbd_compare: the Box-Behnken optimum beside the face-centred design's."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.rsm.stage import compare_designs  # noqa: E402

i, o = snakemake.input, snakemake.output
compare_designs(i.design, i.responses, i.final, snakemake.wildcards.variant, snakemake.params.rsm, o.fit,
                o.comparison)
