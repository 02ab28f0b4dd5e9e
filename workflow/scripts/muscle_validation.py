"""Rule muscle_validation: results/muscles/<study>/validation.csv and the length / moment-arm figures."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.muscles.stage import validate_muscles  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
validate_muscles(i.model, i.reference, i.provenance, p.muscles, p.report["dpi"], o.validation, o.geometry, o.curves,
                 o.length_png, o.moment_png)
