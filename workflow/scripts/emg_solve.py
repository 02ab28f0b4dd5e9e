"""Rule emg_solve: the EMG recording's window with one cost at one hand load, at the weights emg.weights names,
its tracking priced by emg.tracking against the load (exomuscle.emg.tracking)."""
import os

# One job, one core: linear algebra must not spawn threads beyond the job's (parallel jobs would compete).
os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.emg import tracking  # noqa: E402
from exomuscle.ocp.study_models import solver_settings  # noqa: E402
from exomuscle.tasks import weights as task_weights  # noqa: E402
from exomuscle.tasks.stage import solve_task  # noqa: E402

i, p, w = snakemake.input, snakemake.params, snakemake.wildcards
variant = f"amm-{w.cost}"
weights, source = task_weights.resolve(p.weights, variant,
                                       study_weights={variant: p.study_weights} if p.study_weights else None,
                                       optimal_weights_csv=i.get("optimal_weights"),
                                       ratio_final_json=i.get("ratio_final"))
unloaded_p_dF = solver_settings(variant, p.solver, p.muscles).force_rate_per_p_mu * weights["p_Mu"]
weights, rule = tracking.tracked_weights(weights, p.tracking, tracking.torque_scale(i.torques, i.unloaded_torques),
                                         w.cost, unloaded_p_dF)
inputs = {k: i[k] for k in ("kinematics", "torques", "thorax", "model")}
solve_task(inputs, f"emg_load_{w.load}kg", variant, p.solver, p.muscles, p.lab_up_axis, p.gravity, weights, source,
           snakemake.output.solve, extra={"tracking": rule})
