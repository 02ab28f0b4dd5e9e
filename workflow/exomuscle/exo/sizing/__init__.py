"""The sizing stage: the device's motors and springs chosen by solving each trial of Table 5.1 (Eq. 5.4-5.6)."""
