"""The full shock tube: the ideal shock-tube relation, the tube scene, the end of the test time."""

import math

import numpy as np
import pandas as pd
import pytest

from shockbed import gas
from shockbed.scene import Scene
from shockbed.simulate import simulate
from shockbed.studies import shock_tube as st


def test_ideal_shock_tube_relation():
    # textbook value, air into air at one temperature: Ms = 2 needs p4/p1 = 33.7
    assert gas.diaphragm_pressure_ratio(2.0) == pytest.approx(4.5 * 0.75 ** -7, rel=1e-12)
    assert gas.diaphragm_pressure_ratio(2.0) == pytest.approx(33.7, abs=0.05)
    assert gas.diaphragm_pressure_ratio(1.3) == pytest.approx(3.452, abs=5e-4)
    for ms in (1.05, 1.3, 2.5):
        assert gas.shock_mach_from_ratio(gas.diaphragm_pressure_ratio(ms)) == pytest.approx(ms)
    # the paper's 0.55 MPa driver would give Ms = 1.43 ideally: 1.3 came through losses
    assert gas.shock_mach_from_ratio(5.5) == pytest.approx(1.43, abs=0.005)
    # a hotter driver (faster sound) needs less pressure
    assert gas.diaphragm_pressure_ratio(1.3, 293.0, 400.0) < gas.diaphragm_pressure_ratio(1.3)
    with pytest.raises(ValueError):
        gas.diaphragm_pressure_ratio(1.0)


@pytest.fixture(scope="module")
def tube_pair():
    base = Scene().with_overrides({"layer.material": "N2", "layer.depth_mm": 37.0,
                                   "numerics.cells_per_mm": 1.0, "output.t_end_ms": 5.0})
    return simulate(base), simulate(base.with_overrides({"geometry.tube": "shock_tube"}))


def test_the_tube_forms_the_incident_shock_of_the_ideal_relation(tube_pair):
    short, tube = tube_pair
    assert tube.attrs["diaphragm_ratio"] == pytest.approx(gas.diaphragm_pressure_ratio(1.3))
    assert tube.attrs["cells"] == 2300 and tube.attrs["tube"] == "shock_tube"
    t = tube.time.values
    g = tube.pressure.sel(probe="G").values
    plateau = g[(t > -0.15e-3) & (t < -0.02e-3)]
    assert np.allclose(plateau, tube.p2, rtol=3e-3)
    # the shock reaches G when the ideal shock of the same Ms would (one time grid for both)
    cross = lambda ds: ds.time.values[np.argmax(ds.pressure.sel(probe="G").values
                                                > 0.5 * (ds.p1 + ds.p2))]
    assert abs(cross(tube) - cross(short)) < 2.1e-5


def test_the_tube_parts_from_the_short_scene_when_the_wave_diagram_says(tube_pair):
    short, tube = tube_pair
    t = short.time.values
    spec = {"threshold": 0.005, "sustain_us": 50.0}
    dep_g = st.departure(t, short.pressure.sel(probe="G"), tube.pressure.sel(probe="G"),
                         spec["threshold"], spec["sustain_us"] * 1e-6, start=0.5e-3)
    ideal = st.ideal_end_of_test_time(1.3, 0.037, 0.160)
    assert 3.2e-3 < ideal < 3.5e-3
    assert dep_g == pytest.approx(ideal, abs=1.5e-4)
    # before it, the two agree to the threshold at G and at T4
    before = (t > 0.5e-3) & (t < dep_g - 1e-4)
    for probe in ("G", "T4"):
        rel = np.abs(tube.pressure.sel(probe=probe).values / short.pressure.sel(probe=probe).values - 1)
        assert rel[before].max() < 0.005


def test_departure_ignores_a_one_sample_spike():
    t = np.arange(0, 1e-3, 2e-6)
    a = np.full(t.size, 3e5)
    b = a.copy()
    b[100] *= 1.1                       # a shock one sample early
    b[t >= 0.6e-3] *= 1.02              # the real departure
    assert st.departure(t, a, b, 0.005, 50e-6) == pytest.approx(0.6e-3, abs=2.1e-6)
    assert math.isnan(st.departure(t, a, a, 0.005, 50e-6))


def test_claim_windows():
    table = pd.DataFrame({"material": ["N2", "N4"], "depth_mm": [37.0, 138.0],
                          "t_R_s": [0.4e-3, 0.07e-3], "departure_G_s": [3.36e-3, 3.33e-3],
                          "departure_T3_s": [3.7e-3, 5.1e-3], "departure_T4_s": [3.76e-3, 5.2e-3]})
    w = st.claim_windows(table).set_index(["claim", "probe"])
    assert not w.loc[("R2", "G"), "short_enough"]
    assert w.loc[("R2", "G"), "test_time_s"] == pytest.approx(2.96e-3)
    assert w.loc[("R3", "G"), "short_enough"] and w.loc[("R3", "G"), "test_time_s"] == 3e-3
    assert w.loc[("S2", "T4"), "short_enough"]
    # no case at a claim's depth: no row (its 3 ms window stands)
    assert "R3" not in set(st.claim_windows(table.iloc[:1])["claim"])


@pytest.mark.parametrize("overrides, key", [
    ({"geometry.tube": "shock_tube", "geometry.channel_mm": 150.0}, "channel"),
    ({"geometry.tube": "tube"}, "geometry.tube"),
    ({"geometry.diaphragm_ratio": 0.5}, "diaphragm_ratio"),
])
def test_bad_tube_scenes_are_refused(overrides, key):
    with pytest.raises(ValueError, match=key):
        Scene().with_overrides(overrides)
