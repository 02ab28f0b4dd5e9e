# The exoskeleton's validation with muscles (chapter 5.2-5.3, exomuscle.exo.validation): the user's torques from
# inverse dynamics without and with the customised device (Table 5.2, no muscles), the motor torques the device was
# designed to give on each task (exo.validation.motor_torques), one arm-and-muscles solve with the device per
# (task, cost) at the functional-task stage's weights, Tables 5.2-5.3 beside the study's, one figure per
# task (Figures 5.5-5.7). Its paths and input functions are in exo_common.smk.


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


rule exo_validation_design:
    input:
        unpack(lambda w: ocp_task_inputs(w.task)),
        device=lambda w: exo_device(w.task),
        resources=EXO_RESOURCES,
    output:
        design=directory(f"{EXO_VAL_DIR}/{{task}}/design"),
    params:
        **ocp_build_params(),
        **exo_validation_design_params(),
    wildcard_constraints:
        task=vocab.wildcard(vocab.TASKS),
    threads: 1
    log:
        f"logs/{STUDY}/exo/validation/{{task}}_design.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/validation/{{task}}_design.tsv"
    conda:
        ENV
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/exo_validation_design.py"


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
