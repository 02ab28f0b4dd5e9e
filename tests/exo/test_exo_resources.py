"""The motor catalogue and the mass breakdown: the maker's figures for the study's motors, a source on every row,
the breakdown's sums against the study's 3.5 kg and 22 %, and links' inertias that are physical."""
import numpy as np
import pytest
from exo_fixtures import study  # noqa: F401  (fixture)
from exomuscle.exo.device.masses import STUDY_DEVICE_MASS_KG, STUDY_MOTOR_SHARE, load_breakdown, shape_volume, summary
from exomuscle.exo.device.motors import NOMINAL_FRACTION_OF_STALL, catalogue_model, load_catalogue

# ../shared/exo/README.md (ROBOTIS e-manual, 12.0 V): mass kg, gear ratio, stall N·m, no-load rev/min
STUDY_MOTORS = {"XH540-W270": (0.165, 272.5, 9.9, 39.0), "XM430-W350": (0.082, 353.5, 4.1, 46.0),
                "XC430-W150": (0.065, 159.59, 1.6, 106.0)}


def test_the_catalogue_holds_the_study_motors_at_the_makers_figures():
    catalogue = load_catalogue()
    for model, (mass, ratio, stall, rpm) in STUDY_MOTORS.items():
        m = catalogue[model]
        assert (m.mass, m.gear_ratio, m.stall_torque, m.voltage) == (mass, ratio, stall, 12.0)
        assert m.no_load_speed == pytest.approx(rpm * 2 * np.pi / 60)
    for m in catalogue.values():
        assert m.nominal_torque == pytest.approx(NOMINAL_FRACTION_OF_STALL * m.stall_torque, abs=5e-3)
        assert m.torque_limit(0.0) == m.stall_torque and m.torque_limit(m.no_load_speed) == 0.0
        assert m.torque_limit(-m.no_load_speed / 2) == pytest.approx(m.stall_torque / 2)
    assert len(catalogue) >= 6
    assert catalogue_model("XM430-W350-R3") == "XM430-W350"


def test_the_mass_breakdown_sums_to_the_studys_figures():
    table = load_breakdown()
    s = summary(table)
    assert s["total_kg"] == pytest.approx(STUDY_DEVICE_MASS_KG, abs=1e-9)
    assert s["motor_share"] == pytest.approx(STUDY_MOTOR_SHARE, abs=5e-4)
    motors = table[table["component"].str.contains(r"\(X[HMC]\d")]
    catalogue = load_catalogue()
    for row in motors.itertuples():
        model = row.component.split("(")[1].rstrip(")")
        assert row.mass_kg == catalogue[model].mass
    assert motors["mass_kg"].sum() == pytest.approx(0.742)  # the A7 set: 4 x XH540-W270 + XM430-W350
    aluminium = table[table["material"] == "aluminium 6061"].iloc[0]
    assert aluminium.mass_kg == pytest.approx(2700 * shape_volume(aluminium["shape"], aluminium.size_1_m,
                                                                  aluminium.size_2_m, aluminium.size_3_m), abs=6e-5)


def test_link_inertias_are_physical_and_sum_to_the_device_mass(study):
    device, _, _ = study
    # the segment parts' masses follow the device's lengths, which the table rounds to 0.1 mm (measured 3.1e-5 kg)
    assert device.mass == pytest.approx(STUDY_DEVICE_MASS_KG, abs=1e-4)
    for link, body in device.inertia.items():
        moments = np.linalg.eigvalsh(np.asarray(body.inertia))
        assert moments.min() > 0, link
        assert moments.max() <= moments.sum() - moments.max() + 1e-12, link  # triangle inequality
    arm_borne = sum(b.mass for link, b in device.inertia.items() if link != "back_brace")
    print(f"arm-borne device mass {arm_borne:.3f} kg of {device.mass:.3f} kg")
    assert 2.0 < arm_borne < 2.6


def test_segment_masses_follow_the_customised_lengths(model, study):
    """Every dimension 10 % longer: each bar along a segment weighs its table mass times its new length over the
    table's; nothing else changes (a customised device's links weigh what their lengths make them)."""
    from exomuscle.exo.device.architecture import study_device
    from exomuscle.exo.device.dimensions import initial_dimensions
    from exomuscle.exo.device.masses import LENGTH_SHAPES

    device = study[0]
    dims = initial_dimensions(model)
    longer = study_device(model, initial_dimensions(model, {n: 1.1 * d.value for n, d in dims.items()}))
    table = load_breakdown()
    expected = 0.0
    for row in table.itertuples():
        if row.shape in LENGTH_SHAPES and row.placement in ("segment", "ground_segment"):
            start, end = (np.asarray(v, float) for v in longer.info["anchors"][row.link][row.placement])
            expected += row.mass_kg * (np.linalg.norm(end - start) / row.size_3_m - 1)
            start0, end0 = (np.asarray(v, float) for v in device.info["anchors"][row.link][row.placement])
            expected -= row.mass_kg * (np.linalg.norm(end0 - start0) / row.size_3_m - 1)
    assert expected > 0.03  # the links are 10 % longer: about a tenth of their ~0.7 kg
    assert longer.mass - device.mass == pytest.approx(expected, abs=1e-12)
