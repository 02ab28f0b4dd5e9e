"""Rule exo_misaligned_device: the customised device with one sweep point's axes moved, checked along each task."""
import os

os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.inputs import load_tasks, task_inputs  # noqa: E402
from exomuscle.exo.misalignment.sweep import point_named, write_misaligned_device  # noqa: E402

i, p, w = snakemake.input, snakemake.params, snakemake.wildcards
model, data = load_tasks(task_inputs(i, p.tasks), p.lab_up_axis, p.gravity)
write_misaligned_device(i.device, {t: (model, d) for t, d in data.items()}, point_named(w.axis, w.offset), p.axis,
                        snakemake.output.device, snakemake.output.assembly)
