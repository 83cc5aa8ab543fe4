"""The claims on the deformable-skeleton level: the compaction observations C1-C7 of
section 4.3 and X1, the T4 spike the rigid model cannot give.

Each check is registered with :func:`shockbed.claims.ledger.claim` and reads the
deformable rows of one skeleton stiffness (and, C3 and X1, the rigid model's rows);
:func:`compaction_claims` evaluates them all, for the ledger at the default stiffness
and for the compaction study at each. Where each statement and threshold comes from:
docs/claims.md; the thresholds were fixed before any deformable run.
"""
from __future__ import annotations

import math

import pandas as pd

from ..constants import DEEP_DEPTH_MM, FIG03_DEPTH_MM, TEST_TIME_S
from .ledger import (MISSING, NOT_TESTABLE, absent_columns, as_bool, at_depth,
                     check_one_stiffness, claim, deformable_ids, evaluate, fmt, lacking_row,
                     ledger_row, missing_row, outcome_of, production_runs)

C1_MIN_DELAY_S = 1e-4     # C1: N2's delay > 0.1 ms ...
C1_FACTOR = 2.0           # ... and more than twice N4's
C3_SLOPE_TOL = 0.05       # C3: T4 slopes "agree" within 5 % ...
C3_WIDE_TOL = 0.10        # ... or, the other reading, within 10 %
C4_TOL = 0.03             # C4: within 3 % (N2 at L = 37 mm, "near location A")
X1_RATIO = 2.0            # X1: T4/T3 overpressure "more than twice"
T3_MM = 18.0              # X1: T3 is 18 mm above the end-wall (the paper): in the layer below


# ------------------------------------------------------- the T4 spike (X1)
def _x1_ratios(table: pd.DataFrame | None) -> pd.DataFrame:
    """Rows of N2 and N4 with T3 in the layer and a T4/T3 ratio (claim X1)."""
    if table is None or absent_columns(table, ["material", "depth_mm", "T4_T3_ratio_max"]):
        return pd.DataFrame(columns=["material", "depth_mm", "T4_T3_ratio_max"])
    r = table[table["material"].isin(["N2", "N4"]) & (table["depth_mm"].astype(float) > T3_MM)]
    return r.dropna(subset=["T4_T3_ratio_max"]).sort_values(["material", "depth_mm"])


def _ratio_text(r: pd.DataFrame) -> str:
    return ", ".join(f"{m} L={d:g}: {v:.2f}" for m, d, v in
                     zip(r["material"], r["depth_mm"], r["T4_T3_ratio_max"]))


@claim("X1", needs=("rigid", "deformable"))
def check_X1(rigid: pd.DataFrame, deformable: pd.DataFrame | None = None) -> dict:
    """X1: the measured T4 spike (T4 - p1 at least twice T3 - p1), tested on the
    deformable-skeleton level; the rigid model's ratio is kept in the notes.

    Parameters
    ----------
    rigid : pandas.DataFrame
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
    rigid_ratios = _x1_ratios(production_runs(rigid) if rigid is not None else None)
    rigid_max = rigid_ratios["T4_T3_ratio_max"].max() if len(rigid_ratios) else math.nan
    rigid_note = ("the paper says the filtration model does not reproduce the spike: rigid "
                  f"max ratio {fmt(rigid_max, '.2f')}"
                  + (f" ({'reaches' if rigid_max >= X1_RATIO else 'below'} {X1_RATIO:g}; "
                     f"{_ratio_text(rigid_ratios)})" if len(rigid_ratios) else " (no rigid rows)"))
    if deformable is None or len(deformable) == 0:
        test = ("none: the rigid-skeleton model has no compaction wave; the simulated max "
                "T4/T3 overpressure ratio (0 <= t <= 3 ms, T3 >= 10 % of p5 - p1) is reported")
        return ledger_row("X1", _ratio_text(rigid_ratios), test, NOT_TESTABLE,
                          "expected not to be reproduced by construction (fixed particles, "
                          "eq. [10]); " + rigid_note,
                          headline=f"rigid max {fmt(rigid_max, '.2f')}")
    test = (f"deformable level: for N2 or N4 at some depth with T3 (18 mm) in the layer, max "
            f"over 0-3 ms of (T4 - p1)/(T3 - p1), where T3 - p1 >= 10 % of p5 - p1, is >= "
            f"{X1_RATIO:g}")
    r = _x1_ratios(deformable)
    if r.empty:
        return missing_row("X1", test, "no deformable N2/N4 run with T3 in the layer; "
                           + rigid_note)
    k = r["T4_T3_ratio_max"].astype(float).idxmax()
    best = float(r.loc[k, "T4_T3_ratio_max"])
    ok = best >= X1_RATIO
    mat, depth = r.loc[k, "material"], r.loc[k, "depth_mm"]
    notes = [f"deformable max {best:.2f} ({mat} L={depth:g})",
             _x1_increments(deformable, rigid, ok), _x1_screened(deformable), rigid_note]
    row = ledger_row("X1", _ratio_text(r), test, outcome_of(ok),
                     "; ".join(n for n in notes if n),
                     headline=f"max {best:.2f} ({mat} {depth:g} mm)")
    inc, inc_row = _x1_largest_increment(deformable)
    row["readings"] = {"overpressure ratio": row["outcome"],
                       **({"increments ratio": outcome_of(inc >= X1_RATIO)}
                          if inc_row is not None else {})}
    return row


def _x1_screened(table: pd.DataFrame) -> str:
    """The note of X1's diagnostic (never a claim): the largest ratio with T4 read as
    p + kappa sigma (``X1_screened_ratio_{kappa}``) for each kappa, N2/N4 with T3 in the layer."""
    r = table[table["material"].isin(["N2", "N4"]) & (table["depth_mm"].astype(float) > T3_MM)]
    cols = sorted(c for c in r.columns if c.startswith("X1_screened_ratio_"))
    parts = []
    for c in cols:
        v = r[c].astype(float)
        if v.notna().any():
            k = v.idxmax()
            parts.append(f"kappa {c.rsplit('_', 1)[1]}: {v[k]:.2f} ({r.loc[k, 'material']} "
                         f"{float(r.loc[k, 'depth_mm']):g} mm)")
    return ("diagnostic, not a claim: with T4 read as p + kappa sigma (a screen letting a "
            "share kappa of the grain stress through) the largest ratio is "
            + ", ".join(parts)) if parts else ""


def _x1_largest_increment(table: pd.DataFrame | None):
    """(largest T4_T3_increment_ratio of N2/N4 with T3 in the layer, its row) or (NaN, None)."""
    if table is None or "T4_T3_increment_ratio" not in table:
        return math.nan, None
    r = table[table["material"].isin(["N2", "N4"]) & (table["depth_mm"].astype(float) > T3_MM)]
    r = r.dropna(subset=["T4_T3_increment_ratio"])
    if r.empty:
        return math.nan, None
    k = r["T4_T3_increment_ratio"].astype(float).idxmax()
    return float(r.loc[k, "T4_T3_increment_ratio"]), r.loc[k]


def _x1_increments(deformable: pd.DataFrame, rigid: pd.DataFrame | None, ok: bool) -> str:
    """X1's increments reading (dT4 over the T4 spike against dT3 over the same interval)
    for the notes, with the rigid model's value beside it; empty without the column."""
    if "T4_T3_increment_ratio" not in deformable:
        return ""
    best, row = _x1_largest_increment(deformable)
    if row is None:
        return "increments reading: no N2/N4 run with a T4 spike"
    ok_i = best >= X1_RATIO
    text = (f"increments reading (rise of T4 over its spike, from 10 % of its first maximum "
            f"to the maximum, against T3's rise over the same interval): max {best:.2f} "
            f"({row['material']} L={row['depth_mm']:g}), {outcome_of(ok_i)}"
            + (" (the same verdict)" if ok_i == ok else " (differs)"))
    rigid_best, rigid_row = _x1_largest_increment(
        production_runs(rigid) if rigid is not None else None)
    if rigid_row is not None:
        text += (f"; the rigid model's max {rigid_best:.2f} ({rigid_row['material']} "
                 f"L={rigid_row['depth_mm']:g})"
                 + (": this reading does not single out the compaction wave"
                    if rigid_best >= X1_RATIO else ""))
    return text


# ------------------------------------------------- compaction (deformable level)
def _c_lacking(cid: str, test: str, r: pd.DataFrame | None, cols) -> dict | None:
    """The "missing input" row of a compaction claim without deformable rows or columns."""
    if r is None or len(r) == 0:
        return missing_row(cid, test, "no deformable-skeleton runs")
    return lacking_row(cid, test, r, cols)


def _sections(r: pd.DataFrame, window: bool) -> pd.Series:
    """Rows with a T4 linear section; ``window``: only those whose origin lies within the
    3 ms test time (the part of the record the paper's traces show)."""
    found = (as_bool(r["linear_found"]) & r["origin_s"].notna() & r["slope_Pa_s"].notna())
    if window:
        found &= r["origin_s"].astype(float) <= TEST_TIME_S
    return found


@claim("C1", needs=("deformable",))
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
    r = at_depth(deformable, DEEP_DEPTH_MM).set_index("material")
    if not {"N2", "N4"} <= set(r.index):
        return missing_row("C1", test, "deformable N2 and N4 runs at L = 138 +- 2 mm needed")
    d2, d4 = (float(r.loc[m, "compaction_delay_s"]) for m in ("N2", "N4"))
    if not (math.isfinite(d2) and math.isfinite(d4)):
        return missing_row("C1", test, f"compaction front or transmitted wave not detected "
                           f"(delays N2 {fmt(d2)} s, N4 {fmt(d4)} s)")
    ok = d2 > C1_MIN_DELAY_S and d2 > C1_FACTOR * abs(d4)
    ok_signed = d2 > C1_MIN_DELAY_S and d2 > C1_FACTOR * d4
    sim = "; ".join(
        f"{m}: transmitted {float(r.loc[m, 'T4_arrival_s']) * 1e3:.3f} ms, compaction "
        f"{float(r.loc[m, 'compaction_arrival_s']) * 1e3:.3f} ms, delay "
        f"{float(r.loc[m, 'compaction_delay_s']) * 1e3:+.3f} ms" for m in ("N2", "N4"))
    early = [m for m, d in (("N2", d2), ("N4", d4)) if d < 0]
    readings = {"arrival 5 %": outcome_of(ok), "arrival 5 %, signed": outcome_of(ok_signed)}
    notes = [f"signed reading (N2's delay > {C1_FACTOR:g} x N4's signed delay): "
             f"{outcome_of(ok_signed)}"
             + (" (the same verdict)" if ok == ok_signed else " (differs: the verdict rests "
                "on the reading)")]
    for frac in (20, 50):
        col = f"compaction_delay_{frac}_s"
        if col in r.columns:
            e2, e4 = (float(r.loc[m, col]) for m in ("N2", "N4"))
            if math.isfinite(e2) and math.isfinite(e4):
                ok_f = e2 > C1_MIN_DELAY_S and e2 > C1_FACTOR * abs(e4)
                readings[f"arrival {frac} %"] = outcome_of(ok_f)
                notes.append(f"arrivals at {frac} % of p5 - p1: delay N2 {e2 * 1e3:+.3f} ms, N4 "
                             f"{e4 * 1e3:+.3f} ms, {outcome_of(ok_f)}"
                             + (" (the same verdict)" if ok_f == ok else " (differs)"))
            else:
                readings[f"arrival {frac} %"] = MISSING
                notes.append(f"arrivals at {frac} % of p5 - p1: a wave does not rise so far "
                             f"within the record (delay N2 {fmt(e2 * 1e3, '+.3f')} ms, N4 "
                             f"{fmt(e4 * 1e3, '+.3f')} ms)")
    if early:
        notes.append(f"the compaction front reaches the end-wall before the transmitted wave "
                     f"in {', '.join(early)}")
    row = ledger_row("C1", sim, test, outcome_of(ok), "; ".join(notes),
                     headline=f"delay N2 {d2 * 1e3:+.2f} ms, N4 {d4 * 1e3:+.2f} ms")
    row["readings"] = readings       # the study's table: one row per reading
    return row


@claim("C2", needs=("deformable",))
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
        return missing_row("C2", test, "no deformable run with a T4 linear section within 3 ms")
    s_all, bad_all = verdict(False)

    def cases(b):
        return ", ".join(f"{m} L={d:g} (T5 max {t * 1e3:.2f} ms, origin {o * 1e3:.2f} ms)"
                         for m, d, t, o in zip(b["material"], b["depth_mm"],
                                               b["T5_max_time_s"], b["origin_s"]))

    sim = f"{len(s) - len(bad)}/{len(s)} cases hold" + (f"; failing: {cases(bad)}" if len(bad)
                                                         else "")
    late = s_all[s_all["origin_s"].astype(float) > TEST_TIME_S]
    ok_all = bad_all.empty
    readings = {"own origin, sections within 3 ms": outcome_of(bad.empty),
                "own origin, every section": outcome_of(ok_all)}
    notes = [f"reading with every section of the record (origins after 3 ms too): "
             f"{len(s_all) - len(bad_all)}/{len(s_all)} hold, "
             f"{outcome_of(ok_all)}"
             + (" (the same verdict)" if ok_all == bad.empty else " (differs)")]
    if len(late):
        notes.append("sections starting after the test time (not counted): " + ", ".join(
            f"{m} L={d:g} {o * 1e3:.2f} ms" for m, d, o in
            zip(late["material"], late["depth_mm"], late["origin_s"])))
    if "T5_global_max_time_s" in s.columns and s["T5_global_max_time_s"].notna().all():
        # "the maximum of T5" read as the largest value over 0-3 ms (T5_max_time_s is the
        # onset of the first maximum: the plateau's later ringing peaks are nearly as high)
        bad_g = s[s["T5_global_max_time_s"].astype(float) > s["origin_s"].astype(float)]
        readings["own origin, largest T5 over 0-3 ms"] = outcome_of(bad_g.empty)
        notes.append(f"reading with the largest T5 over 0-3 ms instead of the first maximum: "
                     f"{len(s) - len(bad_g)}/{len(s)} hold, "
                     f"{outcome_of(bad_g.empty)}"
                     + (" (the same verdict)" if bad_g.empty == bad.empty else " (differs)"))
    if "T4_meets_reference_s" in r.columns:
        # the paper's own origin: "where gas pressures for the calculated and the
        # experimental signals are the same", the deformable T4 meeting the rigid one
        m = r[r["T4_meets_reference_s"].notna()]
        bad_m = m[m["T5_max_time_s"].astype(float) > m["T4_meets_reference_s"].astype(float)]
        readings["paper's origin (T4 meets the rigid T4)"] = outcome_of(len(m) > 0 and
                                                                       bad_m.empty)
        notes.append(f"reading with the paper's origin (where the deformable T4 meets the "
                     f"rigid T4): {len(m) - len(bad_m)}/{len(m)} hold, "
                     f"{outcome_of(len(m) > 0 and bad_m.empty)}"
                     + (" (the same verdict)" if (len(m) > 0 and bad_m.empty) == bad.empty
                        else " (differs)")
                     + (f"; never meet: {len(r) - len(m)} cases" if len(r) > len(m) else ""))
    no_sec = r[~_sections(r, False)]
    if len(no_sec):
        notes.append("no section: " + ", ".join(f"{m} L={d:g}" for m, d in
                                                zip(no_sec["material"], no_sec["depth_mm"])))
    row = ledger_row("C2", sim, test, outcome_of(bad.empty), "; ".join(notes),
                     headline=f"{len(s) - len(bad)}/{len(s)} cases")
    row["readings"] = readings
    return row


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


def _c3_rigid_section(d: pd.DataFrame, g: pd.DataFrame, tol: float = C3_SLOPE_TOL) -> list:
    """(depth, agrees within ``tol``, text) of one material from the deformable T4's
    least-squares rate over the rigid model's section against the rigid rate over it (the
    test's reading; depths where the rigid section starts within the test time)."""
    compared = []
    for _, row in d.sort_values("depth_mm").iterrows():
        ref, rate = float(row["reference_rate_Pa_s"]), float(row["slope_on_reference_Pa_s"])
        origin = float(row["reference_origin_s"])
        if not (math.isfinite(ref) and math.isfinite(rate) and origin <= TEST_TIME_S):
            continue
        rel = rate / ref - 1.0
        depth = round(float(row["depth_mm"]), 6)
        compared.append((depth, abs(rel) <= tol, f"{depth:g} {rel:+.1%}"))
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
    f"rigid section, tolerance {C3_WIDE_TOL:.0%}":
        lambda d, g: _c3_rigid_section(d, g, C3_WIDE_TOL),
    "own sections within 3 ms, one-sided depths differ":
        lambda d, g: _c3_own_sections(d, g, True, True),
    "own sections within 3 ms, one-sided depths skipped":
        lambda d, g: _c3_own_sections(d, g, True, False),
    "own sections, every section of the record":
        lambda d, g: _c3_own_sections(d, g, False, True),
}


@claim("C3", needs=("deformable", "rigid"))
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
    if (lacking := lacking_row("C3", test, rigid, cols[:5])) is not None:
        return lacking
    results = {k: {} for k in C3_READINGS}
    for mat, d in deformable.groupby("material"):
        g = rigid[rigid["material"] == mat]
        for name, compare in C3_READINGS.items():
            results[name][mat] = _c3_material(compare(d, g))
    main = results["test"]
    tested = {m: v for m, v in main.items() if v[2] != "no depth with a section"}
    if not tested:
        return missing_row("C3", test, "no depth with a rigid T4 section within 3 ms")

    def lstar(v):
        return f"{v[0]:g} mm" if v[0] is not None and v[1] else (
            "none" if v[0] is None else f"none (agrees down to {v[0]:g} mm, the shallowest)")

    ok = all(v[1] for v in tested.values())
    sim = "; ".join(f"{m}: L* {lstar(v)}; rate deformable/rigid - 1 at {v[2]}"
                    for m, v in tested.items())
    notes = []
    readings = {f"rigid section, tolerance {C3_SLOPE_TOL:.0%}": outcome_of(ok)}
    for name in list(C3_READINGS)[1:]:
        other = {m: v for m, v in results[name].items() if v[2] != "no depth with a section"}
        ok_o = bool(other) and all(v[1] for v in other.values())
        readings[name] = outcome_of(ok_o)
        notes.append(f"reading '{name}': {outcome_of(ok_o)}"
                     + (" (the same verdict)" if ok_o == ok else " (differs)") + "; L* "
                     + ", ".join(f"{m} {lstar(v)}" for m, v in other.items()))
    row = ledger_row("C3", sim, test, outcome_of(ok), "; ".join(notes),
                     headline="L* " + ", ".join(f"{m} {lstar(v)}" for m, v in tested.items()))
    # L* per material for the study's figure (NaN: none under the test's reading)
    row["l_star_mm"] = {m: (v[0] if v[0] is not None and v[1] else math.nan)
                        for m, v in main.items()}
    row["readings"] = readings
    return row


@claim("C4", needs=("deformable",))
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
    # "near location A": N2 at L = 37 mm, the depth of the paper's figure 3
    r = at_depth(deformable[deformable["material"] == "N2"], FIG03_DEPTH_MM)
    if r.empty:
        return missing_row("C4", test, "no deformable N2 run at L = 37 +- 2 mm")
    r = r.iloc[0]
    t5, t4, p5, p1 = (float(r[c]) for c in ("T5_late_mean_Pa", "T4_late_mean_Pa", "p5", "p1"))
    if not (math.isfinite(t5) and math.isfinite(t4)):
        return missing_row("C4", test, "the record ends before 6 ms")
    devs = (t5 / t4 - 1.0, t5 / p5 - 1.0, t4 / p5 - 1.0)
    ok = all(abs(v) <= C4_TOL for v in devs)
    gauge = [(t5 - t4) / (p5 - p1), (t5 - p5) / (p5 - p1), (t4 - p5) / (p5 - p1)]
    ok_g = all(abs(v) <= C4_TOL for v in gauge)
    sim = (f"T5 {t5 / 1e5:.4f} bar, T4 {t4 / 1e5:.4f} bar, p5 {p5 / 1e5:.4f} bar: T5/T4 - 1 "
           f"{devs[0]:+.2%}, T5/p5 - 1 {devs[1]:+.2%}, T4/p5 - 1 {devs[2]:+.2%}")
    notes = (f"reading on the overpressure scale (differences within 3 % of p5 - p1): "
             f"{', '.join(f'{v:+.2%}' for v in gauge)}, {outcome_of(ok_g)}"
             + (" (the same verdict)" if ok_g == ok else " (differs)"))
    return ledger_row("C4", sim, test, outcome_of(ok), notes,
                      headline=f"T5/p5 {t5 / p5:.3f}, T4/p5 {t4 / p5:.3f}")


# ---------------------------------------- after the maximum: relaxation and residue
C5_SETTLED = 0.05         # C5: T5 - T4 below 5 % of p5 - p1 ...
C5_RENEWED = 0.5          # ... and never again above half its value at the maximum
C6_EXCESS = 0.01          # C6: deformable T4 above the rigid by more than 1 % of p5 - p1
C5_CASES = (("N2", FIG03_DEPTH_MM), ("N2", DEEP_DEPTH_MM), ("N4", FIG03_DEPTH_MM),
            ("N4", DEEP_DEPTH_MM))
C7_STRONG = ("N2", "N4", "N5")   # the small-tau_p materials (claim T2)
C7_WEAK = ("N1", "N3")


def _case(deformable: pd.DataFrame, material: str, depth: float):
    """The row of one material at one depth (+- the ledger's tolerance), or None."""
    r = at_depth(deformable[deformable["material"] == material], depth)
    return None if r.empty else r.iloc[0]


@claim("C5", needs=("deformable",))
def check_C5(deformable: pd.DataFrame) -> dict:
    """C5: after the first T5 maximum the grain stress at the wall relaxes for good (T5 -
    T4 below 5 % of p5 - p1 before 6 ms, never again above half its value at the
    maximum) while the porosity at the wall rises (N2 and N4, L = 37 and 138 mm).

    The renewed pulse is the largest T5 - T4 after it first fell below half its value at
    the maximum (``T5_gap_renewed_ratio``); the porosity rise is the wall cell's from the
    maximum to the settled time (or the end of the record, ``wall_eps_rise``).
    """
    test = (f"N2 and N4 at L = 37 and 138 mm: after the first T5 maximum, T5 - T4 falls "
            f"below {C5_SETTLED:.0%} of p5 - p1 before 6 ms and never again exceeds "
            f"{C5_RENEWED:g} of its value at the maximum; the end-wall porosity rises")
    cols = ["material", "depth_mm", "T5_gap_at_max_Pa", "T5_gap_settled_s",
            "T5_gap_renewed_ratio", "wall_eps_rise"]
    if (lacking := _c_lacking("C5", test, deformable, cols)) is not None:
        return lacking
    parts, oks, no_porosity = [], [], []
    for mat, depth in C5_CASES:
        row = _case(deformable, mat, depth)
        if row is None:
            return missing_row("C5", test, f"no deformable {mat} run at L = {depth:g} +- 2 mm")
        settled, renewed, rise = (float(row[c]) for c in
                                  ("T5_gap_settled_s", "T5_gap_renewed_ratio", "wall_eps_rise"))
        relaxes = math.isfinite(settled) and not renewed > C5_RENEWED
        if not math.isfinite(rise):
            no_porosity.append(f"{mat} L={depth:g}")
        oks.append(relaxes and rise > 0.0)
        parts.append(f"{mat} L={depth:g}: settled {fmt(settled * 1e3, '.2f')} ms, renewed "
                     f"pulse {fmt(renewed, '.2f')} of the first, wall porosity "
                     f"{fmt(rise, '+.4f')}")
    if no_porosity:
        return missing_row("C5", test, "no end-wall porosity (wall_porosity) in the run files "
                           "of " + ", ".join(no_porosity) + "; " + "; ".join(parts))
    ok = all(oks)
    worst = max(float(_case(deformable, m, d)["T5_gap_renewed_ratio"]) for m, d in C5_CASES)
    return ledger_row("C5", "; ".join(parts), test, outcome_of(ok), "",
                      headline=f"largest renewed pulse {fmt(worst, '.2f')} of the first")


@claim("C6", needs=("deformable",))
def check_C6(deformable: pd.DataFrame) -> dict:
    """C6: the "residual" effect: at L = 138 mm the deformable T4 lies above the rigid
    model's over the rigid T4's linear section, by more than 1 % of p5 - p1, for N2 and
    N4 (the mean over the fixed window 1-3 ms is the other reading, in the notes).
    """
    test = (f"N2 and N4 at L = 138 mm: mean of T4 deformable - T4 rigid over the rigid T4's "
            f"linear section > {C6_EXCESS:.0%} of p5 - p1")
    cols = ["material", "depth_mm", "T4_excess_on_reference_Pa", "T4_excess_window_Pa",
            "p5", "p1"]
    if (lacking := _c_lacking("C6", test, deformable, cols)) is not None:
        return lacking
    rows = {m: _case(deformable, m, DEEP_DEPTH_MM) for m in ("N2", "N4")}
    if any(r is None for r in rows.values()):
        return missing_row("C6", test, "deformable N2 and N4 runs at L = 138 +- 2 mm needed")

    def excess(col):
        return {m: float(r[col]) / (float(r["p5"]) - float(r["p1"])) for m, r in rows.items()}

    main, window = excess("T4_excess_on_reference_Pa"), excess("T4_excess_window_Pa")
    if not all(math.isfinite(v) for v in main.values()):
        return missing_row("C6", test, "no rigid T4 linear section at L = 138 mm")
    ok = all(v > C6_EXCESS for v in main.values())
    ok_w = all(v > C6_EXCESS for v in window.values())
    sim = ", ".join(f"{m}: {float(rows[m]['T4_excess_on_reference_Pa']) / 1e3:+.2f} kPa "
                    f"({v:+.2%} of p5 - p1)" for m, v in main.items())
    notes = ("reading with the mean over 1-3 ms: " + ", ".join(
        f"{m} {float(rows[m]['T4_excess_window_Pa']) / 1e3:+.2f} kPa" for m in rows)
        + f", {outcome_of(ok_w)}" + (" (the same verdict)" if ok_w == ok else " (differs)"))
    row = ledger_row("C6", sim, test, outcome_of(ok), notes,
                     headline=", ".join(f"{m} {v:+.2%}" for m, v in main.items()))
    row["readings"] = {"over the rigid T4's section": row["outcome"],
                       "over 1-3 ms": outcome_of(ok_w)}
    return row


@claim("C7", needs=("deformable",))
def check_C7(deformable: pd.DataFrame) -> dict:
    """C7: the compaction wave's effect on T4 (largest |T4 deformable - T4 rigid| over
    0-3 ms) is larger for each of N2, N4, N5 than for each of N1, N3, at L = 37 and 138 mm.
    """
    test = (f"at L = 37 and 138 mm: max over 0-3 ms of |T4 deformable - T4 rigid| larger for "
            f"each of {', '.join(C7_STRONG)} than for each of {', '.join(C7_WEAK)}")
    cols = ["material", "depth_mm", "T4_effect_max_Pa"]
    if (lacking := _c_lacking("C7", test, deformable, cols)) is not None:
        return lacking
    parts, oks = [], []
    for depth in (FIG03_DEPTH_MM, DEEP_DEPTH_MM):
        effect = {}
        for mat in C7_STRONG + C7_WEAK:
            row = _case(deformable, mat, depth)
            if row is None or not math.isfinite(float(row["T4_effect_max_Pa"])):
                return missing_row("C7", test, f"no deformable {mat} run (with T4) at "
                                   f"L = {depth:g} +- 2 mm")
            effect[mat] = float(row["T4_effect_max_Pa"])
        oks.append(min(effect[m] for m in C7_STRONG) > max(effect[m] for m in C7_WEAK))
        ranked = sorted(effect, key=effect.get, reverse=True)
        parts.append(f"L={depth:g}: " + ", ".join(f"{m} {effect[m] / 1e3:.2f}" for m in ranked)
                     + " kPa")
    return ledger_row("C7", "; ".join(parts), test, outcome_of(all(oks)), "",
                      headline=" / ".join(p.split(": ")[1].split(",")[0] for p in parts))


def compaction_ids() -> list[str]:
    """Ids of the claims on the deformable-skeleton level, in the order of
    :func:`compaction_claims`: the compaction observations (C1, C2, ..., ledger order),
    then X1 (the compaction study's table lists them so)."""
    ids = deformable_ids()
    return [cid for cid in ids if cid != "X1"] + [cid for cid in ids if cid == "X1"]


def compaction_claims(deformable: pd.DataFrame | None, rigid: pd.DataFrame | None) -> list[dict]:
    """Ledger rows of the claims on the deformable-skeleton level (:func:`compaction_ids`:
    C1-C7, X1).

    The ledger evaluates the same checks with the deformable production rows and the
    rigid production rows; the compaction study calls this once per skeleton stiffness.

    Parameters
    ----------
    deformable : pandas.DataFrame or None
        :func:`shockbed.metrics.run_metrics` rows of deformable runs (one stiffness);
        empty or None: C1-C7 are "not evaluated (missing input)" and X1 is the rigid
        model's "not testable" row.
    rigid : pandas.DataFrame or None
        Rows of the rigid model for the same cases (C3's reference, X1's notes).

    Returns
    -------
    list of dict
        Ledger rows, with a ``headline`` key (the number behind the verdict).
    """
    check_one_stiffness(deformable)
    return evaluate(compaction_ids(), {"deformable": deformable, "rigid": rigid})
