"""Rule inverse_dynamics: filtered q, q̇, q̈ and the joint torques Q_H of one task."""
from exomuscle.core.logs import setup

setup(snakemake.log[0], job=snakemake)
from exomuscle.kinematics.stage import trial_dynamics  # noqa: E402

i, o, p = snakemake.input, snakemake.output, snakemake.params
trial_dynamics(i.q_raw, i.thorax, i.model, p.filter, p.dynamics["gravity_m_s2"], p.lab_up_axis, o.kinematics, o.mot,
               o.torques, o.sto)
