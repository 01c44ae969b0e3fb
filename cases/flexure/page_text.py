"""Fixed prose of docs/cases/flexure.md (the numbers come from :mod:`cases.flexure.page`)."""

INTRO = "# Sect. 5.1: large deflection of a short sheet flexure\n"
MODELS = "## Models\n"
DISCUSSION = "## Discussion\n"
FIG11 = ""
REFINEMENT = ""
HOW_TO = "## Reproduce\n"
