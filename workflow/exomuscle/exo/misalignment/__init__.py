"""The misalignment stage: the validation's device with its motorised axes moved off the user's, swept."""
