"""How to batch the calibration's many short solves on SLURM: points per job, or Snakemake's job groups.

Each SLURM job costs a fixed overhead (sbatch, the executor's status polling, Snakemake starting inside the job,
the NLP built once per job), so one job per design point fans out widest but pays that overhead per point. This
runs step 1 of the calibration (the arm-only response surface, one iteration, its verification solve) of a tiny
study through workflow/profiles/slurm on a cluster (the local one-node cluster of ../shared/tools/local-slurm
by default) once per setting:
- `points_per_job=N`: ocp.points_per_job = N, every batch its own SLURM job;
- `groups of N, points_per_job=1`: one point per batch, N batches of a design submitted together as one group job
  (`--groups ocp_solve_batch=solve --group-components solve=N`). A group job asks SLURM for the sum of its
  members' cpus and mem_mb (a 9-point design in one group: 9 cpus and 27 GB), so N must fit a node: on the
  one-node cluster (2 cpus, 21.7 GB) a larger group stays PENDING (Reason=PartitionConfig) for ever.
The kinematics it needs are run once on this machine first and copied into every run, so the table times the
calibration only. Wall time from submission of the first job to the end of the run (the cluster is shared with
whatever else runs on it: repeat to see the spread).

    PYTHONPATH=workflow .venv/bin/python benchmarks/slurm_batching.py [--points 1 4 8] [--no-groups]
        [--group-size 2] [--repeat 1] [--timeout 900] [--no-start] [--json PATH]

A run that has not ended after --timeout seconds is stopped (its SLURM jobs cancelled) and its row says why.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "workflow"))
import record  # noqa: E402
from workflow_copy import SNAKEMAKE, copy_workflow  # noqa: E402

TARGET = "results/rsm/tiny/weights/aom/final.json"
KINEMATICS = "results/kinematics/tiny/efe/torques.sto"


def groups(size: int) -> list[str]:
    return ["--groups", "ocp_solve_batch=solve", "--group-components", f"solve={size}"]


def tiny_config(points_per_job: int) -> str:
    import yaml

    return yaml.safe_dump({"study": "tiny", "tasks": ["efe"],
                           "ocp": {"n_intervals": 8, "points_per_job": points_per_job},
                           "rsm": {"parametrisation": ["weights"], "n_center": 1, "max_iterations": 1}})


def run(workdir: Path, *args: str, timeout: float | None = None) -> tuple[float | None, str]:
    """Snakemake in workdir with args: its wall time in seconds (None if it was stopped at `timeout`) and its
    output (exits with the end of it if the run fails)."""
    start = time.perf_counter()
    try:
        proc = subprocess.run([*SNAKEMAKE, *args], cwd=workdir, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as stopped:
        output = (stopped.stdout or b"").decode() + (stopped.stderr or b"").decode()
        return None, output
    if proc.returncode != 0:
        raise SystemExit(f"snakemake {' '.join(args)} failed in {workdir}:\n{proc.stderr[-3000:]}")
    return time.perf_counter() - start, proc.stdout + proc.stderr


def pending_reasons(output: str) -> str:
    """Why the run's queued jobs had not started (squeue's reason), before they are cancelled."""
    run_id = re.search(r"SLURM run ID: (\S+)", output)
    if not run_id:
        return "no SLURM job submitted"
    queue = subprocess.run(["squeue", "-h", "--name", run_id.group(1), "-o", "%T %r %C cpus %m"],
                           capture_output=True, text=True).stdout.split("\n")
    subprocess.run(["scancel", "--name", run_id.group(1)])
    return "; ".join(sorted({q.strip() for q in queue if q.strip()})) or "no job queued"


def slurm_jobs(output: str) -> int:
    """How many SLURM jobs a run submitted (the executor logs one "submitted with SLURM jobid" line per job)."""
    return len(re.findall(r"submitted with SLURM jobid", output))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, nargs="+", default=[1, 4, 8], help="ocp.points_per_job values")
    parser.add_argument("--no-groups", action="store_true", help="leave out the job-group setting")
    parser.add_argument("--group-size", type=int, default=2, help="batches per group job (must fit a node)")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=900, help="seconds before a run is stopped")
    parser.add_argument("--no-start", action="store_true", help="use a cluster that is already up")
    record.add_json_option(parser)
    args = parser.parse_args(argv)
    with record.console(args.json):
        rows = measure(args)
    record.write(args.json, "slurm_batching", rows)
    return 0


def measure(args) -> list[dict]:
    """Start the cluster (unless told not to), time every setting, print the table; its rows."""
    tools = Path(os.environ.get("EXOMUSCLE_DATA_ROOT", REPO.parent / "shared")) / "tools" / "local-slurm"
    if not args.no_start:
        subprocess.run(["bash", str(tools / "start.sh")], check=True)
    settings = [(f"points_per_job={n}", n, []) for n in args.points]
    if not args.no_groups:
        settings.append((f"groups of {args.group_size}, points_per_job=1", 1, groups(args.group_size)))
    rows = []
    with tempfile.TemporaryDirectory(prefix="slurm_batching_") as tmp:
        base = Path(tmp) / "base"
        base.mkdir()
        copy_workflow(base)
        (base / "tiny.yaml").write_text(tiny_config(1))
        run(base, KINEMATICS, "--cores", "1", "--configfile", "tiny.yaml")
        for repeat in range(args.repeat):
            for name, points, extra in settings:
                work = Path(tmp) / f"run{repeat}_{len(rows)}"
                shutil.copytree(base, work, symlinks=True)
                (work / "tiny.yaml").write_text(tiny_config(points))
                wall, output = run(work, "--profile", "workflow/profiles/slurm", TARGET, "--configfile", "tiny.yaml",
                                   *extra, timeout=args.timeout)
                note = "" if wall is not None else f"stopped after {args.timeout:.0f} s: {pending_reasons(output)}"
                rows.append({"setting": name, "slurm_jobs": slurm_jobs(output), "wall_s": wall, "note": note})
                shutil.rmtree(work)
    print(f"{'setting':<30} {'SLURM jobs':>10} {'wall_s':>8}  note")
    for row in rows:
        wall = "-" if row["wall_s"] is None else f"{row['wall_s']:.1f}"
        print(f"{row['setting']:<30} {row['slurm_jobs']:>10} {wall:>8}  {row['note']}")
    return rows


if __name__ == "__main__":
    sys.exit(main())
