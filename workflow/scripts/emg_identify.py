"""Rule emg_identify: q(t) of the EMG recording's window with its subject's calibrated model."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.kinematics.stage import identify_trial  # noqa: E402

o = snakemake.output
identify_trial(snakemake.params.trial, snakemake.input.model, snakemake.params.ik, o.q_raw, o.residuals, o.thorax,
               o.gaps, label="emg")
