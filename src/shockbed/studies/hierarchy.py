"""The model hierarchy: how far each cheaper model is from the full one, per figure, at what cost.

Levels (``model_studies.levels`` of the config, each a set of scene overrides):
``full`` (Ergun drag, Colburn heat exchange, solid temperature: the paper's
model), ``adiabatic`` (no heat exchange), ``isothermal`` (gas in instant
equilibrium with the solid), ``darcy`` (no Forchheimer term) and
``filtration`` (:mod:`shockbed.models.filtration`).  The modelling alternatives of
docs/model.md (printed energy source, B = 4.0, Nusselt floors) are studied the
same way but are never chosen: they are other models, not cheaper ones.
The models *beyond* the paper's (``model_studies.beyond``: the deformable
skeleton, which drops the paper's rigid-layer assumptions 9 and 10) are
studied on every study material and depth and reported the same way, and never
chosen either: they are more complete than the full model, not approximations of
it. They are not run by the study: their rows come from their production runs
(``{root}/runs_<level>/``, the same scenes on the study grid, :func:`run_beyond`),
so the model choice, which every figure's DAG waits for, never waits for them.
Their columns of the choice (:func:`beyond_columns`, in ``model_beyond.csv``) say
how far the rigid full model is from them on each figure's observables; for the
deformable level, ``skeleton_needed`` says whether the figure's scenes need a
moving skeleton.

For every case (material, depth) a level is run on the study grid and its
observables are compared with the full model on the same grid:

* traces at G, T1-T4: the mean over the whole trace of |p - p_full|,
  divided by p5 - p1 (a trace's visible difference; a shock arriving one
  sample earlier does not dominate it as a maximum would);
* C_R, C_E: absolute differences;
* the linear part of T4: relative difference of the slope, absolute
  difference of the origin (s).

Both sides lacking a value (no linear part, probe not covered) agree; one
side lacking it is an infinite difference.

Each figure declares the observables it draws (:data:`FIGURE_OBSERVABLES`).
The choice for a figure is the cheapest level whose differences stay within
the tolerances (``model_studies.tolerances``) on every study case the figure
shows, that is cheaper than the full model on those cases, and that the
study covers on all of them; otherwise the full model.  :func:`choose` makes
it from the study table alone; the workflow writes it as a checkpoint that
the figure rules read.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
import xarray as xr

from ..io import load_netcdf, read_dataset, write_csv, write_netcdf
from ..metrics import linear_section, reflection_metrics
from ..runs import (DEFORMABLE, FIGURE_NUMBERS, at_level, beyond_overrides, figure_inputs,
                    require_scene, run_path, run_targets, scene_for, sweep_targets)
from ..scene import Scene
from ..simulate import simulate
from .rule_files import file_list, one_file

REFERENCE = "full"
PROBES = ("G", "T1", "T2", "T3", "T4")
SCALARS = ("C_R", "C_E", "slope", "origin")
OBSERVABLES = PROBES + SCALARS

#: what each paper figure draws (figure 6 also draws the pressure field); figure 2's G
#: traces show the reflected jump (C_R) and the level it rises to (C_E), so both count
FIGURE_OBSERVABLES = {
    2: ("G", "C_R", "C_E"), 3: ("C_R", "C_E"), 4: ("T1", "T2", "T3"), 5: ("T3", "T4"),
    6: ("G", "T1", "T2", "T3", "T4"),
    7: ("T4", "slope", "origin"), 8: ("T4", "slope", "origin"),
    9: ("slope", "origin"), 10: ("slope", "origin"), 11: ("slope", "origin"),
    12: ("slope", "origin"), 13: ("slope", "origin"),
}
#: figures that need the Euler model whatever the differences (the field p(x, t))
EULER_ONLY = {6: "draws the pressure field p(x, t) of the whole tube"}

TOLERANCE_KEY = {**{p: "trace" for p in PROBES}, "C_R": "C_R", "C_E": "C_E",
                 "slope": "slope", "origin": "origin_s"}


# ------------------------------------------------------------------ config
def study_config(cfg: dict) -> dict:
    """The ``model_studies`` section of a variant config (KeyError names what is missing)."""
    ms = cfg["model_studies"]
    for key in ("cells_per_mm", "depths_mm", "materials", "levels", "alternatives", "beyond",
                "alternative_depths_mm", "full_coverage", "report_materials", "tolerances"):
        if key not in ms:
            raise KeyError(f"model_studies.{key} is missing")
    return ms


def all_levels(cfg: dict) -> dict:
    """Every studied model: the levels, the alternatives, then the models beyond the
    paper's (name -> scene overrides)."""
    ms = study_config(cfg)
    return {**ms["levels"], **ms["alternatives"], **ms["beyond"]}


def check(cfg: dict) -> None:
    """Checks the schema cannot express; builds every study scene once.

    Raises
    ------
    ValueError
        Naming the key.
    """
    ms = study_config(cfg)
    if REFERENCE not in ms["levels"] or ms["levels"][REFERENCE]:
        raise ValueError(f"model_studies.levels must hold '{REFERENCE}' with no overrides")
    kinds = ("levels", "alternatives", "beyond")
    for i, a in enumerate(kinds):
        for b in kinds[i + 1:]:
            clash = set(ms[a]) & set(ms[b])
            if clash:
                raise ValueError(f"model_studies: {sorted(clash)} in both {a} and {b}")
    unknown = set(ms["full_coverage"]) - set(ms["levels"])
    if unknown:
        raise ValueError(f"model_studies.full_coverage names unknown levels {sorted(unknown)}")
    for key in ("trace", "C_R", "C_E", "slope", "origin_s"):
        if key not in ms["tolerances"]:
            raise ValueError(f"model_studies.tolerances.{key} is missing")
    for material in ms["materials"]:
        for level in levels_for(cfg, material):
            for depth in depths_for(cfg, level):
                study_scene(cfg, material, depth, level)
    for level in [*ms["levels"], *ms["beyond"]]:   # the production runs at model levels
        level_scene(cfg, ms["materials"][0], ms["depths_mm"][0], level)
    extra = set(ms["alternative_depths_mm"]) - set(ms["depths_mm"])
    if extra:
        raise ValueError(f"model_studies.alternative_depths_mm {sorted(extra)} are not study "
                         "depths")


def levels_for(cfg: dict, material: str) -> list[str]:
    """Models studied on one material: all of them on the report materials, else the
    reference, the ``full_coverage`` levels and the models beyond the paper's."""
    ms = study_config(cfg)
    if material in ms["report_materials"]:
        return list(all_levels(cfg))
    return [REFERENCE] + [lv for lv in ms["full_coverage"] if lv != REFERENCE] + list(ms["beyond"])


def depths_for(cfg: dict, level: str) -> list[int]:
    """Study depths of a model: all of them for the levels and the models beyond the
    paper's, ``alternative_depths_mm`` for the alternatives (reported, never chosen)."""
    ms = study_config(cfg)
    key = "alternative_depths_mm" if level in ms["alternatives"] else "depths_mm"
    return [int(d) for d in ms[key]]


def study_scene(cfg: dict, material: str, depth_mm: float, level: str) -> dict:
    """Scene dict of one study run: the production scene on the study grid, at ``level``."""
    levels = all_levels(cfg)
    if level not in levels:
        raise ValueError(f"model level {level!r} is not defined; choose one of {sorted(levels)}")
    return scene_for(cfg, material, depth_mm, {
        "numerics.cells_per_mm": float(study_config(cfg)["cells_per_mm"]), **levels[level]})


def level_overrides(cfg: dict, level: str) -> dict:
    """Scene overrides of the production runs at ``level``: the level's own; for the models
    beyond the paper's (drawn by figures 5-13), :func:`shockbed.runs.beyond_overrides`
    (on the study grid)."""
    if level in study_config(cfg)["beyond"]:
        return beyond_overrides(cfg, level)
    return dict(all_levels(cfg)[level])


def level_scene(cfg: dict, material: str, depth_mm: float, level: str) -> dict:
    """Scene dict of a production run at ``level`` (:func:`level_overrides`)."""
    return scene_for(cfg, material, depth_mm, level_overrides(cfg, level))


# ------------------------------------------------------------------ comparison
def scalar_observables(ds) -> dict:
    """C_R, C_E, slope (Pa/s) and origin (s) of the linear part of T4, of one run."""
    refl = reflection_metrics(ds) if "G" in [str(p) for p in ds.probe.values] else {}
    lin = linear_section(ds, "T4")
    return {"C_R": float(refl.get("C_R", math.nan)), "C_E": float(refl.get("C_E", math.nan)),
            "slope": float(lin["slope_Pa_s"]), "origin": float(lin["origin_s"])}


def _has(ds, probe):
    """Whether a run holds ``probe``."""
    return probe in [str(p) for p in ds.probe.values]


def trace_difference(ref, ds, probe: str) -> float:
    """Mean |p - p_ref| over the trace at ``probe``, divided by p5 - p1.

    NaN when neither run has the probe, inf when one of them lacks it.
    """
    a, b = _has(ref, probe), _has(ds, probe)
    if not (a or b):
        return math.nan
    if not (a and b):
        return math.inf
    pr = np.asarray(ref.pressure.sel(probe=probe).values, dtype=float)
    pl = np.asarray(ds.pressure.sel(probe=probe).values, dtype=float)
    if pr.shape != pl.shape or not np.allclose(ref.time.values, ds.time.values, atol=1e-12):
        raise ValueError(f"runs to compare have different time grids at {probe}")
    return float(np.mean(np.abs(pl - pr)) / (float(ref.attrs["p5"]) - float(ref.attrs["p1"])))


def scalar_difference(name: str, ref: float, value: float) -> float:
    """Difference of one scalar observable (relative for the slope, absolute otherwise)."""
    if not (math.isfinite(ref) or math.isfinite(value)):
        return 0.0
    if not (math.isfinite(ref) and math.isfinite(value)):
        return math.inf
    if name == "slope":
        return abs(value / ref - 1.0) if ref != 0 else math.inf
    return abs(value - ref)


def compare(ref, ds, ref_scalars=None, scalars=None) -> dict:
    """Differences of every observable of ``ds`` from the reference run ``ref``."""
    ref_scalars = ref_scalars or scalar_observables(ref)
    scalars = scalars or scalar_observables(ds)
    out = {f"d_{p}": trace_difference(ref, ds, p) for p in PROBES}
    for name in SCALARS:
        out[f"d_{name}"] = scalar_difference(name, ref_scalars[name], scalars[name])
    return out


# ------------------------------------------------------------------ the study
def candidates_for(cfg: dict, material: str) -> list[str]:
    """The models one material's study job runs (:func:`levels_for` less the models
    beyond the paper's, whose runs are the production runs at that level)."""
    beyond = study_config(cfg)["beyond"]
    return [lv for lv in levels_for(cfg, material) if lv not in beyond]


def spec_material(cfg: dict, material: str) -> dict:
    """Everything one study job needs: the scenes of one material at every level it runs
    (:func:`candidates_for`) and depth."""
    ms = study_config(cfg)
    levels = candidates_for(cfg, material)
    return {"material": material, "depths_mm": [int(d) for d in ms["depths_mm"]],
            "levels": levels,
            "scenes": {lv: {str(d): study_scene(cfg, material, d, lv) for d in depths_for(cfg, lv)}
                       for lv in levels}}


def _row(material: str, level: str, depth, ds, total: float, scalars: dict, ref,
         ref_scalars: dict) -> dict:
    """One row of the study table: the run's cost, observables and differences."""
    return {"level": level, "material": material, "depth_mm": float(depth),
            "wall_s": float(ds.attrs["wall_time_s"]), "total_s": float(total),
            "steps": int(ds.attrs["steps"]), "cells": int(ds.attrs["cells"]),
            # the assumed stiffness of a deformable skeleton (NaN when rigid)
            "skeleton_wave_speed_m_s": float(ds.attrs.get("skeleton_wave_speed_m_s", math.nan)),
            **scalars, **compare(ref, ds, ref_scalars, scalars)}


def _report(row: dict, progress) -> None:
    if progress:
        progress(f"{row['material']} L={row['depth_mm']:g} {row['level']}: wall "
                 f"{row['wall_s']:.3f} s, "
                 + ", ".join(f"{k}={v:.3g}" for k, v in row.items() if k.startswith("d_")))


def run_material(spec: dict, progress=print, references: dict | None = None) -> pd.DataFrame:
    """Run every level of one material at every study depth and compare with the full model.

    Parameters
    ----------
    spec : dict
        :func:`spec_material`.
    references : dict, optional
        Filled with {depth: (full-model run, its scalar observables)}: what
        :func:`reference_dataset` keeps for the models beyond the paper's.

    Returns
    -------
    pandas.DataFrame
        One row per (level, depth): cost (wall_s of the compiled loop, total_s of the
        call), the observables and their differences (``d_*``) from the full model.
    """
    rows = []
    for depth in spec["depths_mm"]:
        ref = None
        for level in [REFERENCE] + [lv for lv in spec["levels"] if lv != REFERENCE]:
            if str(depth) not in spec["scenes"][level]:
                continue
            scene = Scene.from_dict(spec["scenes"][level][str(depth)])
            start = time.perf_counter()
            ds = simulate(scene)
            total = time.perf_counter() - start
            scalars = scalar_observables(ds)
            if level == REFERENCE:
                ref, ref_scalars = ds, scalars
                if references is not None:
                    references[int(depth)] = (ds, scalars)
            rows.append(_row(spec["material"], level, depth, ds, total, scalars, ref,
                             ref_scalars))
            _report(rows[-1], progress)
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ beyond the paper
# The models beyond the paper's are compared with the full model from their production
# runs ({root}/runs_<level>/, the same scenes on the study grid): the material job keeps
# what the comparison reads of its full-model runs (the probe pressures, p1, p5, the
# scalar observables) in one file, and a job per material and model reads it beside the
# run files. The model choice (the checkpoint) needs neither, so no figure's DAG waits
# for a run beyond the paper's.
def reference_path(root: str, material: str) -> str:
    """The full-model study runs of one material, as the comparison reads them."""
    return f"{root}/studies/hierarchy/{material}_{REFERENCE}.nc"


def beyond_path(root: str, material: str, level: str) -> str:
    """Study rows of a model beyond the paper's on one material."""
    return f"{root}/studies/hierarchy/{material}_{level}.csv"


def beyond_paths(cfg: dict, root: str) -> list[str]:
    """Every :func:`beyond_path` of a variant (material-major, as the study table)."""
    ms = study_config(cfg)
    return [beyond_path(root, m, lv) for m in ms["materials"] for lv in ms["beyond"]]


def beyond_inputs(cfg: dict, root: str, material: str, level: str) -> dict:
    """Inputs of one beyond job: the full-model reference and the production runs at
    ``level`` of the study depths."""
    return {"reference": reference_path(root, material),
            "runs": [at_level(run_path(root, material, d), level)
                     for d in depths_for(cfg, level)]}


def spec_beyond(cfg: dict, material: str, level: str) -> dict:
    """What a beyond job checks its run files against: the study scene of every depth."""
    if level not in study_config(cfg)["beyond"]:
        raise ValueError(f"{level!r} is not in model_studies.beyond")
    return {"material": material, "level": level,
            "depths_mm": depths_for(cfg, level),
            "scenes": {str(d): study_scene(cfg, material, d, level)
                       for d in depths_for(cfg, level)}}


def reference_dataset(references: dict) -> xr.Dataset:
    """The parts of the full-model runs {depth: (run, scalars)} that :func:`compare`
    reads, one set of variables a depth (``_L{depth:03d}``; probes and times differ)."""
    data, attrs = {}, {}
    for depth, (ds, scalars) in sorted(references.items()):
        tag = f"_L{int(depth):03d}"
        probes = [str(p) for p in ds.probe.values]
        data["pressure" + tag] = xr.DataArray(
            np.asarray(ds.pressure.transpose("probe", "time").values, dtype=float),
            dims=("probe" + tag, "time" + tag),
            coords={"probe" + tag: probes, "time" + tag: np.asarray(ds.time.values, float)})
        for key in ("p1", "p5"):
            attrs[key + tag] = float(ds.attrs[key])
        for key, value in scalars.items():
            attrs[key + tag] = float(value)
    return xr.Dataset(data, attrs={"depths_mm": [int(d) for d in sorted(references)], **attrs})


def reference_at(refs: xr.Dataset, depth) -> tuple:
    """(run-like dataset, scalars) of one depth of a :func:`reference_dataset`."""
    tag = f"_L{int(depth):03d}"
    if "pressure" + tag not in refs:
        raise ValueError(f"the full-model reference holds no depth {depth} mm")
    p = refs["pressure" + tag]
    ds = xr.Dataset({"pressure": (("probe", "time"), p.values)},
                    coords={"probe": [str(v) for v in p["probe" + tag].values],
                            "time": p["time" + tag].values},
                    attrs={k: float(refs.attrs[k + tag]) for k in ("p1", "p5")})
    return ds, {k: float(refs.attrs[k + tag]) for k in SCALARS}


def run_beyond(spec: dict, reference, run_files, progress=print) -> pd.DataFrame:
    """Rows of :func:`run_material` for a model beyond the paper's, from its run files.

    ``total_s`` is NaN: the study does not time the production run it reads.

    Raises
    ------
    ValueError
        When a run file's scene is not the study scene of its depth (the comparison
        would not be of the same case).
    """
    refs = load_netcdf(reference)
    rows = []
    for depth, path in zip(spec["depths_mm"], run_files):
        ds = read_dataset(path)
        require_scene(ds, spec["scenes"][str(depth)], path,
                      f"the study scene of {spec['material']} at {depth} mm, level "
                      f"{spec['level']}")
        ref, ref_scalars = reference_at(refs, depth)
        rows.append(_row(spec["material"], spec["level"], depth, ds, math.nan,
                         scalar_observables(ds), ref, ref_scalars))
        _report(rows[-1], progress)
    return pd.DataFrame(rows)


def choice_spec(cfg: dict) -> dict:
    """What :func:`choose` needs of a variant config, and nothing else (the params of the
    checkpoint: a change elsewhere in the config does not redo the choice)."""
    return {"model_studies": study_config(cfg),
            "figure_cases": {str(n): [list(c) for c in figure_cases(cfg, n)]
                             for n in FIGURE_NUMBERS}}


def figure_cases(cfg: dict, number: int) -> list[tuple[str, float]]:
    """(material, depth) of the production runs figure ``number`` draws.

    ``cfg`` is a variant config or a :func:`choice_spec`.
    """
    if "figure_cases" in cfg:
        return [(str(m), float(d)) for m, d in cfg["figure_cases"][str(number)]]
    inputs = figure_inputs(cfg, "x", number)
    cases = []
    for path in inputs.get("runs", []) + inputs.get("field", []):
        stem = path.rsplit("/", 1)[-1][:-3]
        material, depth = stem.split("_L")
        cases.append((material, float(depth)))
    return cases


def _judged_cases(cfg: dict, number: int, study_cases: set) -> list:
    """The study cases a figure is judged on: its cases at the study depths.

    Empty (so no cheaper level can be chosen) when the study leaves out one of the
    figure's materials: a level is never chosen for a material it was not tried on.
    """
    cases = figure_cases(cfg, number)
    studied = {m for m, _ in study_cases}
    if not cases or {m for m, _ in cases} - studied:
        return []
    return sorted(set(cases) & study_cases)


def _worst(sub: pd.DataFrame, observables, tolerances: dict) -> tuple[float, str]:
    """Largest difference/tolerance over the rows and observables, and which one."""
    worst, which = 0.0, ""
    for name in observables:
        vals = sub[f"d_{name}"].to_numpy(dtype=float)
        vals = vals[~np.isnan(vals)]
        if not vals.size:
            continue
        ratio = float(np.max(vals)) / float(tolerances[TOLERANCE_KEY[name]])
        if ratio > worst or not which:
            worst, which = ratio, name
    return worst, which


def choose(study: pd.DataFrame, cfg: dict) -> pd.DataFrame:
    """The model level of every figure, from the study table alone.

    Parameters
    ----------
    study : pandas.DataFrame
        Rows of :func:`run_material` for all materials.
    cfg : dict
        A variant config (tolerances, levels, figure cases).

    Returns
    -------
    pandas.DataFrame
        One row per figure: ``figure, level, reason, skeleton_needed, skeleton_reason,
        observables, n_cases`` and, per studied model, ``worst_<level>`` (largest
        difference/tolerance over the figure's study cases and observables, the
        observable in ``worst_obs_<level>``) and ``cost_<level>`` (summed wall time
        over those cases relative to the full model). A level qualifies when it covers
        every case, worst <= 1 and cost < 1; alternatives and the models beyond the
        paper's never qualify. ``skeleton_needed``: the rigid full model differs from
        the deformable level beyond a tolerance on the figure's observables (empty
        when the study does not cover the figure's cases).
    """
    ms = study_config(cfg)
    tol = ms["tolerances"]
    levels = list(ms["levels"])
    alternatives = list(ms["alternatives"]) + list(ms["beyond"])    # reported, never chosen
    study_cases = {(m, float(d)) for m in ms["materials"] for d in ms["depths_mm"]}
    rows = []
    for number in FIGURE_NUMBERS:
        obs = FIGURE_OBSERVABLES[number]
        cases = _judged_cases(cfg, number, study_cases)
        row = {"figure": number, "observables": " ".join(obs), "n_cases": len(cases)}
        ref = study[(study["level"] == REFERENCE)]
        key = list(zip(ref["material"], ref["depth_mm"].astype(float)))
        ref_cost = float(ref[[k in cases for k in key]]["wall_s"].sum())
        best, best_cost = REFERENCE, 1.0
        near = None
        for level in levels + alternatives:
            if level == REFERENCE:
                continue
            sub = study[study["level"] == level]
            k = list(zip(sub["material"], sub["depth_mm"].astype(float)))
            sub = sub[[c in cases for c in k]]
            if len(sub) < len(cases) or not cases:
                row[f"worst_{level}"], row[f"cost_{level}"] = math.nan, math.nan
                row[f"worst_obs_{level}"] = "not covered"
                continue
            worst, which = _worst(sub, obs, tol)
            cost = float(sub["wall_s"].sum()) / ref_cost if ref_cost > 0 else math.nan
            row[f"worst_{level}"], row[f"worst_obs_{level}"] = worst, which
            row[f"cost_{level}"] = cost
            if level in alternatives:
                continue
            if number in EULER_ONLY and level in _non_euler(cfg):
                continue
            if near is None or worst < near[1]:
                near = (level, worst, which, cost)
            if worst <= 1.0 and cost < best_cost:
                best, best_cost = level, cost
        row["level"] = best
        if best != REFERENCE:
            row["reason"] = (f"{best} is within the tolerances on all {len(cases)} study cases "
                             f"(worst {row[f'worst_{best}']:.2f} of the tolerance, "
                             f"{row[f'worst_obs_{best}']}) at {best_cost:.2g} of the cost")
        elif number in EULER_ONLY and near is None:
            row["reason"] = f"full model: the figure {EULER_ONLY[number]}"
        elif near is None:
            row["reason"] = ("full model: no cheaper level studied on the figure's cases (all "
                             "its materials, at the study depths)")
        else:
            row["reason"] = (f"full model: no cheaper level within the tolerances; nearest "
                             f"{near[0]} at {near[1]:.2g} x the tolerance on {near[2]}")
            if number in EULER_ONLY:
                row["reason"] += f" (and the figure {EULER_ONLY[number]})"
        if DEFORMABLE in ms["beyond"]:
            row["skeleton_needed"], row["skeleton_reason"] = _skeleton_needed(row, DEFORMABLE)
        rows.append(row)
    cols = ["figure", "level", "reason", "skeleton_needed", "skeleton_reason", "observables",
            "n_cases"]
    out = pd.DataFrame(rows)
    cols = [c for c in cols if c in out.columns]
    return out[cols + [c for c in out.columns if c not in cols]]


def _skeleton_needed(row: dict, level: str) -> tuple:
    """(needed, one-line reason) from a choice row's ``worst_<level>`` of the deformable
    level: needed when the rigid full model misses a tolerance of the figure's
    observables against it; None when the study does not cover the figure."""
    worst, which = row[f"worst_{level}"], row[f"worst_obs_{level}"]
    if not worst == worst:                              # NaN: not covered
        return None, (f"not known: the {level} level is not studied on all the figure's "
                      "cases (all its materials, at the study depths)")
    if worst > 1.0:
        size = ("the observable exists in one model only" if math.isinf(worst)
                else f"{worst:.2g} x the tolerance")
        return True, f"the rigid model differs from the {level} one on {which} ({size})"
    return False, (f"the rigid model is within the tolerances of the {level} one (worst "
                   f"{worst:.2g} x the tolerance, {which})")


def violations(study: pd.DataFrame, choice: pd.DataFrame, cfg: dict) -> list[str]:
    """Figures whose chosen level misses a tolerance (or a case) in the study table.

    Recomputed from the study table, independently of the worst_* columns of the
    choice. An empty list is the only acceptable answer; the checkpoint refuses any other.
    """
    ms = study_config(cfg)
    tol = ms["tolerances"]
    study_cases = {(m, float(d)) for m in ms["materials"] for d in ms["depths_mm"]}
    bad = []
    for _, row in choice.iterrows():
        number, level = int(row["figure"]), str(row["level"])
        if level == REFERENCE:
            continue
        if level in ms["beyond"]:
            bad.append(f"figure {number}: {level} is beyond the paper's model (reported, "
                       "never chosen)")
            continue
        if level not in ms["levels"]:
            bad.append(f"figure {number}: {level} is not a level of the hierarchy")
            continue
        if number in EULER_ONLY and level in _non_euler(cfg):
            bad.append(f"figure {number}: {level} cannot draw it ({EULER_ONLY[number]})")
        cases = set(_judged_cases(cfg, number, study_cases))
        sub = study[study["level"] == level]
        have = set(zip(sub["material"], sub["depth_mm"].astype(float)))
        if not cases or not cases <= have:
            bad.append(f"figure {number}: {level} not studied on all its cases")
            continue
        sub = sub[[c in cases for c in zip(sub["material"], sub["depth_mm"].astype(float))]]
        for name in FIGURE_OBSERVABLES[number]:
            vals = sub[f"d_{name}"].to_numpy(float)
            vals = vals[~np.isnan(vals)]
            limit = float(tol[TOLERANCE_KEY[name]])
            if vals.size and float(vals.max()) > limit:
                bad.append(f"figure {number}: {level} misses the {name} tolerance "
                           f"({float(vals.max()):.3g} > {limit:g})")
    return bad


def _non_euler(cfg: dict) -> set:
    """The studied models that do not solve the Euler equations (they draw no field)."""
    return {lv for lv, ov in all_levels(cfg).items()
            if ov.get("model.equations", "euler") != "euler"}


def read_choice(path) -> dict:
    """{figure number: level} from a model-choice CSV written by :func:`choose`."""
    df = pd.read_csv(path)
    return {int(f): str(lv) for f, lv in zip(df["figure"], df["level"])}


def choice_text(path, number: int) -> str:
    """One sentence for a figure's caption: its model level and why."""
    try:
        df = pd.read_csv(path)
    except (OSError, ValueError):
        return "Model level: from the model-hierarchy study (not yet run)."
    row = df[df["figure"] == int(number)]
    if row.empty:
        return "Model level: full (not in the model-choice table)."
    r = row.iloc[0]
    return f"Model level: {r['level']} ({r['reason']})."


# ------------------------------------------------------------------ tables and task
def summary(study: pd.DataFrame, cfg: dict) -> pd.DataFrame:
    """Per level: worst difference/tolerance of each observable over all its cases, cost."""
    ms = study_config(cfg)
    tol = ms["tolerances"]
    rows = []
    ref = study[study["level"] == REFERENCE].set_index(["material", "depth_mm"])
    for level, sub in study.groupby("level", sort=False):
        if level == REFERENCE:
            continue
        kind = ("level" if level in ms["levels"] else
                "beyond" if level in ms["beyond"] else "alternative")
        speeds = sub.get("skeleton_wave_speed_m_s", pd.Series(dtype=float)).dropna().unique()
        row = {"level": level, "kind": kind, "n_cases": len(sub),
               # the assumed stiffness a beyond level ran at (the figure's label says it)
               "skeleton_wave_speed_m_s": float(speeds[0]) if len(speeds) == 1 else math.nan}
        for name in OBSERVABLES:
            vals = sub[f"d_{name}"].to_numpy(float)
            vals = vals[~np.isnan(vals)]
            row[f"max_d_{name}"] = float(vals.max()) if vals.size else math.nan
            row[f"ratio_{name}"] = row[f"max_d_{name}"] / float(tol[TOLERANCE_KEY[name]])
        keys = list(zip(sub["material"], sub["depth_mm"]))
        ref_wall = float(ref.loc[keys, "wall_s"].sum())
        row["cost_ratio"] = float(sub["wall_s"].sum()) / ref_wall if ref_wall else math.nan
        row["speedup"] = 1.0 / row["cost_ratio"] if row["cost_ratio"] else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def beyond_columns(cfg: dict) -> list[str]:
    """Columns of :func:`choose` about the models beyond the paper's: they go to the
    beyond table (``model_beyond.csv``), not to the model choice, which must not wait
    for their runs."""
    beyond = list(study_config(cfg)["beyond"])
    cols = ["skeleton_needed", "skeleton_reason"] if DEFORMABLE in beyond else []
    return cols + [f"{k}_{lv}" for lv in beyond for k in ("worst", "worst_obs", "cost")]


def study_table(case_csvs, beyond_csvs, cfg: dict) -> pd.DataFrame:
    """The study table: the per-material tables and the rows beyond the paper's, in the
    order one job running every model gave (material, depth, then model: the order of
    the material job's rows, the models beyond the paper's last).

    The order comes from the tables, not from ``cfg``: a job's spec reaches it as
    canonical JSON, whose dicts (the levels) are sorted by name.
    """
    ms = study_config(cfg)
    materials = {m: i for i, m in enumerate(ms["materials"])}
    depths = {float(d): i for i, d in enumerate(ms["depths_mm"])}
    frames, rank = [], []
    for block, paths in enumerate((case_csvs, beyond_csvs)):
        for k, path in enumerate(paths):
            df = pd.read_csv(path)
            frames.append(df)
            rank += [(materials[m], depths[float(d)], block, k, i)
                     for i, (m, d) in enumerate(zip(df["material"], df["depth_mm"]))]
    study = pd.concat(frames, ignore_index=True)
    order = sorted(range(len(study)), key=lambda i: rank[i])
    return study.iloc[order].reset_index(drop=True)


def choose_levels(case_csvs, cfg: dict, out_choice) -> pd.DataFrame:
    """The checkpoint: the model choice from the per-material tables (the candidates and
    the alternatives), checked against its tolerances, without the beyond columns."""
    study = pd.concat([pd.read_csv(p) for p in case_csvs], ignore_index=True)
    choice = choose(study, cfg)
    bad = violations(study, choice, cfg)
    if bad:
        raise RuntimeError("model choice misses its tolerances: " + "; ".join(bad))
    choice = choice.drop(columns=[c for c in beyond_columns(cfg) if c in choice])
    write_csv(choice, out_choice)
    for _, r in choice.iterrows():
        print(f"figure {r['figure']}: {r['level']} - {r['reason']}")
    return choice


def combine(case_csvs, beyond_csvs, cfg: dict, out_study, out_beyond, out_summary=None,
            figure=None, note: str = "", choice_csv=None) -> pd.DataFrame:
    """The report: the whole study table, the beyond table (per figure, how far the rigid
    full model is from each model beyond the paper's), the summary and the figure.

    ``choice_csv``: the checkpoint's table, which the choice made here must repeat.
    """
    study = study_table(case_csvs, beyond_csvs, cfg)
    write_csv(study, out_study)
    choice = choose(study, cfg)
    if choice_csv is not None:
        made = pd.read_csv(choice_csv)
        if list(made["level"]) != list(choice["level"]):
            raise RuntimeError(f"{choice_csv} is not the choice of the study table")
    write_csv(choice[["figure"] + [c for c in beyond_columns(cfg) if c in choice]], out_beyond)
    summ = summary(study, cfg)
    if out_summary:
        write_csv(summ, out_summary)
    if figure:
        # matplotlib only here: the rules import this module to build their specs
        from ..figures.model_studies import hierarchy_figure
        from ..figures.style import save_figure

        save_figure(hierarchy_figure(study, summ, choice, cfg, OBSERVABLES, note=note), figure)
    return choice


def task(name: str, inputs: dict, outputs: dict, spec: dict) -> None:
    """Entry point of the study rules (workflow/rules/studies_*.smk)."""
    if name == "material":
        references = {}
        write_csv(run_material(spec, references=references), outputs["csv"])
        write_netcdf(reference_dataset(references), outputs["reference"])
    elif name == "beyond":
        write_csv(run_beyond(spec, one_file(inputs["reference"]), file_list(inputs["runs"])),
                  outputs["csv"])
    elif name == "choose":
        choose_levels(file_list(inputs["cases"]), spec["cfg"], outputs["choice"])
    elif name == "combine":
        combine(file_list(inputs["cases"]), file_list(inputs["beyond"]), spec["cfg"],
                outputs["study"], outputs["beyond"], outputs.get("summary"),
                outputs.get("png"), note=spec.get("note", ""),
                choice_csv=one_file(inputs["choice"]))
    else:
        raise ValueError(f"unknown task {name!r} of the hierarchy study")


# ------------------------------------------------------------------ the run sets
#: metrics-table columns and the observables they rest on (all must be validated)
COLUMN_OBSERVABLES = {
    "C_R": ("C_R",), "P_R": ("C_R", "G"), "C_E": ("C_E",), "P_e": ("C_E", "G"),
    "P2": ("G",), "t_R": ("G",), "reflection_found": ("G",), "test_time_complete": ("C_E",),
    "rise_time_s": ("G",), "max_rate_after_R_Pa_s": ("G",), "max_drop_frac": ("G",),
    "slope_Pa_s": ("slope",), "origin_s": ("origin",), "duration_s": ("slope", "origin"),
    "linear_found": ("slope", "origin"), "linear_end_s": ("slope", "origin"),
    "linear_truncated": ("slope", "origin"), "min_rise_time_T123_s": ("T1", "T2", "T3"),
    "dp_T3_max_Pa": ("T3",), "dp_T4_max_Pa": ("T4",), "T4_T3_ratio_max": ("T3", "T4"),
}


def validated(choice: dict) -> dict:
    """level -> observables validated for it: those of the figures that chose it."""
    out = {}
    for number, level in choice.items():
        out.setdefault(level, set()).update(FIGURE_OBSERVABLES[int(number)])
    return {k: sorted(v) for k, v in out.items()}


def blank_unvalidated(df: pd.DataFrame, valid: dict) -> pd.DataFrame:
    """Blank (NaN) the metric columns a row's level was not validated for.

    Rows of the full model are kept whole. A claim then sees only numbers that come
    from a model within the tolerances for them.
    """
    df = df.copy()
    if "level" not in df:
        return df
    for level, rows in df.groupby("level").groups.items():
        if level == REFERENCE:
            continue
        ok = set(valid.get(level, ()))
        for col, needs in COLUMN_OBSERVABLES.items():
            if col in df and not set(needs) <= ok:
                df[col] = df[col].astype(object) if df[col].dtype == bool else df[col]
                df.loc[rows, col] = np.nan
    return df


def figure_levels(cfg: dict, choice: dict | None) -> dict:
    """{figure: level}; without a choice (model studies off), every figure is full."""
    choice = choice or {}
    return {n: choice.get(n, REFERENCE) for n in FIGURE_NUMBERS}


def run_sets(cfg: dict, root: str, choice: dict | None) -> dict:
    """The run files the variant builds, given the per-figure model levels.

    Returns
    -------
    dict
        ``figures``: {figure: inputs dict}; ``runs``: the production run of every
        (material, depth) for the metrics table (the full run when a full-model
        figure draws it or none does, else the run at the level of the figures that
        do); ``sweep``: the sweep runs at figure 3's level.
    """
    levels = figure_levels(cfg, choice)
    figures = {n: figure_inputs(cfg, root, n, levels[n]) for n in FIGURE_NUMBERS}
    used = {}
    for n in FIGURE_NUMBERS:
        for path in figure_inputs(cfg, root, n).get("runs", []):
            used.setdefault(path, []).append(levels[n])
    production = []
    for path in run_targets(cfg, root):
        lv = used.get(path, [REFERENCE])
        production.append(path if REFERENCE in lv else at_level(path, sorted(lv)[0]))
    sweep = [at_level(p, levels[3]) for p in sweep_targets(cfg, root)]
    return {"figures": figures, "runs": production, "sweep": sweep}


def targets(cfg: dict, root: str) -> list[str]:
    """Outputs of the hierarchy study of a variant."""
    return [f"{root}/studies/model_hierarchy.csv", f"{root}/studies/model_choice.csv",
            f"{root}/studies/model_beyond.csv", f"{root}/studies/model_hierarchy_summary.csv",
            f"{root}/figures/model_hierarchy.png", f"{root}/figures/model_hierarchy.pdf"]
