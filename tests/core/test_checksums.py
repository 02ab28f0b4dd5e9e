"""Hashes of the numeric artifacts: timings left out, everything else as written."""
import json

import pytest
from exomuscle.core import checksums


@pytest.mark.parametrize("name", ["wall_s", "ipopt_wall_s", "solve_wall_s", "bound_search_wall_s", "build_s",
                                  "elapsed_s", "t_wall_total"])
def test_timings_are_recognised(name):
    assert checksums.is_timing(name)


@pytest.mark.parametrize("name", ["time", "rmse_traj_mm", "iter", "n_solves", "time_start", "walls", "p_T"])
def test_numbers_are_not_timings(name):
    assert not checksums.is_timing(name)


def test_two_runs_differing_only_in_their_timings_hash_alike(tmp_path):
    runs = []
    for k, wall in enumerate((0.52, 1.7)):
        root = tmp_path / f"run{k}"
        (root / "ocp").mkdir(parents=True)
        (root / "ocp" / "responses.csv").write_text(f"point_id,iter,wall_s,rmse_traj_mm\n0,14,{wall},0.2073\n")
        (root / "ocp" / "stats.json").write_text(json.dumps({"iter": 14, "wall_s": wall, "build_s": 3 * wall,
                                                              "objective": {"T": 1.5, "elapsed_s": wall}}))
        (root / "ga" / "state").mkdir(parents=True)
        (root / "ga" / "state" / "checkpoint.json").write_text(json.dumps({"written_at": wall}))
        runs.append(checksums.checksums(root))
    assert runs[0] == runs[1] and set(runs[0]) == {"ocp/responses.csv", "ocp/stats.json"}


def test_a_changed_number_changes_the_hash(tmp_path):
    (tmp_path / "a.csv").write_text("iter,wall_s\n14,0.5\n")
    before = checksums.checksums(tmp_path)
    (tmp_path / "a.csv").write_text("iter,wall_s\n15,0.5\n")
    (tmp_path / "b.json").write_text("{}")
    assert checksums.differences(before, checksums.checksums(tmp_path)) == ["a.csv", "b.json"]


def test_the_command_line_writes_one_line_per_artifact(tmp_path, capsys):
    (tmp_path / "x.csv").write_text("a,wall_s\n1,2\n")
    assert checksums.main([str(tmp_path)]) == 0
    digest, path = capsys.readouterr().out.split()
    assert path == "x.csv" and digest == checksums.checksums(tmp_path)["x.csv"] and len(digest) == 64
