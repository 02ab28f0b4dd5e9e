"""The exoskeleton of the study (chapter 5.1, Figure 5.1) as a multibody model attached to the user's arm.

- `definition`: the device as plain data (joints, links' inertia, cuts, motors, springs), JSON in and out;
- `dimensions`: the dimensions l_E (ratios of the subject's anthropometry) and the motorised axes' offsets;
- `architecture`: the study's device built on a subject (and the elbow module alone, for the planar checks);
- `masses`: links' masses and inertias from resources/exo/mass_breakdown.csv;
- `motors`: the motor catalogue resources/exo/motors.csv;
- `symbolic`: CasADi functions (loop residual and Jacobians, the device's inverse dynamics, springs);
- `loop`: coordinate partitioning with the user's coordinates independent (Newton, B, Ḃ, user forces, λ);
- `assembly`: the mobility count and the check that the loop is square and regular along a task;
- `part`: the device as a part of the optimal control problem (ocp.parts).
"""
