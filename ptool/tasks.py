"""The tasks a tool is assessed for (the paper's four, plus the authors' fifth, scooping)."""

from .errors import PtoolError

TASKS = ("hammering_nail", "lifting_pancake", "rolling_dough", "cutting_lasagna",
         "scooping_grains")


def check_task(task: str) -> str:
    """``task`` itself, or `PtoolError` naming the known tasks."""
    if task not in TASKS:
        raise PtoolError(f"unknown task '{task}'; choose one of {', '.join(TASKS)}")
    return task
