"""The pressure inside the layer: sharpness of the side-wall traces and overpressures.

- :func:`min_rise_time` -- the sharpness of the side-wall traces T1-T3 (claim S1).
- :func:`max_overpressure` and :func:`overpressure_ratio` -- levels reached inside the
  layer during the test time (claims S2 and X1).
"""
from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import xarray as xr

from ..constants import TEST_TIME_S
from .skeleton import ARRIVAL_FRACTION
from .signals import (QUASI_STEADY_WINDOW, first_crossing, first_maximum, float_attr, has_probe,
                      moving_mean, moving_median, probe_trace)


def min_rise_time(
    ds: xr.Dataset,
    probes: Iterable[str] = ("T1", "T2", "T3"),
    fraction: float = 0.1,
    t_max: float | None = None,
) -> dict:
    """Sharpness of side-wall traces: shortest time to gain ``fraction`` of the rise.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    probes : iterable of str
        Probes to examine; absent probes are skipped.
    fraction : float
        Fraction of the trace's total rise (max - first value of the 5-sample moving
        median) that must be gained.
    t_max : float, optional
        Ignore samples after this time.

    Returns
    -------
    dict
        ``{probe: rise time (s)}`` for each probe present (NaN for a trace that does
        not rise) and ``"min"``: the smallest of them (NaN if none). A captured shock
        gives a time of the order of its numerical width; a spreading compression fan
        gives a much longer one.

    Notes
    -----
    The rise time is the smallest lag k*dt such that s[i + k] - s[i] >= fraction * rise
    for some i (uniform grid; exact, found by increasing k).
    """
    out = {}
    for pr in probes:
        if not has_probe(ds, pr):
            continue
        t, p = probe_trace(ds, pr)
        if t_max is not None:
            keep = t <= t_max
            t, p = t[keep], p[keep]
        s = moving_median(p)
        if s.size < 2 or not (s.max() - s[0]) > 0:
            out[pr] = math.nan
            continue
        h = fraction * float(s.max() - s[0])
        dt = float(t[1] - t[0])
        val = math.nan
        for k in range(1, s.size):
            if np.max(s[k:] - s[:-k]) >= h:
                val = k * dt
                break
        out[pr] = val
    vals = [v for v in out.values() if math.isfinite(v)]
    out["min"] = min(vals) if vals else math.nan
    return out


def max_overpressure(
    ds: xr.Dataset, probe: str, t_end: float = TEST_TIME_S, window: float = QUASI_STEADY_WINDOW
) -> float:
    """Largest quasi-steady overpressure p - p1 at ``probe`` for 0 <= t <= t_end.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema (``attrs["p1"]``; else the first sample is p1).
    probe : str
        Probe name.
    t_end : float
        End of the interval (s); t = 0 is the shock arrival at the layer surface.
    window : float
        Moving-average width (s).

    Returns
    -------
    float
        Max of the moving mean of p - p1 (Pa); NaN if the probe is absent.
    """
    if not has_probe(ds, probe):
        return math.nan
    t, p = probe_trace(ds, probe)
    p1 = float_attr(ds, "p1", float(p[0]))
    keep = (t >= 0.0) & (t <= t_end)
    if not keep.any():
        return math.nan
    seg = p[keep] - p1
    n = max(1, int(round(window / float(t[1] - t[0]))))
    return float(moving_mean(seg, n).max()) if seg.size >= n else float(seg.mean())


def _two_traces(ds: xr.Dataset, num: str, den: str):
    """(t, p of ``num``, p of ``den`` interpolated onto num's times, p1) of a run."""
    t, pn = probe_trace(ds, num)
    t2, pd_ = probe_trace(ds, den)
    return t, pn, np.interp(t, t2, pd_), float_attr(ds, "p1", float(pn[0]))


def overpressure_ratio(
    ds: xr.Dataset,
    num: str = "T4",
    den: str = "T3",
    t_end: float = TEST_TIME_S,
    min_fraction: float = 0.1,
) -> float:
    """Largest simultaneous ratio of overpressures (p_num - p1)/(p_den - p1).

    Only times 0 <= t <= t_end where the denominator's overpressure is at least
    ``min_fraction`` (p5 - p1) count (no division by a near-zero pressure).

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    num, den : str
        Probe names (claim X1: T4 over T3).
    t_end : float
        End of the interval (s).
    min_fraction : float
        Minimal denominator overpressure as a fraction of p5 - p1.

    Returns
    -------
    float
        The ratio, NaN when either probe is absent or no time qualifies.
    """
    if not (has_probe(ds, num) and has_probe(ds, den)):
        return math.nan
    t, pn, pd_, p1 = _two_traces(ds, num, den)
    return _largest_ratio(t, pn, pd_, p1, float_attr(ds, "p5"), t_end, min_fraction)


def _largest_ratio(t, pn, pd_, p1, p5, t_end, min_fraction) -> float:
    """max (pn - p1)/(pd_ - p1) over 0 <= t <= t_end where pd_ - p1 >= min_fraction (p5 - p1)."""
    floor = min_fraction * (p5 - p1) if math.isfinite(p5) else 0.0
    keep = (t >= 0.0) & (t <= t_end) & (pd_ - p1 >= max(floor, 1e-12))
    if not keep.any():
        return math.nan
    return float(np.max((pn[keep] - p1) / (pd_[keep] - p1)))


#: claim X1's diagnostic: shares of the wall's grain stress a screened T4 might see
SCREEN_SHARES = (0.05, 0.1, 0.2)


def screened_ratio(ds: xr.Dataset, share: float, den: str = "T3",
                   t_end: float = TEST_TIME_S, min_fraction: float = 0.1) -> float:
    """X1's ratio with T4 read as T4* = p + share x sigma at the end-wall (a diagnostic).

    The mechanism X1 would need if the gas pressure alone gives no spike: the paper
    cites end-wall gas signals that copy the grain stress, as if the transducer's screen
    let part of it through.  ``share`` (kappa) is that part; sigma = T5 - T4 is the
    deformable level's intergranular stress at the wall.  Never a claim: it says how
    large a screened share would have to be, not that there is one.

    Returns
    -------
    float
        max (T4* - p1)/(T3 - p1) as :func:`overpressure_ratio`; NaN for a rigid run
        (no ``wall_stress``) or without both probes.
    """
    if "wall_stress" not in ds.variables or not (has_probe(ds, "T4") and has_probe(ds, den)):
        return math.nan
    t, p4, pd_, p1 = _two_traces(ds, "T4", den)
    t_all = np.asarray(ds["time"].values, dtype=float)
    t5_all = np.asarray(ds["wall_stress"].values, dtype=float)
    ok = np.isfinite(t_all) & np.isfinite(t5_all)
    t5 = np.interp(t, t_all[ok], t5_all[ok])
    return _largest_ratio(t, p4 + share * (t5 - p4), pd_, p1, float_attr(ds, "p5"), t_end,
                          min_fraction)


def screened_ratios(ds: xr.Dataset, t_end: float = TEST_TIME_S) -> dict:
    """``X1_screened_ratio_{kappa}`` for each of :data:`SCREEN_SHARES` ({} for a rigid run)."""
    if "wall_stress" not in ds.variables:
        return {}
    return {f"X1_screened_ratio_{share:.2f}": screened_ratio(ds, share, t_end=t_end)
            for share in SCREEN_SHARES}


#: the T4 spike of claim X1's increments reading: from this fraction of T4's first
#: maximum overpressure to the maximum (the first maximum ends at a 10 % drop)
SPIKE_START, SPIKE_DROP = 0.1, 0.1


def increment_ratio(ds: xr.Dataset, num: str = "T4", den: str = "T3",
                    t_end: float = TEST_TIME_S) -> float:
    """The rise of ``num`` over its spike against the rise of ``den`` over the same interval.

    Claim X1's second reading ("a sharp pressure rise ... more than twice larger than
    that measured at the same time by T3"): the spike runs from when ``num``'s
    overpressure first reaches :data:`SPIKE_START` of its first maximum
    (:func:`~.signals.first_maximum`, over 0 <= t <= t_end, from when ``num``'s
    overpressure first reaches the arrival level of
    :data:`~.skeleton.ARRIVAL_FRACTION` of p5 - p1) to that maximum.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    num, den : str
        Probe names (T4 over T3).
    t_end : float
        End of the interval searched (s).

    Returns
    -------
    float
        d num / d den over the spike; inf when ``den`` does not rise over it; NaN when
        either probe is absent or ``num`` never arrives.
    """
    if not (has_probe(ds, num) and has_probe(ds, den)):
        return math.nan
    t, pn, pd_, p1 = _two_traces(ds, num, den)
    keep = (t >= 0.0) & (t <= t_end)
    t, pn, pd_ = t[keep], pn[keep], pd_[keep]
    # the spike is sought once ``num`` has arrived (round-off wiggles of a state at rest
    # before the waves come have maxima too)
    arrived = np.flatnonzero(pn - p1 >= ARRIVAL_FRACTION * (float_attr(ds, "p5") - p1))
    if not arrived.size:
        return math.nan
    k0 = int(arrived[0])
    first, _, _, k_top = first_maximum(t[k0:], pn[k0:] - p1, SPIKE_DROP, 1.0)
    if k_top < 0:
        return math.nan
    k_top += k0
    t_a = first_crossing(t, pn - p1, SPIKE_START * first)
    if not math.isfinite(t_a) or t_a >= t[k_top]:
        return math.nan
    rise_num = pn[k_top] - np.interp(t_a, t, pn)
    rise_den = pd_[k_top] - np.interp(t_a, t, pd_)
    return float(rise_num / rise_den) if rise_den > 0.0 else math.inf
