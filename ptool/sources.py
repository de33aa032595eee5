"""The source files a piece of ptool runs: every ptool module it imports, directly or not.

Read from the code's own import statements (functions included), never by importing it; used
to key simulation results to the code that made them and to check each pipeline stage's
declared dependencies. The one module loaded by name, a task's world (``importlib.import_module``
in `ptool.sim.run`), is added from the task registry wherever ``ptool.sim.run`` is reached.
"""
import ast
import importlib.util
from pathlib import Path


def _file(name: str) -> Path | None:
    """Source file of module ``name`` when it is a ptool module, else None."""
    if name.split(".")[0] != "ptool":
        return None
    try:
        spec = importlib.util.find_spec(name)
    except (ModuleNotFoundError, ValueError):  # `from module import name`: not a module
        return None
    if spec is None or not spec.origin or not spec.origin.endswith(".py"):
        return None
    return Path(spec.origin)


def imported_modules(source: str, package: str) -> set[str]:
    """Names of the modules (or names in modules) imported anywhere in ``source``, relative
    imports resolved against ``package``."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = (importlib.util.resolve_name("." * node.level + (node.module or ""), package)
                    if node.level else node.module)
            names |= {base} | {f"{base}.{a.name}" for a in node.names}
    return names


def module_sources(roots) -> dict[str, Path]:
    """{module name: source file} of ``roots`` and every ptool module they import, directly
    or not, with the packages' ``__init__`` files (importing a module runs them) and, once
    ``ptool.sim.run`` is reached, every task's world module."""
    from ptool.tasks import REGISTRY

    seen, todo = {}, set(roots)
    while todo:
        name = todo.pop()
        path = _file(name)
        if name in seen or path is None:
            continue
        seen[name] = path
        if name == "ptool.sim.run":
            todo |= {task.world for task in REGISTRY.values()}
        parts = name.split(".")
        todo |= {".".join(parts[:k]) for k in range(1, len(parts))}
        package = name if path.name == "__init__.py" else ".".join(parts[:-1])
        todo |= imported_modules(path.read_text(), package)
    return dict(sorted(seen.items()))
