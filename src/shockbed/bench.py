"""Throughput benchmark of the compiled loop (``shockbed bench``).

Prints one JSON line per case: case, cells, steps, wall_s (fastest of
``repeat`` runs, compilation excluded), mcups (million cell updates per
second), and l1_density where an exact solution exists.  The first call's
extra time is reported once as ``compile_s``.
"""

from __future__ import annotations

import json
import time

import numpy as np

from . import exact, solver
from .scene import Numerics, Scene
from .simulate import simulate


def sod(cells=3200, numerics=Numerics()):
    """The standard Sod problem on [0, 1] to t = 0.2 (gamma 1.4, R = 1)."""
    dx = 1.0 / cells
    x = (np.arange(cells) + 0.5) * dx
    left = x < 0.5
    result = solver.run(np.where(left, 1.0, 0.125), np.zeros(cells), np.where(left, 1.0, 0.1),
                        dx, 0.2, bc_left="transmissive", numerics=numerics, r_gas=1.0)
    rho_exact, _, _ = exact.sample((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), (x - 0.5) / 0.2)
    return result, float(np.mean(np.abs(result.rho - rho_exact)))


def _full(scale):
    scene = Scene().with_overrides({"layer.material": "N4", "layer.depth_mm": 84.0,
                                    "numerics.cells_per_mm": 4.0 * scale})
    ds = simulate(scene)
    return ds.attrs["cells"], ds.attrs["steps"], ds.attrs["wall_time_s"], None


def _sod_case():
    result, l1 = sod()
    return result.rho.size, result.steps, result.wall_time_s, l1


CASES = {"sod": _sod_case, "full": lambda: _full(1), "full_4x": lambda: _full(4)}


def main(cases=None, repeat=3):
    """Run the cases and print their JSON lines."""
    names = cases or list(CASES)
    unknown = set(names) - set(CASES)
    if unknown:
        raise ValueError(f"unknown bench case(s) {sorted(unknown)}; valid: {sorted(CASES)}")
    start = time.perf_counter()
    _sod_case()                       # compiles (or loads the cache)
    print(json.dumps({"case": "compile", "compile_s": round(time.perf_counter() - start, 3)}),
          flush=True)
    for name in names:
        best = None
        for _ in range(max(1, repeat)):
            cells, steps, wall, l1 = CASES[name]()
            best = wall if best is None else min(best, wall)
        line = {"case": name, "cells": int(cells), "steps": int(steps), "wall_s": round(best, 4),
                "mcups": round(cells * steps / best / 1e6, 2)}
        if l1 is not None:
            line["l1_density"] = l1
        print(json.dumps(line), flush=True)
