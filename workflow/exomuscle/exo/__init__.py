"""The exoskeleton of the study (chapter 5): its model and, one sub-package each, the four stages of its rules
(workflow/rules/exo_customisation, exo_sizing, exo_validation and exo_misalignment.smk); `inputs` reads the rules'
task inputs back onto one subject model.

- `device`, the model: the study's device (chapter 5.1, Figure 5.1) as a multibody model attached to the user's arm.
  `definition`: the device as plain data (joints, links' inertia, cuts, motors, springs), JSON in and out;
  `dimensions`: the dimensions l_E (ratios of the subject's anthropometry) and the motorised axes' offsets;
  `architecture`: the study's device built on a subject (and the elbow module alone, for the planar checks);
  `masses`: links' masses and inertias from resources/exo/mass_breakdown.csv; `motors`: the motor catalogue
  resources/exo/motors.csv; `symbolic`: CasADi functions (loop residual and Jacobians, the device's inverse
  dynamics, springs); `loop`: coordinate partitioning with the user's coordinates independent (Newton, B, Ḃ, user
  forces, λ); `assembly`: the mobility count and the check that the loop is square and regular along a task;
  `part`: the device as a part of the optimal control problem (ocp.parts), on rigid braces; `compliant`: the same
  on compliant braces (six-degree-of-freedom bushings).
- `customisation`: the device fitted to the subject (Eq. 5.1-5.3): `problem` (the NLP), `proximity` (the
  distances d_1-8 and collision gaps), `stage` (the rules' entry points), `figure` (the device on the arm).
- `sizing`: the dynamic sizing (Eq. 5.4-5.6, Table 5.1): `design` (the trials), `trial_device` (the device as a
  trial mounts it), `solve` (a trial's OCP on each task), `selection` (S1's springs, S2's motors), `stage`.
- `validation`: the user wearing the device, with muscles (chapter 5.2-5.3): `solve` (inverse dynamics and the
  OCP with the device, C of Eq. 5.7), `table` (Tables 5.2-5.3), `figures` (like Figures 5.5-5.7).
- `misalignment`: the validation's device with its axes moved off the user's (beyond chapter 5.4): `sweep` (the
  sweep's points, devices and tables), `figure`.
"""
