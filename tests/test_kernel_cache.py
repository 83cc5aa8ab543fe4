"""The kernel cache follows every kernel module, not only the file of each function."""

from numba import config

from shockbed.numerics import _jit


def test_every_kernel_module_is_hashed():
    names = {p.name for p in _jit.kernel_sources()}
    assert {"_jit.py", "fluxes.py", "reconstruction.py", "sources.py", "porosity_jump.py",
            "stepper.py", "finite_volume.py", "skeleton.py", "filtration.py"} <= names


def test_tag_changes_with_any_module(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("x = 1\n")
    b.write_text("y = 2\n")
    before = _jit.source_tag([a, b])
    assert _jit.source_tag([a, b]) == before
    b.write_text("y = 3\n")          # an edit of the inlined module, not of the caller
    assert _jit.source_tag([a, b]) != before


def test_cache_folder_is_named_by_the_current_sources():
    assert config.CACHE_DIR.endswith("kernels-" + _jit.source_tag(_jit.kernel_sources()))
