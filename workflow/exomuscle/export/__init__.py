"""The subject's model and its solutions in OpenSim's formats, so that the OpenSim GUI can show them.

- `osim`: the calibrated model (bodies, joints, markers, the seven elbow muscles) as an OpenSim 4.x `.osim` file,
  written as XML without OpenSim (see its docstring for why);
- `motion`: joint angles as `.mot` and muscle forces as `.sto`, with the exported model's column names;
- `probe` (run in its own process, the only module here that imports opensim) and `agreement`: load an exported
  file in OpenSim and measure it against our own kinematics and muscle geometry.
"""
