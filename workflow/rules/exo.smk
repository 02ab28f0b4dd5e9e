# The exoskeleton (chapter 5.1): the study's device customised to the subject over the tasks' identified
# kinematics (Eq. 5.1-5.3, exomuscle.exo.customisation), checked on every frame, its brace wrenches along each
# task and a figure of it on the arm. EXO, EXO_DIR, exo_outputs() and exo_task_inputs() are in common.smk.


rule exo_customise:
    input:
        unpack(exo_task_inputs),
        resources=EXO_RESOURCES,
    output:
        dimensions=f"{EXO_DIR}/dimensions.csv",
        loop_closure=f"{EXO_DIR}/loop_closure.csv",
        distances=f"{EXO_DIR}/distances.csv",
        assembly=f"{EXO_DIR}/assembly.csv",
        device=f"{EXO_DIR}/device.json",
        record=f"{EXO_DIR}/customisation.json",
    params:
        exo={k: EXO[k] for k in ("tasks", "flexion_drive", "alignment", "initial_dimensions_m", "customisation")},
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    threads: 1
    log:
        f"logs/{STUDY}/exo/customise.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/customise.tsv"
    conda:
        ENV
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/exo_customise.py"


rule exo_braces:
    input:
        unpack(exo_task_inputs),
        device=f"{EXO_DIR}/device.json",
    output:
        braces=f"{EXO_DIR}/braces.csv",
    params:
        tasks=EXO["tasks"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    threads: 1
    log:
        f"logs/{STUDY}/exo/braces.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/braces.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/exo_braces.py"


rule exo_figure:
    input:
        unpack(exo_task_inputs),
        device=f"{EXO_DIR}/device.json",
    output:
        figure=f"{EXO_DIR}/device_on_arm.png",
    params:
        tasks=EXO["tasks"],
        figure=EXO["figure"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    threads: 1
    log:
        f"logs/{STUDY}/exo/figure.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/figure.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/exo_figure.py"
