"""The test time of the full shock tube: claims R2, R3 and S2 recomputed within it.

The production scene is a shortened tube. The shock-tube study
(:func:`shockbed.studies.shock_tube.claim_windows`) says, per claim and probe, how long
the short scene stays the full tube; :func:`apply_test_windows` re-reads the runs'
traces and recomputes the claims' levels within that window, and :func:`windowed` is how
a check reads them.
"""
from __future__ import annotations

import pandas as pd

from ..constants import DEEP_DEPTH_MM, FIG03_DEPTH_MM
from ..metrics import max_overpressure, reflection_metrics
from .ledger import near_depth, study_of


def windowed(r: pd.DataFrame, col: str, cid: str) -> tuple[pd.Series, str]:
    """Values of ``col`` within the claim's test-time window, and a note saying which.

    :func:`apply_test_windows` adds ``{col}_tw`` (the value within the window the full
    shock tube leaves) and ``tw_note_{cid}``; without them the 3 ms window holds.
    """
    if f"{col}_tw" in r and r[f"{col}_tw"].notna().all() and len(r):
        note = str(r[f"tw_note_{cid}"].iloc[0]) if f"tw_note_{cid}" in r else ""
        return r[f"{col}_tw"].astype(float), note
    return r[col].astype(float), ""


def _window_note(window: pd.Series) -> str:
    """The ledger note of one claim window (a row of the shock-tube study's table)."""
    dep = float(window["departure_s"])
    end_ms = float(window["window_end_s"]) * 1e3
    if bool(window["short_enough"]):
        return (f"full shock tube: the short scene agrees with it (0.5 %) over the whole "
                f"window at {window['probe']} (they part at {dep * 1e3:.2f} ms, window ends "
                f"{end_ms:.2f} ms)")
    return (f"full shock tube: it parts from the short scene at {dep * 1e3:.2f} ms at "
            f"{window['probe']}, before the window ends ({end_ms:.2f}"
            f" ms): evaluated within the {float(window['test_time_s']) * 1e3:.2f} ms the tube "
            "leaves, where the short scene is the tube to 0.5 %")


def apply_test_windows(table: pd.DataFrame, windows: pd.DataFrame, datasets, levels=None):
    """Recompute the levels of claims R2, R3, S2 within the test time of the full tube.

    Parameters
    ----------
    table : pandas.DataFrame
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
        ``table`` with ``C_E_tw`` (rows at 37 and 138 mm), ``dp_T3_max_Pa_tw``,
        ``dp_T4_max_Pa_tw`` (rows at 138 mm) and the notes ``tw_note_R2``,
        ``tw_note_R3``, ``tw_note_dp_T3``/``T4`` (the S2 window) added. Within the
        window the short scene equals the tube to the study's threshold, so these
        are the full tube's values to that accuracy.
    """
    out = table.copy()
    if windows is None or windows.empty or out.empty:
        return out
    levels = list(levels) if levels is not None else ["full"] * len(list(datasets))
    by_key = {(ds.attrs["material"], float(ds.attrs["depth_mm"])): ds
              for ds, lv in zip(datasets, levels) if lv == "full"}
    prod = (study_of(out).isin(["", "production"]) if "study" in out
            else pd.Series(True, out.index))

    def run_of(i):
        return by_key.get((out.at[i, "material"], float(out.at[i, "depth_mm"])))

    for cid, depth in (("R2", FIG03_DEPTH_MM), ("R3", DEEP_DEPTH_MM)):
        w = windows[(windows["claim"] == cid) & (windows["probe"] == "G")]
        if w.empty:
            continue
        w = w.iloc[0]
        for i in out.index[prod & near_depth(out["depth_mm"], depth)]:
            if (ds := run_of(i)) is not None:
                out.loc[i, "C_E_tw"] = reflection_metrics(ds, float(w["test_time_s"]))["C_E"]
        out[f"tw_note_{cid}"] = _window_note(w)
    deep = out.index[prod & near_depth(out["depth_mm"], DEEP_DEPTH_MM)]
    for _, w in windows[windows["claim"] == "S2"].iterrows():
        col = f"dp_{w['probe']}_max_Pa"
        for i in deep:
            if (ds := run_of(i)) is not None:
                out.loc[i, f"{col}_tw"] = max_overpressure(ds, w["probe"], float(w["test_time_s"]))
        out[f"tw_note_{w['probe']}"] = _window_note(w)
    return out
