"""Rule rsm_bbd_design: a Box-Behnken design on the final space of a step-2 search, for comparison."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.rsm.contracts import Final  # noqa: E402
from exomuscle.rsm.stage import write_design  # noqa: E402

o, w = snakemake.output, snakemake.wildcards
final = Final.read(snakemake.input.final)
write_design(final.final_space, "bbd", snakemake.params.rsm["n_center"], w.variant, o.design, o.ocp, o.space,
             {"from": "final space of the face-centred search"}, snakemake.params.rsm["coding"])
