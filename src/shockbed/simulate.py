"""From a :class:`~shockbed.scene.Scene` to probe traces in an xarray Dataset.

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
the two tubes share one time grid.  ``model.equations = "filtration"`` runs
the reduced model of :mod:`shockbed.reduced` instead, into the same schema.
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
    """Grid of a column scene: cell size (m), number of cells, porous cells, shock cell.

    For a shock-tube scene the last value is the diaphragm face and the domain
    ends at the driver's end-wall.
    """
    cpm = scene.numerics.cells_per_mm
    n_layer = max(1, int(round(scene.layer.depth_mm * cpm)))
    dx = scene.layer.depth_mm * 1e-3 / n_layer            # the surface lies on a face
    geo = scene.geometry
    if geo.tube == "shock_tube":
        diaphragm = int(round(geo.channel_mm * 1e-3 / dx))
        return dx, diaphragm + int(round(geo.driver_mm * 1e-3 / dx)), n_layer, diaphragm
    n = n_layer + int(round(geo.column_mm * 1e-3 / dx))
    shock_face = int(round((_shock_start_mm(scene)) * 1e-3 / dx))
    return dx, n, n_layer, shock_face


def _shock_start_mm(scene: Scene) -> float:
    """Where the incident shock starts: ``shock_offset_mm`` above the highest probe (G)."""
    return max(scene.probes.top_mm, scene.layer.depth_mm) + scene.geometry.shock_offset_mm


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
    return names, cells, weights, xs, left_out


def first_sample(scene: Scene, dx: float, n_layer: int, sample_dt: float) -> float:
    """Index (float) of the first sample on the grid k * sample_dt (t = 0 at the surface).

    The traces start when the incident shock is ``shock_offset_mm`` above the
    highest probe (G in the paper's layout).
    """
    g = scene.gas.props
    wave_speed = scene.ms * float(gas.sound_speed(scene.ambient.T1, g.gamma, g.R))
    start = _shock_start_mm(scene) * 1e-3 - n_layer * dx
    if scene.geometry.tube == "column":
        _, _, _, shock_face = domain(scene)
        start = shock_face * dx - n_layer * dx
    return float(np.ceil(-start / wave_speed / sample_dt - 1e-9))


def base_attrs(scene: Scene) -> dict:
    """Attributes every run file carries, whatever the model level."""
    material, d_mm, eps, _ = scene.layer.props
    amb, g = scene.ambient, scene.gas.props
    state2 = gas.normal_shock(scene.ms, amb.p1, amb.T1, g.gamma, g.R)
    state5, _, _ = gas.reflected_shock(scene.ms, amb.p1, amb.T1, g.gamma, g.R)
    return {
        "title": f"shockbed: Ms = {scene.ms:g} shock on a {material.id} layer of "
                 f"{scene.layer.depth_mm:g} mm",
        "material": material.id, "material_name": material.name,
        "depth_mm": float(scene.layer.depth_mm), "eps": float(eps), "d_mm": float(d_mm),
        "f_mm2": float((d_mm ** 2 / 180.0) * eps ** 3 / (1.0 - eps) ** 2),
        "ms": float(scene.ms), "p1": float(amb.p1), "T1": float(amb.T1),
        "p2": float(state2.p), "p5": float(state5.p),
        "model_equations": scene.model.equations, "tube": scene.geometry.tube,
        "gas": g.name, "gamma": float(g.gamma), "R_gas": float(g.R),
        "shockbed_version": __version__, "scene": scene.to_json(), "assumptions": ASSUMPTIONS,
    }


def probe_dataset(names, xs, time, samples, attrs, field=None) -> xr.Dataset:
    """Assemble the run Dataset: samples (n_probes, 3, n_times) of p, T, u.

    ``field`` is None or (times, x, pressure) of the pressure field.
    """
    coords = {"probe": ("probe", list(names)), "time": ("time", np.asarray(time)),
              "x_probe": ("probe", np.array(xs, dtype=float))}
    data = {
        "pressure": (("probe", "time"), samples[:, 0, :]),
        "temperature": (("probe", "time"), samples[:, 1, :]),
        "velocity": (("probe", "time"), samples[:, 2, :]),
    }
    if field is not None:
        coords["time_field"] = ("time_field", field[0])
        coords["x"] = ("x", field[1])
        data["pressure_field"] = (("time_field", "x"), field[2])
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(attrs)
    return annotate(ds)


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
    if scene.model.equations == "filtration":
        from .reduced import simulate_filtration

        return simulate_filtration(scene, progress)
    material, d_mm, eps, solid_cp = scene.layer.props
    amb = scene.ambient
    dx, n, n_layer, face = domain(scene)
    rho, u, p, t_hit, bc_right, extra = _initial_state(scene, dx, n, n_layer, face)
    names, cells, weights, xs, left_out = probe_layout(scene, dx, n_layer, n)

    out = scene.output
    sample_dt = out.sample_us * 1e-6
    first = first_sample(scene, dx, n_layer, sample_dt)
    field_kw = {}
    if out.field:
        field_dt = out.field_dt_us * 1e-6
        field_kw = dict(field_stride=max(1, int(round(out.field_dx_mm * 1e-3 / dx))),
                        field_dt=field_dt, field_cells=int(round(out.field_x_max_mm * 1e-3 / dx)),
                        field_t0=t_hit + np.ceil(-t_hit / field_dt - 1e-9) * field_dt)
    porous = Porous(n_layer, eps, d_mm * 1e-3, (1.0 - eps) * material.rho_p * solid_cp)
    if progress:
        progress(f"{material.id} L={scene.layer.depth_mm:g} mm ({scene.geometry.tube}): {n} "
                 f"cells, dx={dx * 1e3:.4g} mm, to t={out.t_end_ms:g} ms")
    result = run(rho, u, p, dx, t_hit + out.t_end_ms * 1e-3, porous=porous, solid_T=amb.T1,
                 model=scene.model, numerics=scene.numerics,
                 bc_left="wall", bc_right=bc_right,
                 probe_cells=cells, probe_weights=weights, gamma=scene.gas.props.gamma,
                 r_gas=scene.gas.props.R, transport=scene.gas.props,
                 sample_t0=t_hit + first * sample_dt, sample_dt=sample_dt, **field_kw)

    time = (first + np.arange(result.samples.shape[2])) * sample_dt
    field = None
    if out.field:
        field = (result.field_times - t_hit, result.field_x, result.field)
    attrs = base_attrs(scene)
    attrs.update({
        "cells": int(n), "cells_layer": int(n_layer), "dx": float(dx),
        "steps": int(result.steps), "wall_time_s": float(result.wall_time_s),
        "cell_updates_per_s": float(result.cell_updates_per_s),
        "jump_choked_steps": int(result.chokes), "compile_s": float(result.compile_s),
        "probes_not_covered": " ".join(left_out), **extra,
    })
    return probe_dataset(names, xs, time, result.samples, attrs, field)
