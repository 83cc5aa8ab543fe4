"""metrics.skeleton_metrics on synthetic end-wall records whose answers are known."""
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from shockbed import metrics, runs
from shockbed.pipeline import metrics_csv
from shockbed.scene import Scene
from shockbed.simulate import simulate

P1, P5 = 1.0e5, 3.1e5


def _record(t, t4, t5):
    ds = xr.Dataset(
        {"pressure": (("probe", "time"), np.vstack([t4, t4])),
         "wall_stress": (("time",), t5)},
        coords={"time": t, "probe": ["T3", "T4"]},
        attrs={"p1": P1, "p5": P5, "skeleton_wave_speed_m_s": 200.0})
    return ds


def _plateau(t, start, level, wobble):
    """T5: a step onto a plateau that wobbles by ``wobble`` (its largest sample late)."""
    t5 = np.full_like(t, P1)
    on = t >= start
    t5[on] = P1 + level * (1.0 + wobble * np.sin(2 * np.pi * (t[on] - start) / 1.2e-3 - 1.0))
    return t5


T = np.arange(0.0, 6.0e-3 + 1e-9, 2e-6)


def test_arrivals_and_delay():
    t4 = P1 + (P5 - P1) * np.clip((T - 0.5e-3) / 1e-3, 0.0, 1.0)
    t5 = t4 + 2e5 * np.clip((T - 0.8e-3) / 1e-4, 0.0, 1.0)
    m = metrics.skeleton_metrics(_record(T, t4, t5))
    # 5 % of p5 - p1 on a ramp of 1 ms from 0.5 ms: 0.55 ms; the stress: 0.8 ms + 5.25 us
    assert m["T4_arrival_s"] == pytest.approx(0.55e-3, abs=1e-9)
    assert m["compaction_arrival_s"] == pytest.approx(0.8e-3 + 1e-4 * 0.05 * (P5 - P1) / 2e5,
                                                     abs=1e-9)
    assert m["compaction_delay_s"] == pytest.approx(m["compaction_arrival_s"] - m["T4_arrival_s"])
    assert m["T5_late_mean_Pa"] == pytest.approx(P5 + 2e5)
    assert m["T4_late_mean_Pa"] == pytest.approx(P5)


def test_time_of_the_maximum_is_the_onset_of_a_plateau():
    """A plateau flat to 1 %: its largest sample moves with the wobble, the onset does not."""
    t4 = np.full_like(T, P1)
    onsets, argmaxes = [], []
    for phase in (0.0, 0.4e-3, 0.8e-3):
        t5 = _plateau(T, 0.7e-3, 3e5, 0.01)
        t5[T >= 0.7e-3] += 3e3 * np.cos(2 * np.pi * (T[T >= 0.7e-3] - phase) / 1.6e-3)
        m = metrics.skeleton_metrics(_record(T, t4, t5))
        onsets.append(m["T5_max_time_s"])
        argmaxes.append(m["T5_global_max_time_s"])
    assert np.ptp(onsets) < 4e-6            # within two samples of the step
    assert min(onsets) >= 0.7e-3 - 2e-6     # interpolated into the sample before the step
    assert np.ptp(argmaxes) > 2e-4          # the largest sample wanders over the plateau


def test_rigid_run_has_no_skeleton_metrics():
    ds = _record(T, np.full_like(T, P1), np.full_like(T, P1)).drop_vars("wall_stress")
    assert metrics.skeleton_metrics(ds) == {}
    assert not any(k.startswith("T5_") for k in metrics.run_metrics(ds))


def test_late_levels_need_the_whole_window():
    short = T[T <= 5.5e-3]
    m = metrics.skeleton_metrics(_record(short, np.full_like(short, P5), np.full_like(short, P5)))
    assert math.isnan(m["T5_late_mean_Pa"]) and math.isnan(m["T4_late_mean_Pa"])


def test_first_maximum_ignores_a_later_higher_one():
    """Plateau, unloading, then a higher peak: the first maximum is the plateau's."""
    t5 = np.full_like(T, P1)
    t5[(T >= 0.5e-3) & (T < 1.5e-3)] = P1 + 3e5
    t5[(T >= 2.0e-3) & (T < 2.2e-3)] = P1 + 4e5
    m = metrics.skeleton_metrics(_record(T, np.full_like(T, P1), t5))
    assert m["T5_max_Pa"] == pytest.approx(P1 + 3e5)
    assert 0.498e-3 <= m["T5_max_time_s"] <= 0.5e-3
    assert m["T5_global_max_Pa"] == pytest.approx(P1 + 4e5)
    assert m["T5_global_max_time_s"] == pytest.approx(2.0e-3)


@pytest.mark.parametrize("material", ["N2", "N4"])
def test_first_maximum_is_stable_in_depth_on_real_runs(material):
    """Deformable runs at every production depth (1 cell/mm, ~10 s): the time of the first
    T5 maximum rises strictly with L and never precedes the compaction front's arrival."""
    config = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml")
                            .read_text())
    cfg = runs.variant_config(config)
    rows = [metrics.skeleton_metrics(simulate(Scene.from_dict(runs.scene_for(
        cfg, material, d, {"model.skeleton": "deformable", "numerics.cells_per_mm": 1.0}))))
        for d in cfg["depths_mm"]]
    times = np.array([r["T5_max_time_s"] for r in rows])
    assert np.all(np.diff(times) > 0), times
    assert all(r["T5_max_time_s"] >= r["compaction_arrival_s"] for r in rows)


def test_deformable_table_gets_the_rate_over_the_rigid_section(tmp_path):
    """pipeline.metrics_csv pairs each deformable run with the rigid run of the same name."""
    rise = P1 + (P5 - P1) / (1.0 + np.exp(-(T - 1.5e-3) / 3e-4))
    rigid = _record(T, rise, rise).drop_vars("wall_stress")
    deformable = _record(T, rise + 2e7 * np.clip(T - 1e-3, 0, None), rise + 1e5)
    for ds, folder in ((rigid, "runs"), (deformable, "runs_deformable")):
        ds.attrs.update(material="N2", depth_mm=84.0)
        (tmp_path / folder).mkdir()
        ds.to_netcdf(tmp_path / folder / "N2_L084.nc")
    out = metrics_csv([tmp_path / "runs_deformable" / "N2_L084.nc"], tmp_path / "d.csv",
                      study="deformable", references=[tmp_path / "runs" / "N2_L084.nc"])
    row = pd.read_csv(out).iloc[0]
    expect = metrics.rate_on_reference_section(deformable, rigid)
    assert row["level"] == "deformable" and row["study"] == "deformable"
    assert row["slope_on_reference_Pa_s"] == pytest.approx(expect["slope_on_reference_Pa_s"])
    assert row["slope_on_reference_Pa_s"] - row["reference_rate_Pa_s"] == pytest.approx(2e7, rel=1e-3)


# ------------------------------------------------ C5-C7 and the other readings
def test_relaxation_reads_the_settling_the_renewed_pulse_and_the_wall_porosity():
    """T5 - T4: a pulse of 2e5 Pa from 0.5 to 1 ms, then (optionally) a renewed one of 1.5e5."""
    t4 = np.full_like(T, P5)
    first = (T >= 0.5e-3) & (T < 1.0e-3)
    for renewed, ratio in ((0.0, 0.0), (1.5e5, 0.75)):
        t5 = t4 + 2e5 * first + renewed * ((T >= 2e-3) & (T < 2.5e-3))
        ds = _record(T, t4, t5)
        ds["wall_porosity"] = ("time", 0.40 + 0.01 * (T > 0.9e-3))   # loosens as it unloads
        m = metrics.skeleton_metrics(ds)
        assert m["T5_gap_at_max_Pa"] == pytest.approx(2e5)
        assert m["T5_gap_settled_s"] == pytest.approx(1.0e-3, abs=2e-6)
        assert m["T5_gap_renewed_ratio"] == pytest.approx(ratio)
        assert m["wall_eps_at_max"] == pytest.approx(0.40) and m["wall_eps_rise"] == pytest.approx(0.01)
    assert math.isnan(metrics.skeleton_metrics(_record(T, t4, t5))["wall_eps_rise"])


def test_the_delays_at_20_and_50_percent():
    t4 = P1 + (P5 - P1) * np.clip((T - 0.5e-3) / 1e-3, 0.0, 1.0)
    t5 = t4 + (P5 - P1) * np.clip((T - 0.8e-3) / 1e-3, 0.0, 1.0)
    m = metrics.skeleton_metrics(_record(T, t4, t5))
    # two ramps of the same shape 0.3 ms apart: the same delay at every threshold
    for col in ("compaction_delay_s", "compaction_delay_20_s", "compaction_delay_50_s"):
        assert m[col] == pytest.approx(0.3e-3, abs=1e-8), col


def test_the_increments_reading_of_x1():
    t3 = P1 + 0.5e5 * np.clip((T - 0.2e-3) / 2e-3, 0.0, 1.0)      # a slow rise in T3
    spike = P1 + 1e5 * np.clip((T - 1.0e-3) / 1e-4, 0.0, 1.0)     # T4: 1 bar in 0.1 ms
    ds = xr.Dataset({"pressure": (("probe", "time"), np.vstack([t3, spike]))},
                    coords={"time": T, "probe": ["T3", "T4"]}, attrs={"p1": P1, "p5": P5})
    # over the spike (1.01-1.10 ms) T4 rises 0.9e5 and T3 0.5e5 * 0.09e-3 / 2e-3 = 2.25e3;
    # the spike's top is found to within one 2 us sample of its 90 us
    assert metrics.increment_ratio(ds) == pytest.approx(0.9e5 / (0.5e5 * 0.09e-3 / 2e-3),
                                                        rel=2e-6 / 0.09e-3)
    flat = ds.copy(deep=True)
    flat["pressure"].loc[{"probe": "T3"}] = P1 + 0.5e5
    assert metrics.increment_ratio(flat) == math.inf


def test_against_the_rigid_run_excess_effect_and_meeting():
    rise = P1 + (P5 - P1) / (1.0 + np.exp(-(T - 1.5e-3) / 3e-4))
    bump = 4e3 * np.exp(-((T - 1.2e-3) / 2e-4) ** 2) - 1e3
    rigid, deformable = _record(T, rise, rise), _record(T, rise + bump, rise)
    out = metrics.against_reference(deformable, rigid)
    test = T <= 3e-3
    assert out["T4_effect_max_Pa"] == pytest.approx(np.max(np.abs(bump[test])))
    inside = (T >= out["reference_origin_s"]) & (T <= out["reference_end_s"])
    assert out["T4_excess_on_reference_Pa"] == pytest.approx(np.mean(bump[inside]))
    window = (T >= 1e-3) & (T <= 3e-3)
    assert out["T4_excess_window_Pa"] == pytest.approx(np.mean(bump[window]))
    # the bump first crosses zero (going up) where 4e3 exp(-x^2) = 1e3 after both arrive
    arrive = T[np.argmax(rise - P1 >= 0.05 * (P5 - P1))]
    crossing = 1.2e-3 - 2e-4 * math.sqrt(math.log(4.0))
    assert arrive < crossing and out["T4_meets_reference_s"] == pytest.approx(crossing, abs=2e-6)


def test_the_first_maximum_is_sought_after_t5_arrives_not_in_round_off_before():
    """A layer at rest before the waves: T5 - p1 wiggles at 1e-9 Pa (or sits at the gravity
    pre-stress); a 10 % "drop" of such a wiggle must not end the first maximum at t = 0."""
    t4 = P1 + (P5 - P1) * np.clip((T - 0.5e-3) / 1e-3, 0.0, 1.0)
    for before in (1e-9 * np.sin(T / 1e-5), 3e3 * np.ones_like(T)):
        t5 = np.where(T < 0.8e-3, P1 + before, t4 + 2e5 * np.clip((T - 0.8e-3) / 1e-4, 0, 1))
        t5[T > 1.5e-3] = t4[T > 1.5e-3]                 # the pulse ends at 1.5 ms
        m = metrics.skeleton_metrics(_record(T, t4, t5))
        assert m["T5_max_time_s"] > 0.8e-3 and m["T5_max_Pa"] > P1 + 2e5


def test_the_screened_t4_diagnostic_of_x1():
    # T3 and T4 equal (no gas spike); the grain stress at the wall is a 1 bar step at 1 ms
    t3 = P1 + 0.5e5 * np.clip((T - 0.2e-3) / 1e-3, 0.0, 1.0)
    t5 = t3 + 1e5 * (T >= 1.0e-3)
    ds = _record(T, t3, t5)
    ds["pressure"].loc[{"probe": "T3"}] = t3
    assert metrics.screened_ratio(ds, 0.0) == pytest.approx(metrics.overpressure_ratio(ds))
    # from 1.2 ms T3 - p1 = 0.5e5: T4* - p1 = 0.5e5 + kappa 1e5, the largest ratio there,
    # and before (1.0-1.2 ms) a smaller T3 gives a larger one: 1 + kappa 1e5 / (T3 - p1)
    at_1ms = 0.5e5 * 0.8
    for kappa in (0.05, 0.1, 0.2):
        assert metrics.screened_ratio(ds, kappa) == pytest.approx(1.0 + kappa * 1e5 / at_1ms)
    rigid = ds.drop_vars("wall_stress")
    assert math.isnan(metrics.screened_ratio(rigid, 0.1))
    assert metrics.run_metrics(rigid).keys().isdisjoint({"X1_screened_ratio_0.10"})
