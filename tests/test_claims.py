"""Tests of shockbed.claims on synthetic metrics tables where each claim holds or fails."""
import csv
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from shockbed import claims as C
from shockbed.metrics import reflection_metrics
from shockbed.runs import scene_for, variant_config
from shockbed.scene import Scene
from shockbed.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
P1, P2, P5 = 1.0e5, 1.805e5, 3.108e5
F = {"N1": 0.00954, "N2": 0.00496, "N3": 0.00099, "N4": 0.00018, "N5": 0.00027}
EPS = {"N1": 0.39, "N2": 0.46, "N3": 0.39, "N4": 0.40, "N5": 0.42}
DEPTHS = (22.0, 37.0, 84.0, 138.0)
# Table 1 as printed (N4 row with the OCR fix)
TABLE1 = [
    dict(id="N1", d_mm=3.33, rho_p_g_cm3=1.40, rho_c_g_cm3=0.86, eps_printed=0.39, f_mm2_printed=0.00954),
    dict(id="N2", d_mm=1.67, rho_p_g_cm3=0.96, rho_c_g_cm3=0.51, eps_printed=0.46, f_mm2_printed=0.00496),
    dict(id="N3", d_mm=1.04, rho_p_g_cm3=7.41, rho_c_g_cm3=4.50, eps_printed=0.39, f_mm2_printed=0.00099),
    dict(id="N4", d_mm=0.45, rho_p_g_cm3=7.41, rho_c_g_cm3=4.46, eps_printed=0.40, f_mm2_printed=0.00018),
    dict(id="N5", d_mm=0.45, rho_p_g_cm3=1.90, rho_c_g_cm3=1.10, eps_printed=0.42, f_mm2_printed=0.00027),
]


def good_row(mat, depth, **over):
    """A metrics row consistent with every claim."""
    f = F[mat]
    c_r = 0.9 - 50.0 * f
    c_e = 0.96 if (depth == 138.0 and f < 5e-4) else 0.99
    dp4 = 0.98 * (P5 - P1) if mat != "N4" else 0.49 * (P5 - P1)
    row = dict(material=mat, depth_mm=depth, eps=EPS[mat], d_mm=1.0, f_mm2=f,
               C_R=c_r, C_E=c_e, P_R=P2 + c_r * (P5 - P2), P_e=c_e * P5, P2=P2, P6=P5,
               slope_Pa_s=1e7 * 37.0 / depth, origin_s=1e-3, duration_s=1e-3 * depth / 37.0,
               linear_found=True, cells=1000.0, dx=1e-4, flux="hllc", order=2,
               limiter="minmod", ms=1.3, p1=P1, p5=P5, t_R=2e-4, reflection_found=True,
               test_time_complete=True, rise_time_s=1e-5 * depth / f / 1e3,
               max_rate_after_R_Pa_s=1e11 * f * 10.0 / depth, max_drop_frac=0.0,
               linear_end_s=2e-3, linear_truncated=False, min_rise_time_T123_s=1e-4,
               dp_T3_max_Pa=dp4, dp_T4_max_Pa=dp4, T4_T3_ratio_max=1.3)
    row.update(over)
    return row


def good_runs(extra=()):
    rows = [good_row(m, d) for m in F for d in DEPTHS]
    return pd.DataFrame(rows + list(extra))


def porosity_rows(dcr=0.01):
    base = good_row("N2", 37.0)
    return [good_row("N2", 37.0, eps=EPS["N2"] * k, C_R=base["C_R"] + dcr,
                     C_E=base["C_E"] * 1.01, slope_Pa_s=base["slope_Pa_s"] * 1.02)
            for k in (0.9, 1.1)]


def dataset(model):
    ds = xr.Dataset({"pressure": (("probe", "time"), np.full((1, 3), P1))},
                    coords={"probe": ["G"], "time": [0.0, 1e-6, 2e-6]})
    ds.attrs["scene"] = json.dumps({"model": model, "numerics": {"flux": "hllc"}})
    return ds


def outcome(rows, cid):
    return {r["id"]: r for r in rows}[cid]["outcome"]


# ------------------------------------------------------------- reference file
def test_claims_csv_matches_module():
    with open(DATA / "claims.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["id", "section", "figure", "statement", "quantity", "test",
                             "units", "uncertainty"]
    assert [r["id"] for r in rows] == list(C.CLAIMS)
    assert [r["id"] for r in rows] == ["T1", "T2", "G1", "G2", "R1", "R2", "R3", "S1", "S2",
                                       "S2a", "S2t", "E1", "E2", "M1", "M2", "X1",
                                       "C1", "C2", "C3", "C4", "C5", "C6", "C7"]
    for r in rows:
        assert (r["section"], r["statement"]) == C.CLAIMS[r["id"]]
        assert r["test"] and r["quantity"]


# ------------------------------------------------------------------ registry
def test_every_claim_has_one_registered_check():
    assert set(C.REGISTRY) == set(C.CLAIMS)
    for cid, entry in C.REGISTRY.items():
        assert entry.id == cid and entry.check is getattr(C, f"check_{cid}")
        assert entry.needs and set(entry.needs) <= set(C.INPUTS)
        assert "Parameters" in entry.check.__doc__ and "Ledger row" in entry.check.__doc__


def test_the_ledger_and_the_compaction_study_run_the_same_checks():
    assert C.compaction_ids() == ["C1", "C2", "C3", "C4", "C5", "C6", "C7", "X1"]
    assert all("deformable" in C.REGISTRY[cid].needs for cid in C.compaction_ids())
    assert not any("deformable" in e.needs for cid, e in C.REGISTRY.items()
                   if cid not in C.compaction_ids())


def test_a_new_claim_is_a_statement_and_one_decorated_function(monkeypatch):
    claims = dict(C.CLAIMS)
    order = list(claims)
    order.insert(order.index("C1"), "Z9")
    monkeypatch.setattr(C.ledger, "CLAIMS",
                        {k: claims.get(k, ("4.3", "A new claim.")) for k in order})
    monkeypatch.setattr(C.ledger, "REGISTRY", dict(C.REGISTRY))

    @C.claim("Z9", needs=("deformable", "table"))
    def check_Z9(deformable, table):
        """Z9: a new claim."""
        return C.ledger.ledger_row("Z9", f"{len(table)} rows", "a test", C.REPRODUCED)

    assert "deformable : pandas.DataFrame" in check_Z9.__doc__
    rows = C.evaluate_claims(good_runs())
    assert [r["id"] for r in rows] == order
    z9 = rows[order.index("Z9")]
    assert z9["statement"] == "A new claim." and z9["simulated"] == f"{len(good_runs())} rows"
    with pytest.raises(ValueError, match="registered twice"):
        C.claim("Z9")(check_Z9)


def test_claim_registry_rejects_unknown_ids_and_inputs():
    with pytest.raises(KeyError, match="no statement"):
        C.claim("Q0")
    with pytest.raises(ValueError, match="unknown inputs"):
        C.claim("R1", needs=("runs",))


def test_no_digitised_points_shipped():
    assert C.load_digitised(DATA / "digitised") == []


# ------------------------------------------------------------ whole ledger
def test_everything_holds_on_a_consistent_table():
    runs = good_runs(porosity_rows())
    rows = C.evaluate_claims(runs, datasets=[dataset({"B": 1.8})] * 3, materials=TABLE1)
    got = {r["id"]: r["outcome"] for r in rows}
    assert [r["id"] for r in rows] == list(C.CLAIMS)
    assert all(r["outcome"] in C.OUTCOMES for r in rows)
    expected = {k: C.REPRODUCED for k in C.CLAIMS}
    # the table's N2 reaches p5 - p1 (the gauge reading): 3.1 bar absolute, not 2.3
    expected.update(E2=C.NEEDS_DIGITISED, X1=C.NOT_TESTABLE, S2a=C.NOT_REPRODUCED)
    # no deformable-skeleton rows: the compaction claims are not evaluated
    expected.update({cid: C.MISSING for cid in ("C1", "C2", "C3", "C4", "C5", "C6", "C7")})
    assert got == expected, [r for r in rows if r["outcome"] != expected[r["id"]]]


def test_missing_inputs_are_not_verdicts():
    rows = C.evaluate_claims(pd.DataFrame())
    got = {r["id"]: r["outcome"] for r in rows}
    for cid in ("T1", "T2", "G1", "G2", "R1", "R2", "R3", "S1", "S2", "S2a", "S2t", "E1",
                "M1", "M2", "C1", "C2", "C3", "C4", "C5", "C6", "C7"):
        assert got[cid] == C.MISSING, cid
    assert got["X1"] == C.NOT_TESTABLE


# ------------------------------------------------------ each claim can fail
def _mutate(runs, mat, depth, **cols):
    m = (runs["material"] == mat) & (runs["depth_mm"] == depth)
    for k, v in cols.items():
        runs.loc[m, k] = v
    return runs


@pytest.mark.parametrize("cid, mutation", [
    ("R1", dict(mat="N1", depth=37.0, C_R=0.7)),          # not decreasing with f
    ("R1", dict(mat="N4", depth=37.0, C_R=1.02)),         # C_R >= 1
    ("R2", dict(mat="N3", depth=37.0, C_E=0.95)),
    ("R3", dict(mat="N5", depth=138.0, C_E=0.99)),
    ("G1", dict(mat="N2", depth=84.0, P_R=1.01 * P5)),
    ("G1", dict(mat="N2", depth=84.0, max_drop_frac=0.05)),
    ("G1", dict(mat="N2", depth=84.0, reflection_found=False)),
    ("G2", dict(mat="N2", depth=138.0, max_rate_after_R_Pa_s=1e12)),
    ("S1", dict(mat="N1", depth=138.0, min_rise_time_T123_s=4e-6)),
    ("S2", dict(mat="N4", depth=138.0, dp_T4_max_Pa=0.9 * (P5 - P1))),
    ("S2", dict(mat="N2", depth=138.0, dp_T3_max_Pa=0.7 * (P5 - P1))),
    ("S2t", dict(mat="N4", depth=138.0, dp_T4_max_Pa=0.9 * (P5 - P1))),
    ("E1", dict(mat="N3", depth=84.0, duration_s=0.5e-3)),
    ("E1", dict(mat="N3", depth=22.0, duration_s=3.5e-3, linear_found=True)),
])
def test_claim_fails_when_data_contradict_it(cid, mutation):
    runs = _mutate(good_runs(), mutation.pop("mat"), mutation.pop("depth"), **mutation)
    row = {r["id"]: r for r in C.evaluate_claims(runs)}[cid]
    assert row["outcome"] == C.NOT_REPRODUCED, row


def test_r1_f_sweep_with_study_column():
    runs = good_runs()
    runs["study"] = "production"
    sweep = [good_row("N2", 37.0, f_mm2=f, C_R=c, study="f_sweep")
             for f, c in ((1e-3, 0.8), (3e-3, 0.75), (1e-2, 0.6))]
    ok = pd.concat([runs, pd.DataFrame(sweep)], ignore_index=True)
    assert C.check_R1(ok)["outcome"] == C.REPRODUCED
    sweep[-1]["C_R"] = 0.9
    bad = pd.concat([runs, pd.DataFrame(sweep)], ignore_index=True)
    row = C.check_R1(bad)
    assert row["outcome"] == C.NOT_REPRODUCED and "f sweep" in row["notes"]


def test_m1_sensitivity_with_and_without_study_column():
    assert C.check_M1(good_runs(porosity_rows(0.01)))["outcome"] == C.REPRODUCED
    row = C.check_M1(good_runs(porosity_rows(0.10)))
    assert row["outcome"] == C.NOT_REPRODUCED and "dC_R +0.100" in row["simulated"]
    assert C.check_M1(good_runs())["outcome"] == C.MISSING
    runs = good_runs()
    runs["study"] = ""
    pert = pd.DataFrame(porosity_rows(0.10))
    pert["study"] = "porosity"
    assert C.check_M1(pd.concat([runs, pert]))["outcome"] == C.NOT_REPRODUCED
    # the perturbed rows do not leak into the production claims
    assert C.check_R1(pd.concat([runs, pert]))["outcome"] == C.REPRODUCED
    assert C.check_R1(good_runs(porosity_rows(0.10)))["outcome"] == C.REPRODUCED


def test_m2_model_sections():
    same = [dataset({"drag": "ergun", "B": 1.8})] * 2
    assert C.check_M2(datasets=same)["outcome"] == C.REPRODUCED
    diff = same + [dataset({"drag": "ergun", "B": 4.0})]
    row = C.check_M2(datasets=diff)
    assert row["outcome"] == C.NOT_REPRODUCED and "B" in row["notes"]
    assert C.check_M2(datasets={"a": same[0]})["outcome"] == C.REPRODUCED


def test_table1_claims():
    assert C.check_T1(TABLE1)["outcome"] == C.REPRODUCED
    assert C.check_T2(pd.DataFrame(TABLE1))["outcome"] == C.REPRODUCED
    bad = [dict(r) for r in TABLE1]
    bad[1]["eps_printed"] = 0.40           # N2: 0.469 recomputed
    assert C.check_T1(bad)["outcome"] == C.NOT_REPRODUCED
    bad = [dict(r) for r in TABLE1]
    bad[0]["rho_p_g_cm3"] = 1.6            # N1 tau_p 57 s instead of 50 s
    assert C.check_T2(bad)["outcome"] == C.NOT_REPRODUCED


# ------------------------------------------------------------- digitised
def _write_points(path, x, y, **meta):
    head = dict(figure="9", panel="b", series="measured", material="N1", depth_mm="",
                x_quantity="depth L", x_units="mm", y_quantity="end-wall pressure rate",
                y_units="bar/ms", tool="synthetic-test", tool_version="0",
                digitisation_error="0.001")
    head.update(meta)
    lines = [f"# {k}: {v}" for k, v in head.items()] + ["x,y"]
    lines += [f"{a},{b}" for a, b in zip(x, y)]
    path.write_text("\n".join(lines) + "\n")


def test_load_digitised(tmp_path):
    assert C.load_digitised(tmp_path) == []
    assert C.load_digitised(tmp_path / "absent") == []
    _write_points(tmp_path / "fig09b_N1_measured.csv", [22, 37], [0.1, 0.05])
    (tmp_path / "README.md").write_text("not data")
    (sets,) = C.load_digitised(tmp_path)
    assert sets.meta["material"] == "N1" and sets.meta["tool"] == "synthetic-test"
    np.testing.assert_allclose(sets.x_si, [0.022, 0.037])
    np.testing.assert_allclose(sets.y_si, [1e7, 5e6])
    assert sets.error_abs_si == pytest.approx(1e5)


def test_score_tolerance_is_max_of_error_and_five_percent():
    xc, yc = np.array([0.0, 10.0]), np.array([100.0, 100.0])
    s = C.score_digitised([1, 2, 3, 20], [104.0, 106.0, 95.5, 100.0], xc, yc)
    assert s["n"] == 4 and s["n_compared"] == 3            # x = 20 outside the curve
    assert list(s["within"]) == [True, False, True, False]
    assert s["fraction_within"] == pytest.approx(2 / 3) and not s["passed"]
    s = C.score_digitised([1, 2, 3], [104.0, 106.0, 95.5], xc, yc, error_abs=7.0)
    assert s["passed"] and s["n_within"] == 3


def test_e2_scored_when_points_exist(tmp_path):
    runs = good_runs()
    n1 = runs[runs["material"] == "N1"].sort_values("depth_mm")
    rates = n1["slope_Pa_s"].to_numpy() / 1e8                 # bar/ms
    # shallow layers off by 40 % (piston effect), deeper ones within 2 %
    measured = rates * np.array([1.4, 1.4, 1.02, 0.99])
    _write_points(tmp_path / "fig09b_N1_measured.csv", n1["depth_mm"], measured,
                  digitisation_error="0")
    row = C.check_E2(runs, C.load_digitised(tmp_path))
    assert row["outcome"] == C.REPRODUCED and "L* = 84 mm" in row["notes"]
    measured[-1] *= 1.3                                        # deepest point disagrees
    _write_points(tmp_path / "fig09b_N1_measured.csv", n1["depth_mm"], measured,
                  digitisation_error="0")
    assert C.check_E2(runs, C.load_digitised(tmp_path))["outcome"] == C.NOT_REPRODUCED
    assert C.check_E2(runs, [])["outcome"] == C.NEEDS_DIGITISED


# ---------------------------------------------------------------- output
def test_write_ledger(tmp_path):
    rows = C.evaluate_claims(good_runs(), materials=TABLE1)
    rows[0] = dict(rows[0], notes="a | b\nc")
    C.write_ledger(rows, tmp_path / "out" / "claims.csv", tmp_path / "out" / "claims.md")
    back = pd.read_csv(tmp_path / "out" / "claims.csv", keep_default_na=False)
    assert list(back.columns) == ["id", "statement", "simulated", "test", "outcome", "notes"]
    assert list(back["id"]) == list(C.CLAIMS) and back.loc[0, "notes"] == "a | b\nc"
    md = (tmp_path / "out" / "claims.md").read_text()
    table = [ln for ln in md.splitlines() if ln.startswith("|")]
    assert len(table) == 2 + len(rows)
    assert "a \\| b c" in md
    assert not list((tmp_path / "out").glob("*.tmp*"))


def test_s2_readings_are_separate_rows():
    # N2 at 2.3 bar absolute, N4 at half of it (absolute): the absolute reading holds,
    # the gauge reading does not (N2 is 0.62 of p5 - p1), the tendency holds
    runs = good_runs()
    runs = _mutate(runs, "N2", 138.0, dp_T3_max_Pa=2.3e5 - P1, dp_T4_max_Pa=2.3e5 - P1)
    runs = _mutate(runs, "N4", 138.0, dp_T3_max_Pa=1.15e5 - P1, dp_T4_max_Pa=1.15e5 - P1)
    got = {r["id"]: r for r in C.evaluate_claims(runs)}
    assert got["S2a"]["outcome"] == C.REPRODUCED, got["S2a"]
    assert got["S2"]["outcome"] == C.NOT_REPRODUCED
    assert got["S2t"]["outcome"] == C.REPRODUCED
    assert "2.300 bar abs" in got["S2a"]["simulated"]
    # absolute N4 below 35 % of N2's absolute is impossible above p1 = 1 bar: N4 at p1
    runs = _mutate(runs, "N4", 138.0, dp_T3_max_Pa=0.0, dp_T4_max_Pa=0.0)
    got = {r["id"]: r for r in C.evaluate_claims(runs)}
    assert got["S2a"]["outcome"] == C.REPRODUCED       # 1.0/2.3 = 0.43 is "about half"


@pytest.mark.parametrize("material", ["N1", "N2"])
def test_thin_layer_first_jump_at_G_is_reflection_and_end_wall_echo(material):
    """C_R > 1 at L = 10 mm (ledger, G1 and R1 notes): in the x-t field the end-wall echo
    overtakes the shock reflected from the layer below G, so the first jump at G is both.

    The level 6 us behind the reflected shock, as a fraction of P6 - P2: the layer's
    reflection alone just above the surface, the rigid-wall value or more at G.
    """
    cfg = variant_config(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()))
    ds = simulate(Scene.from_dict(scene_for(cfg, material, 10.0, {
        "output.t_end_ms": 0.8, "output.field": True, "output.field_dt_us": 2.0,
        "output.field_dx_mm": 0.5})))
    pf = ds["pressure_field"].transpose("time_field", "x").values
    t, x = ds["time_field"].values, ds["x"].values * 1e3
    p2, p6 = ds.attrs["p2"], ds.attrs["p5"]

    def first_jump(x_mm):
        col = pf[:, int(np.argmin(np.abs(x - x_mm)))]
        k = int(np.argmax((col > 0.5 * (p2 + p6)) & (t > 0)))
        return (col[k + 3] - p2) / (p6 - p2)

    assert first_jump(20.0) < 0.75          # 10 mm above the surface: the layer alone
    assert first_jump(float(ds["x_probe"].sel(probe="G")) * 1e3) >= 1.0   # at G: merged
    assert reflection_metrics(ds)["C_R"] > 1.0
