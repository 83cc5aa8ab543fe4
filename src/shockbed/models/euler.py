"""The rigid Euler level: the paper's gas dynamics in the pores and the column.

Two parts: :func:`run` advances any 1D problem with the compiled loop of
:mod:`shockbed.numerics.stepper` (arrays in, arrays out; the verification
tests use it directly for Sod, closed tubes, rest states and the Darcy
limit), and :func:`build` and :func:`solve` set up a scene's tube and run it
(the level's entry points, see :mod:`shockbed.models`).

The domain runs from the end-wall (x = 0, rigid) through the layer
(0 <= x <= L) and the gas ahead of it.  Two tubes (``geometry.tube``):

``column`` (the short scene)
    A gas column to a transmissive far boundary; the incident shock starts
    ``shock_offset_mm`` above probe G with the post-shock state from the
    normal-shock relations behind it, so the test time is unlimited.
``shock_tube`` (the full tube of the paper's section 2)
    The channel up to the diaphragm and the closed driver behind it, both at
    rest at t_start with the driver at p4 = ``diaphragm_ratio`` * p1; the
    shock forms at the diaphragm, and the contact surface and the rarefaction
    reflected from the driver end eventually end the test time.

In both, t = 0 is the moment the (ideal) incident shock reaches the layer
surface and the samples start when it is ``shock_offset_mm`` above G, so
the two tubes share one time grid.
"""

from __future__ import annotations

import inspect
import time
from dataclasses import dataclass, field

import numpy as np

from .. import gas
from ..numerics import stepper
from ..numerics.fluxes import FLUX_CODES
from ..numerics.porosity_jump import INTERFACE_CODES
from ..numerics.reconstruction import LIMITER_CODES
from ..numerics.sources import DRAG_CODES, ENERGY_CODES, HEAT_CODES, NUSSELT_CODES, SOURCE_CODES
from ..numerics.stepper import TIME_CODES
from ..scene import Model, Numerics, Scene
from .common import (ProbeRun, SimulationError, covered_probes, first_sample, layer_grid,
                     probe_stencil, shock_face)

BCS = {"wall": stepper.BC_WALL, "transmissive": stepper.BC_TRANSMISSIVE,
       "reservoir": stepper.BC_RESERVOIR}


@dataclass(frozen=True)
class Porous:
    """The porous cells next to the left boundary.

    Parameters
    ----------
    n_cells : int
        Number of porous cells (cells 0 .. n_cells-1).
    eps : float
        Porosity.
    d : float
        Particle diameter in m.
    solid_capacity : float
        Solid heat capacity per mixture volume, (1 - eps) rho_p c_s, J/(m^3 K).
    """

    n_cells: int
    eps: float
    d: float
    solid_capacity: float


@dataclass
class RunResult:
    """Final state, probe samples and cost of one run."""

    rho: np.ndarray
    u: np.ndarray
    p: np.ndarray
    solid_T: np.ndarray
    conserved: tuple
    samples: np.ndarray            # (n_probes, 3, n_samples): p, T, u
    sample_times: np.ndarray       # in the problem's clock
    field: np.ndarray              # (n_field_times, n_field_x) pressure
    field_times: np.ndarray
    field_x: np.ndarray
    steps: int
    wall_time_s: float
    chokes: int
    compile_s: float = 0.0         # compilation or cache loading before the timed run
    extra: dict = field(default_factory=dict)

    @property
    def cell_updates_per_s(self) -> float:
        """Throughput of the compiled loop."""
        return self.rho.size * self.steps / max(self.wall_time_s, 1e-12)


# position of t_stop in the arguments of stepper.advance (read from its signature)
_T_STOP = list(inspect.signature(stepper.advance.py_func).parameters).index("t_stop")


def _compile(args):
    """Compile (or load from the cache) the loop on a throw-away copy; return its cost in s.

    With t_stop = 0 the loop returns after one pass over the cells, so the
    timed run afterwards measures the computation alone.
    """
    if stepper.advance.signatures:
        return 0.0
    start = time.perf_counter()
    dry = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
    dry[_T_STOP] = 0.0
    stepper.advance(*dry)
    return time.perf_counter() - start


def run(rho, u, p, dx, t_end, *, porous: Porous | None = None, solid_T=None,
        model: Model = Model(), numerics: Numerics = Numerics(),
        bc_left="wall", bc_right="transmissive", reservoir=(1.0, 1.0),
        probe_cells=(), probe_weights=(), sample_t0=0.0, sample_dt=None,
        field_stride=0, field_t0=0.0, field_dt=None, field_cells=None, max_steps=10_000_000,
        gamma=gas.GAMMA, r_gas=gas.R_AIR, skip_uniform=True):
    """Advance a 1D state to ``t_end`` with the compiled loop.

    Parameters
    ----------
    rho, u, p : array_like
        Initial primitive state per cell (interstitial velocity in the layer).
    dx : float
        Cell size.
    t_end : float
        End time (the run starts at 0).
    porous : Porous, optional
        Porous cells at the left end; None for pure gas.
    solid_T : array_like, optional
        Initial solid temperature (default: the gas temperature).
    model, numerics : Model, Numerics
        Options as in a :class:`~shockbed.scene.Scene`.
    bc_left, bc_right : {"wall", "transmissive", "reservoir"}
        Boundary conditions ("reservoir" only on the right: fixed density and
        pressure given by ``reservoir``).
    probe_cells, probe_weights : sequence
        Probe stencils from :func:`probe_stencil`.
    sample_t0, sample_dt : float
        Sample grid of the probes (``sample_dt`` None: no probes sampled).
    field_stride, field_t0, field_dt, field_cells :
        Pressure field every ``field_stride`` cells on a time grid (0: off), for
        the first ``field_cells`` cells (default: all).
    max_steps : int
        Safety limit.
    skip_uniform : bool
        Leave cells holding the undisturbed far state out of the update (exact).

    Returns
    -------
    RunResult

    Raises
    ------
    SimulationError
        On a non-physical state (with time, cell, position and state) or an
        unsupported configuration at the porosity jump.
    """
    rho = np.array(rho, dtype=float)
    u = np.array(u, dtype=float)
    p = np.array(p, dtype=float)
    n = rho.size
    porous = porous or Porous(0, 1.0, 1.0, 1.0)
    if not 0 <= porous.n_cells <= n:
        raise ValueError(f"porous.n_cells = {porous.n_cells} must be in [0, {n}]")
    for name, value in (("bc_left", bc_left), ("bc_right", bc_right)):
        if value not in BCS or (value == "reservoir" and name == "bc_left"):
            raise ValueError(f"{name} = {value!r}; choose one of {sorted(BCS)} (reservoir: right only)")
    phi = np.where(np.arange(n) < porous.n_cells, porous.eps, 1.0)
    q0 = phi * rho
    q1 = q0 * u
    q2 = phi * (p / (gamma - 1.0) + 0.5 * rho * u * u)
    tp = np.array(p / (rho * r_gas) if solid_T is None else solid_T, dtype=float) * np.ones(n)

    n_probes = len(probe_cells)
    if sample_dt is None or n_probes == 0:
        n_samples, sample_dt = 0, 1.0
    else:
        n_samples = int(np.floor((t_end - sample_t0) / sample_dt * (1 + 1e-12))) + 1
    samples = np.zeros((n_probes, 3, max(n_samples, 0)))
    if field_stride and field_dt:
        n_fx = min(n, field_cells or n) // field_stride
        n_ft = int(np.floor((t_end - field_t0) / field_dt * (1 + 1e-12))) + 1
    else:
        field_stride, field_dt, n_fx, n_ft = 1, 1.0, 0, 0
    field_out = np.zeros((n_ft, n_fx))

    args = [q0, q1, q2, tp, porous.n_cells, float(dx), float(t_end), float(numerics.cfl),
        gamma, r_gas, gas.K_AIR,
        FLUX_CODES[numerics.flux], int(numerics.order), LIMITER_CODES[numerics.limiter],
        INTERFACE_CODES[numerics.interface], TIME_CODES[numerics.time_integration],
        float(porous.eps), float(porous.d), float(porous.solid_capacity),
        DRAG_CODES[model.drag], HEAT_CODES[model.heat_exchange], ENERGY_CODES[model.energy_source],
        SOURCE_CODES[numerics.sources], float(model.ergun_A), float(model.ergun_B),
        BCS[bc_left], BCS[bc_right], float(reservoir[0]), float(reservoir[1]),
        np.asarray(probe_cells, dtype=np.int64), np.asarray(probe_weights, dtype=float),
        float(sample_t0), float(sample_dt), samples,
        int(field_stride), float(field_t0), float(field_dt), field_out, int(max_steps),
        bool(skip_uniform), NUSSELT_CODES[model.nusselt_floor]]
    compile_s = _compile(args)
    start = time.perf_counter()
    status, steps, t, bad, chokes = stepper.advance(*args)
    wall = time.perf_counter() - start

    if status == stepper.STATUS_NONPHYSICAL:
        ph = phi[bad]
        r_bad = q0[bad] / ph
        u_bad = q1[bad] / q0[bad]
        p_bad = (gamma - 1.0) * (q2[bad] / ph - 0.5 * r_bad * u_bad ** 2)
        raise SimulationError(
            f"non-physical state at t = {t:.6e} s (step {steps}) in cell {bad} "
            f"(x = {(bad + 0.5) * dx:.6g} m, {'layer' if bad < porous.n_cells else 'gas'}): "
            f"rho = {r_bad:.6g} kg/m3, u = {u_bad:.6g} m/s, p = {p_bad:.6g} Pa; "
            f"try a smaller numerics.cfl, numerics.sources = exact, or a finer grid")
    if status == stepper.STATUS_JUMP_UNSUPPORTED:
        raise SimulationError(
            f"supersonic flow at the porosity jump (face {bad}, x = {bad * dx:.6g} m) at "
            f"t = {t:.6e} s: the well-balanced jump solver handles subsonic and choked entry only")
    if status == stepper.STATUS_MAX_STEPS:
        raise SimulationError(f"max_steps = {max_steps} reached at t = {t:.6e} s of {t_end:.6e} s")

    rho_f = q0 / phi
    u_f = q1 / q0
    p_f = (gamma - 1.0) * (q2 / phi - 0.5 * rho_f * u_f ** 2)
    centres = (np.arange(n) + 0.5) * dx
    return RunResult(
        rho=rho_f, u=u_f, p=p_f, solid_T=tp, conserved=(q0, q1, q2), samples=samples,
        sample_times=sample_t0 + sample_dt * np.arange(n_samples),
        field=field_out, field_times=field_t0 + field_dt * np.arange(n_ft),
        field_x=centres[field_stride // 2::field_stride][:n_fx],
        steps=int(steps), wall_time_s=wall, chokes=int(chokes), compile_s=compile_s)


# ------------------------------------------------------------------ the level
LEVEL = "euler"

#: the scene fields this level reads (a section name: all its fields)
READS = ("ms", "layer", "ambient", "probes", "geometry",
         "model.drag", "model.heat_exchange", "model.energy_source", "model.ergun_A",
         "model.ergun_B", "model.nusselt_floor",
         "numerics.cells_per_mm", "numerics.cfl", "numerics.flux", "numerics.order",
         "numerics.limiter", "numerics.interface", "numerics.sources",
         "numerics.time_integration", "output")


def domain(scene: Scene):
    """Grid of a column scene: cell size (m), number of cells, porous cells, shock cell.

    For a shock-tube scene the last value is the diaphragm face and the domain
    ends at the driver's end-wall.
    """
    dx, n_layer = layer_grid(scene)
    geo = scene.geometry
    if geo.tube == "shock_tube":
        diaphragm = int(round(geo.channel_mm * 1e-3 / dx))
        return dx, diaphragm + int(round(geo.driver_mm * 1e-3 / dx)), n_layer, diaphragm
    return dx, n_layer + int(round(geo.column_mm * 1e-3 / dx)), n_layer, shock_face(scene, dx)


def driver_ratio(scene: Scene) -> float:
    """p4/p1 of a shock-tube scene: as set, or the ideal relation for ``scene.ms``."""
    geo = scene.geometry
    if geo.diaphragm_ratio is not None:
        return float(geo.diaphragm_ratio)
    return gas.diaphragm_pressure_ratio(scene.ms, scene.ambient.T1)


def probe_layout(scene: Scene, dx: float, n_layer: int, n: int):
    """Probe names, stencils and positions; in-layer probes the layer does not cover.

    Returns
    -------
    tuple
        (names, cells, weights, x in m, names left out).
    """
    depth = n_layer * dx
    names, xs, left_out = covered_probes(scene, depth)
    cells, weights = [], []
    for x in xs:
        lo, hi = (0, n_layer - 1) if x <= depth else (n_layer, n - 1)
        c, w = probe_stencil(x, dx, lo, hi)
        cells.append(c)
        weights.append(w)
    return names, cells, weights, xs, left_out


def _initial_state(scene: Scene, dx: float, n: int, n_layer: int, face: int):
    """Initial rho, u, p, the time the ideal shock reaches the surface, right BC, extras."""
    amb = scene.ambient
    rho1 = amb.p1 / (gas.R_AIR * amb.T1)
    wave_speed = scene.ms * float(gas.sound_speed(amb.T1))
    right = np.arange(n) >= face
    if scene.geometry.tube == "shock_tube":
        ratio = driver_ratio(scene)
        p4 = ratio * amb.p1
        rho = np.where(right, p4 / (gas.R_AIR * amb.T1), rho1)
        p = np.where(right, p4, amb.p1)
        t_hit = (face - n_layer) * dx / wave_speed
        extra = {"p4": float(p4), "diaphragm_ratio": float(ratio),
                 "diaphragm_ratio_source": ("set" if scene.geometry.diaphragm_ratio is not None
                                            else "ideal shock-tube relation for ms"),
                 "channel_mm": float(scene.geometry.channel_mm),
                 "driver_mm": float(scene.geometry.driver_mm)}
        return rho, np.zeros(n), p, t_hit, "wall", extra
    state2 = gas.normal_shock(scene.ms, amb.p1, amb.T1)
    rho = np.where(right, state2.rho, rho1)
    u = np.where(right, -state2.u, 0.0)
    p = np.where(right, state2.p, amb.p1)
    return rho, u, p, (face - n_layer) * dx / wave_speed, "transmissive", {}


@dataclass
class Setup:
    """A scene's tube ready to run: grid, initial state, probes and sample grid."""

    scene: Scene
    dx: float
    n: int
    n_layer: int
    state: tuple                  # rho, u, p per cell
    t_hit: float                  # when the ideal incident shock reaches the surface
    bc_right: str
    porous: Porous
    probes: tuple                 # names, cells, weights, x, names left out
    first: float                  # index of the first sample
    field_kw: dict                # the pressure-field arguments of run()
    extra: dict                   # attributes of the tube (shock tube: driver)


def build(scene: Scene) -> Setup:
    """The grid, initial state, probe stencils and sample grid of a scene."""
    material, d_mm, eps, solid_cp = scene.layer.props
    dx, n, n_layer, face = domain(scene)
    rho, u, p, t_hit, bc_right, extra = _initial_state(scene, dx, n, n_layer, face)
    out = scene.output
    field_kw = {}
    if out.field:
        field_dt = out.field_dt_us * 1e-6
        field_kw = dict(field_stride=max(1, int(round(out.field_dx_mm * 1e-3 / dx))),
                        field_dt=field_dt, field_cells=int(round(out.field_x_max_mm * 1e-3 / dx)),
                        field_t0=t_hit + np.ceil(-t_hit / field_dt - 1e-9) * field_dt)
    return Setup(scene=scene, dx=dx, n=n, n_layer=n_layer, state=(rho, u, p), t_hit=t_hit,
                 bc_right=bc_right,
                 porous=Porous(n_layer, eps, d_mm * 1e-3, (1.0 - eps) * material.rho_p * solid_cp),
                 probes=probe_layout(scene, dx, n_layer, n),
                 first=first_sample(scene, dx, n_layer, out.sample_us * 1e-6),
                 field_kw=field_kw, extra=extra)


def solve(setup: Setup, progress=None) -> ProbeRun:
    """Run a built scene to ``output.t_end_ms`` and return its probe traces.

    Raises
    ------
    SimulationError
        As :func:`run`.
    """
    scene, dx, t_hit = setup.scene, setup.dx, setup.t_hit
    out = scene.output
    sample_dt = out.sample_us * 1e-6
    names, cells, weights, xs, left_out = setup.probes
    if progress:
        progress(f"{scene.layer.props[0].id} L={scene.layer.depth_mm:g} mm "
                 f"({scene.geometry.tube}): {setup.n} cells, dx={dx * 1e3:.4g} mm, "
                 f"to t={out.t_end_ms:g} ms")
    result = run(*setup.state, dx, t_hit + out.t_end_ms * 1e-3, porous=setup.porous,
                 solid_T=scene.ambient.T1, model=scene.model, numerics=scene.numerics,
                 bc_left="wall", bc_right=setup.bc_right,
                 probe_cells=cells, probe_weights=weights,
                 sample_t0=t_hit + setup.first * sample_dt, sample_dt=sample_dt, **setup.field_kw)
    field = None
    if out.field:
        field = (result.field_times - t_hit, result.field_x, result.field)
    attrs = {
        "cells": int(setup.n), "cells_layer": int(setup.n_layer), "dx": float(dx),
        "steps": int(result.steps), "wall_time_s": float(result.wall_time_s),
        "cell_updates_per_s": float(result.cell_updates_per_s),
        "jump_choked_steps": int(result.chokes), "compile_s": float(result.compile_s),
        "probes_not_covered": " ".join(left_out), **setup.extra,
    }
    times = (setup.first + np.arange(result.samples.shape[2])) * sample_dt
    return ProbeRun(names, xs, times, result.samples, attrs, field)
