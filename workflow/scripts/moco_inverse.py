"""Rule moco_inverse: OpenSim Moco's MocoInverse on a task's identified motion (exomuscle.moco.stage)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.moco.stage import run_inverse  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
inputs = {k: i[k] for k in ("model", "motion", "kinematics", "thorax", "solve") if k in i.keys()}
run_inverse(inputs, p.moco, p.muscle_variant, p.lab_up_axis, p.gravity,
            {k: o[k] for k in ("model", "answer", "forces", "solution", "solver_log")})
