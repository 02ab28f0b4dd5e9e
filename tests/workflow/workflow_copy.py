"""What the workflow tests share: a copy of the workflow to run in, Snakemake run in it, and the jobs a dry run
plans."""
import atexit
import functools
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


@functools.cache
def local_env() -> dict[str, str]:
    """The environment of a Snakemake run on this machine, without SLURM's 10 s probe. Where SLURM's client tools
    are installed (sinfo on PATH: the local cluster's start installs them), the SLURM executor plugin runs
    `scontrol show config` as Snakemake loads its plugins, whatever the executor, and with no controller answering
    it waits for its 10 s timeout (9.0 s measured). A local run uses no SLURM, so a `scontrol` that fails at once
    goes first on PATH and the plugin takes its default (no MinJobAge). The cluster tests keep the real tools."""
    shim = Path(tempfile.mkdtemp(prefix="exomuscle-no-scontrol-"))
    atexit.register(shutil.rmtree, shim, True)
    (shim / "scontrol").write_text("#!/bin/sh\nexit 1\n")
    (shim / "scontrol").chmod(0o755)
    return {**os.environ, "PATH": f"{shim}{os.pathsep}{os.environ.get('PATH', '')}"}


def copy_workflow(work: Path) -> Path:
    """The Snakefile, rules, scripts, config, resources and envs copied into `work` (results stay there)."""
    for item in ("Snakefile", "workflow", "config", "resources", "envs"):
        src = REPO / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, work / item)
    return work


def clone_run(source: Path, work: Path) -> Path:
    """A copy of a run's folder with its files' times and Snakemake's metadata, so nothing done is redone."""
    shutil.copytree(source, work, symlinks=True)
    return work


def snakemake(workdir: Path, *args: str) -> str:
    """Snakemake on 2 cores in `workdir`; its output, or an AssertionError with the end of it."""
    proc = subprocess.run([*SNAKEMAKE, "--cores", "2", *args], cwd=workdir, capture_output=True, text=True,
                          env=local_env())
    if proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc.stdout + proc.stderr


def job_counts(output: str) -> dict[str, int]:
    """rule -> number of jobs, from a dry run's job stats (empty when nothing is to be done)."""
    stats = re.search(r"Job stats:\n(.*?)\ntotal", output, re.S)
    rows = [line.split() for line in stats.group(1).splitlines()[2:]] if stats else []
    return {r[0]: int(r[1]) for r in rows if len(r) == 2}


def planned(workdir: Path, target: str, override: dict, configs: tuple[str, ...] = ("tiny.yaml",)) -> dict[str, int]:
    """Jobs a dry run of `target` plans (rule -> count) with `override` merged over the config files `configs`."""
    import yaml

    (workdir / "override.yaml").write_text(yaml.safe_dump(override))
    return job_counts(snakemake(workdir, target, "-n", "--configfile", *configs, "override.yaml"))


def run_tiny(work: Path, config: dict, target: str) -> Path:
    """A copy of the workflow in `work`, `config` written as tiny.yaml, and `target` run on it."""
    import yaml

    copy_workflow(work)
    (work / "tiny.yaml").write_text(yaml.safe_dump(config))
    snakemake(work, target, "--configfile", "tiny.yaml")
    return work


# ES with Crowninshield's cost at the study's weights, the device customised on 3 frames; the sweep moves the elbow
# axis 20 mm and 10°
EXO_TINY = {"study": "tinyexoval", "tasks": ["es"], "ocp": {"n_intervals": 6}, "moco": {"enabled": False},
            "forces": {"weights": "study", "variants": ["amm-cr"]},
            "exo": {"tasks": ["es"], "customisation": {"frames_per_task": 3}, "figure": {"frames_per_task": 2},
                    "validation": {"enabled": True, "costs": ["cr"], "codegen": False},
                    "misalignment": {"groups": ["elbow"], "translation_mm": [0, 20], "rotation_deg": [0, 10],
                                     "codegen": False}}}


def sweep_checksums(work: Path) -> dict[str, str]:
    """The hashes of the misalignment sweep's CSV and JSON files of a run (exomuscle.core.checksums)."""
    from exomuscle.core.checksums import checksums

    return {path: digest for path, digest in checksums(work / "results").items() if "misalignment" in path}
