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
    table = S.claims_table(runs_, default_c_s=100.0)
    assert list(table["claim"].unique()) == ["C1", "C2", "C3", "C4", "C5", "C6", "C7", "X1"]
    assert len(table) == 16     # 8 claims x 2 stiffnesses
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
    md = S.markdown(table)
    assert "| C1 | reproduced: delay N2 +0.80 ms" in md and "100 m/s (default)" in md
    assert md.rstrip().endswith("| 2.00 | 3.00 |")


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
    assert len(table) == 16 and (out / "compaction.pdf").exists()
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
