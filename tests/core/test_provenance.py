"""Provenance records: what a job's record holds, that identical jobs write identical bytes, that only a successful
job leaves one, and `exomuscle provenance` reading it back (finding it from an output, flagging a changed input)."""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import pytest
from exomuscle.cli.main import main as cli
from exomuscle.core import checksums, provenance

WORKFLOW = Path(__file__).resolve().parents[2] / "workflow"


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def job(tmp_path, monkeypatch) -> SimpleNamespace:
    """A finished fake job in tmp_path (the working directory): a source input, an input made by another job
    (with its own record), two outputs in one folder and a directory output in another."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "resources").mkdir()
    (tmp_path / "resources" / "table.csv").write_text("a,b\n1,2\n")
    upstream = SimpleNamespace(rule="make_model", wildcards=SimpleNamespace(subject="s01"), params=SimpleNamespace(),
                               input={}, output={"model": "results/kin/s01/model.json"}, log=["logs/m.log"])
    (tmp_path / "results" / "kin" / "s01").mkdir(parents=True)
    (tmp_path / "results" / "kin" / "s01" / "model.json").write_text('{"mass": 70}\n')
    provenance.write(upstream)
    out = tmp_path / "results" / "ocp" / "efe"
    (out / "batch_0").mkdir(parents=True)
    (out / "responses.csv").write_text("iter,rmse\n14,0.2\n")
    (out / "stats.json").write_text('{"iter": 14}\n')
    (out / "batch_0" / "states.csv").write_text("t,q\n0,1\n")
    (out / "batch_0" / "controls.csv").write_text("t,u\n0,2\n")
    return SimpleNamespace(
        rule="solve", wildcards=SimpleNamespace(task="efe", variant="amm-cr"),
        params=SimpleNamespace(ocp={"n_intervals": 8, "tolerance": 1e-8, "solver": {"name": "ipopt"}},
                               levels=(1, 2), bad=float("nan"), where=Path("x/y")),
        input={"table": "resources/table.csv", "model": ["results/kin/s01/model.json"]},
        output={"responses": "results/ocp/efe/responses.csv", "stats": "results/ocp/efe/stats.json",
                "batch": "results/ocp/efe/batch_0"},
        log=["logs/solve.log"])


def _record(path: Path) -> dict:
    return json.loads(path.read_text())


def test_the_record_holds_checksums_params_versions_and_relative_paths(job, tmp_path):
    written = provenance.write(job)
    assert written == [tmp_path / "results/ocp/efe/.provenance/responses.csv.json"]
    rec = _record(written[0])
    assert rec["rule"] == "solve" and rec["wildcards"] == {"task": "efe", "variant": "amm-cr"}
    assert rec["params"] == {"ocp": {"n_intervals": 8, "tolerance": 1e-8, "solver": {"name": "ipopt"}},
                             "levels": [1, 2], "bad": "nan", "where": "x/y"}
    inputs = {e["path"]: e for e in rec["inputs"]}
    assert list(inputs) == ["resources/table.csv", "results/kin/s01/model.json"]
    assert inputs["resources/table.csv"]["sha256"] == _sha(tmp_path / "resources/table.csv")
    assert inputs["resources/table.csv"]["name"] == "table" and inputs["resources/table.csv"]["kind"] == "file"
    outputs = {e["path"]: e for e in rec["outputs"]}
    assert outputs["results/ocp/efe/stats.json"]["sha256"] == _sha(tmp_path / "results/ocp/efe/stats.json")
    batch = tmp_path / "results/ocp/efe/batch_0"
    listing = "".join(f"{_sha(batch / n)}  {n}\n" for n in ("controls.csv", "states.csv"))
    assert outputs["results/ocp/efe/batch_0"] == {"path": "results/ocp/efe/batch_0", "name": "batch",
                                                  "kind": "directory",
                                                  "sha256": hashlib.sha256(listing.encode()).hexdigest()}
    assert set(rec["packages"]) >= {"python", "snakemake", "casadi", "numpy", "pandas", "scipy", "statsmodels",
                                    "pymoo", "matplotlib", "ezc3d", "exomuscle", "opensim"}
    assert rec["packages"]["numpy"] and rec["packages"]["python"] == ".".join(map(str, sys.version_info[:3]))
    assert rec["git"] == {"commit": None, "dirty": None}  # tmp_path is no git repository
    text = written[0].read_text()
    assert str(tmp_path) not in text and "/tmp" not in text and '"/' not in text


def test_snakemakes_timestamp_in_a_directory_output_leaves_its_digest(job, tmp_path):
    batch = tmp_path / "results/ocp/efe/batch_0"
    before = provenance.sha256(batch)
    (batch / ".snakemake_timestamp").write_text("")  # Snakemake adds it after the job, when the record is written
    assert provenance.sha256(batch) == before
    (batch / "states.csv").write_text("t,q\n0,1.5\n")
    assert provenance.sha256(batch) != before


def test_identical_jobs_write_identical_bytes(job):
    first = provenance.write(job)[0].read_bytes()
    assert provenance.write(job)[0].read_bytes() == first


def test_a_job_with_outputs_in_two_folders_gets_a_record_in_each(job, tmp_path):
    job.output["figure"] = "results/figures/efe/angles.png"
    (tmp_path / "results/figures/efe").mkdir(parents=True)
    (tmp_path / "results/figures/efe/angles.png").write_bytes(b"\x89PNG")
    written = provenance.write(job)
    assert [p.relative_to(tmp_path).as_posix() for p in written] == [
        "results/ocp/efe/.provenance/responses.csv.json", "results/figures/efe/.provenance/angles.png.json"]
    assert written[0].read_bytes() == written[1].read_bytes()


def test_jobs_sharing_a_folder_never_share_a_record():
    one = SimpleNamespace(output=["results/d/batch_1", "results/d/batch_1.log.csv"])
    two = SimpleNamespace(output=["results/d/batch_12"])
    paths = provenance.record_paths(one, Path("/w")) + provenance.record_paths(two, Path("/w"))
    assert [p.as_posix() for p in paths] == ["/w/results/d/.provenance/batch_1.json",
                                             "/w/results/d/.provenance/batch_12.json"]


def test_the_commit_of_the_scripts_repository_is_recorded(job, tmp_path):
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    repo = tmp_path / "code"
    (repo / "scripts").mkdir(parents=True)
    (repo / "scripts" / "solve.py").write_text("print()\n")
    git = ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    for args in (["init", "-q"], ["add", "."], ["commit", "-q", "-m", "x"]):
        subprocess.run([*git, *args], check=True, capture_output=True)
    head = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    job.scriptdir = str(repo / "scripts")
    assert provenance.record(job)["git"] == {"commit": head, "dirty": False}
    (repo / "scripts" / "solve.py").write_text("print(1)\n")
    assert provenance.record(job)["git"] == {"commit": head, "dirty": True}


JOB_SCRIPT = """
    import sys
    from pathlib import Path
    from types import SimpleNamespace
    from exomuscle.core.logs import setup
    job = SimpleNamespace(rule="r", wildcards=SimpleNamespace(), params=SimpleNamespace(k=1), input=[],
                          output=["out/a.csv"], log=["job.log"])
    setup("job.log", job=job)
    Path("out").mkdir(exist_ok=True)
    Path("out/a.csv").write_text("x\\n1\\n")
    if sys.argv[1] == "fail":
        raise RuntimeError("the solve diverged")
"""


def _run_job(tmp_path: Path, outcome: str) -> subprocess.CompletedProcess:
    (tmp_path / "job.py").write_text(textwrap.dedent(JOB_SCRIPT))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(WORKFLOW), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "job.py", outcome], cwd=tmp_path, env=env, capture_output=True, text=True)


def test_a_job_run_through_setup_records_at_its_end_and_a_failed_one_leaves_none(tmp_path):
    record = tmp_path / "out" / ".provenance" / "a.csv.json"
    assert _run_job(tmp_path, "ok").returncode == 0
    assert _record(record)["outputs"][0]["sha256"] == _sha(tmp_path / "out" / "a.csv")
    failed = _run_job(tmp_path, "fail")
    assert failed.returncode != 0 and "the solve diverged" in (tmp_path / "job.log").read_text()
    assert not record.exists()  # the earlier record was removed at the start and none was written


def test_checksums_skip_provenance_records(job, tmp_path):
    before = checksums.checksums(tmp_path / "results")
    provenance.write(job)
    assert checksums.checksums(tmp_path / "results") == before
    assert not any(".provenance" in p for p in before) and "ocp/efe/stats.json" in before


def test_cli_finds_the_record_from_any_output_and_follows_inputs(job, tmp_path, capsys):
    provenance.write(job)
    for path in ("results/ocp/efe/stats.json", "results/ocp/efe/batch_0/states.csv",
                 str(tmp_path / "results/ocp/efe/responses.csv")):
        assert cli(["provenance", path]) == 0
        out = capsys.readouterr().out
        assert "made by rule solve, wildcards: task=efe, variant=amm-cr" in out
        inside = "the folder it is in, results/ocp/efe/batch_0: unchanged since the job wrote it"
        assert (inside in out) == ("batch_0" in path) and ("this artifact: unchanged" in out) != ("batch_0" in path)
    assert "commit: unknown" in out and '"n_intervals": 8' in out and "STALE" not in out
    table = next(line for line in out.splitlines() if "resources/table.csv" in line)
    assert "unchanged" in table and "no record (a source file)" in table
    model = next(line for line in out.splitlines() if "results/kin/s01/model.json" in line)
    assert "made by rule make_model (exomuscle provenance results/kin/s01/model.json)" in model
    assert cli(["provenance", "results/kin/s01/model.json"]) == 0
    assert "made by rule make_model, wildcards: subject=s01" in capsys.readouterr().out


def test_cli_flags_a_changed_input(job, tmp_path, capsys):
    provenance.write(job)
    (tmp_path / "resources/table.csv").write_text("a,b\n1,3\n")
    assert cli(["provenance", "results/ocp/efe/stats.json"]) == 0
    out = capsys.readouterr().out
    assert "changed;" in next(line for line in out.splitlines() if "resources/table.csv" in line)
    assert "STALE: 1 input(s) changed or missing" in out and "this artifact: unchanged" in out
    (tmp_path / "results/ocp/efe/stats.json").write_text('{"iter": 15}\n')  # edited by hand after the job
    assert cli(["provenance", "results/ocp/efe/stats.json"]) == 0
    assert "this artifact: changed since the job wrote it" in capsys.readouterr().out


def test_cli_json_prints_the_record(job, capsys):
    written = provenance.write(job)[0]
    assert cli(["provenance", "--json", "results/ocp/efe/responses.csv"]) == 0
    assert json.loads(capsys.readouterr().out) == _record(written)


def test_cli_names_a_path_without_a_record(job, tmp_path, capsys):
    provenance.write(job)
    (tmp_path / "results/ocp/efe/other.csv").write_text("x\n")
    assert cli(["provenance", "results/ocp/efe/other.csv"]) == 2
    err = capsys.readouterr().err
    assert "results/ocp/efe/other.csv: no provenance record found" in err and "up to results" in err
