"""From a :class:`~shockbed.scene.Scene` to probe traces in an xarray Dataset.

The domain runs from the end-wall (x = 0, rigid) through the layer
(0 <= x <= L) and the gas column to a transmissive far boundary.  The
incident shock starts ``shock_offset_mm`` above probe G with the post-shock
state from the normal-shock relations; t = 0 is the moment it reaches the
layer surface.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import __version__, gas
from .io import annotate
from .scene import Scene
from .solver import Porous, probe_stencil, run

IN_LAYER_PROBES = ("T1", "T2", "T3")

ASSUMPTIONS = (
    "Rigid layer of constant porosity (paper assumption 10); probe positions G, T1, T2 "
    "assumed (only T3 = 18 mm above T4 is in the paper); ambient p1, T1 assumed; "
    "solid heat capacities assumed (not in the paper); Ergun B = 1.8 (text) although "
    "eq. [14] implies 4.0; energy source as set in model.energy_source."
)


def domain(scene: Scene):
    """Grid of a scene: cell size (m), number of cells, porous cells, shock cell."""
    cpm = scene.numerics.cells_per_mm
    n_layer = max(1, int(round(scene.layer.depth_mm * cpm)))
    dx = scene.layer.depth_mm * 1e-3 / n_layer            # the surface lies on a face
    n = n_layer + int(round(scene.geometry.column_mm * 1e-3 / dx))
    shock_face = int(round((scene.probes.G_mm + scene.geometry.shock_offset_mm) * 1e-3 / dx))
    return dx, n, n_layer, shock_face


def simulate(scene: Scene, progress=None) -> xr.Dataset:
    """Run one scene and return its probe traces.

    Parameters
    ----------
    scene : Scene
        The validated scene.
    progress : callable, optional
        Called with a one-line text before the run starts (for long runs).

    Returns
    -------
    xarray.Dataset
        ``pressure``, ``temperature``, ``velocity`` (probe, time) and, if
        ``scene.output.field``, ``pressure_field`` (time_field, x); provenance
        in the attributes.
    """
    material, d_mm, eps, solid_cp = scene.layer.props
    amb = scene.ambient
    state2 = gas.normal_shock(scene.ms, amb.p1, amb.T1)
    state5, _, _ = gas.reflected_shock(scene.ms, amb.p1, amb.T1)
    dx, n, n_layer, shock_face = domain(scene)
    depth = n_layer * dx
    rho1 = amb.p1 / (gas.R_AIR * amb.T1)

    post = np.arange(n) >= shock_face
    rho = np.where(post, state2.rho, rho1)
    u = np.where(post, -state2.u, 0.0)
    p = np.where(post, state2.p, amb.p1)
    wave_speed = scene.ms * float(gas.sound_speed(amb.T1))
    t_hit = (shock_face * dx - depth) / wave_speed

    # probes: T1-T3 only where the layer covers them
    names, cells, weights, xs, left_out = [], [], [], [], []
    for name, x_mm in scene.probes.positions().items():
        x = x_mm * 1e-3
        if name in IN_LAYER_PROBES and x > depth:
            left_out.append(name)
            continue
        lo, hi = (0, n_layer - 1) if x <= depth else (n_layer, n - 1)
        c, w = probe_stencil(x, dx, lo, hi)
        names.append(name)
        cells.append(c)
        weights.append(w)
        xs.append(x)

    out = scene.output
    sample_dt = out.sample_us * 1e-6
    first = np.ceil(-t_hit / sample_dt - 1e-9)
    field_kw = {}
    if out.field:
        field_dt = out.field_dt_us * 1e-6
        field_kw = dict(field_stride=max(1, int(round(out.field_dx_mm * 1e-3 / dx))),
                        field_dt=field_dt, field_cells=int(round(out.field_x_max_mm * 1e-3 / dx)),
                        field_t0=t_hit + np.ceil(-t_hit / field_dt - 1e-9) * field_dt)
    porous = Porous(n_layer, eps, d_mm * 1e-3, (1.0 - eps) * material.rho_p * solid_cp)
    if progress:
        progress(f"{material.id} L={scene.layer.depth_mm:g} mm: {n} cells, dx={dx * 1e3:.4g} mm, "
                 f"to t={out.t_end_ms:g} ms")
    result = run(rho, u, p, dx, t_hit + out.t_end_ms * 1e-3, porous=porous, solid_T=amb.T1,
                 model=scene.model, numerics=scene.numerics,
                 bc_left="wall", bc_right="transmissive",
                 probe_cells=cells, probe_weights=weights,
                 sample_t0=t_hit + first * sample_dt, sample_dt=sample_dt, **field_kw)

    time = (first + np.arange(result.samples.shape[2])) * sample_dt
    coords = {"probe": ("probe", names), "time": ("time", time),
              "x_probe": ("probe", np.array(xs))}
    data = {
        "pressure": (("probe", "time"), result.samples[:, 0, :]),
        "temperature": (("probe", "time"), result.samples[:, 1, :]),
        "velocity": (("probe", "time"), result.samples[:, 2, :]),
    }
    if out.field:
        coords["time_field"] = ("time_field", result.field_times - t_hit)
        coords["x"] = ("x", result.field_x)
        data["pressure_field"] = (("time_field", "x"), result.field)
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({
        "title": f"shockbed: Ms = {scene.ms:g} shock on a {material.id} layer of {scene.layer.depth_mm:g} mm",
        "material": material.id, "material_name": material.name,
        "depth_mm": float(scene.layer.depth_mm), "eps": float(eps), "d_mm": float(d_mm),
        "f_mm2": float((d_mm ** 2 / 180.0) * eps ** 3 / (1.0 - eps) ** 2),
        "ms": float(scene.ms), "p1": float(amb.p1), "T1": float(amb.T1),
        "p2": float(state2.p), "p5": float(state5.p),
        "cells": int(n), "cells_layer": int(n_layer), "dx": float(dx),
        "steps": int(result.steps), "wall_time_s": float(result.wall_time_s),
        "compile_s": float(result.compile_s),
        "cell_updates_per_s": float(result.cell_updates_per_s),
        "jump_choked_steps": int(result.chokes),
        "probes_not_covered": " ".join(left_out),
        "shockbed_version": __version__, "scene": scene.to_json(), "assumptions": ASSUMPTIONS,
    })
    return annotate(ds)
