"""Rule tasks_figures: the study's Figures 4.10-4.14 and 4.11 for one task."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.ocp.stage import solve_figures  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
solve_figures(i.model, i.kinematics, i.torques, dict(zip(p.variants, i.solves)), p.muscles, o.wrist, o.forces,
              p.report["dpi"])
