"""Elbow muscles: via-point paths (Appendix C), parameters (Table 3.1), lengths and moment arms."""
