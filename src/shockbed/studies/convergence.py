"""The convergence study of the deformable level at the production settings.

The production deformable runs use 2 cells/mm and the claims' verdicts flip between
neighbouring stiffnesses (C1 between 50 and 100 m/s, C2 between 400 and 800 m/s), so
the study asks whether the readings behind the claims are converged on that grid.
For every option set of ``convergence_study.option_sets`` (named sets of scene
overrides of the deformable level: today the elastic law alone; the dissipative
defaults are one more entry), every material and depth and every skeleton wave speed,
it runs the deformable level (and the rigid model, for the T4 rate over its linear
section) on each grid of ``cells_per_mm`` and keeps, per run:

- the first T5 maximum and its onset, the compaction front's arrival, T4/T3
  (:func:`shockbed.metrics.run_metrics`: its :func:`~shockbed.metrics.skeleton_metrics`
  and ``T4_T3_ratio_max`` = :func:`~shockbed.metrics.overpressure_ratio` columns);
- the T4 rate over the rigid run's linear section on the same grid
  (:func:`shockbed.metrics.against_reference`);
- the wall-cell packing: 1 - the largest ``wall_porosity`` over :data:`WALL_WINDOW`
  (the lowest packing the end-wall cell reaches), and the share of that window with
  no intergranular stress at the wall (T5 = T4);
- the claim margins: C2's (the deformable T4 section's origin minus the T5 maximum's
  time) per run, C1's (N2's delay - 0.1 ms - 2 |N4's delay|, at 138 mm) per option
  set, stiffness and grid, in s, in units of dx / c_s (c_s the skeleton's small-strain
  wave speed, ``model.skeleton_wave_speed``) and of the 2 us sample.

:func:`convergence_table` then gives, per reading and case, the values on each grid,
the observed order from the three finest grids, log2 |f_4h - f_2h| / |f_2h - f_h|, and
against the finest, log2 |f_4h - f_h| / |f_2h - f_h| (h the finest spacing, 8 cells/mm
in the production config; biased up by the finest grid's own error: log2 3 = 1.58 for a
first-order sequence, log2 5 = 2.32 for a second-order one), and whether the
production grid's value is within the reading's tolerance (:data:`TOLERANCES`) of the
finest grid's.

Outputs (:func:`targets`): ``{root}/studies/convergence_runs.csv`` (one row per run),
``{root}/studies/convergence.csv`` (one row per reading and case) and
``{root}/studies/convergence.md`` (:func:`markdown`).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..claims.compaction import C1_FACTOR, C1_MIN_DELAY_S
from ..constants import DEEP_DEPTH_MM
from ..io import write_csv
from ..metrics import against_reference, run_metrics
from ..runs import deformable_overrides, scene_for
from ..scene import Scene
from ..simulate import simulate
from .rule_files import config_section, file_list

KEYS = ("cells_per_mm", "production_cells_per_mm", "materials", "depths_mm",
        "wave_speeds_m_s", "option_sets")
#: the interval (s) of the wall-cell readings: after the first load, to the end of the
#: record (issue 18's lift-off window)
WALL_WINDOW = (0.8e-3, 6.0e-3)
#: the paper's sample interval (500 kHz), the unit of the margins
SAMPLE_S = 2e-6

#: the readings: column of the run table, unit, kind of tolerance ("p5": a fraction
#: of p5 - p1; "abs": absolute, in the reading's unit; "rel": relative)
READINGS = {
    "T5_max_Pa": ("Pa", "p5", 0.01),
    "T5_max_time_s": ("s", "abs", SAMPLE_S),
    "compaction_arrival_s": ("s", "abs", SAMPLE_S),
    "T4_T3_ratio_max": ("1", "abs", 0.01),
    "slope_on_reference_Pa_s": ("Pa/s", "rel", 0.01),
    "wall_packing_min": ("1", "abs", 0.01),
    "wall_unstressed_share": ("1", "abs", 0.05),
    "C2_margin_s": ("s", "abs", SAMPLE_S),
}
#: the tolerances of "converged at 2 cells/mm" (the study's own, ASSUMED): 1 % of
#: p5 - p1 for the T5 maximum, one 2 us sample for times and margins, 0.01 for T4/T3
#: and the wall packing, 1 % for the T4 rate, 5 % of the window for the unstressed share
TOLERANCES = {k: (kind, tol) for k, (_, kind, tol) in READINGS.items()}


# ------------------------------------------------------------------ config
def study_config(cfg: dict) -> dict:
    """The ``convergence_study`` section of a variant config (KeyError names what is missing)."""
    return config_section(cfg, "convergence_study", KEYS)


def named_sets(entries, where: str) -> dict:
    """Name -> entry (a dict, ``overrides`` a dict) of a study's ``option_sets`` list, in
    order: the one parser of the studies' named sets of scene overrides (ValueError on a
    bad or repeated name, naming ``where``)."""
    out = {}
    for entry in entries:
        name = str(entry["name"])
        if not name.isidentifier() or name in out:
            raise ValueError(f"{where}: name {name!r} must be a unique identifier (it names "
                             "the run files)")
        out[name] = {**entry, "overrides": dict(entry.get("overrides") or {})}
    return out


def option_sets(cfg: dict) -> dict:
    """Name -> scene overrides of each option set (ValueError on a bad or repeated name)."""
    sets = named_sets(study_config(cfg)["option_sets"], "convergence_study.option_sets")
    return {name: entry["overrides"] for name, entry in sets.items()}


def study_scene(cfg: dict, material: str, depth_mm: float, cells_per_mm: float,
                wave_speed: float | None = None, overrides: dict | None = None) -> dict:
    """Scene of one run: the production scene on ``cells_per_mm``; rigid when
    ``wave_speed`` is None, else the deformable level at that c_s with ``overrides``."""
    over = {} if wave_speed is None else {**deformable_overrides(cfg), **(overrides or {}),
                                          "model.skeleton_wave_speed": float(wave_speed)}
    over["numerics.cells_per_mm"] = float(cells_per_mm)
    return scene_for(cfg, material, depth_mm, over)


def check(cfg: dict) -> None:
    """Checks the schema cannot express; builds every study scene once.

    Raises
    ------
    KeyError, ValueError
        Naming the key and the allowed values.
    """
    cs = study_config(cfg)
    grids = [float(n) for n in cs["cells_per_mm"]]
    if len(grids) < 3 or grids != sorted(grids):
        raise ValueError(f"convergence_study.cells_per_mm = {grids} must hold at least three "
                         "grids in increasing order (the observed order needs three)")
    if float(cs["production_cells_per_mm"]) not in grids[:-1]:
        raise ValueError(f"convergence_study.production_cells_per_mm = "
                         f"{cs['production_cells_per_mm']} must be one of cells_per_mm "
                         f"{grids[:-1]} (not the finest: it is compared with it)")
    sets = option_sets(cfg)
    for material in cs["materials"]:
        for depth in cs["depths_mm"]:
            for n in grids:
                study_scene(cfg, material, depth, n)
                for over in sets.values():
                    for c in cs["wave_speeds_m_s"]:
                        study_scene(cfg, material, depth, n, c, over)


# ------------------------------------------------------------------ the runs
def spec_case(cfg: dict, option_set: str, material: str, depth: str) -> dict:
    """Everything one job needs: the scenes of one option set, material and depth."""
    cs = study_config(cfg)
    over = option_sets(cfg)[option_set]
    grids = [float(n) for n in cs["cells_per_mm"]]
    speeds = [float(c) for c in cs["wave_speeds_m_s"]]
    d = float(depth)
    return {"option_set": option_set, "material": material, "depth_mm": d,
            "cells_per_mm": grids, "wave_speeds_m_s": speeds,
            "rigid": {f"{n:g}": study_scene(cfg, material, d, n) for n in grids},
            "deformable": {f"{c:g}": {f"{n:g}": study_scene(cfg, material, d, n, c, over)
                                      for n in grids} for c in speeds}}


def wall_readings(ds, window=WALL_WINDOW) -> dict:
    """The wall cell over ``window``: its lowest packing and the share with no grain stress.

    ``wall_packing_min`` is 1 - the largest ``wall_porosity`` (0 when the grains left
    the cell); ``wall_unstressed_share`` the share of the samples with T5 <= T4 (no
    intergranular stress on the end-wall).
    """
    t = np.asarray(ds["time"].values, dtype=float)
    inside = (t >= window[0]) & (t <= window[1])
    out = {"wall_packing_min": math.nan, "wall_unstressed_share": math.nan}
    if not inside.any() or "wall_porosity" not in ds.variables:
        return out
    eps = np.asarray(ds["wall_porosity"].values, dtype=float)[inside]
    gap = (np.asarray(ds["wall_stress"].values, dtype=float)
           - np.asarray(ds["pressure"].sel(probe="T4").values, dtype=float))[inside]
    out["wall_packing_min"] = float(1.0 - np.max(eps))
    out["wall_unstressed_share"] = float(np.mean(gap <= 0.0))
    return out


def run_case(spec: dict, progress=print) -> pd.DataFrame:
    """Run one case on every grid: the rigid model, then each stiffness.

    Returns
    -------
    pandas.DataFrame
        One row per run: ``option_set``, ``skeleton`` (rigid/deformable), ``c_s_m_s``
        (NaN for rigid), ``cells_per_mm``, the :func:`shockbed.metrics.run_metrics`
        columns, for a deformable run :func:`shockbed.metrics.against_reference` against
        the rigid run on the same grid, :func:`wall_readings`, ``C2_margin_s`` (origin_s -
        T5_max_time_s) and the cost ``wall_s``, ``total_s``, ``steps``, ``grain_steps``.
    """
    rows = []
    for n in spec["cells_per_mm"]:
        key = f"{n:g}"
        rigid = simulate(Scene.from_dict(spec["rigid"][key]))
        rows.append({"option_set": spec["option_set"], "skeleton": "rigid", "c_s_m_s": math.nan,
                     "cells_per_mm": n, **run_metrics(rigid),
                     "wall_s": float(rigid.attrs["wall_time_s"]),
                     "steps": int(rigid.attrs["steps"])})
        for c in spec["wave_speeds_m_s"]:
            start = time.perf_counter()
            ds = simulate(Scene.from_dict(spec["deformable"][f"{c:g}"][key]))
            total = time.perf_counter() - start
            row = {"option_set": spec["option_set"], "skeleton": "deformable",
                   "c_s_m_s": float(c), "cells_per_mm": n, **run_metrics(ds),
                   **against_reference(ds, rigid), **wall_readings(ds),
                   "wall_s": float(ds.attrs["wall_time_s"]), "total_s": float(total),
                   "steps": int(ds.attrs["steps"]), "grain_steps": int(ds.attrs["grain_steps"])}
            row["C2_margin_s"] = float(row["origin_s"]) - float(row["T5_max_time_s"])
            rows.append(row)
            if progress:
                progress(f"{spec['option_set']} {spec['material']} L={spec['depth_mm']:g} "
                         f"c_s={c:g} {key} cells/mm: wall {row['wall_s']:.2f} s")
            del ds
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ the tables
def c1_margins(runs: pd.DataFrame, depth_mm: float = DEEP_DEPTH_MM) -> pd.DataFrame:
    """C1's margin per option set, stiffness and grid: N2's delay - 0.1 ms - 2 |N4's|.

    Rows ``option_set, c_s_m_s, cells_per_mm, material = "N2-N4", depth_mm,
    C1_margin_s`` (NaN unless both N2 and N4 ran at ``depth_mm``, within 2 mm).
    """
    d = runs[(runs["skeleton"] == "deformable") & ((runs["depth_mm"] - depth_mm).abs() <= 2)]
    rows = []
    for (o, c, n), g in d.groupby(["option_set", "c_s_m_s", "cells_per_mm"]):
        delay = dict(zip(g["material"], g["compaction_delay_s"].astype(float)))
        if {"N2", "N4"} <= set(delay):
            m = delay["N2"] - C1_MIN_DELAY_S - C1_FACTOR * abs(delay["N4"])
            rows.append({"option_set": o, "c_s_m_s": c, "cells_per_mm": n,
                         "material": "N2-N4", "depth_mm": float(g["depth_mm"].iloc[0]),
                         "C1_margin_s": m})
    return pd.DataFrame(rows)


def _observed_orders(values: list[float]) -> tuple[float, float]:
    """(order from the three finest grids, order of the third- against the second-finest
    grid's error taken against the finest)."""
    f = np.asarray(values, dtype=float)
    if f.size < 3 or not np.all(np.isfinite(f[-3:])):
        return math.nan, math.nan
    a, b = abs(f[-3] - f[-2]), abs(f[-2] - f[-1])
    three = math.log2(a / b) if a > 0 and b > 0 else math.nan
    e3, e2 = abs(f[-3] - f[-1]), abs(f[-2] - f[-1])
    finest = math.log2(e3 / e2) if e3 > 0 and e2 > 0 else math.nan
    return three, finest


def convergence_table(runs: pd.DataFrame, production: float) -> pd.DataFrame:
    """One row per reading and case: the value on each grid, orders, the verdict at
    ``production`` cells/mm, margins in units of dx / c_s and of the 2 us sample.

    Columns: ``option_set, material, depth_mm, c_s_m_s, reading, unit``, ``at_<n>`` (the
    reading on n cells/mm), ``order_three_finest``, ``order_against_finest``,
    ``error_production`` (|f_production - f_finest|), ``tolerance``, ``converged``
    (error_production <= tolerance), and for the margins (C1_margin_s, C2_margin_s)
    ``dx_over_c_s_<n>`` and ``samples_<n>`` (the margin on each grid over dx / c_s of
    that grid, and over 2 us).
    """
    d = runs[runs["skeleton"] == "deformable"].copy()
    p5 = d["p5"].astype(float) - d["p1"].astype(float)
    d["_scale"] = p5
    c1 = c1_margins(d)
    grids = sorted(d["cells_per_mm"].astype(float).unique())
    finest = grids[-1]
    rows = []
    cases = d.groupby(["option_set", "material", "depth_mm", "c_s_m_s"], sort=True)
    blocks = [(k, g, list(READINGS)) for k, g in cases]
    if len(c1):
        for (o, c), g in c1.groupby(["option_set", "c_s_m_s"]):
            blocks.append(((o, "N2-N4", float(g["depth_mm"].iloc[0]), c), g, ["C1_margin_s"]))
    for (o, m, depth, c), g, readings in blocks:
        g = g.set_index(g["cells_per_mm"].astype(float))
        for reading in readings:
            vals = [float(g[reading].get(n, math.nan)) for n in grids]
            three, against = _observed_orders(vals)
            scale = float(g["_scale"].iloc[0]) if "_scale" in g else math.nan
            fine = vals[-1]
            prod = vals[grids.index(production)] if production in grids else math.nan
            kind_tol = (TOLERANCES[reading] if reading in TOLERANCES else ("abs", SAMPLE_S))
            tol = (kind_tol[1] * scale if kind_tol[0] == "p5" else
                   kind_tol[1] * abs(fine) if kind_tol[0] == "rel" else kind_tol[1])
            err = abs(prod - fine)
            row = {"option_set": o, "material": m, "depth_mm": depth, "c_s_m_s": c,
                   "reading": reading, "unit": READINGS.get(reading, ("s",))[0],
                   **{f"at_{n:g}": v for n, v in zip(grids, vals)},
                   "order_three_finest": three, "order_against_finest": against,
                   "error_production": err, "tolerance": tol,
                   "converged": ("yes" if err <= tol else "no") if math.isfinite(err)
                   else "n/a",
                   "finest_cells_per_mm": finest}
            if reading.endswith("margin_s"):
                # the claim's verdict on each grid: the margin's sign
                signs = {math.copysign(1.0, v) for v in vals if math.isfinite(v)}
                row["verdict_same_on_all_grids"] = (("yes" if len(signs) == 1 else "no")
                                                    if all(map(math.isfinite, vals))
                                                    else "n/a")
                for n, v in zip(grids, vals):
                    row[f"dx_over_c_s_{n:g}"] = v / (1e-3 / n / c)
                    row[f"samples_{n:g}"] = v / SAMPLE_S
            rows.append(row)
    return pd.DataFrame(rows)


def headline(table: pd.DataFrame) -> pd.DataFrame:
    """Per option set and reading: cases converged at the production grid, of the cases
    with a value on every grid, and the median observed orders."""
    t = table.assign(_yes=table["converged"] == "yes", _known=table["converged"] != "n/a")
    g = t.groupby(["option_set", "reading"], sort=False)
    return pd.DataFrame({
        "converged": g["_yes"].sum().astype(int), "cases": g["_known"].sum().astype(int),
        "median_order_three_finest": g["order_three_finest"].median(),
        "median_order_against_finest": g["order_against_finest"].median()}).reset_index()


def _fmt(v: float, unit: str) -> str:
    if not math.isfinite(v):
        return "nan"
    if unit == "s":
        return f"{v * 1e3:.4f}"
    if unit == "Pa":
        return f"{v / 1e3:.2f}"
    if unit == "Pa/s":
        return f"{v:.4g}"
    return f"{v:.3f}"


def cost(runs: pd.DataFrame) -> pd.DataFrame:
    """Summed compiled-loop wall time (s) of the runs per skeleton, stiffness and grid."""
    r = runs.assign(c_s_m_s=runs["c_s_m_s"].fillna(0.0))
    return (r.groupby(["skeleton", "c_s_m_s", "cells_per_mm"])["wall_s"].sum()
            .unstack("cells_per_mm"))


def markdown(table: pd.DataFrame) -> str:
    """The table as markdown: the headline, then one line per reading and case (times in
    ms, pressures in kPa, rates in Pa/s; orders; converged at the production grid)."""
    grids = sorted(float(c[3:]) for c in table.columns if c.startswith("at_"))
    lines = ["| option set | reading | converged at production grid | median order "
             "(three finest) | median order (against finest) |", "|---|---|---|---|---|"]
    for _, r in headline(table).iterrows():
        lines.append(f"| {r['option_set']} | {r['reading']} | {r['converged']}/{r['cases']} | "
                     f"{r['median_order_three_finest']:.2f} | "
                     f"{r['median_order_against_finest']:.2f} |")
    head = (["set", "case", "c_s", "reading"] + [f"{n:g}/mm" for n in grids]
            + ["order (3 finest)", "order (vs finest)", "conv."])
    lines += ["", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in table.iterrows():
        unit = r["unit"]
        vals = [_fmt(float(r[f"at_{n:g}"]), unit) for n in grids]
        if r["reading"].endswith("margin_s"):
            vals = [f"{v} ({float(r[f'dx_over_c_s_{n:g}']):.1f} dx/c_s, "
                    f"{float(r[f'samples_{n:g}']):.1f} samples)" for v, n in zip(vals, grids)]
        lines.append("| " + " | ".join(
            [r["option_set"], f"{r['material']} {r['depth_mm']:g}", f"{r['c_s_m_s']:g}",
             r["reading"], *vals, f"{r['order_three_finest']:.2f}",
             f"{r['order_against_finest']:.2f}", r["converged"] + (
                 f" (verdict same on all grids: {r['verdict_same_on_all_grids']})"
                 if r["reading"].endswith("margin_s") else "")]) + " |")
    return "\n".join(lines) + "\n"


def combine(case_csvs, production: float, out_table, out_runs, out_md) -> pd.DataFrame:
    """Gather the per-case run tables, write the run table, the convergence table and
    its markdown copy."""
    runs = pd.concat([pd.read_csv(p) for p in case_csvs], ignore_index=True)
    write_csv(runs, out_runs)
    table = convergence_table(runs, float(production))
    write_csv(table, out_table)
    text = (markdown(table) + "\nCost: compiled-loop wall time (s) summed over the cases, "
            "per stiffness (0: the rigid model) and grid (cells/mm)\n\n"
            + cost(runs).to_markdown(floatfmt=".1f") + "\n")
    Path(out_md).write_text(text)
    print(text)
    return table


def task(name: str, inputs: dict, outputs: dict, spec: dict) -> None:
    """Entry point of the study rules (workflow/rules/studies_convergence.smk)."""
    if name == "case":
        write_csv(run_case(spec), outputs["csv"])
    elif name == "combine":
        combine(file_list(inputs["cases"]), spec["production_cells_per_mm"], outputs["table"],
                outputs["runs"], outputs["md"])
    else:
        raise ValueError(f"unknown task {name!r} of the convergence study")


def combine_spec(cfg: dict) -> dict:
    """What the combine step needs: the production grid."""
    return {"production_cells_per_mm": float(study_config(cfg)["production_cells_per_mm"])}


def cases(cfg: dict) -> list[tuple[str, str, str]]:
    """(option set, material, depth) of every job."""
    cs = study_config(cfg)
    return [(o, m, f"{int(d)}") for o in option_sets(cfg) for m in cs["materials"]
            for d in cs["depths_mm"]]


def case_files(cfg: dict, root: str) -> list[str]:
    """The per-case run tables of a variant (the inputs of the combine step)."""
    return [f"{root}/studies/convergence/{o}_{m}_L{int(d):03d}.csv" for o, m, d in cases(cfg)]


def targets(cfg: dict, root: str) -> list[str]:
    """Outputs of the convergence study of a variant."""
    return [f"{root}/studies/convergence.csv", f"{root}/studies/convergence_runs.csv",
            f"{root}/studies/convergence.md"]
