"""Rule moco_comparison: MocoInverse's forces beside our solve's (results/tasks/<study>/moco_comparison.csv)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.moco.stage import write_comparison  # noqa: E402

i, p = snakemake.input, snakemake.params
write_comparison({k: i[k] for k in ("answer", "solve", "model", "torques", "kinematics", "thorax")}, p.moco,
                 p.muscles, p.ipopt_tol, p.lab_up_axis, p.gravity, snakemake.output.table)
