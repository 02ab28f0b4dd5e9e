"""Rule synthetic_recording: one synthetic trial (markers + truth)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.recordings.stage import write_synthetic_trial  # noqa: E402

write_synthetic_trial(snakemake.wildcards.trial, snakemake.params.subject, snakemake.params.synthetic,
                      snakemake.output.trc, snakemake.output.truth_mot, snakemake.output.truth_csv,
                      snakemake.output.record)
