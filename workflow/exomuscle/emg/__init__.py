"""EMG: linear envelopes of surface EMG, and their timing against estimated muscle forces."""
