# Weight calibration by response surface methodology (ch. 4.1.2): step 1 (p_T, p_Q) with the arm-only model,
# step 2 (p_T, p_Q, p_Mu) per muscle cost. Each iteration's design is solved by the OCP rules (one job per batch
# of points); the fit of an iteration is a checkpoint whose decision.json plans the next iteration or the
# verification solve.
# Each parametrisation of rsm.parametrisation runs the whole search under results/rsm/<study>/<parametrisation>/,
# with OCP designs of its own: "weights", the study's (designs rsm-it<i>, rsm-verify, rsm-bbd), and "ratio", log10
# of p_Q/p_T and p_Mu/p_T with p_T fixed (beyond the study; designs rsm-ratio-it<i>, rsm-ratio-verify; an iteration
# may be a one-point confirmation of the previous fit's inside optimum, whose solve is then the verification). The rules
# that write an OCP design or the study's comparison tables exist once per parametrisation (`use rule ... with:`),
# the others take it as the wildcard {parametrisation}.
from exomuscle.rsm.stage import factors_of, iteration_points, solved_points

# The designs this stage writes for the OCP rules to solve, and their number of points: known from the config,
# except for the ratio search's iterations, which leave out the points an earlier iteration solved (read from the
# design its checkpoint wrote; every point of an iteration can be a solved one).
DESIGNS.register(r"rsm-it\d+", lambda config, variant, design: iteration_points(variant, config["rsm"]),
                 "rule rsm_design: iteration <i> of the variant's search, its non-centre points and one centre point",
                 pattern=True)
DESIGNS.register("rsm-verify", lambda config, variant, design: 1,
                 "rule rsm_verification_design: one point, the optimum of the search's last iteration")
DESIGNS.register("rsm-bbd", lambda config, variant, design: solved_points("bbd", len(factors_of(variant))),
                 "rule rsm_bbd_design: a Box-Behnken design on the final space of a step-2 search")
DESIGNS.register(r"rsm-ratio-it\d+", lambda config, variant, design: rsm_ratio_points(variant, design),
                 "rule rsm_ratio_design: iteration <i> of the variant's search over the weight ratios, its non-centre "
                 "points and one centre point (or, confirming the previous optimum, that point alone), less those an "
                 "earlier iteration solved", pattern=True,
                 may_be_empty=True)
DESIGNS.register("rsm-ratio-verify", lambda config, variant, design: 1,
                 "rule rsm_ratio_verification_design: one point, the optimum of the ratio search's last iteration")


rule rsm_design:
    localrule: True
    input:
        unpack(lambda w: rsm_design_inputs(w, "weights")),
    output:
        design=f"{RSM}/weights/{{variant}}/it{{i}}/design.csv",
        space=f"{RSM}/weights/{{variant}}/it{{i}}/space.json",
        ocp=f"{OCP_DIR}/{RSM_TASK}/{{variant}}/rsm-it{{i}}/design.csv",
    params:
        rsm=lambda w: rsm_params(w.variant, "weights"),
        parametrisation="weights",
    wildcard_constraints:
        variant=vocab.wildcard(vocab.VARIANTS),
        i=r"\d+",
    log:
        f"logs/{STUDY}/rsm/weights/{{variant}}_it{{i}}_design.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/weights/{{variant}}_it{{i}}_design.tsv"
    conda:
        ENV
    resources:
        mem_mb=300,
        runtime=2,
    script:
        "../scripts/rsm_design.py"


# A checkpoint, and so written out in full (`use rule` does not make one): its OCP design leaves out the points
# earlier iterations solved, so the OCP rules plan its batches from the table it writes (rsm_ratio_points).
checkpoint rsm_ratio_design:
    localrule: True
    input:
        unpack(lambda w: rsm_design_inputs(w, "ratio")),
    output:
        design=f"{RSM}/ratio/{{variant}}/it{{i}}/design.csv",
        space=f"{RSM}/ratio/{{variant}}/it{{i}}/space.json",
        ocp=f"{OCP_DIR}/{RSM_TASK}/{{variant}}/rsm-ratio-it{{i}}/design.csv",
        reused=f"{RSM}/ratio/{{variant}}/it{{i}}/reused.csv",
    params:
        rsm=lambda w: rsm_params(w.variant, "ratio"),
        parametrisation="ratio",
    wildcard_constraints:
        variant=vocab.wildcard(vocab.VARIANTS),
        i=r"\d+",
    log:
        f"logs/{STUDY}/rsm/ratio/{{variant}}_it{{i}}_design.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/ratio/{{variant}}_it{{i}}_design.tsv"
    conda:
        ENV
    resources:
        mem_mb=300,
        runtime=2,
    script:
        "../scripts/rsm_design.py"


checkpoint rsm_fit:
    localrule: True
    input:
        unpack(rsm_fit_inputs),
    output:
        decision=f"{RSM}/{{parametrisation}}/{{variant}}/it{{i}}/decision.json",
        fit=report(directory(f"{RSM}/{{parametrisation}}/{{variant}}/it{{i}}/fit"), patterns=["{name}.png"],
                   caption="../report/rsm_fit.rst", category="Weight calibration",
                   subcategory="{parametrisation} {variant} it{i}"),
    params:
        rsm=lambda w: rsm_params(w.variant, w.parametrisation),
    wildcard_constraints:
        parametrisation=vocab.wildcard(vocab.PARAMETRISATIONS),
        variant=vocab.wildcard(vocab.VARIANTS),
        i=r"\d+",
    log:
        f"logs/{STUDY}/rsm/{{parametrisation}}/{{variant}}_it{{i}}_fit.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/{{parametrisation}}/{{variant}}_it{{i}}_fit.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/rsm_fit.py"


rule rsm_verification_design:
    localrule: True
    input:
        decision=lambda w: rsm_decisions(w.variant, "weights")[-1],
    output:
        design=f"{OCP_DIR}/{RSM_TASK}/{{variant}}/rsm-verify/design.csv",
    wildcard_constraints:
        variant=vocab.wildcard(vocab.VARIANTS),
    log:
        f"logs/{STUDY}/rsm/weights/{{variant}}_verification_design.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/weights/{{variant}}_verification_design.tsv"
    conda:
        ENV
    resources:
        mem_mb=200,
        runtime=2,
    script:
        "../scripts/rsm_verification_design.py"


use rule rsm_verification_design as rsm_ratio_verification_design with:
    input:
        decision=lambda w: rsm_decisions(w.variant, "ratio")[-1],
    output:
        design=f"{OCP_DIR}/{RSM_TASK}/{{variant}}/rsm-ratio-verify/design.csv",
    log:
        f"logs/{STUDY}/rsm/ratio/{{variant}}_verification_design.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/ratio/{{variant}}_verification_design.tsv"


rule rsm_summary:
    localrule: True
    input:
        unpack(lambda w: rsm_summary_inputs(w, "weights")),
    output:
        final=f"{RSM}/weights/{{variant}}/final.json",
        history=f"{RSM}/weights/{{variant}}/history.csv",
        verification=f"{RSM}/weights/{{variant}}/verification.csv",
        design_vs_thesis=f"{RSM}/weights/{{variant}}/final_design_vs_thesis.csv",
        coefficients_vs_thesis=f"{RSM}/weights/{{variant}}/final_coefficients_vs_thesis.csv",
        r2_vs_thesis=f"{RSM}/weights/{{variant}}/final_r2_vs_thesis.csv",
    params:
        parametrisation="weights",
        targets=lambda w: rsm_targets(w.variant, "weights"),
    wildcard_constraints:
        variant=vocab.wildcard(vocab.VARIANTS),
    log:
        f"logs/{STUDY}/rsm/weights/{{variant}}_summary.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/weights/{{variant}}_summary.tsv"
    conda:
        ENV
    resources:
        mem_mb=300,
        runtime=2,
    script:
        "../scripts/rsm_summary.py"


# The ratio search has no counterpart in the study's tables: no *_vs_thesis files.
use rule rsm_summary as rsm_ratio_summary with:
    input:
        unpack(lambda w: rsm_summary_inputs(w, "ratio")),
    output:
        final=f"{RSM}/ratio/{{variant}}/final.json",
        history=f"{RSM}/ratio/{{variant}}/history.csv",
        verification=f"{RSM}/ratio/{{variant}}/verification.csv",
    params:
        parametrisation="ratio",
        targets=lambda w: rsm_targets(w.variant, "ratio"),
    log:
        f"logs/{STUDY}/rsm/ratio/{{variant}}_summary.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/ratio/{{variant}}_summary.tsv"


rule rsm_pmu_bound:
    input:
        unpack(lambda w: ocp_task_inputs(RSM_TASK)),
        step1=lambda w: rsm_decisions(vocab.ARM_ONLY, w.parametrisation)[-1],
        resources=MUSCLE_RESOURCES,
    output:
        table=f"{RSM}/{{parametrisation}}/{{variant}}/pmu_bound.csv",
        bound=f"{RSM}/{{parametrisation}}/{{variant}}/pmu_bound.json",
    params:
        **ocp_build_params(),
        search=rsm_pmu_search,
    wildcard_constraints:
        parametrisation=vocab.wildcard(vocab.PARAMETRISATIONS),
        variant=vocab.wildcard(vocab.MUSCLE_VARIANTS),
    threads: 1
    log:
        f"logs/{STUDY}/rsm/{{parametrisation}}/{{variant}}_pmu_bound.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/{{parametrisation}}/{{variant}}_pmu_bound.tsv"
    conda:
        ENV
    resources:
        mem_mb=3000,
        runtime=60,
    script:
        "../scripts/rsm_pmu_bound.py"


rule rsm_bbd_design:
    localrule: True
    input:
        final=f"{RSM}/weights/{{variant}}/final.json",
    output:
        design=f"{RSM}/weights/{{variant}}/bbd/design.csv",
        space=f"{RSM}/weights/{{variant}}/bbd/space.json",
        ocp=f"{OCP_DIR}/{RSM_TASK}/{{variant}}/rsm-bbd/design.csv",
    params:
        rsm=lambda w: rsm_params(w.variant),
    wildcard_constraints:
        variant=vocab.wildcard(vocab.MUSCLE_VARIANTS),
    log:
        f"logs/{STUDY}/rsm/weights/{{variant}}_bbd_design.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/weights/{{variant}}_bbd_design.tsv"
    conda:
        ENV
    resources:
        mem_mb=300,
        runtime=2,
    script:
        "../scripts/rsm_bbd_design.py"


rule rsm_bbd_compare:
    localrule: True
    input:
        design=f"{RSM}/weights/{{variant}}/bbd/design.csv",
        responses=f"{OCP_DIR}/{RSM_TASK}/{{variant}}/rsm-bbd/responses.csv",
        final=f"{RSM}/weights/{{variant}}/final.json",
    output:
        comparison=f"{RSM}/weights/{{variant}}/bbd/comparison.csv",
        fit=directory(f"{RSM}/weights/{{variant}}/bbd/fit"),
    params:
        rsm=lambda w: rsm_params(w.variant),
    wildcard_constraints:
        variant=vocab.wildcard(vocab.MUSCLE_VARIANTS),
    log:
        f"logs/{STUDY}/rsm/weights/{{variant}}_bbd_compare.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/weights/{{variant}}_bbd_compare.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/rsm_bbd_compare.py"


rule rsm_optimal_weights:
    localrule: True
    input:
        finals=expand(f"{RSM}/{RSM_CALIBRATION}/{{variant}}/final.json", variant=RSM_VARIANTS),
        comparisons=rsm_bbd_outputs(),
    output:
        weights=f"{RSM}/optimal_weights.csv",
        vs_thesis=f"{RSM}/calibration_vs_thesis.csv",
    params:
        variants=RSM_VARIANTS,
        study=STUDY,
    log:
        f"logs/{STUDY}/rsm/optimal_weights.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/optimal_weights.tsv"
    conda:
        ENV
    resources:
        mem_mb=300,
        runtime=2,
    script:
        "../scripts/rsm_optimal_weights.py"


rule rsm_parametrisation_comparison:
    localrule: True
    input:
        finals=[f"{RSM}/{p}/{v}/final.json" for p, v in RSM_SEARCHES],
        verifications=[f"{RSM}/{p}/{v}/verification.csv" for p, v in RSM_SEARCHES],
        bounds=[f"{RSM}/{p}/{v}/pmu_bound.csv" for p, v in RSM_SEARCHES if v != vocab.ARM_ONLY],
    output:
        table=f"{RSM}/parametrisation_comparison.csv",
    params:
        searches=[list(s) for s in RSM_SEARCHES],
    log:
        f"logs/{STUDY}/rsm/parametrisation_comparison.log",
    benchmark:
        f"benchmarks/out/{STUDY}/rsm/parametrisation_comparison.tsv"
    conda:
        ENV
    resources:
        mem_mb=300,
        runtime=2,
    script:
        "../scripts/rsm_parametrisation_comparison.py"
