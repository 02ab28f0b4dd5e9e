"""The Moco cross-check end to end on a tiny config (snakemake moco): MocoInverse in its own interpreter on the
tiny study's E.FE, our AMM-Cr solve at the study's weights, and the comparison table; in rule all unless
moco.enabled is false, and a change of its tolerance reruns MocoInverse and the table only."""
import importlib.util
from pathlib import Path

import pandas as pd
import pytest
import yaml
from exomuscle.muscles.definition import MUSCLES
from workflow_copy import copy_workflow, job_counts, snakemake

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(importlib.util.find_spec("opensim") is None, reason="needs opensim 4.6 (Moco)")]
TINY = {"study": "tinymoco", "tasks": ["efe"], "ocp": {"n_intervals": 8},
        "forces": {"weights": "study", "variants": ["amm-cr"]}, "moco": {"mesh_intervals": 8}}


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    work = copy_workflow(tmp_path_factory.mktemp("workflow_moco"))
    (work / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    snakemake(work, "moco", "--configfile", "tiny.yaml")
    return work


def test_the_table_compares_every_muscle_and_both_solvers(run):
    table = pd.read_csv(run / "results" / "tasks" / "tinymoco" / "moco_comparison.csv")
    rows = table.set_index(["section", "item", "quantity"])
    for m in MUSCLES:
        assert 0 <= rows.loc[("muscle", m, "rms_difference_over_fmax"), "value"] < 100
    assert rows.loc[("solver", "status", "value"), "moco"] == "Solve_Succeeded"
    assert rows.loc[("solver", "grid", "value"), "moco"].startswith("8 intervals Hermite-Simpson, 17 points")
    share = float(rows.loc[("elbow_flexion", "residual", "share_at_peak"), "moco"])
    assert abs(share) < 5  # the elbow reserve at 1 N·m leaves the torque to the muscles
    assert (run / "results" / "moco" / "tinymoco" / "efe" / "solution.sto").exists()


def test_in_rule_all_unless_disabled_and_exact_reruns(run):
    assert job_counts(snakemake(run, "-n", "--configfile", "tiny.yaml", "--forceall"))["moco_inverse"] == 1
    (run / "off.yaml").write_text(yaml.safe_dump({"moco": {"enabled": False}}))
    assert "moco_inverse" not in job_counts(snakemake(run, "-n", "--configfile", "tiny.yaml", "off.yaml",
                                                      "--forceall"))
    (run / "override.yaml").write_text(yaml.safe_dump({"moco": {"convergence_tolerance": 1e-4}}))
    planned = job_counts(snakemake(run, "moco", "-n", "--configfile", "tiny.yaml", "override.yaml"))
    assert planned == {"moco_inverse": 1, "moco_comparison": 1, "moco": 1}
