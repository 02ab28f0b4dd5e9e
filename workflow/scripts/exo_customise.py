"""Rule exo_customise: the geometric customisation (Eq. 5.1-5.3) over the exo tasks, checked on every frame."""
import os

os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.customisation.stage import customise  # noqa: E402
from exomuscle.exo.inputs import task_inputs  # noqa: E402

p = snakemake.params
customise(task_inputs(snakemake.input, p.exo["tasks"]), p.exo, p.lab_up_axis, p.gravity, dict(snakemake.output))
