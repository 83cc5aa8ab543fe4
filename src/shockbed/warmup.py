"""Fill the on-disk kernel cache ahead of use, one model level at a time (``shockbed warm``).

Numba compiles a kernel the first time a process calls it and caches the result
on disk (:mod:`shockbed.numerics._jit`).  On a fresh clone every process that
starts before the cache is written compiles the same loops again: the two
pytest workers and the Snakemake process of the smoke test each spent a minute
or more on them.  Compiling each level once, the levels split over two
processes (the deformable loop alone takes as long as all the others), leaves
every later process a cache to load.

A level is warmed by running a tiny scene of it (0.2 ms on a 0.5 cells/mm grid)
through the same code path as a production run, so the cached signatures are
the ones the runs use; the rigid level also computes its run metrics (the
metrics' own compiled searches).

Warming in other processes also makes the results independent of the cache's
state.  A loop compiled in the same process as the kernels it calls differs in
rounding from the same loop loaded from the cache (measured: N2 37 mm rigid, a
fresh cache, one run after the other, pressures up to 5.5 Pa apart; the loop
compiled anew beside cached callees gives the cached bits).  So the workflow's
``onstart`` fills the cache in child processes (:func:`warm_in_children`) and its
jobs, threads of the Snakemake process, load every loop from it.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from .scene import Scene

#: level -> scene overrides of its tiny warm-up run
LEVEL_OVERRIDES = {
    "euler": {},
    "filtration": {"model.equations": "filtration"},
    "deformable": {"model.skeleton": "deformable"},
}

_TINY = {"layer": {"material": "N2", "depth_mm": 10.0},
         "numerics": {"cells_per_mm": 0.5}, "output": {"t_end_ms": 0.2}}


def warm(levels=None) -> dict[str, float]:
    """Compile (or load from the cache) the kernels of each level.

    Parameters
    ----------
    levels : iterable of str, optional
        Keys of :data:`LEVEL_OVERRIDES` (default: all).

    Returns
    -------
    dict
        Seconds each level took, in the order given.

    Raises
    ------
    ValueError
        If a level is not one of :data:`LEVEL_OVERRIDES`.
    """
    from .metrics.table import run_metrics     # lazy: xarray (module docstring of cli)
    from .simulate import simulate

    seconds = {}
    for level in LEVEL_OVERRIDES if levels is None else levels:
        if level not in LEVEL_OVERRIDES:
            raise ValueError(f"level = {level!r} is not valid; choose one of "
                             f"{sorted(LEVEL_OVERRIDES)}")
        start = time.perf_counter()
        ds = simulate(Scene.from_dict(_TINY).with_overrides(LEVEL_OVERRIDES[level]))
        if level == "euler":
            run_metrics(ds)
        seconds[level] = time.perf_counter() - start
    return seconds


#: the levels warmed side by side: the deformable loop alone takes as long as the others
SPLIT = (("deformable",), ("euler", "filtration"))


def warmed_marker() -> Path:
    """The file that says every level of this source is in the cache, for this numba and
    Python (the cache's folder is named by the kernels' source: an edit starts a new one)."""
    from numba import __version__ as numba_version, config   # after _jit set CACHE_DIR

    tag = f"warmed-numba{numba_version}-py{sys.version_info.major}{sys.version_info.minor}"
    return Path(config.CACHE_DIR) / tag


def warm_in_children(python: str = sys.executable) -> None:
    """Warm every level in child processes, :data:`SPLIT` side by side (``shockbed warm
    --children``; the workflow's ``onstart``), unless :func:`warmed_marker` says it was done.

    Parameters
    ----------
    python : str
        The interpreter of the children (default this one).

    Raises
    ------
    RuntimeError
        If a child fails, with its levels and exit status.
    """
    marker = warmed_marker()
    if marker.exists():
        return
    children = [(levels, subprocess.Popen(
        [python, "-m", "shockbed.cli", "warm", *[f"--level={lv}" for lv in levels]]))
        for levels in SPLIT]
    codes = [(levels, child.wait()) for levels, child in children]
    failed = [(levels, code) for levels, code in codes if code != 0]
    if failed:
        raise RuntimeError("shockbed warm failed: " + "; ".join(
            f"levels {', '.join(levels)} exited with {code}" for levels, code in failed))
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.touch()
