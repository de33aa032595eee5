"""The tasks a tool is assessed for (the paper's four, plus the authors' fifth, scooping)."""

TASKS = ("hammering_nail", "lifting_pancake", "rolling_dough", "cutting_lasagna",
         "scooping_grains")
