"""Rule exo_osim: the subject wearing the customised device, as an OpenSim .osim file."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.exo.device.definition import Device  # noqa: E402
from exomuscle.export.osim_device import write_osim_with_device  # noqa: E402
from exomuscle.model.definition import Model  # noqa: E402

i, p = snakemake.input, snakemake.params
# Gravity along -y of the thorax frame, as rule export_osim writes the subject alone.
write_osim_with_device(Model.from_json(i.model), Device.from_json(i.device), snakemake.output.osim,
                       variant=p.variant, gravity=(0.0, -p.gravity_m_s2, 0.0))
