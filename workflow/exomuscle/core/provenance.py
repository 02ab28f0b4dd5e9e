"""How each artifact was made: one small JSON per job beside its outputs, and the lookup `exomuscle provenance` uses.

A job's record holds its rule and wildcards, the config subsection it read (its `params:`, which is how every rule
receives config), the SHA-256 of each input and output file (a directory: one digest over its files' digests in
sorted order), the versions of the packages the numbers depend on, and the git commit of the workflow's code (with
whether the tree had uncommitted changes; null outside a git repository). Paths are relative to the job's working
directory, and nothing in it says when or where it ran, so identical runs write identical bytes.

Where: `<folder>/.provenance/<name>.json` for each folder holding one of the job's outputs, `<name>` being the
name of the job's first output in that folder (a directory output counts as an entry of its parent folder). An
output path belongs to exactly one job, so two jobs never write the same record, even when many jobs share a
folder (the OCP batches of a design) or wildcard values contain separators. A job with outputs in several folders
writes the same record in each, so looking upward from any output finds it.

When: `exomuscle.core.logs.setup(log, job=snakemake)` removes the job's old records (a job that is killed leaves
none) and registers an exit hook that writes them when the script ends. A job that failed writes none: an
uncaught exception (`job_failed`, called by the logging's excepthook), or an output missing at exit (Snakemake
will fail the job for it). opensim's version is read from its metadata, never by importing it (its bundled
casadi cannot share a process with ours).
"""
from __future__ import annotations

import atexit
import hashlib
import json
import logging
import math
import os
import platform
import subprocess
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path
from types import SimpleNamespace

FOLDER = ".provenance"
# not part of a directory's content: records, and the mtime marker Snakemake adds to a directory output after the job
NOT_CONTENT = {FOLDER, ".snakemake_timestamp"}
FORMAT = 1
PACKAGES = ("snakemake", "casadi", "numpy", "pandas", "scipy", "statsmodels", "pymoo", "matplotlib", "ezc3d",
            "exomuscle", "opensim")

log = logging.getLogger(__name__)
_job: dict = {}  # the job this process records: {"job", "cwd", "pid", "failed"}


# ---------------------------------------------------------------------------------------------- recording a job

def begin(job) -> None:
    """Called at a job's start: drop its previous records, write new ones at a successful exit."""
    import exomuscle.core.io  # noqa: F401  imported now: at exit, pandas's import would find the threads shut down
    cwd = Path.cwd()
    for path in record_paths(job, cwd):
        path.unlink(missing_ok=True)
    first = not _job
    _job.update(job=job, cwd=cwd, pid=os.getpid(), failed=False)
    if first:
        atexit.register(_at_exit)


def job_failed() -> None:
    """The running job ended with an error: it gets no record."""
    _job["failed"] = True


def _at_exit() -> None:
    # a spawned worker re-importing the script is another process: only the job's own process records
    if not _job or _job["pid"] != os.getpid() or _job["failed"]:
        return
    job, cwd = _job["job"], _job["cwd"]
    missing = [p for p in _files(job.output) if not os.path.exists(_absolute(p, cwd))]
    if missing:
        log.error("no provenance record: output(s) missing at the end of the job: %s", ", ".join(missing))
        return
    try:
        write(job, cwd)
    except Exception:  # an exit hook cannot fail the job any more: say it in the job's log
        log.exception("could not write the provenance record")


def write(job, cwd: str | Path | None = None) -> list[Path]:
    """Write the job's record into each of its output folders (atomically); returns the paths written."""
    from exomuscle.core.io import write_text_atomic  # not at the top: pandas only where records are written

    cwd = Path(cwd or Path.cwd())
    text = dumps(record(job, cwd))
    return [write_text_atomic(path, text) for path in record_paths(job, cwd)]


def dumps(rec: dict) -> str:
    return json.dumps(rec, indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def record(job, cwd: str | Path | None = None) -> dict:
    """The provenance of a job (a Snakemake `snakemake` object, or anything with the same attributes)."""
    cwd = Path(cwd or Path.cwd())
    script_dir = getattr(job, "scriptdir", None)
    return {
        "format": FORMAT,
        "rule": getattr(job, "rule", None),
        "wildcards": {str(k): _jsonable(v) for k, v in _named(getattr(job, "wildcards", {}))},
        "params": {str(k): _jsonable(v) for k, v in _named(getattr(job, "params", {}))},
        "inputs": _file_entries(job.input, cwd),
        "outputs": _file_entries(job.output, cwd),
        "packages": package_versions(),
        "git": git_state(Path(script_dir) if script_dir and Path(script_dir).is_dir() else cwd),
    }


def record_paths(job, cwd: str | Path | None = None) -> list[Path]:
    """Where the job's record goes (absolute): one per output folder, named after its first output there."""
    cwd = Path(cwd or Path.cwd())
    by_folder: dict[Path, str] = {}
    for path in _files(job.output):
        out = _absolute(path, cwd)
        by_folder.setdefault(out.parent, out.name)
    return [folder / FOLDER / f"{name}.json" for folder, name in by_folder.items()]


def sha256(path: str | Path) -> str | None:
    """A file's SHA-256; a directory's: of its files' relative paths and digests, in sorted order (NOT_CONTENT left
    out); None if absent."""
    path = Path(path)
    if path.is_file():
        digest = hashlib.sha256()
        with path.open("rb") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                digest.update(block)
        return digest.hexdigest()
    if path.is_dir():
        lines = [f"{sha256(f)}  {f.relative_to(path).as_posix()}\n" for f in sorted(path.rglob("*"))
                 if f.is_file() and not NOT_CONTENT & set(f.relative_to(path).parts)]
        return hashlib.sha256("".join(lines).encode()).hexdigest()
    return None


def package_versions() -> dict[str, str | None]:
    """python and the packages' installed versions (None: not installed), from metadata, importing none of them."""
    versions: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def git_state(folder: Path) -> dict:
    """{"commit", "dirty"} of the git repository holding `folder`; nulls when git or the repository is absent."""
    def git(*args: str) -> str | None:
        try:
            proc = subprocess.run(["git", "--no-optional-locks", "-C", str(folder), *args], capture_output=True,
                                  text=True, timeout=30)
        except (OSError, subprocess.SubprocessError):
            return None
        return proc.stdout if proc.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    if commit is None:
        return {"commit": None, "dirty": None}
    status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit.strip(), "dirty": None if status is None else bool(status.strip())}


def _file_entries(files, cwd: Path) -> list[dict]:
    names: dict[str, str] = {}
    for name, value in _named(files):
        for path in _flatten(value):
            names.setdefault(str(path), str(name))
    entries = []
    for path in dict.fromkeys(_files(files)):
        absolute = _absolute(path, cwd)
        entries.append({"path": _relative(absolute, cwd), "name": names.get(path),
                        "kind": "directory" if absolute.is_dir() else "file", "sha256": sha256(absolute)})
    return entries


def _named(obj) -> list[tuple]:
    """(name, value) pairs of a Snakemake Namedlist, a mapping or a namespace; none for a plain list."""
    if isinstance(obj, SimpleNamespace):
        return list(vars(obj).items())
    items = getattr(obj, "items", None)
    return list(items()) if callable(items) else []


def _files(obj) -> list[str]:
    if isinstance(obj, SimpleNamespace):
        obj = vars(obj)
    if isinstance(obj, Mapping):
        obj = list(obj.values())
    return [str(p) for p in _flatten(obj)]


def _flatten(value) -> list:
    if isinstance(value, (str, os.PathLike)):
        return [value]
    if isinstance(value, Mapping):
        value = list(value.values())
    return [p for v in value for p in _flatten(v)]


def _absolute(path: str | Path, cwd: Path) -> Path:
    return Path(os.path.abspath(cwd / path))


def _relative(path: Path, cwd: Path) -> str:
    return Path(os.path.relpath(path, cwd)).as_posix()


def _jsonable(value):
    """The value as JSON holds it: containers kept, sets sorted, non-finite floats and anything else as str."""
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, Mapping) or isinstance(value, SimpleNamespace):
        pairs = vars(value).items() if isinstance(value, SimpleNamespace) else value.items()
        return {str(k): _jsonable(v) for k, v in pairs}
    if isinstance(value, (set, frozenset)):
        return sorted((_jsonable(v) for v in value), key=repr)
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if hasattr(value, "item") and getattr(value, "ndim", None) == 0:  # a numpy scalar
        return _jsonable(value.item())
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return str(value)


# ------------------------------------------------------------------------------------------- reading a record

def find_record(path: str | Path) -> tuple[Path, dict, Path]:
    """The record whose outputs include `path` (or a directory output holding it): (record file, record, the
    job's working directory). Searches the .provenance folders from the path's folder up to results/."""
    target = Path(os.path.abspath(path))
    folder = target.parent
    while True:
        candidates = sorted((folder / FOLDER).glob("*.json")) if (folder / FOLDER).is_dir() else []
        direct = folder / FOLDER / f"{target.name}.json"
        for file in ([direct] if direct in candidates else []) + [c for c in candidates if c != direct]:
            found = _matching(file, target)
            if found:
                return found
        if folder.name == "results" or folder.parent == folder:
            raise FileNotFoundError(f"{path}: no provenance record found (searched the {FOLDER} folders from "
                                    f"{_shown(target.parent)} up to {_shown(folder)})")
        folder = folder.parent


def _matching(file: Path, target: Path) -> tuple[Path, dict, Path] | None:
    try:
        rec = json.loads(file.read_text(encoding="utf-8"))
        workdir = job_directory(file, rec)
    except (OSError, ValueError, KeyError, IndexError, TypeError):
        return None
    for out in rec["outputs"]:
        made = Path(os.path.abspath(workdir / out["path"]))
        if target == made or (out.get("kind") == "directory" and target.is_relative_to(made)):
            return file, rec, workdir
    return None


def job_directory(file: Path, rec: dict) -> Path:
    """The working directory the job ran in: its record sits in <folder>/.provenance/, <folder> holding an output
    whose path (relative to that directory) the record gives."""
    folder = Path(os.path.abspath(file)).parent.parent
    for out in rec["outputs"]:
        relative = Path(out["path"]).parent
        if ".." not in relative.parts and (not relative.parts or folder.parts[-len(relative.parts):] ==
                                           relative.parts) and f"{Path(out['path']).name}.json" == file.name:
            return Path(*folder.parts[:len(folder.parts) - len(relative.parts)])
    raise ValueError(f"{file}: none of its outputs is named like the record")


def file_status(rec_entry: dict, workdir: Path) -> str:
    """'unchanged', 'changed' or 'missing': the file now, against the checksum the job recorded."""
    now = sha256(workdir / rec_entry["path"])
    if now is None:
        return "missing"
    return "unchanged" if now == rec_entry["sha256"] else "changed"


def _shown(path: Path) -> str:
    """A path as the user would type it: relative to the current directory when below it."""
    try:
        return path.relative_to(Path.cwd()).as_posix() or "."
    except ValueError:
        return str(path)
