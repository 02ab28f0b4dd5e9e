"""Rule emg_compare: every solve's group forces against the EMG envelopes (comparison.csv, cocontraction.csv,
comparison.md)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.emg.stage import compare  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
solves = [{"cost": c, "hand_load_kg": m, "folder": f} for (c, m), f in zip(p.solved, i.solves)]
compare(solves, i.envelopes, i.peaks, dict(zip(p.loads, i.torques)), dict(p.comparison), o.comparison,
        o.cocontraction, o.summary, p.study)
