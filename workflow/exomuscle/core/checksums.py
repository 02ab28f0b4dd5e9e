"""Hashes of a run's numeric artifacts, for telling two runs apart (or not): every CSV and JSON under results/.

Timings (wall_s, build_s, elapsed_s and the like) differ between any two runs and say nothing of the numbers, so
they are left out before hashing: a CSV column or JSON key named like one is dropped; every other cell is hashed
as written. What the hash covers is the text of the files, not their float values: the project writes floats in a
fixed format (exomuscle.core.io), so equal numbers give equal text. Figures, the report, logs and the GA's resumable
state (its checkpoint and store of solved points, which record when) are not artifacts of the numbers and are
skipped, and so are the jobs' provenance records (`.provenance/`, exomuscle.core.provenance): they name the commit
and package versions, which may differ between two runs whose numbers must not.

    python -m exomuscle.core.checksums results > results/checksums.txt
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import re
import sys
from pathlib import Path

TIMING = re.compile(r"(^|_)(wall|build|elapsed)(_[a-z]+)?_s$|^t_wall_total$")
SKIPPED_PARTS = {"state", "report", ".provenance"}  # results/ga/<study>/state/, results/report/<study>/, records


def is_timing(name: str) -> bool:
    return bool(TIMING.search(str(name)))


def canonical_csv(text: str) -> str:
    """The CSV without its timing columns (cells otherwise as written)."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return ""
    keep = [i for i, name in enumerate(rows[0]) if not is_timing(name)]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    for row in rows:
        writer.writerow([row[i] for i in keep if i < len(row)])
    return out.getvalue()


def canonical_json(text: str) -> str:
    """The JSON without its timing keys, at any depth, keys sorted."""
    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if not is_timing(k)}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return json.dumps(strip(json.loads(text)), sort_keys=True)


def artifacts(root: Path) -> list[Path]:
    """Every CSV and JSON below root, sorted, without the skipped folders."""
    files = [p for p in root.rglob("*") if p.suffix in (".csv", ".json") and p.is_file()]
    return sorted(p for p in files if not SKIPPED_PARTS & set(p.relative_to(root).parts[:-1]))


def checksums(root: str | Path) -> dict[str, str]:
    """relative path -> sha256 of the file's canonical text."""
    root = Path(root)
    out = {}
    for path in artifacts(root):
        text = path.read_text(encoding="utf-8")
        canonical = canonical_csv(text) if path.suffix == ".csv" else canonical_json(text)
        out[path.relative_to(root).as_posix()] = hashlib.sha256(canonical.encode()).hexdigest()
    return out


def differences(first: dict[str, str], second: dict[str, str]) -> list[str]:
    """The paths whose hashes differ, or that only one side has."""
    return sorted(p for p in set(first) | set(second) if first.get(p) != second.get(p))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", help="the results folder")
    args = parser.parse_args(argv)
    for path, digest in checksums(args.root).items():
        sys.stdout.write(f"{digest}  {path}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
