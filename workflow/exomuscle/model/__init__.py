"""Upper-limb multibody model: bodies, joints, Holzbaur-compatible frames, CasADi kinematics and dynamics."""
