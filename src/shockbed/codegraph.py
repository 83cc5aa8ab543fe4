"""The package's import graph, read from the source (nothing is imported).

Two users: ``tests/test_imports.py`` checks that the imports point down the layers
and never form a cycle, and the workflow (``workflow/rules/common.smk``) makes the
code a step runs an input of its rules, so that editing a module reruns exactly the
steps that run it (Snakemake does not see changes of imported modules by itself).
A new module, or a module turned into a package, is found without any list to edit.

Every ``import`` and ``from ... import`` statement counts, at the top of a module or
inside a function (lazy imports hide dependencies from Python, not from a reader),
relative or absolute. Importing a submodule also counts as importing the packages
above it, as Python runs their ``__init__`` first.

Functions
---------
module_files
    Dotted module name -> source file, for the package.
imports_of, import_graph
    The package modules one module imports; the whole graph.
closure, code_files
    Everything that runs when some modules are imported: names, or their files.
"""

from __future__ import annotations

import ast
from pathlib import Path

#: the package's own folder (``src/shockbed``)
PACKAGE = Path(__file__).resolve().parent


def module_files(package: Path = PACKAGE) -> dict[str, Path]:
    """Dotted module name -> file, for the package.

    Parameters
    ----------
    package : pathlib.Path
        The package folder; its name is the top of the dotted names.
    """
    out = {}
    for path in sorted(Path(package).rglob("*.py")):
        parts = path.relative_to(Path(package).parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _is_package(name: str, files: dict[str, Path]) -> bool:
    return name in files and files[name].name == "__init__.py"


def _parents(name: str) -> list[str]:
    """``a.b.c`` -> ``["a", "a.b", "a.b.c"]``."""
    parts = name.split(".")
    return [".".join(parts[:k]) for k in range(1, len(parts) + 1)]


def imports_of(name: str, files: dict[str, Path]) -> set[str]:
    """Modules of ``files`` that module ``name`` imports, anywhere in its body."""
    tree = ast.parse(files[name].read_text(encoding="utf-8"), filename=str(files[name]))
    here = name if _is_package(name, files) else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")
                base = base[:len(base) - (node.level - 1)]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            # "from X import y" imports X, and X.y when y is a module
            targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
        else:
            continue
        for target in targets:
            # the packages above the target run first
            found.update(m for m in _parents(target) if m in files)
    # the packages holding the importer are running already: not an edge
    return {m for m in found if not (name == m or name.startswith(m + "."))}


def import_graph(files: dict[str, Path] | None = None) -> dict[str, set[str]]:
    """Module -> the package modules it imports (default: the installed package)."""
    files = files or module_files()
    return {name: imports_of(name, files) for name in files}


def _within(name: str, packages) -> bool:
    """True when ``name`` is one of ``packages`` or a module inside one of them."""
    return any(name == p or name.startswith(p + ".") for p in packages)


def closure(graph: dict[str, set[str]], roots, skip=()) -> set[str]:
    """The modules that run when ``roots`` are imported: the roots, the packages above
    them, and everything these import, transitively.

    Parameters
    ----------
    graph : dict
        :func:`import_graph`.
    roots : iterable of str
        Dotted module names; a package stands for all its modules.
    skip : iterable of str
        Modules or packages the walk does not enter: the parts of a module that another
        step runs (a study's figures, when only its simulations are of interest).

    Raises
    ------
    KeyError
        When a root is not a module of the graph.
    """
    roots, skip = list(roots), tuple(skip)
    unknown = sorted(r for r in roots if r not in graph)
    if unknown:
        raise KeyError(f"not modules of the package: {unknown}")
    todo = [m for r in roots for m in graph if _within(m, (r,))]
    todo += [p for r in roots for p in _parents(r) if p in graph]
    seen = set()
    while todo:
        name = todo.pop()
        if name not in seen and not _within(name, skip):
            seen.add(name)
            todo.extend(graph[name] - seen)
    return seen


def code_files(roots, skip=(), files: dict[str, Path] | None = None,
               graph: dict[str, set[str]] | None = None) -> list[Path]:
    """Source files of :func:`closure` of ``roots`` (less ``skip``), sorted.

    Parameters
    ----------
    roots, skip : iterable of str
        As :func:`closure`, e.g. ``["shockbed.simulate"]``.
    files : dict, optional
        :func:`module_files` (default: the installed package).
    graph : dict, optional
        :func:`import_graph` of ``files``, when already built.
    """
    files = files or module_files()
    graph = graph or import_graph(files)
    return sorted(files[m] for m in closure(graph, roots, skip))
