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


# --- the reproduction summary: the report's landing page, summary.md and summary.csv (common.smk: what it reads)
rule reproduction_summary:
    localrule: True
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
