"""What every model level shares: the layer grid, the probes, the sample grid, the result.

The levels discretise the layer the same way (the surface on a cell face), put
the probes at the same places and sample on the same time grid, so that runs
of different levels compare sample by sample.
"""

from __future__ import annotations

import dataclasses
import inspect
import time
from dataclasses import dataclass, field

import numpy as np

from .. import gas
from ..scene import Scene

#: probes inside the layer (left out when the layer does not reach them)
IN_LAYER_PROBES = ("T1", "T2", "T3")


class SimulationError(RuntimeError):
    """The run stopped on a state the model cannot continue from."""


@dataclass
class ProbeRun:
    """What a model level returns: probe traces on the sample grid and the run's attributes.

    Attributes
    ----------
    names : list of str
        Probes recorded.
    x : list of float
        Their distance from the end-wall (m).
    time : ndarray
        Sample times (s; t = 0 when the ideal incident shock reaches the surface).
    samples : ndarray
        (n_probes, 3, n_times): pressure, temperature, interstitial velocity.
    attrs : dict
        The level's own attributes of the run file (grid, steps, cost, ...).
    field : tuple, optional
        (times, x, pressure) of the pressure field, if the level records it.
    series : dict
        Further traces on ``time``, name -> 1D array (the deformable level's
        ``wall_stress``); the run file's variable of that name.
    fields : dict
        Further fields on the grid of ``field``, name -> 2D array (the
        deformable level's ``porosity_field``).
    """

    names: list
    x: list
    time: np.ndarray
    samples: np.ndarray
    attrs: dict = field(default_factory=dict)
    field: tuple | None = None
    # (``dataclasses.field``: the attribute ``field`` above hides the function here)
    series: dict = dataclasses.field(default_factory=dict)
    fields: dict = dataclasses.field(default_factory=dict)


def layer_grid(scene: Scene) -> tuple[float, int]:
    """Cell size (m) and number of cells of the layer; its surface lies on a face."""
    n_layer = max(1, int(round(scene.layer.depth_mm * scene.numerics.cells_per_mm)))
    return scene.layer.depth_mm * 1e-3 / n_layer, n_layer


def shock_start_mm(scene: Scene) -> float:
    """Where the incident shock starts: ``shock_offset_mm`` above the highest probe (G in
    the paper's layout) or the layer surface, whichever is higher."""
    return max(scene.probes.top_mm, scene.layer.depth_mm) + scene.geometry.shock_offset_mm


def shock_face(scene: Scene, dx: float) -> int:
    """Face where the incident shock of a column scene starts (:func:`shock_start_mm`)."""
    return int(round(shock_start_mm(scene) * 1e-3 / dx))


def covered_probes(scene: Scene, depth: float):
    """Probes a run records: all but the in-layer ones above a layer of ``depth`` (m).

    Returns
    -------
    tuple
        (names, x in m, names left out).
    """
    names, xs, left_out = [], [], []
    for name, x_mm in scene.probes.positions().items():
        x = x_mm * 1e-3
        if name in IN_LAYER_PROBES and x > depth:
            left_out.append(name)
            continue
        names.append(name)
        xs.append(x)
    return names, xs, left_out


def probe_stencil(x, dx, lo, hi):
    """Left cell and weight interpolating linearly between cell centres at ``x``.

    The pair is kept inside cells ``lo .. hi`` (one region of constant
    porosity); outside the centres of that range the nearest centre is used.
    """
    s = x / dx - 0.5
    cell = int(np.floor(s))
    weight = s - cell
    if cell < lo:
        return lo, 0.0
    if cell >= hi:
        return hi, 0.0
    return cell, float(weight)


def first_sample(scene: Scene, dx: float, n_layer: int, sample_dt: float) -> float:
    """Index (float) of the first sample on the grid k * sample_dt (t = 0 at the surface).

    The traces start when the incident shock is at :func:`shock_start_mm`
    (in a column scene: at the face it starts from).
    """
    g = scene.gas.props
    wave_speed = scene.ms * float(gas.sound_speed(scene.ambient.T1, g.gamma, g.R))
    start = shock_start_mm(scene) * 1e-3 - n_layer * dx
    if scene.geometry.tube == "column":
        start = shock_face(scene, dx) * dx - n_layer * dx
    return float(np.ceil(-start / wave_speed / sample_dt - 1e-9))


def compile_loop(loop, args) -> float:
    """Compile (or load from the cache) a compiled loop on a throw-away copy; return its cost in s.

    ``loop`` is a numba dispatcher with an argument ``t_stop``; with
    ``t_stop = 0`` the loop returns after one pass over the cells, so the
    timed run afterwards measures the computation alone.
    """
    if loop.signatures:
        return 0.0
    start = time.perf_counter()
    dry = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
    dry[list(inspect.signature(loop.py_func).parameters).index("t_stop")] = 0.0
    loop(*dry)
    return time.perf_counter() - start
