# The weight-selection methods side by side (the question of the study's 4.1.2): the study's response-surface
# calibration, the calibration over weight ratios, the NSGA-II search, and the study's printed results.
rule weights_comparison:
    localrule: True
    input:
        unpack(weights_comparison_inputs),
    output:
        comparison=f"{WEIGHTS_DIR}/comparison.csv",
        plane=report(f"{FIG}/weights/objective_plane.png", caption="../report/weights_objective_plane.rst",
                     category="Weight selection"),
        convergence=report(f"{FIG}/weights/ga_convergence.png", caption="../report/weights_ga_convergence.rst",
                           category="Weight selection"),
    params:
        methods={p: RSM_METHODS[p] for p in config["rsm"]["parametrisation"]},
        report=config["report"],
    log:
        f"logs/{STUDY}/weights/comparison.log",
    benchmark:
        f"benchmarks/out/{STUDY}/weights/comparison.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/weights_comparison.py"

