"""Work-precision study: error against wall time for the schemes of shockbed.

Every method (flux, reconstruction, time integration, source integrator) runs
the study scenes on a ladder of grids.  Its error is measured against a
reference computed on a much finer grid with the production scheme (for the
pure-gas Sod problem: against the exact solution), its cost is the wall time
of the compiled loop (``ds.attrs["wall_time_s"]``; compilation, or loading
the numba cache, is timed once per process by a warm-up run and reported
separately).  From the table follow the observed orders, the Pareto front of
cost against error, and a summary: which default the numbers justify, and how
far the production grid is from converged.

Errors
------
trace error (``G``, ``T4``)
    Relative L1 error of a pressure trace over the window ``0 <= t <= t_end``
    (t = 0 when the incident shock reaches the layer surface):
    ``sum |p - p_ref| / sum |p_ref - p1|`` over the common samples (the
    overpressure normalises, so the ambient pressure does not dilute it).
metric error (``C_R``, ``C_E``, ``T4_slope``)
    ``|m - m_ref| / |m_ref|`` of the reflection coefficients
    (:func:`shockbed.metrics.reflection_metrics`) and of the slope of the
    end-wall filtration section (:func:`shockbed.metrics.linear_section`).
``sod_density``
    ``mean |rho - rho_exact| / mean rho_exact`` on the Sod problem at t = 0.2.

Layout
------
Helpers on plain arrays (:func:`relative_l1`, :func:`relative_error`,
:func:`far_reflection_arrival`, :func:`first_difference_time`); the methods
and scenes (:func:`resolve_methods`, :func:`study_scene`,
:func:`check_column`); the runs (:func:`run_reference`, :func:`run_case`,
:func:`run_sod`, :func:`column_check`); the study's outputs (:func:`combine`:
the table, its figure and the summary); and the workflow glue (``spec_*``,
:func:`targets`, :func:`task`).  The table's vocabulary, its observed orders
and Pareto front (:func:`~shockbed.studies.work_precision_summary.finish_table`)
and the markdown summary
(:func:`~shockbed.studies.work_precision_summary.summary_markdown`) follow from
the rows alone: :mod:`shockbed.studies.work_precision_summary`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .. import gas
from ..bench import sod, sod_exact
from ..io import atomic_output, read_dataset, write_csv, write_dataset
from ..metrics import linear_section, reflection_metrics
from ..models import SimulationError
from ..runs import scene_for
from ..scene import CFL_LIMITS, Numerics, Scene, canonical_json
from ..simulate import simulate
from .rule_files import file_list, one_file
from .work_precision_summary import (METRIC_QUANTITIES, REFERENCE, SCENE_QUANTITIES, SOD_QUANTITY,
                                     TRACE_QUANTITIES, finish_table, summary_markdown)

SCHEME_KEYS = ("flux", "order", "limiter", "time_integration", "sources", "cfl")
STUDY_NOTE = "Numerical study of shockbed (not a figure of the paper)."
#: a wave from the far boundary counts as arrived when it changes p by this fraction of p5 - p1
ARRIVAL_TOLERANCE = 1e-3

COLUMNS = ["case", "method", "label", "flux", "order", "limiter", "time_integration", "sources",
           "cfl", "cells_per_mm", "cells", "dx", "steps", "cell_updates", "wall_s", "repeats",
           "compile_s",
           "status", "quantity", "value", "reference_value", "error"]

_FLUX_LABELS = {"hllc": "HLLC", "hll": "HLL", "rusanov": "Rusanov"}
_LIMITER_LABELS = {"minmod": "minmod", "vanleer": "van Leer", "mc": "MC", "superbee": "superbee"}


# =========================================================== helpers on plain arrays
def relative_l1(values, reference, baseline=0.0) -> float:
    """Relative L1 distance ``sum |v - r| / sum |r - baseline|``.

    Parameters
    ----------
    values, reference : array_like
        Samples on the same grid.
    baseline : float
        Subtracted from the reference in the denominator (the ambient pressure
        for pressure traces, so that the error is relative to the overpressure).

    Returns
    -------
    float
        NaN when the arrays are empty, of different shape, or the reference
        equals the baseline everywhere.
    """
    v = np.asarray(values, dtype=float)
    r = np.asarray(reference, dtype=float)
    if v.shape != r.shape or v.size == 0:
        return math.nan
    den = float(np.sum(np.abs(r - baseline)))
    return float(np.sum(np.abs(v - r)) / den) if den > 0 else math.nan


def relative_error(value, reference) -> float:
    """``|value - reference| / |reference|`` (NaN if either is NaN or the reference is 0)."""
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0:
        return math.nan
    return abs(value - reference) / abs(reference)


def far_reflection_arrival(column, depth, probe_x, w_reflected, a5) -> float:
    """When the wave sent back by the far boundary reaches a probe above the layer.

    The reflected shock runs up the gas column (length ``column`` above the
    layer surface) at ``w_reflected``; the transmissive boundary sends a weak
    spurious wave back down at the sound speed ``a5`` of the gas at rest
    behind it.  Probes inside the layer are reached later still.

    Parameters
    ----------
    column, depth, probe_x : float
        Column length, layer depth and probe height above the end-wall (m).
    w_reflected, a5 : float
        Reflected-shock speed and sound speed behind it (m/s).

    Returns
    -------
    float
        Time after the incident shock reaches the layer surface (s):
        ``column / w_reflected + (column + depth - probe_x) / a5``.
    """
    return column / w_reflected + (column + depth - probe_x) / a5


def first_difference_time(t, a, b, tol) -> float:
    """First time at which two traces differ by more than ``tol`` (NaN if never)."""
    t = np.asarray(t, dtype=float)
    diff = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))
    over = np.flatnonzero(diff > tol)
    return float(t[over[0]]) if over.size else math.nan


# =========================================================== methods and scenes
@dataclasses.dataclass(frozen=True)
class Method:
    """One scheme of the study: a name, a label for legends and its numerics fields."""

    name: str
    label: str
    numerics: dict

    def to_dict(self):
        """The method as a JSON-ready dict (the specs carry it to the jobs)."""
        return {"name": self.name, "label": self.label, "numerics": dict(self.numerics)}


def method_label(num: dict) -> str:
    """Legend label of a scheme, e.g. ``HLLC MUSCL-Hancock van Leer``."""
    flux = _FLUX_LABELS.get(num["flux"], num["flux"])
    if int(num["order"]) == 1:
        text = f"{flux} 1st order" + (" SSP-RK2" if num["time_integration"] == "ssprk2" else "")
    else:
        lim = _LIMITER_LABELS.get(num["limiter"], num["limiter"])
        time_ = "MUSCL-Hancock" if num["time_integration"] == "hancock" else "MUSCL SSP-RK2"
        text = f"{flux} {time_} {lim}"
    if num["sources"] != "exact":
        text += f", {num['sources']} sources"
    return f"{text} (CFL {num['cfl']:g})"


def method_name(num: dict) -> str:
    """Unique identifier of a scheme, e.g. ``hllc_vanleer_hancock_exact_cfl0.8``."""
    recon = "o1" if int(num["order"]) == 1 else num["limiter"]
    return f"{num['flux']}_{recon}_{num['time_integration']}_{num['sources']}_cfl{num['cfl']:g}"


def base_numerics(scene: dict) -> dict:
    """The scheme fields (:data:`SCHEME_KEYS`) of a validated scene dict."""
    num = Scene.from_dict(scene).numerics
    return {k: getattr(num, k) for k in SCHEME_KEYS}


def resolve_methods(entries, base: dict) -> list[Method]:
    """Methods from config entries; a missing key takes the production value.

    Parameters
    ----------
    entries : sequence of dict
        Each a subset of :data:`SCHEME_KEYS`; ``cfl`` defaults to the
        production CFL, capped at the scheme's stable limit
        (:data:`shockbed.scene.CFL_LIMITS`).
    base : dict
        The production scheme (:func:`base_numerics`).

    Returns
    -------
    list of Method

    Raises
    ------
    ValueError
        On an unknown key, a value the scene refuses, or a duplicate method.
    """
    out, seen = [], set()
    for entry in entries:
        unknown = set(entry) - set(SCHEME_KEYS)
        if unknown:
            raise ValueError(f"work_precision method {entry}: unknown key(s) {sorted(unknown)}; "
                             f"valid: {list(SCHEME_KEYS)}")
        num = {k: base[k] for k in SCHEME_KEYS if k != "cfl"}
        num.update({k: v for k, v in entry.items() if k != "cfl"})
        limit = CFL_LIMITS[(num["time_integration"], int(num["order"]))]
        num["cfl"] = float(entry.get("cfl", min(base["cfl"], limit)))
        Numerics(**num)                                   # validates every value
        if int(num["order"]) == 1:
            num["limiter"] = base["limiter"]              # unused at first order
        name = method_name(num)
        if name in seen:
            raise ValueError(f"work_precision method {entry} duplicates {name}")
        seen.add(name)
        out.append(Method(name, method_label(num), num))
    return out


def default_method(methods, base: dict) -> Method:
    """The method equal to the production scheme (the config must include it)."""
    for m in methods:
        if all(m.numerics[k] == base[k] for k in SCHEME_KEYS if not
               (k == "limiter" and int(base["order"]) == 1)):
            return m
    raise ValueError(f"numerics_studies.work_precision.methods lacks the production scheme "
                     f"{method_name(base)}: add an entry with no keys ({{}}) or its values")


def settings(cfg: dict) -> dict:
    """The ``numerics_studies.work_precision`` section of a variant config."""
    return cfg["numerics_studies"]["work_precision"]


def study_scene(cfg: dict, material: str, cells_per_mm: float, numerics: dict) -> dict:
    """Validated scene dict of one study run: the config's scene on the study geometry.

    Parameters
    ----------
    cfg : dict
        A variant config.
    material : str
        Table 1 id.
    cells_per_mm : float
        Grid level.
    numerics : dict
        Scheme fields (:attr:`Method.numerics`).
    """
    wp = settings(cfg)
    over = {"geometry.column_mm": float(wp["column_mm"]), "output.t_end_ms": float(wp["t_end_ms"]),
            "numerics.cells_per_mm": float(cells_per_mm)}
    over.update({f"numerics.{k}": v for k, v in numerics.items()})
    return scene_for(cfg, material, float(wp["depth_mm"]), over)


def _shock_speeds(scene: dict):
    """Reflected-shock speed and the sound speed behind it (m/s) of a scene."""
    state5, w_reflected, _ = gas.reflected_shock(scene["ms"], scene["ambient"]["p1"],
                                                 scene["ambient"]["T1"])
    return w_reflected, float(gas.sound_speed(state5.T))


def check_column(scene: dict, t_end_s: float | None = None) -> dict:
    """Check that the far-boundary reflection reaches G only after the end of the run.

    Parameters
    ----------
    scene : dict
        A validated scene dict.
    t_end_s : float, optional
        End of the window (default: the scene's ``output.t_end_ms``).

    Returns
    -------
    dict
        ``arrival_G_s`` (:func:`far_reflection_arrival`), ``t_end_s``,
        ``column_min_mm`` (the shortest valid column for this window).

    Raises
    ------
    ValueError
        If the reflection arrives within the window.
    """
    w_r, a5 = _shock_speeds(scene)
    depth = scene["layer"]["depth_mm"] * 1e-3
    g = scene["probes"]["G_mm"] * 1e-3
    t_end = scene["output"]["t_end_ms"] * 1e-3 if t_end_s is None else t_end_s
    column = scene["geometry"]["column_mm"] * 1e-3
    arrival = far_reflection_arrival(column, depth, g, w_r, a5)
    column_min = (t_end + (g - depth) / a5) / (1.0 / w_r + 1.0 / a5)
    if arrival <= t_end:
        raise ValueError(f"geometry.column_mm = {column * 1e3:g}: the far-boundary reflection "
                         f"reaches G at {arrival * 1e3:.3f} ms, within the window to "
                         f"{t_end * 1e3:g} ms; use a column of at least {column_min * 1e3:.0f} mm")
    return {"arrival_G_s": arrival, "t_end_s": t_end, "column_min_mm": column_min * 1e3}


# =========================================================== runs
def _scene_runner(scene: dict):
    """A call that simulates ``scene`` and returns (dataset, wall time of the loop)."""
    sc = Scene.from_dict(scene)

    def run():
        ds = simulate(sc)
        return ds, float(ds.attrs["wall_time_s"])
    return run


def warm_up(kind: str = "scene") -> float:
    """Compile (or load the numba cache of) the time loop once; return the time it took.

    Runs a tiny problem so that no later timing includes compilation.
    """
    start = time.perf_counter()
    if kind == "sod":
        sod(16)
    else:
        simulate(Scene().with_overrides({"numerics.cells_per_mm": 0.25, "output.t_end_ms": 0.01,
                                         "geometry.column_mm": 200.0}))
    return time.perf_counter() - start


def timed(run, repeat: int = 1, repeat_below_s: float = 0.0):
    """Call ``run`` (returning ``(result, wall)``) up to ``repeat`` times; keep the fastest.

    A call that takes ``repeat_below_s`` or longer is not repeated (long runs
    vary little; short ones are dominated by machine noise).

    Returns
    -------
    (result, wall, calls)
    """
    best, calls = None, 0
    while True:
        result, wall = run()
        calls += 1
        if best is None or wall < best[1]:
            best = (result, wall)
        if calls >= max(1, repeat) or wall >= repeat_below_s:
            return best[0], best[1], calls


def _probe_trace(ds, probe):
    """The pressure trace (Pa) of one probe of a run."""
    return np.asarray(ds["pressure"].sel(probe=probe).values, dtype=float)


def aligned_traces(ds, ref, probe: str, t0: float, t1: float):
    """Pressure of ``probe`` in a run and in the reference at their common samples in [t0, t1].

    Sample times of runs of one scene are integer multiples of the sample
    interval (t = 0 when the shock reaches the surface), whatever the grid.
    """
    t_a = np.asarray(ds["time"].values, dtype=float)
    t_b = np.asarray(ref["time"].values, dtype=float)
    dt = float(t_b[1] - t_b[0])
    if abs(float(t_a[1] - t_a[0]) - dt) > 1e-9 * dt:
        raise ValueError("run and reference have different sample intervals")
    ka, kb = np.rint(t_a / dt).astype(np.int64), np.rint(t_b / dt).astype(np.int64)
    common, ia, ib = np.intersect1d(ka, kb, return_indices=True)
    keep = (common * dt >= t0 - 1e-3 * dt) & (common * dt <= t1 + 1e-3 * dt)
    return common[keep] * dt, _probe_trace(ds, probe)[ia[keep]], _probe_trace(ref, probe)[ib[keep]]


def metric_values(ds) -> dict:
    """C_R, C_E (:func:`~shockbed.metrics.reflection_metrics`) and the T4 slope of a run."""
    refl = reflection_metrics(ds)
    lin = linear_section(ds, "T4")
    return {"C_R": float(refl["C_R"]), "C_E": float(refl["C_E"]),
            "T4_slope": float(lin["slope_Pa_s"])}


def scene_errors(ds, ref, t_end_s: float) -> dict:
    """Value, reference value and error of every quantity of :data:`SCENE_QUANTITIES`."""
    p1 = float(ref.attrs["p1"])
    out = {}
    for probe in TRACE_QUANTITIES:
        _, p, p_ref = aligned_traces(ds, ref, probe, 0.0, t_end_s)
        out[probe] = (math.nan, math.nan, relative_l1(p, p_ref, baseline=p1))
    mine, theirs = metric_values(ds), metric_values(ref)
    for key in METRIC_QUANTITIES:
        out[key] = (mine[key], theirs[key], relative_error(mine[key], theirs[key]))
    return out


def _row(case, method: dict, cells_per_mm, cells, dx, steps, wall, repeats, compile_s, status):
    """The columns of :data:`COLUMNS` one run shares over its quantities."""
    num = method.get("numerics", {})
    return {"case": case, "method": method["name"], "label": method["label"],
            "flux": num.get("flux", ""), "order": num.get("order", math.nan),
            "limiter": num.get("limiter", ""), "time_integration": num.get("time_integration", ""),
            "sources": num.get("sources", ""), "cfl": num.get("cfl", math.nan),
            "cells_per_mm": cells_per_mm, "cells": cells, "dx": dx, "steps": steps,
            "cell_updates": cells * steps * (2 if num.get("time_integration") == "ssprk2" else 1),
            "wall_s": wall, "repeats": repeats, "compile_s": compile_s, "status": status}


def _failure(exc) -> str:
    """The status of a failed run: the first words of its error."""
    return "failed: " + str(exc).split(" at ")[0].split(";")[0][:80]


def run_reference(spec: dict, out_nc) -> Path:
    """Run the reference scene of one material and write its netCDF file."""
    compile_s = warm_up()
    ds, wall, _ = timed(_scene_runner(spec["scene"]))
    ds.attrs["compile_s"] = compile_s
    path = write_dataset(ds, out_nc)
    print(f"reference {spec['scene']['layer']['material']}: {ds.attrs['cells']} cells, "
          f"{ds.attrs['steps']} steps, {wall:.2f} s (compile/cache {compile_s:.2f} s) -> {path}")
    return path


def run_case(spec: dict, reference_nc, out_csv) -> Path:
    """Every method and grid of one material against its reference; rows to a CSV.

    Parameters
    ----------
    spec : dict
        :func:`spec_case`: ``case``, ``t_end_s``, ``timing`` and ``runs``, each
        run a method (:meth:`Method.to_dict`), a grid level and its scene.
    reference_nc : path-like
        The reference run (:func:`run_reference`).
    out_csv : path-like
        Target CSV, one row per run and quantity (:data:`COLUMNS`).
    """
    ref = read_dataset(reference_nc)
    compile_s = warm_up()
    timing = spec["timing"]
    rows = []
    a = ref.attrs
    base = _row(spec["case"], spec["reference_method"], spec["reference_cells_per_mm"],
                a["cells"], a["dx"], a["steps"], a["wall_time_s"], 1,
                a.get("compile_s", math.nan), "ok")
    base["method"], base["label"] = REFERENCE, "reference: " + spec["reference_method"]["label"]
    for key, value in metric_values(ref).items():
        rows.append({**base, "quantity": key, "value": value, "reference_value": value,
                     "error": math.nan})
    for run in spec["runs"]:
        method, cpm = run["method"], run["cells_per_mm"]
        try:
            ds, wall, calls = timed(_scene_runner(run["scene"]), timing["repeats"],
                                    timing["repeat_below_s"])
        except SimulationError as exc:
            row = _row(spec["case"], method, cpm, math.nan, math.nan, math.nan, math.nan, 1,
                       compile_s, _failure(exc))
            rows += [{**row, "quantity": q, "value": math.nan, "reference_value": math.nan,
                      "error": math.nan} for q in SCENE_QUANTITIES]
            print(f"{spec['case']} {method['name']} {cpm:g}/mm: {row['status']}")
            continue
        row = _row(spec["case"], method, cpm, ds.attrs["cells"], ds.attrs["dx"],
                   ds.attrs["steps"], wall, calls, compile_s, "ok")
        for q, (value, ref_value, err) in scene_errors(ds, ref, spec["t_end_s"]).items():
            rows.append({**row, "quantity": q, "value": value, "reference_value": ref_value,
                         "error": err})
        print(f"{spec['case']} {method['name']} {cpm:g}/mm: {wall:.3f} s, "
              f"G {rows[-5]['error']:.3g}, T4 {rows[-4]['error']:.3g}", flush=True)
    return _write_csv(rows, out_csv)


def run_sod(spec: dict, out_csv) -> Path:
    """Every method on the Sod problem against the exact solution; rows to a CSV.

    Parameters
    ----------
    spec : dict
        :func:`spec_case` for ``sod``: ``timing`` and ``runs`` (method and cells).
    out_csv : path-like
        Target CSV.
    """
    compile_s = warm_up("sod")
    timing = spec["timing"]
    rows = []
    for run in spec["runs"]:
        method, cells = run["method"], int(run["cells"])
        numerics = Numerics(**method["numerics"])

        def once():
            result, l1 = sod(cells, numerics)
            return (result, l1), result.wall_time_s
        try:
            (result, l1), wall, calls = timed(once, timing["repeats"], timing["repeat_below_s"])
        except SimulationError as exc:
            row = _row("sod", method, math.nan, cells, 1.0 / cells, math.nan, math.nan, 1,
                       compile_s, _failure(exc))
            rows.append({**row, "quantity": SOD_QUANTITY, "value": math.nan,
                         "reference_value": math.nan, "error": math.nan})
            continue
        mean_exact = float(np.mean(sod_exact(cells)[0]))
        row = _row("sod", method, math.nan, cells, 1.0 / cells, result.steps, wall, calls,
                   compile_s, "ok")
        rows.append({**row, "quantity": SOD_QUANTITY, "value": l1, "reference_value": math.nan,
                     "error": l1 / mean_exact})
    return _write_csv(rows, out_csv)


def column_check(spec: dict, out_json) -> dict:
    """Verify the far-reflection timing numerically: the study column against a long one.

    Runs the production scheme on the production grid twice, with the study's
    column and with the long column of the config's scene, to ``t_check``
    (past the predicted arrival at G, before the long column's own one), and
    compares the G and T4 traces.

    Returns
    -------
    dict
        Written to ``out_json``: the columns, the formula's arrival at G, the
        first time the traces differ by more than :data:`ARRIVAL_TOLERANCE`
        (p5 - p1), and the largest difference within the study window (as a
        fraction of p5 - p1) at G and T4.
    """
    short, long_ = spec["short"], spec["long"]
    ds_s, _ = _scene_runner(short)()
    ds_l, _ = _scene_runner(long_)()
    a = ds_s.attrs
    dp = float(a["p5"]) - float(a["p1"])
    out = {"column_mm": short["geometry"]["column_mm"],
           "long_column_mm": long_["geometry"]["column_mm"],
           "t_end_s": spec["t_end_s"], "t_check_s": short["output"]["t_end_ms"] * 1e-3,
           "arrival_G_formula_s": spec["arrival_G_s"], "tolerance_fraction": ARRIVAL_TOLERANCE}
    for probe in TRACE_QUANTITIES:
        t, p_s, p_l = aligned_traces(ds_s, ds_l, probe, -1.0, out["t_check_s"])
        out[f"first_difference_{probe}_s"] = first_difference_time(t, p_s, p_l,
                                                                   ARRIVAL_TOLERANCE * dp)
        inside = t <= spec["t_end_s"]
        out[f"max_difference_window_{probe}"] = float(np.max(np.abs(p_s[inside] - p_l[inside]))
                                                      / dp)
    _write_text(json.dumps(out, indent=2, sort_keys=True) + "\n", out_json)
    print(json.dumps(out, sort_keys=True))
    return out


# =========================================================== the outputs
def combine(part_csvs, column_json, info: dict, out_csv, out_png, out_md):
    """Write the study table, its figure (PNG + PDF) and the summary.

    Parameters
    ----------
    part_csvs : sequence of path-like
        Case tables (:func:`run_case`, :func:`run_sod`).
    column_json : path-like
        :func:`column_check` output.
    info : dict
        :func:`spec_combine`.
    out_csv, out_png, out_md : path-like
        Targets.
    """
    # matplotlib only here: the rules import this module to build their specs
    from ..figures.studies import work_precision_figure
    from ..figures.style import save_figure

    df = finish_table([pd.read_csv(p, keep_default_na=True) for p in part_csvs])
    column = json.loads(Path(column_json).read_text())
    _write_csv(df, out_csv)
    fig = work_precision_figure(df, default=info["default_method"],
                                production_cells_per_mm=info["production_cells_per_mm"],
                                note=info.get("note", ""))
    save_figure(fig, out_png)
    text = summary_markdown(df, info, column)
    _write_text(text, out_md)
    print(text)
    return df


# =========================================================== files
def _write_csv(rows, path) -> Path:
    """Rows (a DataFrame, or dicts of :data:`COLUMNS`) to a CSV, atomically."""
    table = rows if isinstance(rows, pd.DataFrame) else pd.DataFrame(rows, columns=COLUMNS)
    return write_csv(table, path)


def _write_text(text, path) -> Path:
    with atomic_output(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    return Path(path)


# =========================================================== workflow glue
def cases(cfg: dict) -> list[str]:
    """Case names: the study materials and ``sod``."""
    return [*settings(cfg)["materials"], "sod"]


def methods(cfg: dict):
    """(methods, default method, production scheme) of a variant config."""
    base = base_numerics(cfg["scene"])
    ms = resolve_methods(settings(cfg)["methods"], base)
    return ms, default_method(ms, base), base


def check(cfg: dict) -> None:
    """Validate the section: methods, grids and the gas column (raises ValueError)."""
    wp = settings(cfg)
    ms, default, base = methods(cfg)
    prod = float(cfg["scene"]["numerics"].get("cells_per_mm", 4.0))
    levels = [float(x) for x in wp["levels_cells_per_mm"]]
    if prod not in levels:
        raise ValueError(f"numerics_studies.work_precision.levels_cells_per_mm = {levels} lacks "
                         f"the production grid {prod:g} cells/mm")
    if not wp["reference_cells_per_mm"] > max(levels):
        raise ValueError("numerics_studies.work_precision.reference_cells_per_mm must exceed "
                         f"every level (max {max(levels):g})")
    for material in wp["materials"]:
        check_column(study_scene(cfg, material, prod, default.numerics))


def spec_reference(cfg: dict, material: str) -> dict:
    """params.spec of rule wp_reference."""
    _, default, _ = methods(cfg)
    return {"scene": study_scene(cfg, material, settings(cfg)["reference_cells_per_mm"],
                                 default.numerics)}


def _timing(cfg):
    """How often short runs are repeated (the ``timing`` of the case specs)."""
    wp = settings(cfg)
    return {"repeats": int(wp["timing_repeats"]), "repeat_below_s": float(wp["repeat_below_s"])}


def _tolerance(cfg):
    """The timing settings and the tie tolerance of the verdicts (the summary's)."""
    return {**_timing(cfg), "tie_tolerance": float(settings(cfg)["timing_tie_tolerance"])}


def spec_case(cfg: dict, case: str) -> dict:
    """params.spec of rule wp_case: every (method, grid) run of one case."""
    wp = settings(cfg)
    ms, default, _ = methods(cfg)
    if case == "sod":
        runs = [{"method": m.to_dict(), "cells": int(n)} for m in ms
                if m.numerics["sources"] == default.numerics["sources"] for n in wp["sod_cells"]]
        return {"case": "sod", "timing": _timing(cfg), "runs": runs}
    if case not in wp["materials"]:
        raise ValueError(f"work_precision case {case!r} is not valid; choose one of {cases(cfg)}")
    runs = [{"method": m.to_dict(), "cells_per_mm": float(c),
             "scene": study_scene(cfg, case, c, m.numerics)}
            for m in ms for c in wp["levels_cells_per_mm"]]
    return {"case": case, "t_end_s": float(wp["t_end_ms"]) * 1e-3, "timing": _timing(cfg),
            "reference_method": default.to_dict(),
            "reference_cells_per_mm": float(wp["reference_cells_per_mm"]), "runs": runs}


def spec_column(cfg: dict) -> dict:
    """params.spec of rule wp_column: the study column against the config's long one."""
    wp = settings(cfg)
    _, default, _ = methods(cfg)
    prod = float(cfg["scene"]["numerics"].get("cells_per_mm", 4.0))
    short = study_scene(cfg, wp["materials"][0], prod, default.numerics)
    long_column = float(cfg["scene"].get("geometry", {}).get("column_mm", 1000.0))
    if not long_column > short["geometry"]["column_mm"]:
        raise ValueError(f"the scene's column ({long_column:g} mm) must be longer than the "
                         f"study's ({short['geometry']['column_mm']:g} mm) to check it")
    timing = check_column(short)
    long_scene = json.loads(json.dumps(short))
    long_scene["geometry"]["column_mm"] = long_column
    long_arrival = check_column(long_scene, timing["t_end_s"])["arrival_G_s"]
    t_check = min(timing["arrival_G_s"] + 0.5e-3, long_arrival - 0.2e-3)
    for s in (short, long_scene):
        s["output"]["t_end_ms"] = round(t_check * 1e3, 6)
    return {"short": short, "long": long_scene, "t_end_s": timing["t_end_s"],
            "arrival_G_s": timing["arrival_G_s"]}


def spec_combine(cfg: dict, note: str = "") -> dict:
    """params.spec of rule wp_combine: what the summary states about the setup.

    ``note`` (the assumptions under every figure) is drawn under the study's
    figure after a line saying that it is a numerical study.
    """
    note = STUDY_NOTE + (" " + note if note else "")
    wp = settings(cfg)
    _, default, _ = methods(cfg)
    return {"default_method": default.name, "materials": list(wp["materials"]),
            "depth_mm": float(wp["depth_mm"]), "column_mm": float(wp["column_mm"]),
            "t_end_ms": float(wp["t_end_ms"]),
            "levels": [float(x) for x in wp["levels_cells_per_mm"]],
            "production_cells_per_mm": float(cfg["scene"]["numerics"].get("cells_per_mm", 4.0)),
            "reference_cells_per_mm": float(wp["reference_cells_per_mm"]),
            "sod_cells": [int(n) for n in wp["sod_cells"]], "timing": _tolerance(cfg), "note": note}


def case_path(root: str, case: str) -> str:
    """``{root}/studies/work_precision/{case}.csv``: one case's rows (rule wp_case)."""
    return f"{root}/studies/work_precision/{case}.csv"


def reference_path(root: str, material: str) -> str:
    """``{root}/studies/work_precision/reference_{material}.nc`` (rule wp_reference)."""
    return f"{root}/studies/work_precision/reference_{material}.nc"


def column_path(root: str) -> str:
    """``{root}/studies/work_precision/column_check.json`` (rule wp_column)."""
    return f"{root}/studies/work_precision/column_check.json"


def case_inputs(root: str, case: str) -> dict:
    """Named inputs of rule wp_case besides the code: the material's reference run."""
    return {} if case == "sod" else {"reference": reference_path(root, case)}


def combine_inputs(cfg: dict, root: str) -> dict:
    """Named inputs of rule wp_combine besides the code: case tables and the column check."""
    return {"cases": [case_path(root, c) for c in cases(cfg)], "column": column_path(root)}


#: canonical JSON of a spec, the ``params`` text that makes reruns exact (the rules of
#: ``studies_numerics.smk`` call it by this name)
spec_json = canonical_json


def targets(cfg: dict, root: str) -> list[str]:
    """The study's final outputs under ``root``."""
    return [f"{root}/studies/work_precision.csv", f"{root}/studies/work_precision_summary.md",
            f"{root}/figures/work_precision.png", f"{root}/figures/work_precision.pdf"]


def task(name: str, inputs: dict, outputs: dict, spec: dict):
    """What the rules of ``studies_numerics.smk`` call (through the study script).

    Parameters
    ----------
    name : {"reference", "case", "column", "combine"}
    inputs, outputs : dict
        The rule's named inputs and outputs (lists or paths).
    spec : dict
        The rule's ``params.spec`` (one of the ``spec_*`` functions).
    """
    if name == "reference":
        return run_reference(spec, one_file(outputs["nc"]))
    if name == "case":
        if spec["case"] == "sod":
            return run_sod(spec, one_file(outputs["csv"]))
        return run_case(spec, one_file(inputs["reference"]), one_file(outputs["csv"]))
    if name == "column":
        return column_check(spec, one_file(outputs["json"]))
    if name == "combine":
        return combine(file_list(inputs["cases"]), one_file(inputs["column"]), spec,
                       one_file(outputs["csv"]), one_file(outputs["png"]),
                       one_file(outputs["md"]))
    raise ValueError(f"unknown work_precision task {name!r}")
