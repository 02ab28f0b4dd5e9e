"""Rules exo_validation_solve, exo_misalignment_solve, exo_misalignment_bushing_solve and
exo_misalignment_bushing_crossed: one functional task with one muscle cost and a device attached (the customised one,
or a sweep point's), by rigid braces (the device's kinematics prescribed or coupled: exo.validation.device_kinematics)
or, when the rule gives `bushing` (exo.bushing), compliant ones; with `starts`,
the best of one compliant solve from each of those solutions (cross-starts). With `design` (exo.validation.motor_torques
designed) the motors play the task's designed torques."""
import os
from pathlib import Path

os.environ["OMP_NUM_THREADS"] = os.environ["OPENBLAS_NUM_THREADS"] = str(snakemake.threads)

from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.core.vocabulary import variant_of  # noqa: E402
from exomuscle.exo.device.compliant import Bushing  # noqa: E402
from exomuscle.exo.device.definition import Device  # noqa: E402
from exomuscle.exo.validation.solve import SOLUTION, solve_validation, with_motors  # noqa: E402
from exomuscle.tasks import weights as task_weights  # noqa: E402

i, p, w = snakemake.input, snakemake.params, snakemake.wildcards
variant = variant_of("amm", w.cost)
weights, source = task_weights.resolve(p.weights, variant,
                                       study_weights={variant: p.study_weights} if p.study_weights else None,
                                       optimal_weights_csv=i.get("optimal_weights"),
                                       ratio_final_json=i.get("ratio_final"))
device = with_motors(Device.from_json(i.device), p.motors)
inputs = {k: i[k] for k in ("kinematics", "torques", "thorax", "model")}
solve_validation(inputs, device, w.task, w.cost, p.solver, p.muscles, p.lab_up_axis, p.gravity, weights, source,
                 p.motor_weight, snakemake.output.solve, p.codegen,
                 Bushing.from_config(p.bushing) if hasattr(p, "bushing") else None,
                 starts={label: Path(folder) / SOLUTION for label, folder in zip(p.start_labels, i.starts)}
                 if hasattr(p, "start_labels") else None, kinematics=p.device_kinematics, designed=i.get("design"))
