"""Whole scenes: timing of the waves, reference levels, probes, output files, failures."""

import json

import numpy as np
import pytest
import xarray as xr

from shockbed import gas
from shockbed.io import DatasetReadError, read_dataset, write_dataset
from shockbed.scene import Scene
from shockbed.simulate import simulate
from shockbed.models import SimulationError

COARSE = {"numerics.cells_per_mm": 2.0, "output.t_end_ms": 1.5}


@pytest.fixture(scope="module")
def n2_run():
    return simulate(Scene().with_overrides({**COARSE, "layer.material": "N2", "layer.depth_mm": 84.0}))


def test_incident_shock_reaches_g_on_time_at_p2(n2_run):
    ds = n2_run
    g = ds.pressure.sel(probe="G")
    w = 1.3 * float(gas.sound_speed(293.0))
    t_expected = -(ds.x_probe.sel(probe="G").item() - 0.084) / w
    t_cross = ds.time.values[np.argmax(g.values > 0.5 * (ds.p1 + ds.p2))]
    assert abs(t_cross - t_expected) < 6e-6          # within the smearing of a coarse shock
    plateau = g.where((ds.time > t_expected + 2e-5) & (ds.time < -2e-5), drop=True)
    assert np.allclose(plateau, ds.p2, rtol=2e-3)
    # ahead of the shock nothing moves; behind the layer surface the wall sees p1 at first
    assert np.allclose(ds.pressure.sel(probe="T4").where(ds.time < 0, drop=True), ds.p1, rtol=1e-12)


def test_reflected_pressure_lies_between_p2_and_p5(n2_run):
    # the reflected shock passes G (76 mm above the surface) at about 0.24 ms
    g = n2_run.pressure.sel(probe="G").where(n2_run.time > 4e-4, drop=True)
    assert float(g.min()) > n2_run.p2 and float(g.max()) < 1.01 * n2_run.p5


def test_dataset_schema_units_and_provenance(n2_run):
    ds = n2_run
    assert list(ds.probe.values) == ["G", "T2", "T3", "T4"]    # T1 (98 mm) lies above an 84 mm layer
    assert ds.attrs["probes_not_covered"] == "T1"
    assert ds.pressure.dims == ("probe", "time")
    for name in ds.variables:
        assert "long_name" in ds[name].attrs, name
        if name != "probe":
            assert "units" in ds[name].attrs, name
    assert ds.attrs["featureType"] == "timeSeries" and ds.attrs["Conventions"].startswith("CF")
    scene = json.loads(ds.attrs["scene"])
    assert scene["layer"]["material"] == "N2" and scene["numerics"]["flux"] == "hllc"
    assert ds.attrs["steps"] > 0 and ds.attrs["cells"] > 0 and ds.attrs["shockbed_version"]
    # a uniform 2 us grid with t = 0 on it
    dt = np.diff(ds.time.values)
    assert np.allclose(dt, 2e-6, rtol=1e-9, atol=0) and np.min(np.abs(ds.time.values)) < 1e-12


def test_netcdf_round_trip_and_atomic_write(n2_run, tmp_path):
    path = write_dataset(n2_run, tmp_path / "run.nc")
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]
    back = xr.open_dataset(path, decode_timedelta=False)
    assert back.time.dtype == np.float64 and back.pressure.attrs["units"] == "Pa"
    np.testing.assert_array_equal(back.pressure.values, n2_run.pressure.values)
    back.close()
    assert read_dataset(path).attrs["material"] == "N2"


def test_an_unreadable_run_file_is_one_clear_error(n2_run, tmp_path):
    good = write_dataset(n2_run, tmp_path / "good.nc")
    bad = tmp_path / "bad.nc"
    bad.write_bytes(good.read_bytes()[:1000])          # a run file cut short
    with pytest.raises(DatasetReadError) as err:
        read_dataset(bad)
    message = str(err.value)
    assert message.startswith(f"{bad}: cannot be read") and "delete it and rerun" in message
    assert "\n" not in message
    with pytest.raises(FileNotFoundError, match="no such run file"):
        read_dataset(tmp_path / "missing.nc")


def test_failed_write_leaves_no_file(n2_run, tmp_path, monkeypatch):
    def broken(self, *args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    with pytest.raises(OSError):
        write_dataset(n2_run, tmp_path / "run.nc")
    assert list(tmp_path.iterdir()) == []


def test_traces_are_interpolated_between_steps():
    """Samples every 0.5 us are finer than the step (~1.5 us at 1 cell/mm): a linear
    interpolation between steps, not a staircase of repeated values."""
    ds = simulate(Scene().with_overrides({"numerics.cells_per_mm": 1.0, "output.t_end_ms": 0.2,
                                          "output.sample_us": 0.5, "layer.depth_mm": 37.0}))
    g = ds.pressure.sel(probe="G").values
    repeats = np.mean(np.diff(g) == 0.0)
    assert repeats < 0.05


@pytest.mark.parametrize("material,depth", [("N1", 22.0), ("N4", 138.0)])
def test_far_boundary_does_not_reach_the_probes_in_time(material, depth):
    """The default gas column is long enough that the (transmissive) far boundary's
    spurious reflection of the outgoing shock reaches neither G nor T4 within 6 ms
    (a shallow layer is the worst case for G, a permeable one for T4)."""
    base = Scene().with_overrides({"numerics.cells_per_mm": 1.0, "layer.material": material,
                                   "layer.depth_mm": depth, "model.heat_exchange": "none"})
    short = simulate(base)
    long = simulate(base.with_overrides({"geometry.column_mm": 3000.0}))
    diff = np.abs(short.pressure - long.pressure) / short.p5
    assert float(diff.sel(probe="T4").max()) < 1e-3
    assert float(diff.sel(probe="G").max()) < 1e-3


def test_field_output_on_a_coarse_grid():
    ds = simulate(Scene().with_overrides({"numerics.cells_per_mm": 1.0, "output.t_end_ms": 0.5,
                                          "output.field": True, "output.field_dx_mm": 4.0,
                                          "output.field_dt_us": 50.0}))
    field = ds.pressure_field
    assert field.dims == ("time_field", "x")
    assert np.allclose(np.diff(ds.x.values), 4e-3)
    # at t = 0 the incident shock is at the surface: p2 above it, p1 inside the layer
    first = field.sel(time_field=0.0, method="nearest")
    assert float(first.sel(x=0.2, method="nearest")) == pytest.approx(ds.p2, rel=1e-3)
    assert float(first.sel(x=0.01, method="nearest")) == pytest.approx(ds.p1, rel=1e-6)


def test_unphysical_state_stops_with_time_cell_and_state():
    scene = Scene().with_overrides({"numerics.cells_per_mm": 0.1, "numerics.sources": "explicit",
                                    "layer.material": "N4", "layer.depth_mm": 84.0})
    with pytest.raises(SimulationError, match=r"t = .* s .*cell \d+ \(x = .* m, layer\): rho = .* u = .* p = "):
        simulate(scene)


@pytest.mark.parametrize("time_integration,cfl", [("hancock", 0.8), ("ssprk2", 0.5)])
def test_skipping_the_undisturbed_far_region_is_exact(time_integration, cfl):
    """Cells still holding the far state are left out of the update: bit-for-bit the same."""
    from shockbed.models.euler import domain
    from shockbed.models import euler
    scene = Scene().with_overrides({"numerics.cells_per_mm": 1.0, "layer.depth_mm": 37.0,
                                    "numerics.time_integration": time_integration,
                                    "numerics.cfl": cfl, "output.t_end_ms": 3.0})
    dx, n, n_layer, shock = domain(scene)
    s1, s2 = gas.GasState(1.0e5, 293.0), gas.normal_shock(1.3)
    post = np.arange(n) >= shock
    args = (np.where(post, s2.rho, s1.rho), np.where(post, -s2.u, 0.0), np.where(post, s2.p, s1.p),
            dx, 3.0e-3)
    kw = dict(porous=euler.Porous(n_layer, 0.4, 0.45e-3, 2e6), numerics=scene.numerics)
    fast = euler.run(*args, **kw)
    full = euler.run(*args, skip_uniform=False, **kw)
    assert fast.steps == full.steps
    for a, b in zip(fast.conserved, full.conserved):
        np.testing.assert_array_equal(a, b)
