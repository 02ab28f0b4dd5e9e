# Figures for the HTML report (snakemake --report): every figure carries a caption in workflow/report/.

rule plot_kinematics_task:
    input:
        kinematics=f"{KIN}/{{task}}/kinematics.csv",
        residuals=f"{KIN}/{{task}}/marker_residuals.csv",
        torques=f"{KIN}/{{task}}/torques.csv",
        truth=lambda w: truth_csv(w.task) or [],
    output:
        angles=report(f"{FIG}/kinematics/{{task}}_angles.png", caption="../report/angles.rst",
                      category="Kinematics", subcategory="{task}"),
        residuals=report(f"{FIG}/kinematics/{{task}}_residuals.png", caption="../report/residuals.rst",
                         category="Kinematics", subcategory="{task}"),
        torques=report(f"{FIG}/kinematics/{{task}}_torques.png", caption="../report/torques.rst",
                       category="Inverse dynamics", subcategory="{task}"),
    params:
        report=config["report"],
    wildcard_constraints:
        task=vocab.wildcard(TASKS),
    log:
        f"logs/{STUDY}/report/kinematics_{{task}}.log",
    benchmark:
        f"benchmarks/out/{STUDY}/report/kinematics_{{task}}.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_kinematics_task.py"


rule plot_kinematics_summary:
    input:
        summary=f"{KIN}/summary.csv",
    output:
        figure=report(f"{FIG}/kinematics/summary.png", caption="../report/kinematics_summary.rst",
                      category="Kinematics"),
    params:
        report=config["report"],
    log:
        f"logs/{STUDY}/report/kinematics_summary.log",
    benchmark:
        f"benchmarks/out/{STUDY}/report/kinematics_summary.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/plot_kinematics_summary.py"


# --- the reproduction summary: the report's landing page, summary.md and summary.csv ----------------------
REPORT_DIR = f"results/report/{STUDY}"
# The study's figure each of ours stands beside (tasks: E.FE's is 4.10, ES/ZC/AR 4.12-4.14; 4.11 the wrist paths).
TASK_FIGURES = {"efe": "Figure 4.10", "es": "Figure 4.12", "zc": "Figure 4.13", "ar": "Figure 4.14"}
VALIDATION_FIGURES = {"es": "Figure 5.5", "zc": "Figure 5.6", "ar": "Figure 5.7"}


def summary_sources():
    """The comparison artifacts of the stages this run has (name -> path; exomuscle.summary.stage.COLLECTORS)."""
    s = {"muscles": f"{MUS}/validation.csv", "study_weights": f"{OCP_DIR}/study_weights_vs_thesis.csv",
         "calibration": f"{RSM}/calibration_vs_thesis.csv", "weights": f"{WEIGHTS_DIR}/comparison.csv"}
    if config["ga"]["enabled"]:
        s["ga_pareto"] = f"{GA}/pareto_vs_thesis.csv"
    if FORCES["enabled"]:
        s["tasks"] = f"{TASKS_DIR}/summary.csv"
    if exo_in_all():
        s["exo_fit"] = f"{EXO_DIR}/loop_closure.csv"
    if exo_validation_in_all():
        s["exo_validation"] = f"{EXO_DIR}/validation.csv"
    return s


def summary_figures():
    """[{chapter, path, study_counterpart, caption}]: the report's figures of this run, in the study's order."""
    f = [(3, f"{FIG}/kinematics/summary.png", "", "kinematics_summary"),
         (3, f"{MUS_FIG}/lengths.png", "Figure 3.5", "muscle_lengths"),
         (3, f"{MUS_FIG}/moment_arms.png", "Figure 3.6", "muscle_moment_arms"),
         (4, f"{FIG}/ocp/study_weights_wrist_path.png", "Figure 4.6", "ocp_wrist_path"),
         (4, f"{FIG}/ocp/study_weights_elbow_torque_forces.png", "Figure 4.10", "ocp_forces"),
         (4, f"{FIG}/weights/objective_plane.png", "Table 4.5", "weights_objective_plane"),
         (4, f"{FIG}/weights/ga_convergence.png", "", "weights_ga_convergence")]
    if FORCES["enabled"]:
        for t in TASKS:
            f += [(4, f"{FIG}/tasks/{t}_elbow_torque_forces.png", TASK_FIGURES.get(t, ""), "tasks_forces"),
                  (4, f"{FIG}/tasks/{t}_wrist_path.png", "Figure 4.11" if t != "efe" else "Figure 4.6",
                   "tasks_wrist_path")]
    if exo_in_all():
        f.append((5, f"{EXO_DIR}/device_on_arm.png", "Figure 5.4", "exo_device_on_arm"))
    if exo_validation_in_all():
        f += [(5, f"{FIG}/exo/validation_{t}.png", VALIDATION_FIGURES.get(t, ""), "exo_validation")
              for t in EXO["tasks"]]
    return [{"chapter": c, "path": p, "study_counterpart": s, "caption": f"workflow/report/{r}.rst"}
            for c, p, s, r in f]


rule reproduction_summary:
    input:
        unpack(lambda w: summary_sources()),
        figures=[f["path"] for f in summary_figures()],
        captions=sorted({f["caption"] for f in summary_figures()}),
        reasons="resources/report/differences.csv",
    output:
        csv=f"{REPORT_DIR}/summary.csv",
        markdown=f"{REPORT_DIR}/summary.md",
        landing=f"{REPORT_DIR}/landing.rst",
    params:
        study=STUDY,
        muscles_variant=config["muscles"]["variant"],
        costs=list(config["rsm"]["step2"]["costs"]),
        sources=summary_sources(),
        figures=summary_figures(),
    log:
        f"logs/{STUDY}/report/summary.log",
    benchmark:
        f"benchmarks/out/{STUDY}/report/summary.tsv"
    conda:
        ENV
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/reproduction_summary.py"
