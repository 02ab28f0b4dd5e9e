"""Checkpoint rsm_fit: fit, desirability optimum and the update rule of one iteration (decision.json)."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.rsm.stage import fit_iteration  # noqa: E402

from exomuscle.rsm.contracts import Decision  # noqa: E402

i, o, w = snakemake.input, snakemake.output, snakemake.wildcards
earlier = [Decision.read(path) for path in i.get("earlier", [])]
fit_iteration(i.design, i.responses, i.space, w.variant, int(w.i), snakemake.params.rsm, o.fit, o.decision,
              reused_csv=i.get("reused"), earlier_spaces=[dict(d.space) for d in earlier],
              previous=earlier[-1] if earlier else None)
