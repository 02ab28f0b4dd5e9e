# Kinematic identification and inverse dynamics: calibrate each subject, then IK and ID per task; in the
# real-data study, our joint angles against the ones the data authors published with the recordings.


rule calibrate_subject:
    input:
        calibration_inputs,
    output:
        model=f"{KIN}/calibration/{{subject}}/model.json",
        report=f"{KIN}/calibration/{{subject}}/calibration.json",
        functional=f"{KIN}/calibration/{{subject}}/functional_joints.csv",
    params:
        subject=lambda w: subject_params(w.subject),
        trials=lambda w: calibration_trials(w.subject),
        calibration=config["kinematics"]["calibration"],
        max_gap_frames=config["kinematics"]["ik"]["max_gap_frames"],
    log:
        f"logs/{STUDY}/kinematics/calibrate_{{subject}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/kinematics/calibrate_{{subject}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=1500,
        runtime=10,
    script:
        "../scripts/calibrate_subject.py"


# The calibrated subject model for OpenSim 4.x (bodies, CustomJoints, markers, the seven muscles of
# muscles.variant): what users of the field open first, with the solves' .mot/.sto (exomuscle.export).
rule export_osim:
    input:
        model=f"{KIN}/calibration/{{subject}}/model.json",
        resources=MUSCLE_RESOURCES,
    output:
        osim=f"{KIN}/calibration/{{subject}}/model.osim",
    params:
        variant=config["muscles"]["variant"],
        gravity_m_s2=config["dynamics"]["gravity_m_s2"],
    log:
        f"logs/{STUDY}/kinematics/export_osim_{{subject}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/kinematics/export_osim_{{subject}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/export_osim.py"


rule inverse_kinematics:
    input:
        trial=lambda w: task_trial(w.task)["path"],
        model=lambda w: f"{KIN}/calibration/{task_subject(w.task)}/model.json",
    output:
        q_raw=f"{KIN}/{{task}}/q_raw.csv",
        residuals=f"{KIN}/{{task}}/marker_residuals.csv",
        thorax=f"{KIN}/{{task}}/thorax_pose.csv",
        gaps=f"{KIN}/{{task}}/gaps.csv",
    params:
        trial=lambda w: task_trial(w.task),
        ik=config["kinematics"]["ik"],
    wildcard_constraints:
        task=vocab.wildcard(TASKS),
    log:
        f"logs/{STUDY}/kinematics/ik_{{task}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/kinematics/ik_{{task}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=1500,
        runtime=20,
    script:
        "../scripts/inverse_kinematics.py"


rule inverse_dynamics:
    input:
        q_raw=f"{KIN}/{{task}}/q_raw.csv",
        thorax=f"{KIN}/{{task}}/thorax_pose.csv",
        model=lambda w: f"{KIN}/calibration/{task_subject(w.task)}/model.json",
    output:
        kinematics=f"{KIN}/{{task}}/kinematics.csv",
        mot=f"{KIN}/{{task}}/q.mot",
        torques=f"{KIN}/{{task}}/torques.csv",
        sto=f"{KIN}/{{task}}/torques.sto",
    params:
        filter=config["kinematics"]["filter"],
        dynamics=config["dynamics"],
        lab_up_axis=config["recordings"]["lab_up_axis"],
    wildcard_constraints:
        task=vocab.wildcard(TASKS),
    log:
        f"logs/{STUDY}/kinematics/id_{{task}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/kinematics/id_{{task}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/inverse_dynamics.py"


rule kinematics_summary:
    localrule: True
    input:
        kinematics=expand(f"{KIN}/{{task}}/kinematics.csv", task=TASKS),
        residuals=expand(f"{KIN}/{{task}}/marker_residuals.csv", task=TASKS),
        truth=[truth_csv(t) for t in TASKS] if SOURCE == "synthetic" else [],
    output:
        summary=f"{KIN}/summary.csv",
    params:
        study=STUDY,
        tasks=TASKS,
    log:
        f"logs/{STUDY}/kinematics/summary.log",
    benchmark:
        f"benchmarks/out/{STUDY}/kinematics/summary.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/kinematics_summary.py"


# Our joint angles against the ones the data authors published (real-data study only: tasks whose recording has
# `published` angles in recordings.files.tasks).
if SOURCE == "files":
    PUBLISHED_TASKS = list(published_tasks())

    rule published_comparison:
        localrule: True
        input:
            kinematics=expand(f"{KIN}/{{task}}/kinematics.csv", task=PUBLISHED_TASKS),
            models=[f"{KIN}/calibration/{task_subject(t)}/model.json" for t in PUBLISHED_TASKS],
            trials=[task_trial(t)["path"] for t in PUBLISHED_TASKS],
            published=[DATA_ROOT / published_tasks()[t]["file"] for t in PUBLISHED_TASKS],
        output:
            comparison=f"{KIN}/published_comparison.csv",
            aligned=f"{KIN}/published_aligned.csv",
        params:
            published=published_tasks(),
            trials={t: task_trial(t) for t in PUBLISHED_TASKS},
        log:
            f"logs/{STUDY}/kinematics/published_comparison.log",
        benchmark:
            f"benchmarks/out/{STUDY}/kinematics/published_comparison.tsv"
        conda:
            ENV
        resources:
            mem_mb=1000,
            runtime=5,
        script:
            "../scripts/published_comparison.py"

    rule plot_published_comparison:
        input:
            comparison=f"{KIN}/published_comparison.csv",
            aligned=f"{KIN}/published_aligned.csv",
        output:
            figure=report(f"{FIG}/kinematics/published_elbow_flexion.png",
                          caption="../report/published_elbow_flexion.rst", category="Kinematics",
                          subcategory="published angles"),
        params:
            report=config["report"],
        log:
            f"logs/{STUDY}/report/published_elbow_flexion.log",
        benchmark:
            f"benchmarks/out/{STUDY}/report/published_elbow_flexion.tsv"
        conda:
            ENV
        resources:
            mem_mb=500,
            runtime=5,
        script:
            "../scripts/plot_published_comparison.py"
