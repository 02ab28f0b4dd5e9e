"""Rule ocp_solve_batch: solve one batch of design points with one NLP build."""
import os

# One job, one core: linear algebra must not spawn threads beyond the job's (parallel jobs would compete).
os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.ocp.stage import solve_batch  # noqa: E402

i, p, w = snakemake.input, snakemake.params, snakemake.wildcards
inputs = {k: i[k] for k in ("kinematics", "torques", "thorax", "model")}
solve_batch(i.design, int(w.batch), p.points_per_job, inputs, w.variant, p.solver, p.muscles, p.lab_up_axis,
            p.gravity, w.task, snakemake.output.batch)
