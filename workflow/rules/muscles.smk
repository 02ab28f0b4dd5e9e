# Muscle-path validation: the via-point muscles of every variant against the Holzbaur reference curves,
# on the calibrated model of the study's E.FE subject (Tables 3.2-3.3, Figures 3.5-3.6).


rule muscle_validation:
    input:
        model=f"{KIN}/calibration/{validation_subject()}/model.json",
        reference=f"{MUSCLE_REF}/reference_curves.csv",
        provenance=f"{MUSCLE_REF}/reference_curves.provenance.json",
        resources=MUSCLE_RESOURCES,
    output:
        validation=f"{MUS}/validation.csv",
        geometry=f"{MUS}/validation_unscaled.csv",
        curves=f"{MUS}/curves.csv",
        length_png=report(f"{MUS_FIG}/lengths.png", caption="../report/muscle_lengths.rst", category="Muscles"),
        moment_png=report(f"{MUS_FIG}/moment_arms.png", caption="../report/muscle_moment_arms.rst",
                          category="Muscles"),
    params:
        muscles=config["muscles"],
        report=config["report"],
    log:
        f"logs/{STUDY}/muscles/validation.log",
    benchmark:
        f"benchmarks/out/{STUDY}/muscles/validation.tsv"
    conda:
        ENV
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/muscle_validation.py"
