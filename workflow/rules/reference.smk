# Comparison of our joint angles with the ones the data authors published (real-data study only).
REFERENCE_TASKS = list(reference_tasks())


rule reference_comparison:
    input:
        kinematics=expand(f"{KIN}/{{task}}/kinematics.csv", task=REFERENCE_TASKS),
        models=[f"{KIN}/calibration/{task_subject(t)}/model.json" for t in REFERENCE_TASKS],
        trials=[task_trial(t)["path"] for t in REFERENCE_TASKS],
        references=[DATA_ROOT / reference_tasks()[t]["file"] for t in REFERENCE_TASKS],
    output:
        comparison=f"{KIN}/reference_comparison.csv",
        aligned=f"{KIN}/reference_aligned.csv",
    params:
        references=reference_tasks(),
        trials={t: task_trial(t) for t in REFERENCE_TASKS},
    log:
        f"logs/{STUDY}/kinematics/reference_comparison.log",
    benchmark:
        f"benchmarks/out/{STUDY}/kinematics/reference_comparison.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/reference_comparison.py"


rule plot_reference_comparison:
    input:
        comparison=f"{KIN}/reference_comparison.csv",
        aligned=f"{KIN}/reference_aligned.csv",
    output:
        figure=report(f"{FIG}/kinematics/reference_elbow_flexion.png", caption="../report/reference_elbow_flexion.rst",
                      category="Kinematics", subcategory="reference angles"),
    params:
        report=config["report"],
    log:
        f"logs/{STUDY}/report/reference_elbow_flexion.log",
    benchmark:
        f"benchmarks/out/{STUDY}/report/reference_elbow_flexion.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/plot_reference_comparison.py"
