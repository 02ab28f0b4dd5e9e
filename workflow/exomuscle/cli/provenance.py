"""`exomuscle provenance PATH`: how an artifact was made, from the record its job left (exomuscle.core.provenance).

Prints the rule, wildcards, commit, the config the job read, its inputs with whether each still has the checksum
the job saw (a changed input means the artifact is stale) and whether each has a record of its own to follow, and
the package versions; `--json` prints the record itself. A path without a record is an error naming it.
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from exomuscle.core import provenance

PARAM_WIDTH = 160  # characters of a config value shown before `--json` is needed


def add_provenance_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser("provenance", help="say how an artifact under results/ was made",
                              description=__doc__.splitlines()[0])
    p.add_argument("path", help="an artifact (a file, or a file inside a folder a job wrote)")
    p.add_argument("--json", action="store_true", help="print the provenance record as JSON")
    p.set_defaults(run=run_provenance)
    return p


def run_provenance(args: argparse.Namespace) -> int:
    file, rec, workdir = provenance.find_record(args.path)
    print(provenance.dumps(rec) if args.json else describe(file, rec, workdir, args.path), end="")
    return 0


def describe(file: Path, rec: dict, workdir: Path, asked: str | Path) -> str:
    """The record in a few readable lines."""
    shown = _shown_from(workdir)
    wildcards = ", ".join(f"{k}={v}" for k, v in rec["wildcards"].items()) or "none"
    git = rec["git"]
    commit = ("unknown (not run from a git repository)" if git["commit"] is None else
              git["commit"] + (" (with uncommitted changes)" if git["dirty"] else ""))
    lines = [f"{asked}", f"  made by rule {rec['rule']}, wildcards: {wildcards}", f"  commit: {commit}",
             f"  record: {_shown(file)}"]
    target = Path(os.path.abspath(asked))
    for out in rec["outputs"]:
        made = Path(os.path.abspath(workdir / out["path"]))
        if made == target:
            lines.append(f"  this artifact: {provenance.file_status(out, workdir)} since the job wrote it")
        elif out.get("kind") == "directory" and target.is_relative_to(made):
            lines.append(f"  the folder it is in, {shown(out['path'])}: {provenance.file_status(out, workdir)} since "
                         "the job wrote it")
    lines.append("  config read (params):" if rec["params"] else "  config read (params): none")
    for name, value in rec["params"].items():
        text = json.dumps(value, ensure_ascii=False)
        lines.append(f"    {name}: {text if len(text) <= PARAM_WIDTH else text[:PARAM_WIDTH] + ' ... (--json)'}")
    lines.append("  inputs:" if rec["inputs"] else "  inputs: none")
    stale = 0
    for entry in rec["inputs"]:
        state = provenance.file_status(entry, workdir)
        stale += state != "unchanged"
        digest = (entry["sha256"] or "none")[:12]
        label = f"{entry['name']}: " if entry.get("name") else ""
        lines.append(f"    {label}{shown(entry['path'])}  sha256 {digest}…  {state}; {_origin(entry, workdir)}")
    if stale:
        lines.append(f"  STALE: {stale} input(s) changed or missing since the job ran; rerun to update")
    lines.append("  packages: " + ", ".join(f"{k} {v}" for k, v in rec["packages"].items() if v is not None))
    return "\n".join(lines) + "\n"


def _origin(entry: dict, workdir: Path) -> str:
    """Whether the input is itself an artifact with a record, which the user can follow."""
    path = Path(os.path.abspath(workdir / entry["path"]))
    try:
        _, rec, _ = provenance.find_record(path)
    except FileNotFoundError:
        return "no record (a source file)"
    return f"made by rule {rec['rule']} (exomuscle provenance {_shown(path)})"


def _shown_from(workdir: Path):
    """Paths of the record (relative to the job's directory) as the user can type them here."""
    return lambda relative: _shown(Path(os.path.abspath(workdir / relative)))


def _shown(path: Path) -> str:
    relative = os.path.relpath(path, Path.cwd())
    return Path(relative).as_posix() if not relative.startswith("..") else str(path)
