"""Rule exo_figure: the customised device on the arm at a few frames of each exo task."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.customisation.stage import figure  # noqa: E402
from exomuscle.exo.inputs import task_inputs  # noqa: E402

p = snakemake.params
figure(snakemake.input.device, task_inputs(snakemake.input, p.tasks), p.lab_up_axis, p.gravity,
       p.figure["frames_per_task"], snakemake.output.figure)
