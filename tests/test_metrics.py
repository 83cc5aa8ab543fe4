"""Tests of shockbed.metrics on synthetic traces with known answers."""
import json
import math

import numpy as np
import pytest
import xarray as xr

from shockbed import metrics as M
from shockbed.metrics.longest_line import longest_line_section
from shockbed.metrics.signals import moving_median, noise_sigma

P1, P2_ATTR, P6 = 1.0e5, 1.805e5, 3.108e5
DT = 2e-6


def make_dataset(time, traces, **attrs):
    """Dataset in the shockbed schema from pressure arrays {probe: p(time)}."""
    probes = list(traces)
    p = np.vstack([np.asarray(traces[k], float) for k in probes])
    x = {"G": 0.16, "T1": 0.098, "T2": 0.058, "T3": 0.018, "T4": 0.0}
    ds = xr.Dataset(
        {"pressure": (("probe", "time"), p),
         "temperature": (("probe", "time"), np.full_like(p, 293.0)),
         "velocity": (("probe", "time"), np.zeros_like(p))},
        coords={"time": np.asarray(time, float), "probe": probes,
                "x_probe": ("probe", [x.get(k, 0.0) for k in probes])})
    base = dict(material="N2", depth_mm=37.0, eps=0.46, d_mm=1.67, f_mm2=0.00496, ms=1.3,
                p1=P1, p2=P2_ATTR, p5=P6, cells=1400.0, dx=1e-4,
                scene=json.dumps({"numerics": {"flux": "hllc", "order": 2,
                                               "limiter": "minmod"},
                                  "model": {"drag": "ergun", "B": 1.8}}),
                Conventions="CF-1.10", featureType="timeSeries")
    base.update(attrs)
    ds.attrs.update(base)
    return ds


def smear(f, t, width):
    """Box-average a function of time over ``width`` (a numerically smeared shock)."""
    if width == 0:
        return f(t)
    return np.mean([f(t + o) for o in np.linspace(-width / 2, width / 2, 41)], axis=0)


# ------------------------------------------------------------------ G trace
T_G = -2e-4 + DT * np.arange(2100)          # -0.2 .. 4 ms, steps on samples
P2, C_R_TRUE = 1.80e5, 0.6
P_R_TRUE = P2 + C_R_TRUE * (P6 - P2)
P_INF = 0.99 * P6
T_INC, T_REF, TAU = -1e-4 + DT / 2, 1.5e-4 + DT / 2, 3e-4


def g_trace(t, p_r=P_R_TRUE, p_inf=P_INF, tau=TAU):
    return (P1 + (P2 - P1) * (t >= T_INC) + (p_r - P2) * (t >= T_REF)
            + (p_inf - p_r) * (1 - np.exp(-np.clip(t - T_REF, 0, None) / tau)))


@pytest.mark.parametrize("width", [0.0, 6e-6, 1e-5])
@pytest.mark.parametrize("sigma", [0.0, 900.0, 1800.0])
def test_reflection_coefficients(width, sigma):
    rng = np.random.default_rng(12345)
    p = smear(g_trace, T_G, width) + sigma * rng.standard_normal(T_G.size)
    r = M.reflection_metrics(make_dataset(T_G, {"G": p}))
    assert r["found"] and r["incident_in_trace"] and r["test_time_complete"]
    assert r["P6"] == P6 and r["P2_attr"] == P2_ATTR
    # noise-free: a sampled step is located to half a sample; noisy: the noise of a
    # 50-us line fit and of the 0.1-ms means (sigma = 0.5 % and 1 % of P2)
    tol_cr, tol_ce = (0.003, 1e-4) if sigma == 0 else (0.015 * sigma / 900, 0.003 * sigma / 900)
    assert r["C_R"] == pytest.approx(C_R_TRUE, abs=tol_cr)
    assert r["C_E"] == pytest.approx(P_INF / P6, abs=tol_ce)
    assert r["P2"] == pytest.approx(P2, abs=1.0 if sigma == 0 else sigma / 2)
    assert r["t_R"] == pytest.approx(T_REF, abs=2 * DT)
    assert r["t_incident"] == pytest.approx(T_INC, abs=2 * DT)


def test_reflection_linear_rise_then_plateau():
    # P_R, then a linear rise over 1 ms to P_top, then flat: P_e = P_top exactly
    p_top = 0.98 * P6

    def f(t):
        base = P1 + (P2 - P1) * (t >= T_INC) + (P_R_TRUE - P2) * (t >= T_REF)
        return base + (p_top - P_R_TRUE) * np.clip((t - T_REF) / 1e-3, 0, 1)

    r = M.reflection_metrics(make_dataset(T_G, {"G": f(T_G)}))
    assert r["C_E"] == pytest.approx(p_top / P6, abs=1e-9)
    assert r["C_R"] == pytest.approx(C_R_TRUE, abs=2e-3)
    assert r["max_rate_Pa_s"] == pytest.approx((p_top - P_R_TRUE) / 1e-3, rel=0.01)
    assert r["rise_time_s"] == pytest.approx(0.8e-3, abs=M.QUASI_STEADY_WINDOW / 2)
    assert r["max_drop_frac"] == pytest.approx(0.0, abs=1e-12)


def test_reflection_small_jump_and_first_jump_counts():
    # a weak reflected jump (C_R = 0.15) followed by a larger one 0.4 ms later:
    # P_R is read at the first jump
    c_r = 0.15
    p_r = P2 + c_r * (P6 - P2)

    def f(t):
        return (P1 + (P2 - P1) * (t >= T_INC) + (p_r - P2) * (t >= T_REF)
                + 0.5 * (P6 - P2) * (t >= T_REF + 4e-4 + DT / 2))

    r = M.reflection_metrics(make_dataset(T_G, {"G": smear(f, T_G, 6e-6)}))
    assert r["C_R"] == pytest.approx(c_r, abs=2e-3)
    assert r["C_E"] == pytest.approx((p_r + 0.5 * (P6 - P2)) / P6, abs=1e-6)


def test_reflection_smoothness_orders():
    fast = M.reflection_metrics(make_dataset(T_G, {"G": g_trace(T_G, tau=1e-4)}))
    slow = M.reflection_metrics(make_dataset(T_G, {"G": g_trace(T_G, tau=8e-4)}))
    assert slow["rise_time_s"] > 3 * fast["rise_time_s"]
    assert slow["max_rate_Pa_s"] < fast["max_rate_Pa_s"]


def test_reflection_trace_after_incident_and_nonuniform_time():
    keep = T_G >= 0.0                                   # incident jump before the trace
    rng = np.random.default_rng(7)
    t = T_G[keep] + rng.uniform(-0.2, 0.2, keep.sum()) * DT   # jittered sampling
    r = M.reflection_metrics(make_dataset(t, {"G": g_trace(t)}))
    assert r["found"] and not r["incident_in_trace"]
    assert r["C_R"] == pytest.approx(C_R_TRUE, abs=0.005)
    assert r["P2"] == pytest.approx(P2, abs=1.0)


def test_reflection_absent_and_incomplete():
    only_incident = P1 + (P2 - P1) * (T_G >= T_INC)
    r = M.reflection_metrics(make_dataset(T_G, {"G": only_incident}))
    assert not r["found"] and math.isnan(r["C_R"]) and math.isnan(r["C_E"])
    short = T_G[T_G <= 1.2e-3]
    r = M.reflection_metrics(make_dataset(short, {"G": g_trace(short)}))
    assert r["found"] and not r["test_time_complete"]
    r = M.reflection_metrics(make_dataset(T_G, {"T4": g_trace(T_G)}))
    assert not r["found"]
    ds = make_dataset(T_G, {"G": g_trace(T_G)})
    del ds.attrs["p5"]
    with pytest.raises(ValueError, match="p5"):
        M.reflection_metrics(ds)


# ----------------------------------------------------------------- T4 trace
# the longest line (the former definition, kept as an alternative): a ramp of known ends
T_4 = DT * np.arange(2000)                   # 0 .. 4 ms
T_ORIGIN, DURATION, SLOPE = 5e-4, 2e-3, 5e7


def t4_trace(t, spike=True):
    p = np.where(t >= 3e-4, 1.5e5, P1)
    if spike:   # unsteady part: overshoot decaying to the start of the linear part
        u = (t - 3e-4) / 2e-4
        p = p + np.where((t >= 3e-4) & (t < T_ORIGIN), 3e4 * (1 - u) ** 2, 0.0)
    return np.where(t >= T_ORIGIN, 1.5e5 + SLOPE * np.clip(t - T_ORIGIN, 0, DURATION), p)


# the filtration tangent (the default): an S-shaped rise of known steepest rate
T_MID, TAU_S = 1.5e-3, 4e-4            # inflection and width of the rise (s)
RISE = 2.0e5


def s_trace(t, jump=0.0, ring=0.0, t_jump=3e-4):
    """p1 + a logistic rise (max rate RISE / (4 TAU_S) at T_MID), after an optional jump."""
    p = P1 + RISE / (1.0 + np.exp(-(t - T_MID) / TAU_S))
    after = t >= t_jump
    p = p + jump * after
    # ringing behind the jump: a decaying oscillation (period 40 us)
    return p + ring * after * np.exp(-np.clip(t - t_jump, 0, None) / 5e-5) \
        * np.sin(2 * np.pi * np.clip(t - t_jump, 0, None) / 4e-5)


def s_band_origin(band):
    """Where the logistic leaves its inflection tangent by ``band`` Pa (before T_MID).

    The tangent's slope is the metric's: a least-squares line over the 0.1-ms window.
    """
    w = T_MID + DT * np.arange(-25, 26)
    slope = np.polyfit(w - T_MID, s_trace(w), 1)[0]
    t = T_MID - DT * np.arange(2000)
    tangent = P1 + RISE / 2 + slope * (t - T_MID)
    dev = np.abs(s_trace(t) - tangent)
    return float(t[np.argmax(dev > band)] + DT)


@pytest.mark.parametrize("jump", [0.0, 2e4])
def test_filtration_tangent_of_an_s_rise(jump):
    # with a jump (and its ringing) at the arrival of the transmitted wave, the steepest
    # rate of the trace is the jump's: it must not be taken
    p = s_trace(T_4, jump=jump, ring=jump / 4)
    r = M.linear_section(make_dataset(T_4, {"T4": p}))
    assert r["found"] and not r["truncated"]
    assert r["slope_Pa_s"] == pytest.approx(RISE / (4 * TAU_S), rel=0.005)
    assert r["tangent_s"] == pytest.approx(T_MID, abs=2e-5)
    # the band: 2 % of the amplitude plus 4 x the (difference-based) noise estimate
    amp = float(np.ptp(moving_median(p)))
    assert r["tolerance_Pa"] == pytest.approx(0.02 * amp + 4 * noise_sigma(p))
    assert r["origin_s"] == pytest.approx(s_band_origin(r["tolerance_Pa"]), abs=2 * DT)
    assert r["origin_s"] < T_MID < r["end_s"]


@pytest.mark.parametrize("tol", [0.01, 0.04])
def test_filtration_tangent_slope_does_not_follow_the_tolerance(tol):
    ds = make_dataset(T_4, {"T4": s_trace(T_4)})
    base, other = M.linear_section(ds), M.linear_section(ds, tol=tol)
    assert other["slope_Pa_s"] == base["slope_Pa_s"]
    # the band moves the ends only: a wider band starts the section earlier
    assert (other["origin_s"] < base["origin_s"]) == (tol > 0.02)


def test_filtration_tangent_noise_widens_the_rate_window():
    rng = np.random.default_rng(2024)
    p = s_trace(T_4) + 500.0 * rng.standard_normal(T_4.size)
    r = M.linear_section(make_dataset(T_4, {"T4": p}))
    assert r["found"]
    # the largest of noisy rates is biased up by about its noise (1 % after widening)
    assert r["slope_Pa_s"] == pytest.approx(RISE / (4 * TAU_S), rel=0.02)
    assert r["tangent_s"] == pytest.approx(T_MID, abs=1e-4)


def test_filtration_tangent_of_a_ramp():
    # a line after the jump: every sample is as steep; the section is the ramp plus the
    # band's reach into the flat parts on either side
    r = M.linear_section(make_dataset(T_4, {"T4": t4_trace(T_4, spike=False)}))
    assert r["found"] and r["slope_Pa_s"] == pytest.approx(SLOPE, rel=1e-6)
    reach = r["tolerance_Pa"] / SLOPE
    assert r["origin_s"] == pytest.approx(T_ORIGIN - reach, abs=2 * DT)
    assert r["end_s"] == pytest.approx(T_ORIGIN + DURATION + reach, abs=2 * DT)


def test_filtration_tangent_truncated():
    t = T_4[T_4 <= T_MID + 2e-4]
    r = M.linear_section(make_dataset(t, {"T4": s_trace(t)}))
    assert r["found"] and r["truncated"]


@pytest.mark.parametrize("ring", [0.0, 3e4])
def test_a_jump_and_its_ringing_give_no_section(ring):
    # a shallow layer: T4 is the reflected-shock jump to the plateau, then ringing
    t_jump = 3e-4 + DT / 2
    p = np.where(T_4 >= t_jump, P1 + 2.1e5, P1) + ring * (T_4 >= t_jump) * np.exp(
        -np.clip(T_4 - t_jump, 0, None) / 1e-4) * np.sin(2 * np.pi * (T_4 - t_jump) / 6e-5)
    r = M.linear_section(make_dataset(T_4, {"T4": smear(lambda x: np.interp(x, T_4, p),
                                                         T_4, 6e-6)}))
    assert r["found"] is False and math.isnan(r["slope_Pa_s"])


def test_a_concave_rise_after_a_jump_gives_no_section():
    # the rate falls from the jump on (no inflection): no rate maximum to take a tangent at
    t_jump = 3e-4
    u = np.clip(T_4 - t_jump, 0, None)
    p = P1 + (T_4 >= t_jump) * (5e4 + 1.6e5 * (1 - np.exp(-u / 3e-4)))
    r = M.linear_section(make_dataset(T_4, {"T4": p}))
    assert r["found"] is False


@pytest.mark.parametrize("spike", [True, False])
def test_longest_line_exact(spike):
    r = longest_line_section(make_dataset(T_4, {"T4": t4_trace(T_4, spike)}))
    assert r["found"] and not r["truncated"]
    assert r["origin_s"] == pytest.approx(T_ORIGIN, abs=2e-5)
    assert r["duration_s"] == pytest.approx(DURATION, rel=0.02)
    assert r["slope_Pa_s"] == pytest.approx(SLOPE, rel=0.002)
    assert r["p_origin_Pa"] == pytest.approx(1.5e5 + SLOPE * (r["origin_s"] - T_ORIGIN),
                                             abs=1e3)
    assert r["arrival_s"] == pytest.approx(3e-4, abs=DT)


def test_longest_line_noise():
    rng = np.random.default_rng(2024)
    p = t4_trace(T_4) + 500.0 * rng.standard_normal(T_4.size)
    r = longest_line_section(make_dataset(T_4, {"T4": p}))
    assert r["found"]
    assert r["origin_s"] == pytest.approx(T_ORIGIN, abs=5e-5)
    assert r["duration_s"] == pytest.approx(DURATION, rel=0.05)
    assert r["slope_Pa_s"] == pytest.approx(SLOPE, rel=0.01)


def test_longest_line_truncated():
    t = T_4[T_4 <= 2e-3]
    r = longest_line_section(make_dataset(t, {"T4": t4_trace(t)}))
    assert r["found"] and r["truncated"]
    assert r["slope_Pa_s"] == pytest.approx(SLOPE, rel=0.002)


@pytest.mark.parametrize("section", [M.linear_section, longest_line_section])
@pytest.mark.parametrize("kind", ["flat", "noise", "step", "noisy step", "missing"])
def test_linear_section_absent(kind, section):
    rng = np.random.default_rng(5)
    noise = 500.0 * rng.standard_normal(T_4.size)
    step = np.where(T_4 >= 1e-3, 2e5, P1)
    p = {"flat": np.full(T_4.size, P1), "noise": P1 + noise, "step": step,
         "noisy step": step + noise, "missing": step}[kind]
    probe = "T3" if kind == "missing" else "T4"
    r = section(make_dataset(T_4, {probe: p}))
    assert r["found"] is False
    assert all(math.isnan(r[k]) for k in ("origin_s", "duration_s", "slope_Pa_s",
                                          "p_origin_Pa"))


# ------------------------------------------------------- other trace metrics
def test_min_rise_time_step_vs_fan():
    step = P1 + 1e5 * (T_4 >= 1e-3 + DT / 2)
    fan = P1 + 0.5e5 * (1 + np.tanh((T_4 - 1e-3) / 2e-4))
    ds = make_dataset(T_4, {"T1": fan, "T2": step, "T3": np.full(T_4.size, P1)})
    r = M.min_rise_time(ds)
    assert r["T2"] <= 2 * DT
    # tanh: 10 % of the rise in about 0.2 * 2e-4 s
    assert r["T1"] == pytest.approx(0.2 * 2e-4, rel=0.1)
    assert math.isnan(r["T3"]) and r["min"] == r["T2"]
    r = M.min_rise_time(make_dataset(T_4, {"T1": fan, "T3": fan}))
    assert r["min"] == pytest.approx(r["T1"]) and "T2" not in r


def test_overpressure_and_ratio():
    p3 = np.where(T_4 >= 5e-4, P1 + 1e5, P1)
    p4 = np.where(T_4 >= 5e-4, P1 + 2.5e5, P1)
    ds = make_dataset(T_4, {"T3": p3, "T4": p4})
    assert M.max_overpressure(ds, "T3") == pytest.approx(1e5)
    assert M.max_overpressure(ds, "T4", t_end=1e-3) == pytest.approx(2.5e5)
    assert M.overpressure_ratio(ds, "T4", "T3") == pytest.approx(2.5)
    assert math.isnan(M.max_overpressure(ds, "G"))
    assert math.isnan(M.overpressure_ratio(ds, "T4", "T1"))


# ------------------------------------------------------------------- tables
SPEC_KEYS = ["material", "depth_mm", "eps", "d_mm", "f_mm2", "C_R", "C_E", "P_R", "P_e",
             "P2", "P6", "slope_Pa_s", "origin_s", "duration_s", "linear_found", "cells",
             "dx", "flux", "order", "limiter"]


def _full_run(depth, **attrs):
    t = T_G
    traces = {"G": g_trace(t), "T3": np.where(t >= 2e-4, 2.9e5, P1),
              "T4": t4_trace(t - 2e-4 + T_4[0])}
    return make_dataset(t, traces, depth_mm=depth, **attrs)


def test_run_metrics_row():
    row = M.run_metrics(_full_run(37.0))
    assert list(row)[: len(SPEC_KEYS)] == SPEC_KEYS
    assert row["material"] == "N2" and row["flux"] == "hllc" and row["order"] == 2
    assert row["C_R"] == pytest.approx(C_R_TRUE, abs=0.003)
    assert row["linear_found"] and row["slope_Pa_s"] == pytest.approx(SLOPE, rel=0.005)
    assert row["dp_T3_max_Pa"] == pytest.approx(1.9e5)
    assert math.isnan(row["min_rise_time_T123_s"]) is False   # T3 present: a step
    ds = _full_run(37.0)
    del ds.attrs["scene"]
    row = M.run_metrics(ds)
    assert row["flux"] == "" and row["limiter"] == ""


def test_metrics_table_sorted():
    df = M.metrics_table([_full_run(84.0), _full_run(22.0, material="N1"), _full_run(22.0)])
    assert list(df["material"]) == ["N1", "N2", "N2"]
    assert list(df["depth_mm"]) == [22.0, 22.0, 84.0]
    assert set(SPEC_KEYS) <= set(df.columns)
    assert M.metrics_table([]).empty


def test_rate_on_reference_section():
    """The rate of one trace over another's linear section: ringing averages out, a
    steeper trace shows, a reference without a section gives NaN."""
    ref = make_dataset(T_4, {"T4": s_trace(T_4)})
    sec = M.linear_section(ref)
    same = M.rate_on_reference_section(ref, ref)
    assert same["slope_on_reference_Pa_s"] == same["reference_rate_Pa_s"]
    assert (same["reference_origin_s"], same["reference_end_s"]) == (sec["origin_s"], sec["end_s"])
    # a 10 % steeper rise over the same interval, and a fast ringing on top of the reference
    inside = (T_4 >= sec["origin_s"]) & (T_4 <= sec["end_s"])
    steeper = s_trace(T_4) + 0.1 * same["reference_rate_Pa_s"] * np.clip(T_4 - sec["origin_s"], 0, None)
    r = M.rate_on_reference_section(make_dataset(T_4, {"T4": steeper}), ref)
    assert r["slope_on_reference_Pa_s"] / r["reference_rate_Pa_s"] == pytest.approx(1.1, rel=1e-6)
    period = (sec["end_s"] - sec["origin_s"]) / 6
    ring = s_trace(T_4) + 3e3 * np.sin(2 * np.pi * (T_4 - sec["origin_s"]) / period)
    r = M.rate_on_reference_section(make_dataset(T_4, {"T4": ring}), ref)
    assert abs(r["slope_on_reference_Pa_s"] / r["reference_rate_Pa_s"] - 1) < 0.05
    assert np.count_nonzero(inside) > 10
    flat = make_dataset(T_4, {"T4": np.full_like(T_4, P1)})
    assert math.isnan(M.rate_on_reference_section(ref, flat)["slope_on_reference_Pa_s"])
