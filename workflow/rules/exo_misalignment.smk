# The misalignment sweep (beyond chapter 5.4, exomuscle.exo.misalignment): the validation's device with the elbow's
# or the shoulder module's axes moved off the user's, one solve per (offset, task, cost), the aligned point being the
# validation's own solve; with exo.misalignment.braces naming bushing, each point is solved again with compliant
# braces (exomuscle.exo.device.compliant), the aligned one included. Each solve is a validation solve on another
# device, with the validation's inputs and params. Its paths and input functions are in exo_common.smk.


rule exo_misaligned_device:
    input:
        unpack(exo_task_inputs),
        device=f"{EXO_DIR}/device.json",
    output:
        device=f"{EXO_MIS_DIR}/{{axis}}/{{offset}}/device.json",
        assembly=f"{EXO_MIS_DIR}/{{axis}}/{{offset}}/assembly.csv",
    params:
        tasks=EXO["tasks"],
        axis=lambda w: EXO_MIS["axes"][w.axis],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    wildcard_constraints:
        offset=r"t[0-9p]+_r[0-9p]+",
    threads: 1
    log:
        f"logs/{STUDY}/exo/misalignment/{{axis}}_{{offset}}_device.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/misalignment/{{axis}}_{{offset}}_device.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/exo_misaligned_device.py"


rule exo_misalignment_solve:
    input:
        unpack(exo_misalignment_solve_inputs),
        resources=MUSCLE_RESOURCES + EXO_RESOURCES,
    output:
        solve=directory(f"{EXO_MIS_DIR}/{{axis}}/{{offset}}/{{task}}/{{cost}}"),
    params:
        **exo_validation_params(),
        codegen=EXO_MIS["codegen"],
    wildcard_constraints:
        axis=r"[a-z_]+",
        offset=r"t[0-9p]+_r[0-9p]+",
        task=vocab.wildcard(vocab.TASKS),
        cost=vocab.wildcard(vocab.COSTS),
    threads: 1
    log:
        f"logs/{STUDY}/exo/misalignment/{{axis}}_{{offset}}_{{task}}_{{cost}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/misalignment/{{axis}}_{{offset}}_{{task}}_{{cost}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=4000,
        runtime=120,
    script:
        "../scripts/exo_validation_solve.py"


rule exo_misalignment_bushing_solve:
    input:
        unpack(exo_misalignment_solve_inputs),
        resources=MUSCLE_RESOURCES + EXO_RESOURCES,
    output:
        solve=directory(f"{EXO_MIS_DIR}/bushing/{{axis}}/{{offset}}/{{task}}/{{cost}}"),
    params:
        **exo_validation_params(),
        codegen=EXO_MIS["codegen"],
        bushing=EXO["bushing"],
    wildcard_constraints:
        axis=r"[a-z_]+",
        offset=r"aligned|t[0-9p]+_r[0-9p]+",
        task=vocab.wildcard(vocab.TASKS),
        cost=vocab.wildcard(vocab.COSTS),
    threads: 1
    log:
        f"logs/{STUDY}/exo/misalignment/bushing_{{axis}}_{{offset}}_{{task}}_{{cost}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/misalignment/bushing_{{axis}}_{{offset}}_{{task}}_{{cost}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=4000,
        runtime=120,
    script:
        "../scripts/exo_validation_solve.py"


# with exo.misalignment.cross_starts: the compliant solve again from its group's first-round solutions
# (exo_cross_starts), the lowest objective kept
use rule exo_misalignment_bushing_solve as exo_misalignment_bushing_crossed with:
    input:
        unpack(exo_misalignment_solve_inputs),
        resources=MUSCLE_RESOURCES + EXO_RESOURCES,
        starts=lambda w: list(exo_cross_starts(w).values()),
    output:
        solve=directory(f"{EXO_MIS_DIR}/bushing_crossed/{{axis}}/{{offset}}/{{task}}/{{cost}}"),
    params:
        **exo_validation_params(),
        codegen=EXO_MIS["codegen"],
        bushing=EXO["bushing"],
        start_labels=lambda w: list(exo_cross_starts(w)),
    log:
        f"logs/{STUDY}/exo/misalignment/bushing_crossed_{{axis}}_{{offset}}_{{task}}_{{cost}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/misalignment/bushing_crossed_{{axis}}_{{offset}}_{{task}}_{{cost}}.tsv"
    resources:
        mem_mb=4000,
        runtime=240,


rule exo_misalignment_table:
    localrule: True
    input:
        solves=lambda w: [exo_misalignment_solve(p, t, c, b) for p, t, c, b in exo_misalignment_cases()],
        references=lambda w: [f"{TASKS_DIR}/{t}/amm-{c}" for _, t, c, _ in exo_misalignment_cases()],
        thesis="resources/thesis/thesis_table_5_2_5_3.csv",
    output:
        table=f"{EXO_DIR}/misalignment.csv",
        thesis=f"{EXO_DIR}/misalignment_vs_thesis.csv",
    params:
        cases=lambda w: [[p.axis, p.name, t, c, b] for p, t, c, b in exo_misalignment_cases()],
    log:
        f"logs/{STUDY}/exo/misalignment/table.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/misalignment/table.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/exo_misalignment_table.py"


rule exo_misalignment_figure:
    localrule: True
    input:
        table=f"{EXO_DIR}/misalignment.csv",
        thesis="resources/thesis/thesis_table_5_2_5_3.csv",
    output:
        figure=report(f"{FIG}/exo/misalignment.png", caption="../report/exo_misalignment.rst",
                      category="Exoskeleton", subcategory="misalignment"),
    params:
        report=config["report"],
    log:
        f"logs/{STUDY}/exo/misalignment/figure.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/misalignment/figure.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/exo_misalignment_figure.py"
