"""The rigid Euler level: the paper's gas dynamics in the pores and the column.

Two parts: :func:`~shockbed.models.euler.solver.run` advances any 1D problem
with the compiled loop of :mod:`shockbed.numerics.stepper` (arrays in, arrays
out; the verification tests use it directly for Sod, closed tubes, rest
states and the Darcy limit), and :func:`build` and :func:`solve` here set up
a scene's tube and run it (the level's entry points, see
:mod:`shockbed.models`).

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

from dataclasses import dataclass

import numpy as np

from ... import gas
from ...scene import Scene
from ..common import (ProbeRun, covered_probes, first_sample, layer_grid, probe_stencil,
                      shock_face)
from .solver import Porous, RunResult, run

#: the level's entry points, and the solver of any 1D problem below them
__all__ = ["LEVEL", "READS", "Setup", "build", "solve", "announce", "run_arguments", "run_attrs",
           "domain", "Porous", "RunResult", "run"]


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
    return gas.diaphragm_pressure_ratio(scene.ms, scene.ambient.T1, gamma=scene.gas.props.gamma)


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
    amb, g = scene.ambient, scene.gas.props
    rho1 = amb.p1 / (g.R * amb.T1)
    wave_speed = scene.ms * float(gas.sound_speed(amb.T1, g.gamma, g.R))
    right = np.arange(n) >= face
    if scene.geometry.tube == "shock_tube":
        ratio = driver_ratio(scene)
        p4 = ratio * amb.p1
        rho = np.where(right, p4 / (g.R * amb.T1), rho1)
        p = np.where(right, p4, amb.p1)
        t_hit = (face - n_layer) * dx / wave_speed
        extra = {"p4": float(p4), "diaphragm_ratio": float(ratio),
                 "diaphragm_ratio_source": ("set" if scene.geometry.diaphragm_ratio is not None
                                            else "ideal shock-tube relation for ms"),
                 "channel_mm": float(scene.geometry.channel_mm),
                 "driver_mm": float(scene.geometry.driver_mm)}
        return rho, np.zeros(n), p, t_hit, "wall", extra
    state2 = gas.normal_shock(scene.ms, amb.p1, amb.T1, g.gamma, g.R)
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
    n_gap: int = 0                # gas cells between the end-wall and the layer's first cell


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
    shockbed.models.SimulationError
        As :func:`~shockbed.models.euler.solver.run`.
    """
    scene, dx, t_hit = setup.scene, setup.dx, setup.t_hit
    out = scene.output
    sample_dt = out.sample_us * 1e-6
    names, _, _, xs, _ = setup.probes
    announce(setup, progress)
    result = run(*setup.state, dx, t_hit + out.t_end_ms * 1e-3, porous=setup.porous,
                 bc_left="wall", **run_arguments(setup))
    field = None
    if out.field:
        field = (result.field_times - t_hit, result.field_x, result.field)
    times = (setup.first + np.arange(result.samples.shape[2])) * sample_dt
    return ProbeRun(names, xs, times, result.samples, run_attrs(setup, result), field)


def announce(setup: Setup, progress, detail: str = "") -> None:
    """Tell ``progress`` (if any) what is about to run; ``detail`` joins the tube's name."""
    if progress:
        scene = setup.scene
        progress(f"{scene.layer.props[0].id} L={scene.layer.depth_mm:g} mm "
                 f"({scene.geometry.tube}{detail}): {setup.n} cells, "
                 f"dx={setup.dx * 1e3:.4g} mm, to t={scene.output.t_end_ms:g} ms")


def run_arguments(setup: Setup) -> dict:
    """Keyword arguments of a tube's run (gas, options, far boundary, probes, samples, field).

    The same for :func:`~shockbed.models.euler.solver.run` and the deformable
    level's :func:`~shockbed.models.deformable.run`.
    """
    scene = setup.scene
    sample_dt = scene.output.sample_us * 1e-6
    _, cells, weights, _, _ = setup.probes
    g = scene.gas.props
    return dict(solid_T=scene.ambient.T1, model=scene.model, numerics=scene.numerics,
                bc_right=setup.bc_right, probe_cells=cells, probe_weights=weights,
                gamma=g.gamma, r_gas=g.R, transport=g,
                sample_t0=setup.t_hit + setup.first * sample_dt, sample_dt=sample_dt,
                **setup.field_kw)


def run_attrs(setup: Setup, result) -> dict:
    """The run file's attributes of a tube's grid, cost and probes (also the deformable level's)."""
    return {
        "cells": int(setup.n), "cells_layer": int(setup.n_layer), "dx": float(setup.dx),
        "steps": int(result.steps), "wall_time_s": float(result.wall_time_s),
        "cell_updates_per_s": float(result.cell_updates_per_s),
        "jump_choked_steps": int(result.chokes), "compile_s": float(result.compile_s),
        "probes_not_covered": " ".join(setup.probes[4]), **setup.extra,
    }
