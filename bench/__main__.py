"""Run every benchmark module (``python -m bench`` or ``make bench``); ``python -m bench NAME``
runs only ``bench/bench_NAME.py``."""
import importlib
import pkgutil
import sys
from pathlib import Path


def main(argv: list[str]) -> None:
    names = sorted(m.name for m in pkgutil.iter_modules([str(Path(__file__).parent)])
                   if m.name.startswith("bench_"))
    chosen = [f"bench_{a}" for a in argv] or names
    for name in chosen:
        if name not in names:
            sys.exit(f"bench: no benchmark '{name}' (known: {', '.join(names)})")
        print(f"== {name}", file=sys.stderr)
        importlib.import_module(f"bench.{name}").main()


if __name__ == "__main__":
    main(sys.argv[1:])
