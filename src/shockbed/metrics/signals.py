"""The trace tools every metric shares: probe samples, smoothing, noise, lines, crossings.

A run in the shockbed schema holds ``pressure`` on (time, probe) and the case's
scalars in ``attrs`` (p1, p2, p5, ms, ...); see docs/metrics.md for the conventions.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

#: width of the moving average that defines a "quasi-steady" pressure (s)
QUASI_STEADY_WINDOW = 1e-4
#: width of the moving median that smooths every trace before any detection (samples)
MEDIAN_SAMPLES = 5


def has_probe(ds: xr.Dataset, probe: str) -> bool:
    """Whether the run has a probe of that name.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    probe : str
        Probe name.

    Returns
    -------
    bool
    """
    return "probe" in ds.coords and probe in list(np.asarray(ds["probe"].values).astype(str))


def probe_trace(ds: xr.Dataset, probe: str) -> tuple[np.ndarray, np.ndarray]:
    """Finite (time, pressure) samples of one probe, on a uniform time grid.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    probe : str
        Probe name.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Times (s) and pressures (Pa), resampled by :func:`uniform_grid`.

    Raises
    ------
    KeyError
        When the run has no such probe.
    """
    if not has_probe(ds, probe):
        raise KeyError(f"probe {probe!r} not in dataset")
    p = np.asarray(ds["pressure"].sel(probe=probe).values, dtype=float)
    t = np.asarray(ds["time"].values, dtype=float)
    keep = np.isfinite(p) & np.isfinite(t)
    return uniform_grid(t[keep], p[keep])


def uniform_grid(t: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Resample onto a uniform grid (median spacing) when the input is not uniform.

    Parameters
    ----------
    t, p : numpy.ndarray
        Increasing times and the samples at them.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The input itself when it is uniform to 1e-6 of the spacing (or has fewer than 3
        samples), else linear interpolation onto the median spacing.
    """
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


def moving_median(p: np.ndarray, n: int = MEDIAN_SAMPLES) -> np.ndarray:
    """Centred moving median (edge-padded): removes noise but keeps steps sharp.

    Parameters
    ----------
    p : numpy.ndarray
        Samples.
    n : int
        Window (samples); a copy of ``p`` when ``n <= 1`` or ``p`` is shorter.

    Returns
    -------
    numpy.ndarray
        Same length as ``p``.
    """
    if n <= 1 or p.size < n:
        return p.copy()
    h = n // 2
    padded = np.pad(p, h, mode="edge")
    return np.median(np.lib.stride_tricks.sliding_window_view(padded, n), axis=1)


def moving_mean(p: np.ndarray, n: int) -> np.ndarray:
    """Moving mean over full windows only.

    Parameters
    ----------
    p : numpy.ndarray
        Samples.
    n : int
        Window (samples).

    Returns
    -------
    numpy.ndarray
        Length ``p.size - n + 1``.
    """
    c = np.concatenate(([0.0], np.cumsum(p)))
    return (c[n:] - c[:-n]) / n


def noise_sigma(p: np.ndarray) -> float:
    """Robust noise level from first differences (MAD); ~0 for smooth signals.

    Parameters
    ----------
    p : numpy.ndarray
        Samples.

    Returns
    -------
    float
        The standard deviation of white noise that would give these differences.
    """
    if p.size < 3:
        return 0.0
    d = np.diff(p)
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / math.sqrt(2.0))


def fit_line(t: np.ndarray, p: np.ndarray) -> tuple[float, float]:
    """Least-squares line through (t, p).

    Parameters
    ----------
    t, p : numpy.ndarray
        Times and samples.

    Returns
    -------
    (float, float)
        Slope and value at ``t[0]``; slope 0 and the mean when ``t`` spans no time.
    """
    x = t - t[0]
    if x.size < 2 or np.ptp(x) == 0:
        return 0.0, float(np.mean(p))
    b, a = np.polyfit(x, p, 1)
    return float(b), float(a)


def first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """Time of the first upward crossing of ``level`` (linear interpolation).

    Parameters
    ----------
    t, y : numpy.ndarray
        Times and samples.
    level : float
        The level.

    Returns
    -------
    float
        ``t[0]`` when ``y[0]`` is at or above the level already; NaN if never reached.
    """
    above = y >= level
    if not above.any():
        return math.nan
    k = int(np.argmax(above))
    if k == 0:
        return float(t[0])
    y0, y1 = y[k - 1], y[k]
    return float(t[k - 1] + (level - y0) / (y1 - y0) * (t[k] - t[k - 1]))


def float_attr(ds: xr.Dataset, key: str, default=math.nan) -> float:
    """A run attribute as a float.

    Parameters
    ----------
    ds : xarray.Dataset
        A run in the shockbed schema.
    key : str
        Attribute name.
    default : float
        Returned when the attribute is absent or not a number.

    Returns
    -------
    float
    """
    try:
        return float(ds.attrs[key])
    except (KeyError, TypeError, ValueError):
        return default


def first_maximum(t: np.ndarray, y: np.ndarray, drop: float, fraction: float):
    """The first maximum of a rising signal (the end-wall stress T5, the spike of T4).

    The first maximum ends where y first falls ``drop`` (a fraction) below its running
    maximum; its onset is when y first reaches ``fraction`` of it.

    Returns
    -------
    tuple
        (first maximum of y, its onset time, index of the global maximum, index of the
        first maximum); NaNs and indices -1 when y never rises above 0.
    """
    if not y.size or not np.max(y) > 0.0:
        return math.nan, math.nan, -1, -1
    running = np.maximum.accumulate(y)
    fell = (running > 0.0) & (y < (1.0 - drop) * running)
    end = int(np.argmax(fell)) if fell.any() else y.size
    first = float(running[end - 1])
    return (first, first_crossing(t[:end], y[:end], fraction * first), int(np.argmax(y)),
            int(np.argmax(y[:end])))
