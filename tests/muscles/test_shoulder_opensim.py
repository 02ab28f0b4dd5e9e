"""The committed shoulder-muscle reference against a fresh OpenSim run on MoBL-ARMS (needs ../shared)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from exomuscle.core.resources import resource
from exomuscle.muscles.shoulder.definition import MOMENT_COORDINATES, MUSCLES
from exomuscle.muscles.shoulder.reference import MODEL_FILE, read_reference, sha256

REPO = Path(__file__).resolve().parents[2]
N_POSES = 8

# Runs in a fresh interpreter: OpenSim bundles its own libcasadi, which cannot share a process with the pip
# casadi that conftest.py has already loaded (see exomuscle.muscles.reference).
SNIPPET = """
import json, sys
import numpy as np, pandas as pd
from exomuscle.muscles.shoulder.definition import MUSCLES, reference_model
from exomuscle.muscles.shoulder.pose_map import MoblPoser
from exomuscle.muscles.shoulder.reference import at_pose
osim_path, poses_csv, picks = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
model = reference_model()
poser = MoblPoser(osim_path, model)
poses = pd.read_csv(poses_csv).set_index("pose").loc[picks]
out = []
for pose, row in poses.iterrows():
    q = row[model.coordinate_names].to_numpy(float)
    matched, lengths, straight, arms, _ = at_pose(poser, q, None)
    poser.match(q, matched.mobl)
    pq = poser.mobl.getMuscles().get("PQ").computeMomentArm(poser.state, poser.coords.get("pro_sup"))
    out.append({"pose": int(pose), "lengths": lengths.tolist(), "straight": straight.tolist(),
                "arms": arms.tolist(), "residual_deg": matched.residual_deg,
                "origin_residual_m": matched.origin_residual_m, "pq_compute_moment_arm": pq})
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def mobl_file() -> Path:
    path = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", REPO.parent / "shared")) / "holzbaur" / MODEL_FILE
    if not path.is_file():
        pytest.skip(f"MoBL-ARMS model not found: {path}")
    return path


@pytest.mark.slow
@pytest.mark.shared
def test_fresh_opensim_run_matches_committed_reference(mobl_file):
    prov = json.loads(resource("shoulder", "reference.provenance.json").read_text())
    assert sha256(mobl_file) == prov["source"]["sha256"]
    poses, reference = read_reference(resource("shoulder"))
    tasks = poses[poses["set"] == "task"]
    picks = [int(p) for p in tasks["pose"].iloc[np.linspace(0, len(tasks) - 1, N_POSES).astype(int)]]
    run = subprocess.run([sys.executable, "-c", SNIPPET, str(mobl_file), str(resource("shoulder", "poses.csv")),
                          json.dumps(picks)], check=True, capture_output=True, text=True, timeout=300,
                         env={**os.environ, "PYTHONPATH": str(REPO / "workflow")})
    fresh = json.loads(run.stdout.strip().splitlines()[-1])
    ref = reference.set_index(["pose", "muscle"])
    for item in fresh:
        assert max(item["residual_deg"].values()) < 1e-6
        assert max(item["origin_residual_m"].values()) < 1e-6
        committed = ref.xs(item["pose"], level="pose").loc[list(MUSCLES)]
        lengths = np.array(item["lengths"])
        finite = np.isfinite(committed["length_m"].to_numpy())
        assert np.allclose(lengths[finite], committed["length_m"].to_numpy()[finite], atol=1e-9, rtol=0)
        assert np.allclose(item["straight"], committed["straight_length_m"], atol=1e-9, rtol=0)
        arms = pd.DataFrame(item["arms"], index=list(MUSCLES), columns=list(MOMENT_COORDINATES))
        committed_arms = committed.filter(like="moment_arm_").to_numpy()
        ok = np.isfinite(committed_arms)
        assert np.allclose(arms.to_numpy()[ok], committed_arms[ok], atol=1e-7, rtol=0)
        # where the map is the identity (pro_sup) and the path has no moving point, the central difference
        # is OpenSim's own computeMomentArm, to its wrapping tolerance
        assert arms.loc["PQ", "pro_sup"] == pytest.approx(item["pq_compute_moment_arm"], abs=1e-5)
