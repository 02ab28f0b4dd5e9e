"""Rule published_comparison: our angles against the ones the data authors published, per task and coordinate pair."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.kinematics.published_angles import compare_tasks  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
compare_tasks(list(p.published), list(i.kinematics), list(i.models), p.trials, p.published, list(i.published),
              o.comparison, o.aligned)
