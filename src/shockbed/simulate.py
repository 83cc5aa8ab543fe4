"""From a :class:`~shockbed.scene.Scene` to probe traces in an xarray Dataset.

The scene's ``model.level`` (``model.equations``, or ``deformable`` when
``model.skeleton = "deformable"``) picks the model level (:data:`LEVELS`, one
module of :mod:`shockbed.models` each); the level builds its state from the
scene and runs it, and this module turns the probe traces it returns into
the run file's Dataset, the same schema whatever the level.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from . import __version__, gas
from .io import annotate
from .materials import carman_kozeny_f
from .models import deformable, euler, filtration
from .scene import Scene

#: model level (``scene.model.level``) -> its module: ``build(scene)``, ``solve(setup)``
LEVELS = {level.LEVEL: level for level in (euler, filtration, deformable)}

ASSUMPTIONS = (
    "Rigid layer of constant porosity (paper assumption 10); probe positions G, T1, T2 "
    "assumed (only T3 = 18 mm above T4 is in the paper); ambient p1, T1 assumed; "
    "solid heat capacities assumed (not in the paper); Ergun B = 1.8 (text) although "
    "eq. [14] implies 4.0; energy source as set in model.energy_source."
)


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
        "f_mm2": float(carman_kozeny_f(d_mm, eps)),
        "ms": float(scene.ms), "p1": float(amb.p1), "T1": float(amb.T1),
        "p2": float(state2.p), "p5": float(state5.p),
        "model_equations": scene.model.equations, "tube": scene.geometry.tube,
        "gas": g.name, "gamma": float(g.gamma), "R_gas": float(g.R),
        "shockbed_version": __version__, "scene": scene.to_json(), "assumptions": ASSUMPTIONS,
    }


def probe_dataset(names, xs, time, samples, attrs, field=None, series=None,
                  fields=None) -> xr.Dataset:
    """Assemble the run Dataset: samples (n_probes, 3, n_times) of p, T, u.

    ``field`` is None or (times, x, pressure) of the pressure field;
    ``series`` further variables on ``time`` and ``fields`` further fields on
    the grid of ``field`` (name -> array, units from :data:`shockbed.io.VARIABLES`).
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
    for name, values in (series or {}).items():
        values = np.asarray(values)
        if values.ndim == 2:        # (time, face): the bed's near and far face
            coords["face"] = ("face", ["near", "far"])
            data[name] = (("time", "face"), values)
        else:
            data[name] = (("time",), values)
    for name, values in (fields or {}).items():
        data[name] = (("time_field", "x"), np.asarray(values))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(attrs)
    return annotate(ds)


def simulate(scene: Scene, progress=None) -> xr.Dataset:
    """Run one scene at its model level and return its probe traces.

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
        ``scene.output.field``, ``pressure_field`` (time_field, x); at the
        deformable level also ``wall_stress``, ``wall_porosity`` (time),
        ``layer_faces`` (time, face) and, with the field,
        ``porosity_field``; provenance in the attributes.

    Raises
    ------
    shockbed.models.SimulationError
        If the level cannot continue the run.
    ValueError
        If the scene's layer is off the end-wall and its level cannot compute that
        (each level module declares whether it can: ``OFFSET``).
    """
    level = LEVELS[scene.model.level]
    offset = scene.geometry.layer_offset_mm
    if offset > 0.0 and not level.OFFSET:
        able = ", ".join(sorted(name for name, mod in LEVELS.items() if mod.OFFSET))
        raise ValueError(f"geometry.layer_offset_mm = {offset:g}: the {level.LEVEL} level "
                         f"computes a layer on the end-wall only (offset 0); the levels that "
                         f"compute a layer off it: {able}")
    result = level.solve(level.build(scene), progress)
    attrs = base_attrs(scene)
    attrs.update(result.attrs)
    return probe_dataset(result.names, result.x, result.time, result.samples, attrs,
                         result.field, result.series, result.fields)
