# Cross-check with OpenSim Moco (beyond the study): MocoInverse on the exported model with the task's identified
# kinematics prescribed and its muscles made ideal force generators, beside our solve of the same motion
# (config moco; exomuscle.moco). In the default target while moco.enabled (the default: OpenSim 4.6 with Moco is
# pinned); `snakemake moco` builds it alone.
# MOCO, MOCO_DIR and moco_outputs() are in common.smk (rule all reads them). A study without moco.task can still
# run everything else; `snakemake moco` then stops at the task's missing kinematics.
if MOCO["enabled"] and MOCO["task"] not in TASKS:
    raise ValueError(f"moco.task: {MOCO['task']!r} is not one of tasks ({', '.join(TASKS)}); set moco.task to one "
                     "of them, or moco.enabled: false")


rule moco_inverse:
    input:
        model=f"{KIN}/calibration/{task_subject(MOCO['task'])}/model.json",
        motion=f"{KIN}/{MOCO['task']}/q.mot",
        kinematics=f"{KIN}/{MOCO['task']}/kinematics.csv",
        thorax=f"{KIN}/{MOCO['task']}/thorax_pose.csv",
        resources=MUSCLE_RESOURCES,
        **moco_pricing_inputs(),
    output:
        model=f"{MOCO_DIR}/model.osim",
        answer=f"{MOCO_DIR}/answer.json",
        forces=f"{MOCO_DIR}/forces.csv",
        solution=f"{MOCO_DIR}/solution.sto",
        solver_log=f"{MOCO_DIR}/solver.log",
    params:
        moco={k: v for k, v in MOCO.items() if k not in ("enabled", "variant")},
        muscle_variant=config["muscles"]["variant"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    threads: 1
    log:
        f"logs/{STUDY}/moco/inverse_{MOCO['task']}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/moco/inverse_{MOCO['task']}.tsv"
    conda:
        ENV
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/moco_inverse.py"


rule moco_comparison:
    localrule: True
    input:
        **ocp_task_inputs(MOCO["task"]),
        answer=f"{MOCO_DIR}/answer.json",
        solve=f"{TASKS_DIR}/{MOCO['task']}/{MOCO['variant']}",
    output:
        table=f"results/tasks/{STUDY}/moco_comparison.csv",
    params:
        moco={k: MOCO[k] for k in ("compare",)},
        muscles={k: config["muscles"][k] for k in ("variant", "conditional_switch_deg")},
        ipopt_tol=config["ocp"]["ipopt"]["tol"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
        gravity=config["dynamics"]["gravity_m_s2"],
    log:
        f"logs/{STUDY}/moco/comparison.log",
    benchmark:
        f"benchmarks/out/{STUDY}/moco/comparison.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/moco_comparison.py"
