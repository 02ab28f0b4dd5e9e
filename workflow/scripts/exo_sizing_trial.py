"""Rule exo_sizing_trial: one trial of the dynamic sizing (Table 5.1) on every exo task."""
import os

os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.inputs import task_inputs  # noqa: E402
from exomuscle.exo.sizing.stage import run_trial  # noqa: E402

p = snakemake.params
run_trial(snakemake.wildcards.trial, task_inputs(snakemake.input, p.tasks), snakemake.input.device,
          snakemake.input.get("basis"), p.sizing, p.lab_up_axis, p.gravity, snakemake.output.record)
