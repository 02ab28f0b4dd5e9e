"""A study whose marker set is a lab's own file, named by path (relative to data_root, or absolute): a dry run in a
copy of the workflow plans the kinematics with that file as an input of the calibration (so editing it reruns it),
and every planned output stays under results/. The recordings are empty stand-ins: a dry run does not read them."""
import re
import shutil
from pathlib import Path

import pytest
import yaml
from workflow_copy import REPO, copy_workflow, job_counts, snakemake

pytestmark = pytest.mark.slow
TARGET = "results/kinematics/ownms/efe/torques.csv"


@pytest.fixture(scope="module")
def lab(tmp_path_factory) -> Path:
    """A lab's folder outside the project: its recordings and its marker set (a committed one's content, renamed)."""
    root = tmp_path_factory.mktemp("markerset") / "lab"
    (root / "markersets").mkdir(parents=True)
    shutil.copy(REPO / "resources" / "markersets" / "wu_bioptim.yaml", root / "markersets" / "our_arm.yaml")
    for name in ("static.c3d", "efe.c3d"):
        (root / name).write_bytes(b"")
    return root


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return copy_workflow(tmp_path_factory.mktemp("markerset_work"))


def _study(lab: Path, markerset: str) -> dict:
    return {"study": "ownms", "data_root": str(lab), "tasks": ["efe"],
            "kinematics": {"calibration": {"glenohumeral_centre": "model", "elbow_axis": "model"}},
            "recordings": {"source": "files", "lab_up_axis": "z", "files": {
                "subjects": {"S1": {"sex": "male", "mass_kg": 75.0, "height_m": 1.75, "markerset": markerset,
                                    "static": {"file": "static.c3d"}}},
                "tasks": {"efe": {"subject": "S1", "file": "efe.c3d", "window_s": [0.5, 3.0]}}}}}


def _dry_run(work: Path, study: dict) -> str:
    (work / "own.yaml").write_text(yaml.safe_dump(study))
    return snakemake(work, TARGET, "-n", "--configfile", "own.yaml")


def _job_lines(out: str, rule: str, field: str) -> list[str]:
    """The `field:` line of every job of `rule` in a dry run's listing."""
    return re.findall(rf"rule {rule}:\n(?:\s+\w+: .*\n)*?\s+{field}: (.*)\n", out)


@pytest.mark.parametrize("how", ["relative to data_root", "absolute"])
def test_a_marker_set_named_by_path_is_an_input_of_the_calibration(work, lab, how):
    own = lab / "markersets" / "our_arm.yaml"
    out = _dry_run(work, _study(lab, "markersets/our_arm.yaml" if how == "relative to data_root" else str(own)))
    assert job_counts(out) == {"calibrate_subject": 1, "inverse_kinematics": 1, "inverse_dynamics": 1}
    inputs = _job_lines(out, "calibrate_subject", "input")
    assert len(inputs) == 1
    assert str(own) in [p.strip() for p in inputs[0].split(",")]
    assert f"{lab / 'static.c3d'}" in inputs[0] and "resources/markersets" not in inputs[0]
    outputs = [p.strip() for rule in ("calibrate_subject", "inverse_kinematics", "inverse_dynamics")
               for line in _job_lines(out, rule, "output") for p in line.split(",")]
    assert outputs and all(p.startswith("results/kinematics/ownms/") and ".." not in p for p in outputs)
    assert not any(str(lab) in p for p in outputs)


def test_a_missing_marker_set_stops_the_run_before_any_job(work, lab):
    (work / "own.yaml").write_text(yaml.safe_dump(_study(lab, "markersets/their_arm.yaml")))
    with pytest.raises(AssertionError) as err:
        snakemake(work, TARGET, "-n", "--configfile", "own.yaml")
    text = str(err.value)
    assert (f"recordings.files.subjects.S1.markerset: {lab / 'markersets/their_arm.yaml'} "
            f"(markersets/their_arm.yaml relative to data_root {lab}) does not exist") in text
    assert "Job stats" not in text
