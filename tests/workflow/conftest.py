"""Workflow runs shared between test files: the tiny exoskeleton validation, run once, and its misalignment sweep
on this machine, which the cluster's sweep (test_workflow_slurm.py) must reproduce file for file."""
from pathlib import Path

import pytest
from workflow_copy import EXO_TINY, clone_run, run_tiny, snakemake, sweep_checksums


@pytest.fixture(scope="session")
def exo_validated(tmp_path_factory) -> Path:
    """`snakemake exo_validation` on EXO_TINY: the folder the sweeps below start from, each in its own copy."""
    return run_tiny(tmp_path_factory.mktemp("exo_validated"), EXO_TINY, "exo_validation")


@pytest.fixture(scope="session")
def exo_swept(exo_validated, tmp_path_factory) -> tuple[Path, dict[str, str]]:
    """A copy of exo_validated with `snakemake exo_misalignment` run on this machine, and its sweep's hashes as
    they were then (the tests of the sweep go on to change that folder)."""
    work = clone_run(exo_validated, tmp_path_factory.mktemp("exo_swept") / "run")
    snakemake(work, "exo_misalignment", "--configfile", "tiny.yaml")
    return work, sweep_checksums(work)
