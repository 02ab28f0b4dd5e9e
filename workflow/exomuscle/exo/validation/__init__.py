"""The validation stage: the user wearing the customised device, with muscles (chapter 5.2-5.3, Eq. 5.7)."""
