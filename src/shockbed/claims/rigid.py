"""The claims on the paper's (rigid-skeleton) model: Table 1 (T1, T2), the trace at G
(G1, G2), the reflection coefficients (R1-R3), the side-wall traces in the layer (S1, S2
and its readings S2a, S2t), the end-wall T4 (E1, E2) and the model itself (M1, M2).

Each check is registered with :func:`shockbed.claims.ledger.claim`; where each statement
and threshold comes from: docs/claims.md. The thresholds below are fixed before any
result is seen.
"""
from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping

import numpy as np
import pandas as pd

from ..constants import DEEP_DEPTH_MM, FIG03_DEPTH_MM, TEST_TIME_S
from ..materials import carman_kozeny_f
from ..scene import canonical_json
from .digitised import figure_number, score_digitised
from .ledger import (DEPTH_TOL, NEEDS_DIGITISED, as_bool, at_depth, claim, fmt, lacking_row,
                     ledger_row, missing_row, outcome_of, production_runs, strictly, study_of,
                     with_values)
from .windows import windowed

C_E_BAND = (0.97, 1.03)   # R2
LOW_F_MM2 = 5e-4          # R3: "low permeability" = N4, N5 (f < 5e-4 mm2)
S1_MIN_RISE_S = 2e-5      # S1: 10 samples at the paper's 500 kHz
S2_N2_TOL = 0.10          # S2: N2 within 10 % of p5 - p1
S2_RATIO = (0.35, 0.65)   # S2: N4/N2
S2_ABSOLUTE_PA = 2.3e5    # S2a: the text's 2.3 bar read as absolute
M1_TOL = {"C_R": 0.05, "C_E": 0.05, "slope_Pa_s": 0.05}   # abs, rel, rel
M1_EPS_REL = (0.05, 0.15)  # a porosity perturbation of "about 10 %"
MU_TAU = 1.71e-5          # Pa s, [13] at 273 K, used by the paper for tau_p
EPS_TOL_T1, F_TOL_T1, TAU_TOL_T2 = 0.01, 0.15, 0.05
TAU_QUOTED = {"N1": 50.0, "N3": 26.0}
TAU_MAX_QUOTED = (("N2", "N4", "N5"), 8.5)
THIN_MM = 10.0 + DEPTH_TOL    # G1: layers this thin, where the end-wall echo reaches G merged
#: what the x-t field of N1 and N2 at L = 10 mm shows (tests/test_claims.py, the thin-layer
#: test; the numbers: docs/metrics.md)
THIN_LAYER_NOTE = ("C_R >= 1 at L = 10 mm is not the layer's reflection alone: in the x-t "
                   "field the end-wall echo leaves the layer right behind the reflected "
                   "shock and overtakes it 65-120 mm above the surface, below G; just above "
                   "the surface the first jump is 0.64-0.68 of P6 - P2, at G above 1")


# ------------------------------------------------------------- Table 1 claims
def _materials_frame(materials) -> pd.DataFrame:
    if materials is None:
        return None
    if isinstance(materials, (str, os.PathLike)):
        return pd.read_csv(materials)
    if isinstance(materials, pd.DataFrame):
        return materials.copy()
    return pd.DataFrame(list(materials))


@claim("T1", needs=("materials",))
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
        return missing_row("T1", test, "Table 1 rows not supplied")
    eps = (m["eps_recomputed"] if "eps_recomputed" in m
           else 1.0 - m["rho_c_g_cm3"] / m["rho_p_g_cm3"]).astype(float)
    if "f_recomputed_mm2" in m:
        f = m["f_recomputed_mm2"].astype(float)
    else:
        f = carman_kozeny_f(m["d_mm"].astype(float), m["eps_printed"].astype(float))
    de = eps - m["eps_printed"].astype(float)
    rf = f / m["f_mm2_printed"].astype(float) - 1.0
    ok = bool((de.abs() <= EPS_TOL_T1).all() and (rf.abs() <= F_TOL_T1).all())
    sim = "; ".join(f"{i}: eps {e:.3f} ({d:+.3f}), f {ff:.3g} mm2 ({r:+.0%})"
                    for i, e, d, ff, r in zip(m["id"], eps, de, f, rf))
    return ledger_row("T1", sim, test, outcome_of(ok))


@claim("T2", needs=("materials",))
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
        return missing_row("T2", test, "Table 1 rows not supplied")
    if "tau_p_s" in m:
        tau = m["tau_p_s"].astype(float)
    else:
        tau = (m["rho_p_g_cm3"].astype(float) * 1e3 * (m["d_mm"].astype(float) * 1e-3) ** 2
               / (18.0 * MU_TAU))
    tau = dict(zip(m["id"].astype(str), tau))
    ids, quoted_max = TAU_MAX_QUOTED
    if not (set(TAU_QUOTED) | set(ids)) <= set(tau):
        return missing_row("T2", test, "Table 1 rows for N1-N5 not all supplied")
    ok = all(abs(tau[k] / v - 1.0) <= TAU_TOL_T2 for k, v in TAU_QUOTED.items())
    tmax = max(tau[k] for k in ids)
    ok = ok and abs(tmax / quoted_max - 1.0) <= TAU_TOL_T2
    sim = "; ".join(f"{k}: {v:.3g} s" for k, v in tau.items())
    return ledger_row("T2", sim, test, outcome_of(ok), f"max(N2, N4, N5) = {tmax:.3g} s")


# ------------------------------------------------------------------ G trace
@claim("G1")
def check_G1(table: pd.DataFrame) -> dict:
    """G1: P_R < P6, then a rise (P_e > P_R) without a fall of more than 2 % of P6 - P2.

    Parameters
    ----------
    table : pandas.DataFrame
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
    if (lacking := lacking_row("G1", test, table, cols)) is not None:
        return lacking
    r, left_out = with_values(production_runs(table), cols[2:])
    if r.empty:
        return missing_row("G1", test, "no runs")
    found = as_bool(r["reflection_found"])
    ok = (found & (r["P_R"] < r["P6"]) & (r["P_e"] > r["P_R"])
          & (r["max_drop_frac"] <= 0.02))
    bad = r[~ok]
    sim = f"{int(ok.sum())}/{len(r)} runs satisfy it"
    notes = "; ".join(f"{m} L={d:g}: P_R/P6={fmt(a / c)}, P_e/P6={fmt(b / c)}, "
                      f"drop={fmt(x)}" for m, d, a, b, c, x in
                      zip(bad["material"], bad["depth_mm"], bad["P_R"], bad["P_e"],
                          bad["P6"], bad["max_drop_frac"]))
    extra = (f"{left_out} runs at a model level not validated for the G trace not counted"
             if left_out else "")
    thin = bad[(bad["P_R"] >= bad["P6"]) & (bad["depth_mm"].astype(float) <= THIN_MM)]
    notes = "; ".join(x for x in (("failing: " + notes) if notes else "", extra,
                                  THIN_LAYER_NOTE if len(thin) else "") if x)
    return ledger_row("G1", sim, test, outcome_of(bool(ok.all())), notes)


@claim("G2")
def check_G2(table: pd.DataFrame) -> dict:
    """G2: smoothness behind the reflected shock orders with depth and permeability.

    The smoothness measure is ``max_rate_after_R_Pa_s`` (max slope of the 0.1-ms moving
    average at G behind the reflected jump; smaller = smoother). ``rise_time_s`` is
    reported alongside but does not decide.
    """
    test = ("max_rate_after_R strictly decreases with L for every material with >= 2 "
            "depths, and strictly increases with f at every depth with >= 2 materials")
    cols = ["material", "depth_mm", "f_mm2", "max_rate_after_R_Pa_s", "rise_time_s"]
    if (lacking := lacking_row("G2", test, table, cols)) is not None:
        return lacking
    r = production_runs(table).dropna(subset=["max_rate_after_R_Pa_s"])
    parts, verdicts = [], []
    for mat, g in r.groupby("material"):
        if len(g) >= 2:
            g = g.sort_values("depth_mm")
            ok = strictly(g["max_rate_after_R_Pa_s"], increasing=False)
            verdicts.append(ok)
            parts.append(f"{mat} vs L: " + ", ".join(
                f"{d:g} mm {fmt(v)} Pa/s" for d, v in
                zip(g["depth_mm"], g["max_rate_after_R_Pa_s"])) + ("" if ok else " (FAILS)"))
    for dep, g in r.groupby("depth_mm"):
        if len(g) >= 2:
            g = g.sort_values("f_mm2")
            ok = strictly(g["max_rate_after_R_Pa_s"], increasing=True)
            verdicts.append(ok)
            parts.append(f"L={dep:g} vs f: " + ", ".join(
                f"{m} {fmt(v)}" for m, v in zip(g["material"], g["max_rate_after_R_Pa_s"]))
                + ("" if ok else " (FAILS)"))
    if not verdicts:
        return missing_row("G2", test, "no material with 2 depths and no depth with 2 materials")
    # G sits at a fixed (assumed) height, so its distance to the layer surface shrinks
    # as L grows: part of any depth trend at G is geometry
    notes = "G position is an assumption; its distance to the surface decreases with L"
    n2 = r[(r["material"] == "N2") & r["depth_mm"].isin([22.0, 84.0])]
    if len(n2) == 2:
        n2 = n2.sort_values("depth_mm")
        notes += ("; N2 22 vs 84 mm: rise time "
                  + " vs ".join(fmt(v) for v in n2["rise_time_s"]) + " s")
    return ledger_row("G2", "; ".join(parts), test, outcome_of(all(verdicts)), notes)


@claim("R1")
def check_R1(table: pd.DataFrame) -> dict:
    """R1: C_R < 1 and C_R decreasing in f at L = 37 +- 2 mm (and along an f sweep).
    """
    test = ("at L = 37 +- 2 mm: C_R < 1 for every material and C_R strictly decreasing "
            "with f across materials (and across the f-sweep runs, if any)")
    cols = ["material", "depth_mm", "f_mm2", "C_R"]
    if (lacking := lacking_row("R1", test, table, cols)) is not None:
        return lacking
    r = at_depth(production_runs(table), FIG03_DEPTH_MM).sort_values("f_mm2")
    if len(r) < 2:
        return missing_row("R1", test, "fewer than 2 materials at L = 37 +- 2 mm")
    ok = bool((r["C_R"] < 1).all()) and strictly(r["C_R"], increasing=False)
    sim = ", ".join(f"{m} (f={f:.3g}) {fmt(c)}" for m, f, c in
                    zip(r["material"], r["f_mm2"], r["C_R"]))
    notes = ""
    if "study" in table.columns:
        sw = at_depth(table[study_of(table) == "f_sweep"], FIG03_DEPTH_MM).sort_values("f_mm2")
        if len(sw) >= 2:
            ok_sw = strictly(sw["C_R"], increasing=False) and bool((sw["C_R"] < 1).all())
            ok = ok and ok_sw
            notes = "f sweep: " + ", ".join(f"f={f:.3g} {fmt(c)}"
                                            for f, c in zip(sw["f_mm2"], sw["C_R"]))
    return ledger_row("R1", sim, test, outcome_of(ok), notes)


@claim("R2")
def check_R2(table: pd.DataFrame) -> dict:
    """R2: 0.97 <= C_E <= 1.03 at L = 37 +- 2 mm within 3 ms after the reflection.
    """
    test = (f"{C_E_BAND[0]} <= C_E <= {C_E_BAND[1]} for every material at L = 37 +- 2 mm "
            "(P_e within 3 ms after the reflected jump)")
    cols = ["material", "depth_mm", "C_E"]
    if (lacking := lacking_row("R2", test, table, cols)) is not None:
        return lacking
    r, left_out = with_values(at_depth(production_runs(table), FIG03_DEPTH_MM), ["C_E"])
    if r.empty:
        return missing_row("R2", test, "no run at L = 37 +- 2 mm")
    ce, window_note = windowed(r, "C_E", "R2")
    ok = bool(((ce >= C_E_BAND[0]) & (ce <= C_E_BAND[1])).all())
    notes = [window_note] if window_note else []
    if "test_time_complete" in r and not as_bool(r["test_time_complete"]).all():
        notes.append("some traces end before t_R + 3 ms")
    if left_out:
        notes.append(f"{left_out} runs without a validated C_E not counted")
    sim = ", ".join(f"{m} {fmt(c, '.4f')}" for m, c in zip(r["material"], ce))
    return ledger_row("R2", sim, test, outcome_of(ok), "; ".join(notes))


@claim("R3")
def check_R3(table: pd.DataFrame) -> dict:
    """R3: C_E < 0.97 at L = 138 mm for the low-permeability materials (f < 5e-4 mm2).
    """
    test = (f"C_E < {C_E_BAND[0]} at L = 138 +- 2 mm for every material with "
            f"f < {LOW_F_MM2:g} mm2 (N4, N5); other materials reported")
    cols = ["material", "depth_mm", "f_mm2", "C_E"]
    if (lacking := lacking_row("R3", test, table, cols)) is not None:
        return lacking
    r, _ = with_values(at_depth(production_runs(table), DEEP_DEPTH_MM), ["C_E"])
    ce, window_note = windowed(r, "C_E", "R3")
    low = r["f_mm2"] < LOW_F_MM2
    if not low.any():
        return missing_row("R3", test, "no low-permeability run at L = 138 +- 2 mm")
    ok = bool((ce[low] < C_E_BAND[0]).all())
    sim = ", ".join(f"{m} {fmt(c, '.4f')}" for m, c in zip(r["material"], ce))
    return ledger_row("R3", sim, test, outcome_of(ok), window_note)


# ---------------------------------------------------------- inside the layer
@claim("S1")
def check_S1(table: pd.DataFrame) -> dict:
    """S1: no sharp front in T1-T3 at L = 138 mm.

    Sharpness is ``min_rise_time_T123_s``: the shortest time in which one of T1-T3 gains
    10 % of its total rise (:func:`shockbed.metrics.min_rise_time`).
    """
    test = (f"min over T1-T3 of the 10 %-rise time >= {S1_MIN_RISE_S * 1e6:g} us for every "
            "material at L = 138 +- 2 mm (20 us = 10 samples at 500 kHz)")
    cols = ["material", "depth_mm", "min_rise_time_T123_s"]
    if (lacking := lacking_row("S1", test, table, cols)) is not None:
        return lacking
    r = at_depth(production_runs(table), DEEP_DEPTH_MM).dropna(subset=["min_rise_time_T123_s"])
    if r.empty:
        return missing_row("S1", test, "no run with T1-T3 at L = 138 +- 2 mm")
    ok = bool((r["min_rise_time_T123_s"] >= S1_MIN_RISE_S).all())
    sim = ", ".join(f"{m} {fmt(v * 1e6)} us" for m, v in
                    zip(r["material"], r["min_rise_time_T123_s"]))
    return ledger_row("S1", sim, test, outcome_of(ok),
                      "also depends on the grid: a captured shock is as sharp as the mesh allows")


def _s2_levels(table: pd.DataFrame, cid: str, test: str):
    """The in-layer levels of claim S2 at L = 138 mm, or a ledger row saying what is missing.

    Returns ``(levels, p1, p5 - p1, notes)`` with ``levels[probe] = (N2, N4)``, the max
    0.1-ms mean overpressures at T3 and T4 within the test-time window (the full tube's
    window when :func:`shockbed.claims.windows.apply_test_windows` has added it).
    """
    cols = ["material", "depth_mm", "dp_T3_max_Pa", "dp_T4_max_Pa", "p5", "p1"]
    if (lacking := lacking_row(cid, test, table, cols)) is not None:
        return lacking
    r = at_depth(production_runs(table), DEEP_DEPTH_MM).set_index("material")
    if not {"N2", "N4"} <= set(r.index):
        return missing_row(cid, test, "N2 and N4 runs at L = 138 +- 2 mm needed")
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


def _s2_row(cid: str, test: str, table: pd.DataFrame, verdict, reading: str) -> dict:
    """One reading of S2: ``verdict(n2, n4, p1, ref) -> (ok, text)`` per probe."""
    got = _s2_levels(table, cid, test)
    if isinstance(got, dict):
        return got
    levels, p1, ref, notes = got
    ok, parts = True, []
    for probe, (a, b) in levels.items():
        good, text = verdict(a, b, p1, ref)
        ok = ok and good
        parts.append(f"{probe}: {text}")
    notes = [f"p1 = {p1 / 1e5:.3f} bar, p5 - p1 = {ref / 1e5:.3f} bar; {reading}"] + notes
    return ledger_row(cid, "; ".join(parts), test, outcome_of(ok), "; ".join(notes))


@claim("S2")
def check_S2(table: pd.DataFrame) -> dict:
    """S2, gauge reading: at L = 138 mm N2 reaches p5 - p1 (+-10 %), N4 about half of N2.

    "Reaches the equilibrium value" points to P5, so the 2.3 bar is read here as an
    overpressure (p5 - p1 = 2.11 bar at Ms = 1.3); :func:`check_S2a` reads it as absolute.

    Parameters
    ----------
    table : pandas.DataFrame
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
                    f"N4/N2 {fmt(ratio, '.2f')}")

    return _s2_row("S2", test, table, verdict, "the paper's 2.3 bar read as overpressure "
                   "(the 'equilibrium value' P5)")


@claim("S2a")
def check_S2a(table: pd.DataFrame) -> dict:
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

    return _s2_row("S2a", test, table, verdict, "the paper's 2.3 bar read as absolute; above "
                   "p1 the N4/N2 ratio cannot fall below p1/p_N2 (0.43 at 2.3 bar), so its "
                   "lower bound tests little under this reading")


@claim("S2t")
def check_S2t(table: pd.DataFrame) -> dict:
    """S2, the tendency: inside the long N4 sample the gas stays well below N2's level.

    "Well below" is taken as at most the upper end of "about half": N4/N2 overpressure
    ratio <= 0.65 at T3 and T4 (the ratio of overpressures; either reading of the level).
    """
    test = (f"tendency: L = 138 +- 2 mm, T3 and T4, 0 <= t <= 3 ms: N4/N2 overpressure "
            f"ratio <= {S2_RATIO[1]}")

    def verdict(a, b, p1, ref):
        ratio = b / a if a else math.nan
        return ratio <= S2_RATIO[1], f"N4/N2 overpressure {fmt(ratio, '.2f')}"

    return _s2_row("S2t", test, table, verdict, "independent of the reading of the level")


# ------------------------------------------------------------ end-wall (T4)
@claim("E1")
def check_E1(table: pd.DataFrame) -> dict:
    """E1: linear-part duration strictly increasing with L; shortest layer < 3 ms.

    Parameters
    ----------
    table : pandas.DataFrame
        Metrics table (duration_s, linear_found, linear_truncated).

    Returns
    -------
    dict
        Ledger row.
    """
    test = ("for every material with >= 2 depths where a linear section is found: duration "
            "strictly increasing with L, and < 3 ms at the shallowest depth")
    cols = ["material", "depth_mm", "duration_s", "linear_found"]
    if (lacking := lacking_row("E1", test, table, cols)) is not None:
        return lacking
    r, left_out = with_values(production_runs(table), ["linear_found"])
    parts, verdicts, notes = [], [], []
    if left_out:
        notes.append(f"{left_out} runs at a model level not validated for T4 not counted")
    for mat, g in r.groupby("material"):
        nf = g[~as_bool(g["linear_found"])]
        if len(nf):
            notes.append(f"{mat}: no linear section at L = "
                         + ", ".join(f"{d:g}" for d in nf["depth_mm"]) + " mm")
        g = g[as_bool(g["linear_found"])].sort_values("depth_mm")
        if "linear_truncated" in g and as_bool(g["linear_truncated"]).any():
            notes.append(f"{mat}: section reaches the end of the trace at L = " + ", ".join(
                f"{d:g}" for d in g.loc[as_bool(g["linear_truncated"]), "depth_mm"])
                + " mm (duration is a lower bound)")
        if len(g) < 2:
            continue
        ok = strictly(g["duration_s"], increasing=True) and g["duration_s"].iloc[0] < TEST_TIME_S
        verdicts.append(ok)
        parts.append(f"{mat}: " + ", ".join(f"{d:g} mm {v * 1e3:.2f} ms" for d, v in
                                            zip(g["depth_mm"], g["duration_s"]))
                     + ("" if ok else " (FAILS)"))
    if not verdicts:
        return missing_row("E1", test, "no material with linear sections at 2 depths; "
                           + "; ".join(notes))
    return ledger_row("E1", "; ".join(parts), test, outcome_of(all(verdicts)),
                      "; ".join(notes))


@claim("E2", needs=("table", "digitised"))
def check_E2(table: pd.DataFrame, digitised: list | None = None) -> dict:
    """E2: computed vs measured T4 rates agree beyond a depth L*.

    Parameters
    ----------
    table : pandas.DataFrame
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
    if (lacking := lacking_row("E2", test, table, cols)) is not None:
        return lacking
    r, _ = with_values(production_runs(table), ["linear_found"])
    r = r[as_bool(r["linear_found"])].sort_values(["material", "depth_mm"])
    sim = "; ".join(f"{m}: " + ", ".join(f"{d:g} mm {s:.3g} Pa/s" for d, s in
                                          zip(g["depth_mm"], g["slope_Pa_s"]))
                    for m, g in r.groupby("material"))
    sets = [d for d in (digitised or [])
            if figure_number(d.meta) in (9, 10, 11, 12, 13)
            and str(d.meta.get("panel", "")).strip().lower() == "b"
            and str(d.meta.get("series", "measured")).strip().lower() == "measured"]
    if not sets:
        return ledger_row("E2", sim or "no linear sections", test, NEEDS_DIGITISED,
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
        return ledger_row("E2", sim, test, NEEDS_DIGITISED, "; ".join(notes))
    return ledger_row("E2", sim, test, outcome_of(all(verdicts)), "; ".join(notes))


# --------------------------------------------------------------- the model
@claim("M1")
def check_M1(table: pd.DataFrame) -> dict:
    """M1: metrics change little when the porosity changes by about +-10 %.

    "Not sensitive" is taken to mean: within the paper's 5 % pressure uncertainty, i.e.
    |dC_R| <= 0.05 (C_R is already normalised), |dC_E|/C_E <= 5 % and
    |d slope|/slope <= 5 % of the T4 linear-part rate.

    Parameters
    ----------
    table : pandas.DataFrame
        Metrics table including porosity-perturbed runs (see the notes of
        :mod:`shockbed.claims`).

    Returns
    -------
    dict
        Ledger row.
    """
    test = ("eps changed by 5-15 %: |dC_R| <= 0.05, |dC_E/C_E| <= 5 %, |dslope/slope| <= 5 % "
            "(not sensitive = within the 5 % pressure uncertainty)")
    cols = ["material", "depth_mm", "eps", "C_R", "C_E", "slope_Pa_s"]
    if (lacking := lacking_row("M1", test, table, cols)) is not None:
        return lacking
    base = production_runs(table)
    if "level" in base.columns:     # the porosity runs are full-model runs: so the baseline
        base = base[base["level"].fillna("full") == "full"]
    if "study" in table.columns:
        pert = table[study_of(table) == "porosity"]
    else:
        pert = table.drop(index=base.index)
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
                     f"{float(p['eps']):.3f} ({rel_eps:+.1%}; f {fmt(f_ratio * 100, '+.0f')} %): "
                     f"C_R {float(b['C_R']):.4f} -> {float(p['C_R']):.4f} (dC_R {d_cr:+.3f}), "
                     f"C_E {float(b['C_E']):.4f} -> {float(p['C_E']):.4f} (dC_E {d_ce:+.1%}), "
                     f"slope {fmt(b['slope_Pa_s'])} -> {fmt(p['slope_Pa_s'])} Pa/s "
                     f"(dslope {fmt(d_sl * 100, '+.1f')} %)")
    if not verdicts:
        return missing_row("M1", test, "no porosity-perturbed runs (5-15 %) with a baseline")
    summary = (f"largest changes: |dC_R| {abs(largest['C_R']):.4f} (limit {M1_TOL['C_R']}), "
               f"|dC_E/C_E| {abs(largest['C_E']):.2%} (limit {M1_TOL['C_E']:.0%}), "
               f"|dslope/slope| {abs(largest['slope']):.1%} (limit {M1_TOL['slope_Pa_s']:.0%})")
    return ledger_row("M1", summary + "; " + "; ".join(parts), test, outcome_of(all(verdicts)),
                      "the Table 1 porosity scaled by 1 +- 10 % at fixed d, so the "
                      "Carman-Kozeny permeability changes too (by the f percentage shown); "
                      "full-model runs on the production grid; slope NaN = no linear section "
                      "in one of the pair (not counted)")


def _model_section(ds) -> dict | None:
    try:
        scene = json.loads(ds.attrs["scene"])
    except (KeyError, TypeError, ValueError):
        return None
    return scene.get("model") if isinstance(scene, dict) else None


@claim("M2", needs=("datasets", "levels"))
def check_M2(datasets: Iterable | None = None, levels: Iterable | None = None) -> dict:
    """M2: one model configuration (no per-material or per-depth knobs) for all runs.

    Parameters
    ----------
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
        return missing_row("M2", test, "datasets not supplied")
    models = [_model_section(ds) for ds in dss]
    if any(m is None for m in models):
        return missing_row("M2", test, "some datasets carry no scene 'model' section")
    levels = list(levels) if levels is not None else ["full"] * len(dss)
    by_level = {}
    for lv, m in zip(levels, models):
        by_level.setdefault(lv, set()).add(canonical_json(m))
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
    return ledger_row("M2", sim, test.replace("every production run", "every production run of "
                                              "one model level"),
                      outcome_of(ok), "; ".join(notes))

