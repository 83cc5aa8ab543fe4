"""One run against the rigid model's run of the same case (the deformable level's claims).

:func:`against_reference` gathers what claims C3, C6 and C7 read from a pair of runs on
the same sample grid: the rate of the run's T4 over the reference's linear section
(:func:`~.section.rate_on_reference_section`), the mean excess of its T4 over the
reference's there (the paper's "residual" effect, C6), and the largest difference of
the two T4 traces over the test time (the size of the effect, C7).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..constants import TEST_TIME_S
from .section import linear_section, rate_on_reference_section
from .signals import first_crossing, float_attr, has_probe
from .skeleton import ARRIVAL_FRACTION

#: the other reading of claim C6: the mean excess over a fixed window (s) instead of the section
EXCESS_WINDOW = (1e-3, 3e-3)


def _common_trace(ds: xr.Dataset, reference: xr.Dataset, probe: str):
    """(t, p of ds, p of reference) on the samples both runs have at the same instants."""
    t_a = np.asarray(ds["time"].values, dtype=float)
    t_b = np.asarray(reference["time"].values, dtype=float)
    t, ia, ib = np.intersect1d(t_a, t_b, return_indices=True)
    p_a = np.asarray(ds["pressure"].sel(probe=probe).values, dtype=float)[ia]
    p_b = np.asarray(reference["pressure"].sel(probe=probe).values, dtype=float)[ib]
    keep = np.isfinite(p_a) & np.isfinite(p_b)
    return t[keep], p_a[keep], p_b[keep]


def against_reference(ds: xr.Dataset, reference: xr.Dataset, probe: str = "T4",
                      test_time: float = TEST_TIME_S) -> dict:
    """What a run's ``probe`` trace adds to the reference run's (same case, same grid).

    Parameters
    ----------
    ds : xarray.Dataset
        The run (the deformable level).
    reference : xarray.Dataset
        The rigid model's run of the same case.
    probe : str
        Probe name (the end-wall T4).
    test_time : float
        End of the interval of the largest difference (s).

    Returns
    -------
    dict
        The columns of :func:`~.section.rate_on_reference_section`;
        ``T4_excess_on_reference_Pa``: the mean of (run - reference) over the
        reference's linear section (claim C6; NaN without a section);
        ``T4_excess_window_Pa``: the same mean over :data:`EXCESS_WINDOW` (C6's other
        reading);
        ``T4_effect_max_Pa``: the largest |run - reference| over 0 <= t <= test_time
        (claim C7); ``T4_meets_reference_s``: the first time the two traces cross
        after both have risen by :data:`ARRIVAL_FRACTION` of p5 - p1 (the paper's
        origin of the linear part, "where the calculated and the experimental signals
        are the same": claim C2's other reading; NaN if they never cross). NaN where
        either run lacks the probe.
    """
    out = rate_on_reference_section(ds, reference, probe)
    out.update(T4_excess_on_reference_Pa=math.nan, T4_excess_window_Pa=math.nan,
               T4_effect_max_Pa=math.nan, T4_meets_reference_s=math.nan)
    if not (has_probe(ds, probe) and has_probe(reference, probe)):
        return out
    t, p, p_ref = _common_trace(ds, reference, probe)
    window = (t >= 0.0) & (t <= test_time)
    if window.any():
        out["T4_effect_max_Pa"] = float(np.max(np.abs(p[window] - p_ref[window])))
    out["T4_meets_reference_s"] = _first_meeting(t, p, p_ref, ds)
    fixed = (t >= EXCESS_WINDOW[0]) & (t <= EXCESS_WINDOW[1])
    if fixed.any():
        out["T4_excess_window_Pa"] = float(np.mean(p[fixed] - p_ref[fixed]))
    sec = linear_section(reference, probe)
    inside = (t >= sec["origin_s"]) & (t <= sec["end_s"]) if sec["found"] else np.zeros(0, bool)
    if inside.any():
        out["T4_excess_on_reference_Pa"] = float(np.mean(p[inside] - p_ref[inside]))
    return out


def _first_meeting(t: np.ndarray, p: np.ndarray, p_ref: np.ndarray, ds: xr.Dataset) -> float:
    """First time the two traces cross once both have arrived (NaN: never)."""
    p1 = float_attr(ds, "p1", float(p[0]))
    level = ARRIVAL_FRACTION * (float_attr(ds, "p5") - p1)
    start = max(first_crossing(t, p - p1, level), first_crossing(t, p_ref - p1, level))
    if not math.isfinite(start):
        return math.nan
    diff = p - p_ref
    after = np.flatnonzero(t >= start)
    if not after.size:
        return math.nan
    sign = np.sign(diff[after])
    if sign[0] == 0.0:
        return float(t[after[0]])
    change = np.flatnonzero(sign[1:] * sign[0] <= 0.0)
    if not change.size:
        return math.nan
    k = after[change[0] + 1]
    d0, d1 = diff[k - 1], diff[k]
    return float(t[k - 1] + d0 / (d0 - d1) * (t[k] - t[k - 1]))
