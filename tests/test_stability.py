"""Stability study: the expected failures and survivals of the methods.

A regression in robustness fails here: MUSCL-Hancock above CFL 1, explicit sources
beyond a stiffness of a few, the naive porosity jump at rest must fail or oscillate, and
superbee must drift on a long run; the production CFL, exact sources at any stiffness, the
well-balanced jump, the shock scene up to Ms = 3 and MC on the long run must not.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from shockbed import runs
from shockbed.scene import Scene
from shockbed.simulate import simulate
from shockbed.studies import stability as st

CONFIG = Path(__file__).resolve().parents[1] / "config" / "config.yaml"


@pytest.fixture(scope="module")
def cfg():
    return runs.variant_config(yaml.safe_load(CONFIG.read_text()))


def _by(rows, **kw):
    out = [r for r in rows if all(r[k] == v for k, v in kw.items())]
    assert len(out) == 1, (kw, out)
    return out[0]


# ------------------------------------------------------------------ criteria
def test_tv_growth_and_overshoot_see_oscillations_not_smearing():
    x = np.linspace(0.0, 1.0, 200)
    exact = np.where(x < 0.5, 1.0, 0.0)
    smeared = 0.5 * (1.0 - np.tanh((x - 0.5) / 0.05))          # monotone, same end values
    assert st.tv_growth([smeared], [exact]) == pytest.approx(0.0, abs=1e-6)
    assert st.overshoot([smeared], [exact]) == pytest.approx(0.0, abs=1e-9)
    wiggly = smeared + 0.05 * np.sin(200 * x) * np.exp(-((x - 0.5) / 0.1) ** 2)
    assert st.tv_growth([wiggly], [exact]) > 0.1
    assert st.overshoot([1.03 * smeared], [exact]) == pytest.approx(0.03, rel=1e-6)


def test_classify_names_the_failure_category():
    lim = {"tv_growth": 0.25, "spurious_velocity": 1e-6}
    assert st.classify("supersonic flow at the porosity jump (face 3)", {}, lim)[:2] == \
        ("failed", "supersonic jump")
    assert st.classify("non-physical state at t = 1e-3 s; try", {}, lim)[:2] == \
        ("failed", "non-physical state")
    assert st.classify(None, {"spurious_velocity": 1e-3}, lim)[:2] == \
        ("failed", "spurious velocity")
    assert st.classify(None, {"tv_growth": 0.5}, lim)[:2] == ("oscillating", "tv growth")
    assert st.classify(None, {"tv_growth": 0.01, "spurious_velocity": 0.0}, lim)[0] == "stable"
    assert st.classify(None, {"tv_growth": float("nan")}, lim)[0] == "oscillating"


# ------------------------------------------------------------------ parts
def test_muscl_hancock_is_stable_at_cfl_08_and_not_at_12(cfg):
    spec = st.spec_part(cfg, "cfl")
    spec.update(cells=400, cfl=[0.8, 1.2], schemes=[
        {"flux": "hllc", "order": 2, "limiter": "vanleer", "time_integration": "hancock"},
        {"flux": "hllc", "order": 2, "limiter": "minmod", "time_integration": "hancock"},
        {"flux": "hllc", "order": 2, "limiter": "vanleer", "time_integration": "ssprk2"}])
    rows = st.cfl_map(spec)
    for lim, ti in (("vanleer", "hancock"), ("minmod", "hancock"), ("vanleer", "ssprk2")):
        ok = _by(rows, limiter=lim, time_integration=ti, cfl=0.8)
        bad = _by(rows, limiter=lim, time_integration=ti, cfl=1.2)
        assert ok["status"] == "stable", ok
        assert bad["status"] in ("oscillating", "failed"), bad
        assert ok["tv_growth"] < 0.1


def test_explicit_sources_blow_up_when_stiff_exact_sources_stay_bounded(cfg):
    spec = st.spec_part(cfg, "sources")
    spec["scenes"] = [s for s in spec["scenes"]
                      if (s["d_mm"], s["cells_per_mm"]) in ((0.02, 2.0), (2.0, 2.0))]
    assert len(spec["scenes"]) == 2
    rows = st.source_stiffness(spec)
    stiff_exact = _by(rows, d_mm=0.02, sources="exact")
    stiff_explicit = _by(rows, d_mm=0.02, sources="explicit")
    assert stiff_exact["stiffness"] > 5.0                  # beyond forward Euler's limit of 2
    assert stiff_explicit["status"] == "failed"
    assert stiff_explicit["category"] == "non-physical state"
    assert stiff_exact["status"] == "stable" and np.isfinite(stiff_exact["u_max"])
    for method in ("exact", "explicit"):                  # mild: both fine and alike
        mild = _by(rows, d_mm=2.0, sources=method)
        assert mild["stiffness"] < 0.5 and mild["status"] == "stable"
        assert abs(mild["tv_excess"]) < spec["limits"]["tv_excess"]


def test_naive_jump_has_spurious_velocity_well_balanced_does_not(cfg):
    spec = st.spec_part(cfg, "interface")
    spec["rest"].update(eps=[0.4], cells=100, t_end_s=2e-3)
    spec["shock"] = [c for c in spec["shock"] if c["material"] == "N4"
                     and c["cells_per_mm"] == 1.0]
    rows = st.interface_study(spec)
    for case in ("rest", "shock"):
        wb = _by(rows, case=case, interface="wellbalanced")
        naive = _by(rows, case=case, interface="naive")
        assert wb["status"] == "stable" and wb["spurious_velocity"] < 1e-12
        assert naive["status"] == "failed" and naive["category"] == "spurious velocity"
        assert naive["spurious_velocity"] > 1e-3
    shock = _by(rows, case="shock", interface="naive")
    assert abs(shock["dC_R"]) > 1e-4 and _by(rows, case="shock",
                                              interface="wellbalanced")["dC_R"] == 0.0


def test_shock_scene_stays_positive_up_to_mach_3(cfg):
    spec = st.spec_part(cfg, "mach")
    spec["scenes"] = [s for s in spec["scenes"] if s["material"] == "N4"
                      and s["interface"] == "wellbalanced" and s["ms"] in (1.05, 3.0)]
    for s in spec["scenes"]:
        s["scene"]["numerics"]["cells_per_mm"] = 1.0
    rows = st.mach_study(spec)
    assert [r["status"] for r in rows] == ["stable", "stable"]
    assert rows[1]["u_max"] > rows[0]["u_max"] > 0


# ------------------------------------------------------------------ config and output
def test_production_config_spans_the_stable_and_the_unstable_ranges(cfg):
    st.check(cfg)
    s = st.settings(cfg)
    assert min(s["cfl"]["values"]) <= 0.2 and max(s["cfl"]["values"]) >= 1.2
    assert set(s["cfl"]["fluxes"]) == {"hllc", "hll", "rusanov"}
    assert set(s["cfl"]["reconstructions"]) == {"o1", "minmod", "vanleer", "mc", "superbee"}
    assert set(s["cfl"]["time_integrations"]) == {"hancock", "ssprk2"}
    assert min(s["mach"]["ms"]) <= 1.05 and max(s["mach"]["ms"]) >= 3.0
    assert len(st.spec_part(cfg, "cfl")["schemes"]) == 30
    with pytest.raises(ValueError, match="unknown stability part"):
        st.spec_part(cfg, "nonsense")


def test_combine_writes_table_and_map(cfg, tmp_path):
    spec = st.spec_part(cfg, "cfl")
    spec.update(cells=100, cfl=[0.5, 1.2], schemes=spec["schemes"][:2])
    parts = []
    for part in st.PARTS:
        path = tmp_path / f"{part}.csv"
        rows = st.cfl_map(spec) if part == "cfl" else []
        st._write_csv_rows(rows, path)
        parts.append(path)
    out = {"csv": tmp_path / "stability.csv", "png": tmp_path / "stability.png"}
    df = st.task("combine", {"parts": parts}, out, st.spec_combine(cfg, "note"))
    assert len(df) == 4 and list(pd.read_csv(out["csv"]).columns) == st.COLUMNS
    assert out["png"].stat().st_size > 0 and (tmp_path / "stability.pdf").exists()


# ------------------------------------------------------------------ long runs
def _g_trace(limiter):
    """G pressure of a weak shock travelling 0.75 m and back (about 19k steps), and p5 - p1."""
    run = simulate(Scene().with_overrides({
        "layer.material": "N2", "layer.depth_mm": 1.0, "geometry.column_mm": 750.0,
        "output.t_end_ms": 3.5, "numerics.cells_per_mm": 8.0, "numerics.limiter": limiter}))
    return run.pressure.sel(probe="G").values, run.attrs["p5"] - run.attrs["p1"]


def test_superbee_drifts_on_long_runs_mc_does_not():
    """Superbee passes the short Sod test but not a 19k-step run (README, work-precision):
    its G trace leaves van Leer's by about 1 % of p5 - p1 while MC stays 500x closer."""
    reference, scale = _g_trace("vanleer")
    departure = {lim: float(np.mean(np.abs(_g_trace(lim)[0] - reference))) / scale
                 for lim in ("superbee", "mc")}
    assert departure["superbee"] > 5e-3, departure
    assert departure["mc"] < 2e-4, departure
