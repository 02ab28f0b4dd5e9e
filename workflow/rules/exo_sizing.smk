# The exoskeleton's dynamic sizing (Eq. 5.4-5.6, Table 5.1, exomuscle.exo.sizing): the customised device with each
# trial's motors and springs, one job per trial, then its table. Its paths and input functions are in exo_common.smk.


rule exo_sizing_trial:
    input:
        unpack(exo_task_inputs),
        unpack(sizing_basis_input),
        device=f"{EXO_DIR}/device.json",
        resources=EXO_RESOURCES,
    output:
        record=f"{SIZING_DIR}/{{trial}}.json",
    params:
        sizing=lambda w: sizing_params(w.trial),
        tasks=EXO["tasks"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    wildcard_constraints:
        trial="[A-Za-z0-9_]+",
    threads: 1
    log:
        f"logs/{STUDY}/exo/sizing_{{trial}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/sizing_{{trial}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=3000,
        runtime=60,
    script:
        "../scripts/exo_sizing_trial.py"


rule exo_sizing:
    localrule: True
    input:
        records=lambda w: [f"{SIZING_DIR}/{t}.json" for t in sizing_run()],
    output:
        sizing=f"{EXO_DIR}/sizing.csv",
        tasks=f"{EXO_DIR}/sizing_tasks.csv",
        figure=f"{FIG}/exo/sizing.png",
    params:
        reference=SIZING["reference"],
        user_joints=SIZING["user_joints"],
    log:
        f"logs/{STUDY}/exo/sizing.log",
    benchmark:
        f"benchmarks/out/{STUDY}/exo/sizing.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/exo_sizing.py"
