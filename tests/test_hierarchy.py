"""The model hierarchy: new model levels, the per-figure choice and its run sets."""

import json
import math

import numpy as np
import pandas as pd
import pytest
import yaml

from shockbed import gas, pipeline, runs
from shockbed.models import euler
from shockbed.numerics.sources import (NUSSELT_TWO, NUSSELT_WAKAO, heat_conductance,
                                       log_viscosity)
from shockbed.scene import Model, Scene, canonical_json
from shockbed.simulate import simulate
from shockbed.studies import hierarchy as h

from helpers.grids import centres


@pytest.fixture(scope="module")
def cfg():
    from pathlib import Path

    config = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml")
                            .read_text())
    return runs.variant_config(config)


# ------------------------------------------------------------------ the new levels
def test_isothermal_level_conserves_energy_and_keeps_gas_at_the_solid_temperature():
    n, n_layer, eps, d = 400, 150, 0.4, 0.45e-3
    dx, x = centres(n, 0.4)
    p = np.where(x > 0.25, 3.0e5, 1.0e5)
    rho = p / (gas.R_AIR * 293.0)
    porous = euler.Porous(n_layer, eps, d, (1.0 - eps) * 7410.0 * 449.0)
    result = euler.run(rho, np.zeros(n), p, dx, 3.0e-3, porous=porous, solid_T=293.0,
                       model=Model(heat_exchange="isothermal"), bc_left="wall",
                       bc_right="wall")
    q0, q1, q2 = result.conserved
    phi = np.where(np.arange(n) < n_layer, eps, 1.0)
    e_init = np.sum(phi * p / 0.4) + porous.solid_capacity * 293.0 * n_layer
    e_final = np.sum(q2) + np.sum(porous.solid_capacity * result.solid_T[:n_layer])
    assert abs(q0.sum() / np.sum(phi * rho) - 1.0) < 1e-13
    assert abs(e_final / e_init - 1.0) < 1e-13
    t_gas = result.p[:n_layer] / (result.rho[:n_layer] * gas.R_AIR)
    # equilibrium after the last source half-step; the last hyperbolic half-step moves
    # the gas temperature a little, by much less than the gas-solid difference it had
    assert np.max(np.abs(t_gas - result.solid_T[:n_layer])) < 0.5
    assert result.solid_T[:n_layer].max() > 293.0 + 1e-3     # the solid took the heat
    hot = euler.run(rho, np.zeros(n), p, dx, 3.0e-3, porous=porous, solid_T=293.0,
                    model=Model(heat_exchange="none"), bc_left="wall", bc_right="wall")
    t_hot = hot.p[:n_layer] / (hot.rho[:n_layer] * gas.R_AIR)
    assert np.max(t_hot - 293.0) > 20 * np.max(np.abs(t_gas - 293.0))


def test_nusselt_floors():
    rho, T, eps, d, cp, k = 2.0, 330.0, 0.4, 1.0e-3, gas.CP_AIR, gas.K_AIR
    lm = log_viscosity(T)
    area = 6 * (1 - eps) / d
    # stagnant gas: Colburn gives nothing, the floors give Nu = 2
    assert heat_conductance(rho, 0.0, lm, eps, d, cp, k) == 0.0
    assert heat_conductance(rho, 0.0, lm, eps, d, cp, k, NUSSELT_TWO) == pytest.approx(
        area * 2 * k / d, rel=1e-12)
    assert heat_conductance(rho, 0.0, lm, eps, d, cp, k, NUSSELT_WAKAO) == pytest.approx(
        area * 2 * k / d, rel=1e-12)
    u = 5.0
    mu = math.exp(lm)
    re = rho * eps * u * d / mu
    pr = cp * mu / k
    nu = 2.0 + 1.1 * re ** 0.6 * pr ** (1 / 3)
    colburn = heat_conductance(rho, u, lm, eps, d, cp, k)
    assert heat_conductance(rho, u, lm, eps, d, cp, k, NUSSELT_WAKAO) == pytest.approx(
        max(colburn, area * nu * k / d), rel=1e-12)
    for uu in (1e-3, 0.1, 10.0, 300.0):        # a floor never lowers the coefficient
        base = heat_conductance(rho, uu, lm, eps, d, cp, k)
        assert heat_conductance(rho, uu, lm, eps, d, cp, k, NUSSELT_TWO) >= base


def test_nusselt_floor_applies_to_colburn_only():
    with pytest.raises(ValueError, match="nusselt_floor"):
        Scene().with_overrides({"model.heat_exchange": "none", "model.nusselt_floor": "2"})
    assert Scene().with_overrides({"model.nusselt_floor": "wakao"}).model.nusselt_floor == "wakao"


@pytest.mark.parametrize("level", ["adiabatic", "isothermal", "darcy", "filtration",
                                   "nusselt_2", "energy_paper"])
def test_every_level_runs_a_scene(cfg, level):
    sc = Scene.from_dict(h.study_scene(cfg, "N4", 22, level)).with_overrides(
        {"numerics.cells_per_mm": 1.0, "output.t_end_ms": 0.5})
    ds = simulate(sc)
    assert np.all(np.isfinite(ds.pressure.values))
    assert float(ds.pressure.sel(probe="T4").max()) > ds.p1


# ------------------------------------------------------------------ the choice
def _study(rows):
    cols = ["level", "material", "depth_mm", "wall_s"] + [f"d_{o}" for o in h.OBSERVABLES]
    return pd.DataFrame(rows, columns=cols)


def _synthetic(cfg, d_filtration, cost_filtration=0.05, drop=None):
    """Every study case at full, filtration and isothermal; filtration differences given."""
    ms = cfg["model_studies"]
    rows = []
    for m in ms["materials"]:
        for dep in ms["depths_mm"]:
            rows.append(["full", m, float(dep), 1.0] + [0.0] * len(h.OBSERVABLES))
            if drop != (m, dep):
                rows.append(["filtration", m, float(dep), cost_filtration]
                            + [d_filtration.get(o, 0.0) for o in h.OBSERVABLES])
            rows.append(["isothermal", m, float(dep), 0.9] + [0.0] * len(h.OBSERVABLES))
    return _study(rows)


def test_choice_takes_the_cheapest_level_within_the_tolerances(cfg):
    tol = cfg["model_studies"]["tolerances"]
    study = _synthetic(cfg, {"slope": 0.5 * tol["slope"], "origin": 0.5 * tol["origin_s"],
                             "T4": 0.5 * tol["trace"], "C_R": 2 * tol["C_R"]})
    choice = h.choose(study, cfg).set_index("figure")
    for n in (7, 8, 9, 10, 11, 12, 13):        # T4 figures: filtration is within
        assert choice.loc[n, "level"] == "filtration"
    assert choice.loc[3, "level"] == "isothermal"   # C_R misses: the next cheaper level
    assert choice.loc[6, "level"] == "isothermal"   # the field figure never gets filtration
    assert h.violations(study, choice.reset_index(), cfg) == []


def test_a_level_just_outside_a_tolerance_is_not_used(cfg):
    tol = cfg["model_studies"]["tolerances"]
    study = _synthetic(cfg, {"slope": 1.0001 * tol["slope"]})
    study = study[study["level"] != "isothermal"]
    choice = h.choose(study, cfg).set_index("figure")
    assert choice.loc[12, "level"] == "full"
    assert "slope" in choice.loc[12, "reason"]
    assert choice.loc[2, "level"] == "filtration"     # figure 2 does not draw the slope


def test_a_level_missing_a_case_is_not_used(cfg):
    study = _synthetic(cfg, {}, drop=("N4", 84))
    study = study[study["level"] != "isothermal"]
    choice = h.choose(study, cfg).set_index("figure")
    assert choice.loc[12, "level"] == "full"           # N4 at 84 mm not studied
    assert choice.loc[13, "level"] == "filtration"


def test_a_figure_using_a_level_that_misses_its_tolerance_is_caught(cfg):
    tol = cfg["model_studies"]["tolerances"]
    study = _synthetic(cfg, {"origin": 3 * tol["origin_s"]})
    choice = h.choose(study, cfg)
    assert h.violations(study, choice, cfg) == []
    forced = choice.copy()
    forced.loc[forced["figure"] == 9, "level"] = "filtration"
    bad = h.violations(study, forced, cfg)
    assert len(bad) == 1 and "figure 9" in bad[0] and "origin" in bad[0]
    forced.loc[forced["figure"] == 6, "level"] = "filtration"
    assert any("figure 6" in b for b in h.violations(study, forced, cfg))


def test_a_figure_is_never_judged_on_part_of_its_materials(cfg):
    import copy

    small = copy.deepcopy(cfg)
    small["model_studies"]["materials"] = ["N2", "N4"]
    study = _synthetic(small, {})
    choice = h.choose(study, small).set_index("figure")
    assert choice.loc[7, "level"] == "full"            # N1-N3: N1, N3 were not studied
    assert choice.loc[5, "level"] == "filtration"      # N2 and N4: all studied
    assert "all its materials" in choice.loc[9, "reason"]


def test_alternatives_are_reported_but_never_chosen(cfg):
    study = _synthetic(cfg, {"slope": 1.0})
    extra = study[study["level"] == "isothermal"].assign(level="nusselt_2", wall_s=0.01)
    choice = h.choose(pd.concat([study, extra]), cfg)
    assert "nusselt_2" not in set(choice["level"])
    assert "worst_nusselt_2" in choice.columns


def test_trace_and_scalar_differences():
    assert h.scalar_difference("slope", 2.0, 2.02) == pytest.approx(0.01)
    assert h.scalar_difference("origin", 1e-3, 1.02e-3) == pytest.approx(2e-5)
    assert h.scalar_difference("slope", math.nan, math.nan) == 0.0
    assert h.scalar_difference("C_R", math.nan, 0.8) == math.inf


# ------------------------------------------------------------------ study grid
def test_study_grid_gives_the_decision_of_the_production_grid():
    """The study runs at 2 cells/mm; at 4 cells/mm (the production grid) the filtration
    level's slope and origin differences for N4 at 37 mm, the closest call of the
    production study, give the same decision and agree within 25 %.

    With the filtration-tangent T4 metric the origin difference alone is 15 samples at
    2 cells/mm and 14 at 4 cells/mm (30.0 and 28 us), the 30-us tolerance between them;
    the slope difference (2.1 % against 1 %) rejects the level on both grids."""
    out = {}
    for cpm in (2.0, 4.0):
        base = Scene().with_overrides({"layer.material": "N4", "layer.depth_mm": 37.0,
                                       "numerics.cells_per_mm": cpm, "output.t_end_ms": 2.0})
        full = simulate(base)
        filt = simulate(base.with_overrides({"model.equations": "filtration"}))
        out[cpm] = h.compare(full, filt)
    tols = (("d_slope", 0.01), ("d_origin", 3e-5))

    def used(d):
        return all(d[key] <= tol for key, tol in tols)

    assert used(out[2.0]) == used(out[4.0]), out
    for key, _ in tols:
        a, b = out[2.0][key], out[4.0][key]
        assert abs(a / b - 1.0) < 0.25, (key, a, b)


# ------------------------------------------------------------------ run sets
def test_run_sets_follow_the_choice(cfg):
    choice = {n: "full" for n in runs.FIGURE_NUMBERS}
    choice[12] = "filtration"
    sets = h.run_sets(cfg, "results", choice)
    # figure 8 (N4 and N5 at every depth) is still full: every N4 run stays full
    assert all(p.startswith("results/runs/") for p in sets["runs"])
    choice[8] = "filtration"
    sets = h.run_sets(cfg, "results", choice)
    fig12 = sets["figures"][12]["runs"]
    assert all(p.startswith("results/runs_filtration/N4_L") for p in fig12)
    # N4 runs that a full-model figure (2-5) draws stay full in the metrics table; the
    # others come from the filtration level
    n4 = [p for p in sets["runs"] if "/N4_L" in p]
    full_depths = {22, 37, 84, 138}
    for p in n4:
        depth = int(p.rsplit("_L", 1)[1][:3])
        assert p.startswith("results/runs/" if depth in full_depths else "results/runs_filtration/")
    assert sets["sweep"] == runs.sweep_targets(cfg, "results")
    assert runs.level_of_path("results/runs_filtration/N4_L010.nc") == "filtration"
    assert runs.level_of_path("results/runs/N4_L010.nc") == "full"
    assert h.run_sets(cfg, "results", None)["runs"] == runs.run_targets(cfg, "results")


def test_unvalidated_metrics_are_blanked():
    df = pd.DataFrame({"level": ["full", "filtration"], "C_R": [0.8, 0.7], "C_E": [1.0, 1.0],
                       "slope_Pa_s": [1e8, 1.01e8], "reflection_found": [True, True],
                       "linear_found": [True, True]})
    out = h.blank_unvalidated(df, h.validated({12: "filtration"}))
    assert out.loc[0].notna().all()
    assert np.isnan(out.loc[1, "C_R"]) and pd.isna(out.loc[1, "reflection_found"])
    assert out.loc[1, "slope_Pa_s"] == 1.01e8 and bool(out.loc[1, "linear_found"])


# ------------------------------------------------------------------ beyond the paper
def _with_deformable(study, d_deformable=None, cost=0.01, where=None):
    """The synthetic study plus the deformable level on every case: differences
    ``d_deformable`` (observable -> value) on the cases ``where`` (all when None), zero
    elsewhere; ``cost`` its wall time against 1.0 for the full model."""
    rows = study[study["level"] == "full"].copy().assign(level="deformable", wall_s=cost)
    for name, value in (d_deformable or {}).items():
        hit = [where is None or (m, d) in where for m, d in zip(rows["material"], rows["depth_mm"])]
        rows.loc[hit, f"d_{name}"] = value
    return pd.concat([study, rows], ignore_index=True)


def test_the_deformable_level_is_studied_everywhere_and_builds_the_production_runs(cfg):
    ms = cfg["model_studies"]
    assert "deformable" in ms["beyond"] and "deformable" in h.all_levels(cfg)
    assert all("deformable" in h.levels_for(cfg, m) for m in ms["materials"])
    assert h.depths_for(cfg, "deformable") == [int(d) for d in ms["depths_mm"]]
    study = h.study_scene(cfg, "N4", 138, "deformable")
    prod = h.level_scene(cfg, "N4", 138, "deformable")
    assert study["model"]["skeleton"] == prod["model"]["skeleton"] == "deformable"
    assert study["numerics"]["cells_per_mm"] == ms["cells_per_mm"]
    # the production deformable runs are on the study grid
    assert prod == study
    assert h.level_scene(cfg, "N4", 138, "filtration")["numerics"]["cells_per_mm"] == \
        cfg["scene"]["numerics"]["cells_per_mm"]
    # the rule simulate_level builds {root}/runs_deformable/ from level_scene
    path = runs.at_level(runs.run_path("results", "N4", 138), "deformable")
    assert path == "results/runs_deformable/N4_L138.nc"
    assert runs.level_of_path(path) == "deformable"
    assert prod == runs.scene_for(cfg, "N4", 138, runs.deformable_overrides(cfg))


def test_a_cheap_deformable_level_within_the_tolerances_is_never_chosen(cfg):
    tol = cfg["model_studies"]["tolerances"]
    # filtration misses the slope tolerance: without the deformable level every figure
    # would be full; the deformable level is 100x cheaper and exactly the full model
    study = _synthetic(cfg, {"slope": 2 * tol["slope"], "C_R": 2 * tol["C_R"],
                             "T3": 2 * tol["trace"], "G": 2 * tol["trace"]})
    study = _with_deformable(study[study["level"] != "isothermal"], cost=0.01)
    choice = h.choose(study, cfg)
    assert set(choice["level"]) == {"full"}
    assert not choice["reason"].str.contains("deformable").any()     # never the nearest
    assert (choice["worst_deformable"] == 0.0).all()
    assert np.allclose(choice["cost_deformable"], 0.01)
    assert h.violations(study, choice, cfg) == []
    forced = choice.copy()
    forced.loc[forced["figure"] == 12, "level"] = "deformable"
    bad = h.violations(study, forced, cfg)
    assert len(bad) == 1 and "figure 12" in bad[0] and "beyond" in bad[0]
    summ = h.summary(study, cfg).set_index("level")
    assert summ.loc["deformable", "kind"] == "beyond"


def test_skeleton_needed_follows_the_numbers(cfg):
    tol = cfg["model_studies"]["tolerances"]
    base = _synthetic(cfg, {})
    # N4 at 84 mm only: the T4 origin just outside its tolerance, T3 just inside
    study = _with_deformable(base, {"origin": 1.01 * tol["origin_s"], "T3": 0.99 * tol["trace"]},
                             where={("N4", 84.0)})
    choice = h.choose(study, cfg).set_index("figure")
    needed = {n for n in choice.index if choice.loc[n, "skeleton_needed"]}
    # figures drawing the origin on N4 at 84 mm: 8 (N4, N5) and 12 (N4); figure 5 (T3, T4
    # at 138 mm) and figure 2 (G, C_R, C_E) do not see the difference
    assert needed == {8, 12}
    assert "origin" in choice.loc[12, "skeleton_reason"]
    assert "within" in choice.loc[5, "skeleton_reason"]
    # the same numbers on the other side of the tolerance
    study = _with_deformable(base, {"origin": 0.99 * tol["origin_s"], "T3": 1.01 * tol["trace"]},
                             where={("N4", 138.0)})
    choice = h.choose(study, cfg).set_index("figure")
    assert {n for n in choice.index if choice.loc[n, "skeleton_needed"]} == {4, 5, 6}
    # a case the study leaves out: not known rather than a guess
    study = _with_deformable(base)
    study = study[~((study["level"] == "deformable") & (study["material"] == "N5")
                    & (study["depth_mm"] == 10.0))]
    choice = h.choose(study, cfg).set_index("figure")
    assert choice.loc[13, "skeleton_needed"] is None
    assert choice.loc[12, "skeleton_needed"] is False


def test_the_hierarchy_figure_labels_the_deformable_level_beyond_the_paper(cfg):
    from shockbed.figures.model_studies import hierarchy_figure

    study = _with_deformable(_synthetic(cfg, {}), {"T4": 0.5}, cost=1.7)
    study["skeleton_wave_speed_m_s"] = np.where(study["level"] == "deformable", 200.0, np.nan)
    choice = h.choose(study, cfg)
    fig = hierarchy_figure(study, h.summary(study, cfg), choice, cfg, h.OBSERVABLES)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("deformable" in t and "beyond the paper" in t and "200 m/s" in t for t in labels)
    texts = " ".join(t.get_text() for t in fig.texts)
    assert "Moving skeleton" in texts and "needed for figs 5, 6, 7, 8" in texts



def _tiny(cfg, depths=(37,)):
    """The study on a coarse, short scene: N4 at ``depths``, full, filtration, deformable."""
    small = runs.merge(cfg, {"scene": {"output": {"t_end_ms": 2.0, "sample_us": 10.0},
                                       "geometry": {"column_mm": 300.0}},
                             "model_studies": {"cells_per_mm": 1.0, "materials": ["N4"],
                                               "depths_mm": list(depths),
                                               "report_materials": []}})
    return small


def test_the_beyond_rows_from_the_production_runs_are_those_of_the_study_job(cfg, tmp_path):
    """The deformable rows read from runs_deformable/ equal, bit for bit, the rows of a
    study job that runs the deformable level itself (as before): same scene, same
    reference traces; only the untimed total_s differs."""
    small = _tiny(cfg, depths=(37, 84))
    spec = h.spec_material(small, "N4")
    assert spec["levels"] == ["full", "filtration"]          # the job runs no beyond level
    both = {**spec, "levels": spec["levels"] + ["deformable"],
            "scenes": {**spec["scenes"], "deformable": h.spec_beyond(small, "N4",
                                                                     "deformable")["scenes"]}}
    old = h.run_material(both, progress=None)
    old = old[old["level"] == "deformable"].reset_index(drop=True)

    root = str(tmp_path / "results")
    refs = {}
    h.run_material(spec, progress=None, references=refs)
    inputs = h.beyond_inputs(small, root, "N4", "deformable")
    h.write_netcdf(h.reference_dataset(refs), inputs["reference"])
    for d, path in zip((37, 84), inputs["runs"]):
        assert path == f"{root}/runs_deformable/N4_L{d:03d}.nc"
        pipeline.run_one(h.level_scene(small, "N4", d, "deformable"), path)
    new = h.run_beyond(h.spec_beyond(small, "N4", "deformable"), inputs["reference"],
                       inputs["runs"], progress=None)
    assert new["total_s"].isna().all()
    keep = [c for c in old.columns if c not in ("total_s", "wall_s")]
    pd.testing.assert_frame_equal(new[keep], old[keep], check_exact=True)
    assert np.isfinite(new[[c for c in new if c.startswith("d_")]].to_numpy(float)).any()

    # a run file of another scene is refused
    with pytest.raises(ValueError, match="not the study scene"):
        h.run_beyond(h.spec_beyond(small, "N4", "deformable"), inputs["reference"],
                     inputs["runs"][::-1], progress=None)


def test_the_checkpoint_table_is_the_choice_without_the_beyond_columns(cfg, tmp_path):
    """model_choice.csv (from the levels that can be chosen) and model_beyond.csv (from the
    whole table) together are the one choice of the whole study table."""
    tol = cfg["model_studies"]["tolerances"]
    base = _synthetic(cfg, {"slope": 2 * tol["slope"]})
    study = _with_deformable(base, {"origin": 1.01 * tol["origin_s"]}, where={("N4", 84.0)})
    # in the order of a job that runs every model: per material and depth, the material
    # job's order (here full, filtration, isothermal: not the levels' names sorted), then
    # the deformable level
    keys = {(m, d): i for i, (m, d) in enumerate(zip(study["material"], study["depth_mm"]))}
    study = study.iloc[sorted(range(len(study)), key=lambda i: (
        keys[(study["material"].iat[i], study["depth_mm"].iat[i])],
        study["level"].iat[i] == "deformable", i))]
    cases, beyond = [], []
    for m in cfg["model_studies"]["materials"]:
        sub = study[study["material"] == m]
        cases.append(tmp_path / f"{m}.csv")
        beyond.append(tmp_path / f"{m}_deformable.csv")
        sub[sub["level"] != "deformable"].to_csv(cases[-1], index=False)
        sub[sub["level"] == "deformable"].to_csv(beyond[-1], index=False)
    out = {k: tmp_path / f"{k}.csv" for k in ("choice", "study", "beyond", "summary")}
    # what the jobs get: the spec as canonical JSON (its dicts sorted by name)
    spec = json.loads(canonical_json(h.choice_spec(cfg)))
    h.choose_levels(cases, spec, out["choice"])
    h.combine(cases, beyond, spec, out["study"], out["beyond"], out["summary"],
              choice_csv=out["choice"])
    whole = h.choose(study, spec)
    expect = tmp_path / "whole.csv"
    whole.to_csv(expect, index=False)
    whole = pd.read_csv(expect)
    choice, beyond_t = pd.read_csv(out["choice"]), pd.read_csv(out["beyond"])
    moved = h.beyond_columns(cfg)
    assert moved == ["skeleton_needed", "skeleton_reason", "worst_deformable",
                     "worst_obs_deformable", "cost_deformable"]
    pd.testing.assert_frame_equal(choice, whole.drop(columns=moved))
    pd.testing.assert_frame_equal(beyond_t, whole[["figure"] + moved])
    assert set(beyond_t.loc[beyond_t["skeleton_needed"], "figure"]) == {8, 12}
    # the study table in the order of a job that runs every model (depth, then model)
    table = pd.read_csv(out["study"])
    pd.testing.assert_frame_equal(table, study.reset_index(drop=True), check_dtype=False)
