"""Rule emg_figure: one cost's group forces at every hand load against the EMG envelopes."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.emg.figures import cost_figure  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
cost_figure(snakemake.wildcards.cost, i.envelopes, i.comparison, dict(zip(map(float, p.loads), i.solves)),
            dict(p.onoff), o.figure, p.report["dpi"])
