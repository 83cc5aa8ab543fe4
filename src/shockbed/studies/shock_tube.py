"""The full shock tube against the short scene: where the test time ends.

The figures run a short scene: a gas column with the ideal post-shock state
flowing in from a transmissive end, so nothing ever ends the "test time".
The real tube (section 2: driver 0.8 m, channel 1.5 m) ends it: the
reflected shock meets the contact surface, and the rarefaction reflected
from the driver's end arrives.  This study runs both on one grid for a few
cases, with the diaphragm pressure ratio of the ideal shock-tube relation
for Ms = 1.3 (p4/p1 = 3.45; the real 0.55 MPa driver gave Ms = 1.3 only
through losses, the ideal relation would give Ms = 1.43 for it), and
reports the time at which the two part by more than ``threshold`` (0.5 %)
at G and at T4.

A departure is the first sample from which |p_tube - p_short| / p_short
stays above the threshold for ``sustain_us`` (a shock reaching a probe one
sample earlier in one run is not a departure).  The emergent test time at
G is the departure minus the time the reflected shock passes G (the
paper's "about 3 ms"); at T4 it is the departure itself (t = 0 when the
incident shock reaches the layer surface).

Claims R2, R3 and S2 read equilibrium levels within a window of the test
time; :func:`claim_windows` says, for each, whether the short scene agrees
with the tube over the whole window, and otherwise the window the full tube
leaves (the claims are then evaluated within it, where the short scene is
the tube to within the threshold).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import xarray as xr

from .. import gas
from ..constants import DEEP_DEPTH_MM, FIG03_DEPTH_MM, TEST_TIME_S
from ..io import load_netcdf, write_csv, write_netcdf
from ..metrics import reflection_metrics
from ..runs import scene_for
from ..scene import Scene
from ..simulate import simulate
from .rule_files import file_list

#: claim -> (probes, depth of its runs, window start: "t_R" at G or "0")
CLAIM_WINDOWS = {"R2": (("G",), float(FIG03_DEPTH_MM), "t_R"),
                 "R3": (("G",), float(DEEP_DEPTH_MM), "t_R"),
                 "S2": (("T3", "T4"), float(DEEP_DEPTH_MM), "0")}


def ideal_end_of_test_time(ms: float, depth_m: float, x_probe_m: float, channel_m: float = 1.5,
                           p1: float = 1.0e5, T1: float = 293.0) -> float:
    """The ideal wave diagram's estimate of when the test time ends at a probe above the layer.

    The reflected shock (rigid-wall speed) meets the contact surface (moving at u2 from
    the diaphragm); the wave it sends back travels through the gas at rest behind the
    reflected shock at its sound speed a5. Returns the time of arrival at ``x_probe_m``
    (m from the end-wall), t = 0 when the incident shock reaches the layer surface.
    An estimate: the layer's weaker reflection and the interaction's own wave speeds
    are left out.
    """
    w = ms * float(gas.sound_speed(T1))
    s2 = gas.normal_shock(ms, p1, T1)
    s5, w_r, _ = gas.reflected_shock(ms, p1, T1)
    t_wall = (channel_m - depth_m) / w                   # tube clock: diaphragm at t = 0
    t_meet = (channel_m - depth_m + w_r * t_wall) / (s2.u + w_r)
    x_meet = channel_m - s2.u * t_meet
    return t_meet + (x_meet - x_probe_m) / s5.a - t_wall


def study_config(cfg: dict) -> dict:
    """The ``shock_tube`` section of a variant config."""
    st = cfg["shock_tube"]
    for key in ("cases", "cells_per_mm", "t_end_ms", "threshold", "sustain_us", "geometry"):
        if key not in st:
            raise KeyError(f"shock_tube.{key} is missing")
    return st


def case_tag(material: str, depth) -> str:
    """``N2_L037``."""
    return f"{material}_L{int(depth):03d}"


def cases(cfg: dict) -> list[tuple[str, int]]:
    """(material, depth) of the study."""
    return [(str(m), int(d)) for m, d in study_config(cfg)["cases"]]


def scenes(cfg: dict, material: str, depth) -> dict:
    """The short and the full-tube scene of one case (dicts)."""
    st = study_config(cfg)
    grid = {"numerics.cells_per_mm": float(st["cells_per_mm"]),
            "output.t_end_ms": float(st["t_end_ms"])}
    geo = {f"geometry.{k}": v for k, v in st["geometry"].items()}
    return {"short": scene_for(cfg, material, float(depth), grid),
            "tube": scene_for(cfg, material, float(depth),
                              {**grid, "geometry.tube": "shock_tube", **geo})}


def check(cfg: dict) -> None:
    """Build every scene of the study once (a bad value fails before any job)."""
    st = study_config(cfg)
    if not 0 < float(st["threshold"]) < 0.1:
        raise ValueError("shock_tube.threshold must be in (0, 0.1)")
    for m, d in cases(cfg):
        scenes(cfg, m, d)


def departure(t, short, tube, threshold: float, sustain_s: float,
              start: float = -math.inf) -> float:
    """First time >= ``start`` from which |tube/short - 1| > threshold for ``sustain_s``.

    Returns NaN if the traces never part.
    """
    t = np.asarray(t, float)
    rel = np.abs(np.asarray(tube, float) / np.asarray(short, float) - 1.0)
    above = (rel > threshold) & (t >= start)
    n = max(1, int(round(sustain_s / float(t[1] - t[0]))))
    if above.size < n:
        return math.nan
    run = np.convolve(above.astype(int), np.ones(n, int), mode="valid")
    hit = np.flatnonzero(run == n)
    return float(t[hit[0]]) if hit.size else math.nan


def spec_case(cfg: dict, material: str, depth) -> dict:
    """Everything one study job needs."""
    st = study_config(cfg)
    return {"material": material, "depth_mm": int(depth), "scenes": scenes(cfg, material, depth),
            "threshold": float(st["threshold"]), "sustain_us": float(st["sustain_us"])}


def run_case(spec: dict, out_nc, progress=print) -> xr.Dataset:
    """Run the short scene and the full tube of one case; write both traces and the result."""
    short = simulate(Scene.from_dict(spec["scenes"]["short"]))
    tube = simulate(Scene.from_dict(spec["scenes"]["tube"]))
    t = short.time.values
    if not np.allclose(t, tube.time.values, atol=1e-12):
        raise ValueError("the short scene and the tube were sampled on different grids")
    t_r = float(reflection_metrics(short)["t_R"])
    probes = [str(p) for p in short.probe.values]
    out = xr.Dataset(
        {"pressure_short": (("probe", "time"), short.pressure.values),
         "pressure_tube": (("probe", "time"), tube.pressure.values)},
        coords={"probe": probes, "time": t})
    sustain = spec["sustain_us"] * 1e-6
    for p in probes:
        start = t_r if p == "G" else 0.0
        out.attrs[f"departure_{p}_s"] = departure(
            t, short.pressure.sel(probe=p).values, tube.pressure.sel(probe=p).values,
            spec["threshold"], sustain, start=start)
    out.attrs.update({
        "material": spec["material"], "depth_mm": float(spec["depth_mm"]), "t_R_s": t_r,
        "threshold": spec["threshold"], "sustain_us": spec["sustain_us"],
        "p1": float(short.attrs["p1"]), "p5": float(short.attrs["p5"]),
        "diaphragm_ratio": float(tube.attrs["diaphragm_ratio"]),
        "wall_short_s": float(short.attrs["wall_time_s"]),
        "wall_tube_s": float(tube.attrs["wall_time_s"]),
        "cells_short": int(short.attrs["cells"]), "cells_tube": int(tube.attrs["cells"]),
        "dx": float(short.attrs["dx"]),
    })
    write_netcdf(out, out_nc)
    if progress:
        progress(f"{spec['material']} L={spec['depth_mm']}: t_R {t_r * 1e3:.3f} ms, departure "
                 + ", ".join(f"{p} {out.attrs[f'departure_{p}_s'] * 1e3:.3f} ms" for p in probes))
    return out


def case_table(datasets) -> pd.DataFrame:
    """One row per case: departures at G and T4, t_R, the emergent test time at G."""
    rows = []
    for ds in datasets:
        a = ds.attrs
        row = {"material": a["material"], "depth_mm": a["depth_mm"], "t_R_s": a["t_R_s"],
               "diaphragm_ratio": a["diaphragm_ratio"], "dx_mm": a["dx"] * 1e3,
               "wall_short_s": a["wall_short_s"], "wall_tube_s": a["wall_tube_s"]}
        for p in ("G", "T3", "T4"):
            row[f"departure_{p}_s"] = a.get(f"departure_{p}_s", math.nan)
        row["test_time_G_s"] = row["departure_G_s"] - a["t_R_s"]
        row["test_time_T4_s"] = row["departure_T4_s"]
        rows.append(row)
    return pd.DataFrame(rows)


def claim_windows(table: pd.DataFrame, window: float = TEST_TIME_S) -> pd.DataFrame:
    """For claims R2, R3, S2: is the short scene the tube (within the threshold) over the window?

    The window of R2 and R3 runs from t_R to t_R + 3 ms at G, that of S2 from 0 to 3 ms at
    T3 and T4. The cases at the claim's depth (within 2 mm) decide, the earliest departure
    over them; a claim without a case at its depth gets no row (its 3 ms window stands,
    unchecked).

    Returns
    -------
    pandas.DataFrame
        claim, probe, depth used, window end, departure (earliest over the cases),
        short_enough, and ``test_time_s``: the window the claim is evaluated in
        (3 ms, or the shorter one the tube leaves).
    """
    rows = []
    for claim, (probes, depth, start) in CLAIM_WINDOWS.items():
        if table.empty:
            continue
        near = depth
        sub = table[np.abs(table["depth_mm"].to_numpy(float) - depth) <= 2.0]
        if sub.empty:
            continue
        for probe in probes:
            col = f"departure_{probe}_s"
            if col not in sub or sub[col].isna().all():
                dep = math.inf
                t0 = 0.0
            else:
                k = int(np.nanargmin(sub[col].to_numpy(float)))
                dep = float(sub[col].iloc[k])
                t0 = float(sub["t_R_s"].iloc[k]) if start == "t_R" else 0.0
            end = t0 + window
            rows.append({"claim": claim, "probe": probe, "depth_mm": near,
                         "window_start_s": t0, "window_end_s": end, "departure_s": dep,
                         "short_enough": bool(dep >= end),
                         "test_time_s": float(min(window, dep - t0))})
    return pd.DataFrame(rows)


def combine(case_files, out_csv, out_claims, figure=None, note: str = "") -> pd.DataFrame:
    """Tables (cases, claim windows) and the figure of the study."""
    dss = [load_netcdf(p) for p in case_files]
    table = case_table(dss)
    write_csv(table, out_csv)
    windows = claim_windows(table)
    write_csv(windows, out_claims)
    if figure:
        # matplotlib only here: the rules import this module to build their specs
        from ..figures.model_studies import shock_tube_figure
        from ..figures.style import save_figure

        save_figure(shock_tube_figure(dss, table, note=note), figure)
    print(table.to_string())
    print(windows.to_string())
    return table


def task(name: str, inputs: dict, outputs: dict, spec: dict) -> None:
    """Entry point of the workflow's scripts."""
    if name == "case":
        run_case(spec, outputs["nc"])
    elif name == "combine":
        combine(file_list(inputs["cases"]), outputs["csv"], outputs["claims"], outputs.get("png"),
                note=spec.get("note", ""))
    else:
        raise ValueError(f"unknown task {name!r} of the shock-tube study")


# ------------------------------------------------------------------ workflow paths
def case_path(root: str, material: str, depth) -> str:
    """The file of one case (rule shock_tube_case): both traces and the departures."""
    return f"{root}/studies/shock_tube/{case_tag(material, depth)}.nc"


def claims_path(root: str) -> str:
    """Table of :func:`claim_windows` (an input of the claims ledger)."""
    return f"{root}/studies/shock_tube_claims.csv"


def targets(cfg: dict, root: str) -> list[str]:
    """Outputs of the shock-tube study of a variant."""
    return [f"{root}/studies/shock_tube.csv", claims_path(root),
            f"{root}/figures/shock_tube.png", f"{root}/figures/shock_tube.pdf"]
