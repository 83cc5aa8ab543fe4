"""Uncertainty of the computed metrics from the inputs the paper does not pin down.

One-at-a-time (OAT) sensitivity: each input is moved to the ends of its
range (``uncertainty.inputs`` of the config) with all others at their
nominal values, on a coarse study grid.  Inputs: the Ergun constant B (the
text's 1.8 against eq. [14]'s 4.0), the porosity (+-0.01, the precision of
Table 1), the particle diameter (+-0.01 mm for the sized N1-N3, a sieve
width for N4 and N5: an assumption of the config), the ambient p1 and T1
(a laboratory's range), and the side-wall probe positions (all four moved
together by +-5 mm; T4 is flush with the end-wall and stays).

Metrics: C_R and C_E (figure 3), slope and origin of the linear part of T4
(figures 9-13) and the T3/T4 traces of figure 5.  The band of a metric
combines the OAT deltas as if the inputs were independent and the response
linear: upper = sqrt(sum over inputs of the largest positive delta squared),
lower likewise with the negative deltas.  The deltas come from the coarse
grid and are added to the production values (the slope's relative delta is
applied to the production slope).  :func:`sensitivity_table` says which
input moves which metric most.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import xarray as xr

from ..io import write_csv, write_netcdf
from ..materials import get_material
from ..runs import scene_for
from ..scene import Scene
from ..simulate import simulate
from .hierarchy import scalar_observables
from .rule_files import file_list

METRICS = ("C_R", "C_E", "slope", "origin")
#: how a delta is expressed: slope relative, the others absolute
RELATIVE = {"slope"}
SHIFTED_PROBES = ("G_mm", "T1_mm", "T2_mm", "T3_mm")


def study_config(cfg: dict) -> dict:
    """The ``uncertainty`` section of a variant config."""
    uc = cfg["uncertainty"]
    for key in ("cells_per_mm", "materials", "depths_mm", "trace_cases", "trace_probes",
                "inputs"):
        if key not in uc:
            raise KeyError(f"uncertainty.{key} is missing")
    return uc


def perturbations(cfg: dict, material: str) -> list[tuple[str, float, dict]]:
    """(input, value, scene overrides) of every OAT run of one material (nominal first).

    ``value`` is the input's value in the run (B, eps, d in mm, p1 in Pa, T1 in K,
    the probe shift in mm).
    """
    uc = study_config(cfg)
    inp = uc["inputs"]
    m = get_material(material)
    sc = cfg["scene"]
    out = [("nominal", math.nan, {})]
    for b in inp.get("ergun_B", []):
        out.append(("ergun_B", float(b), {"model.ergun_B": float(b)}))
    for de in inp.get("eps_abs", []):
        out.append(("eps", m.eps + de, {"layer.eps": m.eps + float(de)}))
    dd = inp.get("d_mm_abs", {}).get(material)
    if dd:
        for s in (-1.0, 1.0):
            out.append(("d_mm", m.d_mm + s * dd, {"layer.d_mm": m.d_mm + s * float(dd)}))
    for p in inp.get("p1_Pa", []):
        out.append(("p1", float(p), {"ambient.p1": float(p)}))
    for t in inp.get("T1_K", []):
        out.append(("T1", float(t), {"ambient.T1": float(t)}))
    probes = sc.get("probes", {})
    for shift in inp.get("probe_shift_mm", []):
        ov = {f"probes.{k}": float(probes.get(k, 0.0)) + float(shift) for k in SHIFTED_PROBES}
        out.append(("probes", float(shift), ov))
    return out


def run_scene(cfg: dict, material: str, depth, overrides: dict) -> dict:
    """Scene dict of one uncertainty run (production scene, study grid, overrides)."""
    return scene_for(cfg, material, float(depth), {
        "numerics.cells_per_mm": float(study_config(cfg)["cells_per_mm"]), **overrides})


def check(cfg: dict) -> None:
    """Build every scene of the study once."""
    uc = study_config(cfg)
    for m in uc["materials"]:
        for d in uc["depths_mm"]:
            for _, _, ov in perturbations(cfg, m):
                run_scene(cfg, m, d, ov)
    for m, d in uc["trace_cases"]:
        if m not in uc["materials"] or int(d) not in [int(x) for x in uc["depths_mm"]]:
            raise ValueError(f"uncertainty.trace_cases: {m} at {d} mm is not among the "
                             "study's materials and depths")


def spec_material(cfg: dict, material: str) -> dict:
    """Everything one study job needs."""
    uc = study_config(cfg)
    runs = []
    for d in uc["depths_mm"]:
        for name, value, ov in perturbations(cfg, material):
            runs.append({"input": name, "value": value, "depth_mm": int(d),
                         "scene": run_scene(cfg, material, d, ov)})
    traces = [int(d) for m, d in uc["trace_cases"] if m == material]
    return {"material": material, "runs": runs, "trace_depths": traces,
            "trace_probes": list(uc["trace_probes"])}


def run_material(spec: dict, out_csv, out_nc, progress=print) -> pd.DataFrame:
    """Run the OAT set of one material; write the metrics table and the trace deltas."""
    rows, traces = [], {}
    for run in spec["runs"]:
        ds = simulate(Scene.from_dict(run["scene"]))
        row = {"material": spec["material"], "depth_mm": float(run["depth_mm"]),
               "input": run["input"], "value": run["value"],
               "wall_s": float(ds.attrs["wall_time_s"]), **scalar_observables(ds)}
        rows.append(row)
        if run["depth_mm"] in spec["trace_depths"]:
            for probe in spec["trace_probes"]:
                traces[(run["depth_mm"], run["input"], run["value"], probe)] = (
                    ds.time.values, ds.pressure.sel(probe=probe).values)
        if progress:
            progress(f"{spec['material']} L={run['depth_mm']} {run['input']}={run['value']}: "
                     + ", ".join(f"{k} {row[k]:.4g}" for k in METRICS))
    table = pd.DataFrame(rows)
    write_csv(table, out_csv)
    write_netcdf(trace_bands(traces, spec), out_nc)
    return table


def trace_bands(traces: dict, spec: dict) -> xr.Dataset:
    """Lower and upper pressure deltas (Pa) of the trace cases, on the nominal time grid.

    ``traces`` maps (depth, input, value, probe) to (time, pressure); the nominal run
    has input "nominal". Per input the largest positive and negative deltas over its
    values are taken at each time, then combined by RSS over the inputs.
    """
    out = xr.Dataset(attrs={"material": spec["material"],
                            "combination": "RSS over inputs of one-at-a-time deltas"})
    for depth in spec["trace_depths"]:
        for probe in spec["trace_probes"]:
            nominal = [v for (d, name, _, pr), v in traces.items()
                       if d == depth and pr == probe and name == "nominal"]
            if not nominal:
                raise KeyError(f"no nominal trace at L = {depth} mm, {probe}")
            t, p0 = nominal[0]
            by_input = {}
            for (d, name, _, pr), (tt, p) in traces.items():
                if d == depth and pr == probe and name != "nominal":
                    by_input.setdefault(name, []).append(np.interp(t, tt, p) - p0)
            ups = [np.maximum(np.max(v, axis=0), 0.0) for v in by_input.values()]
            downs = [np.minimum(np.min(v, axis=0), 0.0) for v in by_input.values()]
            key = f"L{depth:03d}_{probe}"
            out[f"time_{key}"] = (f"t_{key}", t)
            out[f"lower_{key}"] = (f"t_{key}", -np.sqrt(np.sum(np.square(downs), axis=0)))
            out[f"upper_{key}"] = (f"t_{key}", np.sqrt(np.sum(np.square(ups), axis=0)))
    return out


def deltas(table: pd.DataFrame) -> pd.DataFrame:
    """Delta of every metric of every OAT run from its case's nominal run.

    The slope's delta is relative (d slope / slope), the others absolute.
    """
    rows = []
    for (mat, depth), g in table.groupby(["material", "depth_mm"], sort=True):
        nom = g[g["input"] == "nominal"]
        if nom.empty:
            continue
        nom = nom.iloc[0]
        for _, r in g[g["input"] != "nominal"].iterrows():
            row = {"material": mat, "depth_mm": depth, "input": r["input"], "value": r["value"]}
            for m in METRICS:
                a, b = float(nom[m]), float(r[m])
                if m in RELATIVE:
                    row[f"d_{m}"] = b / a - 1.0 if (math.isfinite(a) and a) else math.nan
                else:
                    row[f"d_{m}"] = b - a
            rows.append(row)
    return pd.DataFrame(rows)


def bands(table: pd.DataFrame) -> pd.DataFrame:
    """Lower and upper delta of each metric per case (RSS of the OAT deltas)."""
    d = deltas(table)
    rows = []
    for (mat, depth), g in d.groupby(["material", "depth_mm"], sort=True):
        row = {"material": mat, "depth_mm": depth}
        for m in METRICS:
            per_input = []
            for _, gi in g.groupby("input"):
                v = gi[f"d_{m}"].to_numpy(float)
                v = v[np.isfinite(v)]
                per_input.append((v.max() if v.size else 0.0, v.min() if v.size else 0.0))
            hi = np.array([max(0.0, a) for a, _ in per_input])
            lo = np.array([min(0.0, b) for _, b in per_input])
            row[f"lower_{m}"] = -float(np.sqrt(np.sum(lo ** 2)))
            row[f"upper_{m}"] = float(np.sqrt(np.sum(hi ** 2)))
            row[f"relative_{m}"] = m in RELATIVE
        rows.append(row)
    return pd.DataFrame(rows)


def sensitivity_table(table: pd.DataFrame) -> pd.DataFrame:
    """For each metric and input: the typical and the largest |delta| over the cases, ranked.

    One-at-a-time: each input moved alone over its range. The rank follows the median
    over the cases (materials and depths) of each case's largest |delta| for that input:
    the linear part of T4 is found by a fit whose section can jump to another part of
    the trace when an input moves (a detection change, not a smooth sensitivity), and
    such a jump should not rank an input first. The largest |delta| and where it
    occurs are reported alongside.
    """
    d = deltas(table)
    rows = []
    for m in METRICS:
        for name, g in d.groupby("input"):
            per_case = (g.assign(a=g[f"d_{m}"].abs()).groupby(["material", "depth_mm"])["a"]
                        .max().dropna())
            if per_case.empty:
                continue
            (mat, depth) = per_case.idxmax()
            at = g[(g["material"] == mat) & (g["depth_mm"] == depth)]
            k = int(np.nanargmax(np.abs(at[f"d_{m}"].to_numpy(float))))
            rows.append({"metric": m, "input": name,
                         "median_abs_delta": float(per_case.median()),
                         "max_abs_delta": float(per_case.max()),
                         "delta_at_max": float(at[f"d_{m}"].iloc[k]), "relative": m in RELATIVE,
                         "at_material": mat, "at_depth_mm": float(depth),
                         "at_value": float(at["value"].iloc[k]), "n_cases": int(per_case.size)})
    out = pd.DataFrame(rows)
    if out.empty:
        return out
    out["rank"] = out.groupby("metric")["median_abs_delta"].rank(ascending=False, method="first")
    return out.sort_values(["metric", "rank"]).reset_index(drop=True)


def combine(case_csvs, out_bands, out_sensitivity, figure=None, note: str = ""):
    """Gather the per-material tables: the bands, the sensitivity ranking and its figure."""
    table = pd.concat([pd.read_csv(p) for p in case_csvs], ignore_index=True)
    b = bands(table)
    write_csv(b, out_bands)
    s = sensitivity_table(table)
    write_csv(s, out_sensitivity)
    if figure:
        # matplotlib only here: the rules import this module to build their specs
        from ..figures.model_studies import sensitivity_figure
        from ..figures.style import save_figure

        save_figure(sensitivity_figure(s, note=note), figure)
    top = s[s["rank"] == 1] if not s.empty else s
    for _, r in top.iterrows():
        print(f"{r['metric']}: dominated by {r['input']} (median |delta| "
              f"{r['median_abs_delta']:.3g}, largest {r['delta_at_max']:+.3g} at "
              f"{r['at_material']} L={r['at_depth_mm']:g} mm)")
    return b, s


def task(name: str, inputs: dict, outputs: dict, spec: dict) -> None:
    """Entry point of the workflow's scripts."""
    if name == "material":
        run_material(spec, outputs["csv"], outputs["nc"])
    elif name == "combine":
        combine(file_list(inputs["cases"]), outputs["bands"], outputs["sensitivity"],
                outputs.get("png"), note=spec.get("note", ""))
    else:
        raise ValueError(f"unknown task {name!r} of the uncertainty study")


# ------------------------------------------------------------------ workflow paths
BAND_FIGURES = (3, 5, 9, 10, 11, 12, 13)


def bands_path(root: str) -> str:
    """The bands table (:func:`bands`): an input of the figures of :data:`BAND_FIGURES`."""
    return f"{root}/studies/uncertainty_bands.csv"


def material_paths(root: str, material: str) -> dict:
    """The outputs of one material's runs (rule uncertainty_material): its metrics table
    and its trace bands (:func:`trace_bands`)."""
    return {"csv": f"{root}/studies/uncertainty/{material}.csv",
            "nc": f"{root}/studies/uncertainty/{material}_traces.nc"}


def band_inputs(cfg: dict, root: str, number: int) -> dict:
    """Extra inputs of figure ``number``: the bands table, and for figure 5 the trace bands."""
    if "uncertainty" not in cfg or number not in BAND_FIGURES:
        return {}
    out = {"bands": [bands_path(root)]}     # a list: the figure script lists every input
    if number == 5:
        mats = sorted({m for m, _ in study_config(cfg)["trace_cases"]})
        out["trace_bands"] = [material_paths(root, m)["nc"] for m in mats]
    return out


def targets(cfg: dict, root: str) -> list[str]:
    """Outputs of the uncertainty study of a variant."""
    return [bands_path(root), f"{root}/studies/sensitivity.csv",
            f"{root}/figures/sensitivity.png", f"{root}/figures/sensitivity.pdf"]
