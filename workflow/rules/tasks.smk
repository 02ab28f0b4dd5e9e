# Muscle forces during the functional tasks (4.1.3, 4.2.3): one job per (task, variant) at the weights
# forces.weights names, then the study's tables (summary) and one figure pair per task, all in one layout.
# Its functions live in common.smk; the variants are checked against the weights' source only when a job of
# this stage is planned (input functions), so a calibration-only run never trips on them.


rule tasks_solve:
    input:
        unpack(lambda w: ocp_task_inputs(w.task)),
        unpack(forces_weights_inputs),
        resources=MUSCLE_RESOURCES,
    output:
        solve=directory(f"{TASKS_DIR}/{{task}}/{{variant}}"),
    params:
        **ocp_build_params(),
        weights=FORCES["weights"],
        study_weights=lambda w: config["ocp"]["study_weights"][w.variant] if FORCES["weights"] == "study" else None,
    wildcard_constraints:
        task=vocab.wildcard(vocab.TASKS),
        variant=vocab.wildcard(vocab.VARIANTS),
    threads: 1
    log:
        f"logs/{STUDY}/tasks/{{task}}_{{variant}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/tasks/{{task}}_{{variant}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=3000,
        runtime=30,
    script:
        "../scripts/tasks_solve.py"


rule tasks_summary:
    localrule: True
    input:
        solves=lambda w: [f"{TASKS_DIR}/{t}/{v}" for t in TASKS for v in forces_variants()],
    output:
        summary=f"{TASKS_DIR}/summary.csv",
        wide=f"{TASKS_DIR}/summary_wide.csv",
        extremes=f"{TASKS_DIR}/extremes.csv",
        comparisons=f"{TASKS_DIR}/comparisons.md",
        checks=f"{TASKS_DIR}/checks.csv",
    params:
        solved=lambda w: [[t, v] for t in TASKS for v in forces_variants()],
        study=STUDY,
        plausibility=config["plausibility"],
    log:
        f"logs/{STUDY}/tasks/summary.log",
    benchmark:
        f"benchmarks/out/{STUDY}/tasks/summary.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/tasks_summary.py"


rule tasks_figures:
    input:
        unpack(lambda w: ocp_task_inputs(w.task)),
        solves=lambda w: list(forces_solves(w.task).values()),
    output:
        forces=report(f"{FIG}/tasks/{{task}}_elbow_torque_forces.png", caption="../report/tasks_forces.rst",
                      category="Functional tasks", subcategory="{task}"),
        wrist=report(f"{FIG}/tasks/{{task}}_wrist_path.png", caption="../report/tasks_wrist_path.rst",
                     category="Functional tasks", subcategory="{task}"),
    params:
        variants=lambda w: forces_variants(),
        muscles=ocp_build_params()["muscles"],
        report=config["report"],
    wildcard_constraints:
        task=vocab.wildcard(vocab.TASKS),
    log:
        f"logs/{STUDY}/tasks/{{task}}_figures.log",
    benchmark:
        f"benchmarks/out/{STUDY}/tasks/{{task}}_figures.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/tasks_figures.py"
