"""Loading and validation of the study configuration against config/schema.yaml.

The pipeline validates once at start-up (the Snakefile calls `validate`) so that a misspelt key or an
out-of-range value stops the run before any job starts, with every problem listed in words a
biomechanics researcher can act on, rather than failing hours later inside a rule.
"""
from __future__ import annotations

import copy
import difflib
import math
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml
from jsonschema import Draft202012Validator, ValidationError

from exomuscle.core.resources import REPO_ROOT

SCHEMA_PATH = REPO_ROOT / "config" / "schema.yaml"

_TYPE_WORDS = {"number": "a number", "integer": "a whole number", "string": "text", "boolean": "true or false",
               "object": "a mapping (key: value)", "array": "a list", "null": "nothing"}
_MARKERSET_PATTERN = "^([A-Za-z0-9_-]+|.+[.]ya?ml)$"  # config/schema.yaml, $defs/markerset
_PATTERN_WORDS = {"^[A-Za-z0-9_-]+$": "letters, digits, _ and - only, no spaces or dots",
                  _MARKERSET_PATTERN: "a committed marker set's stem (letters, digits, _ and -) or the path of a "
                                      "marker-set file, ending in .yaml or .yml"}


class ConfigError(ValueError):
    """The configuration breaks the schema; `problems` holds one readable line per violation."""

    def __init__(self, problems: list[str]):
        self.problems = problems
        n = len(problems)
        super().__init__(f"invalid configuration ({n} problem{'s' if n != 1 else ''}):\n"
                         + "\n".join(f"  {p}" for p in problems))


def load_schema(path: str | Path = SCHEMA_PATH) -> dict:
    """The schema as a dict, checked against the draft 2020-12 meta-schema (a broken schema is our bug)."""
    schema = yaml.safe_load(Path(path).read_text())
    Draft202012Validator.check_schema(schema)
    return schema


def validate(config: dict, schema: dict | None = None, *, fill_defaults: bool = True,
             coerce_strings: bool = True) -> dict:
    """A copy of `config` with defaults filled in, or ConfigError listing every violation.

    `coerce_strings` turns text such as "8.0" or "true" into the number or boolean the schema expects:
    Snakemake's `--config key={...}` parses nested values as plain strings, and YAML 1.1 reads `1e-6`
    (no dot) as text, so without it these overrides would be rejected.
    """
    schema = load_schema() if schema is None else schema
    config = _normalise(config, schema, schema, fill=fill_defaults, coerce=coerce_strings)
    problems = [line for e in Draft202012Validator(schema).iter_errors(config) for line in _describe(e, schema)]
    problems += _cross_checks(config)
    if problems:
        raise ConfigError(sorted(set(problems)))
    return config


def load_config(path: str | Path, overrides: dict | None = None) -> dict:
    """Read a YAML config, deep-merge `overrides` onto it (as Snakemake merges --config), and validate."""
    try:
        config = yaml.safe_load(Path(path).read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError([f"{path}: not valid YAML ({exc})"]) from exc
    return validate(_merge(config, overrides or {}))


def deep_merge(base: dict, override: Mapping) -> dict:
    """`override` merged into a copy of `base`, nested mappings key by key (as Snakemake merges configfiles)."""
    return _merge(base, override)


def section(config: dict, *keys: str) -> Any:
    """A deep copy of config[k1][k2]..., so a rule's params cannot alter the shared config."""
    node: Any = config
    for i, key in enumerate(keys):
        if not isinstance(node, Mapping) or key not in node:
            raise KeyError(f"the configuration has no section {'.'.join(keys[:i + 1])!r}")
        node = node[key]
    return copy.deepcopy(node)


# --- defaults and coercion ---------------------------------------------------------------------------------

def _merge(base: dict, override: Mapping) -> dict:
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _resolve(schema: Any, root: dict) -> dict:
    """The subschema with a local $ref ("#/$defs/x") merged under its sibling keywords."""
    if not isinstance(schema, dict):
        return {}
    if "$ref" not in schema:
        return schema
    target = root
    for part in schema["$ref"].removeprefix("#/").split("/"):
        target = target[part]
    siblings = {k: v for k, v in schema.items() if k != "$ref"}
    return {**_resolve(target, root), **siblings}


def _normalise(value: Any, schema: Any, root: dict, *, fill: bool, coerce: bool) -> Any:
    """Copy of `value` with schema defaults inserted for absent keys, scalar strings coerced, and the keys of every
    object in the schema's order.

    The order matters: Snakemake compares a rule's params by their repr, and the order of a merged config's keys
    depends on which files set them (an override setting ocp.ipopt.tol to its default would reorder ocp and
    rerun every solve)."""
    schema = _resolve(schema, root)
    if coerce:
        value = _coerce(value, schema.get("type"))
    if isinstance(value, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        out = {k: _normalise(v, props.get(k, extra), root, fill=fill, coerce=coerce) for k, v in value.items()}
        if fill:
            for key, sub in props.items():
                sub = _resolve(sub, root)
                if key not in out and "default" in sub:
                    out[key] = _normalise(copy.deepcopy(sub["default"]), sub, root, fill=fill, coerce=coerce)
        return {k: out[k] for k in [*props, *out] if k in out}  # a mapping's own keys keep their order
    if isinstance(value, list):
        prefix, items = schema.get("prefixItems", []), schema.get("items")
        return [_normalise(v, prefix[i] if i < len(prefix) else items, root, fill=fill, coerce=coerce)
                for i, v in enumerate(value)]
    return value


def _coerce(value: Any, expected: Any) -> Any:
    """Text that cleanly reads as the expected number or boolean becomes one; anything else is left to fail."""
    if isinstance(value, str) and expected in ("number", "integer"):
        try:
            number = float(value)
        except ValueError:
            return value
        if not math.isfinite(number):
            return value
        if number.is_integer() and (expected == "integer" or not any(c in value.lower() for c in ".e")):
            return int(number)
        return number
    if isinstance(value, str) and expected == "boolean" and value.lower() in ("true", "false"):
        return value.lower() == "true"
    return value


# --- error messages ------------------------------------------------------------------------------------

def _dotted(path: Iterable[Any]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _show(value: Any) -> str:
    if value is None:
        return "nothing (an empty value)"
    if isinstance(value, str):
        return repr(value)
    text = yaml.safe_dump(value, default_flow_style=True, width=10_000).strip().removesuffix("...").strip()
    return text if len(text) <= 80 else text[:77] + "..."


def _words(values: Iterable[Any]) -> str:
    return ", ".join(str(v) for v in values)


def _describe(error: ValidationError, root: dict) -> list[str]:
    """Readable lines for one jsonschema error (additionalProperties can give several)."""
    path, kind, schema, value, limit = (_dotted(error.absolute_path), error.validator, error.schema,
                                        error.instance, error.validator_value)
    where = _condition(error, root)
    if kind == "additionalProperties":
        allowed = list(schema.get("properties", {}))
        lines = []
        for key in value:
            if key in allowed:
                continue
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f"did you mean {close[0]}? " if close else ""
            lines.append(f"{_dotted([*error.absolute_path, key])}: unknown key ({hint}allowed: {_words(allowed)})")
        return lines
    if kind == "required":
        return [f"{_dotted([*error.absolute_path, key])}: missing (required{where})"
                for key in limit if isinstance(value, Mapping) and key not in value]
    if "propertyNames" in error.relative_schema_path:
        rule = _PATTERN_WORDS.get(limit, f"must match {limit}") if kind == "pattern" else error.message
        return [f"{path}: key {_show(value)} is not a valid name ({rule})"]
    if kind == "type":
        expected = " or ".join(_TYPE_WORDS.get(t, t) for t in ([limit] if isinstance(limit, str) else limit))
        return [f"{path}: expected {expected}, got {_show(value)}"]
    if kind == "enum":
        close = difflib.get_close_matches(value, [str(v) for v in limit], n=1) if isinstance(value, str) else []
        hint = f" (did you mean {close[0]}?)" if close else ""
        return [f"{path}: {_show(value)} is not one of {_words(limit)}{hint}"]
    if kind in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        text = {"minimum": "is below the minimum", "maximum": "is above the maximum",
                "exclusiveMinimum": "must be greater than", "exclusiveMaximum": "must be less than"}[kind]
        return [f"{path}: {_show(value)} {text} {limit!r}{_range(schema)}"]
    if kind == "pattern":
        return [f"{path}: {_show(value)} is not allowed ({_PATTERN_WORDS.get(limit, f'must match {limit}')})"]
    if kind in ("minItems", "maxItems"):
        word = "at least" if kind == "minItems" else "at most"
        return [f"{path}: needs {word} {limit} item{'s' if limit != 1 else ''}, got {len(value)}"]
    if kind == "uniqueItems":
        dupes = sorted({str(v) for i, v in enumerate(value) if v in value[:i]})
        return [f"{path}: {_words(dupes)} listed more than once (each item may appear only once)"]
    if kind == "minProperties":
        return [f"{path}: needs at least {limit} entr{'ies' if limit != 1 else 'y'}{where}"]
    if kind == "minLength":
        return [f"{path}: must not be empty"]
    return [f"{path}: {error.message}{where}"]


def _range(schema: dict) -> str:
    low = schema.get("minimum", schema.get("exclusiveMinimum"))
    high = schema.get("maximum", schema.get("exclusiveMaximum"))
    if low is None or high is None:
        return ""
    left = "[" if "minimum" in schema else "("
    right = "]" if "maximum" in schema else ")"
    return f" (allowed: {left}{low!r}, {high!r}{right})"


def _condition(error: ValidationError, root: dict) -> str:
    """' when <key> is <value>' for an error raised by the `then` of an if/then, else ''."""
    schema_path = list(error.absolute_schema_path)
    if "then" not in schema_path:
        return ""
    node: Any = root
    for part in schema_path[:len(schema_path) - 1 - schema_path[::-1].index("then")]:
        if part != "$ref":
            node = node[part] if isinstance(node, list) else _resolve(node, root)[part]
    condition = _resolve(node, root).get("if", {})
    terms = [f"{_dotted([*error.absolute_path, key])} is {_show(sub['const'])}"
             for key, sub in condition.get("properties", {}).items() if "const" in sub]
    return f" when {' and '.join(terms)}" if terms else " by a condition"


# --- checks that JSON Schema cannot express ------------------------------------------------------------------

def _cross_checks(config: Any) -> list[str]:
    """Relations between keys: window order, each task's subject defined, one recording per task, the ratio
    search's space, levels and limits, Nyquist, the EMG comparison's subject and weights."""
    if not isinstance(config, Mapping):
        return []
    problems = []
    rec = _get(config, "recordings") or {}
    files = _get(rec, "files") or {}
    subjects, tasks = _get(files, "subjects") or {}, _get(files, "tasks") or {}
    for sid, subject in subjects.items():
        for trial in ("static", "functional"):
            problems += _window_problem(f"recordings.files.subjects.{sid}.{trial}.window_s",
                                        _get(subject, trial, "window_s"))
    for task, entry in tasks.items():
        problems += _window_problem(f"recordings.files.tasks.{task}.window_s", _get(entry, "window_s"))
        who = _get(entry, "subject")
        if isinstance(who, str) and isinstance(subjects, Mapping) and who not in subjects:
            problems.append(f"recordings.files.tasks.{task}.subject: {who!r} is not a subject of "
                            f"recordings.files.subjects (defined: {_words(subjects) or 'none'})")
    if _get(rec, "source") == "files" and isinstance(tasks, Mapping) and tasks:
        for task in _get(config, "tasks") or []:
            if isinstance(task, str) and task not in tasks:
                problems.append(f"recordings.files.tasks.{task}: missing, tasks lists {task!r} "
                                f"but no recording is given for it")
    r_q, levels = _get(config, "rsm", "ratio", "r_Q"), _get(config, "rsm", "ratio", "levels")
    if isinstance(r_q, list) and len(r_q) == 2 and all(map(_is_number, r_q)) and not r_q[0] < r_q[1]:
        problems.append(f"rsm.ratio.r_Q: the lower bound {r_q[0]!r} must be below the upper bound {r_q[1]!r}")
    if isinstance(levels, int) and not isinstance(levels, bool) and levels % 2 == 0:
        problems.append(f"rsm.ratio.levels: {levels!r} must be odd, so that the centre is one of the levels")
    for factor, limits in (_get(config, "rsm", "ratio", "limits") or {}).items():
        if not (isinstance(limits, list) and len(limits) == 2 and all(map(_is_number, limits))):
            continue
        if not limits[0] < limits[1]:
            problems.append(f"rsm.ratio.limits.{factor}: the lower limit {limits[0]!r} must be below the upper "
                            f"limit {limits[1]!r}")
        elif factor == "r_Q" and isinstance(r_q, list) and len(r_q) == 2 and all(map(_is_number, r_q)) and not (
                limits[0] <= r_q[0] and r_q[1] <= limits[1]):
            problems.append(f"rsm.ratio.limits.r_Q: {limits!r} must hold the initial space rsm.ratio.r_Q {r_q!r}")
    problems += _emg_problems(config)
    problems += _markerset_problems(config)
    rate, cutoff = _get(rec, "synthetic", "rate_hz"), _get(config, "kinematics", "filter", "cutoff_hz")
    if _get(rec, "source") == "synthetic" and _is_number(rate) and _is_number(cutoff) and cutoff >= rate / 2:
        problems.append(f"kinematics.filter.cutoff_hz: {cutoff!r} Hz must be below half the sampling rate "
                        f"recordings.synthetic.rate_hz ({rate!r} Hz), i.e. below {rate / 2!r} Hz")
    return problems


def _emg_problems(config: Mapping) -> list[str]:
    """The EMG comparison: its window's order and band-pass edges always; when enabled, a real-data study whose
    subjects include the recording's, and weights that exist for every cost it solves."""
    emg = _get(config, "emg") or {}
    problems = _window_problem("emg.recording.window_s", _get(emg, "recording", "window_s"))
    low, high = _get(emg, "envelope", "band_low_hz"), _get(emg, "envelope", "band_high_hz")
    if _is_number(low) and _is_number(high) and not low < high:
        problems.append(f"emg.envelope.band_low_hz: {low!r} Hz must be below band_high_hz ({high!r} Hz)")
    if _get(emg, "enabled") is not True:
        return problems
    rec = _get(config, "recordings") or {}
    subjects = _get(rec, "files", "subjects") or {}
    who = _get(emg, "recording", "subject")
    if _get(rec, "source") != "files":
        problems.append("emg.enabled: the EMG comparison needs recordings.source: files (real recordings)")
    elif isinstance(who, str) and who not in subjects:
        problems.append(f"emg.recording.subject: {who!r} is not a subject of recordings.files.subjects "
                        f"(defined: {_words(subjects) or 'none'})")
    weights = _get(emg, "weights")
    if weights == "forces":
        weights = _get(config, "forces", "weights")
    if weights == "ratio" and "ratio" not in (_get(config, "rsm", "parametrisation") or []):
        problems.append("emg.weights: ratio weights need rsm.parametrisation to list ratio")
    if weights in ("calibration", "ratio"):
        calibrated = _get(config, "rsm", "step2", "costs") or []
        missing = [c for c in _get(emg, "costs") or [] if isinstance(c, str) and c not in calibrated]
        if missing:
            problems.append(f"emg.costs: {', '.join(missing)} not calibrated (rsm.step2.costs calibrates "
                            f"{', '.join(map(str, calibrated)) or 'none'}); add the cost there or set emg.weights: "
                            f"study")
    return problems


def _markerset_problems(config: Mapping) -> list[str]:
    """Every marker set the config names (the synthetic generator's, each subject's) exists and passes the checks of
    exomuscle.recordings.markerset.load_markerset, the same for a committed stem and for a file named by path
    (relative to data_root, or absolute); a problem names the key and the file."""
    import re

    from exomuscle.recordings.markerset import committed_markersets, is_markerset_path, load_markerset, markerset_file

    rec = _get(config, "recordings") or {}
    refs = {"recordings.synthetic.markerset": _get(rec, "synthetic", "markerset")}
    subjects = _get(rec, "files", "subjects")
    if isinstance(subjects, Mapping):
        refs.update({f"recordings.files.subjects.{sid}.markerset": _get(s, "markerset") for sid, s in subjects.items()})
    data_root = _get(config, "data_root")
    data_root = data_root if isinstance(data_root, str) else None
    problems = []
    for key, ref in refs.items():
        if not isinstance(ref, str) or not re.match(_MARKERSET_PATTERN, ref):
            continue  # absent, or already reported by the schema
        path = markerset_file(ref, data_root)
        if not is_markerset_path(ref) and not path.is_file():
            problems.append(f"{key}: {ref!r} is not a committed marker set (resources/markersets has "
                            f"{', '.join(committed_markersets())}); name a file of your own by its path, ending in "
                            f".yaml or .yml (relative to data_root, or absolute)")
            continue
        where = "" if str(path) == ref else f" ({ref} relative to data_root {data_root})"
        if not path.is_file():
            problems.append(f"{key}: {path}{where} does not exist")
            continue
        try:
            load_markerset(path)
        except (OSError, ValueError) as exc:
            problems.append(f"{key}: {exc}")
    return problems


def _window_problem(path: str, window: Any) -> list[str]:
    if isinstance(window, list) and len(window) == 2 and all(map(_is_number, window)) and window[1] <= window[0]:
        return [f"{path}: end {window[1]!r} s must be after start {window[0]!r} s"]
    return []


def _get(node: Any, *keys: str) -> Any:
    for key in keys:
        if not isinstance(node, Mapping):
            return None
        node = node.get(key)
    return node


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)
