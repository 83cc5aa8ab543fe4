"""Metrics of one simulated run: functions of a Dataset in the shockbed schema.

Every quantity the paper reads off its traces is defined here by a deterministic
algorithm that needs no experimental curve:

- :func:`reflection_metrics` -- the reflection coefficients C_R and C_E of section 4.1,
  read from the side-wall probe G above the layer, plus two smoothness measures for
  claim G2 (rise time and maximal rate of the quasi-steady pressure behind the
  reflected shock) and a monotonicity measure for claim G1.
- :func:`linear_section` -- origin, duration and slope of the near-linear filtration
  part of the end-wall signal T4 (section 4.3, figures 7-13): the filtration tangent,
  taken at the steepest point of the rise; :func:`longest_line_section` is the former
  longest-line definition, kept as an alternative.
- :func:`min_rise_time` -- the sharpness of the side-wall traces T1-T3 (claim S1).
- :func:`max_overpressure` and :func:`overpressure_ratio` -- levels reached inside the
  layer during the test time (claims S2 and X1).
- :func:`skeleton_metrics` -- the deformable level's end-wall stress T5: its maximum and
  when, the compaction front's arrival at the end-wall against the transmitted wave's,
  and the late levels of T5 and T4 (claims C1-C4, figures 6 and 9-13 (a)).
- :func:`run_metrics` / :func:`metrics_table` -- one flat row per run (runs.csv).

Conventions follow ``spec/INTERFACES.md``: absolute pressures in Pa, times in s, t = 0
when the incident shock reaches the layer surface.
"""
from __future__ import annotations

import json
import math
from collections.abc import Iterable

import numpy as np
import pandas as pd
import xarray as xr
from numba import njit

__all__ = [
    "reflection_metrics",
    "linear_section",
    "longest_line_section",
    "min_rise_time",
    "max_overpressure",
    "overpressure_ratio",
    "skeleton_metrics",
    "run_metrics",
    "metrics_table",
]

#: width of the moving average that defines a "quasi-steady" pressure (s)
QUASI_STEADY_WINDOW = 1e-4
#: the paper's shock-tube test time (s)
TEST_TIME = 3e-3
_MEDIAN_SAMPLES = 5
#: a wave "arrives" at the end-wall when its rise reaches this fraction of p5 - p1
ARRIVAL_FRACTION = 0.05
#: the first T5 maximum ends where T5 - p1 falls this fraction below its running maximum
PEAK_DROP = 0.10
#: its time is when T5 - p1 first reaches this fraction of that maximum (the onset)
PEAK_FRACTION = 0.95
#: window of the late (settled) end-wall levels of claim C4 (s)
LATE_WINDOW = (5e-3, 6e-3)


# --------------------------------------------------------------------------- helpers
def _trace(ds: xr.Dataset, probe: str) -> tuple[np.ndarray, np.ndarray]:
    """Finite (time, pressure) samples of one probe, on a uniform time grid."""
    if "probe" not in ds.coords or probe not in list(np.asarray(ds["probe"].values).astype(str)):
        raise KeyError(f"probe {probe!r} not in dataset")
    p = np.asarray(ds["pressure"].sel(probe=probe).values, dtype=float)
    t = np.asarray(ds["time"].values, dtype=float)
    keep = np.isfinite(p) & np.isfinite(t)
    return _uniform(t[keep], p[keep])


def _has_probe(ds: xr.Dataset, probe: str) -> bool:
    return "probe" in ds.coords and probe in list(np.asarray(ds["probe"].values).astype(str))


def _uniform(t: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Resample onto a uniform grid (median spacing) when the input is not uniform."""
    if t.size < 3:
        return t, p
    dt = np.diff(t)
    h = float(np.median(dt))
    if h <= 0:
        raise ValueError("time must be increasing")
    if np.all(np.abs(dt - h) <= 1e-6 * h):
        return t, p
    n = int(math.floor((t[-1] - t[0]) / h)) + 1
    tu = t[0] + h * np.arange(n)
    return tu, np.interp(tu, t, p)


def _moving_median(p: np.ndarray, n: int = _MEDIAN_SAMPLES) -> np.ndarray:
    """Centred moving median (edge-padded): removes noise but keeps steps sharp."""
    if n <= 1 or p.size < n:
        return p.copy()
    h = n // 2
    padded = np.pad(p, h, mode="edge")
    return np.median(np.lib.stride_tricks.sliding_window_view(padded, n), axis=1)


def _moving_mean(p: np.ndarray, n: int) -> np.ndarray:
    """Moving mean over full windows only (length ``p.size - n + 1``)."""
    c = np.concatenate(([0.0], np.cumsum(p)))
    return (c[n:] - c[:-n]) / n


def _noise_sigma(p: np.ndarray) -> float:
    """Robust noise level from first differences (MAD); ~0 for smooth signals."""
    if p.size < 3:
        return 0.0
    d = np.diff(p)
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2.0))


def _line(t: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """Least-squares line; returns (slope, value at t[0])."""
    x = t - t[0]
    if x.size < 2 or np.ptp(x) == 0:
        return 0.0, float(np.mean(p))
    b, a = np.polyfit(x, p, 1)
    return float(b), float(a)


def _first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """Time of the first upward crossing of ``level`` (linear interpolation); NaN if none."""
    above = y >= level
    if not above.any():
        return math.nan
    k = int(np.argmax(above))
    if k == 0:
        return float(t[0])
    y0, y1 = y[k - 1], y[k]
    return float(t[k - 1] + (level - y0) / (y1 - y0) * (t[k] - t[k - 1]))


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


def _attr(ds: xr.Dataset, key: str, default=math.nan) -> float:
    try:
        return float(ds.attrs[key])
    except (KeyError, TypeError, ValueError):
        return default


# ----------------------------------------------------------------- reflection at G
def reflection_metrics(
    ds: xr.Dataset,
    test_time: float = TEST_TIME,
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
        ``P2, P2_attr, P_R, P_e, P6, C_R, C_E, t_R`` (the spec's keys) and
        ``t_incident, t_R_end, found, incident_in_trace, test_time_complete,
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
    P6 = _attr(ds, "p5")
    if not math.isfinite(P6):
        raise ValueError("dataset attrs lack 'p5' (the rigid-wall reflected pressure P6)")
    out = dict(P2=math.nan, P2_attr=_attr(ds, "p2"), P_R=math.nan, P_e=math.nan, P6=P6,
               C_R=math.nan, C_E=math.nan, t_R=math.nan, t_incident=math.nan,
               t_R_end=math.nan, found=False, incident_in_trace=False,
               test_time_complete=False, rise_time_s=math.nan, max_rate_Pa_s=math.nan,
               max_drop_frac=math.nan)
    if not _has_probe(ds, probe):
        return out
    t, p = _trace(ds, probe)
    if t.size < 8:
        return out
    dt = float(t[1] - t[0])
    s = _moving_median(p)
    r = np.gradient(s, dt)
    p1 = _attr(ds, "p1", float(np.median(p[: max(3, p.size // 50)])))
    p2_ref = out["P2_attr"]
    if not math.isfinite(p2_ref):
        ms = _attr(ds, "ms")
        p2_ref = _p2_from_ms(ms, p1) if math.isfinite(ms) else p1 + 0.2 * (P6 - p1)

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
    min_rise = max(min_jump_fraction * (P6 - p2_ref), 6.0 * _noise_sigma(p))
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


def _incident_jump(t, s, r, mid, end_fraction):
    """Step 2: (first sample after the incident jump, its peak rate, its time).

    The peak rate is None and the time NaN when the trace starts above ``mid`` (the
    incident jump lies before the trace); None when there is no shock in the trace.
    """
    guard = _MEDIAN_SAMPLES // 2 + 1
    if s[0] >= mid:
        i0, r_ref, t_inc = 0, None, math.nan
    else:
        ic = int(np.argmax(s >= mid))
        if s[ic] < mid:          # never crosses: no shock in this trace
            return None
        a, b = max(ic - 2 * guard, 0), min(ic + 2 * guard, r.size - 1)
        ip = a + int(np.argmax(r[a:b + 1]))
        lo, hi = _extent(r, ip, end_fraction)
        t_inc = _first_crossing(t[lo:hi + 1], s[lo:hi + 1], mid)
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
    guard = _MEDIAN_SAMPLES // 2 + 1
    a, b = i0 + guard, lo - guard
    if b - a + 1 < 3:
        a, b = i0, lo
    P2 = float(np.median(p[a:b + 1])) if b >= a else float(s[lo])
    t_R = _first_crossing(t[lo:hi + 1], s[lo:hi + 1], 0.5 * (s[lo] + s[hi]))
    n_fit = max(3, int(round(fit_window / float(t[1] - t[0]))))
    seg = slice(hi, min(hi + n_fit, p.size))
    slope_R, p_hi = _line(t[seg], p[seg])
    P_R = float(p_hi + slope_R * (t_R - t[hi]))   # back to mid-jump: undo the numerical smear
    return P2, t_R, P_R


def _quasi_steady(t, p, hi, t_stop, window):
    """Step 6: moving mean q (and its times) of the raw samples in [t[hi], t_stop]."""
    i_stop = int(np.searchsorted(t, t_stop, side="right")) - 1
    seg_p, seg_t = p[hi:i_stop + 1], t[hi:i_stop + 1]
    n_w = max(1, int(round(window / float(t[1] - t[0]))))
    if seg_p.size >= n_w:
        return _moving_mean(seg_p, n_w), _moving_mean(seg_t, n_w)
    return np.array([seg_p.mean()]), np.array([seg_t.mean()])


def _smoothness(q, tq, dt, P_R, P_e, dP, min_jump_fraction) -> dict:
    """Step 8: rise time, max rate and largest fall of the quasi-steady pressure."""
    out = {}
    if q.size >= 2:
        out["max_rate_Pa_s"] = float(np.max(np.gradient(q, dt)))
    if dP > 0:
        out["max_drop_frac"] = float(np.max(np.maximum.accumulate(q) - q) / dP)
    if P_e - P_R >= min_jump_fraction * dP and q.size >= 2:
        t10 = _first_crossing(tq, q, P_R + 0.1 * (P_e - P_R))
        t90 = _first_crossing(tq, q, P_R + 0.9 * (P_e - P_R))
        out["rise_time_s"] = t90 - t10
    return out


# --------------------------------------------------------- linear section at T4
def _not_found(**extra) -> dict:
    d = dict(found=False, origin_s=math.nan, duration_s=math.nan, slope_Pa_s=math.nan,
             p_origin_Pa=math.nan, end_s=math.nan, truncated=False, tangent_s=math.nan,
             arrival_s=math.nan,
             amplitude_Pa=math.nan, tolerance_Pa=math.nan, max_residual_Pa=math.nan)
    d.update(extra)
    return d


def _end_wall_trace(ds, probe, t_max, snr_min, arrival_fraction):
    """Steps 1-2 of both T4 sections: (t, p, s, A, sigma, arrival index), or a not-found
    record (no probe, too short, no signal above the noise, no arrival)."""
    if not _has_probe(ds, probe):
        return _not_found()
    t, p = _trace(ds, probe)
    if t_max is not None:
        keep = t <= t_max
        t, p = t[keep], p[keep]
    if t.size < 16:
        return _not_found()
    s = _moving_median(p)
    amp = float(s.max() - s.min())
    sigma = _noise_sigma(p)
    if not amp > max(snr_min * sigma, 1e-9 * float(np.mean(np.abs(p)))):
        return _not_found(amplitude_Pa=amp)
    i_a = int(np.argmax(s >= s[0] + arrival_fraction * amp))
    if s[i_a] < s[0] + arrival_fraction * amp:
        return _not_found(amplitude_Pa=amp)
    return t, p, s, amp, sigma, i_a


@njit(cache=True)   # no fast-math: the same arithmetic, in the same order, as numpy
def _longest_line(tb, yb, tol_abs, min_rise_abs, min_duration, min_points):
    """Longest window of (tb, yb) fitted by a rising line within ``tol_abs``.

    Exhaustive over start/end pairs: for each start, running sums give every
    end's least-squares line, and ends are tried from the longest down, so the
    first one whose line stays within ``tol_abs`` of all its points is that
    start's best. Ties go to the earliest start. Returns inclusive indices
    (i, j), or (-1, -1) when no window qualifies.
    """
    n_all = tb.size
    best_len, best_i, best_j = -1.0, -1, -1
    x = np.empty(n_all)
    y = np.empty(n_all)
    sx = np.empty(n_all)
    sy = np.empty(n_all)
    sxx = np.empty(n_all)
    sxy = np.empty(n_all)
    for i in range(n_all - min_points + 1):
        if tb[n_all - 1] - tb[i] <= best_len:
            break                     # no later start can give a longer window
        size = n_all - i
        acc_x = acc_y = acc_xx = acc_xy = 0.0
        for k in range(size):
            x[k] = tb[i + k] - tb[i]
            y[k] = yb[i + k] - yb[i]
            acc_x += x[k]
            acc_y += y[k]
            acc_xx += x[k] * x[k]
            acc_xy += x[k] * y[k]
            sx[k], sy[k], sxx[k], sxy[k] = acc_x, acc_y, acc_xx, acc_xy
        for m in range(size - 1, min_points - 2, -1):
            if x[m] <= best_len:
                break                 # shorter ends cannot beat the best either
            n = float(m + 1)
            den = n * sxx[m] - sx[m] * sx[m]
            if not den > 0.0:
                continue
            b = (n * sxy[m] - sx[m] * sy[m]) / den
            if not (b > 0.0 and x[m] >= min_duration and b * x[m] >= min_rise_abs):
                continue
            a = (sy[m] - b * sx[m]) / n
            fits = True
            for k in range(m + 1):
                if not abs(y[k] - a - b * x[k]) <= tol_abs:
                    fits = False
                    break
            if fits:
                best_len, best_i, best_j = x[m], i, i + m
                break
    return best_i, best_j


def _grow(resid, k, step, limit, band, patience=_MEDIAN_SAMPLES):
    """Walk from index k in direction ``step`` while |resid| <= band.

    The walk ends at the last in-band sample before ``patience`` consecutive
    out-of-band samples (an isolated noise excursion does not end a section).
    """
    last, out = k, 0
    j = k + step
    while (j >= limit) if step < 0 else (j <= limit):
        if resid[j] <= band:
            last, out = j, 0
        else:
            out += 1
            if out >= patience:
                break
        j += step
    return last


def longest_line_section(
    ds: xr.Dataset,
    probe: str = "T4",
    *,
    tol: float = 0.02,
    min_duration: float = 2e-4,
    min_rise: float = 0.1,
    refine_tol: float = 0.005,
    arrival_fraction: float = 0.05,
    n_bins: int = 400,
    noise_k: float = 4.0,
    snr_min: float = 20.0,
    t_max: float | None = None,
) -> dict:
    """The longest line of an end-wall trace: the former definition, kept as an alternative.

    Not the default (:func:`linear_section` is): on an S-shaped filtration trace the
    longest window a line fits within ``tol`` is sometimes the steep middle and sometimes
    the slow approach to the plateau, and which one wins flips from one depth or grid to
    the next. Kept to show that difference (``shockbed.metrics.longest_line_section``).

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    probe : str
        Probe to analyse (the end-wall transducer T4 by default).
    tol : float
        Stage-1 tolerance: max |residual| of the line, as a fraction of the trace's
        overpressure amplitude A (plus ``noise_k`` times the noise of the binned data).
    min_duration : float
        Shortest admissible section (s).
    min_rise : float
        The line must rise by at least this fraction of A over the section (excludes
        plateaus, which a line fits perfectly).
    refine_tol : float
        Stage-2 tolerance (fraction of A, plus ``noise_k`` times the sample noise) used
        to place the ends at sample resolution.
    arrival_fraction : float
        The search starts when the trace first exceeds its initial value by this
        fraction of A (arrival of the transmitted wave).
    n_bins : int
        Stage 1 works on at most this many block averages (cost ~ n_bins**3 / 3).
    noise_k : float
        Multiplier of the robust noise estimate added to the tolerances.
    snr_min : float
        A must exceed ``snr_min`` times the noise, otherwise nothing is found.
    t_max : float, optional
        Ignore samples after this time (e.g. the end of the test time).

    Returns
    -------
    dict
        ``found, origin_s, duration_s, slope_Pa_s, p_origin_Pa`` (the spec's keys) and
        ``end_s, truncated`` (section reaches the end of the trace), ``arrival_s,
        amplitude_Pa, tolerance_Pa, max_residual_Pa``. NaNs and ``found=False`` when
        there is no such section (flat trace, noise, a step only).

    Notes
    -----
    1. A = max - min of the 5-sample moving median s; noise sigma from the MAD of
       first differences. Stop if A <= max(snr_min * sigma, 1e-9 * mean p).
    2. Arrival: first sample with s >= s[0] + ``arrival_fraction`` * A.
    3. Stage 1: the samples after arrival are block-averaged to <= ``n_bins`` bins;
       among all windows of bins with duration >= ``min_duration``, positive slope and
       rise >= ``min_rise`` * A, take the longest whose least-squares line stays within
       ``tol`` * A + ``noise_k`` * sigma_bin of every bin (ties: earliest).
    4. Stage 2: fit a line to the raw samples of the window's central half, then grow
       the section outward from that core, sample by sample on s, while
       |s - line| <= ``refine_tol`` * A + ``noise_k`` * sigma_s, sigma_s being the
       robust spread of s about the line on the core (a run of 5 out-of-band samples
       ends the walk; never beyond the stage-1 window by more than one bin). This places
       origin and end at sample resolution instead of leaving the corners to the coarser
       stage-1 tolerance.
    5. origin = first sample of the section, duration = last - first, slope and
       p_origin from a least-squares line through the raw samples of the section.
    """
    pre = _end_wall_trace(ds, probe, t_max, snr_min, arrival_fraction)
    if isinstance(pre, dict):
        return pre
    t, p, s, amp, sigma, i_a = pre
    t_a = float(t[i_a])

    # stage 1 on block averages
    ts, ps = t[i_a:], p[i_a:]
    per = max(1, int(math.ceil(ts.size / n_bins)))
    nb = ts.size // per
    if nb < 3:
        return _not_found(amplitude_Pa=amp, arrival_s=t_a)
    tb = ts[: nb * per].reshape(nb, per).mean(axis=1)
    yb = ps[: nb * per].reshape(nb, per).mean(axis=1)
    tol_abs = tol * amp + noise_k * sigma / math.sqrt(per)
    ib, jb = _longest_line(tb, yb, tol_abs, min_rise * amp, min_duration, 5)
    if ib < 0:
        return _not_found(amplitude_Pa=amp, arrival_s=t_a, tolerance_Pa=tol_abs)

    # stage 2 at sample resolution (indices into ts/ps)
    k_lo = max(ib * per - per, 0)
    k_hi = min((jb + 1) * per - 1 + per, ts.size - 1)
    m = jb - ib + 1
    c0, c1 = (ib + m // 4) * per, (jb - m // 4 + 1) * per - 1
    b, a = _line(ts[c0:c1 + 1], ps[c0:c1 + 1])
    ss = s[i_a:]
    resid = np.abs(ss - (a + b * (ts - ts[c0])))
    # noise of s measured on the core itself (the median filter correlates samples,
    # so a difference-based estimate would be too small)
    core = ss[c0:c1 + 1] - (a + b * (ts[c0:c1 + 1] - ts[c0]))
    sigma_s = 1.4826 * float(np.median(np.abs(core - np.median(core))))
    band = refine_tol * amp + noise_k * sigma_s
    k0 = _grow(resid, c0, -1, k_lo, band)
    k1 = _grow(resid, c1, +1, k_hi, band)
    slope, p0 = _line(ts[k0:k1 + 1], ps[k0:k1 + 1])
    duration = float(ts[k1] - ts[k0])
    if not (slope > 0 and duration >= min_duration and slope * duration >= min_rise * amp):
        k0, k1 = ib * per, (jb + 1) * per - 1       # fall back to the stage-1 window
        slope, p0 = _line(ts[k0:k1 + 1], ps[k0:k1 + 1])
        duration = float(ts[k1] - ts[k0])
    fit = p0 + slope * (ts[k0:k1 + 1] - ts[k0])
    return dict(found=True, origin_s=float(ts[k0]), duration_s=duration,
                slope_Pa_s=float(slope), p_origin_Pa=float(p0), end_s=float(ts[k1]),
                truncated=bool(k1 >= ts.size - per), arrival_s=t_a, amplitude_Pa=amp,
                tolerance_Pa=float(tol_abs),
                max_residual_Pa=float(np.max(np.abs(ps[k0:k1 + 1] - fit))))


# -------------------------------------------- the filtration tangent (default)
def _local_slope(p: np.ndarray, half: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares slope and mean of p over centred windows of 2 ``half`` + 1 samples.

    The slope is the first-order Savitzky-Golay derivative: it averages the noise of
    p and, unlike a difference of neighbours, is not decided by one sample. Entries
    whose window leaves the trace are NaN.
    """
    n = p.size
    slope = np.full(n, np.nan)
    mean = np.full(n, np.nan)
    if n < 2 * half + 1:
        return slope, mean
    k = np.arange(-half, half + 1, dtype=float)
    w = np.lib.stride_tricks.sliding_window_view(p, 2 * half + 1)
    slope[half:n - half] = (w @ k) / (float(k @ k) * dt)
    mean[half:n - half] = w.mean(axis=1)
    return slope, mean


def _jump_samples(s: np.ndarray, short: int, long: int, ratio: float, min_jump: float) -> np.ndarray:
    """Samples inside a jump: a rise much steeper than the rise around it.

    Sample i starts a jump when s rises by more than ``min_jump`` over the ``short``
    samples after it, at a mean rate more than ``ratio`` times the mean rate over the
    ``long`` samples centred on that short interval. On a smooth curve the two rates
    are equal (ratio 1); on a captured shock the short one is about long/short times
    the long one. The ``short`` samples of each jump are flagged.
    """
    n = s.size
    jump = np.zeros(n, dtype=bool)
    if n < long + 1:
        return jump
    i = np.arange(n - short)
    rise = s[i + short] - s[i]
    a = np.clip(i - (long - short) // 2, 0, n - 1)
    b = np.clip(a + long, 0, n - 1)
    long_rate = (s[b] - s[a]) / np.maximum(b - a, 1)
    start = (rise > min_jump) & (rise / short > ratio * np.maximum(long_rate, 0.0))
    for k in np.flatnonzero(start):
        jump[k:k + short + 1] = True
    return jump


@njit(cache=True)
def _tangent_search(t, s, order, slope, level, valid, jump, band, patience, lo_min,
                    min_duration, min_rise_abs):
    """First candidate of ``order`` whose tangent the trace follows long enough.

    For candidate c the tangent is level[c] + slope[c] (t - t[c]); the section is the
    contiguous run of samples around c with |s - tangent| <= band, walking outward
    until ``patience`` consecutive samples lie outside the band (an isolated excursion
    does not end it), never into a jump nor before ``lo_min``. The candidate qualifies
    when the section lasts ``min_duration`` and the tangent rises ``min_rise_abs``
    over it. Returns (candidate, first, last), or (-1, -1, -1).
    """
    n = s.size
    for q in range(order.size):
        c = order[q]
        b = slope[c]
        if not b > 0.0:
            break
        ends = np.empty(2, dtype=np.int64)
        for side in range(2):
            step = -1 if side == 0 else 1
            last, out = c, 0
            j = c + step
            while lo_min <= j < n and not jump[j]:
                if abs(s[j] - level[c] - b * (t[j] - t[c])) <= band:
                    last, out = j, 0
                else:
                    out += 1
                    if out >= patience:
                        break
                j += step
            ends[side] = last
        dur = t[ends[1]] - t[ends[0]]
        if not (dur >= min_duration and b * dur >= min_rise_abs):
            continue
        steepest = True          # an inflection: no steeper candidate in the section
        for j in range(ends[0], ends[1] + 1):
            if valid[j] and slope[j] > b:
                steepest = False
                break
        if steepest:
            return c, ends[0], ends[1]
    return -1, -1, -1


def _steepest_tangent(t, p, s, i_a, half, dt, band, amp, sigma, min_duration, min_rise,
                      jump_window, jump_ratio, min_jump, noise_k):
    """Steps 3-5 of :func:`linear_section` for one rate window of 2 ``half`` + 1 samples.

    Returns (candidate, first, last, rate, level), or None when no tangent qualifies.
    """
    rate, level = _local_slope(p, half, dt)
    short = max(2, int(round(jump_window / dt)))
    jump = _jump_samples(s, short, 2 * half + 1, jump_ratio, min_jump * amp + noise_k * sigma)
    near_jump = np.convolve(jump.astype(float), np.ones(2 * half + 1), mode="same") > 0
    ok = np.isfinite(rate) & ~near_jump & (np.arange(t.size) >= i_a)
    cand = np.flatnonzero(ok)
    if cand.size == 0:
        return None
    order = cand[np.argsort(-rate[cand], kind="stable")]
    c, k0, k1 = _tangent_search(t, s, order, rate, level, ok, jump, band, _MEDIAN_SAMPLES,
                                i_a, min_duration, min_rise * amp)
    return None if c < 0 else (c, k0, k1, rate, level)


def linear_section(
    ds: xr.Dataset,
    probe: str = "T4",
    *,
    tol: float = 0.02,
    rate_window: float = 1e-4,
    min_duration: float = 1.5e-4,
    min_rise: float = 0.1,
    jump_window: float = 1e-5,
    jump_ratio: float = 3.0,
    min_jump: float = 0.01,
    rate_noise: float = 0.01,
    arrival_fraction: float = 0.05,
    noise_k: float = 4.0,
    snr_min: float = 20.0,
    t_max: float | None = None,
) -> dict:
    """The filtration tangent of an end-wall trace: its linear section (section 4.3).

    The paper's "continuous, almost linear increase of the gas pressure in the course
    of the gas filtration" is read as the tangent at the steepest point of the
    filtration rise: the largest rate of the smoothed trace, after the transmitted
    wave has arrived, outside any jump, at a point the trace follows within ``tol``
    for at least ``min_duration``. The section is the interval around that point where
    the trace stays within the tolerance of the tangent; its start is the origin.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    probe : str
        Probe to analyse (the end-wall transducer T4 by default).
    tol : float
        Half-width of the band about the tangent, as a fraction of the trace's
        overpressure amplitude A (plus ``noise_k`` times the noise). It sets the
        section's ends, not its slope.
    rate_window : float
        Width of the centred least-squares fit that gives the rate and the level of
        the tangent at each sample (s).
    min_duration : float
        Shortest admissible section (s): a jump's steepest point is followed for a few
        samples only, so it never qualifies.
    min_rise : float
        The tangent must rise by at least this fraction of A over the section (excludes
        the plateau and the ringing on it).
    jump_window, jump_ratio, min_jump : float
        A jump is a rise of more than ``min_jump`` A within ``jump_window`` (s) at a rate
        more than ``jump_ratio`` times the mean rate over ``rate_window`` around it: the
        reflected shock at the end-wall and its ringing. No rate window and no section
        may contain a jump sample.
    rate_noise : float
        On a noisy trace the rate window is doubled (at most three times) until the
        noise of the rate is below this fraction of the slope found.
    arrival_fraction : float
        The search starts when the trace first exceeds its initial value by this
        fraction of A (arrival of the transmitted wave).
    noise_k : float
        Multiplier of the robust noise estimate added to the band and the jump rise.
    snr_min : float
        A must exceed ``snr_min`` times the noise, otherwise nothing is found.
    t_max : float, optional
        Ignore samples after this time (e.g. the end of the test time).

    Returns
    -------
    dict
        ``found, origin_s, duration_s, slope_Pa_s, p_origin_Pa`` (the spec's keys) and
        ``end_s, truncated`` (section reaches the end of the trace), ``tangent_s``
        (the point of maximum rate), ``arrival_s, amplitude_Pa, tolerance_Pa,
        max_residual_Pa``. NaNs and ``found=False`` when there is no such section
        (flat trace, noise, a jump and its ringing only).

    Notes
    -----
    1. s = 5-sample moving median of p; A = max - min of s; noise sigma from the MAD
       of first differences. Stop if A <= max(snr_min sigma, 1e-9 mean p).
    2. Arrival: first sample with s >= s[0] + ``arrival_fraction`` A.
    3. Rate r and level m at each sample: slope and mean of a least-squares line
       through the raw samples of the centred ``rate_window`` (about 50 samples at the
       paper's 2 us sampling, so one sample does not decide the rate). On a noisy
       trace the window is doubled until the rate's noise, sigma sqrt(12/(n (n^2 - 1)))
       / dt for n samples, is below ``rate_noise`` times the slope found (the largest
       of noisy rates is biased up by about its noise); a simulated trace has sigma = 0.
    4. Jumps (see ``jump_window``) are flagged on s; a sample is a candidate when it
       lies after arrival and its rate window holds no jump sample.
    5. Candidates are taken by decreasing r. The first whose tangent
       m + r (t - t_c) the trace s follows within ``tol`` A + ``noise_k`` sigma for
       ``min_duration``, rising ``min_rise`` A, is the filtration tangent; the section
       is that walk (5 consecutive samples outside the band end it; it never enters
       a jump nor goes before arrival).
    6. slope = r at that point (the tangent's slope, not a fit over the section, so
       the tolerance moves the ends only); origin = first sample of the section;
       p_origin = the tangent's value there; duration = last - first sample.

    Why this definition: the longest-line window of :func:`longest_line_section`
    switches between the steep middle of an S-shaped rise and its slow approach to
    the plateau as L or the grid change; the steepest followed tangent is a local
    property of the rise (a broad maximum of r), so it moves smoothly with L and the
    grid, and halving or doubling ``tol`` leaves it in place.
    """
    pre = _end_wall_trace(ds, probe, t_max, snr_min, arrival_fraction)
    if isinstance(pre, dict):
        return pre
    t, p, s, amp, sigma, i_a = pre
    t_a = float(t[i_a])
    dt = float(t[1] - t[0])

    band = tol * amp + noise_k * sigma
    half = max(2, int(round(rate_window / (2.0 * dt))))
    for _ in range(4):            # a noisy trace: widen the rate window (see Notes, 3)
        found = _steepest_tangent(t, p, s, i_a, half, dt, band, amp, sigma, min_duration,
                                  min_rise, jump_window, jump_ratio, min_jump, noise_k)
        if found is None:
            return _not_found(amplitude_Pa=amp, arrival_s=t_a, tolerance_Pa=band)
        c, k0, k1, rate, level = found
        n = 2 * half + 1
        if sigma * math.sqrt(12.0 / (n * (n * n - 1.0))) / dt <= rate_noise * rate[c]:
            break
        half *= 2
    slope = float(rate[c])
    tangent = level[c] + slope * (t[k0:k1 + 1] - t[c])
    return dict(found=True, origin_s=float(t[k0]), duration_s=float(t[k1] - t[k0]),
                slope_Pa_s=slope, p_origin_Pa=float(tangent[0]), end_s=float(t[k1]),
                truncated=bool(k1 >= t.size - 1 - _MEDIAN_SAMPLES), tangent_s=float(t[c]),
                arrival_s=t_a, amplitude_Pa=amp, tolerance_Pa=float(band),
                max_residual_Pa=float(np.max(np.abs(p[k0:k1 + 1] - tangent))))


# ------------------------------------------------------------ other trace metrics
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
        if not _has_probe(ds, pr):
            continue
        t, p = _trace(ds, pr)
        if t_max is not None:
            keep = t <= t_max
            t, p = t[keep], p[keep]
        s = _moving_median(p)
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
    ds: xr.Dataset, probe: str, t_end: float = TEST_TIME, window: float = QUASI_STEADY_WINDOW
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
    if not _has_probe(ds, probe):
        return math.nan
    t, p = _trace(ds, probe)
    p1 = _attr(ds, "p1", float(p[0]))
    keep = (t >= 0.0) & (t <= t_end)
    if not keep.any():
        return math.nan
    seg = p[keep] - p1
    n = max(1, int(round(window / float(t[1] - t[0]))))
    return float(_moving_mean(seg, n).max()) if seg.size >= n else float(seg.mean())


def overpressure_ratio(
    ds: xr.Dataset,
    num: str = "T4",
    den: str = "T3",
    t_end: float = TEST_TIME,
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
    if not (_has_probe(ds, num) and _has_probe(ds, den)):
        return math.nan
    t, pn = _trace(ds, num)
    t2, pd_ = _trace(ds, den)
    pd_ = np.interp(t, t2, pd_)
    p1 = _attr(ds, "p1", float(pn[0]))
    p5 = _attr(ds, "p5")
    floor = min_fraction * (p5 - p1) if math.isfinite(p5) else 0.0
    keep = (t >= 0.0) & (t <= t_end) & (pd_ - p1 >= max(floor, 1e-12))
    if not keep.any():
        return math.nan
    return float(np.max((pn[keep] - p1) / (pd_[keep] - p1)))


def _first_maximum(t: np.ndarray, y: np.ndarray, drop: float, fraction: float):
    """(first maximum of y, when y first reaches ``fraction`` of it, index of the global
    maximum): the first maximum ends where y first falls ``drop`` below its running
    maximum. NaNs (and index -1) when y never rises above 0."""
    if not y.size or not np.max(y) > 0.0:
        return math.nan, math.nan, -1
    running = np.maximum.accumulate(y)
    fell = (running > 0.0) & (y < (1.0 - drop) * running)
    end = int(np.argmax(fell)) if fell.any() else y.size
    first = float(running[end - 1])
    return first, _first_crossing(t[:end], y[:end], fraction * first), int(np.argmax(y))


def skeleton_metrics(ds: xr.Dataset, test_time: float = TEST_TIME,
                     arrival_fraction: float = ARRIVAL_FRACTION,
                     peak_drop: float = PEAK_DROP, peak_fraction: float = PEAK_FRACTION,
                     late_window: tuple[float, float] = LATE_WINDOW) -> dict:
    """End-wall stress metrics of a deformable-skeleton run (empty for a rigid one).

    T5 is ``wall_stress`` (gas pressure plus intergranular stress on the end-wall), T4
    the gas pressure there, and their difference the intergranular stress at the wall.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema; only runs with a ``wall_stress`` variable count.
    test_time : float
        The T5 maximum is taken over 0 <= t <= test_time (s).
    peak_drop, peak_fraction : float
        The T5 maximum is the FIRST maximum: the largest T5 before T5 - p1 first falls
        ``peak_drop`` below its running maximum (the whole test time if it never does),
        and its time is when T5 - p1 first reaches ``peak_fraction`` of it. Why: an
        elastic skeleton loaded suddenly holds T5 on a plateau flat to a few per cent
        for about 2 L / c_s, then unloads and rings, and later maxima (the ringing on
        the rising gas pressure) can exceed the first one. The instant of the largest
        sample then wanders from one depth to the next; the onset of the first maximum,
        the compaction wave's arrival in force, does not. The largest sample over the
        test time and its instant are kept as ``T5_global_max_Pa`` and
        ``T5_global_max_time_s``.
    arrival_fraction : float
        A wave arrives when its rise first reaches this fraction of p5 - p1: the
        transmitted wave in T4 - p1, the compaction front in the intergranular stress
        T5 - T4 (the same scale for both, so the delay compares like with like).
    late_window : (float, float)
        Interval (s) of the settled levels; NaN when the record ends before its end.

    Returns
    -------
    dict
        ``T5_max_Pa`` and ``T5_max_time_s`` (the first maximum and its onset, see
        ``peak_drop``), ``T5_global_max_Pa``, ``T5_global_max_time_s``, ``T4_arrival_s``, ``compaction_arrival_s``,
        ``compaction_delay_s`` (compaction minus transmitted arrival; claim C1),
        ``T5_late_mean_Pa``, ``T4_late_mean_Pa`` (claim C4) and
        ``skeleton_wave_speed_m_s``; ``{}`` without ``wall_stress``.
    """
    if "wall_stress" not in ds.variables or not _has_probe(ds, "T4"):
        return {}
    t_all = np.asarray(ds["time"].values, dtype=float)
    t5_all = np.asarray(ds["wall_stress"].values, dtype=float)
    p4_all = np.asarray(ds["pressure"].sel(probe="T4").values, dtype=float)
    keep = np.isfinite(t_all) & np.isfinite(t5_all) & np.isfinite(p4_all)
    t, t5 = _uniform(t_all[keep], t5_all[keep])
    _, p4 = _uniform(t_all[keep], p4_all[keep])
    p1 = _attr(ds, "p1", float(p4[0]))
    scale = arrival_fraction * (_attr(ds, "p5") - p1)
    test = (t >= 0.0) & (t <= test_time)
    first, onset, k = _first_maximum(t[test], t5[test] - p1, peak_drop, peak_fraction)
    t4_arrival = _first_crossing(t, p4 - p1, scale)
    front = _first_crossing(t, t5 - p4, scale)
    late = (t >= late_window[0]) & (t <= late_window[1])
    complete = late.any() and t[-1] >= late_window[1] - 0.5 * float(t[1] - t[0])
    return {
        "T5_max_Pa": p1 + first,
        "T5_max_time_s": onset,
        "T5_global_max_Pa": float(t5[test][k]) if k >= 0 else math.nan,
        "T5_global_max_time_s": float(t[test][k]) if k >= 0 else math.nan,
        "T4_arrival_s": t4_arrival,
        "compaction_arrival_s": front,
        "compaction_delay_s": front - t4_arrival,
        "T5_late_mean_Pa": float(t5[late].mean()) if complete else math.nan,
        "T4_late_mean_Pa": float(p4[late].mean()) if complete else math.nan,
        "skeleton_wave_speed_m_s": _attr(ds, "skeleton_wave_speed_m_s"),
    }


# ------------------------------------------------------------------- table rows
def _numerics(ds: xr.Dataset) -> dict:
    try:
        num = json.loads(ds.attrs.get("scene", "{}")).get("numerics", {})
        return num if isinstance(num, dict) else {}
    except (TypeError, ValueError):
        return {}


def run_metrics(ds: xr.Dataset, test_time: float = TEST_TIME) -> dict:
    """One flat row of metrics for a run (a line of results/metrics/runs.csv).

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    test_time : float
        Test time used for P_e and the in-layer overpressures (s).

    Returns
    -------
    dict
        The spec's columns (material, depth_mm, eps, d_mm, f_mm2, C_R, C_E, P_R, P_e,
        P2, P6, slope_Pa_s, origin_s, duration_s, linear_found, cells, dx, flux, order,
        limiter) followed by: ms, p1, p5, t_R, reflection_found, test_time_complete,
        rise_time_s, max_rate_after_R_Pa_s, max_drop_frac (G trace); linear_end_s,
        linear_truncated (T4); min_rise_time_T123_s (S1); dp_T3_max_Pa, dp_T4_max_Pa
        (S2, 0 <= t <= test_time); T4_T3_ratio_max (X1); and, for a deformable run
        only, the columns of :func:`skeleton_metrics` (a rigid run's row is unchanged).
    """
    a = ds.attrs
    num = _numerics(ds)
    refl = reflection_metrics(ds, test_time) if _has_probe(ds, "G") else {}
    lin = linear_section(ds, "T4")
    rise = min_rise_time(ds, ("T1", "T2", "T3"))

    def g(d, k):
        return d.get(k, math.nan)

    return {
        "material": str(a.get("material", "")),
        "depth_mm": _attr(ds, "depth_mm"),
        "eps": _attr(ds, "eps"),
        "d_mm": _attr(ds, "d_mm"),
        "f_mm2": _attr(ds, "f_mm2"),
        "C_R": g(refl, "C_R"),
        "C_E": g(refl, "C_E"),
        "P_R": g(refl, "P_R"),
        "P_e": g(refl, "P_e"),
        "P2": g(refl, "P2"),
        "P6": _attr(ds, "p5"),
        "slope_Pa_s": lin["slope_Pa_s"],
        "origin_s": lin["origin_s"],
        "duration_s": lin["duration_s"],
        "linear_found": bool(lin["found"]),
        "cells": _attr(ds, "cells"),
        "dx": _attr(ds, "dx"),
        "flux": num.get("flux", ""),
        "order": num.get("order", ""),
        "limiter": num.get("limiter", ""),
        "ms": _attr(ds, "ms"),
        "p1": _attr(ds, "p1"),
        "p5": _attr(ds, "p5"),
        "t_R": g(refl, "t_R"),
        "reflection_found": bool(refl.get("found", False)),
        "test_time_complete": bool(refl.get("test_time_complete", False)),
        "rise_time_s": g(refl, "rise_time_s"),
        "max_rate_after_R_Pa_s": g(refl, "max_rate_Pa_s"),
        "max_drop_frac": g(refl, "max_drop_frac"),
        "linear_end_s": lin["end_s"],
        "linear_truncated": bool(lin["truncated"]),
        "min_rise_time_T123_s": rise["min"],
        "dp_T3_max_Pa": max_overpressure(ds, "T3", test_time),
        "dp_T4_max_Pa": max_overpressure(ds, "T4", test_time),
        "T4_T3_ratio_max": overpressure_ratio(ds, "T4", "T3", test_time),
        **skeleton_metrics(ds, test_time),
    }


def metrics_table(datasets: Iterable[xr.Dataset], test_time: float = TEST_TIME) -> pd.DataFrame:
    """Stack :func:`run_metrics` rows of several runs into a DataFrame.

    Parameters
    ----------
    datasets : iterable of xarray.Dataset
        Runs (a dict's ``.values()`` works too).
    test_time : float
        Passed to :func:`run_metrics`.

    Returns
    -------
    pandas.DataFrame
        One row per run, sorted by material then depth.
    """
    rows = [run_metrics(ds, test_time) for ds in datasets]
    df = pd.DataFrame(rows)
    if not df.empty:
        df = df.sort_values(["material", "depth_mm"], kind="stable").reset_index(drop=True)
    return df
