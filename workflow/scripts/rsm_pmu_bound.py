"""Rule rsm_pmu_bound: the upper bound of p_Mu's initial space (Table 4.6), at step 1's optimum."""
import os

# One job, one core: linear algebra must not spawn threads beyond the job's (parallel jobs would compete).
os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.ocp.study_models import build  # noqa: E402
from exomuscle.rsm.contracts import Decision  # noqa: E402
from exomuscle.rsm.stage import search_pmu_bound  # noqa: E402

i, p, o = snakemake.input, snakemake.params, snakemake.output
step1 = Decision.read(i.step1)  # step 1's last decision
if step1.optimum is None:
    raise ValueError(f"{i.step1}: step 1 ended without an optimum ({step1.reason}): no p_Mu bound")
if step1.lowest_pQ_Q is None:
    raise ValueError(f"{i.step1}: step 1's lowest p_Q·Q is not a number: no threshold for the p_Mu bound")
inputs = {k: i[k] for k in ("kinematics", "torques", "thorax", "model")}
ocp = build(inputs, snakemake.wildcards.variant, p.solver, p.muscles, p.lab_up_axis, p.gravity)
w = step1.optimum.ocp_weights
search_pmu_bound(ocp, w["p_T"], w["p_Q"], step1.lowest_pQ_Q, p.search["first_exponent"],
                 p.search["last_exponent"], o.table, o.bound, predicted=p.search.get("predicted", False))
