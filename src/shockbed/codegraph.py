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
    The package modules one module imports; the whole graph (each source's imports kept
    in a cache keyed by its contents).
closure, code_files
    Everything that runs when some modules are imported: names, or their files.
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
from pathlib import Path

#: the package's own folder (``src/shockbed``)
PACKAGE = Path(__file__).resolve().parent
#: the import targets of each source already parsed, keyed by its contents (so never stale):
#: every Snakemake start reads the graph, and parsing the package took 0.4-0.6 s of it
CACHE = PACKAGE / "__pycache__" / "codegraph-imports.json"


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


def _import_targets(text: str, here: str, filename: str = "<source>") -> list[str]:
    """Every dotted name an ``import`` statement of ``text`` names, anywhere in its body;
    relative imports resolved against the package ``here``."""
    targets = []
    for node in ast.walk(ast.parse(text, filename=filename)):
        if isinstance(node, ast.Import):
            targets += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")
                base = base[:len(base) - (node.level - 1)]
                base = ".".join(base + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            # "from X import y" imports X, and X.y when y is a module
            targets += [base] + [f"{base}.{alias.name}" for alias in node.names]
    return targets


def _edges(name: str, targets, files: dict[str, Path]) -> set[str]:
    """The modules of ``files`` that importing ``targets`` runs, for the importer ``name``."""
    # the packages above a target run first
    found = {m for target in targets for m in _parents(target) if m in files}
    # the packages holding the importer are running already: not an edge
    return {m for m in found if not (name == m or name.startswith(m + "."))}


def _here(name: str, files: dict[str, Path]) -> str:
    """The package a module's relative imports start from."""
    return name if _is_package(name, files) else name.rpartition(".")[0]


def imports_of(name: str, files: dict[str, Path]) -> set[str]:
    """Modules of ``files`` that module ``name`` imports, anywhere in its body."""
    text = files[name].read_text(encoding="utf-8")
    return _edges(name, _import_targets(text, _here(name, files), str(files[name])), files)


def _read_cache(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _write_cache(path: Path, entries: dict) -> None:
    """Atomically, and not at all where the package cannot be written to."""
    try:
        path.parent.mkdir(exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(entries, sort_keys=True), encoding="utf-8")
        os.replace(tmp, path)
    except OSError:
        pass


def import_graph(files: dict[str, Path] | None = None,
                 cache: Path | None = None) -> dict[str, set[str]]:
    """Module -> the package modules it imports (default: the installed package).

    Each source's import targets are kept in the JSON file ``cache`` under a hash of its
    text and package, so that a source is parsed again only when it changes. Default:
    :data:`CACHE` when ``files`` are this package's own, else no cache.
    """
    files = files or module_files()
    if cache is None and all(PACKAGE in Path(p).resolve().parents for p in files.values()):
        cache = CACHE
    known = _read_cache(cache) if cache else {}
    kept, graph = {}, {}
    for name, path in files.items():
        text = path.read_text(encoding="utf-8")
        here = _here(name, files)
        key = hashlib.sha1(f"{here}\n{text}".encode()).hexdigest()
        targets = known.get(key)
        if targets is None:
            targets = _import_targets(text, here, str(path))
        kept[key] = targets
        graph[name] = _edges(name, targets, files)
    if cache and kept != known:
        _write_cache(cache, kept)
    return graph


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
