# The exoskeleton's validation with muscles (chapter 5.2-5.3): the user's torques from inverse dynamics without and
# with the customised device (Table 5.2, no muscles), one arm-and-muscles solve with the device per (task, cost) at
# the functional-task stage's weights, Tables 5.2-5.3 beside the study's, one figure per task (Figures 5.5-5.7).
# Then the misalignment sweep (exomuscle.exo.misalignment.sweep): the same device with the elbow's or the shoulder
# module's axes moved off the user's, one solve per (offset, task, cost), the aligned point being the validation's
# own solve; with exo.misalignment.braces naming bushing, each point is solved again with compliant braces
# (exomuscle.exo.device.compliant), the aligned one included. EXO_VAL, EXO_MIS and the input functions are in common.smk.


rule exo_validation_id:
    input:
        unpack(lambda w: ocp_task_inputs(w.task)),
        device=lambda w: exo_device(w.task),
    output:
        table=f"{EXO_VAL_DIR}/{{task}}/inverse_dynamics.csv",
    params:
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    wildcard_constraints:
        task=vocab.wildcard(vocab.TASKS),
    threads: 1
    log:
        f"logs/{STUDY}/exo/validation/{{task}}_id.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/validation/{{task}}_id.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/exo_validation_id.py"


rule exo_validation_solve:
    input:
        unpack(exo_validation_solve_inputs),
        resources=MUSCLE_RESOURCES + EXO_RESOURCES,
    output:
        solve=directory(f"{EXO_VAL_DIR}/{{task}}/{{cost}}"),
    params:
        **exo_validation_params(),
        codegen=EXO_VAL["codegen"],
    wildcard_constraints:
        task=vocab.wildcard(vocab.TASKS),
        cost=vocab.wildcard(vocab.COSTS),
    threads: 1
    log:
        f"logs/{STUDY}/exo/validation/{{task}}_{{cost}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/validation/{{task}}_{{cost}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=4000,
        runtime=120,
    script:
        "../scripts/exo_validation_solve.py"


rule exo_validation_table:
    localrule: True
    input:
        solves=lambda w: [f"{EXO_VAL_DIR}/{t}/{c}" for t in exo_validation_tasks() for c in exo_validation_costs()],
        references=lambda w: [f"{TASKS_DIR}/{t}/amm-{c}" for t in exo_validation_tasks()
                              for c in exo_validation_costs()],
        id_tables=lambda w: [f"{EXO_VAL_DIR}/{t}/inverse_dynamics.csv" for t in exo_validation_tasks()],
    output:
        table=f"{EXO_DIR}/validation.csv",
    params:
        cases=lambda w: [[t, c] for t in exo_validation_tasks() for c in exo_validation_costs()],
        tasks=lambda w: exo_validation_tasks(),
        devices=lambda w: {t: exo_device(t) for t in exo_validation_tasks()},
    log:
        f"logs/{STUDY}/exo/validation/table.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/validation/table.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/exo_validation_table.py"


rule exo_validation_figure:
    input:
        solves=lambda w: [f"{EXO_VAL_DIR}/{w.task}/{c}" for c in exo_validation_costs()],
        references=lambda w: [f"{TASKS_DIR}/{w.task}/amm-{c}" for c in exo_validation_costs()],
        id_table=f"{EXO_VAL_DIR}/{{task}}/inverse_dynamics.csv",
    output:
        figure=report(f"{FIG}/exo/validation_{{task}}.png", caption="../report/exo_validation.rst",
                      category="Exoskeleton", subcategory="{task}"),
    params:
        costs=lambda w: exo_validation_costs(),
        report=config["report"],
    wildcard_constraints:
        task=vocab.wildcard(vocab.TASKS),
    log:
        f"logs/{STUDY}/exo/validation/{{task}}_figure.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/validation/{{task}}_figure.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/exo_validation_figure.py"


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


# with exo.misalignment.cross_starts: the compliant solve again from its group's first-round solutions (common.smk,
# exo_cross_starts), the lowest objective kept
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
