"""Rule ocp_study_weights: our solves at the study's weights beside its Tables 4.4 and 4.12, Figures 4.6, 4.10."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.ocp.stage import compare_with_thesis, point_dir, solve_figures  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
compare_with_thesis(dict(zip(p.variants, i.responses)), o.table)
points = {v: str(point_dir(b, 0)) for v, b in zip(p.variants, i.batches)}
solve_figures(i.model, i.kinematics, i.torques, points, p.muscles, o.wrist, o.forces, p.report["dpi"])
