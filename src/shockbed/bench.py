"""Throughput benchmark of the compiled loop (``shockbed bench``).

Prints one JSON line per case: case, cells, steps, wall_s (fastest of
``repeat`` runs, compilation excluded), mcups (million cell updates per
second), and l1_density where an exact solution exists.  The first call's
extra time is reported once as ``compile_s``.

Cases: ``sod`` (the standard Sod problem, 3200 cells, t = 0.2, HLLC +
MUSCL-Hancock, CFL 0.8), ``full`` (N4, L = 84 mm, the production grid),
``full_4x`` (the same on a 4x finer grid) and ``deformable`` (N4, L = 138 mm,
6 ms, the production grid, ``model.skeleton = deformable`` at the default
stiffness; its line adds ``rigid_wall_s``, the rigid run of the same scene,
and ``ratio_to_rigid``, the deformable wall time over that), ``lifted_bed``
(the experiment of Rogue et al. 1998, ``config/experiments/lifted_bed.yaml``:
a 4.5 m shock tube to 8 ms, the bed 3130 mm off the end-wall, the rigid level;
its line names the ``level``) and ``lifted_bed_deformable`` (the same tube at
the deformable level: run by default once that level computes a bed off the
end-wall).

If ``clawpack`` is importable, a ``pyclaw_sod`` line follows the ``sod`` case:
PyClaw (Roe solver with entropy fix, MC limiter, Fortran kernels) on the
identical Sod problem, on the grid whose L1 density error matches shockbed's,
with its throughput and ``time_ratio`` = PyClaw wall time / shockbed wall
time at that equal accuracy (above 1: shockbed is faster).  Installing it
needs a Fortran compiler::

    apt-get install gfortran      # Debian/Ubuntu
    pip install clawpack
"""

from __future__ import annotations

import json
import logging
import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from . import exact
from .models import euler
from .scene import Numerics, Scene
from .simulate import simulate

#: the Sod problem on [0, 1] (gamma 1.4, R = 1): left and right states, end time
SOD_LEFT = (1.0, 0.0, 1.0)
SOD_RIGHT = (0.125, 0.0, 0.1)
SOD_T_END = 0.2
SOD_CELLS = 3200
#: PyClaw grids tried to locate the one of equal accuracy
PYCLAW_PROBE_CELLS = (800, 1600, 3200, 6400)


def sod_exact(cells):
    """Exact (rho, u, p) of the Sod problem at the cell centres of a uniform grid at t = 0.2."""
    x = (np.arange(cells) + 0.5) / cells
    return exact.sample(SOD_LEFT, SOD_RIGHT, (x - 0.5) / SOD_T_END)


def sod(cells=SOD_CELLS, numerics=Numerics()):
    """The standard Sod problem on [0, 1] to t = 0.2 (gamma 1.4, R = 1).

    Parameters
    ----------
    cells : int
        Number of cells.
    numerics : Numerics
        Scheme options (CFL, flux, reconstruction, time integration).

    Returns
    -------
    (RunResult, float)
        The run and the L1 error of the density, mean |rho - rho_exact|.

    Raises
    ------
    SimulationError
        When the scheme produces a non-physical state (stability studies).
    """
    dx = 1.0 / cells
    x = (np.arange(cells) + 0.5) * dx
    left = x < 0.5
    result = euler.run(np.where(left, SOD_LEFT[0], SOD_RIGHT[0]), np.zeros(cells),
                       np.where(left, SOD_LEFT[2], SOD_RIGHT[2]), dx, SOD_T_END,
                       bc_left="transmissive", numerics=numerics, r_gas=1.0)
    rho_exact, _, _ = sod_exact(cells)
    return result, float(np.mean(np.abs(result.rho - rho_exact)))


def _full(scale):
    scene = Scene().with_overrides({"layer.material": "N4", "layer.depth_mm": 84.0,
                                    "numerics.cells_per_mm": 4.0 * scale})
    ds = simulate(scene)
    return ds.attrs["cells"], ds.attrs["steps"], ds.attrs["wall_time_s"], None


def _sod_case():
    result, l1 = sod()
    return result.rho.size, result.steps, result.wall_time_s, l1


#: the ``deformable`` case: the scene the deformable level's cost goal is stated for (at
#: most 3x the rigid run at the default stiffness, docs/deformable.md)
DEFORMABLE_SCENE = {"layer.material": "N4", "layer.depth_mm": 138.0, "output.t_end_ms": 6.0,
                    "numerics.cells_per_mm": 4.0}


def _deformable_case(options=None):
    scene = Scene().with_overrides(DEFORMABLE_SCENE)
    rigid = simulate(scene).attrs["wall_time_s"]
    ds = simulate(scene.with_overrides({"model.skeleton": "deformable", **(options or {})}))
    return ds.attrs["cells"], ds.attrs["steps"], ds.attrs["wall_time_s"], None, \
        {"rigid_wall_s": rigid,
         **({"options": " ".join(f"{k}={v}" for k, v in options.items())} if options else {})}


#: the deformable case with each dissipative option on (issue 18), at its proposed value
DISSIPATIVE_OPTIONS = {"friction": {"model.wall_friction": 0.3},
                       "viscosity": {"model.compaction_viscosity": 1.0e4},
                       "plastic": {"model.skeleton_law": "plastic"}}


#: the checkout's config folder (the bench reads the workflow's scenes from it)
CONFIG_DIR = Path(__file__).resolve().parents[2] / "config"
#: the workflow's configuration: its production deformable level is a bench case
CONFIG = CONFIG_DIR / "config.yaml"


def production_options() -> dict:
    """The overrides of the figures' deformable level (``model_studies.beyond.deformable`` of
    config/config.yaml: side-wall friction and the continuous grain flux), read when a case
    asks for them, without ``model.skeleton`` (the deformable case sets it)."""
    data = yaml.safe_load(CONFIG.read_text(encoding="utf-8"))
    options = dict(data["model_studies"]["beyond"]["deformable"])
    options.pop("model.skeleton", None)
    return options


#: the ``lifted_bed`` cases: the experiment of Rogue et al. (1998), a 4.5 m shock tube to
#: 8 ms with a bed off the end-wall; one case per shot (model level) of the file
LIFTED_BED = CONFIG_DIR / "experiments" / "lifted_bed.yaml"


def lifted_bed_scene(shot: str) -> Scene:
    """The scene of one shot of ``config/experiments/lifted_bed.yaml`` (its base scene + set).

    Read as :func:`shockbed.experiment.load` reads it (which checks the whole file;
    the bench sits below it and takes the two fields it needs).
    """
    data = yaml.safe_load(LIFTED_BED.read_text(encoding="utf-8"))
    sets = {str(item["id"]): item.get("set") or {} for item in data["shots"]}
    if shot not in sets:
        raise ValueError(f"{LIFTED_BED}: no shot {shot!r}; shots: {', '.join(sets)}")
    return Scene.from_dict(data["scene"]).with_overrides(sets[shot])


def _lifted_bed_case(shot):
    ds = simulate(lifted_bed_scene(shot))
    return ds.attrs["cells"], ds.attrs["steps"], ds.attrs["wall_time_s"], None, \
        {"level": shot}


CASES = {"sod": _sod_case, "full": lambda: _full(1), "full_4x": lambda: _full(4),
         "deformable": _deformable_case, "lifted_bed": lambda: _lifted_bed_case("rigid"),
         "lifted_bed_deformable": lambda: _lifted_bed_case("deformable"),
         **{f"deformable_{name}": (lambda o=options: _deformable_case(o))
            for name, options in DISSIPATIVE_OPTIONS.items()},
         "deformable_production": lambda: _deformable_case(production_options()),
         "deformable_production_plastic": lambda: _deformable_case(
             {**production_options(), **DISSIPATIVE_OPTIONS["plastic"]})}


# ------------------------------------------------------------------ PyClaw
def _import_pyclaw():
    """``(pyclaw, riemann)``, imported so that PyClaw leaves no files behind.

    Importing ``clawpack.pyclaw`` opens a log file ``pyclaw.log`` in the
    working directory; the import runs in a temporary directory, removed
    right after, and PyClaw's loggers are limited to warnings. ``clawpack`` is an
    optional dependency: it is imported here, only when a comparison asks for it.
    """
    if "clawpack.pyclaw" not in sys.modules:
        here = os.getcwd()
        scratch = tempfile.mkdtemp(prefix="shockbed-pyclaw-")
        os.chdir(scratch)
        try:
            from clawpack import pyclaw  # noqa: F401
        finally:
            os.chdir(here)
            shutil.rmtree(scratch, ignore_errors=True)   # the open log file goes with it
        for name in ("pyclaw", "pyclaw.io", "pyclaw.solution", "pyclaw.controller",
                     "pyclaw.solver", "pyclaw.limiters"):
            logging.getLogger(name).setLevel(logging.WARNING)
    from clawpack import pyclaw, riemann
    return pyclaw, riemann


def pyclaw_available() -> bool:
    """True when ``clawpack.pyclaw`` and its Fortran Riemann solvers import."""
    try:
        _import_pyclaw()
    except ImportError:
        return False
    return True


def pyclaw_sod(cells, cfl=0.8):
    """The same Sod problem with PyClaw: Roe + entropy fix, MC limiter, Fortran kernels.

    Parameters
    ----------
    cells : int
        Number of cells on [0, 1].
    cfl : float
        Desired Courant number (PyClaw's ``cfl_desired``; ``cfl_max`` 1).

    Returns
    -------
    dict
        ``cells, steps, wall_s`` (time of ``Controller.run``) and ``l1_density``
        (mean |rho - rho_exact|, as :func:`sod`).
    """
    pyclaw, riemann = _import_pyclaw()
    gamma = 1.4
    claw_solver = pyclaw.ClawSolver1D(riemann.euler_with_efix_1D)
    claw_solver.kernel_language = "Fortran"
    claw_solver.limiters = pyclaw.limiters.tvd.MC
    claw_solver.bc_lower[0] = pyclaw.BC.extrap
    claw_solver.bc_upper[0] = pyclaw.BC.extrap
    claw_solver.cfl_desired = cfl
    claw_solver.cfl_max = 1.0
    domain = pyclaw.Domain([pyclaw.Dimension(0.0, 1.0, int(cells), name="x")])
    state = pyclaw.State(domain, 3)
    state.problem_data["gamma"] = gamma
    state.problem_data["gamma1"] = gamma - 1.0
    xc = state.grid.x.centers
    left = xc < 0.5
    state.q[0, :] = np.where(left, SOD_LEFT[0], SOD_RIGHT[0])
    state.q[1, :] = 0.0
    state.q[2, :] = np.where(left, SOD_LEFT[2], SOD_RIGHT[2]) / (gamma - 1.0)
    claw = pyclaw.Controller()
    claw.tfinal = SOD_T_END
    claw.solution = pyclaw.Solution(state, domain)
    claw.solver = claw_solver
    claw.num_output_times = 1
    claw.output_format = None
    claw.keep_copy = True
    claw.verbosity = 0
    start = time.perf_counter()
    claw.run()
    wall = time.perf_counter() - start
    rho = np.asarray(claw.frames[-1].q[0, :])
    rho_exact, _, _ = sod_exact(int(cells))
    return {"cells": int(cells), "steps": int(claw_solver.status["numsteps"]), "wall_s": wall,
            "l1_density": float(np.mean(np.abs(rho - rho_exact)))}


def matching_cells(cells, errors, target):
    """Grid whose error matches ``target``, by a power law fitted through measured errors.

    Parameters
    ----------
    cells, errors : sequence of float
        Measured (grid, error) pairs (at least two, errors > 0).
    target : float
        The error to match.

    Returns
    -------
    int
        The interpolated (or extrapolated) number of cells, rounded to an even
        number (at least 2) so that the Sod discontinuity at x = 0.5 lies on a
        face, as on the grids of :func:`sod`.
    """
    lc, le = np.log(np.asarray(cells, float)), np.log(np.asarray(errors, float))
    slope, icpt = np.polyfit(lc, le, 1)
    if not slope < 0:
        raise ValueError(f"errors {list(errors)} do not fall with refinement: no matching grid")
    return max(2, 2 * int(round(0.5 * math.exp((math.log(target) - icpt) / slope))))


def pyclaw_case(target_l1, shockbed_wall, repeat=3, probe_cells=PYCLAW_PROBE_CELLS):
    """The ``pyclaw_sod`` line: PyClaw on the grid of equal L1 density error.

    Parameters
    ----------
    target_l1 : float
        shockbed's L1 density error on the ``sod`` case.
    shockbed_wall : float
        shockbed's wall time on that case (s).
    repeat : int
        PyClaw runs on the matched grid; the fastest counts.
    probe_cells : sequence of int
        Grids run once to fit error against cells.

    Returns
    -------
    dict
        ``case, cells, steps, wall_s, mcups, l1_density, shockbed_l1_density,
        time_ratio``.
    """
    probes = [pyclaw_sod(n) for n in probe_cells]
    cells = matching_cells([r["cells"] for r in probes], [r["l1_density"] for r in probes],
                           target_l1)
    best = None
    for _ in range(max(1, repeat)):
        r = pyclaw_sod(cells)
        best = r if best is None or r["wall_s"] < best["wall_s"] else best
    return {"case": "pyclaw_sod", "cells": best["cells"], "steps": best["steps"],
            "wall_s": round(best["wall_s"], 4),
            "mcups": round(best["cells"] * best["steps"] / best["wall_s"] / 1e6, 2),
            "l1_density": best["l1_density"], "shockbed_l1_density": target_l1,
            "time_ratio": round(best["wall_s"] / shockbed_wall, 3)}


def main(cases=None, repeat=3, pyclaw=None):
    """Run the cases and print their JSON lines.

    Parameters
    ----------
    cases : list of str, optional
        Case names (default: all).
    repeat : int
        Runs per case; the fastest counts.
    pyclaw : bool, optional
        Compare with PyClaw after the ``sod`` case; default: when clawpack is
        importable.

    Returns
    -------
    list of dict
        The printed lines.
    """
    names = cases or list(CASES)
    unknown = set(names) - set(CASES)
    if unknown:
        raise ValueError(f"unknown bench case(s) {sorted(unknown)}; valid: {sorted(CASES)}")
    if pyclaw is None:
        pyclaw = pyclaw_available()
    lines = []

    def emit(line):
        print(json.dumps(line), flush=True)
        lines.append(line)

    start = time.perf_counter()
    _sod_case()                       # compiles (or loads the cache)
    emit({"case": "compile", "compile_s": round(time.perf_counter() - start, 3)})
    for name in names:
        best, extra = None, {}
        for _ in range(max(1, repeat)):
            cells, steps, wall, l1, *more = CASES[name]()
            best = wall if best is None else min(best, wall)
            for key, value in (more[0] if more else {}).items():   # other timings: fastest too
                extra[key] = value if isinstance(value, str) else min(value, extra.get(key, value))
        line = {"case": name, "cells": int(cells), "steps": int(steps), "wall_s": round(best, 4),
                "mcups": round(cells * steps / best / 1e6, 2)}
        if l1 is not None:
            line["l1_density"] = l1
        if "level" in extra:
            line["level"] = extra["level"]
        if "rigid_wall_s" in extra:
            line["rigid_wall_s"] = round(extra["rigid_wall_s"], 4)
            line["ratio_to_rigid"] = round(best / extra["rigid_wall_s"], 3)
        emit(line)
        if name == "sod" and pyclaw:
            emit(pyclaw_case(l1, best, repeat=repeat))
    return lines
