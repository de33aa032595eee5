"""The ``ptool`` command line. Errors a user can cause print one line and exit non-zero."""
import argparse
import os
import sys
import warnings
from pathlib import Path

import yaml

from ptool.errors import PtoolError
from ptool.tasks import TASKS


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr, exit code 2."""

    def error(self, message):
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def _notebook(args: argparse.Namespace) -> None:
    from ptool.pipeline.runner import run_notebook

    parameters = {key: yaml.safe_load(value) for key, value in args.parameter}
    html = run_notebook(args.name, parameters, report_name=args.report_name)
    print(html)


def _pinned(args: argparse.Namespace) -> None:
    """Replace this process by ``args.argv``, in the environment `import ptool` pinned."""
    argv = args.argv[1:] if args.argv[:1] == ["--"] else args.argv
    if not argv or not argv[0]:
        raise PtoolError("pinned needs a command to run, e.g. "
                         "ptool pinned dask worker tcp://HOST:8786")
    try:
        os.execvp(argv[0], argv)
    except OSError as exc:
        raise PtoolError(f"cannot run {argv[0]!r}: {exc.strerror}") from None


MESH_SAMPLE_POINTS = 20_000


def _assess(args: argparse.Namespace) -> None:
    import json

    from ptool.assessment.assess import assess
    from ptool.assessment.candidates import check_mass
    from ptool.io import check_output, load_cloud, quiet_open3d, sample_surface, save_ply
    from ptool.learning.model_files import load_task_model
    from ptool.paths import default_models_dir
    from ptool.reporting.style import PART_RGB8

    quiet_open3d()
    tasks = TASKS if args.task == "all" else (args.task,)
    outs = {}
    if args.out:
        outs = {t: check_output(args.out if len(tasks) == 1 else args.out.with_name(
            f"{args.out.stem}_{t}{args.out.suffix}"), [args.cloud]) for t in tasks}
    check_mass(args.mass)
    if args.workers < 1:
        raise PtoolError(f"--workers {args.workers}: give at least 1 process")
    models = {t: load_task_model(t, args.models or default_models_dir()) for t in tasks}
    cloud = load_cloud(args.cloud)
    notes = []
    if cloud.faces is not None and len(cloud.faces) and len(cloud) < MESH_SAMPLE_POINTS // 4:
        cloud = sample_surface(cloud, MESH_SAMPLE_POINTS, seed=args.seed)
        notes.append(f"ptool: {args.cloud} is a mesh with few vertices; sampled "
                     f"{MESH_SAMPLE_POINTS} surface points (indices refer to them)")
    result = assess(cloud, args.mass, args.task, seed=args.seed, models=models,
                    workers=args.workers)
    results = result if args.task == "all" else {args.task: result}
    print(*notes, sep="\n", file=sys.stderr, end="\n" if notes else "")
    if args.json:
        print(json.dumps({t: a.to_dict() for t, a in results.items()}, indent=1))
    else:
        for a in results.values():
            print(_describe(a))
    for task, out in outs.items():
        a = results[task]
        colors = PART_RGB8[a.part_labels(len(cloud))]
        save_ply(type(cloud)(cloud.points, cloud.normals, cloud.faces), out, colors)
        print(f"ptool: wrote {out} (red: grasp, green: action, grey: unused)", file=sys.stderr)


def _ingest(args: argparse.Namespace) -> None:
    from ptool.data.ingest import ingest
    from ptool.io import quiet_open3d

    quiet_open3d()
    result = ingest(args.model, args.category, args.out, args.points, args.seed,
                    category_sizes(args.params))
    print(result.summary())


def category_sizes(params_file: str | Path) -> dict:
    """``ingest.category_size_m`` of the params file, or the defaults when it has none."""
    from ptool.data.ingest import DEFAULT_CATEGORY_SIZE_M
    from ptool.pipeline.params import read_params

    try:
        section = read_params(params_file).get("ingest") or {}
    except PtoolError:
        return dict(DEFAULT_CATEGORY_SIZE_M)
    return dict(section.get("category_size_m") or DEFAULT_CATEGORY_SIZE_M)


def _describe(a) -> str:
    def v(x):
        return "(" + ", ".join(f"{c:+.3f}" for c in x) + ")"
    value = (f"simulated value {a.value:.4g}" if not a.check else
             f"value {a.value:.4g}, not simulated: {a.check}")
    lines = [f"{a.task}: rating {a.rating} ({value}; task function's {a.predicted:.4g} +- "
             f"{a.std:.2g}; {a.candidates} p-tools scored)",
             f"  hold {len(a.grasp_indices)} points around {v(a.grasp_center)} m, axis {v(a.grasp_axis)}",
             f"  action part: {len(a.action_indices)} points at {v(a.action_center)} m, "
             f"facing {v(a.action_direction)}",
             f"  tool orientation in the task frame (quaternion x, y, z, w): {v(a.quaternion)}"]
    return "\n".join(lines + [f"  note: {n}" for n in a.notes])


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="ptool", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    nb = commands.add_parser("notebook", help="run notebooks/NAME.ipynb through papermill")
    nb.add_argument("name", help="notebook name without .ipynb, e.g. 01_datasets")
    nb.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                    metavar=("KEY", "VALUE"), help="notebook parameter (VALUE parsed as YAML)")
    nb.add_argument("--report-name", help="name of the executed copy and HTML (default: NAME)")
    nb.set_defaults(run=_notebook)
    ass = commands.add_parser("assess", help="rate a tool for a task and give its grasp pose")
    ass.add_argument("cloud", type=Path, help="point cloud or mesh (PLY, PCD, XYZ, OBJ, STL, OFF)")
    ass.add_argument("--task", required=True, choices=TASKS + ("all",))
    ass.add_argument("--mass", required=True, type=float, help="tool mass in kg")
    ass.add_argument("--json", action="store_true", help="print every field as JSON (SI units)")
    ass.add_argument("--out", type=Path, help="write the cloud coloured by part (PLY)")
    ass.add_argument("--models", type=Path, help="folder of task models (default: models/)")
    ass.add_argument("--seed", type=int, default=0)
    ass.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1),
                     help="processes to fit parts and simulate the checked candidates in "
                          "(default: 2, or 1 on one core; the result does not depend on it)")
    ass.set_defaults(run=_assess)
    ing = commands.add_parser("ingest", help="turn a web mesh into a segmented, metric cloud")
    ing.add_argument("model", type=Path, help="OBJ, STL, PLY or OFF mesh (m, cm or mm)")
    ing.add_argument("--category", required=True, help="tool category, e.g. hammer")
    ing.add_argument("--out", type=Path, help="segmented PLY to write (default: beside MODEL)")
    ing.add_argument("--points", type=int, default=5000, help="Poisson-disk samples")
    ing.add_argument("--seed", type=int, default=0)
    ing.add_argument("--params", default="params.yaml",
                     help="params file whose ingest.category_size_m gives the size ranges")
    ing.set_defaults(run=_ingest)
    pin = commands.add_parser("pinned", help="run a command with numpy's and OpenBLAS's CPU "
                              "kernels pinned (ptool/cpu.py), e.g. a Dask worker")
    pin.add_argument("argv", nargs=argparse.REMAINDER, metavar="COMMAND ...")
    pin.set_defaults(run=_pinned)
    return parser


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"ptool: warning: {'; '.join(str(message).splitlines())}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit_:  # usage errors (one line, see Parser) and --help
        return int(exit_.code or 0)
    shown, warnings.showwarning = warnings.showwarning, _one_line_warning
    try:
        args.run(args)
    except PtoolError as exc:
        print(f"ptool: error: {'; '.join(str(exc).split(chr(10)))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ptool: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = shown
    return 0


if __name__ == "__main__":
    sys.exit(main())
