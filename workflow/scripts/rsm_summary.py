"""Rule rsm_summary (rsm_ratio_summary): a search's history, its final space and optimum, and the verification
(RSD); for the study's parametrisation, its last iteration beside the study's tables."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.rsm.stage import final_beside_thesis, summarise  # noqa: E402

i, o = snakemake.input, snakemake.output
summarise(list(i.decisions), i.get("verification"), snakemake.wildcards.variant, o.final, o.history,
          o.verification, i.get("pmu_bound"), snakemake.params.parametrisation, snakemake.params.targets)
if "design_vs_thesis" in o.keys():
    final_beside_thesis(snakemake.wildcards.variant, i.fit, o.design_vs_thesis, o.coefficients_vs_thesis,
                        o.r2_vs_thesis)
