# Recordings: the synthetic study generates its trials; the real-data study reads them under data_root.
SYNTHETIC_TRIALS = list(vocab.CALIBRATION_TRIALS) + TASKS


if SOURCE == "synthetic":

    rule synthetic_recording:
        input:
            MODEL_RESOURCES,
            markerset_file(config["recordings"]["synthetic"]["markerset"]),
        output:
            trc=f"{REC}/{{trial}}.trc",
            truth_mot=f"{REC}/{{trial}}_truth.mot",
            truth_csv=f"{REC}/{{trial}}_truth.csv",
            record=f"{REC}/{{trial}}_generation.json",
        params:
            subject=config["subject"],
            synthetic=dict(config["recordings"]["synthetic"],
                           markerset=markerset_ref(config["recordings"]["synthetic"]["markerset"])),
        wildcard_constraints:
            trial=vocab.wildcard(SYNTHETIC_TRIALS),
        log:
            f"logs/{STUDY}/recordings/{{trial}}.log",
        benchmark:
            f"benchmarks/out/{STUDY}/recordings/{{trial}}.tsv"
        conda:
            ENV
        resources:
            mem_mb=1000,
            runtime=5,
        script:
            "../scripts/synthetic_recording.py"
