"""What the pipeline's stages are, read from dvc.yaml (so no list of stages is kept twice)."""
from pathlib import Path

import yaml

from ptool.errors import PtoolError

REPORTS_HTML = "reports/html/"
INDEX = "reports/html/index.html"


def _expand(stage: dict, variables: dict) -> list[dict]:
    """A stage's definitions, one per item of its ``foreach`` (dvc.yaml's ``${item}``)."""
    if "foreach" not in stage:
        return [stage]
    items = stage["foreach"]
    if isinstance(items, str):  # "${tasks}": a list from vars
        items = variables[items.strip("${}")]
    text = yaml.safe_dump(stage["do"])
    return [yaml.safe_load(text.replace("${item}", str(item))) for item in items]


def stage_reports(dvc_yaml: str | Path) -> list[str]:
    """File names of every stage's HTML report, in the order of dvc.yaml's stages."""
    path = Path(dvc_yaml)
    try:
        pipeline = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise PtoolError(f"{path}: cannot read the pipeline ({exc})") from exc
    variables = {k: v for entry in pipeline.get("vars", []) for k, v in entry.items()}
    names = []
    for stage in pipeline["stages"].values():
        for defined in _expand(stage, variables):
            for out in defined.get("outs", []):
                out = next(iter(out)) if isinstance(out, dict) else out
                if out.startswith(REPORTS_HTML) and out.endswith(".html") and out != INDEX:
                    names.append(out.removeprefix(REPORTS_HTML))
    return names
