"""Rule export_osim: the calibrated subject model as an OpenSim .osim file."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.export.osim import write_osim  # noqa: E402

p = snakemake.params
# Gravity along -y of the thorax frame, the model's ground: the default study's thorax is upright (the real-data
# solves rotate gravity with the thorax pose at every frame, which a static model cannot hold).
write_osim(snakemake.input.model, snakemake.output.osim, variant=p.variant, gravity=(0.0, -p.gravity_m_s2, 0.0))
