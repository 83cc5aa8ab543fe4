"""Work-precision study: helpers, methods, Sod, a tiny end-to-end run, bench."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from shockbed import bench, runs
from shockbed.studies import work_precision as wp
from shockbed.studies import work_precision_summary as wps

CONFIG = Path(__file__).resolve().parents[1] / "config" / "config.yaml"


@pytest.fixture(scope="module")
def config():
    return yaml.safe_load(CONFIG.read_text())


# ------------------------------------------------------------------ helpers
def test_relative_l1_is_relative_to_the_overpressure():
    ref = np.array([1.0, 2.0, 3.0])
    assert wp.relative_l1(ref + 0.1, ref) == pytest.approx(0.3 / 6.0)
    assert wp.relative_l1(ref + 0.1, ref, baseline=1.0) == pytest.approx(0.3 / 3.0)
    assert math.isnan(wp.relative_l1(ref, ref[:2]))
    assert math.isnan(wp.relative_l1(ref, np.ones(3), baseline=1.0))


def test_observed_order_recovers_a_power_law():
    h = np.array([0.4, 0.2, 0.1, 0.05])
    assert wps.observed_order(h, 3.0 * h ** 1.7) == pytest.approx(1.7)
    assert wps.pair_orders(h, 3.0 * h ** 2)[1:] == pytest.approx([2.0, 2.0, 2.0])
    assert math.isnan(wps.pair_orders(h, h)[0])              # the coarsest has no partner
    err = np.array([1e-2, np.nan, 2.5e-3, 0.0])             # unusable pairs are left out
    assert wps.observed_order(h, err) == pytest.approx(1.0)


def test_pareto_mask_keeps_only_undominated_points():
    cost = [1.0, 2.0, 3.0, 4.0, 2.5, np.nan]
    err = [0.5, 0.2, 0.3, 0.05, 0.2, 0.001]
    assert list(wps.pareto_mask(cost, err)) == [True, True, False, True, False, False]


def test_cost_at_error_interpolates_log_log():
    cost, err = [1.0, 4.0, 16.0], [1e-2, 2.5e-3, 6.25e-4]     # err ~ cost^-1
    assert wps.cost_at_error(cost, err, 5e-3) == pytest.approx(2.0)
    assert wps.cost_at_error(cost, err, 1e-1) == 1.0
    assert math.isnan(wps.cost_at_error(cost, err, 1e-4))


def test_far_reflection_timing_and_column_check(config):
    # a 1 m column over an 84 mm layer: the far reflection reaches G after about 5.5 ms
    t = wp.far_reflection_arrival(1.0, 0.084, 0.16, 324.67, 405.6)
    assert 5.0e-3 < t < 5.6e-3
    cfg = runs.variant_config(config)
    ms, default, _ = wp.methods(cfg)
    scene = wp.study_scene(cfg, "N2", 4.0, default.numerics)
    ok = wp.check_column(scene)
    assert ok["arrival_G_s"] > scene["output"]["t_end_ms"] * 1e-3
    short = copy.deepcopy(scene)
    short["geometry"]["column_mm"] = 400.0              # too short for a 3.5 ms window
    with pytest.raises(ValueError, match="column_mm.*at least"):
        wp.check_column(short)


# ------------------------------------------------------------------ methods and config
def test_methods_resolve_against_the_production_scheme(config):
    cfg = runs.variant_config(config)
    base = wp.base_numerics(cfg["scene"])
    ms = wp.resolve_methods([{}, {"order": 1}, {"time_integration": "ssprk2"}], base)
    assert ms[0].numerics == base
    assert ms[1].numerics["order"] == 1 and "1st order" in ms[1].label
    assert ms[2].numerics["cfl"] == 0.5                  # capped at SSP-RK2's TVD limit
    assert wp.default_method(ms, base) is ms[0]
    with pytest.raises(ValueError, match="unknown key"):
        wp.resolve_methods([{"limitr": "mc"}], base)
    with pytest.raises(ValueError, match="duplicates"):
        wp.resolve_methods([{}, {"limiter": base["limiter"]}], base)
    with pytest.raises(ValueError, match="lacks the production scheme"):
        wp.default_method(wp.resolve_methods([{"order": 1}], base), base)


def test_production_config_covers_every_scheme_and_a_fine_reference(config):
    cfg = runs.variant_config(config)
    wp.check(cfg)
    s = wp.settings(cfg)
    prod = cfg["scene"]["numerics"]["cells_per_mm"]
    assert s["reference_cells_per_mm"] >= 8 * prod
    assert len(s["levels_cells_per_mm"]) >= 5 and prod in s["levels_cells_per_mm"]
    names = {m.name for m in wp.methods(cfg)[0]}
    for expect in ("hllc_o1_hancock_exact", "hllc_minmod_hancock_exact",
                   "hllc_vanleer_hancock_exact", "hllc_mc_hancock_exact",
                   "hllc_superbee_hancock_exact", "hll_vanleer_hancock_exact",
                   "rusanov_vanleer_hancock_exact", "hllc_vanleer_ssprk2_exact_cfl0.5",
                   "hllc_vanleer_hancock_explicit"):
        assert any(n.startswith(expect) for n in names), expect
    assert set(s["materials"]) == {"N2", "N4"}
    smoke = runs.variant_config(config, "smoke")
    wp.check(smoke)
    spec = wp.spec_case(smoke, "N4")
    assert len(spec["runs"]) < len(wp.spec_case(cfg, "N4")["runs"])


# ------------------------------------------------------------------ Sod and end to end
def _tiny_config(config):
    cfg = runs.variant_config(config, "smoke")
    cfg["numerics_studies"]["work_precision"].update(
        materials=["N4"], methods=[{"order": 1}, {}], levels_cells_per_mm=[0.5, 1.0],
        reference_cells_per_mm=2.0, sod_cells=[50, 100, 200], timing_repeats=1)
    return cfg


def test_sod_errors_fall_with_refinement_and_muscl_beats_first_order(config, tmp_path):
    cfg = _tiny_config(config)
    out = wp.task("case", {}, {"csv": str(tmp_path / "sod.csv")}, wp.spec_case(cfg, "sod"))
    df = pd.read_csv(out)
    assert set(df["status"]) == {"ok"} and (df["wall_s"] > 0).all()
    err = {m: g.sort_values("cells")["error"].to_numpy() for m, g in df.groupby("method")}
    first, muscl = err["hllc_o1_hancock_exact_cfl0.8"], err["hllc_vanleer_hancock_exact_cfl0.8"]
    assert np.all(np.diff(first) < 0) and np.all(np.diff(muscl) < 0)
    assert np.all(muscl < 0.7 * first)
    order = wps.observed_order(1.0 / np.array([50, 100, 200]), muscl)
    assert 0.6 < order < 1.5            # a shock and a contact: order ~1 in L1


def test_tiny_study_end_to_end(config, tmp_path):
    """Reference, case, column check and combine on a coarse grid; the summary quotes the CSV."""
    cfg = _tiny_config(config)
    root = str(tmp_path)
    ref = wp.task("reference", {}, {"nc": wp.reference_path(root, "N4")},
                  wp.spec_reference(cfg, "N4"))
    wp.task("case", {"reference": str(ref)}, {"csv": wp.case_path(root, "N4")},
            wp.spec_case(cfg, "N4"))
    wp.task("case", {}, {"csv": wp.case_path(root, "sod")}, wp.spec_case(cfg, "sod"))
    column = wp.task("column", {}, {"json": wp.column_path(root)}, wp.spec_column(cfg))
    assert column["max_difference_window_G"] < 1e-3
    assert column["first_difference_G_s"] > column["t_end_s"]
    out = {"csv": f"{root}/wp.csv", "png": f"{root}/wp.png", "md": f"{root}/wp.md"}
    df = wp.task("combine", wp.combine_inputs(cfg, root), out, wp.spec_combine(cfg, "note"))
    assert Path(out["png"]).stat().st_size > 0 and Path(out["png"]).with_suffix(".pdf").exists()
    table = pd.read_csv(out["csv"])
    assert {"order_fit", "order_pair", "pareto", "compile_s"} <= set(table.columns)
    rows = table[(table["method"] != wps.REFERENCE) & (table["case"] == "N4")]
    assert set(rows["quantity"]) == set(wps.SCENE_QUANTITIES)
    assert rows.groupby("quantity")["pareto"].any().all()
    assert (rows["error"].dropna() >= 0).all()
    # the summary's numbers are the table's
    row = rows[(rows["method"] == "hllc_vanleer_hancock_exact_cfl0.8")
               & (rows["cells_per_mm"] == 1.0) & (rows["quantity"] == "C_R")].iloc[0]
    text = Path(out["md"]).read_text()
    assert f"C_R within {100 * row['error']:.2g} %" in text
    assert f"{row['value']:.4g} against {row['reference_value']:.4g}" in text
    assert "Gas column" in text and "Observed orders" in text
    assert len(df) == len(table)


# ------------------------------------------------------------------ bench
def test_bench_sod_line(capsys):
    lines = bench.main(["sod"], repeat=1, pyclaw=False)
    sod = [x for x in lines if x["case"] == "sod"][0]
    assert sod["cells"] == 3200 and sod["steps"] > 0 and sod["mcups"] > 0
    assert 0 < sod["l1_density"] < 1e-3
    printed = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert printed == lines


def test_matching_cells_inverts_a_power_law():
    cells = [100, 200, 400]
    errors = [1e-2 * (100 / n) for n in cells]
    assert bench.matching_cells(cells, errors, 2e-3) == 500
    assert bench.matching_cells(cells, errors, 1e-2 / 2.23) == 224   # even: x = 0.5 on a face
    with pytest.raises(ValueError):
        bench.matching_cells(cells, errors[::-1], 2e-3)


@pytest.mark.skipif(not bench.pyclaw_available(), reason="clawpack not installed "
                    "(apt-get install gfortran; pip install clawpack)")
def test_pyclaw_comparison_on_the_same_sod_problem():
    r = bench.pyclaw_sod(200)
    assert r["steps"] > 0 and 0 < r["l1_density"] < 2e-2
    line = bench.pyclaw_case(r["l1_density"] * 0.9, 0.01, repeat=1, probe_cells=(100, 200))
    assert line["case"] == "pyclaw_sod" and line["cells"] > 200 and line["time_ratio"] > 0
    assert line["l1_density"] == pytest.approx(r["l1_density"] * 0.9, rel=0.3)
