"""Rule emg_load_model: the subject's model holding one hand load at the grip point."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.emg.stage import loaded_model  # noqa: E402

loaded_model(snakemake.input.model, float(snakemake.wildcards.load), snakemake.params.grip_markers,
             snakemake.output.model)
