"""The deformable level's end-wall stress T5: its first maximum and the arrivals.

:func:`skeleton_metrics` reads T5 (``wall_stress``: gas pressure plus intergranular
stress on the end-wall) and the gas pressure T4 there: the first maximum of T5 and its
onset, the compaction front's arrival at the end-wall against the transmitted wave's,
and the late levels of T5 and T4 (claims C1-C5, figures 6 and 9-13 (a)).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..constants import TEST_TIME_S
from .signals import first_crossing, first_maximum, float_attr, has_probe, uniform_grid

#: a wave "arrives" at the end-wall when its rise reaches this fraction of p5 - p1
ARRIVAL_FRACTION = 0.05
#: claim C1's other readings of "arrives": 20 % and 50 % of p5 - p1
OTHER_ARRIVAL_FRACTIONS = (0.2, 0.5)
#: the first T5 maximum ends where T5 - p1 falls this fraction below its running maximum
PEAK_DROP = 0.10
#: its time is when T5 - p1 first reaches this fraction of that maximum (the onset)
PEAK_FRACTION = 0.95
#: window of the late (settled) end-wall levels of claim C4 (s)
LATE_WINDOW = (5e-3, 6e-3)


def skeleton_metrics(ds: xr.Dataset, test_time: float = TEST_TIME_S,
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
        ``T5_global_max_time_s``. Both are sought from T5's arrival (T5 - p1 first
        reaching ``arrival_fraction`` of p5 - p1): before it a layer at rest holds T5 -
        p1 at its gravity pre-stress, or at round-off, whose wiggles have maxima too.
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
        ``peak_drop``), ``T5_global_max_Pa``, ``T5_global_max_time_s``, ``T4_arrival_s``,
        ``compaction_arrival_s``, ``compaction_delay_s`` (compaction minus transmitted
        arrival; claim C1), ``T5_late_mean_Pa``, ``T4_late_mean_Pa`` (claim C4) and
        ``skeleton_wave_speed_m_s``; ``{}`` without ``wall_stress``.
    """
    if "wall_stress" not in ds.variables or not has_probe(ds, "T4"):
        return {}
    t_all = np.asarray(ds["time"].values, dtype=float)
    t5_all = np.asarray(ds["wall_stress"].values, dtype=float)
    p4_all = np.asarray(ds["pressure"].sel(probe="T4").values, dtype=float)
    keep = np.isfinite(t_all) & np.isfinite(t5_all) & np.isfinite(p4_all)
    t, t5 = uniform_grid(t_all[keep], t5_all[keep])
    _, p4 = uniform_grid(t_all[keep], p4_all[keep])
    p1 = float_attr(ds, "p1", float(p4[0]))
    scale = arrival_fraction * (float_attr(ds, "p5") - p1)
    test = (t >= 0.0) & (t <= test_time)
    # the maximum is sought once T5 has arrived: before, a layer at rest holds T5 - p1 at
    # its gravity pre-stress or at round-off, whose wiggles have "maxima" too
    arrived = test & (t >= first_crossing(t, t5 - p1, scale))
    first, onset, k, k_first = first_maximum(t[arrived], t5[arrived] - p1, peak_drop,
                                             peak_fraction)
    t4_arrival = first_crossing(t, p4 - p1, scale)
    front = first_crossing(t, t5 - p4, scale)
    late = (t >= late_window[0]) & (t <= late_window[1])
    complete = late.any() and t[-1] >= late_window[1] - 0.5 * float(t[1] - t[0])
    peak_at = float(t[arrived][k_first]) if k_first >= 0 else math.nan
    wall_eps = None
    if "wall_porosity" in ds.variables:
        _, wall_eps = uniform_grid(t_all[keep], np.asarray(ds["wall_porosity"].values,
                                                           dtype=float)[keep])
    relax = relaxation_metrics(t, t5 - p4, peak_at, float_attr(ds, "p5") - p1, wall_eps)
    # claim C1's other readings: the arrivals at higher thresholds
    for f in OTHER_ARRIVAL_FRACTIONS:
        level = f * (float_attr(ds, "p5") - p1)
        relax[f"compaction_delay_{f * 100:.0f}_s"] = (first_crossing(t, t5 - p4, level)
                                                     - first_crossing(t, p4 - p1, level))
    return {
        "T5_max_Pa": p1 + first,
        "T5_max_time_s": onset,
        "T5_global_max_Pa": float(t5[arrived][k]) if k >= 0 else math.nan,
        "T5_global_max_time_s": float(t[arrived][k]) if k >= 0 else math.nan,
        "T4_arrival_s": t4_arrival,
        "compaction_arrival_s": front,
        "compaction_delay_s": front - t4_arrival,
        "T5_late_mean_Pa": float(t5[late].mean()) if complete else math.nan,
        "T4_late_mean_Pa": float(p4[late].mean()) if complete else math.nan,
        "skeleton_wave_speed_m_s": float_attr(ds, "skeleton_wave_speed_m_s"),
        **relax,
    }


#: claim C5: the grain stress at the wall has "relaxed" below this fraction of p5 - p1
SETTLED_FRACTION = 0.05


def relaxation_metrics(t: np.ndarray, gap: np.ndarray, peak_at: float, scale: float,
                       wall_eps: np.ndarray | None = None,
                       settled_fraction: float = SETTLED_FRACTION) -> dict:
    """How the intergranular stress at the end-wall relaxes after the first T5 maximum.

    Claim C5: "after the maximum, the compressive stress signal decreases but the
    porosity increases until T4 and T5 register the same equilibrium pressure".

    Parameters
    ----------
    t : numpy.ndarray
        Uniform sample times (s).
    gap : numpy.ndarray
        T5 - T4, the intergranular stress at the wall (Pa).
    peak_at : float
        Time of the first T5 maximum's largest sample (s; NaN: none).
    scale : float
        p5 - p1 (Pa).
    wall_eps : numpy.ndarray, optional
        Porosity of the grains at the end-wall on ``t`` (the run's ``wall_porosity``).
    settled_fraction : float
        The stress has relaxed when ``gap`` falls below this fraction of ``scale``.

    Returns
    -------
    dict
        ``T5_gap_at_max_Pa`` (T5 - T4 at the first maximum), ``T5_gap_settled_s`` (first
        time after it that the gap is below ``settled_fraction`` of p5 - p1; NaN if
        never), ``T5_gap_renewed_ratio`` (largest gap after the gap first fell below half
        its value at the maximum, over that value: a renewed compressive pulse is > 0.5;
        NaN if it never fell so far), ``wall_eps_at_max`` and ``wall_eps_rise`` (the wall
        porosity at the maximum, and its change from there to the settled time or the
        end of the record; NaN without ``wall_eps``).
    """
    out = {"T5_gap_at_max_Pa": math.nan, "T5_gap_settled_s": math.nan,
           "T5_gap_renewed_ratio": math.nan, "wall_eps_at_max": math.nan,
           "wall_eps_rise": math.nan}
    if not math.isfinite(peak_at) or not t.size:
        return out
    k = min(int(np.searchsorted(t, peak_at)), t.size - 1)
    top = float(gap[k])
    out["T5_gap_at_max_Pa"] = top
    after = np.arange(t.size) > k
    settled = after & (gap < settled_fraction * scale)
    end = int(np.argmax(settled)) if settled.any() else t.size - 1
    if settled.any():
        out["T5_gap_settled_s"] = float(t[end])
    half = after & (gap < 0.5 * top)
    if top > 0.0 and half.any():
        j = int(np.argmax(half))
        out["T5_gap_renewed_ratio"] = float(np.max(gap[j:]) / top)
    if wall_eps is not None:
        out["wall_eps_at_max"] = float(wall_eps[k])
        out["wall_eps_rise"] = float(wall_eps[end] - wall_eps[k])
    return out
