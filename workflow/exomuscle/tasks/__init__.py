"""Muscle forces during the functional tasks (ch. 4.1.3, 4.2.3): every task solved with each muscle cost at the
calibrated weights, summarised beside the study's Tables 4.14-4.16 and drawn as its Figures 4.10-4.14."""
