"""Glenohumeral muscles and forearm rotators taken from MoBL-ARMS (Saul et al. 2015, CMBBE 18:1445-58;
McFarland et al. 2019, J Biomech Eng 141:051006), placed in the project's own bone frames and validated
against OpenSim on the same model file.

MoBL-ARMS is licensed for non-commercial use only; the model file is never copied into the repository,
only numbers derived from it (path points, parameters, reference curves, fitted corrections), which carry
the same terms.
"""
