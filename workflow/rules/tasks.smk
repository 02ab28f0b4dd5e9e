# Muscle forces during the functional tasks (4.1.3, 4.2.3): one job per (task, variant) at the weights
# forces.weights names, then the study's tables (summary) and one figure pair per task, all in one layout.
TASKS_DIR = f"results/tasks/{STUDY}"
FORCES = config["forces"]


def forces_variants():
    """forces.variants, each checked against where its weights come from (a clear error naming the keys)."""
    variants = list(FORCES["variants"])
    if FORCES["weights"] == "ratio" and "ratio" not in RSM_PARAMETRISATIONS:
        raise ValueError("forces.weights: ratio needs rsm.parametrisation to list ratio")
    if FORCES["weights"] in ("calibration", "ratio"):
        missing = [v for v in variants if v not in RSM_VARIANTS]
        if missing:
            raise ValueError(f"forces.variants: {', '.join(missing)} not calibrated (rsm.step2.costs calibrates "
                             f"{', '.join(RSM_VARIANTS)}); add the cost there or set forces.weights: study")
    return variants


def forces_weights_inputs(wildcards):
    if FORCES["weights"] == "calibration":
        return {"optimal_weights": f"{RSM}/optimal_weights.csv"}
    if FORCES["weights"] == "ratio":
        return {"ratio_final": f"{RSM}/ratio/{wildcards.variant}/final.json"}
    return {}


def forces_solves(task):
    return {v: f"{TASKS_DIR}/{task}/{v}" for v in forces_variants()}


def forces_outputs():
    if not FORCES["enabled"]:
        return []
    return ([f"{TASKS_DIR}/summary.csv", f"{TASKS_DIR}/comparisons.md"]
            + expand(f"{FIG}/tasks/{{task}}_elbow_torque_forces.png", task=TASKS))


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
    input:
        solves=[f"{TASKS_DIR}/{t}/{v}" for t in TASKS for v in forces_variants()],
    output:
        summary=f"{TASKS_DIR}/summary.csv",
        wide=f"{TASKS_DIR}/summary_wide.csv",
        extremes=f"{TASKS_DIR}/extremes.csv",
        comparisons=f"{TASKS_DIR}/comparisons.md",
    params:
        solved=[[t, v] for t in TASKS for v in forces_variants()],
        study=STUDY,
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
        variants=forces_variants(),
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
