"""Rule holzbaur_reference: reference L(θ), d(θ) from OpenSim, or the committed copy when the models are absent."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
import logging  # noqa: E402
from pathlib import Path  # noqa: E402

from exomuscle.muscles.reference import copy_committed, reference_curves, write_reference  # noqa: E402

i, o = snakemake.input, snakemake.output
if hasattr(i, "models"):
    logging.getLogger("exomuscle.muscles.reference").info("running OpenSim on %s", ", ".join(i.models))
    curves, provenance = reference_curves(Path(i.models[0]).parent)
    write_reference(curves, provenance, o.curves, o.provenance)
else:
    logging.getLogger("exomuscle.muscles.reference").info("no reference models under %s/holzbaur", snakemake.params.data_root)
    copy_committed(i.committed_curves, i.committed_provenance, o.curves, o.provenance)
