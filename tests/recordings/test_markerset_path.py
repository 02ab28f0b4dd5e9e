"""A marker set named by path (a lab's own file, relative to data_root or absolute) loads and is checked exactly as a
committed one named by its stem; a broken or missing file is refused naming the file and the config key."""
from __future__ import annotations

import copy
import shutil
from pathlib import Path

import pytest
import yaml
from exomuscle.core.config import ConfigError, validate
from exomuscle.core.resources import resource
from exomuscle.recordings.markerset import committed_markersets, load_markerset, markerset_file

KEY = "recordings.files.subjects.S1.markerset"


def files_study(markerset: str, data_root: Path | str) -> dict:
    """A one-subject real-data study whose subject names `markerset` (the recordings need not exist to validate)."""
    return {"data_root": str(data_root), "tasks": ["efe"], "recordings": {"source": "files", "files": {
        "subjects": {"S1": {"sex": "female", "mass_kg": 60.0, "height_m": 1.65, "markerset": markerset,
                            "static": {"file": "lab/static.c3d"}}},
        "tasks": {"efe": {"subject": "S1", "file": "lab/efe.c3d"}}}}}


def problems(config: dict) -> list[str]:
    with pytest.raises(ConfigError) as info:
        validate(config)
    return info.value.problems


def own_copy(stem: str, folder: Path, name: str = "our_lab_arm.yaml") -> Path:
    """A committed marker set's content under another file name, in a folder of one's own."""
    folder.mkdir(parents=True, exist_ok=True)
    return Path(shutil.copy(resource("markersets", f"{stem}.yaml"), folder / name))


def write_broken(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load(resource("markersets", "wu_bioptim.yaml").read_text())
    edit(data["markers"])
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_the_committed_marker_sets_pass_the_loaders_checks():
    assert committed_markersets() == ["adl_freitas", "pyomeca_box_lift", "study_29", "wu_bioptim"]
    for stem in committed_markersets():
        ms = load_markerset(stem)
        assert ms["name"] == stem and len(ms["markers"]) >= 20


@pytest.mark.parametrize("stem", ["wu_bioptim", "adl_freitas"])  # adl_freitas has virtual markers
def test_a_copy_named_by_absolute_or_data_root_relative_path_is_the_committed_marker_set(tmp_path, stem):
    committed = load_markerset(stem)
    own = own_copy(stem, tmp_path / "lab" / "markersets")
    by_absolute = load_markerset(str(own))
    by_relative = load_markerset("markersets/our_lab_arm.yaml", data_root=tmp_path / "lab")
    assert markerset_file("markersets/our_lab_arm.yaml", tmp_path / "lab") == own
    assert markerset_file(str(own), "/elsewhere") == own  # absolute: as it is, whatever data_root says
    assert by_absolute == committed and by_relative == committed
    raw = yaml.safe_load(resource("markersets", f"{stem}.yaml").read_text())
    assert by_absolute["name"] == stem and by_absolute["markers"] == raw["markers"] and len(raw["markers"]) >= 20
    assert by_relative.get("virtual") == raw.get("virtual")


def test_the_name_defaults_to_the_files_stem(tmp_path):
    data = yaml.safe_load(resource("markersets", "study_29.yaml").read_text())
    del data["name"]
    path = tmp_path / "arm29.yml"
    path.write_text(yaml.safe_dump(data))
    ms = load_markerset(str(path))
    assert ms["name"] == "arm29" and ms["markers"] == load_markerset("study_29")["markers"]


@pytest.mark.parametrize("edit, message", [
    (lambda m: m["ULNA"].pop("position"), "marker ULNA: missing field 'position' (required: segment, position)"),
    (lambda m: m["ULNA"].pop("segment"), "marker ULNA: missing field 'segment'"),
    (lambda m: m["ULNA"].update(segment="forearm"), "marker ULNA: segment 'forearm' is not one of"),
    (lambda m: m["ULNA"].update(position=[0.1, 0.2]), "marker ULNA: position must be three numbers in metres"),
    (lambda m: m["ULNA"].update(requried=True), "marker ULNA: unknown field(s) ['requried']"),
    (lambda m: m["ULNA"].update(required="yes"), "marker ULNA: required must be true or false"),
])
def test_a_broken_marker_set_is_refused_naming_the_file_and_marker(tmp_path, edit, message):
    path = write_broken(tmp_path, edit)
    with pytest.raises(ValueError) as err:
        load_markerset(str(path))
    assert str(err.value).startswith(f"{path}: ") and message in str(err.value)
    found = problems(files_study(str(path), tmp_path))  # and at start-up, under the key that names it
    assert len(found) == 1 and found[0].startswith(f"{KEY}: {path}: ") and message in found[0]


def test_a_missing_file_names_the_key_and_the_file(tmp_path):
    missing = tmp_path / "nowhere" / "arm.yaml"
    assert problems(files_study(str(missing), tmp_path)) == [f"{KEY}: {missing} does not exist"]
    assert problems(files_study("markersets/arm.yml", tmp_path)) == [
        f"{KEY}: {tmp_path / 'markersets/arm.yml'} (markersets/arm.yml relative to data_root {tmp_path}) "
        f"does not exist"]
    with pytest.raises(FileNotFoundError, match=f"marker set {missing} does not exist"):
        load_markerset(str(missing))


def test_a_stem_that_is_not_committed_lists_the_committed_ones(tmp_path):
    committed = "adl_freitas, pyomeca_box_lift, study_29, wu_bioptim"
    found = problems(files_study("wu", tmp_path))
    assert len(found) == 1 and found[0].startswith(
        f"{KEY}: 'wu' is not a committed marker set (resources/markersets has {committed}); name a file of your own "
        f"by its path")
    with pytest.raises(FileNotFoundError, match=f"resources/markersets has {committed}"):
        load_markerset("wu")


def test_a_reference_neither_stem_nor_yaml_path_is_refused_by_the_schema(tmp_path):
    found = problems(files_study("lab/arm.json", tmp_path))
    assert found == [f"{KEY}: 'lab/arm.json' is not allowed (a committed marker set's stem (letters, digits, _ and -) "
                     f"or the path of a marker-set file, ending in .yaml or .yml)"]


def test_own_marker_sets_validate_by_path_for_subjects_and_the_synthetic_generator(tmp_path):
    own_copy("wu_bioptim", tmp_path / "lab")
    relative = files_study("lab/our_lab_arm.yaml", tmp_path)
    assert validate(relative)["recordings"]["files"]["subjects"]["S1"]["markerset"] == "lab/our_lab_arm.yaml"
    absolute = files_study(str(tmp_path / "lab" / "our_lab_arm.yaml"), "/no/such/data_root")
    validate(absolute)
    synthetic = {"data_root": str(tmp_path), "recordings": {"synthetic": {"markerset": "lab/missing.yaml"}}}
    assert problems(synthetic) == [f"recordings.synthetic.markerset: {tmp_path / 'lab/missing.yaml'} "
                                   f"(lab/missing.yaml relative to data_root {tmp_path}) does not exist"]
    synthetic["recordings"]["synthetic"]["markerset"] = "lab/our_lab_arm.yaml"
    validate(copy.deepcopy(synthetic))


def test_the_readmes_own_recordings_config_validates_with_its_marker_set_beside_the_recordings(tmp_path):
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = readme[readme.index("## Your own recordings"):readme.index("## Outputs")]
    example = yaml.safe_load(section.split("```yaml\n")[1].split("```")[0])
    assert example["data_root"] == "/data/my_lab"
    own_copy("wu_bioptim", tmp_path / "markersets", "our_arm.yaml")
    config = validate(dict(example, data_root=str(tmp_path)))
    assert config["recordings"]["files"]["subjects"]["s01"]["markerset"] == "markersets/our_arm.yaml"
    assert problems(example) == ["recordings.files.subjects.s01.markerset: /data/my_lab/markersets/our_arm.yaml "
                                 "(markersets/our_arm.yaml relative to data_root /data/my_lab) does not exist"]


def test_the_worked_example_config_names_its_marker_set_by_absolute_path_and_validates(tmp_path):
    repo = Path(__file__).resolve().parents[2]
    example = yaml.safe_load((repo / "config" / "own_recordings_example.yaml").read_text())
    subject = example["recordings"]["files"]["subjects"]["martin"]
    assert subject["markerset"] == "/tmp/my_lab/martin_markers.yaml"  # the README's `cp` puts it there
    assert "/tmp/my_lab/martin_markers.yaml" in (repo / "README.md").read_text()
    own = own_copy("wu_bioptim", tmp_path, "martin_markers.yaml")  # the same copy, without writing to /tmp/my_lab
    subject["markerset"] = str(own)
    config = validate(example)
    assert config["study"] == "own_example" and config["tasks"] == ["efe"]
    shared = repo.parent / "shared"
    if (shared / "motion").is_dir():  # the recordings it names, under the repository's ../shared
        files = [subject["static"]["file"], example["recordings"]["files"]["tasks"]["efe"]["file"]]
        assert all((shared / f).is_file() for f in files), files
