"""Rule rsm_parametrisation_comparison: every parametrisation's optimum and verification side by side."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.core.vocabulary import ARM_ONLY  # noqa: E402
from exomuscle.rsm.stage import compare_parametrisations  # noqa: E402

i = snakemake.input
bounds = iter(i.bounds)
runs = [{"parametrisation": p, "variant": v, "final": final, "verification": verification,
         "pmu_bound": None if v == ARM_ONLY else next(bounds)}
        for (p, v), final, verification in zip(snakemake.params.searches, i.finals, i.verifications)]
compare_parametrisations(runs, snakemake.output.table)
