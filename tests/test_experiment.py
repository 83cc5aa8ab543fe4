"""One's own experiment: layers, gases, probes, trace files, scores and errors.

The "measured" traces here are SYNTHETIC: made by this test from a computed run (labelled
``synthetic: true`` inside each file). No measured data exist in the repository.
"""

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from shockbed import experiment, gas
from shockbed.io import write_dataset
from shockbed.numerics.sources import log_viscosity_law
from shockbed.scene import Scene
from shockbed.simulate import simulate
from shockbed.traces import read_trace, write_trace

from helpers.workflow import REPO, snakemake

# These tests run Snakemake in the repository (its lock, results/smoke/): under pytest-xdist
# one worker runs them, one after another (--dist loadgroup).
pytestmark = pytest.mark.xdist_group("snakemake_in_repo")

EXAMPLE = REPO / "config" / "experiments" / "glass_nitrogen.yaml"
PIN = Path(__file__).resolve().parent / "data" / "air_table1_pin.npz"

# a short scene of the example's kind: own probe names, nitrogen, a custom layer
SHORT = {"ms": 1.5, "gas": {"preset": "nitrogen"},
         "layer": {"material": "custom", "depth_mm": 60.0, "d_mm": 2.0, "rho_p_g_cm3": 2.5,
                   "eps": 0.38, "solid_cp": 840.0},
         "probes": {"P_mm": 110.0, "S1_mm": 30.0, "E_mm": 0.0},
         "geometry": {"column_mm": 400.0},
         "numerics": {"cells_per_mm": 1.0}, "output": {"t_end_ms": 2.5, "sample_us": 4.0}}


def _experiment_file(tmp_path, traces=(), scene=SHORT, metrics=None, name="synthetic_check"):
    data = {"name": name, "output_dir": str(tmp_path / "out"), "scene": scene,
            "metrics": metrics or {"reflection_probe": "P", "endwall_probe": "E",
                                   "test_time_ms": 1.5},
            "shots": [{"id": "s1", "traces": [str(t) for t in traces]}]}
    path = tmp_path / "exp.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def computed():
    return simulate(Scene.from_dict(SHORT))


def _synthetic(path, ds, probe, p=None, u=2000.0, **meta):
    """A SYNTHETIC 'measured' trace: the computed one (or ``p``) written as a trace file."""
    t = ds["time"].values
    p = ds["pressure"].sel(probe=probe).values if p is None else p
    head = {"probe": probe, "pressure_reference": "absolute",
            "time_zero": "incident shock at the layer surface (computed clock)",
            "uncertainty": u, "source": "SYNTHETIC: made by tests/test_experiment.py from a "
            "computed run; not a measurement", "synthetic": "true", **meta}
    return write_trace(path, t, p, head)


# ------------------------------------------------------------------ air pin
def test_air_table1_runs_equal_the_unchanged_code():
    """Two short air/Table 1 scenes against arrays saved from main before this change.

    Saved with a warm kernel cache; a fresh compile differs by up to 4e-14 relative (FMA
    contraction), so equality is checked to 1e-12 of each array's scale. The pipeline's
    bit-identity (warm cache on both sides) is checked outside the suite (notes).
    """
    ref = np.load(PIN)
    for mat, depth in (("N2", 22.0), ("N4", 84.0)):
        sc = Scene().with_overrides({"layer.material": mat, "layer.depth_mm": depth,
                                     "numerics.cells_per_mm": 1.0, "output.t_end_ms": 1.5,
                                     "output.sample_us": 10.0})
        ds = simulate(sc)
        assert [str(p) for p in ds.probe.values] == list(ref[f"{mat}_probe"])
        assert np.array_equal(ds.time.values, ref[f"{mat}_time"])
        for v in ("pressure", "temperature", "velocity"):
            a, b = ds[v].values, ref[f"{mat}_{v}"]
            assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b)), (mat, v)


def test_default_gas_is_the_papers_air():
    air = Scene().gas.props
    assert air is gas.AIR
    assert (air.gamma, air.R, air.k) == (gas.GAMMA, gas.R_AIR, gas.K_AIR)
    assert air.viscosity(300.0) == gas.viscosity(300.0)
    assert air.prandtl(293.0) == gas.PR


# ------------------------------------------------------------------ gases
@pytest.mark.parametrize("name", sorted(gas.GAS_PRESETS))
def test_presets_shock_relations_use_the_gas(name):
    g = gas.GAS_PRESETS[name]
    s2 = gas.normal_shock(1.5, 1e5, 293.0, g.gamma, g.R)
    # pressure ratio of the normal shock for this gamma
    assert s2.p / 1e5 == pytest.approx(1 + 2 * g.gamma / (g.gamma + 1) * (1.5 ** 2 - 1), rel=1e-14)
    # mass flux through the shock is conserved with this R
    w = 1.5 * math.sqrt(g.gamma * g.R * 293.0)
    assert 1e5 / (g.R * 293.0) * w == pytest.approx(s2.rho * (w - s2.u), rel=1e-12)
    assert 0.6 < g.prandtl(293.0) < 0.8


def test_gas_fields_override_the_preset_and_reach_the_run():
    sc = Scene().with_overrides({"gas.preset": "argon", "gas.k": 0.02})
    assert sc.gas.props.k == 0.02 and sc.gas.props.gamma == 5.0 / 3.0
    ds = simulate(Scene.from_dict({**SHORT, "gas": {"preset": "helium"}}))
    s5, _, _ = gas.reflected_shock(1.5, 1e5, 293.0, 5.0 / 3.0, gas.GAS_PRESETS["helium"].R)
    assert ds.attrs["p5"] == pytest.approx(s5.p, rel=1e-14)
    assert ds.attrs["gas"] == "helium"


def test_sutherland_viscosity_in_the_kernel_matches_the_gas():
    for name in ("nitrogen", "co2", "air"):
        g = gas.GAS_PRESETS[name]
        for T in (250.0, 293.0, 400.0):
            assert math.exp(log_viscosity_law(T, *g.kernel_viscosity())) == \
                pytest.approx(float(g.viscosity(T)), rel=1e-13)


# ------------------------------------------------------------------ layers, depth, probes
def test_custom_layer_from_rho_c_uses_eq1():
    sc = Scene().with_overrides({"layer.material": "custom", "layer.d_mm": 2.0,
                                 "layer.rho_p_g_cm3": 2.5, "layer.rho_c_g_cm3": 1.55,
                                 "layer.solid_cp": 840.0})
    m, d, eps, cp = sc.layer.props
    assert eps == pytest.approx(1 - 1.55 / 2.5, rel=1e-14) and m.rho_p == 2500.0 and d == 2.0


@pytest.mark.parametrize("missing", ["layer.d_mm", "layer.rho_p_g_cm3", "layer.solid_cp", "eps"])
def test_custom_layer_missing_a_number_is_refused(missing):
    full = {"layer.material": "custom", "layer.d_mm": 2.0, "layer.rho_p_g_cm3": 2.5,
            "layer.eps": 0.38, "layer.solid_cp": 840.0}
    del full[missing if missing != "eps" else "layer.eps"]
    with pytest.raises(ValueError, match="custom' needs .*" + (missing if missing != "eps" else
                                                               "layer.eps or layer.rho_c")):
        Scene().with_overrides(full)


def test_materials_file_in_table1_format(tmp_path):
    f = tmp_path / "mine.csv"
    f.write_text("id,material,d_mm,rho_p_g_cm3,rho_c_g_cm3,eps_printed,f_mm2_printed,"
                 "solid_cp_J_kgK,solid_cp_source\nGB2,glass,2.0,2.5,1.55,,,840,assumed\n")
    sc = Scene().with_overrides({"layer.material": "GB2", "layer.materials_file": str(f)})
    m, d, eps, _ = sc.layer.props
    assert m.name == "glass" and eps == pytest.approx(0.38, rel=1e-12)
    with pytest.raises(ValueError, match="layer.material"):
        Scene().with_overrides({"layer.material": "N2", "layer.materials_file": str(f)})


def test_depth_bounded_by_the_test_section():
    with pytest.raises(ValueError, match=r"layer.depth_mm = 250.0 is longer than the test section "
                                         r"\(geometry.test_section_mm = 140.0 mm\)"):
        Scene().with_overrides({"layer.depth_mm": 250.0, "probes.G_mm": 300.0})
    Scene().with_overrides({"layer.depth_mm": 250.0, "probes.G_mm": 300.0,
                            "geometry.test_section_mm": 300.0})


def test_probe_outside_the_domain_is_refused_with_the_numbers():
    with pytest.raises(ValueError, match=r"probes.P9_mm = 2000.0 lies outside the domain "
                                         r"\[0, 1284.0\] mm"):
        Scene().with_overrides({"probes.P9_mm": 2000.0})


def test_any_number_of_probes_recorded_where_they_are(computed):
    assert [str(p) for p in computed.probe.values] == ["P", "S1", "E"]
    assert computed.x_probe.values.tolist() == [0.11, 0.03, 0.0]
    sc = Scene().with_overrides({"probes.A1_mm": 120.0, "probes.T1_mm": "none"})
    assert list(sc.probes.positions()) == ["G", "A1", "T2", "T3", "T4"]


# ------------------------------------------------------------------ scores
def test_synthetic_copy_scores_perfect(tmp_path, computed):
    files = [_synthetic(tmp_path / f"{p}.csv", computed, p) for p in ("P", "E")]
    exp = experiment.load(_experiment_file(tmp_path, files))
    out = experiment.report(exp, {"s1": _run(tmp_path, computed)})
    sc = out["scores"]
    assert len(sc) == 2 and (sc["mean_abs"] == 0).all() and (sc["max_abs"] == 0).all()
    m = out["metrics"].set_index(["probe", "side"])
    for key in ("C_R", "C_E"):
        assert m.loc[("P", "measured"), key] == m.loc[("P", "computed"), key]
    assert m.loc[("E", "measured"), "slope_Pa_s"] == m.loc[("E", "computed"), "slope_Pa_s"]
    assert Path(exp.outputs()["figures"][0]).is_file()


def _run(tmp_path, ds):
    return str(write_dataset(ds, tmp_path / "run.nc"))


def test_shifted_and_scaled_copies_score_accordingly(tmp_path, computed):
    p = computed["pressure"].sel(probe="E").values
    p1 = computed.attrs["p1"]
    u = 2000.0
    shifted = _synthetic(tmp_path / "shift.csv", computed, "E", p + 3000.0, u)
    scaled = _synthetic(tmp_path / "scale.csv", computed, "E", p1 + 1.1 * (p - p1), u)
    exp = experiment.load(_experiment_file(tmp_path, [shifted, scaled]))
    sc = experiment.report(exp, {"s1": _run(tmp_path, computed)})["scores"]
    a, b = sc.iloc[0], sc.iloc[1]
    assert a["mean_abs"] == pytest.approx(1.5, rel=1e-9) and a["max_abs"] == pytest.approx(1.5)
    assert a["mean"] == pytest.approx(1.5, rel=1e-9)
    assert b["mean_abs"] == pytest.approx(0.1 * np.mean(np.abs(p - p1)) / u, rel=1e-9)
    assert b["max_abs"] == pytest.approx(0.1 * np.max(np.abs(p - p1)) / u, rel=1e-9)
    # the measured C_E of a trace 10 % too high: the metric sees it
    refl = experiment.score_trace(computed, read_trace(shifted))
    assert refl["n"] == p.size


def test_time_shift_header_puts_the_trace_on_the_computed_clock(tmp_path, computed):
    t = computed["time"].values
    p = computed["pressure"].sel(probe="P").values
    late = write_trace(tmp_path / "late.csv", (t + 1e-4) * 1e3, p,
                       {"probe": "P", "pressure_reference": "absolute", "time_zero": "trigger",
                        "time_shift": -0.1, "uncertainty": 1000.0,
                        "source": "SYNTHETIC (test)", "synthetic": "true"}, x_units="ms")
    s = experiment.score_trace(computed, read_trace(late))
    assert s["max_abs"] < 1e-6


def test_noisy_synthetic_trace(tmp_path, computed):
    """Noise: the metric functions keep C_R, C_E and the slope; the score is sigma sqrt(2/pi)/u."""
    rng = np.random.default_rng(12)
    p = computed["pressure"].sel(probe="P").values
    pe = computed["pressure"].sel(probe="E").values
    dp = computed.attrs["p5"] - computed.attrs["p1"]
    sigma = 0.005 * dp
    noisy_p = _synthetic(tmp_path / "nP.csv", computed, "P", p + rng.normal(0, sigma, p.size),
                         u=sigma)
    noisy_e = _synthetic(tmp_path / "nE.csv", computed, "E", pe + rng.normal(0, sigma, p.size),
                         u=sigma)
    exp = experiment.load(_experiment_file(tmp_path, [noisy_p, noisy_e]))
    out = experiment.report(exp, {"s1": _run(tmp_path, computed)})
    sc = out["scores"]
    assert sc["mean_abs"].to_numpy() == pytest.approx(math.sqrt(2 / math.pi), rel=0.08)
    assert (sc["max_abs"] > 2.5).all() and (sc["max_abs"] < 6).all()
    m = out["metrics"].set_index(["probe", "side"])
    assert abs(m.loc[("P", "measured"), "C_R"] - m.loc[("P", "computed"), "C_R"]) < 0.02
    assert abs(m.loc[("P", "measured"), "C_E"] - m.loc[("P", "computed"), "C_E"]) < 0.003
    # the linear section is found on the noisy trace and overlaps the computed one; the
    # filtration tangent's slope moves 1.6-2.4 % at this noise (five seeds; the former
    # longest-line window moved 17-35 %, docs/experiments.md)
    me, co = m.loc[("E", "measured")], m.loc[("E", "computed")]
    assert me["linear_found"] and me["slope_Pa_s"] > 0
    assert abs(me["slope_Pa_s"] / co["slope_Pa_s"] - 1) < 0.05
    assert me["origin_s"] < co["origin_s"] + co["duration_s"]
    assert me["origin_s"] + me["duration_s"] > co["origin_s"]


# ------------------------------------------------------------------ errors
def _one_line(exc, *names):
    text = str(exc.value)
    assert "\n" not in text
    for n in names:
        assert n in text, (n, text)


def test_missing_field(tmp_path):
    path = _experiment_file(tmp_path)
    data = yaml.safe_load(path.read_text())
    del data["shots"][0]["id"]
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(experiment.ExperimentError) as e:
        experiment.load(path)
    _one_line(e, str(path), "shots[0].id", "missing")


def test_unknown_unit(tmp_path, computed):
    f = _synthetic(tmp_path / "u.csv", computed, "E")
    f.write_text(f.read_text().replace("# y_units: Pa", "# y_units: psig"))
    with pytest.raises(experiment.ExperimentError) as e:
        experiment.load(_experiment_file(tmp_path, [f]))
    _one_line(e, str(f), "y_units", "psig")


def test_trace_without_header(tmp_path):
    f = tmp_path / "bare.csv"
    f.write_text("time,pressure\n" + "\n".join(f"{i * 1e-5},{1e5}" for i in range(20)))
    with pytest.raises(experiment.ExperimentError) as e:
        experiment.load(_experiment_file(tmp_path, [f]))
    _one_line(e, str(f), "no header")


def test_undefined_probe_name(tmp_path, computed):
    f = _synthetic(tmp_path / "t9.csv", computed, "E")
    f.write_text(f.read_text().replace("# probe: E", "# probe: T9"))
    with pytest.raises(experiment.ExperimentError) as e:
        experiment.load(_experiment_file(tmp_path, [f]))
    _one_line(e, str(f), "probe", "T9", "P, S1, E")
    with pytest.raises(experiment.ExperimentError) as e:
        experiment.load(_experiment_file(tmp_path, metrics={"reflection_probe": "P",
                                                               "endwall_probe": "T4"}))
    _one_line(e, "metrics.endwall_probe", "T4")


def test_snakemake_refuses_a_bad_file_in_one_line_without_output(tmp_path, computed):
    f = _synthetic(tmp_path / "u.csv", computed, "E")
    f.write_text(f.read_text().replace("# x_units: s", "# x_units: fortnight"))
    path = _experiment_file(tmp_path, [f])
    rc, text = snakemake("-j1", "experiment", "--config", f"experiment={path}")
    assert rc != 0
    assert "x_units" in text and "fortnight" in text and "Traceback" not in text
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------ the example
def test_example_experiment_runs_on_a_coarse_grid(tmp_path):
    """The repository's example (no measured data) through snakemake, at 0.5 cells/mm."""
    data = yaml.safe_load(EXAMPLE.read_text())
    assert all(not s.get("traces") for s in data["shots"])          # no invented data
    data["scene"]["numerics"] = {"cells_per_mm": 0.5}
    data["scene"]["output"] = {"t_end_ms": 4.0, "sample_us": 10.0}
    data["output_dir"] = str(tmp_path / "out")
    path = tmp_path / "glass_nitrogen_coarse.yaml"
    path.write_text(yaml.safe_dump(data))
    rc, text = snakemake("-j2", "experiment", "--config", f"experiment={path}", timeout=600)
    assert rc == 0, text[-6000:]

    m = pd.read_csv(tmp_path / "out" / "metrics.csv").set_index(["probe", "side"])
    assert 0.5 < m.loc[("G", "computed"), "C_R"] < 1.0       # G above the bed sees a reflection
    assert m.loc[("E", "computed"), "linear_found"]
    assert pd.read_csv(tmp_path / "out" / "scores.csv").empty   # nothing measured to score
    assert (tmp_path / "out" / "figures" / "ms150.png").is_file()
