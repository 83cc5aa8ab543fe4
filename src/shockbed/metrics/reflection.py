"""The reflection at the probe above the layer: C_R, C_E and the quasi-steady pressure.

:func:`reflection_metrics` reads the reflection coefficients C_R and C_E of the paper's
section 4.1 from the side-wall probe G above the layer, plus two smoothness measures for
claim G2 (rise time and maximal rate of the quasi-steady pressure behind the reflected
shock) and a monotonicity measure for claim G1.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..constants import TEST_TIME_S
from .signals import (MEDIAN_SAMPLES, QUASI_STEADY_WINDOW, first_crossing, fit_line,
                      float_attr, has_probe, moving_mean, moving_median, noise_sigma,
                      probe_trace)


def reflection_metrics(
    ds: xr.Dataset,
    test_time: float = TEST_TIME_S,
    *,
    probe: str = "G",
    window: float = QUASI_STEADY_WINDOW,
    end_fraction: float = 0.1,
    detect_fraction: float = 0.1,
    min_jump_fraction: float = 0.02,
    fit_window: float = 5e-5,
) -> dict:
    """Reflection coefficients C_R and C_E of the trace at G (paper section 4.1).

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema; needs probe ``probe`` and ``attrs["p5"]`` (= P6).
    test_time : float
        Time after the reflected jump within which P_e is sought (s).
    probe : str
        Probe above the layer.
    window : float
        Width of the moving average defining a quasi-steady pressure (s).
    end_fraction : float
        A jump ends (and starts) where dp/dt falls below this fraction of its peak.
    detect_fraction : float
        A rise counts as a jump where dp/dt exceeds this fraction of the incident
        jump's peak rate.
    min_jump_fraction : float
        Jumps smaller than this fraction of (P6 - P2) are ignored (noise, wiggles).
    fit_window : float
        Length of the line fit that evaluates P_R at the end of the jump (s).

    Returns
    -------
    dict
        ``P2, P2_attr, P_R, P_e, P6, C_R, C_E, t_R`` (the keys of docs/metrics.md)
        and ``t_incident, t_R_end, found, incident_in_trace, test_time_complete,
        rise_time_s, max_rate_Pa_s, max_drop_frac``. Values are NaN (``found`` False)
        when no reflected jump is detected.

    Notes
    -----
    Algorithm (deterministic; the trace is first put on a uniform grid):

    1. s = 5-sample moving median of p (keeps steps, rejects isolated noise);
       r = ds/dt by central differences.
    2. Incident jump: first crossing of (p1 + p2)/2 (p1, p2 from attrs, p2 from the
       normal-shock relation if absent). Its extent is the run of samples around the
       rate peak where r > ``end_fraction`` * peak. If the trace already starts above
       that level the incident jump lies before the trace.
    3. Reflected jump: the first later run of r > max(``detect_fraction`` * incident
       peak rate, 5 sigma_r) whose extent (same ``end_fraction`` rule about its own
       peak) raises s by at least max(``min_jump_fraction`` * (P6 - P2), 6 sigma_p);
       sigma_r, sigma_p are robust (MAD) noise levels of r and of p, zero for clean
       simulated traces. A shock smeared over a few samples is one run.
       t_R = time where s crosses the middle of that rise.
    4. P2 = median of the raw samples between the two jumps (a few samples kept away
       from each jump).
    5. P_R = a least-squares line fitted to the raw samples of the ``fit_window``
       that follows the end of the reflected rise, extrapolated back to t_R: the
       "pressure just after the first jump", robust to noise and to a shock smeared
       over a few samples (the rise behind the jump is not credited to the jump).
    6. Quasi-steady pressure q = moving mean over ``window`` of the raw samples lying
       in [end of the reflected rise, t_R + test_time]; P_e = max q.
    7. C_R = (P_R - P2)/(P6 - P2), C_E = P_e/P6 with P6 = attrs["p5"].
    8. Smoothness (claim G2): ``rise_time_s`` = time for q to go from 10 % to 90 % of
       the way from P_R to P_e (first crossings; resolution ~ ``window``; NaN when
       P_e - P_R < ``min_jump_fraction`` (P6 - P2)); ``max_rate_Pa_s`` = max dq/dt.
       Monotonicity (claim G1): ``max_drop_frac`` = largest fall of q below its running
       maximum, divided by (P6 - P2).
    """
    P6 = float_attr(ds, "p5")
    if not math.isfinite(P6):
        raise ValueError("dataset attrs lack 'p5' (the rigid-wall reflected pressure P6)")
    out = _no_reflection(P6, float_attr(ds, "p2"))
    if not has_probe(ds, probe):
        return out
    t, p = probe_trace(ds, probe)
    if t.size < 8:
        return out
    dt = float(t[1] - t[0])
    s = moving_median(p)
    r = np.gradient(s, dt)
    p1, p2_ref = _detection_levels(ds, p, P6, out["P2_attr"])

    # detection (steps 2-3)
    incident = _incident_jump(t, s, r, 0.5 * (p1 + p2_ref), end_fraction)
    if incident is None:
        return out
    i0, r_ref, t_inc = incident
    if r_ref is not None:
        out.update(t_incident=t_inc, incident_in_trace=True)
    if i0 >= r.size - 2:
        return out
    if r_ref is None:
        r_ref = float(np.max(r[i0:]))
    if not r_ref > 0:
        return out
    min_rise = max(min_jump_fraction * (P6 - p2_ref), 6.0 * noise_sigma(p))
    found = _reflected_jump(s, r, i0, r_ref, detect_fraction, end_fraction, min_rise)
    if found is None:
        return out
    lo, hi = found

    # measurement (steps 4-6)
    P2, t_R, P_R = _jump_levels(t, p, s, i0, lo, hi, fit_window)
    q, tq = _quasi_steady(t, p, hi, t_R + test_time, window)
    P_e = float(q.max())

    # the result record (steps 7-8)
    dP = P6 - P2
    out.update(P2=P2, P_R=P_R, P_e=P_e, t_R=t_R, t_R_end=float(t[hi]), found=True,
               test_time_complete=bool(t[-1] >= t_R + test_time - 0.5 * dt),
               C_R=(P_R - P2) / dP if dP > 0 else math.nan, C_E=P_e / P6)
    out.update(_smoothness(q, tq, dt, P_R, P_e, dP, min_jump_fraction))
    return out


def _no_reflection(P6: float, P2_attr: float) -> dict:
    """The record of :func:`reflection_metrics` when no reflected jump is found."""
    return dict(P2=math.nan, P2_attr=P2_attr, P_R=math.nan, P_e=math.nan, P6=P6,
                C_R=math.nan, C_E=math.nan, t_R=math.nan, t_incident=math.nan,
                t_R_end=math.nan, found=False, incident_in_trace=False,
                test_time_complete=False, rise_time_s=math.nan, max_rate_Pa_s=math.nan,
                max_drop_frac=math.nan)


def _detection_levels(ds: xr.Dataset, p: np.ndarray, P6: float, P2_attr: float):
    """Step 2's levels (p1, p2): the attrs' values, else the trace's start for p1 and,
    for p2, the normal-shock relation at ``attrs["ms"]`` or 0.2 of the way to P6."""
    p1 = float_attr(ds, "p1", float(np.median(p[: max(3, p.size // 50)])))
    p2_ref = P2_attr
    if not math.isfinite(p2_ref):
        ms = float_attr(ds, "ms")
        p2_ref = _p2_from_ms(ms, p1) if math.isfinite(ms) else p1 + 0.2 * (P6 - p1)
    return p1, p2_ref


def _incident_jump(t, s, r, mid, end_fraction):
    """Step 2: (first sample after the incident jump, its peak rate, its time).

    The peak rate is None and the time NaN when the trace starts above ``mid`` (the
    incident jump lies before the trace); None when there is no shock in the trace.
    """
    guard = MEDIAN_SAMPLES // 2 + 1
    if s[0] >= mid:
        i0, r_ref, t_inc = 0, None, math.nan
    else:
        ic = int(np.argmax(s >= mid))
        if s[ic] < mid:          # never crosses: no shock in this trace
            return None
        a, b = max(ic - 2 * guard, 0), min(ic + 2 * guard, r.size - 1)
        ip = a + int(np.argmax(r[a:b + 1]))
        lo, hi = _extent(r, ip, end_fraction)
        t_inc = first_crossing(t[lo:hi + 1], s[lo:hi + 1], mid)
        i0, r_ref = hi + 1, r[ip]
    return i0, r_ref, t_inc


def _reflected_jump(s, r, i0, r_ref, detect_fraction, end_fraction, min_rise):
    """Step 3: extent (lo, hi) of the first steep rise after ``i0`` raising s by
    ``min_rise``, or None."""
    # noise floors: a jump must stand out of the noise of p and of its rate
    rr = r[i0:]
    sigma_r = 1.4826 * float(np.median(np.abs(rr - np.median(rr))))
    steep = np.flatnonzero(rr > max(detect_fraction * r_ref, 5.0 * sigma_r)) + i0
    k = 0
    while k < steep.size:
        start = steep[k]
        stop = start
        while k + 1 < steep.size and steep[k + 1] == stop + 1:
            k += 1
            stop = steep[k]
        k += 1
        ip = start + int(np.argmax(r[start:stop + 1]))
        lo, hi = _extent(r, ip, end_fraction, lo_min=i0)
        if s[hi] - s[lo] >= min_rise:
            return lo, hi
        while k < steep.size and steep[k] <= hi:   # skip runs inside this extent
            k += 1
    return None


def _jump_levels(t, p, s, i0, lo, hi, fit_window):
    """Steps 4-5: P2 between the jumps, t_R and P_R of the reflected jump."""
    guard = MEDIAN_SAMPLES // 2 + 1
    a, b = i0 + guard, lo - guard
    if b - a + 1 < 3:
        a, b = i0, lo
    P2 = float(np.median(p[a:b + 1])) if b >= a else float(s[lo])
    t_R = first_crossing(t[lo:hi + 1], s[lo:hi + 1], 0.5 * (s[lo] + s[hi]))
    n_fit = max(3, int(round(fit_window / float(t[1] - t[0]))))
    seg = slice(hi, min(hi + n_fit, p.size))
    slope_R, p_hi = fit_line(t[seg], p[seg])
    P_R = float(p_hi + slope_R * (t_R - t[hi]))   # back to mid-jump: undo the numerical smear
    return P2, t_R, P_R


def _quasi_steady(t, p, hi, t_stop, window):
    """Step 6: moving mean q (and its times) of the raw samples in [t[hi], t_stop]."""
    i_stop = int(np.searchsorted(t, t_stop, side="right")) - 1
    seg_p, seg_t = p[hi:i_stop + 1], t[hi:i_stop + 1]
    n_w = max(1, int(round(window / float(t[1] - t[0]))))
    if seg_p.size >= n_w:
        return moving_mean(seg_p, n_w), moving_mean(seg_t, n_w)
    return np.array([seg_p.mean()]), np.array([seg_t.mean()])


def _smoothness(q, tq, dt, P_R, P_e, dP, min_jump_fraction) -> dict:
    """Step 8: rise time, max rate and largest fall of the quasi-steady pressure."""
    out = {}
    if q.size >= 2:
        out["max_rate_Pa_s"] = float(np.max(np.gradient(q, dt)))
    if dP > 0:
        out["max_drop_frac"] = float(np.max(np.maximum.accumulate(q) - q) / dP)
    if P_e - P_R >= min_jump_fraction * dP and q.size >= 2:
        t10 = first_crossing(tq, q, P_R + 0.1 * (P_e - P_R))
        t90 = first_crossing(tq, q, P_R + 0.9 * (P_e - P_R))
        out["rise_time_s"] = t90 - t10
    return out


def _extent(r: np.ndarray, ip: int, frac: float, lo_min: int = 0) -> tuple[int, int]:
    """Indices around the rate peak ``ip`` where dp/dt stays above ``frac`` of the peak."""
    thr = frac * r[ip]
    lo = ip
    while lo > lo_min and r[lo - 1] > thr:
        lo -= 1
    hi = ip
    while hi < r.size - 1 and r[hi + 1] > thr:
        hi += 1
    return lo, hi


def _p2_from_ms(ms: float, p1: float, gamma: float = 1.4) -> float:
    """Normal-shock pressure (only a fallback detection level when attrs lack p2)."""
    return p1 * (1.0 + 2.0 * gamma / (gamma + 1.0) * (ms * ms - 1.0))
