"""Rule emg_envelopes: each group's EMG envelope at the identified kinematics' times."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.emg.stage import write_envelopes  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
write_envelopes(i.recording, dict(p.channels), i.q_raw, dict(p.envelope), o.envelopes, o.peaks)
