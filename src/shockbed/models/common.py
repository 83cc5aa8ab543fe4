"""What every model level shares: the layer grid, the probes, the sample grid, the result.

The levels discretise the layer the same way (the surface on a cell face), put
the probes at the same places and sample on the same time grid, so that runs
of different levels compare sample by sample.  Their wrappers call the
compiled loops with the arguments bound by name (:func:`kernel_args`,
:func:`run_loop`).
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


def gap_cells(scene: Scene, dx: float) -> int:
    """Gas cells between the end-wall and the layer's near face (``geometry.layer_offset_mm``).

    The cell size is the layer's (:func:`layer_grid`: its depth a whole number
    of cells), so the near face lies on the face nearest to the offset: the
    offset is rounded to a whole number of cells, by at most dx/2 (the run
    file records the one computed, ``layer_offset_mm``).  0 for the paper's
    layer on the end-wall.
    """
    offset = scene.geometry.layer_offset_mm
    return 0 if offset == 0.0 else int(round(offset * 1e-3 / dx))


def shock_start_mm(scene: Scene) -> float:
    """Where the incident shock starts: ``shock_offset_mm`` above the highest probe (G in
    the paper's layout) or the layer's far face, whichever is higher."""
    return max(scene.probes.top_mm, scene.far_face_mm) + scene.geometry.shock_offset_mm


def shock_face(scene: Scene, dx: float) -> int:
    """Face where the incident shock of a column scene starts (:func:`shock_start_mm`)."""
    return int(round(shock_start_mm(scene) * 1e-3 / dx))


def covered_probes(scene: Scene, depth: float, offset: float = 0.0):
    """Probes a run records: all but the in-layer ones (T1-T3) the layer does not cover.

    A layer of ``depth`` (m) whose near face is ``offset`` (m) from the end-wall
    covers the positions ``offset <= x <= offset + depth`` (at offset 0: x <=
    depth, the paper's rule); T1-T3 outside it, above the layer or in the gap
    below it, are left out.  A probe of any other name is recorded wherever it is.

    Returns
    -------
    tuple
        (names, x in m, names left out).
    """
    names, xs, left_out = [], [], []
    for name, x_mm in scene.probes.positions().items():
        x = x_mm * 1e-3
        if name in IN_LAYER_PROBES and (x > offset + depth if offset == 0.0
                                        else not offset <= x <= offset + depth):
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


def first_sample(scene: Scene, dx: float, n_far: int, sample_dt: float) -> float:
    """Index (float) of the first sample on the grid k * sample_dt (t = 0 at the far face).

    ``n_far`` is the far face's index (the layer's surface for a layer on
    the end-wall: its number of cells).  The traces start when the incident
    shock is at :func:`shock_start_mm` (in a column scene: at the face it
    starts from).
    """
    g = scene.gas.props
    wave_speed = scene.ms * float(gas.sound_speed(scene.ambient.T1, g.gamma, g.R))
    start = shock_start_mm(scene) * 1e-3 - n_far * dx
    if scene.geometry.tube == "column":
        start = shock_face(scene, dx) * dx - n_far * dx
    return float(np.ceil(-start / wave_speed / sample_dt - 1e-9))


def kernel_args(kernel, named: dict) -> tuple:
    """The positional arguments of a compiled kernel, bound by name from its signature.

    The loops take forty-odd positional arguments; binding them by name means
    two swapped floats cannot run silently with the wrong physics.

    Parameters
    ----------
    kernel : numba dispatcher
        A compiled kernel (its Python function, ``kernel.py_func``, gives the names).
    named : dict
        Parameter name -> value, one entry for every parameter.

    Returns
    -------
    tuple
        The values in the kernel's order.

    Raises
    ------
    TypeError
        If a parameter is missing or a name is not a parameter (both listed).
    """
    params = list(inspect.signature(kernel.py_func).parameters)
    missing = [name for name in params if name not in named]
    unexpected = sorted(set(named) - set(params))
    if missing or unexpected:
        raise TypeError(f"{kernel.py_func.__module__}.{kernel.py_func.__name__}: the arguments "
                        f"do not match its parameters; missing {missing}, unexpected {unexpected}")
    return tuple(named[name] for name in params)


def compile_loop(loop, named: dict) -> float:
    """Compile (or load from the cache) a compiled loop on a throw-away copy; return its cost in s.

    ``loop`` is a numba dispatcher with an argument ``t_stop``; with
    ``t_stop = 0`` the loop returns after one pass over the cells, so the
    timed run afterwards measures the computation alone.
    """
    if loop.signatures:
        return 0.0
    start = time.perf_counter()
    dry = {name: value.copy() if isinstance(value, np.ndarray) else value
           for name, value in named.items()}
    dry["t_stop"] = 0.0
    loop(*kernel_args(loop, dry))
    return time.perf_counter() - start


def run_loop(loop, named: dict):
    """Run a compiled loop with its arguments bound by name (:func:`kernel_args`).

    Returns
    -------
    tuple
        (what the loop returns, compilation or cache loading in s, run time in s).
    """
    args = kernel_args(loop, named)
    compile_s = compile_loop(loop, named)
    start = time.perf_counter()
    result = loop(*args)
    return result, compile_s, time.perf_counter() - start


def grid_count(t0: float, t_end: float, step: float) -> int:
    """Number of points of the time grid t0 + k step up to ``t_end``.

    The relative slack of 1e-12 keeps a point that lands on ``t_end`` up to
    round-off.
    """
    return int(np.floor((t_end - t0) / step * (1 + 1e-12))) + 1


@dataclass(frozen=True)
class SampleGrid:
    """The probe and field grids of a run, as the compiled loops take them.

    Attributes
    ----------
    sample_t0, sample_dt, n_samples :
        Probe sample times sample_t0 + k sample_dt, k < n_samples (0: none; the
        step is then a placeholder 1.0 the loop never uses).
    field_stride, field_t0, field_dt, n_field_x, n_field_t :
        Field record of every ``field_stride``-th cell (its middle one),
        ``n_field_x`` of them, at ``n_field_t`` times field_t0 + k field_dt
        (0: off; stride and step are then placeholders 1).
    """

    sample_t0: float
    sample_dt: float
    n_samples: int
    field_stride: int
    field_t0: float
    field_dt: float
    n_field_x: int
    n_field_t: int

    @property
    def loop_args(self) -> dict:
        """The grid's arguments of either compiled loop, by name."""
        return dict(sample_t0=float(self.sample_t0), sample_dt=float(self.sample_dt),
                    field_stride=int(self.field_stride), field_t0=float(self.field_t0),
                    field_dt=float(self.field_dt))

    def probe_array(self, n_probes: int) -> np.ndarray:
        """Zeros (n_probes, 3, n_samples) for pressure, temperature and velocity."""
        return np.zeros((n_probes, 3, self.n_samples))

    def field_array(self) -> np.ndarray:
        """Zeros (n_field_t, n_field_x) for one recorded field."""
        return np.zeros((self.n_field_t, self.n_field_x))

    def sample_times(self) -> np.ndarray:
        """Probe sample times, in the run's clock."""
        return self.sample_t0 + self.sample_dt * np.arange(self.n_samples)

    def field_times(self) -> np.ndarray:
        """Field record times, in the run's clock."""
        return self.field_t0 + self.field_dt * np.arange(self.n_field_t)

    def field_x(self, dx: float, n: int) -> np.ndarray:
        """Positions (m) of the field's cells in a grid of ``n`` cells of size ``dx``."""
        centres = (np.arange(n) + 0.5) * dx
        return centres[self.field_stride // 2::self.field_stride][:self.n_field_x]


def sample_grid(n: int, t_end: float, *, sample_t0=0.0, sample_dt=None, field_stride=0,
                field_t0=0.0, field_dt=None, field_cells=None) -> SampleGrid:
    """The probe and field grids of a run of ``n`` cells to ``t_end`` (both levels' wrappers).

    Parameters
    ----------
    n : int
        Cells of the domain.
    t_end : float
        End of the run (s, the run's clock).
    sample_t0, sample_dt : float
        First probe sample and sample interval (``sample_dt`` None: no samples).
    field_stride, field_t0, field_dt, field_cells :
        Field every ``field_stride`` cells (0 or ``field_dt`` None: off) on the
        time grid ``field_t0 + k field_dt``, over the first ``field_cells``
        cells (default: all).
    """
    if sample_dt is None:
        n_samples, sample_dt = 0, 1.0
    else:
        n_samples = max(grid_count(sample_t0, t_end, sample_dt), 0)
    if field_stride and field_dt:
        n_fx = min(n, field_cells or n) // field_stride
        n_ft = grid_count(field_t0, t_end, field_dt)
    else:
        field_stride, field_dt, n_fx, n_ft = 1, 1.0, 0, 0
    return SampleGrid(sample_t0, sample_dt, n_samples, field_stride, field_t0, field_dt, n_fx,
                      n_ft)
