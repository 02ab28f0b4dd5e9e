"""Our Crowninshield forces cross-checked with OpenSim Moco's MocoInverse (beyond the study).

- `inverse_process` (run in its own interpreter, the only module here that imports opensim): MocoInverse on the
  exported model with its muscles as ideal path actuators, a reserve on every coordinate, the kinematics prescribed;
- `inverse`: its settings, the request, the subprocess and its answer as tables (`MocoResult`);
- `sides`, `comparison`: both solves on Moco's times and the table results/tasks/<study>/moco_comparison.csv;
- `stage`: the two rule bodies (workflow/rules/moco.smk).
"""
