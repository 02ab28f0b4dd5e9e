"""Path safety of the workflow, by dry runs in a copy: a study name that would leave results/ (../ or an absolute
path) is refused before any job is planned and nothing is written, and every file a planned job writes stays
inside the working directory: artifacts under results/, Snakemake's logs under logs/ and job benchmarks under
benchmarks/out/, whatever data_root says (data_root is only read)."""
import os
import re
import subprocess
from pathlib import Path

import pytest
import yaml
from workflow_copy import REPO, SNAKEMAKE, copy_workflow, local_env
from workflow_copy import snakemake as _snakemake

pytestmark = pytest.mark.slow
OUTPUT_ROOTS = ("results/", "logs/", "benchmarks/out/")
SHARED = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", REPO.parent / "shared"))


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """A copy of the workflow in <tmp>/project, so that <tmp> shows anything written beside it."""
    project = tmp_path_factory.mktemp("paths") / "project"
    project.mkdir()
    copy_workflow(project)
    return project


def _files(tree: Path) -> set[str]:
    return {str(p.relative_to(tree)) for p in tree.rglob("*") if ".snakemake" not in p.parts}


def _written_paths(dry_run: str) -> list[str]:
    """Every output, log and benchmark path of the jobs a dry run lists."""
    paths = []
    for line in dry_run.splitlines():
        match = re.match(r"\s+(output|log|benchmark): (.*)", line)
        if match:
            paths += [p.strip() for p in match.group(2).split(",") if p.strip()]
    return paths


@pytest.mark.parametrize("study", ["../evil", "/tmp/evil", "a/../../evil"])
def test_a_study_name_leaving_results_is_refused_and_nothing_is_written(work, study):
    before, outside_before = _files(work), _files(work.parent)
    proc = subprocess.run([*SNAKEMAKE, "--cores", "1", "-n", "--config", f"study={study}"], cwd=work,
                          capture_output=True, text=True, env=local_env())
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert f"study: {study!r} is not allowed (letters, digits, _ and - only, no spaces or dots)" in output
    assert "Job stats" not in output  # refused before any job is planned
    assert _files(work) == before and not (work / "results").exists()
    assert _files(work.parent) == outside_before
    assert not Path("/tmp/evil").exists() and not (work.parent / "evil").exists()


def test_every_planned_output_of_the_default_study_stays_in_the_project(work):
    out = _snakemake(work, "-n")
    paths = _written_paths(out)
    assert len(paths) > 100  # the whole default target, as far as the checkpoints let a dry run see
    _assert_inside(work, paths)
    assert any(p.startswith("results/ocp/synthetic/") for p in paths)


@pytest.mark.skipif(not (SHARED / "motion").is_dir(), reason=f"the shared recordings are not at {SHARED}")
def test_a_data_root_outside_the_project_is_read_not_written(work):
    # data_root names where recordings are read (../shared by default, here an absolute path outside the copy):
    # the outputs of the real-data study still all stay under the project's results/, logs/ and benchmarks/out/.
    (work / "root.yaml").write_text(yaml.safe_dump({"data_root": str(SHARED)}))
    out = _snakemake(work, "-n", "--configfile", "config/public_data.yaml", "root.yaml")
    paths = _written_paths(out)
    assert any(p.startswith("results/kinematics/public/") for p in paths), paths[:5]
    _assert_inside(work, paths)
    assert not any(str(SHARED) in p for p in paths)


def _assert_inside(work: Path, paths: list[str]) -> None:
    escaping = [p for p in paths if Path(p).is_absolute() or ".." in Path(p).parts
                or not (work / p).resolve().is_relative_to(work.resolve())
                or not p.startswith(OUTPUT_ROOTS)]
    assert not escaping, f"{len(escaping)} planned files outside {OUTPUT_ROOTS}: {escaping[:10]}"
