"""Rule exo_braces: the brace wrenches on the user along each exo task (motors off), customised device."""
import os

os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.customisation.stage import braces  # noqa: E402
from exomuscle.exo.inputs import task_inputs  # noqa: E402

p = snakemake.params
braces(snakemake.input.device, task_inputs(snakemake.input, p.tasks), p.lab_up_axis, p.gravity,
       snakemake.output.braces)
