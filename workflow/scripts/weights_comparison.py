"""Rule weights_comparison: results/weights/<study>/comparison.csv and the weight-selection figures."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.weights.stage import compare_and_plot  # noqa: E402

i, p, o = snakemake.input, snakemake.params, snakemake.output
rsm = {method: (i[f"final_{param}"], i[f"verification_{param}"]) for param, method in p.methods.items()}
ga = {k: i[f"ga_{k}"] for k in ("summary", "optimum", "evaluations", "pareto", "convergence")} \
    if "ga_summary" in i.keys() else None
compare_and_plot(rsm, ga, o.comparison, o.plane, o.convergence, p.report["dpi"])
