"""Rule shoulder_muscle_validation: results/muscles/shoulder/validation.csv, curves and figures."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from pathlib import Path  # noqa: E402

from exomuscle.muscles.shoulder.stage import validate_shoulder_muscles  # noqa: E402

i, o = snakemake.input, snakemake.output
validate_shoulder_muscles(str(Path(i.resources[0]).parent), snakemake.params.report["dpi"], o.validation, o.curves,
                          o.length_png, o.moment_png, o.sweep_png)
