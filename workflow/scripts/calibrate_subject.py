"""Rule calibrate_subject: the subject's scaled model from its static (and functional) trial."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.kinematics.stage import calibrate_subject  # noqa: E402

p = snakemake.params
calibrate_subject(p.trials["static"], p.trials["functional"], p.subject, p.subject["markerset"], p.calibration,
                  p.max_gap_frames, snakemake.output.model, snakemake.output.report, snakemake.output.functional)
