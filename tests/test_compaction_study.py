"""The compaction study (shockbed.studies.compaction): config checks, scenes, the claims
table per stiffness (the ledger's function), the cost ratio, the outputs."""

import copy
import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from shockbed import claims as C
from shockbed import runs
from shockbed.studies import compaction as S

ROOT = Path(__file__).resolve().parents[1]
MS = 1e-3


@pytest.fixture(scope="module")
def cfg():
    with open(ROOT / "config" / "config.yaml") as fh:
        return runs.variant_config(yaml.safe_load(fh), "smoke")


def test_config_section_checks(cfg):
    S.check(cfg)
    bad = copy.deepcopy(cfg)
    bad["compaction_study"]["materials"] = ["N2"]
    with pytest.raises(ValueError, match=r"compaction_study.materials lacks \['N4'\]"):
        S.check(bad)
    bad = copy.deepcopy(cfg)
    bad["compaction_study"]["depths_mm"] = [37]
    with pytest.raises(ValueError, match=r"depths_mm lacks \[138\]"):
        S.check(bad)
    bad = copy.deepcopy(cfg)
    bad["compaction_study"]["wave_speeds_m_s"] = [0.0]
    with pytest.raises(ValueError, match="skeleton_wave_speed"):
        S.check(bad)
    bad = copy.deepcopy(cfg)
    bad["scene"]["output"]["t_end_ms"] = 4.0
    with pytest.raises(ValueError, match="t_end_ms = 4 must be >= 6"):
        S.check(bad)
    bad = copy.deepcopy(cfg)
    del bad["compaction_study"]["cells_per_mm"]
    with pytest.raises(KeyError, match="compaction_study.cells_per_mm"):
        S.check(bad)


def test_spec_holds_the_rigid_and_every_stiffness(cfg):
    spec = S.spec_material(cfg, "N2")
    cs = cfg["compaction_study"]
    assert set(spec["scenes"]) == {"rigid"} | {f"{float(c):g}" for c in cs["wave_speeds_m_s"]}
    rigid = spec["scenes"]["rigid"]["138"]
    soft = spec["scenes"]["200"]["138"]
    assert rigid["model"].get("skeleton", "rigid") == "rigid"
    assert soft["model"]["skeleton"] == "deformable"
    assert soft["model"]["skeleton_wave_speed"] == 200.0
    assert soft["numerics"]["cells_per_mm"] == rigid["numerics"]["cells_per_mm"] == \
        cs["cells_per_mm"]
    # the production scene's end time: C4 reads 5-6 ms
    assert soft["output"]["t_end_ms"] == cfg["scene"]["output"]["t_end_ms"] >= 6.0


def _runs_table():
    """Study rows: N2, N4 at 37 and 138 mm; rigid and two stiffnesses."""
    rows = []
    for mat in ("N2", "N4"):
        for d in (37.0, 138.0):
            base = dict(material=mat, depth_mm=d, eps=0.4, p1=1e5, p5=3.1e5, origin_s=1.0 * MS,
                        slope_Pa_s=1e8, linear_found=True, T4_T3_ratio_max=1.0)
            rows.append(dict(base, skeleton="rigid", c_s_m_s=math.nan, wall_s=1.0))
            for c, delay in ((100.0, 0.8), (1600.0, -0.5)):
                rows.append(dict(
                    base, skeleton="deformable", c_s_m_s=c, skeleton_wave_speed_m_s=c,
                    wall_s=2.0 if c == 100.0 else 3.0, T4_arrival_s=0.5 * MS,
                    compaction_arrival_s=(0.5 + delay) * MS,
                    compaction_delay_s=(delay if mat == "N2" else 0.05) * MS,
                    T5_max_time_s=0.5 * MS, T5_max_Pa=5e5, T5_late_mean_Pa=3.1e5,
                    T4_late_mean_Pa=3.1e5,
                    slope_Pa_s=1e8 * (1.2 if d == 37.0 else 1.0),
                    slope_on_reference_Pa_s=1e8 * (1.2 if d == 37.0 else 1.0),
                    reference_rate_Pa_s=1e8, reference_origin_s=1.0 * MS))
    return pd.DataFrame(rows)


def test_claims_table_is_the_ledger_function_per_stiffness():
    runs_ = _runs_table()
    full = S.claims_table(runs_, default_c_s=100.0)
    # one row per claim, reading and stiffness; the claim's test is the main reading
    assert set(full["option_set"]) == {"elastic"}       # a table without the column: one set
    table = full[full["main"]]
    assert list(table["claim"].unique()) == ["C1", "C2", "C3", "C4", "C5", "C6", "C7", "X1"]
    assert len(table) == 16     # 8 claims x 2 stiffnesses
    c1 = full[full["claim"] == "C1"]
    assert list(dict.fromkeys(c1["reading"])) == ["arrival 5 %", "arrival 5 %, signed"]
    assert (full.groupby(["claim", "reading"]).size() == 2).all()   # every reading per c_s
    for c in (100.0, 1600.0):
        d = runs_[(runs_["skeleton"] == "deformable") & (runs_["c_s_m_s"] == c)]
        expect = {r["id"]: r["outcome"] for r in
                  C.compaction_claims(d, runs_[runs_["skeleton"] == "rigid"])}
        got = dict(zip(table.loc[table["c_s_m_s"] == c, "claim"],
                       table.loc[table["c_s_m_s"] == c, "outcome"]))
        assert got == expect
    c1 = table[table["claim"] == "C1"].set_index("c_s_m_s")["outcome"]
    assert c1[100.0] == C.REPRODUCED and c1[1600.0] == C.NOT_REPRODUCED
    assert table.loc[table["c_s_m_s"] == 100.0, "default"].all()
    assert not table.loc[table["c_s_m_s"] == 1600.0, "default"].any()
    c3 = table[table["claim"] == "C3"]
    assert list(c3["l_star_mm_N2"]) == [138.0, 138.0]
    # cost: summed deformable over rigid wall time of the same cases
    assert list(table.drop_duplicates("c_s_m_s")["cost_ratio"]) == [2.0, 3.0]
    md = S.markdown(full)
    assert "| elastic | C1 | arrival 5 % | reproduced: delay N2 +0.80 ms" in md
    assert "100 m/s (default)" in md
    assert md.rstrip().endswith("| elastic | cost | deformable/rigid wall time | 2.00 | 3.00 |")


def test_combine_writes_the_tables_and_the_figure(tmp_path):
    runs_ = _runs_table()
    parts = []
    for mat, g in runs_.groupby("material"):
        parts.append(tmp_path / f"{mat}.csv")
        g.to_csv(parts[-1], index=False)
    out = tmp_path / "out"
    S.combine(parts, 100.0, out / "compaction.csv", out / "compaction_runs.csv",
              out / "compaction.png", note="test")
    table = pd.read_csv(out / "compaction.csv")
    assert len(table[table["main"]]) == 16 and (out / "compaction.pdf").exists()
    assert len(pd.read_csv(out / "compaction_runs.csv")) == len(runs_)
    assert not any(c.startswith("wall") and c != "wall_s"
                   for c in pd.read_csv(out / "compaction_runs.csv").columns)
    assert sorted(p.name for p in out.iterdir()) == ["compaction.csv", "compaction.pdf",
                                                     "compaction.png", "compaction_runs.csv"]


def test_unknown_task():
    with pytest.raises(ValueError, match="unknown task"):
        S.task("nope", {}, {}, {})


@pytest.mark.slow
def test_study_grid_gives_the_production_verdicts_of_c1_and_c4():
    """At the default stiffness the study grid (2 cells/mm) gives the production grid's
    (4 cells/mm) verdicts of C1 (N2, N4 at 138 mm) and C4 (N2 at 37 mm), with the same
    delays within 0.01 ms and the same late levels within 0.1 % (measured: 0.002 ms,
    /work/notes/compaction.md). C2, C3 and X1 need every depth: compared in the notes."""
    from shockbed.metrics import run_metrics
    from shockbed.simulate import simulate
    from shockbed.scene import Scene

    with open(ROOT / "config" / "config.yaml") as fh:
        prod = runs.variant_config(yaml.safe_load(fh), "production")
    tables = {}
    for grid in (prod["compaction_study"]["cells_per_mm"], prod["scene"]["numerics"]["cells_per_mm"]):
        rows = []
        for mat, depth in (("N2", 138), ("N4", 138), ("N2", 37)):
            scene = runs.scene_for(prod, mat, depth, {"numerics.cells_per_mm": float(grid),
                                                      "model.skeleton": "deformable"})
            rows.append(run_metrics(simulate(Scene.from_dict(scene))))
        tables[grid] = pd.DataFrame(rows)
    (coarse, fine) = tables.values()
    verdicts = [{r["id"]: r["outcome"] for r in C.compaction_claims(t, None)} for t in (coarse, fine)]
    assert verdicts[0]["C1"] == verdicts[1]["C1"] and verdicts[0]["C4"] == verdicts[1]["C4"]
    assert (coarse["compaction_delay_s"] - fine["compaction_delay_s"]).abs().max() < 1e-5
    for col in ("T5_late_mean_Pa", "T4_late_mean_Pa"):
        assert abs(coarse[col].iloc[2] / fine[col].iloc[2] - 1.0) < 1e-3


def _two_sets():
    """The study rows of _runs_table in two option sets; the second's N4 runs at its own
    (hertz-like) speed, 0.7 c_s."""
    a = _runs_table().assign(option_set="elastic")
    a["c_material_m_s"] = a["c_s_m_s"]
    b = _runs_table().assign(option_set="hertz")
    b["c_material_m_s"] = b["c_s_m_s"] * b["material"].map({"N2": 1.0, "N4": 0.7})
    return pd.concat([a, b], ignore_index=True)


def test_option_sets_column_and_the_elastic_rows():
    runs_ = _two_sets()
    table = S.claims_table(runs_, default_c_s=100.0)
    assert list(dict.fromkeys(table["option_set"])) == ["elastic", "hertz"]
    one = S.claims_table(_runs_table(), default_c_s=100.0)
    el = table[table["option_set"] == "elastic"].drop(columns="option_set").reset_index(drop=True)
    pd.testing.assert_frame_equal(el, one.drop(columns="option_set"))  # the set alone, unchanged
    # the default is the first set's only
    assert table.loc[table["default"], "option_set"].unique().tolist() == ["elastic"]


def test_c1_region_every_pair():
    region = S.c1_region(_two_sets())
    assert len(region) == 8        # 2 sets x 2 N2 runs x 2 N4 runs
    el = region[region["option_set"] == "elastic"].set_index(["c_N2_m_s", "c_N4_m_s"])
    # N2's delay is +0.8 ms at 100 m/s, -0.5 ms at 1600; N4's +0.05 ms: C1 by hand
    for c4 in (100.0, 1600.0):
        assert el.loc[(100.0, c4), "outcome"] == C.REPRODUCED
        assert el.loc[(1600.0, c4), "outcome"] == C.NOT_REPRODUCED
    h = region[region["option_set"] == "hertz"]
    assert sorted(h["c_N4_m_s"].unique()) == [70.0, 1120.0]        # the material's own speed
    assert sorted(h["c_s_N4_m_s"].unique()) == [100.0, 1600.0]
    assert "reading: arrival 5 %, signed" in region.columns
    text = S.summary(S.claims_table(_two_sets(), 100.0), region)
    assert "- elastic: 2/4 pairs: (100, 100), (100, 1600)" in text


def test_consistent_region():
    rows = []
    for c in (100.0, 200.0):
        for cid in S.CLAIMS:
            for j, reading in enumerate(("test", "other")):
                ok = cid != "X1" or (c == 200.0 and reading == "other") or c == 100.0
                rows.append(dict(option_set="a", claim=cid, reading=reading, main=j == 0,
                                 c_s_m_s=c, outcome=C.REPRODUCED if ok else C.NOT_REPRODUCED))
    t = pd.DataFrame(rows)
    assert S.consistent_region(t) == {"a": [100.0]}
    assert S.consistent_region(t, main_only=False) == {"a": [100.0, 200.0]}


def test_option_set_specs(cfg):
    sets = S.option_sets(cfg)
    assert list(sets) == ["production", "hertz"]          # the smoke subset
    assert sets["hertz"]["wave_speeds_m_s"] == [200] and sets["hertz"]["materials"] == ["N2", "N4"]
    assert S.case_files(cfg, "r") == ["r/studies/compaction/production/N2.csv",
                                      "r/studies/compaction/production/N4.csv",
                                      "r/studies/compaction/hertz/N2.csv",
                                      "r/studies/compaction/hertz/N4.csv"]
    # the first set's scenes are the study's scenes of before the option sets, bit for bit
    cs = cfg["compaction_study"]
    for m in cs["materials"]:
        spec = S.spec_material(cfg, m, "production")
        assert spec == S.spec_material(cfg, m)
        for c in cs["wave_speeds_m_s"]:
            for d in cs["depths_mm"]:
                old = runs.scene_for(cfg, m, d, {**runs.deformable_overrides(cfg),
                                                 "model.skeleton_wave_speed": float(c),
                                                 "numerics.cells_per_mm": float(cs["cells_per_mm"])})
                assert spec["scenes"][f"{float(c):g}"][str(d)] == old
    # hertz: the material's own speed written out, the scaling resolved
    from shockbed.materials import hertz_wave_speed_ratio
    n4 = S.spec_material(cfg, "N4", "hertz")["scenes"]["200"]["138"]["model"]
    assert n4["skeleton_wave_speed"] == 200.0 * hertz_wave_speed_ratio("N4")
    assert n4["skeleton_wave_speed_scaling"] == "uniform"
    with pytest.raises(ValueError, match="no set 'nope'"):
        S.spec_material(cfg, "N2", "nope")
    bad = copy.deepcopy(cfg)
    bad["compaction_study"]["option_sets"].append({"name": "x", "overrides": {},
                                                   "depths_mm": [37]})
    with pytest.raises(ValueError, match=r"option_sets\[x\].depths_mm lacks \[138\]"):
        S.check(bad)
    bad["compaction_study"]["option_sets"][-1] = {"name": "production", "overrides": {}}
    with pytest.raises(ValueError, match="name 'production' must be a unique"):
        S.check(bad)


def test_a_study_run_is_the_direct_run(cfg):
    """One real run through the study's job (the first set) against the scene simulated
    directly: the same numbers (a small grid)."""
    from shockbed.metrics import run_metrics
    from shockbed.scene import Scene
    from shockbed.simulate import simulate

    spec = S.spec_material(cfg, "N2", "production")
    spec["depths_mm"], spec["wave_speeds_m_s"] = [37], [200.0]
    got = S.run_material(spec, progress=None)
    assert list(got["option_set"]) == ["production", "production"]
    assert got["c_material_m_s"].iloc[1] == 200.0
    direct = run_metrics(simulate(Scene.from_dict(spec["scenes"]["200"]["37"])))
    for k, v in direct.items():
        g = got[k].iloc[1]
        assert (g == v) or (isinstance(v, float) and math.isnan(v) and math.isnan(g)), k


def test_a_shared_rigid_run_gives_the_rows_of_one_computed_in_the_job(cfg, tmp_path):
    """The rigid run every option set shares (rule compaction_rigid) read from its file:
    the same rows as the job computing it itself (a small grid); a file of another
    scene is refused."""
    spec = S.spec_material(cfg, "N2", "production")
    spec["depths_mm"], spec["wave_speeds_m_s"] = [37], [200.0]
    path = S.rigid_path(str(tmp_path), "N2", 37)
    assert path.endswith("studies/compaction/rigid/N2_L037.nc")
    S.task("rigid", {}, {"nc": path}, S.spec_rigid(cfg, "N2", "037"))
    shared = S.run_material(spec, progress=None, rigid_files={37: path})
    own = S.run_material(spec, progress=None)
    assert math.isnan(shared["total_s"].iloc[0]) and own["total_s"].iloc[0] > 0
    skip = {"total_s", "wall_s"}          # timings: two runs of each scene
    for k in own.columns:
        if k in skip:
            continue
        a, b = shared[k].tolist(), own[k].tolist()
        assert all(x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
                   for x, y in zip(a, b)), k
    other = S.rigid_path(str(tmp_path), "N2", 22)
    S.task("rigid", {}, {"nc": other}, S.spec_rigid(cfg, "N2", 22))
    with pytest.raises(ValueError, match="is not the rigid study scene of N2 at 37 mm"):
        S.run_material(spec, progress=None, rigid_files={37: other})


def test_claims_take_one_stiffness_per_material():
    """Per-material speeds (hertz) are one stiffness per case; two of one material are not."""
    d = _runs_table()
    d = d[(d["skeleton"] == "deformable") & (d["c_s_m_s"] == 100.0)].copy()
    d["skeleton_wave_speed_m_s"] = d["material"].map({"N2": 100.0, "N4": 72.0})
    assert {r["id"] for r in C.compaction_claims(d, None)} >= {"C1", "X1"}
    d.loc[d.index[0], "skeleton_wave_speed_m_s"] = 90.0         # N2 at two speeds
    with pytest.raises(ValueError, match=r"one stiffness at a time, got \[90.0, 100.0\] for N2"):
        C.compaction_claims(d, None)


def test_combine_writes_the_region_the_summary_and_both_figures(tmp_path):
    runs_ = _two_sets()
    parts = []
    for (name, mat), g in runs_.groupby(["option_set", "material"]):
        parts.append(tmp_path / f"{name}_{mat}.csv")
        g.to_csv(parts[-1], index=False)
    out = tmp_path / "out"
    S.combine(parts, 100.0, out / "compaction.csv", out / "compaction_runs.csv",
              out / "compaction.png", note="test", out_region=out / "region.csv",
              out_md=out / "compaction.md", figure_stiffness=out / "stiffness.png")
    table = pd.read_csv(out / "compaction.csv")
    assert list(dict.fromkeys(table["option_set"])) == ["elastic", "hertz"]
    assert len(pd.read_csv(out / "region.csv")) == 8
    md = (out / "compaction.md").read_text()
    assert "- hertz: under each claim's test: none m/s" in md and "| hertz | C1 |" in md
    for name in ("compaction", "stiffness"):
        assert (out / f"{name}.png").exists() and (out / f"{name}.pdf").exists()


def test_the_plastic_sets_run_the_production_scheme_on_a_subset_of_its_grid():
    # the continuous grain flux serves both laws: the plastic sets are compared with the
    # production set itself, whose grid holds theirs
    with open(ROOT / "config" / "config.yaml") as fh:
        prod = runs.variant_config(yaml.safe_load(fh), "production")
    S.check(prod)
    sets = S.option_sets(prod)
    plastic = {name: s for name, s in sets.items()
               if s["overrides"].get("model.skeleton_law") == "plastic"}
    assert plastic and all("numerics.grain_flux" not in s["overrides"] for s in plastic.values())
    ref = sets["production"]
    for name, s in plastic.items():
        for k in ("materials", "depths_mm", "wave_speeds_m_s"):
            assert set(s[k]) <= set(ref[k]), k
        scene = S.spec_material(prod, "N2", name)["scenes"]["200"]["138"]
        assert scene["numerics"]["grain_flux"] == "continuous"
        assert scene["model"]["skeleton_law"] == "plastic"
    n2 = S.spec_material(prod, "N2", "production")["scenes"]["200"]["138"]
    assert n2["numerics"]["grain_flux"] == "continuous"
