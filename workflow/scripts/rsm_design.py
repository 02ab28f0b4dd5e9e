"""Rule rsm_design (rsm_ratio_design): the design of one iteration of the weight calibration, over the space its
input sets."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.rsm.contracts import Decision, PmuBound  # noqa: E402
from exomuscle.rsm.stage import (design_kind, earlier_solves, first_space, write_confirmation_design,  # noqa: E402
                                 write_design)

i, o, w, rsm = snakemake.input, snakemake.output, snakemake.wildcards, snakemake.params.rsm
parametrisation = snakemake.params.parametrisation
if int(w.i) == 0:
    step1 = Decision.read(i.step1) if "step1" in i.keys() else None
    bound = PmuBound.read(i.pmu_bound) if "pmu_bound" in i.keys() else None
    space, origin = first_space(w.variant, rsm, step1, bound, parametrisation), {"from": "initial space"}
else:
    previous = Decision.read(i.previous)
    if previous.next_space is None and not previous.confirm_next:
        raise ValueError(f"{i.previous}: the search ended there ({previous.reason}): no next space")
    space, origin = previous.next_space, {"from": f"decision of iteration {int(w.i) - 1}"}
if parametrisation == "ratio":
    before = earlier_solves([f"{fit}/design_responses.csv" for fit in i.get("earlier", [])])
    if int(w.i) > 0 and previous.confirm_next:  # the inside optimum alone, before the space narrows
        write_confirmation_design(previous, w.variant, o.design, o.ocp, o.space,
                                  {"from": f"the inside optimum of iteration {int(w.i) - 1}", "iteration": int(w.i)},
                                  rsm["ratio"], solved_before=before, reused_csv=o.reused)
    else:
        write_design(space, design_kind(w.variant, rsm, parametrisation), rsm["n_center"], w.variant, o.design,
                     o.ocp, o.space, {**origin, "iteration": int(w.i)}, ratio_cfg=rsm["ratio"],
                     solved_before=before, reused_csv=o.reused)
else:
    write_design(space, design_kind(w.variant, rsm), rsm["n_center"], w.variant, o.design, o.ocp, o.space,
                 {**origin, "iteration": int(w.i)}, rsm["coding"])
