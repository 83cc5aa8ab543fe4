"""The lifted bed (Rogue et al. 1998) and the scenes that drop some of the paper's probes.

The experiment file's numbers, its two shots (the deformable one refused clearly until
that level computes a bed off the end-wall), its figure with both levels and the layer
faces; and the metrics, claims and figures on runs without G or T4, which say so.
"""

import json
import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from shockbed import bench, experiment, gas
from shockbed.claims.ledger import evaluate
from shockbed.figures.ahead import fig02
from shockbed.figures.endwall import t4_vs_depth
from shockbed.figures.experiment import experiment_figure, face_paths
from shockbed.metrics.table import dropped_probes, metrics_table, run_metrics
from shockbed.models import euler
from shockbed.scene import Scene
from shockbed.simulate import simulate

from helpers.figures import make_run
from helpers.workflow import REPO

LIFTED = REPO / "config" / "experiments" / "lifted_bed.yaml"


# ------------------------------------------------------------------ the experiment file
def test_the_lifted_bed_file_holds_the_numbers_of_the_issue():
    exp = experiment.load(LIFTED)
    assert [s.id for s in exp.shots] == ["rigid", "deformable"]
    assert exp.trace_files() == []                     # no measured trace, none invented
    assert exp.reflection_probe == "G" and exp.endwall_probe is None
    scene = Scene.from_dict(exp.shot("rigid").scene)
    geo = scene.geometry
    assert (geo.tube, geo.channel_mm, geo.driver_mm, geo.layer_offset_mm, geo.gravity_m_s2) == \
        ("shock_tube", 3500.0, 1000.0, 3130.0, -9.81)
    assert scene.far_face_mm == 3150.0                 # 1350 mm from the driver end of 4500
    assert geo.support == "far face"                   # the grid under the bed, gravity upward
    assert scene.probes.positions() == {"G": 3260.0, "D": 2412.0}
    material, d_mm, eps, solid_cp = scene.layer.props
    assert (d_mm, eps, solid_cp, material.rho_p) == (1.5, 0.35, 840.0, 2500.0)
    assert (scene.ms, scene.ambient.p1, scene.ambient.T1) == (1.31, 1.0e5, 290.0)
    deformable = Scene.from_dict(exp.shot("deformable").scene)
    assert deformable.model.skeleton == "deformable"
    assert deformable.model.skeleton_phi_max > 0.65


def test_the_rigid_shot_puts_the_bed_on_whole_cells_and_t0_at_its_lower_face():
    scene = bench.lifted_bed_scene("rigid")
    setup = euler.build(scene)
    assert setup.n == 18000 and setup.n_gap == 12520 and setup.n_layer == 80
    assert setup.extra["layer_offset_mm"] == 3130.0
    # t = 0: the ideal shock from the diaphragm (3500 mm) reaches the far face (3150 mm)
    w = 1.31 * float(gas.sound_speed(290.0))
    assert setup.t_hit == pytest.approx(0.350 / w, rel=1e-12)


def test_a_level_that_cannot_compute_an_offset_layer_refuses_it_clearly(monkeypatch):
    from shockbed.models import deformable
    monkeypatch.setattr(deformable, "OFFSET", False)
    with pytest.raises(ValueError, match=r"geometry.layer_offset_mm = 3130: the deformable "
                                         r"level computes a layer on the end-wall only \(offset "
                                         r"0\); the levels that compute a layer off it: euler"):
        simulate(bench.lifted_bed_scene("deformable"))


@pytest.fixture(scope="module")
def coarse_lifted():
    """The rigid shot on a coarse grid to 2.5 ms (the file's grid and 8 ms: ``shockbed bench``)."""
    scene = bench.lifted_bed_scene("rigid").with_overrides(
        {"numerics.cells_per_mm": 1.0, "output.t_end_ms": 2.5})
    return simulate(scene)


def test_the_coarse_rigid_lifted_bed_reflects_at_g_and_transmits_to_d(coarse_lifted):
    ds = coarse_lifted
    t = ds.time.values
    g = ds.pressure.sel(probe="G").values
    d = ds.pressure.sel(probe="D").values
    p2 = ds.attrs["p2"]
    # G: the incident shock 110 mm ahead of the lower face arrives at -0.110 m / W
    w = 1.31 * float(gas.sound_speed(290.0))
    rise = t[np.flatnonzero(g > 1.0e5 + 0.5 * (p2 - 1.0e5))[0]]
    assert abs(rise + 0.110 / w) < 10e-6
    # then the bed reflects it: G rises above p2; D, 738 mm beyond, feels less than G
    assert g[t > 1.0e-3].min() > 1.3 * p2
    assert 1.0e5 < d.max() < g.max()
    assert d[t < 1.5e-3].max() == pytest.approx(1.0e5, rel=1e-9)   # not yet reached


def test_the_free_bed_is_lifted_against_gravity_and_its_faces_stay_defined():
    """The deformable shot on a coarse grid: the pressure step across the bed (2 bar) is
    some 600 times its weight per area (rho_c g L = 0.32 kPa), so the flow lifts it off its
    grid toward the (upper) end-wall and expands it; the faces follow it throughout."""
    ds = simulate(bench.lifted_bed_scene("deformable").with_overrides(
        {"numerics.cells_per_mm": 1.0, "output.t_end_ms": 8.0}))
    faces = ds["layer_faces"].values * 1e3            # mm, (time, face)
    after = ds["time"].values >= 0.0
    assert np.all(np.isfinite(faces[after]))
    near, far = faces[:, 0], faces[:, 1]
    assert near[0] == pytest.approx(3130.0) and far[0] == pytest.approx(3150.0)
    # lifted: both faces move toward the end-wall (x decreasing), the bed expands
    assert far[-1] < 3150.0 - 1.0 and near[-1] < near[0] - 50.0
    assert far[-1] - near[-1] > 1.2 * 20.0
    # it expanded past Ergun's range: more than 1 % of its grains, for some time
    assert ds.attrs["dilute_grain_share_max"] > 0.01 and ds.attrs["dilute_time_s"] > 0.0


def _fake_deformable(ds):
    """A synthetic deformable run: the rigid traces scaled, faces moving 1 mm per ms."""
    out = ds.copy()
    out["pressure"] = ds["pressure"] * 0.98
    t = ds.time.values
    faces = np.column_stack([3.130 - 1e-3 * np.clip(t, 0, None) * 1e3,
                             3.150 - 0.5e-3 * np.clip(t, 0, None) * 1e3])
    out["layer_faces"] = (("time", "face"), faces)
    scene = json.loads(ds.attrs["scene"])
    scene["model"]["skeleton"] = "deformable"
    out.attrs["scene"] = json.dumps(scene)
    return out


def test_the_experiment_figure_draws_both_levels_and_the_faces(coarse_lifted):
    other = _fake_deformable(coarse_lifted)
    fig = experiment_figure(coarse_lifted, label="rigid", others=[("deformable", other)])
    gids = {ln.get_gid() for ax in fig.axes for ln in ax.get_lines()}
    for level in ("rigid", "deformable"):
        for probe in ("G", "D"):
            assert f"computed|{level}|{probe}" in gids
    # the faces: the rigid bed's stay at 3130 and 3150 mm, the free ones follow layer_faces
    faces = {g: ln for ax in fig.axes for ln in ax.get_lines() if (g := ln.get_gid())
             and g.startswith("faces|")}
    assert set(faces) == {"faces|rigid|0", "faces|rigid|1", "faces|deformable|0",
                          "faces|deformable|1"}
    assert np.all(faces["faces|rigid|0"].get_ydata() == 3130.0)
    t_ms, x_mm = face_paths(other)
    assert np.allclose(faces["faces|deformable|0"].get_ydata(), x_mm[:, 0])
    assert x_mm[-1, 0] == pytest.approx(3130.0 - 2.5, abs=1e-9)


def test_the_report_of_two_shots_draws_each_beside_the_other(tmp_path, coarse_lifted):
    exp = experiment.load(LIFTED)
    runs = {"rigid": tmp_path / "rigid.nc", "deformable": tmp_path / "deformable.nc"}
    coarse_lifted.to_netcdf(runs["rigid"])
    _fake_deformable(coarse_lifted).to_netcdf(runs["deformable"])
    out = {"scores": tmp_path / "scores.csv", "metrics": tmp_path / "metrics.csv",
           "figures": [tmp_path / "rigid.png", tmp_path / "deformable.png"]}
    tables = experiment.report(exp, run_files=runs, out=out)
    assert all(p.is_file() for p in out["figures"])
    m = tables["metrics"]
    assert set(m["probe"]) == {"G"}                   # no end-wall probe named
    assert np.isfinite(m["C_R"]).all()


# ------------------------------------------------------------------ dropped probes
@pytest.fixture(scope="module")
def without_t4():
    scene = Scene.from_dict({"layer": {"material": "N2", "depth_mm": 37.0},
                             "numerics": {"cells_per_mm": 1.0}, "output": {"t_end_ms": 1.0}})
    return simulate(scene.with_overrides({"probes.T4_mm": None}))


def test_a_run_without_t4_goes_through_the_metrics_table_and_says_so(without_t4):
    assert "T4" not in [str(p) for p in without_t4.probe.values]
    assert dropped_probes(without_t4) == ["T4"]
    row = run_metrics(without_t4, 0.5e-3)
    assert row["probes_dropped"] == "T4"
    for key in ("slope_Pa_s", "dp_T4_max_Pa", "T4_T3_ratio_max"):
        assert math.isnan(row[key]), key
    assert math.isfinite(row["C_R"]) and math.isfinite(row["dp_T3_max_Pa"])
    table = metrics_table([without_t4], 0.5e-3)
    assert list(table["probes_dropped"]) == ["T4"]
    # a claim that reads the table notes the runs without the probe
    rows = evaluate(["E1"], {"table": table})
    assert "without probe(s) T4 (dropped from the scene)" in rows[0]["notes"]


def test_a_run_with_all_five_probes_has_no_dropped_column():
    ds = make_run("N2", 37.0)
    ds.attrs["scene"] = json.dumps(Scene().to_dict())
    assert dropped_probes(ds) == []
    assert "probes_dropped" not in run_metrics(ds)


def _texts(fig):
    return [t.get_text() for ax in fig.axes for t in ax.texts]


def test_figures_with_a_missing_probe_say_so_in_the_panel():
    runs = {(m, d): make_run(m, d) for m in ("N2", "N4") for d in (22.0, 84.0)}
    no_g = runs[("N2", 22.0)].drop_sel(probe="G")
    runs[("N2", 22.0)] = no_g
    fig = fig02(runs)
    assert any("G: not in this run (dropped from the scene" in t for t in _texts(fig))
    t4_runs = {(m, d): make_run(m, d) for m in ("N1",) for d in (22.0, 84.0)}
    t4_runs[("N1", 84.0)] = t4_runs[("N1", 84.0)].drop_sel(probe="T4")
    fig = t4_vs_depth(t4_runs, pd.DataFrame(), ["N1"])
    texts = _texts(fig)
    assert any("T4: not in this run" in t for t in texts) and "L = 84 mm" in texts
