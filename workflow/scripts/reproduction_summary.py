"""Rule reproduction_summary: the study's tables beside ours (summary.csv, summary.md, the report's landing page)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.summary.stage import write_summary  # noqa: E402

p, o = snakemake.params, snakemake.output
write_summary(p.study, dict(p.sources), p.muscles_variant, list(p.costs), list(p.figures), o.csv, o.markdown, o.landing,
              snakemake.input.reasons)
