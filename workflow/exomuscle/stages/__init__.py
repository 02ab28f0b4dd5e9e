"""Stage entry points: what each Snakemake rule does, callable from tests without Snakemake."""
