"""No config string reaches a shell, and none can steer an output path out of results/.

The workflow has no `shell:` directive and the library starts processes with argument lists (the C compiler's CPU
limit alone goes through `sh -c`, with an int), so a config value is never parsed by a shell; the scan below
keeps it so. Config strings that name output folders (the study,
subject ids) are refused by the schema unless they are plain names. The dry runs of the whole workflow with bad
study names are in tests/workflow/test_workflow_paths.py (slow tier).
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest
from exomuscle.core.config import ConfigError, validate

REPO = Path(__file__).resolve().parents[2]
WORKFLOW_FILES = [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))]
PYTHON_FILES = sorted([*(REPO / "workflow").rglob("*.py"), *(REPO / "benchmarks").glob("*.py")])
SHELLS = {"sh", "bash", "/bin/sh", "/bin/bash", "zsh", "dash"}


def shell_uses_in_rules(text: str) -> list[str]:
    """Lines of a Snakefile or rules file with a `shell:` directive or a shell() call."""
    return [line.strip() for line in text.splitlines()
            if re.match(r"\s*shell\s*:", line) or re.search(r"(?<![\w.])shell\s*\(", line)]


def shell_uses_in_python(source: str) -> list[str]:
    """Calls in Python source that hand a string to a shell: shell=True, os.system/os.popen, subprocess's
    getoutput/getstatusoutput, and an explicit ["sh", "-c", script] whose script interpolates anything but int()."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call):
            name = ast.unparse(node.func)
            if name in ("os.system", "os.popen", "subprocess.getoutput", "subprocess.getstatusoutput",
                        "getoutput", "getstatusoutput", "system", "popen"):
                found.append(f"line {node.lineno}: {name}(...)")
            for kw in node.keywords:
                if kw.arg == "shell" and not (isinstance(kw.value, ast.Constant) and kw.value.value is False):
                    found.append(f"line {node.lineno}: {name}(..., shell={ast.unparse(kw.value)})")
        if isinstance(node, ast.List):
            items = node.elts
            for k in range(len(items) - 2):
                if (isinstance(items[k], ast.Constant) and items[k].value in SHELLS
                        and isinstance(items[k + 1], ast.Constant) and items[k + 1].value == "-c"
                        and not _only_integers(items[k + 2])):
                    found.append(f"line {node.lineno}: [{items[k].value!r}, '-c', {ast.unparse(items[k + 2])}]")
    return found


def _only_integers(script: ast.expr) -> bool:
    """A literal script, or an f-string whose every placeholder is int(...): nothing a config string could end."""
    if isinstance(script, ast.Constant):
        return True
    if isinstance(script, ast.JoinedStr):
        return all(isinstance(v, ast.Constant) or (isinstance(v, ast.FormattedValue) and isinstance(v.value, ast.Call)
                                                   and ast.unparse(v.value.func) == "int") for v in script.values)
    return False


def test_no_rule_runs_a_shell():
    assert len(WORKFLOW_FILES) > 10
    offending = {f.name: shell_uses_in_rules(f.read_text()) for f in WORKFLOW_FILES}
    assert not {k: v for k, v in offending.items() if v}


def test_no_library_or_script_code_hands_a_string_to_a_shell():
    assert len(PYTHON_FILES) > 100
    offending = {str(f.relative_to(REPO)): shell_uses_in_python(f.read_text()) for f in PYTHON_FILES}
    assert not {k: v for k, v in offending.items() if v}


@pytest.mark.parametrize("text, expected", [
    ('rule a:\n    output: "x"\n    shell: "echo {config[study]}"\n', ['shell: "echo {config[study]}"']),
    ('rule a:\n    run:\n        shell("echo {params.s}")\n', ['shell("echo {params.s}")']),
    ('rule a:\n    params: shell_safe=1\n    script: "s.py"\n', []),
])
def test_the_rule_scan_finds_a_shell(text, expected):
    assert shell_uses_in_rules(text) == expected


@pytest.mark.parametrize("source, n", [
    ("import subprocess\nsubprocess.run(cmd, shell=True)", 1),
    ("import os\nos.system('ls ' + study)", 1),
    ("import subprocess\nsubprocess.run(['sh', '-c', f'ls {study}'])", 1),
    ("import subprocess\nsubprocess.run(['sh', '-c', f'ulimit -t {int(n)} && exec \"$0\"', 'cc'])", 0),
    ("import subprocess\nsubprocess.run([sys.executable, '-m', 'x', str(path)])", 0),
])
def test_the_python_scan_finds_a_shell(source, n):
    assert len(shell_uses_in_python(source)) == n


@pytest.mark.parametrize("study", ["../evil", "/tmp/evil", "a/b", "..", "evil study", ""])
def test_a_study_name_that_is_not_a_plain_name_is_refused(study):
    with pytest.raises(ConfigError) as err:
        validate({"study": study})
    assert any(p.startswith(f"study: {study!r}") or p == "study: must not be empty" for p in err.value.problems)


def test_a_subject_id_with_a_path_is_refused():
    config = {"recordings": {"source": "files", "files": {"subjects": {"../s01": {
        "sex": "male", "mass_kg": 80.0, "height_m": 1.8, "age_y": 30, "markerset": "wu_bioptim",
        "static": {"file": "motion/x.c3d"}}}, "tasks": {}}}}
    with pytest.raises(ConfigError) as err:
        validate(config)
    assert ("recordings.files.subjects: key '../s01' is not a valid name (letters, digits, _ and - only, no spaces "
            "or dots)") in err.value.problems


def test_a_data_root_outside_the_project_is_accepted():
    # data_root is only read (recordings, reference models): ../shared by default, absolute paths allowed.
    assert validate({"data_root": "/srv/lab/recordings"})["data_root"] == "/srv/lab/recordings"
    assert validate({})["data_root"] == "../shared"
