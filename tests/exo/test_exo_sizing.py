"""The dynamic sizing (Table 5.1): the design read from the config, the trial's device and masses, the selection of
springs and motors, the success flags, and (slow) trials solved on a tiny grid."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from exo_fixtures import study  # noqa: F401  (fixture)
from exomuscle.exo.device.masses import load_breakdown
from exomuscle.exo.device.motors import load_catalogue
from exomuscle.exo.sizing.design import Trial
from exomuscle.exo.sizing.selection import SelectionSteps, fits, motor_demand, select_motors, select_springs
from exomuscle.exo.sizing.solve import SizingSettings, solve_task, task_figures, time_rms
from exomuscle.exo.sizing.stage import decide, design
from exomuscle.exo.sizing.trial_device import trial_breakdown, trial_device

CONFIG = Path(__file__).resolve().parents[2] / "config" / "config.yaml"
JOINTS = ["shoulder_abduction", "shoulder_flexion", "elbow_flexion", "pro_sup"]


@pytest.fixture(scope="module")
def catalogue():
    return load_catalogue()


def default_trials():
    return yaml.safe_load(CONFIG.read_text())["exo"]["sizing"]["trials"]


def test_the_default_design_is_table_5_1(study, catalogue):
    device = study[0]
    trials = design(device, default_trials(), catalogue)
    assert list(trials) == ["control", "a1", "a2", "a3", "a4", "a5", "a6", "a7", "s1", "s2"]
    assert trials["control"].motors == {} and trials["control"].springs == ()
    assert trials["a1"].motors == {"pro_sup": "XC430-W150"}  # the study's -R3 name, the catalogue's model
    assert len(trials["a7"].motors) == 5 and len(trials["a7"].springs) == 3
    assert trials["s1"].motors == trials["a7"].motors and trials["s1"].basis == "a7"
    assert trials["s2"].select == "motors" and trials["s2"].springs == trials["a7"].springs


@pytest.mark.parametrize("trials,message", [
    ({"a": {"motors": {"knee": "XH540-W270"}}}, "no motor slot 'knee'"),
    ({"a": {"motors": {"pro_sup": "XQ999"}}}, "'XQ999' is not in the motor catalogue"),
    ({"a": {"springs": ["hip_spring"]}}, "no spring 'hip_spring'"),
    ({"s": {"select": "springs", "basis": "a7"}}, "'a7' is not a trial listed before 's'"),
    ({"a": {"motors": {"pro_sup": "XC430-W150"}}, "s": {"select": "springs", "basis": "a"}}, "no spring to select"),
    ({"a": {"motors": {"pro_sup": "XC430-W150"}}, "s": {"select": "motors", "basis": "a", "springs": ["elbow_spring"]}},
     "give neither"),
    ({"a": {"colour": "red"}}, "unknown keys"),
])
def test_a_bad_design_is_refused_naming_the_trial_and_key(study, catalogue, trials, message):
    with pytest.raises((KeyError, ValueError), match=message):
        design(study[0], trials, catalogue)


def test_the_trials_device_weighs_its_motors_and_springs(study, model, catalogue):
    base = study[0]
    table = load_breakdown()
    full = trial_device(base, model, dict(design(base, default_trials(), catalogue)["a7"].motors), catalogue,
                        {"elbow_spring": (0.5, 1.0), "shoulder_abduction_spring": (0.0, 0.0),
                         "flexion_gas_spring": (20.0,)})
    assert full.mass == pytest.approx(base.mass, abs=1e-12)  # A7 is the breakdown's own device
    bare = trial_device(base, model, {}, catalogue)
    motor_rows = table["category"] == "motor"
    spring_rows = table["category"] == "spring"
    assert bare.mass == pytest.approx(base.mass - table.loc[motor_rows | spring_rows, "mass_kg"].sum(), abs=1e-12)
    assert bare.motors == () and bare.torsion_springs == () and bare.tension_springs == ()
    light = trial_device(base, model, {"pro_sup": "XC430-W150"}, catalogue)
    horn = table.loc[motor_rows & (table["placement"] == "motor:pro_sup") & (table["shape"] != "catalogue"), "mass_kg"].sum()
    assert light.mass - bare.mass == pytest.approx(catalogue["XC430-W150"].mass + horn, abs=1e-12)
    elbow = next(s for s in full.torsion_springs if s.name == "elbow_spring")
    assert (elbow.stiffness, elbow.rest_angle) == (0.5, 1.0)
    assert [j.origin for j in bare.joints] == [j.origin for j in base.joints]  # the same geometry
    assert len(trial_breakdown(table, {}, set())) == len(table) - (motor_rows | spring_rows).sum()


def test_springs_are_selected_conservatively_and_rounded_to_the_steps():
    steps = SelectionSteps(stiffness=0.05, rest_angle=np.deg2rad(1.0), force=5.0)
    per_task = {"es": {"elbow_spring_stiffness": 0.93, "elbow_spring_rest_angle": 1.2,
                       "flexion_gas_spring_force": 47.0},
                "zc": {"elbow_spring_stiffness": 0.71, "elbow_spring_rest_angle": np.deg2rad(40.4),
                       "flexion_gas_spring_force": 61.0}}
    out = select_springs(per_task, steps)
    assert out["elbow_spring"]["stiffness"] == pytest.approx(0.70)       # min 0.71, rounded down
    assert out["elbow_spring"]["rest_angle"] == pytest.approx(np.deg2rad(40.0))  # zc's, to the nearest degree
    assert out["elbow_spring"]["from_task"] == "zc"
    assert out["flexion_gas_spring"] == {"force": 45.0, "from_task": "es"}


def test_the_lightest_motor_that_carries_the_demand_is_selected(catalogue):
    xh = catalogue["XH540-W270"]  # 9.9 N·m stall, 39 rpm, nominal 4.95
    assert fits(xh, 4.9, [0.0], [9.8]) and not fits(xh, 4.96, [0.0], [1.0])
    w0 = xh.no_load_speed
    assert not fits(xh, 1.0, [0.5 * w0], [0.51 * 9.9])  # above the line at half the no-load speed
    tasks = {"es": {"motors": {"elbow_flexion": {"model": "XH540-W270", "rms_nm": 1.2, "path_speed_rad_s": [0.1, 1.0],
                                                 "path_torque_nm": [2.0, 0.5]},
                               "pro_sup": {"model": "XM430-W350", "rms_nm": 0.02, "path_speed_rad_s": [0.5],
                                           "path_torque_nm": [0.05]}}},
             "zc": {"motors": {"elbow_flexion": {"model": "XH540-W270", "rms_nm": 1.4, "path_speed_rad_s": [0.2],
                                                 "path_torque_nm": [2.5]},
                               "pro_sup": {"model": "XM430-W350", "rms_nm": 0.03, "path_speed_rad_s": [0.1],
                                           "path_torque_nm": [0.06]}}}}
    demand = motor_demand(tasks)
    assert demand["elbow_flexion"]["rms_nm"] == 1.4 and len(demand["elbow_flexion"]["torque"]) == 3
    chosen = select_motors(demand, catalogue)
    # elbow: nominal > 1.4 and 2.5 N·m within the line: the 82 g XM430-W210 (nominal 1.5, stall 3.0 at 77 rpm)
    assert chosen["elbow_flexion"]["model"] == "XM430-W210" and chosen["elbow_flexion"]["fits"]
    for name in chosen["elbow_flexion"]["candidates"]:
        spec = catalogue[name]
        assert spec.nominal_torque > 1.4 and spec.mass >= catalogue["XM430-W210"].mass
    assert chosen["pro_sup"]["model"] == "XC430-W150"  # the lightest of all carries 0.06 N·m
    too_much = select_motors({"x": {"rms_nm": 50.0, "speed": [0.0], "torque": [60.0], "model": "XH540-W270"}},
                             catalogue)
    assert too_much["x"] == {"model": "XH540-W270", "fits": False, "candidates": [], "demand_rms_nm": 50.0,
                             "demand_peak_nm": 60.0}


def record(name, user, motors=None, success=True):
    """A trial record of one task with the user's RMS torques and motors {slot: (rms, nominal, usage)}."""
    motors = motors or {}
    return {"trial": name, "select": "none", "basis": None, "motors": {s: "M" for s in motors},
            "selected_springs": {}, "springs_free": False, "device_mass_kg": 3.0, "motor_mass_kg": 0.2,
            "tasks": {"es": {"status": "Solve_Succeeded" if success else "Maximum_Iterations_Exceeded",
                             "success": success, "duration_s": 2.0,
                             "user_rms_nm": dict(zip(JOINTS, user)),
                             "user_sq_integral": {j: 2.0 * u**2 for j, u in zip(JOINTS, user)},
                             "motors": {s: {"model": "M", "rms_nm": r, "sq_integral": 2.0 * r**2, "peak_nm": 2 * r,
                                            "peak_usage": u, "nominal_nm": n, "stall_nm": 2 * n}
                                        for s, (r, n, u) in motors.items()}}}}


def test_the_success_flags_follow_from_the_numbers():
    control = record("control", [2.0, 6.0, 3.0, 0.1])
    good = decide(record("a", [0.02, 0.1, 0.05, 0.001], {"elbow": (1.0, 4.95, 0.6)}), control, JOINTS)
    assert good["success"] and good["lowers_user_torque"] and good["motors_below_nominal"]
    assert good["min_reduction_pct"] == pytest.approx(100 * (1 - 0.1 / 6.0))
    assert good["elbow_flexion_reduction_pct"] == pytest.approx(100 * (1 - 0.05 / 3.0))
    assert good["motor_elbow_rms_nm"] == pytest.approx(1.0) and good["motor_elbow_nominal_nm"] == 4.95
    one_higher = decide(record("b", [0.02, 6.1, 0.05, 0.001], {"elbow": (1.0, 4.95, 0.6)}), control, JOINTS)
    assert not one_higher["success"] and not one_higher["lowers_user_torque"] and one_higher["motors_below_nominal"]
    hot = decide(record("c", [0.02, 0.1, 0.05, 0.001], {"elbow": (5.0, 4.95, 0.6)}), control, JOINTS)
    assert not hot["success"] and not hot["motors_below_nominal"] and hot["motors_inside_limit"]
    outside = decide(record("d", [0.02, 0.1, 0.05, 0.001], {"elbow": (1.0, 4.95, 1.01)}), control, JOINTS)
    assert not outside["success"] and not outside["motors_inside_limit"]
    unconverged = decide(record("e", [0.02, 0.1, 0.05, 0.001], success=False), control, JOINTS)
    assert not unconverged["success"] and "Maximum_Iterations_Exceeded" in unconverged["statuses"]
    assert not decide(control, control, JOINTS)["success"]  # the reference lowers nothing
    with pytest.raises(KeyError, match="knee"):
        decide(control, control, JOINTS + ["knee"])


def test_sizing_settings_refuse_a_missing_weight():
    with pytest.raises(KeyError, match="p_A"):
        SizingSettings.from_config({"weights": {"p_T": 1.0, "p_Q": 1.0}})
    with pytest.raises(ValueError, match="stiffness_nm_per_rad"):
        SizingSettings.from_config({"weights": {"p_T": 1.0, "p_Q": 1.0, "p_A": 0.0},
                                    "spring_bounds": {"stiffness_nm_per_rad": [2.0, 1.0]}})


def test_the_sizings_torque_weights_reach_its_ocp_settings():
    weights = {"p_T": 1.0, "p_Q": 1.0, "p_A": 0.0}
    assert SizingSettings.from_config({"weights": weights}).ocp_settings().torque_weights == {}
    settings = SizingSettings.from_config({"weights": weights, "torque_weights": {"sc_elevation": 0}})
    assert settings.ocp_settings().torque_weights == {"sc_elevation": 0.0}


@pytest.mark.slow
def test_an_elbow_motor_lowers_the_elbows_rms_torque_and_leaves_the_others(study, model, efe_data, catalogue):
    """E.FE on 4 intervals, the same device (same mass) with and without the elbow motor driving: the elbow's RMS
    torque falls, every other joint's moves by less than 2 % of the largest user RMS; with a free elbow spring as
    well the motor's RMS falls (the spring carries part of the load). The flags follow (decide)."""
    base = study[0]
    settings = SizingSettings(n_intervals=4, codegen=False, ipopt={"tol": 1e-8})
    powered = trial_device(base, model, {"elbow_flexion": "XH540-W270"}, catalogue)
    unpowered = replace(powered, motors=())  # the motor's mass stays, it does not drive
    figures = {}
    for name, device, free in (("off", unpowered, False), ("on", powered, False)):
        ocp, sol = solve_task(model, efe_data, device, settings, free, catalogue)
        assert sol.success, (name, sol.status)
        figures[name] = task_figures(ocp, sol, device, catalogue)
    off, on = figures["off"]["user_rms_nm"], figures["on"]["user_rms_nm"]
    assert on["elbow_flexion"] < 0.7 * off["elbow_flexion"]
    scale = max(off.values())
    for joint in off:
        if joint != "elbow_flexion":
            assert abs(on[joint] - off[joint]) < 0.02 * scale, joint
    motor = figures["on"]["motors"]["elbow_flexion"]
    assert motor["peak_usage"] <= 1 + 1e-6 and motor["nominal_nm"] == 4.95
    sprung = trial_device(base, model, {"elbow_flexion": "XH540-W270"}, catalogue, {"elbow_spring": (0.0, 0.0)})
    ocp, sol = solve_task(model, efe_data, sprung, settings, True, catalogue)
    assert sol.success, sol.status
    spring = task_figures(ocp, sol, sprung, catalogue)
    assert spring["springs"]["elbow_spring_stiffness"] > 0.05  # the optimum uses the spring
    assert spring["motors"]["elbow_flexion"]["rms_nm"] < motor["rms_nm"]
    assert spring["user_rms_nm"]["elbow_flexion"] <= on["elbow_flexion"] + 1e-3
    as_records = {n: {"trial": n, "select": "none", "basis": None, "motors": {}, "selected_springs": {},
                      "springs_free": False, "device_mass_kg": powered.mass, "motor_mass_kg": 0.165,
                      "tasks": {"efe": f}} for n, f in (("off", figures["off"]), ("on", figures["on"]))}
    row = decide(as_records["on"], as_records["off"], ["elbow_flexion"])
    assert row["lowers_user_torque"] and row["motors_inside_limit"] and row["converged"]
    assert row["motors_below_nominal"] == (motor["rms_nm"] < 4.95)
    assert row["elbow_flexion_rms_nm"] == pytest.approx(on["elbow_flexion"], rel=1e-9)
    assert row["motor_elbow_flexion_rms_nm"] == pytest.approx(motor["rms_nm"], rel=1e-9)


def test_the_prescribed_sizing_finds_the_coupled_optimum(study, model, efe_data, catalogue):
    """E.FE on 6 intervals, every motor and every spring mounted and free (A7's device): the device's kinematics
    prescribed by the task (the channels, the springs through their basis channel) and coupled in the NLP (its
    coordinates and the loop's multipliers as variables) give the same user torques, motor torques and springs, to
    a ten-thousandth: the solved motion tracks the identified one, where the prescription holds."""
    base = study[0]
    motors = {m.name: m.catalogue_model for m in base.motors}
    springs = {s.name: (s.stiffness, s.rest_angle) for s in base.torsion_springs}
    springs.update({s.name: (s.force,) for s in base.tension_springs})
    device = trial_device(base, model, motors, catalogue, springs)
    figures = {}
    for kinematics in ("coupled", "prescribed"):
        settings = SizingSettings(n_intervals=6, codegen=False, ipopt={"tol": 1e-8}, device_kinematics=kinematics)
        ocp, sol = solve_task(model, efe_data, device, settings, True, catalogue)
        assert sol.success, (kinematics, sol.status)
        figures[kinematics] = task_figures(ocp, sol, device, catalogue)
    coupled, prescribed = figures["coupled"], figures["prescribed"]
    scale = max(coupled["user_rms_nm"].values())
    for joint, value in coupled["user_rms_nm"].items():
        assert prescribed["user_rms_nm"][joint] == pytest.approx(value, abs=1e-4 * scale), joint
    for motor, m in coupled["motors"].items():
        assert prescribed["motors"][motor]["rms_nm"] == pytest.approx(m["rms_nm"], rel=1e-4, abs=1e-5), motor
        assert prescribed["motors"][motor]["peak_usage"] <= 1 + 1e-6
    for name, value in coupled["springs"].items():
        scale_spring = 100.0 if name.endswith("_force") else 1.0
        assert prescribed["springs"][name] == pytest.approx(value, abs=1e-4 * scale_spring), name
    with pytest.raises(ValueError, match="device_kinematics"):
        SizingSettings.from_config({"weights": {"p_T": 1.0, "p_Q": 1.0, "p_A": 1.0}, "device_kinematics": "loose"})


def test_the_time_rms_is_the_quadratures():
    """sqrt(∫ x² dt / T) by the Radau weights: a constant's value; sin over one period, 1/√2 (exact to the rule's
    order on 10 intervals)."""
    from exomuscle.ocp.grid import RadauGrid

    grid = RadauGrid(0.0, 2.0, 10, 3, "collocation")
    assert time_rms(np.full((1, grid.n_points), 3.0), grid.quadrature)[0] == pytest.approx(3.0, rel=1e-12)
    x = np.sin(np.pi * grid.t_points)[None, :]
    assert time_rms(x, grid.quadrature)[0] == pytest.approx(1 / np.sqrt(2), rel=1e-6)


@pytest.mark.slow
def test_a_trial_with_free_springs_shares_them_over_its_tasks(study, model, efe_data, catalogue):
    """Two motions (the halves of E.FE, 2 intervals each) sized together: one elbow spring for both, recorded on
    each task; solved apart they would differ (shared_springs false gives one optimum per task)."""
    from exomuscle.exo.sizing.solve import solve_trial
    from exomuscle.ocp.task_data import TaskData

    n, d = len(efe_data.time) // 2, efe_data
    tasks = {name: TaskData(d.time[s], d.q[s], d.qd[s], d.qdd[s], d.tau[s], d.gravity[s], d.names)
             for name, s in (("first", slice(0, n + 1)), ("second", slice(n, None)))}
    trial = Trial("sprung", {"elbow_flexion": "XH540-W270"}, ("elbow_spring",))
    settings = SizingSettings(n_intervals=2, codegen=False, ipopt={"tol": 1e-8})
    shared = solve_trial(model, tasks, study[0], trial, dict(trial.motors), settings, catalogue)
    assert shared["springs_shared"] and all(r["success"] for r in shared["tasks"].values())
    assert shared["tasks"]["first"]["springs"] == shared["tasks"]["second"]["springs"]
    apart = solve_trial(model, tasks, study[0], trial, dict(trial.motors), replace(settings, shared_springs=False),
                        catalogue)
    assert not apart["springs_shared"]
    k = [apart["tasks"][t]["springs"]["elbow_spring_stiffness"] for t in ("first", "second")]
    q0 = [apart["tasks"][t]["springs"]["elbow_spring_rest_angle"] for t in ("first", "second")]
    assert abs(k[0] - k[1]) + abs(q0[0] - q0[1]) > 1e-3
    # (no comparison of the objectives: k (q - q0) makes the problem nonconvex, and on this case the shared solve
    # ended 0.04 % below the sum of the apart ones, so an apart solve stopped at a local optimum)
