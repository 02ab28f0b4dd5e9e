"""The geometric customisation (Eq. 5.1-5.3): the parametric device is the built one, a one-dimension one-frame
case lands on its hand-computed optimum, and the customised study device closes along every task, in range and
clear of the body."""
import casadi as ca
import numpy as np
import pytest
from exomuscle.exo.customisation.problem import Customisation, CustomisationSettings, cut_errors
from exomuscle.exo.customisation.proximity import BodyVolumes
from exomuscle.exo.customisation.stage import customised_dimensions, penalised_check, subsample, worst_of_runs
from exomuscle.exo.device.architecture import parametric_device, study_device
from exomuscle.exo.device.assembly import check_assembly
from exomuscle.exo.device.dimensions import DIMENSIONS, dimension_values, initial_dimensions
from exomuscle.exo.device.loop import Loop
from exomuscle.exo.device.symbolic import SymbolicDevice
from exomuscle.recordings.synthetic import joint_trajectory

NAMES = list(DIMENSIONS)


def test_the_parametric_device_is_the_built_one_at_any_dimensions(model, sym, rng):
    l = ca.SX.sym("l", len(NAMES))
    device, _ = parametric_device(model, {n: l[i] for i, n in enumerate(NAMES)})
    sdev = SymbolicDevice(device, sym)
    h = ca.Function("h", [sym.q, sdev.q_v, l], [sdev.h_expr])
    dims0 = initial_dimensions(model)
    for _ in range(2):
        values = np.array(list(dimension_values(dims0).values())) * rng.uniform(0.8, 1.2, len(NAMES))
        built = SymbolicDevice(study_device(model, customised_dimensions(dims0, values), inertia={}), sym)
        q_u, q_v = model.neutral + 0.1 * rng.standard_normal(12), 0.1 * rng.standard_normal(14)
        assert np.abs(np.asarray(built.loop(q_u, q_v)) - np.asarray(h(q_u, q_v, values))).max() < 1e-14


def test_one_dimension_one_frame_lands_on_the_collision_bound(model, sym):
    """Only elbow_lateral_offset free, the neutral pose: d8 = |E_lat − E| pulls the elbow motor in until it touches
    the elbow sphere, so the optimum is d8 = r_elbow + r_motor (0.15 L_f + 0.025 m). The offset equals d8 up to the
    closure the penalty gives up (the shoulder distances pull the device off the exact closure by about
    ∂D/∂q / p_loop: microns here)."""
    fixed = tuple(n for n in NAMES if n != "elbow_lateral_offset")
    volumes = BodyVolumes(torso_half_width_ratio=0.05, shoulder_radius_ratio=0.01, upper_arm_radius_ratio=0.01,
                          forearm_radius_ratio=0.01)  # the elbow sphere alone can bind
    settings = CustomisationSettings(fixed=fixed, regularisation=0.0, frames_per_task=1, volumes=volumes)
    custom = Customisation(model, sym, settings)
    l0 = np.array(list(dimension_values(initial_dimensions(model)).values()))
    result = custom.solve(model.neutral[None, :], np.zeros((1, 14)), l0)
    assert result["success"], result["status"]
    expected = volumes.radii(model)["elbow"] + volumes.motor_radius
    k = NAMES.index("elbow_lateral_offset")
    assert l0[k] < expected  # the initial ratio puts the motor inside the elbow: the constraint moves it out
    ev = custom.evaluate(model.neutral[None, :], result["q_v"], result["l"])
    assert ev["d"][0, 7] == pytest.approx(expected, abs=1e-7)
    assert result["l"][k] == pytest.approx(expected, abs=1e-5)
    assert np.abs(ev["h"]).max() < 1e-4
    assert np.delete(result["l"], k) == pytest.approx(np.delete(l0, k), abs=0)
    assert ev["gaps"].min() > -1e-8


@pytest.fixture(scope="module")
def customised(model, sym):
    """The default settings on 6 frames of each of ES, ZC and AR (the synthetic truth), from Newton's closure. With
    3 frames the frames between them lost the closure (the yaw chain straightened) and a collision gap of -2 mm
    opened; 6 frames and the 2 mm clearance keep every frame closed and clear."""
    settings = CustomisationSettings(frames_per_task=6, gas_spring_length=(0.09, 0.16), clearance=0.002,
                                     fixed=("upper_arm_brace_distance", "forearm_brace_distance"),
                                     regularisation=1e-3)
    custom = Customisation(model, sym, settings)
    dims0 = initial_dimensions(model)
    l0 = np.array(list(dimension_values(dims0).values()))
    loop0 = Loop(SymbolicDevice(study_device(model, dims0, inertia={}), sym))
    tasks = {t: joint_trajectory(model, t, 100.0)[1] for t in ("es", "zc", "ar")}
    q_u, q_v = [], []
    for q in tasks.values():
        idx = subsample(len(q), settings.frames_per_task)
        q_u.append(q[idx])
        q_v.append(loop0.solve_path(q)[idx])
    result = custom.solve(np.vstack(q_u), np.vstack(q_v), l0, [len(q) for q in q_u])  # continuity within a task
    return custom, result, dims0, tasks, np.vstack(q_u)


def test_the_customisation_converges_with_a_small_penalised_closure_error(customised):
    custom, result, _, _, q_u = customised
    assert result["success"], result["status"]
    ev = custom.evaluate(q_u, result["q_v"], result["l"])
    errors = cut_errors(custom.device, ev["h"])
    assert errors["upper_arm_brace"]["position"].max() < 2e-3  # well under the study's 5.70 mm
    assert ev["gaps"].min() > -1e-7  # no collision at the solution
    assert np.abs(ev["parallel"]).max() < 1e-8  # the four-bar's cranks parallel
    assert (ev["spring_length"] > 0.09 - 1e-8).all() and (ev["spring_length"] < 0.16 + 1e-8).all()
    assert result["loop_term"] < 1e-2 * result["distance_term"]


def test_the_customised_device_closes_along_every_task_in_range_and_clear(customised, model, sym):
    custom, result, dims0, tasks, _ = customised
    device = study_device(model, customised_dimensions(dims0, result["l"]), inertia={})
    loop = Loop(SymbolicDevice(device, sym))
    for task, q in tasks.items():
        frames = q[::4]  # every fourth frame of the task (all frames in the stage's assembly.csv)
        report = check_assembly(loop, frames)
        assert report.ok, (task, report.frames[~report.frames["in_range"]])
        assert report.summary()["max_residual"] < 1e-9
        ev = custom.evaluate(frames, report.q_v, result["l"])
        assert ev["gaps"].min() > -1e-6, (task, custom.gap_labels[int(np.argmin(ev["gaps"].min(axis=0)))])
        assert np.abs(ev["d"][:, 5:7]).max() < 1e-9  # the shoulder axes through GH on the exact closure


def test_the_frame_check_refines_the_exact_closure_on_every_frame_of_a_task(customised, model, sym):
    """The penalised closure of every fifth frame of ZC at the customised dimensions, each frame bounded by the
    previous one's yaw joints: a local refinement of Newton's exact closure, so wherever the exact closure meets
    the frame's constraints (yaw stretch within its fraction) its objective is no worse than the exact closure's,
    the brace stays within micrometres, and the yaw chain keeps the NLP's continuity bound (unbounded, IPOPT
    could leave a nearly straight chain for its other branch, the brace millimetres open)."""
    custom, result, dims0, tasks, _ = customised
    s = custom.settings
    device = study_device(model, customised_dimensions(dims0, result["l"]), inertia={})
    q = tasks["zc"][::5]
    check = penalised_check(custom, custom.frame_solver(), Loop(SymbolicDevice(device, sym)), q, result["l"])
    assert set(check["statuses"]) == {"Solve_Succeeded"}
    exact = custom.evaluate(q, check["report"].q_v, result["l"])
    objective = {k: s.p_loop * ev["L_c"] + s.p_dist * ev["D"] for k, ev in (("exact", exact),
                                                                            ("penalised", check["terms"]))}
    admissible = (exact["stretch"] <= s.yaw_reach_fraction) & (exact["gaps"].min(axis=1) >= 0)
    assert admissible.sum() > len(q) // 2
    assert (objective["penalised"][admissible] <= objective["exact"][admissible] + 1e-9).all()
    assert check["worst"][admissible].max() < 1e-4
    assert check["worst"].max() < 5.70e-3
    rows = custom.continuity_rows
    assert np.abs(np.diff(check["q_v"][:, rows], axis=0)).max() <= s.continuity_max_step + 1e-9


def test_the_refinement_adds_the_worst_unsampled_frame_of_each_stretch_over_the_cap():
    error = np.array([0.0, 7.0, 9.0, 8.0, 0.0, 0.0, 6.0, 0.0, 9.5, 9.9, 0.0])
    assert worst_of_runs(error, 5.7, picked=np.array([0, 5])).tolist() == [2, 6, 9]
    assert worst_of_runs(error, 5.7, picked=np.array([2, 9])).tolist() == [3, 6, 8]
    assert worst_of_runs(error, 5.7, picked=np.array([6])).tolist() == [2, 9]  # a run all picked adds nothing
    assert worst_of_runs(np.zeros(4), 5.7, picked=np.array([0])).size == 0


def test_continuity_bounds_the_yaw_joints_step_between_a_tasks_frames(model, sym):
    """Two frames of ES far apart, every dimension fixed (each frame's penalised closure alone): free, the yaw chain
    turns between them by more than 0.05 rad; with continuity_max_step 0.01 rad it turns by at most that, and with
    the two frames in different tasks (segments [1, 1]) the bound does not apply."""
    from exomuscle.exo.device.dimensions import initial_dimensions as dims_of

    l0 = np.array(list(dimension_values(dims_of(model)).values()))
    _, q_task = joint_trajectory(model, "es", 100.0)
    q_u = q_task[[0, 250]]
    loop = Loop(SymbolicDevice(study_device(model, inertia={}), sym))
    q_v0 = loop.solve_path(q_u)
    yaw = ["girdle_yaw_1", "girdle_yaw_2", "girdle_yaw_3"]
    steps = {}
    for label, joints, segments in (("free", (), None), ("bounded", tuple(yaw), None), ("apart", tuple(yaw), [1, 1])):
        settings = CustomisationSettings(fixed=tuple(NAMES), regularisation=0.0, continuity_joints=joints,
                                         continuity_max_step=0.01)
        custom = Customisation(model, sym, settings)
        result = custom.solve(q_u, q_v0, l0, segments)
        assert result["success"], (label, result["status"])
        rows = [custom.device.joint_index(n) for n in yaw]
        steps[label] = np.abs(result["q_v"][1, rows] - result["q_v"][0, rows]).max()
    assert steps["free"] > 0.05
    assert steps["bounded"] <= 0.01 + 1e-8
    assert steps["apart"] == pytest.approx(steps["free"], abs=1e-6)
    with pytest.raises(KeyError, match="no device joints"):
        Customisation(model, sym, CustomisationSettings(continuity_joints=("knee",)))


def test_a_landmark_given_as_a_bone_point_is_the_marker_it_stands_for(model, sym, markerset, rng):
    """For a marker set without C7 or TS (adl_freitas), a landmark is a point in its segment's unscaled bone frame,
    scaled with the segment: given the study_29 priors, it is exactly where calibration put those markers."""
    def distances(landmarks):
        custom = Customisation(model, sym, CustomisationSettings(landmarks=landmarks))
        return ca.Function("d", [sym.q, custom.sdev.q_v, custom.l], [custom.proximity.distances(smooth=False)])

    points = {key: {"segment": markerset["markers"][name]["segment"], "position": markerset["markers"][name]["position"]}
              for key, name in (("c7", "C7"), ("ts", "SCAP_TS"))}
    assert model.scales["thorax"] != 1.0 or model.scales["scapula"] != 1.0  # the scaling is exercised
    by_marker, by_point = distances({"c7": "C7", "ts": "SCAP_TS"}), distances(points)
    l0 = np.array(list(dimension_values(initial_dimensions(model)).values()))
    q_u, q_v = model.neutral + 0.1 * rng.standard_normal(12), 0.1 * rng.standard_normal(14)
    assert np.abs(np.asarray(by_marker(q_u, q_v, l0)) - np.asarray(by_point(q_u, q_v, l0))).max() < 1e-14
    with pytest.raises(KeyError, match="landmark c7: 'C7X' is not a marker"):
        distances({"c7": "C7X", "ts": "SCAP_TS"})
    with pytest.raises(KeyError, match="landmark ts: segment 'spine' is not a body"):
        distances({"c7": "C7", "ts": {"segment": "spine", "position": [0, 0, 0]}})
