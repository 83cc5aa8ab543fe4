"""The end-wall section: the filtration tangent of T4 and rates over a given section.

- :func:`linear_section` -- origin, duration and slope of the near-linear filtration
  part of the end-wall signal T4 (the paper's section 4.3, figures 7-13): the tangent
  at the steepest point of the rise that the trace follows.
- :func:`rate_on_reference_section` -- the rate of one run's T4 over another run's
  linear section (the deformable T4 over the rigid model's filtration section: claim C3).

Why the steepest followed tangent: the former reading, the longest window a line fits
(:func:`shockbed.metrics.longest_line.longest_line_section`), switches between the
steep middle of an S-shaped rise and its slow approach to the plateau as L or the grid
change; the steepest followed tangent is a local property of the rise (a broad maximum
of the rate), so it moves smoothly with L and the grid, and halving or doubling the
tolerance leaves it in place. :func:`end_wall_trace` and :func:`no_section` are the
steps both readings share.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from numba import njit

from .signals import MEDIAN_SAMPLES, fit_line, has_probe, moving_median, noise_sigma, probe_trace


def no_section(**extra) -> dict:
    """The record of an end-wall section that was not found.

    Parameters
    ----------
    **extra
        Entries known anyway (``amplitude_Pa``, ``arrival_s``, ``tolerance_Pa``).

    Returns
    -------
    dict
        The keys of :func:`linear_section`, ``found`` False, NaN values otherwise.
    """
    d = dict(found=False, origin_s=math.nan, duration_s=math.nan, slope_Pa_s=math.nan,
             p_origin_Pa=math.nan, end_s=math.nan, truncated=False, tangent_s=math.nan,
             arrival_s=math.nan,
             amplitude_Pa=math.nan, tolerance_Pa=math.nan, max_residual_Pa=math.nan)
    d.update(extra)
    return d


def end_wall_trace(ds: xr.Dataset, probe: str, t_max: float | None, snr_min: float,
                   arrival_fraction: float):
    """Steps 1-2 of both end-wall sections: the trace, its amplitude and its arrival.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    probe : str
        Probe name.
    t_max : float or None
        Ignore samples after this time.
    snr_min : float
        The amplitude must exceed this many times the noise.
    arrival_fraction : float
        Arrival: the first sample this fraction of the amplitude above the first one.

    Returns
    -------
    tuple or dict
        (t, p, s, A, sigma, arrival index): times, samples, their moving median, its
        amplitude, the noise and the arrival; or a :func:`no_section` record (no
        probe, too short, no signal above the noise, no arrival).
    """
    if not has_probe(ds, probe):
        return no_section()
    t, p = probe_trace(ds, probe)
    if t_max is not None:
        keep = t <= t_max
        t, p = t[keep], p[keep]
    if t.size < 16:
        return no_section()
    s = moving_median(p)
    amp = float(s.max() - s.min())
    sigma = noise_sigma(p)
    if not amp > max(snr_min * sigma, 1e-9 * float(np.mean(np.abs(p)))):
        return no_section(amplitude_Pa=amp)
    i_a = int(np.argmax(s >= s[0] + arrival_fraction * amp))
    if s[i_a] < s[0] + arrival_fraction * amp:
        return no_section(amplitude_Pa=amp)
    return t, p, s, amp, sigma, i_a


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


def _jump_samples(s: np.ndarray, short: int, long: int, ratio: float,
                  min_jump: float) -> np.ndarray:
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
    c, k0, k1 = _tangent_search(t, s, order, rate, level, ok, jump, band, MEDIAN_SAMPLES,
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
        ``found, origin_s, duration_s, slope_Pa_s, p_origin_Pa`` (docs/metrics.md)
        and ``end_s, truncated`` (section reaches the end of the trace), ``tangent_s``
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
    """
    pre = end_wall_trace(ds, probe, t_max, snr_min, arrival_fraction)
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
            return no_section(amplitude_Pa=amp, arrival_s=t_a, tolerance_Pa=band)
        c, k0, k1, rate, level = found
        n = 2 * half + 1
        if sigma * math.sqrt(12.0 / (n * (n * n - 1.0))) / dt <= rate_noise * rate[c]:
            break
        half *= 2
    slope = float(rate[c])
    tangent = level[c] + slope * (t[k0:k1 + 1] - t[c])
    return dict(found=True, origin_s=float(t[k0]), duration_s=float(t[k1] - t[k0]),
                slope_Pa_s=slope, p_origin_Pa=float(tangent[0]), end_s=float(t[k1]),
                truncated=bool(k1 >= t.size - 1 - MEDIAN_SAMPLES), tangent_s=float(t[c]),
                arrival_s=t_a, amplitude_Pa=amp, tolerance_Pa=float(band),
                max_residual_Pa=float(np.max(np.abs(p[k0:k1 + 1] - tangent))))

def rate_on_reference_section(ds: xr.Dataset, reference: xr.Dataset, probe: str = "T4") -> dict:
    """The rate of ``ds``'s trace over the linear section of ``reference``'s.

    Claim C3 asks whether the deformable level's end-wall pressure rate differs from
    the filtration model's. On a deformable T4 the steepest-tangent section of
    :func:`linear_section` locks onto short rate bursts of the skeleton's ringing (N2,
    138 mm: 1.06e8 against the rigid 5.6e7 Pa/s, over 0.3 ms of a 2.2 ms section), so the
    two sections would measure different things. The least-squares rate of ``ds`` over
    the reference's own section compares like with like: the same interval, the same
    fit, any ringing averaged over the section's length.

    Parameters
    ----------
    ds : xarray.Dataset
        The run whose rate is measured (the deformable level).
    reference : xarray.Dataset
        The run whose linear section sets the interval (the rigid model, same case).
    probe : str
        Probe name.

    Returns
    -------
    dict
        ``slope_on_reference_Pa_s`` and ``reference_rate_Pa_s``: the least-squares rates
        of ``ds`` and of ``reference`` over the reference's section (the same estimator
        on both; NaN when the reference has no section or ``ds`` lacks the probe), and
        ``reference_origin_s``, ``reference_end_s``: the section.
    """
    sec = linear_section(reference, probe)
    out = {"slope_on_reference_Pa_s": math.nan, "reference_rate_Pa_s": math.nan,
           "reference_origin_s": sec["origin_s"], "reference_end_s": sec["end_s"]}
    if not (sec["found"] and has_probe(ds, probe)):
        return out
    for key, run in (("slope_on_reference_Pa_s", ds), ("reference_rate_Pa_s", reference)):
        t, p = probe_trace(run, probe)
        inside = (t >= sec["origin_s"]) & (t <= sec["end_s"])
        if np.count_nonzero(inside) >= 3:
            out[key] = fit_line(t[inside], p[inside])[0]
    return out
