"""The longest line of an end-wall trace: the former reading of the linear section.

Not the pipeline's reading (:func:`shockbed.metrics.linear_section` is, and nothing in
the pipeline calls this module): on an S-shaped filtration trace the longest window a
line fits within the tolerance is sometimes the steep middle and sometimes the slow
approach to the plateau, and which one wins flips from one depth or grid to the next.
Kept as the alternative reading that shows that difference: docs/metrics.md (its grid
and work-precision tables, "old metric" and "before") and docs/experiments.md (the
slope's sensitivity to noise) compare the two readings with it.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from numba import njit

from .section import end_wall_trace, no_section
from .signals import MEDIAN_SAMPLES, fit_line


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


def _grow(resid, k, step, limit, band, patience=MEDIAN_SAMPLES):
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
        ``found, origin_s, duration_s, slope_Pa_s, p_origin_Pa`` (docs/metrics.md)
        and ``end_s, truncated`` (section reaches the end of the trace), ``arrival_s,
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
    pre = end_wall_trace(ds, probe, t_max, snr_min, arrival_fraction)
    if isinstance(pre, dict):
        return pre
    t, p, s, amp, sigma, i_a = pre
    t_a = float(t[i_a])

    # stage 1 on block averages
    ts, ps = t[i_a:], p[i_a:]
    per = max(1, int(math.ceil(ts.size / n_bins)))
    nb = ts.size // per
    if nb < 3:
        return no_section(amplitude_Pa=amp, arrival_s=t_a)
    tb = ts[: nb * per].reshape(nb, per).mean(axis=1)
    yb = ps[: nb * per].reshape(nb, per).mean(axis=1)
    tol_abs = tol * amp + noise_k * sigma / math.sqrt(per)
    ib, jb = _longest_line(tb, yb, tol_abs, min_rise * amp, min_duration, 5)
    if ib < 0:
        return no_section(amplitude_Pa=amp, arrival_s=t_a, tolerance_Pa=tol_abs)

    # stage 2 at sample resolution (indices into ts/ps)
    k_lo = max(ib * per - per, 0)
    k_hi = min((jb + 1) * per - 1 + per, ts.size - 1)
    m = jb - ib + 1
    c0, c1 = (ib + m // 4) * per, (jb - m // 4 + 1) * per - 1
    b, a = fit_line(ts[c0:c1 + 1], ps[c0:c1 + 1])
    ss = s[i_a:]
    resid = np.abs(ss - (a + b * (ts - ts[c0])))
    # noise of s measured on the core itself (the median filter correlates samples,
    # so a difference-based estimate would be too small)
    core = ss[c0:c1 + 1] - (a + b * (ts[c0:c1 + 1] - ts[c0]))
    sigma_s = 1.4826 * float(np.median(np.abs(core - np.median(core))))
    band = refine_tol * amp + noise_k * sigma_s
    k0 = _grow(resid, c0, -1, k_lo, band)
    k1 = _grow(resid, c1, +1, k_hi, band)
    slope, p0 = fit_line(ts[k0:k1 + 1], ps[k0:k1 + 1])
    duration = float(ts[k1] - ts[k0])
    if not (slope > 0 and duration >= min_duration and slope * duration >= min_rise * amp):
        k0, k1 = ib * per, (jb + 1) * per - 1       # fall back to the stage-1 window
        slope, p0 = fit_line(ts[k0:k1 + 1], ps[k0:k1 + 1])
        duration = float(ts[k1] - ts[k0])
    fit = p0 + slope * (ts[k0:k1 + 1] - ts[k0])
    return dict(found=True, origin_s=float(ts[k0]), duration_s=duration,
                slope_Pa_s=float(slope), p_origin_Pa=float(p0), end_s=float(ts[k1]),
                truncated=bool(k1 >= ts.size - per), arrival_s=t_a, amplitude_Pa=amp,
                tolerance_Pa=float(tol_abs),
                max_residual_Pa=float(np.max(np.abs(ps[k0:k1 + 1] - fit))))
