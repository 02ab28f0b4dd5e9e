"""Rule ga_search: the NSGA-II search over the weights, resumed from its checkpoint when one exists."""
import os

# Each solve runs in a worker process on one core; the driver's linear algebra must not add threads either.
os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = "1"

from exomuscle.core.logs import setup  # noqa: E402
from exomuscle.ga.stage import search_weights  # noqa: E402

# The pool's workers are spawned: they import this script as a module, which must not run the search again.
if __name__ == "__main__":
    setup(snakemake.log[0], job=snakemake)
    i, p, o = snakemake.input, snakemake.params, snakemake.output
    inputs = {k: i[k] for k in ("kinematics", "torques", "thorax", "model")}
    build_params = {k: p[k] for k in ("solver", "muscles", "lab_up_axis", "gravity")}
    search_weights(inputs, p.ga["task"], p.ga, build_params, p.desirability, snakemake.threads,
                   os.path.dirname(o.summary), p.state, p.store)
