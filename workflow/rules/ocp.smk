# Optimal control: one job per batch of design points (threads 1), each batch building its NLP once.
# Designs live in results/ocp/<study>/<task>/<variant>/<design>/design.csv, each registered by the stage that
# writes it (DESIGNS, common.smk); this stage's own is `study_weights`, the one-point design of the study's
# optimal weights (Table 4.13) for each variant.
DESIGNS.register("study_weights", lambda config, variant, design: 1,
                 "rule ocp_study_design: one point, the variant's weights in ocp.study_weights (Table 4.13)")


rule ocp_study_design:
    localrule: True
    output:
        design=f"{OCP_DIR}/{{task}}/{{variant}}/study_weights/design.csv",
    params:
        weights=lambda w: config["ocp"]["study_weights"][w.variant],
    wildcard_constraints:
        variant=vocab.wildcard(vocab.VARIANTS),
    log:
        f"logs/{STUDY}/ocp/{{task}}_{{variant}}_study_design.log",
    benchmark:
        f"benchmarks/out/{STUDY}/ocp/{{task}}_{{variant}}_study_design.tsv"
    conda:
        ENV
    resources:
        mem_mb=200,
        runtime=2,
    script:
        "../scripts/ocp_study_design.py"


rule ocp_solve_batch:
    input:
        unpack(lambda w: ocp_task_inputs(w.task)),
        design=f"{OCP_DIR}/{{task}}/{{variant}}/{{design}}/design.csv",
        resources=MUSCLE_RESOURCES,
    output:
        batch=directory(f"{OCP_DIR}/{{task}}/{{variant}}/{{design}}/batch_{{batch}}"),
    params:
        **ocp_build_params(),
        points_per_job=config["ocp"]["points_per_job"],
    wildcard_constraints:
        variant=vocab.wildcard(vocab.VARIANTS),
        batch=r"\d+",
    threads: 1
    log:
        f"logs/{STUDY}/ocp/{{task}}_{{variant}}_{{design}}_batch_{{batch}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/ocp/{{task}}_{{variant}}_{{design}}_batch_{{batch}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=3000,
        runtime=60,
    script:
        "../scripts/ocp_solve_batch.py"


rule ocp_gather:
    localrule: True
    input:
        batches=ocp_batches,
    output:
        responses=f"{OCP_DIR}/{{task}}/{{variant}}/{{design}}/responses.csv",
    wildcard_constraints:
        variant=vocab.wildcard(vocab.VARIANTS),
    log:
        f"logs/{STUDY}/ocp/{{task}}_{{variant}}_{{design}}_gather.log",
    benchmark:
        f"benchmarks/out/{STUDY}/ocp/{{task}}_{{variant}}_{{design}}_gather.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=2,
    script:
        "../scripts/ocp_gather.py"


rule ocp_study_weights:
    input:
        responses=expand(f"{OCP_DIR}/{STUDY_TASK}/{{variant}}/study_weights/responses.csv", variant=vocab.VARIANTS),
        batches=expand(f"{OCP_DIR}/{STUDY_TASK}/{{variant}}/study_weights/batch_0", variant=vocab.VARIANTS),
        model=ocp_task_inputs(STUDY_TASK)["model"],
        kinematics=ocp_task_inputs(STUDY_TASK)["kinematics"],
        torques=ocp_task_inputs(STUDY_TASK)["torques"],
    output:
        table=f"{OCP_DIR}/study_weights_vs_thesis.csv",
        wrist=report(f"{FIG}/ocp/study_weights_wrist_path.png", caption="../report/ocp_wrist_path.rst",
                     category="Optimal control"),
        forces=report(f"{FIG}/ocp/study_weights_elbow_torque_forces.png", caption="../report/ocp_forces.rst",
                      category="Optimal control"),
    params:
        variants=list(vocab.VARIANTS),
        muscles=ocp_build_params()["muscles"],
        report=config["report"],
    log:
        f"logs/{STUDY}/ocp/study_weights.log",
    benchmark:
        f"benchmarks/out/{STUDY}/ocp/study_weights.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/ocp_study_weights.py"
