"""The device model: the study's exoskeleton as a multibody model on the user's arm, and as a part of the OCP."""
