"""Claims ledger: each checkable statement of the paper faced with the simulations.

One small function per claim of ``shared/notes/claims.md`` (ids T1 ... X1, also listed
with their tests in ``data/claims.csv``). Each takes the metrics table of
:func:`shockbed.metrics.metrics_table` (``runs``) and, when it needs them, the Table 1
rows, the Datasets or digitised points, and returns one ledger row::

    {"id", "statement", "simulated", "test", "outcome", "notes"}

The outcome is one of :data:`OUTCOMES`. The thresholds are fixed here, before any result
is seen, and a claim that fails is reported as such: nothing is tuned to make it pass.

Which runs count
    Claims about the paper's experiments use the *production* runs. When ``runs`` has a
    ``study`` column, production rows are those with ``study`` empty or ``"production"``;
    ``study == "f_sweep"`` rows add the permeability sweep of claim R1 and ``study ==
    "porosity"`` rows are the +-10 % porosity runs of claim M1; ``study ==
    "deformable"`` rows are the deformable-skeleton level, read by claims C1-C4 and X1
    only (:func:`compaction_claims`, against the production rows). Without a ``study``
    column, the nominal porosity of a material is its most frequent value over all its
    runs (ties: the one nearest the median); each (material, depth) group contributes
    the row nearest that value and the other rows of the group are read as porosity
    perturbations. Add a ``study`` column to avoid relying on this.

Digitised points
    :func:`load_digitised` reads the files documented in ``data/digitised/README.md``;
    :func:`score_digitised` compares them with a computed curve with the tolerance
    max(digitisation error, 5 % -- the paper's pressure uncertainty).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "OUTCOMES",
    "CLAIMS",
    "DigitisedSet",
    "production_runs",
    "check_T1", "check_T2", "check_G1", "check_G2", "check_R1", "check_R2",
    "check_R3", "check_S1", "check_S2", "check_S2a", "check_S2t", "check_E1", "check_E2",
    "check_M1", "check_M2", "check_X1",
    "check_C1", "check_C2", "check_C3", "check_C4", "compaction_claims",
    "evaluate_claims",
    "apply_test_windows",
    "write_ledger",
    "load_digitised",
    "score_digitised",
]

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
NOT_TESTABLE = "not testable with this model"
NEEDS_DIGITISED = "needs digitised data"
#: the input a check needs is absent (e.g. no run at L = 138 mm); not a verdict
MISSING = "not evaluated (missing input)"
OUTCOMES = (REPRODUCED, NOT_REPRODUCED, NOT_TESTABLE, NEEDS_DIGITISED, MISSING)

#: id -> (section, paraphrased statement); the same text as data/claims.csv
CLAIMS: dict[str, tuple[str, str]] = {
    "T1": ("2 (Table 1)", "Porosity is computed from the particle and bulk densities as "
           "1 - rho_c/rho_p and the permeability f from the Carman-Kozeny relation [1]."),
    "T2": ("4.3", "The particle response time rho_p d^2/(18 mu) is about 50 s for N1, "
           "26 s for N3 and at most 8.5 s for N2, N4 and N5."),
    "G1": ("4.1", "Above the layer (probe G) the trace shows the incident-shock jump, then "
           "the jump of the shock reflected from the layer, then a gradual rise towards the "
           "rigid-wall reflected pressure P6."),
    "G2": ("4.1", "The lower the permeability or the deeper the layer, the smoother the "
           "pressure profile behind the reflected shock (N2 at L = 22 mm vs 84 mm)."),
    "R1": ("4.1", "The reflection coefficient C_R = (P_R - P2)/(P6 - P2) is below one and "
           "decreases as the layer permeability f increases (L = 37 +- 2 mm)."),
    "R2": ("4.1", "At L = 37 mm the maximum quasi-steady pressure P_e at G equals P6 within "
           "+-3 % (C_E between 0.97 and 1.03)."),
    "R3": ("4.1", "For deeper layers the pressure at G does not reach P6 within the ~3 ms "
           "test time."),
    "S1": ("4.2", "At L = 138 mm the side-wall traces T1-T3 inside the layer are smooth, "
           "like a spreading compression fan, without sharp fronts."),
    "S2": ("4.2", "Within the test time the gas inside N2 reaches about 2.3 bar while inside "
           "a long N4 sample it reaches only about half of that; the computations show "
           "about the same."),
    "S2a": ("4.2", "Within the test time the gas inside N2 reaches about 2.3 bar (read as "
            "absolute pressure) while inside a long N4 sample it reaches only about half of "
            "that."),
    "S2t": ("4.2", "Within the test time the gas inside a long N4 sample stays well below "
            "the level reached inside N2 (the tendency of S2, whatever the reading of the "
            "level)."),
    "E1": ("4.3", "The duration of the almost linear part of the end-wall signal T4 grows "
           "strongly with L; for short layers it is shorter than the 3 ms test time."),
    "E2": ("4.3", "Beyond a layer depth L* computed and measured end-wall pressure rates of "
           "the linear part agree (filtration dominates); for shallower layers they differ "
           "(piston effect of the compaction wave)."),
    "M1": ("3.2", "The model is insensitive to changes of the porosity of up to 10 %."),
    "M2": ("4; 5", "No adjustable parameters are used: the model parameters are the same "
           "for all materials and depths."),
    "X1": ("4.2", "The measured T4 signal shows a sharp rise more than twice the "
           "simultaneous T3 pressure; the filtration model does not reproduce it, and it is "
           "attributed to the compaction wave."),
    "C1": ("4.3", "In N2 the compaction wave lags the transmitted wave: it reaches the "
           "end-wall after the transmitted wave's reflection there (the inertia of the "
           "layer); in N4 the two travel at nearly the same speed and arrive almost "
           "together."),
    "C2": ("4.3; 5", "The linear filtration part of the end-wall signal T4 begins after the "
           "maximum of the end-wall stress T5."),
    "C3": ("4.3; 5", "Below a depth L* the piston effect of the compaction wave makes the "
           "end-wall pressure rate differ from the filtration model's; beyond L* the two "
           "agree."),
    "C4": ("4.3", "After the stress maximum, T5 and T4 settle to the same equilibrium "
           "pressure, about P5 (N2, near location A)."),
}

# thresholds, fixed before any result is seen
DEPTH_R = 37.0            # mm, figure 3 (L = 37 +- 2 mm)
DEPTH_DEEP = 138.0        # mm, figures 4-5
DEPTH_TOL = 2.0           # mm
C_E_BAND = (0.97, 1.03)   # R2
LOW_F_MM2 = 5e-4          # R3: "low permeability" = N4, N5 (f < 5e-4 mm2)
S1_MIN_RISE_S = 2e-5      # S1: 10 samples at the paper's 500 kHz
S2_N2_TOL = 0.10          # S2: N2 within 10 % of p5 - p1
S2_RATIO = (0.35, 0.65)   # S2: N4/N2
S2_ABSOLUTE_PA = 2.3e5    # S2a: the text's 2.3 bar read as absolute
TEST_TIME_S = 3e-3
M1_TOL = {"C_R": 0.05, "C_E": 0.05, "slope_Pa_s": 0.05}   # abs, rel, rel
M1_EPS_REL = (0.05, 0.15)  # a porosity perturbation of "about 10 %"
MU_TAU = 1.71e-5          # Pa s, [13] at 273 K, used by the paper for tau_p
EPS_TOL_T1, F_TOL_T1, TAU_TOL_T2 = 0.01, 0.15, 0.05
TAU_QUOTED = {"N1": 50.0, "N3": 26.0}
TAU_MAX_QUOTED = (("N2", "N4", "N5"), 8.5)
PRESSURE_UNCERTAINTY = 0.05   # the paper's stated 5 %
# compaction claims (deformable-skeleton level), fixed with their tests in claims.md
C1_MIN_DELAY_S = 1e-4     # C1: N2's delay > 0.1 ms ...
C1_FACTOR = 2.0           # ... and more than twice N4's
C3_SLOPE_TOL = 0.05       # C3: T4 slopes "agree" within 5 %
DEPTH_C4 = 37.0           # C4: N2 at L = 37 mm ("near location A")
C4_TOL = 0.03             # C4: within 3 %
X1_RATIO = 2.0            # X1: T4/T3 overpressure "more than twice"
T3_MM = 18.0              # X1: T3 is 18 mm above the end-wall (the paper): in the layer below
THIN_MM = 10.0 + DEPTH_TOL    # G1: layers this thin, where the end-wall echo reaches G merged
#: what the x-t field of N1 and N2 at L = 10 mm shows (tests/test_claims.py, the thin-layer
#: test; the numbers: /work/notes/metric.md)
THIN_LAYER_NOTE = ("C_R >= 1 at L = 10 mm is not the layer's reflection alone: in the x-t "
                   "field the end-wall echo leaves the layer right behind the reflected "
                   "shock and overtakes it 65-120 mm above the surface, below G; just above "
                   "the surface the first jump is 0.64-0.68 of P6 - P2, at G above 1")


# ------------------------------------------------------------------ row helpers
def _row(cid: str, simulated: str, test: str, outcome: str, notes: str = "",
         headline: str = "") -> dict:
    """One ledger row; ``headline`` (the number behind the verdict, in a few words) is
    kept by the compaction study's table, not by the ledger files."""
    if outcome not in OUTCOMES:
        raise ValueError(f"unknown outcome {outcome!r}")
    row = {"id": cid, "statement": CLAIMS[cid][1], "simulated": simulated, "test": test,
           "outcome": outcome, "notes": notes}
    if headline:
        row["headline"] = headline
    return row


def _fmt(v: float, spec: str = ".3g") -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return str(v)
    return "nan" if not math.isfinite(v) else format(v, spec)


def _need(runs: pd.DataFrame | None, cols: Iterable[str]) -> list[str]:
    if runs is None:
        return list(cols)
    return [c for c in cols if c not in runs.columns]


_RUNS_DOC = """

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table.

    Returns
    -------
    dict
        Ledger row.
    """


def _appends_doc(doc: str):
    """Decorator factory: append the shared Parameters and Returns ``doc`` of a family of
    checks to each check's own docstring."""
    def decorate(fn):
        fn.__doc__ = fn.__doc__.rstrip() + doc
        return fn
    return decorate


#: checks that read the metrics table only
_runs_check = _appends_doc(_RUNS_DOC)


def _missing_row(cid: str, test: str, what: str) -> dict:
    return _row(cid, "", test, MISSING, what)


def _lacking(cid: str, test: str, runs: pd.DataFrame | None, cols) -> dict | None:
    """The "missing input" row of a claim whose metrics table lacks ``cols``, else None."""
    absent = _need(runs, cols)
    return _missing_row(cid, test, f"missing columns {absent}") if absent else None


def _study(runs: pd.DataFrame) -> pd.Series:
    return runs["study"].fillna("").astype(str).str.strip().str.lower()


def production_runs(runs: pd.DataFrame) -> pd.DataFrame:
    """Rows that stand for the paper's configurations (see the module notes).

    Parameters
    ----------
    runs : pandas.DataFrame
        The metrics table.

    Returns
    -------
    pandas.DataFrame
        The production subset (a copy).
    """
    if runs is None or runs.empty:
        return pd.DataFrame(columns=[] if runs is None else runs.columns)
    if "study" in runs.columns:
        return runs[_study(runs).isin(["", "production"])].copy()
    if not {"material", "depth_mm", "eps"} <= set(runs.columns):
        return runs.copy()
    keep = []
    for _, gm in runs.groupby("material", sort=False):
        e_all = gm["eps"].to_numpy(dtype=float).round(9)
        vals, counts = np.unique(e_all, return_counts=True)
        tied = vals[counts == counts.max()]
        nominal = tied[np.argmin(np.abs(tied - np.median(e_all)))]
        for _, g in gm.groupby("depth_mm", sort=False):
            e = g["eps"].to_numpy(dtype=float)
            keep.append(g.index[int(np.argmin(np.abs(e - nominal)))])
    return runs.loc[sorted(keep)].copy()


def _at_depth(runs: pd.DataFrame, depth: float) -> pd.DataFrame:
    return runs[np.abs(runs["depth_mm"].astype(float) - depth) <= DEPTH_TOL]


def _with_values(runs: pd.DataFrame, cols) -> tuple[pd.DataFrame, int]:
    """Rows with every column of ``cols`` present, and how many were left out.

    A run computed at a cheaper model level carries only the metrics the model-hierarchy
    study validated for it; the others are blank, and a claim does not count them.
    """
    keep = runs[list(cols)].notna().all(axis=1)
    return runs[keep], int((~keep).sum())


def _true(values: pd.Series) -> pd.Series:
    """Booleans of a column that may have come back from a CSV as text."""
    return values.map(lambda v: v is True or str(v).strip().lower() in ("true", "1", "1.0"))


def _strictly(values: np.ndarray, increasing: bool) -> bool:
    d = np.diff(np.asarray(values, dtype=float))
    return bool(np.all(d > 0) if increasing else np.all(d < 0))


# ------------------------------------------------- the test time of the full tube
def _windowed(r: pd.DataFrame, col: str, claim: str) -> tuple[pd.Series, str]:
    """Values of ``col`` within the claim's test-time window, and a note saying which.

    :func:`apply_test_windows` adds ``{col}_tw`` (the value within the window the full
    shock tube leaves) and ``tw_note_{claim}``; without them the 3 ms window holds.
    """
    if f"{col}_tw" in r and r[f"{col}_tw"].notna().all() and len(r):
        note = str(r[f"tw_note_{claim}"].iloc[0]) if f"tw_note_{claim}" in r else ""
        return r[f"{col}_tw"].astype(float), note
    return r[col].astype(float), ""


def apply_test_windows(runs: pd.DataFrame, windows: pd.DataFrame, datasets, levels=None):
    """Recompute the levels of claims R2, R3, S2 within the test time of the full tube.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table.
    windows : pandas.DataFrame
        :func:`shockbed.studies.shock_tube.claim_windows`: per claim and probe the
        window end, the departure of the short scene from the tube, ``short_enough``
        and ``test_time_s`` (the window the tube leaves, at most 3 ms).
    datasets : sequence of xarray.Dataset
        The production runs (the rows' traces).
    levels : sequence of str, optional
        Their model levels; only full-model runs are recomputed.

    Returns
    -------
    pandas.DataFrame
        ``runs`` with ``C_E_tw`` (rows at 37 and 138 mm), ``dp_T3_max_Pa_tw``,
        ``dp_T4_max_Pa_tw`` (rows at 138 mm) and the notes ``tw_note_R2``,
        ``tw_note_R3``, ``tw_note_dp_T3``/``T4`` (the S2 window) added. Within the
        window the short scene equals the tube to the study's threshold, so these
        are the full tube's values to that accuracy.
    """
    from .metrics import max_overpressure, reflection_metrics

    out = runs.copy()
    if windows is None or windows.empty or out.empty:
        return out
    levels = list(levels) if levels is not None else ["full"] * len(list(datasets))
    by_key = {(ds.attrs["material"], float(ds.attrs["depth_mm"])): ds
              for ds, lv in zip(datasets, levels) if lv == "full"}
    prod = _study(out).isin(["", "production"]) if "study" in out else pd.Series(True, out.index)

    def note(row):
        dep = float(row["departure_s"])
        if bool(row["short_enough"]):
            return (f"full shock tube: the short scene agrees with it (0.5 %) over the whole "
                    f"window at {row['probe']} (they part at {dep * 1e3:.2f} ms, window ends "
                    f"{float(row['window_end_s']) * 1e3:.2f} ms)")
        return (f"full shock tube: it parts from the short scene at {dep * 1e3:.2f} ms at "
                f"{row['probe']}, before the window ends ({float(row['window_end_s']) * 1e3:.2f}"
                f" ms): evaluated within the {float(row['test_time_s']) * 1e3:.2f} ms the tube "
                "leaves, where the short scene is the tube to 0.5 %")

    for claim, depth in (("R2", DEPTH_R), ("R3", DEPTH_DEEP)):
        w = windows[(windows["claim"] == claim) & (windows["probe"] == "G")]
        if w.empty:
            continue
        w = w.iloc[0]
        rows = out.index[prod & (np.abs(out["depth_mm"].astype(float) - depth) <= DEPTH_TOL)]
        for i in rows:
            ds = by_key.get((out.at[i, "material"], float(out.at[i, "depth_mm"])))
            if ds is not None:
                out.loc[i, "C_E_tw"] = reflection_metrics(ds, float(w["test_time_s"]))["C_E"]
        out[f"tw_note_{claim}"] = note(w)
    w = windows[windows["claim"] == "S2"]
    rows = out.index[prod & (np.abs(out["depth_mm"].astype(float) - DEPTH_DEEP) <= DEPTH_TOL)]
    for _, wr in w.iterrows():
        col = f"dp_{wr['probe']}_max_Pa"
        for i in rows:
            ds = by_key.get((out.at[i, "material"], float(out.at[i, "depth_mm"])))
            if ds is not None:
                out.loc[i, f"{col}_tw"] = max_overpressure(ds, wr["probe"],
                                                           float(wr["test_time_s"]))
        out[f"tw_note_{wr['probe']}"] = note(wr)
    return out


# ------------------------------------------------------------- Table 1 claims
def _materials_frame(materials) -> pd.DataFrame:
    if materials is None:
        return None
    if isinstance(materials, (str, os.PathLike)):
        return pd.read_csv(materials)
    if isinstance(materials, pd.DataFrame):
        return materials.copy()
    return pd.DataFrame(list(materials))


def check_T1(materials=None) -> dict:
    """T1: porosity and Carman-Kozeny permeability recomputed from Table 1.

    Parameters
    ----------
    materials : DataFrame, list of dict or path, optional
        Table 1 rows with ``id, d_mm, rho_p_g_cm3, rho_c_g_cm3, eps_printed,
        f_mm2_printed`` (data/table1.csv). Columns ``eps_recomputed`` and
        ``f_recomputed_mm2``, when present, are used instead of recomputing.

    Returns
    -------
    dict
        Ledger row.
    """
    test = (f"|1 - rho_c/rho_p - eps_printed| <= {EPS_TOL_T1} and "
            f"|f_CK(d, eps_printed)/f_printed - 1| <= {F_TOL_T1:.0%} for every material")
    m = _materials_frame(materials)
    if m is None or m.empty:
        return _missing_row("T1", test, "Table 1 rows not supplied")
    eps = (m["eps_recomputed"] if "eps_recomputed" in m
           else 1.0 - m["rho_c_g_cm3"] / m["rho_p_g_cm3"]).astype(float)
    if "f_recomputed_mm2" in m:
        f = m["f_recomputed_mm2"].astype(float)
    else:
        e = m["eps_printed"].astype(float)
        f = m["d_mm"].astype(float) ** 2 / 180.0 * e ** 3 / (1.0 - e) ** 2
    de = eps - m["eps_printed"].astype(float)
    rf = f / m["f_mm2_printed"].astype(float) - 1.0
    ok = bool((de.abs() <= EPS_TOL_T1).all() and (rf.abs() <= F_TOL_T1).all())
    sim = "; ".join(f"{i}: eps {e:.3f} ({d:+.3f}), f {ff:.3g} mm2 ({r:+.0%})"
                    for i, e, d, ff, r in zip(m["id"], eps, de, f, rf))
    return _row("T1", sim, test, REPRODUCED if ok else NOT_REPRODUCED)


def check_T2(materials=None) -> dict:
    """T2: particle response times tau_p = rho_p d^2/(18 mu), mu = 1.71e-5 Pa s.

    Parameters
    ----------
    materials : DataFrame, list of dict or path, optional
        Table 1 rows (``id, d_mm, rho_p_g_cm3``; or a ``tau_p_s`` column).

    Returns
    -------
    dict
        Ledger row.
    """
    test = (f"within {TAU_TOL_T2:.0%} of 50 s (N1) and 26 s (N3); max over N2, N4, N5 "
            f"within {TAU_TOL_T2:.0%} of 8.5 s")
    m = _materials_frame(materials)
    if m is None or m.empty:
        return _missing_row("T2", test, "Table 1 rows not supplied")
    if "tau_p_s" in m:
        tau = m["tau_p_s"].astype(float)
    else:
        tau = (m["rho_p_g_cm3"].astype(float) * 1e3 * (m["d_mm"].astype(float) * 1e-3) ** 2
               / (18.0 * MU_TAU))
    tau = dict(zip(m["id"].astype(str), tau))
    ids, quoted_max = TAU_MAX_QUOTED
    if not (set(TAU_QUOTED) | set(ids)) <= set(tau):
        return _missing_row("T2", test, "Table 1 rows for N1-N5 not all supplied")
    ok = all(abs(tau[k] / v - 1.0) <= TAU_TOL_T2 for k, v in TAU_QUOTED.items())
    tmax = max(tau[k] for k in ids)
    ok = ok and abs(tmax / quoted_max - 1.0) <= TAU_TOL_T2
    sim = "; ".join(f"{k}: {v:.3g} s" for k, v in tau.items())
    return _row("T2", sim, test, REPRODUCED if ok else NOT_REPRODUCED,
                f"max(N2, N4, N5) = {tmax:.3g} s")


# ------------------------------------------------------------------ G trace
def check_G1(runs: pd.DataFrame) -> dict:
    """G1: P_R < P6, then a rise (P_e > P_R) without a fall of more than 2 % of P6 - P2.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table (columns P_R, P_e, P6, max_drop_frac, reflection_found).

    Returns
    -------
    dict
        Ledger row.
    """
    test = ("every production run: reflected jump detected, P_R < P6, P_e > P_R, and the "
            "0.1-ms moving average behind the jump never falls more than 2 % of (P6 - P2) "
            "below its running maximum")
    cols = ["material", "depth_mm", "P_R", "P_e", "P6", "max_drop_frac", "reflection_found"]
    if (lacking := _lacking("G1", test, runs, cols)) is not None:
        return lacking
    r, left_out = _with_values(production_runs(runs), cols[2:])
    if r.empty:
        return _missing_row("G1", test, "no runs")
    found = _true(r["reflection_found"])
    ok = (found & (r["P_R"] < r["P6"]) & (r["P_e"] > r["P_R"])
          & (r["max_drop_frac"] <= 0.02))
    bad = r[~ok]
    sim = f"{int(ok.sum())}/{len(r)} runs satisfy it"
    notes = "; ".join(f"{m} L={d:g}: P_R/P6={_fmt(a / c)}, P_e/P6={_fmt(b / c)}, "
                      f"drop={_fmt(x)}" for m, d, a, b, c, x in
                      zip(bad["material"], bad["depth_mm"], bad["P_R"], bad["P_e"],
                          bad["P6"], bad["max_drop_frac"]))
    extra = (f"{left_out} runs at a model level not validated for the G trace not counted"
             if left_out else "")
    thin = bad[(bad["P_R"] >= bad["P6"]) & (bad["depth_mm"].astype(float) <= THIN_MM)]
    notes = "; ".join(x for x in (("failing: " + notes) if notes else "", extra,
                                  THIN_LAYER_NOTE if len(thin) else "") if x)
    return _row("G1", sim, test, REPRODUCED if bool(ok.all()) else NOT_REPRODUCED, notes)


@_runs_check
def check_G2(runs: pd.DataFrame) -> dict:
    """G2: smoothness behind the reflected shock orders with depth and permeability.

    The smoothness measure is ``max_rate_after_R_Pa_s`` (max slope of the 0.1-ms moving
    average at G behind the reflected jump; smaller = smoother). ``rise_time_s`` is
    reported alongside but does not decide.
    """
    test = ("max_rate_after_R strictly decreases with L for every material with >= 2 "
            "depths, and strictly increases with f at every depth with >= 2 materials")
    cols = ["material", "depth_mm", "f_mm2", "max_rate_after_R_Pa_s", "rise_time_s"]
    if (lacking := _lacking("G2", test, runs, cols)) is not None:
        return lacking
    r = production_runs(runs).dropna(subset=["max_rate_after_R_Pa_s"])
    parts, verdicts = [], []
    for mat, g in r.groupby("material"):
        if len(g) >= 2:
            g = g.sort_values("depth_mm")
            ok = _strictly(g["max_rate_after_R_Pa_s"], increasing=False)
            verdicts.append(ok)
            parts.append(f"{mat} vs L: " + ", ".join(
                f"{d:g} mm {_fmt(v)} Pa/s" for d, v in
                zip(g["depth_mm"], g["max_rate_after_R_Pa_s"])) + ("" if ok else " (FAILS)"))
    for dep, g in r.groupby("depth_mm"):
        if len(g) >= 2:
            g = g.sort_values("f_mm2")
            ok = _strictly(g["max_rate_after_R_Pa_s"], increasing=True)
            verdicts.append(ok)
            parts.append(f"L={dep:g} vs f: " + ", ".join(
                f"{m} {_fmt(v)}" for m, v in zip(g["material"], g["max_rate_after_R_Pa_s"]))
                + ("" if ok else " (FAILS)"))
    if not verdicts:
        return _missing_row("G2", test, "no material with 2 depths and no depth with 2 materials")
    # G sits at a fixed (assumed) height, so its distance to the layer surface shrinks
    # as L grows: part of any depth trend at G is geometry
    notes = "G position is an assumption; its distance to the surface decreases with L"
    n2 = r[(r["material"] == "N2") & r["depth_mm"].isin([22.0, 84.0])]
    if len(n2) == 2:
        n2 = n2.sort_values("depth_mm")
        notes += ("; N2 22 vs 84 mm: rise time "
                  + " vs ".join(_fmt(v) for v in n2["rise_time_s"]) + " s")
    return _row("G2", "; ".join(parts), test,
                REPRODUCED if all(verdicts) else NOT_REPRODUCED, notes)


@_runs_check
def check_R1(runs: pd.DataFrame) -> dict:
    """R1: C_R < 1 and C_R decreasing in f at L = 37 +- 2 mm (and along an f sweep).
    """
    test = ("at L = 37 +- 2 mm: C_R < 1 for every material and C_R strictly decreasing "
            "with f across materials (and across the f-sweep runs, if any)")
    cols = ["material", "depth_mm", "f_mm2", "C_R"]
    if (lacking := _lacking("R1", test, runs, cols)) is not None:
        return lacking
    r = _at_depth(production_runs(runs), DEPTH_R).sort_values("f_mm2")
    if len(r) < 2:
        return _missing_row("R1", test, "fewer than 2 materials at L = 37 +- 2 mm")
    ok = bool((r["C_R"] < 1).all()) and _strictly(r["C_R"], increasing=False)
    sim = ", ".join(f"{m} (f={f:.3g}) {_fmt(c)}" for m, f, c in
                    zip(r["material"], r["f_mm2"], r["C_R"]))
    notes = ""
    if "study" in runs.columns:
        sw = _at_depth(runs[_study(runs) == "f_sweep"], DEPTH_R).sort_values("f_mm2")
        if len(sw) >= 2:
            ok_sw = _strictly(sw["C_R"], increasing=False) and bool((sw["C_R"] < 1).all())
            ok = ok and ok_sw
            notes = "f sweep: " + ", ".join(f"f={f:.3g} {_fmt(c)}"
                                            for f, c in zip(sw["f_mm2"], sw["C_R"]))
    return _row("R1", sim, test, REPRODUCED if ok else NOT_REPRODUCED, notes)


@_runs_check
def check_R2(runs: pd.DataFrame) -> dict:
    """R2: 0.97 <= C_E <= 1.03 at L = 37 +- 2 mm within 3 ms after the reflection.
    """
    test = (f"{C_E_BAND[0]} <= C_E <= {C_E_BAND[1]} for every material at L = 37 +- 2 mm "
            "(P_e within 3 ms after the reflected jump)")
    cols = ["material", "depth_mm", "C_E"]
    if (lacking := _lacking("R2", test, runs, cols)) is not None:
        return lacking
    r, left_out = _with_values(_at_depth(production_runs(runs), DEPTH_R), ["C_E"])
    if r.empty:
        return _missing_row("R2", test, "no run at L = 37 +- 2 mm")
    ce, window_note = _windowed(r, "C_E", "R2")
    ok = bool(((ce >= C_E_BAND[0]) & (ce <= C_E_BAND[1])).all())
    notes = [window_note] if window_note else []
    if "test_time_complete" in r and not _true(r["test_time_complete"]).all():
        notes.append("some traces end before t_R + 3 ms")
    if left_out:
        notes.append(f"{left_out} runs without a validated C_E not counted")
    sim = ", ".join(f"{m} {_fmt(c, '.4f')}" for m, c in zip(r["material"], ce))
    return _row("R2", sim, test, REPRODUCED if ok else NOT_REPRODUCED, "; ".join(notes))


@_runs_check
def check_R3(runs: pd.DataFrame) -> dict:
    """R3: C_E < 0.97 at L = 138 mm for the low-permeability materials (f < 5e-4 mm2).
    """
    test = (f"C_E < {C_E_BAND[0]} at L = 138 +- 2 mm for every material with "
            f"f < {LOW_F_MM2:g} mm2 (N4, N5); other materials reported")
    cols = ["material", "depth_mm", "f_mm2", "C_E"]
    if (lacking := _lacking("R3", test, runs, cols)) is not None:
        return lacking
    r, _ = _with_values(_at_depth(production_runs(runs), DEPTH_DEEP), ["C_E"])
    ce, window_note = _windowed(r, "C_E", "R3")
    low = r["f_mm2"] < LOW_F_MM2
    if not low.any():
        return _missing_row("R3", test, "no low-permeability run at L = 138 +- 2 mm")
    ok = bool((ce[low] < C_E_BAND[0]).all())
    sim = ", ".join(f"{m} {_fmt(c, '.4f')}" for m, c in zip(r["material"], ce))
    return _row("R3", sim, test, REPRODUCED if ok else NOT_REPRODUCED, window_note)


# ---------------------------------------------------------- inside the layer
@_runs_check
def check_S1(runs: pd.DataFrame) -> dict:
    """S1: no sharp front in T1-T3 at L = 138 mm.

    Sharpness is ``min_rise_time_T123_s``: the shortest time in which one of T1-T3 gains
    10 % of its total rise (:func:`shockbed.metrics.min_rise_time`).
    """
    test = (f"min over T1-T3 of the 10 %-rise time >= {S1_MIN_RISE_S * 1e6:g} us for every "
            "material at L = 138 +- 2 mm (20 us = 10 samples at 500 kHz)")
    cols = ["material", "depth_mm", "min_rise_time_T123_s"]
    if (lacking := _lacking("S1", test, runs, cols)) is not None:
        return lacking
    r = _at_depth(production_runs(runs), DEPTH_DEEP).dropna(subset=["min_rise_time_T123_s"])
    if r.empty:
        return _missing_row("S1", test, "no run with T1-T3 at L = 138 +- 2 mm")
    ok = bool((r["min_rise_time_T123_s"] >= S1_MIN_RISE_S).all())
    sim = ", ".join(f"{m} {_fmt(v * 1e6)} us" for m, v in
                    zip(r["material"], r["min_rise_time_T123_s"]))
    return _row("S1", sim, test, REPRODUCED if ok else NOT_REPRODUCED,
                "also depends on the grid: a captured shock is as sharp as the mesh allows")


def _s2_levels(runs: pd.DataFrame, cid: str, test: str):
    """The in-layer levels of claim S2 at L = 138 mm, or a ledger row saying what is missing.

    Returns ``(levels, p1, p5 - p1, notes)`` with ``levels[probe] = (N2, N4)``, the max
    0.1-ms mean overpressures at T3 and T4 within the test-time window (the full tube's
    window when :func:`apply_test_windows` has added it).
    """
    cols = ["material", "depth_mm", "dp_T3_max_Pa", "dp_T4_max_Pa", "p5", "p1"]
    if _need(runs, cols):
        return _missing_row(cid, test, f"missing columns {_need(runs, cols)}")
    r = _at_depth(production_runs(runs), DEPTH_DEEP).set_index("material")
    if not {"N2", "N4"} <= set(r.index):
        return _missing_row(cid, test, "N2 and N4 runs at L = 138 +- 2 mm needed")
    n2, n4 = r.loc["N2"], r.loc["N4"]
    levels, window_notes = {}, []
    for c in ("dp_T3_max_Pa", "dp_T4_max_Pa"):
        a, b = float(n2[c]), float(n4[c])
        if f"{c}_tw" in r and pd.notna(n2.get(f"{c}_tw")) and pd.notna(n4.get(f"{c}_tw")):
            a, b = float(n2[f"{c}_tw"]), float(n4[f"{c}_tw"])
            window_notes.append(str(n2.get(f"tw_note_{c[3:5]}", "")))
        levels[c[3:5]] = (a, b)
    notes = [n for n in dict.fromkeys(window_notes) if n]
    return levels, float(n2["p1"]), float(n2["p5"] - n2["p1"]), notes


def _s2_row(cid: str, test: str, runs: pd.DataFrame, verdict, reading: str) -> dict:
    """One reading of S2: ``verdict(n2, n4, p1, ref) -> (ok, text)`` per probe."""
    got = _s2_levels(runs, cid, test)
    if isinstance(got, dict):
        return got
    levels, p1, ref, notes = got
    ok, parts = True, []
    for probe, (a, b) in levels.items():
        good, text = verdict(a, b, p1, ref)
        ok = ok and good
        parts.append(f"{probe}: {text}")
    notes = [f"p1 = {p1 / 1e5:.3f} bar, p5 - p1 = {ref / 1e5:.3f} bar; {reading}"] + notes
    return _row(cid, "; ".join(parts), test, REPRODUCED if ok else NOT_REPRODUCED,
                "; ".join(notes))


def check_S2(runs: pd.DataFrame) -> dict:
    """S2, gauge reading: at L = 138 mm N2 reaches p5 - p1 (+-10 %), N4 about half of N2.

    "Reaches the equilibrium value" points to P5, so the 2.3 bar is read here as an
    overpressure (p5 - p1 = 2.11 bar at Ms = 1.3); :func:`check_S2a` reads it as absolute.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table (dp_T3_max_Pa, dp_T4_max_Pa: max 0.1-ms mean of p - p1 over
        0 <= t <= 3 ms).

    Returns
    -------
    dict
        Ledger row.
    """
    test = (f"gauge: L = 138 +- 2 mm, T3 and T4, 0 <= t <= 3 ms: N2 overpressure within "
            f"{S2_N2_TOL:.0%} of p5 - p1; N4/N2 overpressure ratio in "
            f"[{S2_RATIO[0]}, {S2_RATIO[1]}]")

    def verdict(a, b, p1, ref):
        ratio = b / a if a else math.nan
        ok = abs(a / ref - 1.0) <= S2_N2_TOL and S2_RATIO[0] <= ratio <= S2_RATIO[1]
        return ok, (f"N2 {a / 1e5:.3f} bar ({a / ref:.2f} of p5-p1), N4 {b / 1e5:.3f} bar, "
                    f"N4/N2 {_fmt(ratio, '.2f')}")

    return _s2_row("S2", test, runs, verdict, "the paper's 2.3 bar read as overpressure "
                   "(the 'equilibrium value' P5)")


@_runs_check
def check_S2a(runs: pd.DataFrame) -> dict:
    """S2, absolute reading: N2's absolute pressure within 10 % of 2.3 bar, N4 about half.

    Same tolerances as :func:`check_S2`, on absolute pressures: 2.3 bar absolute lies
    between p2 (1.8 bar) and p5 (3.1 bar), so it is possible inside a layer.
    """
    test = (f"absolute: L = 138 +- 2 mm, T3 and T4, 0 <= t <= 3 ms: N2 absolute pressure "
            f"within {S2_N2_TOL:.0%} of {S2_ABSOLUTE_PA / 1e5:g} bar; N4/N2 absolute-pressure "
            f"ratio in [{S2_RATIO[0]}, {S2_RATIO[1]}]")

    def verdict(a, b, p1, ref):
        pa, pb = p1 + a, p1 + b
        ratio = pb / pa
        ok = abs(pa / S2_ABSOLUTE_PA - 1.0) <= S2_N2_TOL and S2_RATIO[0] <= ratio <= S2_RATIO[1]
        return ok, (f"N2 {pa / 1e5:.3f} bar abs ({pa / S2_ABSOLUTE_PA:.2f} of 2.3 bar), "
                    f"N4 {pb / 1e5:.3f} bar abs, N4/N2 {ratio:.2f}")

    return _s2_row("S2a", test, runs, verdict, "the paper's 2.3 bar read as absolute; above "
                   "p1 the N4/N2 ratio cannot fall below p1/p_N2 (0.43 at 2.3 bar), so its "
                   "lower bound tests little under this reading")


@_runs_check
def check_S2t(runs: pd.DataFrame) -> dict:
    """S2, the tendency: inside the long N4 sample the gas stays well below N2's level.

    "Well below" is taken as at most the upper end of "about half": N4/N2 overpressure
    ratio <= 0.65 at T3 and T4 (the ratio of overpressures; either reading of the level).
    """
    test = (f"tendency: L = 138 +- 2 mm, T3 and T4, 0 <= t <= 3 ms: N4/N2 overpressure "
            f"ratio <= {S2_RATIO[1]}")

    def verdict(a, b, p1, ref):
        ratio = b / a if a else math.nan
        return ratio <= S2_RATIO[1], f"N4/N2 overpressure {_fmt(ratio, '.2f')}"

    return _s2_row("S2t", test, runs, verdict, "independent of the reading of the level")


# ------------------------------------------------------------ end-wall (T4)
def check_E1(runs: pd.DataFrame) -> dict:
    """E1: linear-part duration strictly increasing with L; shortest layer < 3 ms.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table (duration_s, linear_found, linear_truncated).

    Returns
    -------
    dict
        Ledger row.
    """
    test = ("for every material with >= 2 depths where a linear section is found: duration "
            "strictly increasing with L, and < 3 ms at the shallowest depth")
    cols = ["material", "depth_mm", "duration_s", "linear_found"]
    if (lacking := _lacking("E1", test, runs, cols)) is not None:
        return lacking
    r, left_out = _with_values(production_runs(runs), ["linear_found"])
    parts, verdicts, notes = [], [], []
    if left_out:
        notes.append(f"{left_out} runs at a model level not validated for T4 not counted")
    for mat, g in r.groupby("material"):
        nf = g[~_true(g["linear_found"])]
        if len(nf):
            notes.append(f"{mat}: no linear section at L = "
                         + ", ".join(f"{d:g}" for d in nf["depth_mm"]) + " mm")
        g = g[_true(g["linear_found"])].sort_values("depth_mm")
        if "linear_truncated" in g and _true(g["linear_truncated"]).any():
            notes.append(f"{mat}: section reaches the end of the trace at L = " + ", ".join(
                f"{d:g}" for d in g.loc[_true(g["linear_truncated"]), "depth_mm"])
                + " mm (duration is a lower bound)")
        if len(g) < 2:
            continue
        ok = _strictly(g["duration_s"], increasing=True) and g["duration_s"].iloc[0] < TEST_TIME_S
        verdicts.append(ok)
        parts.append(f"{mat}: " + ", ".join(f"{d:g} mm {v * 1e3:.2f} ms" for d, v in
                                            zip(g["depth_mm"], g["duration_s"]))
                     + ("" if ok else " (FAILS)"))
    if not verdicts:
        return _missing_row("E1", test, "no material with linear sections at 2 depths; "
                            + "; ".join(notes))
    return _row("E1", "; ".join(parts), test,
                REPRODUCED if all(verdicts) else NOT_REPRODUCED, "; ".join(notes))


def _fig_number(meta: Mapping) -> int | None:
    digits = "".join(ch for ch in str(meta.get("figure", "")) if ch.isdigit())
    return int(digits) if digits else None


def check_E2(runs: pd.DataFrame, digitised: list | None = None) -> dict:
    """E2: computed vs measured T4 rates agree beyond a depth L*.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table (slope_Pa_s vs depth_mm per material).
    digitised : list of DigitisedSet, optional
        Measured rates from figures 9-13 panel (b) (``series`` "measured", x = depth,
        y = pressure rate). Without them the outcome is "needs digitised data".

    Returns
    -------
    dict
        Ledger row.

    Notes
    -----
    With digitised points, per material L* is the smallest digitised depth such that
    every point at or beyond it is within tolerance of the computed slope-vs-L curve
    (linear interpolation, tolerance max(digitisation error, 5 %) of the point);
    reproduced when every material with points has at least two points beyond its L*.
    """
    test = ("measured rates (figs 9-13 b) within max(digitisation error, 5 %) of the "
            "computed slope-vs-L curve for all depths >= some L*, with >= 2 such points "
            "per material")
    cols = ["material", "depth_mm", "slope_Pa_s", "linear_found"]
    if (lacking := _lacking("E2", test, runs, cols)) is not None:
        return lacking
    r, _ = _with_values(production_runs(runs), ["linear_found"])
    r = r[_true(r["linear_found"])].sort_values(["material", "depth_mm"])
    sim = "; ".join(f"{m}: " + ", ".join(f"{d:g} mm {s:.3g} Pa/s" for d, s in
                                          zip(g["depth_mm"], g["slope_Pa_s"]))
                    for m, g in r.groupby("material"))
    sets = [d for d in (digitised or [])
            if _fig_number(d.meta) in (9, 10, 11, 12, 13)
            and str(d.meta.get("panel", "")).strip().lower() == "b"
            and str(d.meta.get("series", "measured")).strip().lower() == "measured"]
    if not sets:
        return _row("E2", sim or "no linear sections", test, NEEDS_DIGITISED,
                    "the measured rates are only in figures 9-13, which are not in the text")
    verdicts, notes = [], []
    for dset in sets:
        mat = str(dset.meta.get("material", ""))
        g = r[r["material"] == mat]
        if len(g) < 2:
            notes.append(f"{dset.path.name}: fewer than 2 computed depths for {mat}")
            continue
        x = dset.x_si * 1e3 if dset.x_si is not None else dset.x     # depth in mm
        y = dset.y_si if dset.y_si is not None else dset.y
        order = np.argsort(x)
        x, y = x[order], y[order]
        err_abs = dset.error_abs_si if math.isfinite(dset.error_abs_si) else 0.0
        sc = score_digitised(x, y, g["depth_mm"].to_numpy(float), g["slope_Pa_s"].to_numpy(float),
                             error_abs=err_abs, error_rel=dset.error_rel)
        within = sc["within"]
        # L*: first index from which every compared point is within tolerance
        cmp = ~np.isnan(sc["deviation"])
        idx = [i for i in range(len(x)) if cmp[i]]
        k_star = next((k for k in range(len(idx)) if all(within[j] for j in idx[k:])), None)
        n_beyond = 0 if k_star is None else len(idx) - k_star
        verdicts.append(n_beyond >= 2)
        l_star = "none" if k_star is None else f"{x[idx[k_star]]:g} mm"
        notes.append(f"{mat}: L* = {l_star}, {n_beyond} points beyond")
    if not verdicts:
        return _row("E2", sim, test, NEEDS_DIGITISED, "; ".join(notes))
    return _row("E2", sim, test, REPRODUCED if all(verdicts) else NOT_REPRODUCED,
                "; ".join(notes))


# --------------------------------------------------------------- the model
def check_M1(runs: pd.DataFrame) -> dict:
    """M1: metrics change little when the porosity changes by about +-10 %.

    "Not sensitive" is taken to mean: within the paper's 5 % pressure uncertainty, i.e.
    |dC_R| <= 0.05 (C_R is already normalised), |dC_E|/C_E <= 5 % and
    |d slope|/slope <= 5 % of the T4 linear-part rate.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table including porosity-perturbed runs (see the module notes).

    Returns
    -------
    dict
        Ledger row.
    """
    test = ("eps changed by 5-15 %: |dC_R| <= 0.05, |dC_E/C_E| <= 5 %, |dslope/slope| <= 5 % "
            "(not sensitive = within the 5 % pressure uncertainty)")
    cols = ["material", "depth_mm", "eps", "C_R", "C_E", "slope_Pa_s"]
    if (lacking := _lacking("M1", test, runs, cols)) is not None:
        return lacking
    base = production_runs(runs)
    if "level" in base.columns:     # the porosity runs are full-model runs: so the baseline
        base = base[base["level"].fillna("full") == "full"]
    if "study" in runs.columns:
        pert = runs[_study(runs) == "porosity"]
    else:
        pert = runs.drop(index=base.index)
    parts, verdicts = [], []
    largest = {"C_R": 0.0, "C_E": 0.0, "slope": 0.0}
    for _, p in pert.iterrows():
        b = base[(base["material"] == p["material"]) & (base["depth_mm"] == p["depth_mm"])]
        if b.empty:
            continue
        b = b.iloc[0]
        rel_eps = float(p["eps"]) / float(b["eps"]) - 1.0
        if not M1_EPS_REL[0] <= abs(rel_eps) <= M1_EPS_REL[1]:
            continue
        d_cr = float(p["C_R"] - b["C_R"])
        d_ce = float(p["C_E"] / b["C_E"] - 1.0)
        d_sl = float(p["slope_Pa_s"] / b["slope_Pa_s"] - 1.0) if b["slope_Pa_s"] else math.nan
        checks = [abs(d_cr) <= M1_TOL["C_R"], abs(d_ce) <= M1_TOL["C_E"]]
        if math.isfinite(d_sl):
            checks.append(abs(d_sl) <= M1_TOL["slope_Pa_s"])
        verdicts.append(all(checks))
        for key, v in (("C_R", d_cr), ("C_E", d_ce), ("slope", d_sl)):
            if math.isfinite(v) and abs(v) > abs(largest[key]):
                largest[key] = v
        f_ratio = (float(p["f_mm2"]) / float(b["f_mm2"]) - 1.0
                   if "f_mm2" in p and float(b.get("f_mm2", 0) or 0) else math.nan)
        parts.append(f"{p['material']} L={p['depth_mm']:g} eps {float(b['eps']):.3f} -> "
                     f"{float(p['eps']):.3f} ({rel_eps:+.1%}; f {_fmt(f_ratio * 100, '+.0f')} %): "
                     f"C_R {float(b['C_R']):.4f} -> {float(p['C_R']):.4f} (dC_R {d_cr:+.3f}), "
                     f"C_E {float(b['C_E']):.4f} -> {float(p['C_E']):.4f} (dC_E {d_ce:+.1%}), "
                     f"slope {_fmt(b['slope_Pa_s'])} -> {_fmt(p['slope_Pa_s'])} Pa/s "
                     f"(dslope {_fmt(d_sl * 100, '+.1f')} %)")
    if not verdicts:
        return _missing_row("M1", test, "no porosity-perturbed runs (5-15 %) with a baseline")
    summary = (f"largest changes: |dC_R| {abs(largest['C_R']):.4f} (limit {M1_TOL['C_R']}), "
               f"|dC_E/C_E| {abs(largest['C_E']):.2%} (limit {M1_TOL['C_E']:.0%}), "
               f"|dslope/slope| {abs(largest['slope']):.1%} (limit {M1_TOL['slope_Pa_s']:.0%})")
    return _row("M1", summary + "; " + "; ".join(parts), test,
                REPRODUCED if all(verdicts) else NOT_REPRODUCED,
                "the Table 1 porosity scaled by 1 +- 10 % at fixed d, so the Carman-Kozeny "
                "permeability changes too (by the f percentage shown); full-model runs on the "
                "production grid; slope NaN = no linear section in one of the pair (not "
                "counted)")


def _model_section(ds) -> dict | None:
    try:
        scene = json.loads(ds.attrs["scene"])
    except (KeyError, TypeError, ValueError):
        return None
    return scene.get("model") if isinstance(scene, dict) else None


def check_M2(runs: pd.DataFrame | None = None, datasets: Iterable | None = None,
             levels: Iterable | None = None) -> dict:
    """M2: one model configuration (no per-material or per-depth knobs) for all runs.

    Parameters
    ----------
    runs : pandas.DataFrame, optional
        Unused except for the report (kept for a uniform signature).
    datasets : iterable of xarray.Dataset, optional
        The production runs; their ``attrs["scene"]`` JSON ``model`` sections are
        compared.
    levels : iterable of str, optional
        The model level of each dataset (default: all full); the sections are compared
        within each level.

    Returns
    -------
    dict
        Ledger row.
    """
    test = "the scene's 'model' section is identical in every production run"
    dss = list(datasets.values() if isinstance(datasets, Mapping) else (datasets or []))
    if not dss:
        return _missing_row("M2", test, "datasets not supplied")
    models = [_model_section(ds) for ds in dss]
    if any(m is None for m in models):
        return _missing_row("M2", test, "some datasets carry no scene 'model' section")
    levels = list(levels) if levels is not None else ["full"] * len(dss)
    by_level = {}
    for lv, m in zip(levels, models):
        by_level.setdefault(lv, set()).add(json.dumps(m, sort_keys=True))
    n_keys = {lv: len(v) for lv, v in by_level.items()}
    sim = f"{len(dss)} runs, " + ", ".join(
        f"{n} distinct model configuration(s) at level {lv}" for lv, n in sorted(n_keys.items()))
    notes = []
    for lv, keys in sorted(by_level.items()):
        if len(keys) > 1:
            flat = [json.loads(k) for k in keys]
            differing = sorted({k for m in flat for k in m
                                if any(m.get(k) != o.get(k) for o in flat)})
            notes.append(f"level {lv}, differing keys: " + ", ".join(differing))
    if len(by_level) > 1:
        notes.append("the model level is chosen per figure by the model-hierarchy study "
                     "(a tolerance on the figure's observables), never per material or depth")
    ok = all(n == 1 for n in n_keys.values())
    return _row("M2", sim, test.replace("every production run", "every production run of "
                                        "one model level"),
                REPRODUCED if ok else NOT_REPRODUCED, "; ".join(notes))


def _x1_ratios(runs: pd.DataFrame | None) -> pd.DataFrame:
    """Rows of N2 and N4 with T3 in the layer and a T4/T3 ratio (claim X1)."""
    if runs is None or _need(runs, ["material", "depth_mm", "T4_T3_ratio_max"]):
        return pd.DataFrame(columns=["material", "depth_mm", "T4_T3_ratio_max"])
    r = runs[runs["material"].isin(["N2", "N4"]) & (runs["depth_mm"].astype(float) > T3_MM)]
    return r.dropna(subset=["T4_T3_ratio_max"]).sort_values(["material", "depth_mm"])


def _ratio_text(r: pd.DataFrame) -> str:
    return ", ".join(f"{m} L={d:g}: {v:.2f}" for m, d, v in
                     zip(r["material"], r["depth_mm"], r["T4_T3_ratio_max"]))


def check_X1(runs: pd.DataFrame, deformable: pd.DataFrame | None = None) -> dict:
    """X1: the measured T4 spike (T4 - p1 at least twice T3 - p1), tested on the
    deformable-skeleton level; the rigid model's ratio is kept in the notes.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table of the rigid (paper's) model (T4_T3_ratio_max: max over 0-3 ms of
        (T4 - p1)/(T3 - p1) where T3 - p1 >= 10 % of p5 - p1).
    deformable : pandas.DataFrame, optional
        Metrics table of the deformable level; without rows the claim is not testable
        (the rigid skeleton has no compaction wave), as the paper says.

    Returns
    -------
    dict
        Ledger row.
    """
    rigid = _x1_ratios(production_runs(runs) if runs is not None else None)
    rigid_max = rigid["T4_T3_ratio_max"].max() if len(rigid) else math.nan
    rigid_note = ("the paper says the filtration model does not reproduce the spike: rigid "
                  f"max ratio {_fmt(rigid_max, '.2f')}"
                  + (f" ({'reaches' if rigid_max >= X1_RATIO else 'below'} {X1_RATIO:g}; "
                     f"{_ratio_text(rigid)})" if len(rigid) else " (no rigid rows)"))
    if deformable is None or len(deformable) == 0:
        test = ("none: the rigid-skeleton model has no compaction wave; the simulated max "
                "T4/T3 overpressure ratio (0 <= t <= 3 ms, T3 >= 10 % of p5 - p1) is reported")
        return _row("X1", _ratio_text(rigid), test, NOT_TESTABLE,
                    "expected not to be reproduced by construction (fixed particles, eq. [10]); "
                    + rigid_note, headline=f"rigid max {_fmt(rigid_max, '.2f')}")
    test = (f"deformable level: for N2 or N4 at some depth with T3 (18 mm) in the layer, max "
            f"over 0-3 ms of (T4 - p1)/(T3 - p1), where T3 - p1 >= 10 % of p5 - p1, is >= "
            f"{X1_RATIO:g}")
    r = _x1_ratios(deformable)
    if r.empty:
        return _missing_row("X1", test, "no deformable N2/N4 run with T3 in the layer; "
                            + rigid_note)
    k = r["T4_T3_ratio_max"].astype(float).idxmax()
    best = float(r.loc[k, "T4_T3_ratio_max"])
    ok = best >= X1_RATIO
    return _row("X1", _ratio_text(r), test, REPRODUCED if ok else NOT_REPRODUCED,
                f"deformable max {best:.2f} ({r.loc[k, 'material']} L={r.loc[k, 'depth_mm']:g}); "
                + rigid_note,
                headline=f"max {best:.2f} ({r.loc[k, 'material']} {r.loc[k, 'depth_mm']:g} mm)")


# ------------------------------------------------- compaction (deformable level)
_DEFORMABLE_DOC = """

    Parameters
    ----------
    deformable : pandas.DataFrame
        Metrics table of the deformable level (run_metrics rows with the
        :func:`shockbed.metrics.skeleton_metrics` columns), one stiffness.

    Returns
    -------
    dict
        Ledger row.
    """


#: checks that read the deformable table only
_deformable_check = _appends_doc(_DEFORMABLE_DOC)


def _c_lacking(cid, test, r, cols):
    if r is None or len(r) == 0:
        return _missing_row(cid, test, "no deformable-skeleton runs")
    return _lacking(cid, test, r, cols)


def _sections(r: pd.DataFrame, window: bool) -> pd.Series:
    """Rows with a T4 linear section; ``window``: only those whose origin lies within the
    3 ms test time (the part of the record the paper's traces show)."""
    found = (_true(r["linear_found"]) & r["origin_s"].notna() & r["slope_Pa_s"].notna())
    if window:
        found &= r["origin_s"].astype(float) <= TEST_TIME_S
    return found


@_deformable_check
def check_C1(deformable: pd.DataFrame) -> dict:
    """C1: at L = 138 mm the compaction front lags the transmitted wave in N2 (> 0.1 ms),
    and in N4 the two arrive almost together (N2's delay more than twice N4's).

    The delay is ``compaction_delay_s`` (:func:`shockbed.metrics.skeleton_metrics`):
    arrival of the intergranular stress at the end-wall minus that of the transmitted
    wave in T4. A negative delay is a compaction front that arrives *first*. "More than
    twice N4's" is read as more than twice its size, |delay_N4| (N4's two waves "arrive
    almost together", in either order); the signed reading (2 x a negative delay is
    always beaten) is reported in the notes.
    """
    test = (f"L = 138 +- 2 mm, delay = compaction-front arrival at the end-wall minus "
            f"transmitted-wave arrival (5 % of p5 - p1): N2's delay > {C1_MIN_DELAY_S * 1e3:g} "
            f"ms and > {C1_FACTOR:g} |N4's delay| (reading: the size of N4's delay, either order)")
    cols = ["material", "depth_mm", "compaction_delay_s", "compaction_arrival_s",
            "T4_arrival_s"]
    if (lacking := _c_lacking("C1", test, deformable, cols)) is not None:
        return lacking
    r = _at_depth(deformable, DEPTH_DEEP).set_index("material")
    if not {"N2", "N4"} <= set(r.index):
        return _missing_row("C1", test, "deformable N2 and N4 runs at L = 138 +- 2 mm needed")
    d2, d4 = (float(r.loc[m, "compaction_delay_s"]) for m in ("N2", "N4"))
    if not (math.isfinite(d2) and math.isfinite(d4)):
        return _missing_row("C1", test, f"compaction front or transmitted wave not detected "
                            f"(delays N2 {_fmt(d2)} s, N4 {_fmt(d4)} s)")
    ok = d2 > C1_MIN_DELAY_S and d2 > C1_FACTOR * abs(d4)
    ok_signed = d2 > C1_MIN_DELAY_S and d2 > C1_FACTOR * d4
    sim = "; ".join(
        f"{m}: transmitted {float(r.loc[m, 'T4_arrival_s']) * 1e3:.3f} ms, compaction "
        f"{float(r.loc[m, 'compaction_arrival_s']) * 1e3:.3f} ms, delay "
        f"{float(r.loc[m, 'compaction_delay_s']) * 1e3:+.3f} ms" for m in ("N2", "N4"))
    early = [m for m, d in (("N2", d2), ("N4", d4)) if d < 0]
    notes = [f"signed reading (N2's delay > {C1_FACTOR:g} x N4's signed delay): "
             f"{REPRODUCED if ok_signed else NOT_REPRODUCED}"
             + (" (the same verdict)" if ok == ok_signed else " (differs: the verdict rests "
                "on the reading)")]
    if early:
        notes.append(f"the compaction front reaches the end-wall before the transmitted wave "
                     f"in {', '.join(early)}")
    return _row("C1", sim, test, REPRODUCED if ok else NOT_REPRODUCED, "; ".join(notes),
                headline=f"delay N2 {d2 * 1e3:+.2f} ms, N4 {d4 * 1e3:+.2f} ms")


@_deformable_check
def check_C2(deformable: pd.DataFrame) -> dict:
    """C2: the T4 linear section begins after the T5 maximum (every material and depth).

    Reading of "where both exist": a linear section whose origin lies within the 3 ms
    test time, the span of the paper's traces (the T5 maximum is taken there too). The
    other reading, every section found in the record, is reported in the notes.
    """
    test = ("every material and depth with a T4 linear section whose origin is within the "
            "3 ms test time: time of the T5 maximum (T5_max_time_s, 0-3 ms) <= origin of the "
            "section")
    cols = ["material", "depth_mm", "T5_max_time_s", "origin_s", "slope_Pa_s", "linear_found"]
    if (lacking := _c_lacking("C2", test, deformable, cols)) is not None:
        return lacking
    r = deformable[deformable["T5_max_time_s"].notna()].sort_values(["material", "depth_mm"])

    def verdict(window):
        s = r[_sections(r, window)]
        bad = s[s["T5_max_time_s"].astype(float) > s["origin_s"].astype(float)]
        return s, bad

    s, bad = verdict(True)
    if s.empty:
        return _missing_row("C2", test, "no deformable run with a T4 linear section within 3 ms")
    s_all, bad_all = verdict(False)

    def cases(b):
        return ", ".join(f"{m} L={d:g} (T5 max {t * 1e3:.2f} ms, origin {o * 1e3:.2f} ms)"
                         for m, d, t, o in zip(b["material"], b["depth_mm"],
                                               b["T5_max_time_s"], b["origin_s"]))

    sim = f"{len(s) - len(bad)}/{len(s)} cases hold" + (f"; failing: {cases(bad)}" if len(bad)
                                                         else "")
    late = s_all[s_all["origin_s"].astype(float) > TEST_TIME_S]
    ok_all = bad_all.empty
    notes = [f"reading with every section of the record (origins after 3 ms too): "
             f"{len(s_all) - len(bad_all)}/{len(s_all)} hold, "
             f"{REPRODUCED if ok_all else NOT_REPRODUCED}"
             + (" (the same verdict)" if ok_all == bad.empty else " (differs)")]
    if len(late):
        notes.append("sections starting after the test time (not counted): " + ", ".join(
            f"{m} L={d:g} {o * 1e3:.2f} ms" for m, d, o in
            zip(late["material"], late["depth_mm"], late["origin_s"])))
    if "T5_global_max_time_s" in s.columns and s["T5_global_max_time_s"].notna().all():
        # "the maximum of T5" read as the largest value over 0-3 ms (T5_max_time_s is the
        # onset of the first maximum: the plateau's later ringing peaks are nearly as high)
        bad_g = s[s["T5_global_max_time_s"].astype(float) > s["origin_s"].astype(float)]
        notes.append(f"reading with the largest T5 over 0-3 ms instead of the first maximum: "
                     f"{len(s) - len(bad_g)}/{len(s)} hold, "
                     f"{REPRODUCED if bad_g.empty else NOT_REPRODUCED}"
                     + (" (the same verdict)" if bad_g.empty == bad.empty else " (differs)"))
    no_sec = r[~_sections(r, False)]
    if len(no_sec):
        notes.append("no section: " + ", ".join(f"{m} L={d:g}" for m, d in
                                                zip(no_sec["material"], no_sec["depth_mm"])))
    return _row("C2", sim, test, REPRODUCED if bad.empty else NOT_REPRODUCED, "; ".join(notes),
                headline=f"{len(s) - len(bad)}/{len(s)} cases")


def _c3_own_sections(d: pd.DataFrame, g: pd.DataFrame, window: bool,
                     one_sided_differs: bool) -> list:
    """(depth, agrees, text) of one material from each level's own T4 section: deformable
    rows d, rigid rows g (the readings in C3's notes)."""
    rig = {round(float(x), 6): row for x, row in zip(g["depth_mm"], g.to_dict("records"))}
    sec_d = _sections(d, window)
    sec_g = _sections(g, window) if len(g) else pd.Series(dtype=bool)
    sec_g = dict(zip(g["depth_mm"].astype(float).round(6), sec_g))
    compared = []
    for (_, row), has_d in zip(d.sort_values("depth_mm").iterrows(),
                               sec_d.loc[d.sort_values("depth_mm").index]):
        depth = round(float(row["depth_mm"]), 6)
        if depth not in rig:
            continue
        has_g = bool(sec_g.get(depth, False))
        if has_d and has_g:
            rel = float(row["slope_Pa_s"]) / float(rig[depth]["slope_Pa_s"]) - 1.0
            compared.append((depth, abs(rel) <= C3_SLOPE_TOL, f"{depth:g} {rel:+.1%}"))
        elif (has_d or has_g) and one_sided_differs:
            compared.append((depth, False, f"{depth:g} " + ("rigid" if has_g else "deformable")
                             + " only"))
    return compared


def _c3_rigid_section(d: pd.DataFrame, g: pd.DataFrame) -> list:
    """(depth, agrees, text) of one material from the deformable T4's least-squares rate
    over the rigid model's section against the rigid rate over it (the test's reading;
    depths where the rigid section starts within the test time)."""
    compared = []
    for _, row in d.sort_values("depth_mm").iterrows():
        ref, rate = float(row["reference_rate_Pa_s"]), float(row["slope_on_reference_Pa_s"])
        origin = float(row["reference_origin_s"])
        if not (math.isfinite(ref) and math.isfinite(rate) and origin <= TEST_TIME_S):
            continue
        rel = rate / ref - 1.0
        depth = round(float(row["depth_mm"]), 6)
        compared.append((depth, abs(rel) <= C3_SLOPE_TOL, f"{depth:g} {rel:+.1%}"))
    return compared


def _c3_material(compared: list):
    """(L* or None, ok, text) from the compared depths of one material."""
    if not compared:
        return None, False, "no depth with a section"
    l_star = None
    for depth, agrees, _ in reversed(compared):
        if not agrees:
            break
        l_star = depth
    ok = l_star is not None and not compared[0][1]
    return l_star, ok, ", ".join(t for _, _, t in compared)


#: C3's readings: the test's first (name -> compared depths of one material)
C3_READINGS = {
    "test": _c3_rigid_section,
    "own sections within 3 ms, one-sided depths differ":
        lambda d, g: _c3_own_sections(d, g, True, True),
    "own sections within 3 ms, one-sided depths skipped":
        lambda d, g: _c3_own_sections(d, g, True, False),
    "own sections, every section of the record":
        lambda d, g: _c3_own_sections(d, g, False, True),
}


def check_C3(deformable: pd.DataFrame, rigid: pd.DataFrame) -> dict:
    """C3: per material an L* among the depths: the T4 rates of the two levels agree (5 %)
    at every L >= L* and differ at the shallowest depth compared.

    Reading: the rate over the rigid model's linear section (origin within the 3 ms test
    time), the deformable T4's least-squares rate over that interval against the rigid
    one's (``slope_on_reference_Pa_s``, ``reference_rate_Pa_s``:
    :func:`shockbed.metrics.rate_on_reference_section`). Why not each level's own
    section: on a deformable T4 the steepest tangent locks onto short rate bursts of the
    skeleton's ringing, so the two sections would time different things. The notes give
    the verdicts of the own-section readings.

    Parameters
    ----------
    deformable : pandas.DataFrame
        Metrics table of the deformable level (with the rate over the rigid section).
    rigid : pandas.DataFrame
        Metrics table of the rigid model, same cases.

    Returns
    -------
    dict
        Ledger row.
    """
    test = (f"per material: an L* among the depths such that for every L >= L* the "
            f"deformable T4 rate is within {C3_SLOPE_TOL:.0%} of the rigid one, and at the "
            f"shallowest depth compared it is not; rate = least-squares rate over the rigid "
            f"model's T4 linear section (origin within 3 ms), the same interval on both")
    cols = ["material", "depth_mm", "origin_s", "slope_Pa_s", "linear_found",
            "slope_on_reference_Pa_s", "reference_rate_Pa_s", "reference_origin_s"]
    if (lacking := _c_lacking("C3", test, deformable, cols)) is not None:
        return lacking
    if (lacking := _lacking("C3", test, rigid, cols[:5])) is not None:
        return lacking
    results = {k: {} for k in C3_READINGS}
    for mat, d in deformable.groupby("material"):
        g = rigid[rigid["material"] == mat]
        for name, compare in C3_READINGS.items():
            results[name][mat] = _c3_material(compare(d, g))
    main = results["test"]
    tested = {m: v for m, v in main.items() if v[2] != "no depth with a section"}
    if not tested:
        return _missing_row("C3", test, "no depth with a rigid T4 section within 3 ms")

    def lstar(v):
        return f"{v[0]:g} mm" if v[0] is not None and v[1] else (
            "none" if v[0] is None else f"none (agrees down to {v[0]:g} mm, the shallowest)")

    ok = all(v[1] for v in tested.values())
    sim = "; ".join(f"{m}: L* {lstar(v)}; rate deformable/rigid - 1 at {v[2]}"
                    for m, v in tested.items())
    notes = []
    for name in list(C3_READINGS)[1:]:
        other = {m: v for m, v in results[name].items() if v[2] != "no depth with a section"}
        ok_o = bool(other) and all(v[1] for v in other.values())
        notes.append(f"reading '{name}': {REPRODUCED if ok_o else NOT_REPRODUCED}"
                     + (" (the same verdict)" if ok_o == ok else " (differs)") + "; L* "
                     + ", ".join(f"{m} {lstar(v)}" for m, v in other.items()))
    row = _row("C3", sim, test, REPRODUCED if ok else NOT_REPRODUCED, "; ".join(notes),
               headline="L* " + ", ".join(f"{m} {lstar(v)}" for m, v in tested.items()))
    # L* per material for the study's figure (NaN: none under the test's reading)
    row["l_star_mm"] = {m: (v[0] if v[0] is not None and v[1] else math.nan)
                        for m, v in main.items()}
    return row


@_deformable_check
def check_C4(deformable: pd.DataFrame) -> dict:
    """C4: N2 at L = 37 mm: T5 and T4 (means over 5-6 ms) within 3 % of each other and
    of p5 (absolute pressures; the reading on the overpressure scale p5 - p1 is in the
    notes).
    """
    test = (f"N2, L = 37 +- 2 mm, means over 5-6 ms: |T5/T4 - 1|, |T5/p5 - 1|, |T4/p5 - 1| "
            f"<= {C4_TOL:.0%} (absolute pressures)")
    cols = ["material", "depth_mm", "T5_late_mean_Pa", "T4_late_mean_Pa", "p5", "p1"]
    if (lacking := _c_lacking("C4", test, deformable, cols)) is not None:
        return lacking
    r = _at_depth(deformable[deformable["material"] == "N2"], DEPTH_C4)
    if r.empty:
        return _missing_row("C4", test, "no deformable N2 run at L = 37 +- 2 mm")
    r = r.iloc[0]
    t5, t4, p5, p1 = (float(r[c]) for c in ("T5_late_mean_Pa", "T4_late_mean_Pa", "p5", "p1"))
    if not (math.isfinite(t5) and math.isfinite(t4)):
        return _missing_row("C4", test, "the record ends before 6 ms")
    devs = (t5 / t4 - 1.0, t5 / p5 - 1.0, t4 / p5 - 1.0)
    ok = all(abs(v) <= C4_TOL for v in devs)
    gauge = [(t5 - t4) / (p5 - p1), (t5 - p5) / (p5 - p1), (t4 - p5) / (p5 - p1)]
    ok_g = all(abs(v) <= C4_TOL for v in gauge)
    sim = (f"T5 {t5 / 1e5:.4f} bar, T4 {t4 / 1e5:.4f} bar, p5 {p5 / 1e5:.4f} bar: T5/T4 - 1 "
           f"{devs[0]:+.2%}, T5/p5 - 1 {devs[1]:+.2%}, T4/p5 - 1 {devs[2]:+.2%}")
    notes = (f"reading on the overpressure scale (differences within 3 % of p5 - p1): "
             f"{', '.join(f'{v:+.2%}' for v in gauge)}, {REPRODUCED if ok_g else NOT_REPRODUCED}"
             + (" (the same verdict)" if ok_g == ok else " (differs)"))
    return _row("C4", sim, test, REPRODUCED if ok else NOT_REPRODUCED, notes,
                headline=f"T5/p5 {t5 / p5:.3f}, T4/p5 {t4 / p5:.3f}")


def compaction_claims(deformable: pd.DataFrame | None, rigid: pd.DataFrame | None) -> list[dict]:
    """Ledger rows C1, C2, C3, C4 and X1 of the deformable-skeleton level.

    The ledger calls it with the deformable production rows and the rigid production
    rows; the compaction study calls it once per skeleton stiffness.

    Parameters
    ----------
    deformable : pandas.DataFrame or None
        :func:`shockbed.metrics.run_metrics` rows of deformable runs (one stiffness);
        empty or None: C1-C4 are "not evaluated (missing input)" and X1 is the rigid
        model's "not testable" row.
    rigid : pandas.DataFrame or None
        Rows of the rigid model for the same cases (C3's reference, X1's notes).

    Returns
    -------
    list of dict
        Ledger rows, with a ``headline`` key (the number behind the verdict).
    """
    if deformable is not None and len(deformable) and "skeleton_wave_speed_m_s" in deformable:
        speeds = deformable["skeleton_wave_speed_m_s"].dropna().unique()
        if len(speeds) > 1:
            raise ValueError(f"compaction_claims: one stiffness at a time, got {sorted(speeds)}")
    return [check_C1(deformable), check_C2(deformable), check_C3(deformable, rigid),
            check_C4(deformable), check_X1(rigid, deformable)]


# ------------------------------------------------------------------ ledger
def evaluate_claims(
    runs: pd.DataFrame,
    datasets: Iterable | None = None,
    materials=None,
    digitised: list | None = None,
    levels: Iterable | None = None,
) -> list[dict]:
    """Evaluate every claim, in the order of :data:`CLAIMS`.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics table (:func:`shockbed.metrics.metrics_table`); rows with ``study ==
        "deformable"`` are the deformable-skeleton level (claims C1-C4, X1: see
        :func:`compaction_claims`), compared with the production rows.
    datasets : iterable of xarray.Dataset, optional
        Production runs (claim M2).
    materials : DataFrame, list of dict or path, optional
        Table 1 rows (claims T1, T2).
    digitised : list of DigitisedSet, optional
        Digitised points (claim E2).
    levels : iterable of str, optional
        Model level of each dataset (claim M2 compares the model within a level).

    Returns
    -------
    list of dict
        Ledger rows.
    """
    deformable = (runs[_study(runs) == "deformable"]
                  if runs is not None and "study" in runs.columns else None)
    rigid = production_runs(runs) if runs is not None else None
    compaction = {r["id"]: r for r in compaction_claims(deformable, rigid)}
    rows = [
        check_T1(materials), check_T2(materials), check_G1(runs), check_G2(runs),
        check_R1(runs), check_R2(runs), check_R3(runs), check_S1(runs), check_S2(runs),
        check_S2a(runs), check_S2t(runs), check_E1(runs), check_E2(runs, digitised),
        check_M1(runs), check_M2(runs, datasets, levels),
    ]
    return rows + [compaction[cid] for cid in CLAIMS if cid in compaction]


def _atomic_write(path: Path, text: str) -> None:
    from .io import atomic_output

    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_ledger(rows: list[dict], csv_path, md_path) -> None:
    """Write the ledger as CSV and as a markdown table (both atomically).

    Parameters
    ----------
    rows : list of dict
        Rows from :func:`evaluate_claims`.
    csv_path, md_path : str or path-like
        Output files (e.g. results/claims.csv, results/claims.md).
    """
    cols = ["id", "statement", "simulated", "test", "outcome", "notes"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({c: r.get(c, "") for c in cols})
    _atomic_write(Path(csv_path), buf.getvalue())

    def cell(v) -> str:
        return str(v).replace("|", "\\|").replace("\n", " ")

    counts = {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES}
    lines = ["# Claims ledger", "",
             "Each statement of the paper (paraphrased), the simulated quantity, the test "
             "fixed before the runs, and the outcome. A failed claim is a finding.", "",
             ", ".join(f"{o}: {n}" for o, n in counts.items() if n), "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r.get(c, "")) for c in cols) + " |" for r in rows]
    _atomic_write(Path(md_path), "\n".join(lines) + "\n")


# --------------------------------------------------------------- digitised
_UNITS = {
    "s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "m": 1.0, "mm": 1e-3, "cm": 1e-2,
    "pa": 1.0, "kpa": 1e3, "mpa": 1e6, "bar": 1e5, "atm": 101325.0,
    "pa/s": 1.0, "kpa/s": 1e3, "mpa/s": 1e6, "bar/s": 1e5, "kpa/ms": 1e6, "bar/ms": 1e8,
    "mm2": 1e-6, "1": 1.0, "-": 1.0, "": 1.0,
}


def _scale(units: str) -> float | None:
    return _UNITS.get(str(units).strip().lower().replace(" ", ""))


@dataclass
class DigitisedSet:
    """Points digitised from one curve of one figure panel.

    Attributes
    ----------
    path : Path
        Source file.
    meta : dict
        Header keys (figure, panel, material, depth_mm, x_quantity, x_units, y_quantity,
        y_units, tool, tool_version, digitisation_error, ...).
    x, y : numpy.ndarray
        Points in the file's units.
    x_si, y_si : numpy.ndarray or None
        The same in SI units (None when the units are not recognised).
    error_abs_si : float
        Absolute digitisation error of y in SI units (NaN if not given).
    error_rel : float
        Relative digitisation error of y (0 if not given).
    """

    path: Path
    meta: dict
    x: np.ndarray
    y: np.ndarray
    x_si: np.ndarray | None = None
    y_si: np.ndarray | None = None
    error_abs_si: float = math.nan
    error_rel: float = 0.0


def _read_one(path: Path) -> DigitisedSet:
    meta, body = {}, []
    for line in path.read_text(encoding="utf-8").splitlines():
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            key, sep, val = s.lstrip("#").partition(":")
            if sep:
                meta[key.strip()] = val.strip()
        else:
            body.append(s)
    side = path.with_suffix(".json")
    if side.exists():
        meta.update(json.loads(side.read_text(encoding="utf-8")))
    rows = list(csv.reader(body))
    if len(rows) < 2:
        raise ValueError(f"{path}: no data rows")
    data = np.array([[float(v) for v in r[:2]] for r in rows[1:]], dtype=float)
    x, y = data[:, 0], data[:, 1]
    sx, sy = _scale(meta.get("x_units", "")), _scale(meta.get("y_units", ""))
    err_abs, err_rel = math.nan, 0.0
    if "digitisation_error" in meta and sy is not None:
        err_abs = float(meta["digitisation_error"]) * sy
    if "digitisation_error_rel" in meta:
        err_rel = float(meta["digitisation_error_rel"])
    return DigitisedSet(path=path, meta=meta, x=x, y=y,
                        x_si=None if sx is None else x * sx,
                        y_si=None if sy is None else y * sy,
                        error_abs_si=err_abs, error_rel=err_rel)


def load_digitised(folder) -> list[DigitisedSet]:
    """Read every digitised point file (``*.csv``) of a folder.

    Parameters
    ----------
    folder : str or path-like
        E.g. data/digitised. A missing folder or one without CSV files gives ``[]``.

    Returns
    -------
    list of DigitisedSet
        Sorted by file name.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return []
    return [_read_one(p) for p in sorted(folder.glob("*.csv"))]


def score_digitised(
    x_points,
    y_points,
    x_curve,
    y_curve,
    *,
    error_abs: float = 0.0,
    error_rel: float = 0.0,
    uncertainty: float = PRESSURE_UNCERTAINTY,
    pass_fraction: float = 0.9,
) -> dict:
    """Compare digitised points with a computed curve.

    Parameters
    ----------
    x_points, y_points : array_like
        Digitised points (same units as the curve).
    x_curve, y_curve : array_like
        Computed curve, x increasing; interpolated linearly at the points' x. Points
        outside the curve's x range are not compared.
    error_abs : float
        Absolute digitisation error of y.
    error_rel : float
        Relative digitisation error of y.
    uncertainty : float
        The paper's relative measurement uncertainty (5 %).
    pass_fraction : float
        ``passed`` when at least this fraction of the compared points is within tolerance.

    Returns
    -------
    dict
        ``n, n_compared, n_within, fraction_within, max_rel_dev, rms_dev, passed`` and
        per-point arrays ``deviation`` (y_point - y_curve, NaN if not compared),
        ``tolerance`` and ``within``. The tolerance of a point is
        max(error_abs, error_rel |y|, uncertainty |y|).
    """
    xp, yp = np.asarray(x_points, float), np.asarray(y_points, float)
    xc, yc = np.asarray(x_curve, float), np.asarray(y_curve, float)
    order = np.argsort(xc)
    xc, yc = xc[order], yc[order]
    inside = (xp >= xc[0]) & (xp <= xc[-1]) if xc.size else np.zeros(xp.shape, bool)
    dev = np.full(xp.shape, np.nan)
    dev[inside] = yp[inside] - np.interp(xp[inside], xc, yc)
    tol = np.maximum.reduce([np.full(xp.shape, float(error_abs)),
                             error_rel * np.abs(yp), uncertainty * np.abs(yp)])
    within = inside & (np.abs(np.nan_to_num(dev, nan=np.inf)) <= tol)
    n_cmp = int(inside.sum())
    frac = within.sum() / n_cmp if n_cmp else math.nan
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(dev[inside]) / np.abs(yp[inside])
    return {
        "n": int(xp.size), "n_compared": n_cmp, "n_within": int(within.sum()),
        "fraction_within": float(frac),
        "max_rel_dev": float(np.nanmax(rel)) if n_cmp else math.nan,
        "rms_dev": float(np.sqrt(np.nanmean(dev[inside] ** 2))) if n_cmp else math.nan,
        "passed": bool(n_cmp and frac >= pass_fraction),
        "deviation": dev, "tolerance": tol, "within": within,
    }
