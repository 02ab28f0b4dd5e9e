"""The calibration on a real SLURM cluster, and runs killed and resumed, each giving the uninterrupted run's numbers.

Step 1 of the calibration (one response-surface iteration and its verification solve) of a tiny study, from
kinematics run once and copied into every run: the reference runs it on this machine uninterrupted, and every
other run must end with the same hash of every CSV and JSON under results/ (exomuscle.core.checksums, timing
columns left out). No column needed a tolerance: the solves are single-threaded, so the files are identical
whichever jobs run side by side (two at a time on one machine, as the cluster places them).

- one machine: Snakemake and its running jobs killed (SIGKILL) while the solves run, then `--unlock` and a rerun
  with `--rerun-incomplete`, as the README says;
- the cluster (../shared/tools/local-slurm, a one-node SLURM started and stopped here; needs root): one run
  through workflow/profiles/slurm that is killed (SIGKILL of Snakemake, `scancel` of its jobs) and resumed, and,
  during the resumed run, one solve job's process killed (the profile's `retries` submit it again) and slurmd
  stopped for 20 s. One run carries all the faults to keep the suite's time down.
"""
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml
from exomuscle.core.checksums import checksums, differences
from workflow_copy import REPO, SNAKEMAKE, clone_run, copy_workflow, sweep_checksums

pytestmark = pytest.mark.slow

TINY = {"study": "tiny", "tasks": ["efe"], "ocp": {"n_intervals": 8, "points_per_job": 4},
        "rsm": {"parametrisation": ["weights"], "n_center": 1, "max_iterations": 1}}
TARGET = "results/rsm/tiny/weights/aom/final.json"
KINEMATICS = "results/kinematics/tiny/efe/torques.sto"
SOLVE_LOGS = "logs/tiny/ocp"
LOCAL_SLURM = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", REPO.parent / "shared")) / "tools" / "local-slurm"
TIMEOUT_S = 1500  # per wait: the faulted cluster run took over 600 s with the 2 cores loaded about fivefold


def _run(work: Path, *args: str) -> str:
    proc = subprocess.run([*SNAKEMAKE, *args], cwd=work, capture_output=True, text=True, timeout=TIMEOUT_S)
    if proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc.stdout + proc.stderr


class Run:
    """Snakemake started in the background in `work`, its output in a file (no pipe to fill or break)."""

    def __init__(self, work: Path, *args: str):
        self.log = work / f"snakemake_{time.monotonic_ns()}.out"
        with self.log.open("w") as out:
            self.proc = subprocess.Popen([*SNAKEMAKE, *args], cwd=work, stdout=out, stderr=subprocess.STDOUT,
                                         text=True, start_new_session=True)

    def output(self) -> str:
        return self.log.read_text()

    def wait_for(self, condition, what: str, timeout: float = TIMEOUT_S):
        """Poll condition() until it returns something true; fail naming `what` (with the run's end if it ended)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            found = condition()
            if found:
                return found
            if self.proc.poll() is not None:
                raise AssertionError(f"snakemake exited ({self.proc.returncode}) before {what}:\n"
                                     f"{self.output()[-3000:]}")
            time.sleep(0.2)
        raise AssertionError(f"timed out waiting for {what}")

    def finish(self) -> str:
        """Its output once it has ended; it must have succeeded."""
        try:
            self.proc.wait(timeout=TIMEOUT_S)
        finally:
            self.stop()
        assert self.proc.returncode == 0, self.output()[-4000:]
        return self.output()

    def stop(self) -> None:
        """Kill it if it still runs (a failed test leaves no Snakemake behind)."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()


def _wait_until(condition, what: str, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def _solve_started(work: Path) -> bool:
    logs = work / SOLVE_LOGS
    return logs.is_dir() and any("batch" in p.name for p in logs.iterdir())


@pytest.fixture(scope="module")
def kinematics(tmp_path_factory) -> Path:
    """The tiny study's kinematics, run once on this machine: every calibration below starts from a copy."""
    work = copy_workflow(tmp_path_factory.mktemp("kinematics"))
    (work / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    _run(work, KINEMATICS, "--cores", "2", "--configfile", "tiny.yaml")
    return work


@pytest.fixture(scope="module")
def reference(kinematics, tmp_path_factory) -> dict[str, str]:
    """Checksums of the uninterrupted one-machine calibration."""
    work = clone_run(kinematics, tmp_path_factory.mktemp("reference") / "run")
    _run(work, TARGET, "--cores", "2", "--configfile", "tiny.yaml")
    sums = checksums(work / "results")
    assert any(p.startswith("rsm/") for p in sums) and any(p.startswith("ocp/") for p in sums)
    return sums


def test_killed_and_resumed_on_one_machine_gives_the_same_artifacts(kinematics, reference, tmp_path):
    work = clone_run(kinematics, tmp_path / "run")
    args = (TARGET, "--cores", "2", "--configfile", "tiny.yaml")
    run = Run(work, *args)
    try:
        run.wait_for(lambda: _solve_started(work), "a solve job started")
    finally:
        run.stop()  # SIGKILL of Snakemake and the job it runs, as a killed session
    for pid in _processes(work):  # a job that left the session
        os.kill(pid, signal.SIGKILL)
    assert not (work / TARGET).exists()
    _run(work, "--unlock", *args)
    out = _run(work, *args, "--rerun-incomplete")
    assert "ocp_solve_batch" in out  # the interrupted solves ran again
    assert differences(reference, checksums(work / "results")) == []


# --- the cluster ---------------------------------------------------------------------------------------------

def _slurmd_pid() -> int:
    """The PID start.sh recorded for slurmd."""
    recorded = Path(os.environ.get("STATE_DIR", "/tmp/local_slurm")) / "pids"
    pids = dict(line.split() for line in recorded.read_text().splitlines() if line.strip())
    return int(pids["slurmd"])


def _processes(work: Path, script: str = "") -> list[int]:
    """PIDs of the running job scripts of the run in `work` (those whose command line names `script`)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if str(work / ".snakemake" / "scripts") in cmdline and script in cmdline:
            pids.append(int(entry.name))
    return pids


@pytest.fixture(scope="module")
def cluster():
    """The local one-node SLURM cluster, up for this module's tests and stopped after them."""
    if not (LOCAL_SLURM / "start.sh").exists():
        pytest.skip(f"no local SLURM cluster script at {LOCAL_SLURM / 'start.sh'} (set EXOMUSCLE_DATA_ROOT)")
    if os.geteuid() != 0:
        pytest.skip("starting the local SLURM cluster needs root (it runs munged, slurmctld and slurmd)")
    subprocess.run(["bash", str(LOCAL_SLURM / "start.sh")], check=True, timeout=300)
    try:
        yield LOCAL_SLURM
    finally:
        subprocess.run(["bash", str(LOCAL_SLURM / "stop.sh")], timeout=120)


@pytest.fixture(scope="module")
def faulted_cluster_run(cluster, kinematics, tmp_path_factory) -> dict:
    """The calibration through the SLURM profile: Snakemake killed and its jobs cancelled, resumed; in the resumed
    run one solve process killed and slurmd stopped for 20 s. What happened, and the run's checksums."""
    work = clone_run(kinematics, tmp_path_factory.mktemp("cluster") / "run")
    args = ("--profile", "workflow/profiles/slurm", TARGET, "--configfile", "tiny.yaml")
    first = Run(work, *args)
    try:
        first.wait_for(lambda: _solve_started(work), "a solve job started on the cluster")
    finally:
        first.proc.send_signal(signal.SIGKILL)  # Snakemake alone: its SLURM jobs keep running
        first.proc.wait()
    run_id = re.search(r"SLURM run ID: (\S+)", first.output()).group(1)

    def queued() -> list[str]:
        return subprocess.run(["squeue", "-h", "--name", run_id, "-o", "%i"], capture_output=True,
                              text=True).stdout.split()

    left = queued()
    subprocess.run(["scancel", "--name", run_id], check=True)
    _wait_until(lambda: not queued(), "the killed run's jobs cancelled", timeout=60)
    _run(work, "--unlock", *args)

    second = Run(work, *args)
    try:
        solves = second.wait_for(lambda: _processes(work, "ocp_solve_batch.py"), "a solve process of the resumed run")
        victim = solves[0]
        os.kill(victim, signal.SIGKILL)
        slurmd = _slurmd_pid()
        os.kill(slurmd, signal.SIGTERM)
        time.sleep(20)
        subprocess.run(["bash", str(cluster / "start.sh")], check=True, timeout=120)  # slurmd back
        out = second.finish()
    finally:
        second.stop()
    return {"jobs_left_by_kill": left, "killed_solve": victim, "stopped_slurmd": slurmd, "output": out,
            "checksums": checksums(work / "results"), "done": (work / TARGET).exists()}


@pytest.mark.shared
def test_cluster_run_survives_kill_retry_and_slurmd_outage(faulted_cluster_run):
    run = faulted_cluster_run
    assert run["done"]
    assert run["jobs_left_by_kill"], "Snakemake was killed before any SLURM job was queued"
    out = run["output"]
    assert "SLURM run ID" in out and "submitted with SLURM jobid" in out  # it ran on the cluster
    # the killed solve failed and was submitted again (the profile's retries)
    assert re.search(r"Error in rule ocp_solve_batch", out), out[-3000:]
    assert "Trying to restart job" in out


@pytest.mark.shared
def test_cluster_artifacts_equal_the_one_machine_run(faulted_cluster_run, reference):
    assert differences(reference, faulted_cluster_run["checksums"]) == []


@pytest.mark.shared
def test_the_misalignment_sweep_on_the_cluster_equals_the_one_machine_run(cluster, exo_validated, exo_swept, tmp_path):
    """The tiny validation's sweep (conftest.EXO_TINY: two devices, their two solves, the table) through
    workflow/profiles/slurm: every solve a cluster job, and every file of the sweep hashes as the one-machine run's."""
    work = clone_run(exo_validated, tmp_path / "run")
    out = _run(work, "--profile", "workflow/profiles/slurm", "exo_misalignment", "--configfile", "tiny.yaml")
    assert "SLURM run ID" in out and out.count("submitted with SLURM jobid") >= 4, out[-3000:]
    assert differences(exo_swept[1], sweep_checksums(work)) == []
    assert any(p.endswith("misalignment.csv") for p in exo_swept[1])
