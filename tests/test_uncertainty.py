"""Input uncertainty: the one-at-a-time set, the bands, the ranking, the drawing, claim M1."""

import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from shockbed import claims, runs
from shockbed.figures import fig12
from shockbed.figures.model_studies import add_bands
from shockbed.scene import Scene
from shockbed.simulate import simulate
from shockbed.studies import hierarchy
from shockbed.studies import uncertainty as u


@pytest.fixture(scope="module")
def cfg():
    config = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml")
                            .read_text())
    return runs.variant_config(config)


def test_one_at_a_time_set(cfg):
    perturbed = u.perturbations(cfg, "N4")
    names = [r[0] for r in perturbed]
    assert names[0] == "nominal" and perturbed[0][2] == {}
    by = {}
    for name, value, ov in perturbed[1:]:
        by.setdefault(name, []).append((value, ov))
        assert len({k.split(".")[0] for k in ov}) == 1      # one input at a time
    assert [v for v, _ in by["ergun_B"]] == [4.0]
    assert [round(v, 6) for v, _ in by["eps"]] == [0.39, 0.41]
    assert [round(v, 6) for v, _ in by["d_mm"]] == [0.40, 0.50]       # the assumed sieve width
    assert {round(v, 6) for n, v, _ in u.perturbations(cfg, "N1") if n == "d_mm"} == {3.32, 3.34}
    shift = dict(by["probes"][0][1])
    assert shift == {"probes.G_mm": 155.0, "probes.T1_mm": 93.0, "probes.T2_mm": 53.0,
                     "probes.T3_mm": 13.0}                             # T4 stays on the wall
    for _, _, ov in perturbed:                                        # every scene is valid
        Scene.from_dict(u.run_scene(cfg, "N4", 138, ov))


def _table():
    rows = []
    for inp, value, cr, slope in (("nominal", math.nan, 0.80, 1.0e8), ("ergun_B", 4.0, 0.86, 0.7e8),
                                  ("eps", 0.39, 0.79, 0.95e8), ("eps", 0.41, 0.81, 1.06e8),
                                  ("p1", 0.99e5, 0.80, 1.01e8), ("p1", 1.02e5, 0.80, 0.98e8)):
        rows.append({"material": "N4", "depth_mm": 37.0, "input": inp, "value": value,
                     "C_R": cr, "C_E": 1.0, "slope": slope, "origin": 1e-4})
    return pd.DataFrame(rows)


def test_bands_combine_the_deltas_by_root_sum_square():
    b = u.bands(_table()).iloc[0]
    assert b["upper_C_R"] == pytest.approx(math.hypot(0.06, 0.01))
    assert b["lower_C_R"] == pytest.approx(-0.01)
    assert b["upper_slope"] == pytest.approx(math.hypot(0.06, 0.01))
    assert b["lower_slope"] == pytest.approx(-math.sqrt(0.3 ** 2 + 0.05 ** 2 + 0.02 ** 2))
    assert b["lower_C_E"] == 0.0 and b["upper_C_E"] == 0.0


def test_sensitivity_ranks_the_inputs():
    s = u.sensitivity_table(_table())
    top = s[s["rank"] == 1].set_index("metric")
    assert top.loc["slope", "input"] == "ergun_B"
    assert top.loc["slope", "delta_at_max"] == pytest.approx(-0.3)
    assert top.loc["C_R", "input"] == "ergun_B"
    second = s[(s["metric"] == "slope") & (s["rank"] == 2)].iloc[0]
    assert second["input"] == "eps" and second["max_abs_delta"] == pytest.approx(0.06)
    # the rank follows the typical case, not one outlier: a second case where p1 jumps
    t = _table()
    t2 = t.assign(depth_mm=84.0)
    t2.loc[t2["input"] == "p1", "slope"] = [3e8, 1e8]        # a detection jump at one case
    t3 = t.assign(depth_mm=138.0)
    s = u.sensitivity_table(pd.concat([t, t2, t3]))
    top = s[s["rank"] == 1].set_index("metric")
    assert top.loc["slope", "input"] == "ergun_B"
    p1 = s[(s["metric"] == "slope") & (s["input"] == "p1")].iloc[0]
    assert p1["max_abs_delta"] == pytest.approx(2.0) and p1["at_depth_mm"] == 84.0


def test_bands_are_drawn_on_figures_9_to_13():
    runs = pd.DataFrame({"material": ["N4"] * 3, "depth_mm": [22.0, 37.0, 84.0],
                         "origin_s": [1e-4, 3e-4, 1e-3], "duration_s": [5e-4, 1e-3, 2e-3],
                         "slope_Pa_s": [4e8, 1.7e8, 5e7], "linear_found": [True] * 3})
    bands = u.bands(_table())
    fig = fig12(runs)
    assert add_bands(fig, 12, bands=bands, metrics_table=runs) == 2       # origin and rate at 37 mm
    gids = {c.get_gid() for ax in fig.axes for c in ax.collections}
    assert {"band|N4|slope|37", "band|N4|origin|37"} <= gids
    bars = next(c for ax in fig.axes for c in ax.collections if c.get_gid() == "band|N4|slope|37")
    seg = bars.get_segments()[0]
    rate = 1.7e8 / 1e5 / 1e3
    assert seg[1][1] - rate == pytest.approx(rate * bands.iloc[0]["upper_slope"])


def test_sensitivities_of_the_coarse_uncertainty_grid():
    """The bands come from 1 cell/mm: the B = 4.0 change of the T4 slope and of C_R for N4
    at 37 mm there agrees with 2 cells/mm within 20 %."""
    out = {}
    for cpm in (1.0, 2.0):
        base = Scene().with_overrides({"layer.material": "N4", "layer.depth_mm": 37.0,
                                       "numerics.cells_per_mm": cpm, "output.t_end_ms": 2.0})
        a = hierarchy.scalar_observables(simulate(base))
        b = hierarchy.scalar_observables(simulate(base.with_overrides({"model.ergun_B": 4.0})))
        out[cpm] = (b["slope"] / a["slope"] - 1.0, b["C_R"] - a["C_R"])
    for k in range(2):
        assert abs(out[1.0][k] / out[2.0][k] - 1.0) < 0.2, out


def test_claim_M1_reports_the_actual_changes():
    base = {"study": "production", "level": "full", "material": "N2", "depth_mm": 37.0,
            "eps": 0.46, "f_mm2": 5e-3, "C_R": 0.7981, "C_E": 0.9997, "slope_Pa_s": 8.15e7}
    pert = {**base, "study": "porosity", "eps": 0.506, "f_mm2": 7.95e-3, "C_R": 0.7699,
            "C_E": 1.0001, "slope_Pa_s": 9.52e7}
    row = claims.check_M1(pd.DataFrame([base, pert]))
    assert row["outcome"] == claims.NOT_REPRODUCED
    assert "|dslope/slope| 16.8%" in row["simulated"]
    assert "dC_R -0.028" in row["simulated"] and "0.460 -> 0.506 (+10.0%" in row["simulated"]
    small = {**pert, "slope_Pa_s": 8.3e7, "C_R": 0.79}
    assert claims.check_M1(pd.DataFrame([base, small]))["outcome"] == claims.REPRODUCED
    # a baseline from a cheaper model level is not a baseline for the full-model porosity runs
    other = {**base, "level": "filtration"}
    assert claims.check_M1(pd.DataFrame([other, pert]))["outcome"] == claims.MISSING
