"""The one compilation setting shared by every kernel, and a cache that follows the source.

Numba's on-disk cache checks only the file that defines a function: a cached
``advance`` would survive an edit of the flux it inlines from another module
and keep running the old code.  So the cache lives in a folder named by a
hash of every kernel module (the modules that import from here, and this
one); any edit of any of them starts a fresh cache.
"""

import hashlib
import os
from pathlib import Path

from numba import config, njit

_HERE = Path(__file__).resolve()
_PACKAGE = _HERE.parents[1]
_MARKER = "_jit import "


def kernel_sources(package=_PACKAGE):
    """The modules whose compiled code a cache entry may contain, sorted.

    Parameters
    ----------
    package : Path
        Root folder of the package.

    Returns
    -------
    list of Path
        This module and every module that imports from it.
    """
    found = [p for p in package.rglob("*.py") if _MARKER in p.read_text(encoding="utf-8")]
    return sorted(set(found) | {_HERE})


def source_tag(paths):
    """Short hash of the names and contents of ``paths`` (order as given)."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _cache_dir():
    base = os.environ.get("NUMBA_CACHE_DIR") or str(_PACKAGE / "__pycache__")
    return os.path.join(base, f"kernels-{source_tag(kernel_sources())}")


# must be set before the first kernel is decorated (numba reads it then)
config.CACHE_DIR = _cache_dir()

# Fast-math without the flags that assume no NaN/inf (the positivity check
# must still see them) and without reassociation (keeps the symmetric and
# at-rest cases exact).  The numpy error model drops the zero test numba
# puts before every float division (a branch in every loop): a division by
# zero gives inf or NaN, which the positivity check reports.
FASTMATH = {"nsz", "arcp", "contract", "afn"}

# nogil: a compiled loop releases the GIL, so that the workflow's jobs, run as threads of
# one Snakemake process, compute side by side (it changes no arithmetic).
kernel = njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy")

# Per-face and per-cell functions are inlined into their loops by numba itself
# (LLVM's own inliner leaves the larger ones as calls), so that LLVM sees the
# whole loop body and can vectorise it.
inline_kernel = njit(cache=True, nogil=True, fastmath=FASTMATH, error_model="numpy",
                     inline="always")
