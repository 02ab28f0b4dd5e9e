"""Rule exo_misalignment_figure: C, the muscle forces, co-contraction, spurious torques and brace forces against
the offset."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
import pandas as pd  # noqa: E402

from exomuscle.exo.misalignment.figure import misalignment_figure  # noqa: E402

i = snakemake.input
misalignment_figure(pd.read_csv(i.table), pd.read_csv(i.thesis, comment="#"), snakemake.output.figure,
                    snakemake.params.report["dpi"])
