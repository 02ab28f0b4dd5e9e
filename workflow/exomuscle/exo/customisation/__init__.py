"""The customisation stage: the device's dimensions fitted to the subject over the tasks' kinematics (Eq. 5.1-5.3)."""
