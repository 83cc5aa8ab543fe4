"""The code inputs of the workflow's rules come from the import graph (shockbed.codegraph).

A rule's code inputs are the modules its step calls and everything they import
(``workflow/rules/common.smk``): a module the models import is an input of the
simulations, a figure module is not, and a new module or a module turned into a package
counts without any list to edit. The rules' own lists are checked by a dry run in
``tests/test_pipeline.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from shockbed import codegraph


def write_package(root: Path, modules: dict) -> Path:
    """A package tree under ``root``: {"shockbed/models/__init__.py": "source", ...}."""
    for rel, text in modules.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root / "shockbed"


@pytest.fixture
def package(tmp_path) -> Path:
    """A small shockbed: a simulation that runs the models, a figure package that reads
    run files, and a claims package; one kernel is imported lazily, inside a function."""
    return write_package(tmp_path, {
        "shockbed/__init__.py": "",
        "shockbed/io.py": "import os\n",
        "shockbed/scene.py": "from .numerics import codes\n",
        "shockbed/numerics/__init__.py": "",
        "shockbed/numerics/codes.py": "",
        "shockbed/numerics/kernel.py": "",
        "shockbed/models/__init__.py": "from .rigid import run\n",
        "shockbed/models/rigid.py": "def run():\n    from ..numerics import kernel\n",
        "shockbed/simulate.py": "from . import io\nfrom .models import run\nfrom .scene import x\n",
        "shockbed/figures/__init__.py": "from .traces import draw\n",
        "shockbed/figures/traces.py": "from ..io import read\n",
        "shockbed/claims/__init__.py": "from .ledger import write\n",
        "shockbed/claims/ledger.py": "from .. import io\n",
        "shockbed/claims/digitised.py": "",
        "shockbed/studies/__init__.py": "",
        "shockbed/studies/study.py": ("from ..simulate import run\n"
                                      "def combine():\n    from ..figures import draw\n"
                                      "    from ..claims import write\n"),
    })


def names(package: Path, roots, skip=()) -> set[str]:
    files = codegraph.module_files(package)
    return {".".join(p.relative_to(package.parent).with_suffix("").parts)
            for p in codegraph.code_files(roots, skip, files)}


def test_the_simulation_runs_what_the_models_import_and_no_figure(package):
    sim = names(package, ["shockbed.simulate"])
    assert "shockbed.numerics.kernel" in sim           # imported inside a function
    assert {"shockbed.__init__", "shockbed.models.__init__", "shockbed.numerics.__init__",
            "shockbed.models.rigid", "shockbed.scene", "shockbed.io"} <= sim
    assert not {m for m in sim if m.startswith(("shockbed.figures", "shockbed.claims"))}


def test_a_new_module_counts_where_it_is_imported(package):
    assert "shockbed.numerics.limiter" not in names(package, ["shockbed.simulate"])
    (package / "numerics" / "limiter.py").write_text("")
    (package / "models" / "rigid.py").write_text("from ..numerics import kernel, limiter\n")
    assert "shockbed.numerics.limiter" in names(package, ["shockbed.simulate"])
    assert "shockbed.numerics.limiter" not in names(package, ["shockbed.figures"])


def test_a_package_root_stands_for_all_its_modules(package):
    claims = names(package, ["shockbed.claims"])
    # digitised.py is imported by no one: still part of the claims
    assert {"shockbed.claims.__init__", "shockbed.claims.ledger",
            "shockbed.claims.digitised", "shockbed.io", "shockbed.__init__"} <= claims
    assert "shockbed.simulate" not in claims


def test_a_module_turned_into_a_package_needs_no_edit(package):
    (package / "io.py").unlink()
    write_package(package.parent, {"shockbed/io/__init__.py": "from .netcdf import read\n",
                                   "shockbed/io/netcdf.py": ""})
    sim = names(package, ["shockbed.simulate"])
    assert {"shockbed.io.__init__", "shockbed.io.netcdf"} <= sim


def test_skip_leaves_out_what_only_another_step_runs(package):
    everything = names(package, ["shockbed.studies.study"])
    computing = names(package, ["shockbed.studies.study"],
                      skip=["shockbed.figures", "shockbed.claims"])
    assert {"shockbed.figures.traces", "shockbed.claims.ledger"} <= everything
    assert everything - computing == {"shockbed.figures.__init__", "shockbed.figures.traces",
                                      "shockbed.claims.__init__", "shockbed.claims.ledger"}
    assert {"shockbed.studies.study", "shockbed.studies.__init__",
            "shockbed.numerics.kernel"} <= computing


def test_the_cached_graph_is_the_parsed_one_and_an_edited_source_is_parsed_again(
        package, tmp_path):
    files = codegraph.module_files(package)
    cache = tmp_path / "cache" / "imports.json"
    parsed = {name: codegraph.imports_of(name, files) for name in files}
    assert codegraph.import_graph(files, cache) == parsed and cache.is_file()
    assert codegraph.import_graph(files, cache) == parsed           # read from the cache
    (package / "figures" / "traces.py").write_text("from ..io import read\nfrom .. import scene\n")
    edited = codegraph.import_graph(files, cache)
    assert edited["shockbed.figures.traces"] == {"shockbed.io", "shockbed.scene"}
    cache.write_text("{not json")                                   # a broken cache is ignored
    assert codegraph.import_graph(files, cache) == edited


def test_only_this_packages_graph_goes_to_its_cache(package, tmp_path, monkeypatch):
    monkeypatch.setattr(codegraph, "CACHE", tmp_path / "package.json")
    codegraph.import_graph(codegraph.module_files(package))          # another package
    assert not codegraph.CACHE.exists()
    assert codegraph.import_graph() == codegraph.import_graph(cache=tmp_path / "fresh.json")
    assert codegraph.CACHE.is_file()


def test_an_unknown_root_is_named():
    with pytest.raises(KeyError, match="shockbed.nothing"):
        codegraph.code_files(["shockbed.nothing"])


def test_the_package_simulations_run_the_kernels_not_the_figures():
    sim = codegraph.closure(codegraph.import_graph(), ["shockbed.simulate", "shockbed.io"])
    assert {"shockbed.models.euler.solver", "shockbed.models.deformable",
            "shockbed.numerics.stepper", "shockbed.scene"} <= sim
    assert not {m for m in sim if m.startswith(("shockbed.figures", "shockbed.claims",
                                                "shockbed.studies", "shockbed.pipeline"))}
