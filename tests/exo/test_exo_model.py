"""The study's device as data: its mobility count, its JSON round trip, its dimensions and its assembly along the
tasks (neither over- nor under-constrained, the loop closed to Newton's tolerance)."""
import numpy as np
import pytest
from exo_fixtures import study  # noqa: F401  (fixture)
from exomuscle.exo.device.architecture import DIRECT, study_device
from exomuscle.exo.device.assembly import check_assembly
from exomuscle.exo.device.definition import Device
from exomuscle.exo.device.dimensions import DIMENSIONS, anthropometry, initial_dimensions
from exomuscle.recordings.synthetic import joint_trajectory


def test_the_mobility_count_of_the_study_device(study, model):
    device, sdev, _ = study
    assert device.mobility() == {"coordinates": 14, "loop_equations": 14, "added_degrees_of_freedom": 0,
                                 "equations_per_cut": {"upper_arm_brace": 6, "forearm_brace": 6, "four_bar": 2},
                                 "motors": 5}
    assert [j.study_index for j in device.joints] == list(range(1, 15))
    motorised = sorted(device.joint_index(m.joint) + 1 for m in device.motors)
    assert motorised == [5, 6, 7, 9, 14]  # Figure 5.1: q_E,5-7,9,14
    assert (sdev.n_u, sdev.n_v, sdev.n_h) == (12, 14, 14)
    direct = study_device(model, flexion_drive=DIRECT, inertia={})
    assert direct.mobility()["coordinates"] == direct.mobility()["loop_equations"] == 12


def test_the_device_round_trips_through_json(study, tmp_path):
    device, _, _ = study
    device.to_json(tmp_path / "device.json")
    assert Device.from_json(tmp_path / "device.json") == device


def test_dimensions_start_from_the_subjects_ratios(model):
    measured = anthropometry(model)
    assert measured["humerus_length"] == pytest.approx(0.3206, abs=1e-4)  # GH to elbow centre, 1.93 m subject
    dims = initial_dimensions(model)
    assert set(dims) == set(DIMENSIONS)
    for d in dims.values():
        assert d.value == pytest.approx(d.ratio * measured[d.measurement])
    assert initial_dimensions(model, {"crank_length": 0.1})["crank_length"].value == 0.1
    with pytest.raises(KeyError, match="unknown device dimensions"):
        initial_dimensions(model, {"l_17": 0.1})


@pytest.mark.parametrize("task", ["es", pytest.param("zc", marks=pytest.mark.slow),
                                  pytest.param("ar", marks=pytest.mark.slow)])
def test_the_loop_is_square_regular_and_closed_along_a_task(study, model, task):
    _, _, loop = study
    _, q = joint_trajectory(model, task, 100.0)
    report = check_assembly(loop, q)
    summary = report.summary()
    print(task, summary)  # pytest -s: the residual and condition numbers along the task
    assert report.square and report.ok, report.frames[~report.frames["in_range"]]
    assert summary["max_residual"] < 1e-9
    assert summary["max_condition"] < 1e3


def test_the_reference_assembly_closes_at_zero(study, model):
    device, sdev, _ = study
    assert np.abs(np.asarray(sdev.loop(model.neutral, np.zeros(device.n_q)))).max() < 1e-14
