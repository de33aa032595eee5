"""The ``ptool`` command line. Errors a user can cause print one line and exit non-zero."""
import argparse
import sys

import yaml

from .errors import PtoolError


def _notebook(args: argparse.Namespace) -> None:
    from .notebook import run_notebook

    parameters = {key: yaml.safe_load(value) for key, value in args.parameter}
    html = run_notebook(args.name, parameters)
    print(html)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ptool", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    nb = commands.add_parser("notebook", help="run notebooks/NAME.ipynb through papermill")
    nb.add_argument("name", help="notebook name without .ipynb, e.g. 01_datasets")
    nb.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                    metavar=("KEY", "VALUE"), help="notebook parameter (VALUE parsed as YAML)")
    nb.set_defaults(run=_notebook)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.run(args)
    except PtoolError as exc:
        print(f"ptool: error: {'; '.join(str(exc).split(chr(10)))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ptool: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
