"""Rule plot_kinematics_task: angles, marker residuals and torques of one task."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.core.vocabulary import TASK_TITLES  # noqa: E402
from exomuscle.kinematics import figures  # noqa: E402
from exomuscle.recordings.stage import coordinate_names  # noqa: E402

i, o = snakemake.input, snakemake.output
task = snakemake.wildcards.task
title = TASK_TITLES.get(task, task)
dpi = snakemake.params.report["dpi"]
names = coordinate_names()
figures.joint_angles(i.kinematics, names, o.angles, title, dpi, truth_csv=i.truth or None)
figures.marker_residuals(i.residuals, o.residuals, title, dpi)
figures.joint_torques(i.torques, names, o.torques, title, dpi)
