"""The configuration layer: the shipped study validates, and every kind of mistake is reported readably."""
from __future__ import annotations

import copy
import re
from pathlib import Path

import pytest
import yaml
from exomuscle.core import vocabulary
from exomuscle.core.config import SCHEMA_PATH, ConfigError, load_config, load_schema, section, validate
from jsonschema import Draft202012Validator

ROOT = Path(__file__).resolve().parents[2]
CONFIG_PATH = ROOT / "config" / "config.yaml"


@pytest.fixture(scope="module")
def schema() -> dict:
    return load_schema()


@pytest.fixture
def config() -> dict:
    return yaml.safe_load(CONFIG_PATH.read_text())


def problems(config: dict, schema: dict) -> list[str]:
    with pytest.raises(ConfigError) as info:
        validate(config, schema)
    assert str(info.value).count("\n") == len(info.value.problems)   # header + one line per problem
    return info.value.problems


def only(config: dict, schema: dict) -> str:
    found = problems(config, schema)
    assert len(found) == 1, found
    return found[0]


def minimal_files_study(config: dict) -> dict:
    config = copy.deepcopy(config)
    config["tasks"] = ["efe"]
    config["recordings"]["source"] = "files"
    config["recordings"]["files"] = {
        "subjects": {"SLT_RD": {"sex": "male", "mass_kg": 75.0, "height_m": 1.80, "markerset": "wu_bioptim",
                                "static": {"file": "motion/bioptim_exo_wu_adl/martin_statique.c3d"}}},
        "tasks": {"efe": {"subject": "SLT_RD", "file": "motion/bioptim_exo_wu_adl/martin_dynamique.c3d",
                          "window_s": [1.0, 6.5]}},
    }
    return config


# --- the schema itself ---------------------------------------------------------------------------------------

def test_schema_is_a_valid_draft_2020_12_schema(schema):
    Draft202012Validator.check_schema(schema)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert SCHEMA_PATH == ROOT / "config" / "schema.yaml"


def _walk(node, path="$"):
    """Yield (path, subschema) for every property and mapping-value schema, at every level."""
    if isinstance(node, dict):
        for name, sub in node.get("properties", {}).items():
            yield f"{path}.properties.{name}", sub
        if isinstance(node.get("additionalProperties"), dict):
            yield f"{path}.additionalProperties", node["additionalProperties"]
        for key, sub in node.items():
            yield from _walk(sub, f"{path}.{key}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            yield from _walk(sub, f"{path}[{i}]")


def test_every_property_has_a_description(schema):
    walked = list(_walk(schema))
    assert len(walked) > 60
    missing = [p for p, sub in walked if not str(sub.get("description", "")).strip()]
    assert not missing


def test_every_object_is_closed_or_a_mapping_of_closed_objects(schema):
    def objects(node):
        if isinstance(node, dict):
            if node.get("type") == "object":
                yield node
            for sub in node.values():
                yield from objects(sub)
        elif isinstance(node, list):
            for sub in node:
                yield from objects(sub)
    for obj in objects(schema):
        assert "additionalProperties" in obj, obj.get("description")


def test_defaults_are_the_shipped_values(schema, config):
    def compare(node, value, path):
        for name, sub in node.get("properties", {}).items():
            if name in value and "default" in sub and not isinstance(value[name], dict):
                assert sub["default"] == value[name], path + name
            if isinstance(value.get(name), dict):
                compare(sub, value[name], f"{path}{name}.")
    compare(schema, config, "")


def test_schema_enumerations_are_the_vocabulary(schema):
    """The schema is static JSON, so it spells the study's words out; they must be core.vocabulary's."""
    props = schema["properties"]
    assert schema["$defs"]["task"]["enum"] == list(vocabulary.TASKS)
    assert props["tasks"]["default"] == list(vocabulary.TASKS)
    tasks = props["recordings"]["properties"]["files"]["properties"]["tasks"]["properties"]
    assert list(tasks) == list(vocabulary.TASKS)
    subject = schema["$defs"]["recorded_subject"]["properties"]
    assert [t for t in subject if t in ("static", "functional")] == list(vocabulary.CALIBRATION_TRIALS)
    step2 = props["rsm"]["properties"]["step2"]["properties"]["costs"]
    assert step2["items"]["enum"] == list(vocabulary.COSTS) and step2["default"] == list(vocabulary.COSTS)
    parametrisation = props["rsm"]["properties"]["parametrisation"]
    assert parametrisation["items"]["enum"] == list(vocabulary.PARAMETRISATIONS)
    assert parametrisation["default"][0] == "weights"  # the study's is the calibration's
    study_weights = props["ocp"]["properties"]["study_weights"]["properties"]
    assert [k for k in study_weights if k != "task"] == list(vocabulary.VARIANTS)
    for variant in vocabulary.VARIANTS:
        assert study_weights[variant]["required"] == list(vocabulary.WEIGHTS), variant
        assert list(study_weights[variant]["properties"]) == list(vocabulary.WEIGHTS), variant
        assert list(study_weights[variant]["default"]) == list(vocabulary.WEIGHTS), variant


# --- the shipped config --------------------------------------------------------------------------------------

def test_shipped_config_validates_unchanged(schema, config):
    original = copy.deepcopy(config)
    assert validate(config, schema) == original
    assert config == original                       # the caller's dict is not modified
    assert load_config(CONFIG_PATH) == original     # and the default schema path works


def test_load_config_deep_merges_overrides():
    config = load_config(CONFIG_PATH, {"kinematics": {"filter": {"cutoff_hz": 8.0}}})
    assert config["kinematics"]["filter"] == {"cutoff_hz": 8.0, "order": 4}
    assert config["kinematics"]["ik"]["max_iterations"] == 100


def test_keys_come_in_the_schema_order_whatever_order_they_were_set_in(config, schema):
    """Snakemake compares params by repr: the same values must give the same dicts, in the same order."""
    shuffled = {"ocp": {"ipopt": {"max_iter": 3000, "tol": 1.0e-6}, "n_intervals": 50},
                "tasks": config["tasks"], "study": config["study"]}
    ocp = validate(shuffled, schema)["ocp"]
    assert list(ocp) == list(schema["properties"]["ocp"]["properties"])
    assert list(ocp["ipopt"]) == list(schema["properties"]["ocp"]["properties"]["ipopt"]["properties"])
    assert repr(ocp) == repr(validate(config, schema)["ocp"])
    weights = {"C7": 2.0, "ACR": 0.5}  # a mapping keeps its own order
    marked = validate({"kinematics": {"ik": {"marker_weights": weights}}}, schema)
    assert list(marked["kinematics"]["ik"]["marker_weights"]) == ["C7", "ACR"]


def test_snakemake_command_line_overrides_are_coerced(config, schema):
    """`--config key={...}` parses nested values as strings; they must still validate as numbers."""
    from snakemake.cli import parse_config
    from snakemake.utils import update_config

    update_config(config, parse_config(["kinematics={filter: {cutoff_hz: 8}, ik: {tolerance: 1e-8}}",
                                        "report={dpi: 300}", "tasks=[efe, ar]"]))
    out = validate(config, schema)
    assert out["kinematics"]["filter"]["cutoff_hz"] == 8 and out["kinematics"]["ik"]["tolerance"] == 1e-8
    assert out["report"]["dpi"] == 300 and out["tasks"] == ["efe", "ar"]
    assert out["kinematics"]["calibration"]["relocate_markers"] is True


# --- one mistake of each kind --------------------------------------------------------------------------------

def test_unknown_key_names_path_and_allowed_keys(config, schema):
    config["recordings"]["synthetic"]["nosie_mm"] = 2.0
    message = only(config, schema)
    assert message.startswith("recordings.synthetic.nosie_mm: unknown key")
    assert "did you mean noise_mm?" in message
    assert "allowed: seed, rate_hz, markerset, noise_mm," in message


def test_unknown_top_level_section(config, schema):
    config["ocpp"] = {}
    assert only(config, schema).startswith("ocpp: unknown key")


def test_wrong_type(config, schema):
    config["subject"]["mass_kg"] = "ninety"
    assert only(config, schema) == "subject.mass_kg: expected a number, got 'ninety'"


def test_wrong_type_integer_and_boolean(config, schema):
    config["kinematics"]["filter"]["order"] = 2.5
    config["kinematics"]["calibration"]["relocate_markers"] = "sometimes"
    assert problems(config, schema) == [
        "kinematics.calibration.relocate_markers: expected true or false, got 'sometimes'",
        "kinematics.filter.order: expected a whole number, got 2.5",
    ]


def test_out_of_range_value_gives_bounds(config, schema):
    config["kinematics"]["filter"]["cutoff_hz"] = 0.0
    message = only(config, schema)
    assert message.startswith("kinematics.filter.cutoff_hz: 0.0 is below the minimum 0.1")
    assert "[0.1, 50]" in message


def test_exclusive_minimum(config, schema):
    config["kinematics"]["ik"]["tolerance"] = 0
    assert only(config, schema).startswith("kinematics.ik.tolerance: 0 must be greater than 0")


def test_above_maximum(config, schema):
    config["recordings"]["synthetic"]["noise_mm"] = 12
    assert only(config, schema).startswith("recordings.synthetic.noise_mm: 12 is above the maximum 10")


def test_bad_enum_lists_allowed_values(config, schema):
    config["tasks"] = ["efe", "es", "xx"]
    assert only(config, schema) == "tasks[2]: 'xx' is not one of efe, es, zc, ar"


def test_bad_enum_suggests_the_close_value(config, schema):
    config["subject"]["sex"] = "femal"
    assert only(config, schema) == "subject.sex: 'femal' is not one of male, female (did you mean female?)"


def test_duplicated_task(config, schema):
    config["tasks"] = ["efe", "es", "efe"]
    message = only(config, schema)
    assert message.startswith("tasks: efe listed more than once")


def test_empty_task_list(config, schema):
    config["tasks"] = []
    assert only(config, schema) == "tasks: needs at least 1 item, got 0"


def test_bad_identifier(config, schema):
    config["study"] = "my study"
    message = only(config, schema)
    assert message.startswith("study: 'my study' is not allowed") and "letters, digits" in message


def test_empty_file_is_reported(schema):
    assert only(None, schema).startswith("(top level): expected a mapping")


def test_several_errors_are_all_reported(config, schema):
    config["recordings"]["synthetic"]["nosie_mm"] = 1.0
    config["subject"]["mass_kg"] = "ninety"
    config["kinematics"]["filter"]["cutoff_hz"] = 0.0
    config["tasks"] = ["efe", "xx", "efe"]
    config["report"]["dpi"] = 5000
    found = problems(config, schema)
    paths = [p.split(":")[0] for p in found]
    assert paths == sorted(["recordings.synthetic.nosie_mm", "subject.mass_kg", "kinematics.filter.cutoff_hz",
                            "tasks[1]", "tasks", "report.dpi"])


def test_nyquist_cross_check(config, schema):
    config["recordings"]["synthetic"]["rate_hz"] = 10
    message = only(config, schema)
    assert message.startswith("kinematics.filter.cutoff_hz: 6.0 Hz must be below half")


# --- defaults ------------------------------------------------------------------------------------------------

def test_missing_leaf_gets_its_default(config, schema):
    del config["kinematics"]["filter"]["order"]
    assert validate(config, schema)["kinematics"]["filter"]["order"] == 4


def test_missing_section_gets_its_defaults(config, schema):
    del config["report"]
    assert validate(config, schema)["report"] == {"dpi": 120}


def test_missing_nested_sections_are_rebuilt(config, schema):
    del config["kinematics"]
    out = validate(config, schema)
    assert out["kinematics"] == yaml.safe_load(CONFIG_PATH.read_text())["kinematics"]


def test_fill_defaults_can_be_switched_off(config, schema):
    del config["report"]
    assert "report" not in validate(config, schema, fill_defaults=False)


def test_empty_config_becomes_the_default_study(config, schema):
    assert validate({}, schema) == config


# --- the real-data branch ------------------------------------------------------------------------------------

def test_files_source_requires_files(config, schema):
    config["recordings"]["source"] = "files"
    assert only(config, schema) == "recordings.files: missing (required when recordings.source is 'files')"


def test_minimal_files_study_passes(config, schema):
    study = minimal_files_study(config)
    assert validate(study, schema)["recordings"]["files"] == study["recordings"]["files"]


def test_full_files_entry_passes(config, schema):
    study = minimal_files_study(config)
    study["tasks"] = ["efe", "zc"]
    study["recordings"]["files"]["subjects"]["SLT_RD"].update(
        age_y=30, units="mm", note="public stand-in",
        functional={"file": "motion/bioptim_exo_wu_adl/martin_dynamique.c3d", "window_s": [0, 20]})
    study["recordings"]["files"]["tasks"]["zc"] = {
        "subject": "SLT_RD", "file": "motion/bioptim_exo_wu_adl/F0_tete_05.c3d", "units": "mm",
        "substitute_for": "no public zip-your-coat recording: hand to head is the nearest ADL",
        "published": {"file": "motion/bioptim_exo_wu_adl/WU_INVERSE_KINEMATICS_F0_tete_05_q.txt",
                      "format": "biorbd_q"}}
    validate(study, schema)


def test_files_study_mistakes(config, schema):
    study = minimal_files_study(config)
    files = study["recordings"]["files"]
    files["subjects"]["SLT_RD"]["sex"] = "m"
    del files["subjects"]["SLT_RD"]["static"]
    files["subjects"]["bad id"] = {"sex": "male", "mass_kg": 70, "height_m": 1.7, "markerset": "wu_bioptim",
                                   "static": {"file": "s.c3d"}}
    files["tasks"]["efe"]["window_s"] = [6.5, 1.0]
    files["tasks"]["efe"]["published"] = {"file": "q.txt", "format": "opensim"}
    files["tasks"]["zip"] = {"subject": "SLT_RD", "file": "z.c3d"}
    found = problems(study, schema)
    assert "recordings.files.subjects.SLT_RD.static: missing (required)" in found
    assert "recordings.files.subjects.SLT_RD.sex: 'm' is not one of male, female" in found
    assert any(p.startswith("recordings.files.subjects: key 'bad id' is not a valid name") for p in found)
    assert "recordings.files.tasks.efe.published.format: 'opensim' is not one of biorbd_q, adl_angles" in found
    assert "recordings.files.tasks.efe.window_s: end 1.0 s must be after start 6.5 s" in found
    assert any(p.startswith("recordings.files.tasks.zip: unknown key (allowed: efe, es, zc, ar)") for p in found)
    assert len(found) == 6


def test_files_study_cross_references(config, schema):
    study = minimal_files_study(config)
    study["tasks"] = ["efe", "ar"]
    study["recordings"]["files"]["tasks"]["efe"]["subject"] = "S2"
    found = problems(study, schema)
    assert found == [
        "recordings.files.tasks.ar: missing, tasks lists 'ar' but no recording is given for it",
        "recordings.files.tasks.efe.subject: 'S2' is not a subject of recordings.files.subjects (defined: SLT_RD)",
    ]


def test_emg_cross_checks(config, schema):
    config["emg"]["enabled"] = True
    assert problems(config, schema) == ["emg.enabled: the EMG comparison needs recordings.source: files (real "
                                        "recordings)"]
    study = minimal_files_study(config)
    study["emg"].update(enabled=True, costs=["cr", "wen"])
    study["rsm"]["step2"]["costs"] = ["cr"]
    study["emg"]["recording"]["window_s"] = [4.0, 1.5]
    study["emg"]["envelope"]["band_low_hz"] = 500.0
    assert problems(study, schema) == [
        "emg.costs: wen not calibrated (rsm.step2.costs calibrates cr); add the cost there or set emg.weights: study",
        "emg.envelope.band_low_hz: 500.0 Hz must be below band_high_hz (450.0 Hz)",
        "emg.recording.subject: 'Daphnee' is not a subject of recordings.files.subjects (defined: SLT_RD)",
        "emg.recording.window_s: end 1.5 s must be after start 4.0 s",
    ]
    study = minimal_files_study(config)
    study["recordings"]["files"]["subjects"]["Daphnee"] = study["recordings"]["files"]["subjects"]["SLT_RD"]
    study["emg"].update(enabled=True, weights="ratio")
    study["rsm"]["parametrisation"] = ["weights"]
    assert problems(study, schema) == ["emg.weights: ratio weights need rsm.parametrisation to list ratio"]
    study["emg"]["weights"] = "study"
    validate(study, schema)


def test_ratio_search_space_and_levels(config, schema):
    config["rsm"]["ratio"]["r_Q"] = [-4.0, -8.0]
    config["rsm"]["ratio"]["levels"] = 6
    assert problems(config, schema) == [
        "rsm.ratio.levels: 6 must be odd, so that the centre is one of the levels",
        "rsm.ratio.r_Q: the lower bound -4.0 must be below the upper bound -8.0",
    ]
    config["rsm"]["ratio"]["levels"] = 5
    config["rsm"]["ratio"]["r_Q"] = [-8.0, -4.0]
    config["rsm"]["ratio"]["scales"]["iter"] = "sqrt"
    assert only(config, schema).startswith("rsm.ratio.scales.iter:")
    config["rsm"]["ratio"]["scales"]["iter"] = "auto"
    config["rsm"]["ratio"]["limits"] = {"r_Q": [-6.0, 2.0], "r_Mu": [0.0, -20.0]}
    assert problems(config, schema) == [
        "rsm.ratio.limits.r_Mu: the lower limit 0.0 must be below the upper limit -20.0",
        "rsm.ratio.limits.r_Q: [-6.0, 2.0] must hold the initial space rsm.ratio.r_Q [-8.0, -4.0]",
    ]


# --- section and the README ----------------------------------------------------------------------------------

def test_section_returns_a_deep_copy(config):
    ik = section(config, "kinematics", "ik")
    ik["marker_weights"]["C7"] = 2.0
    assert config["kinematics"]["ik"]["marker_weights"] == {}
    assert section(config, "dynamics") == {"gravity_m_s2": 9.81}


def test_section_names_the_missing_path(config):
    with pytest.raises(KeyError, match=re.escape("kinematics.ikk")):
        section(config, "kinematics", "ikk", "tolerance")


def test_readme_documents_every_top_level_section(schema):
    readme = (ROOT / "config" / "README.md").read_text()
    headings = set(re.findall(r"^#+ `([a-z_]+)`", readme, flags=re.MULTILINE))
    assert set(schema["properties"]) <= headings
