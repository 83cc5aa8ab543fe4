"""The T4 linear section on real runs: stable in depth, grid and tolerance.

Synthetic traces (tests/test_metrics.py) show that the metric finds what it is meant
to; these tests show that what it finds behaves like a measurement on the model's own
traces. Cost: 55 runs at the study grid (2 cells/mm, ~1 min here) shared by the depth
and tolerance tests, and 3 scenes at 2, 4 and 8 cells/mm up to 1.5 ms (~25 s).
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from shockbed import metrics, runs
from shockbed.scene import Scene
from shockbed.simulate import simulate

MATERIALS = ("N1", "N2", "N3", "N4", "N5")

# The 55 runs of study_grid_runs are a session fixture of each pytest-xdist worker: the
# module's tests go to one worker together, so that they are computed once, not twice.
pytestmark = pytest.mark.xdist_group("linear_section_runs")


@pytest.fixture(scope="session")
def cfg():
    config = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "config.yaml")
                            .read_text())
    return runs.variant_config(config)


def _run(cfg, material, depth_mm, overrides):
    return simulate(Scene.from_dict(runs.scene_for(cfg, material, depth_mm, overrides)))


@pytest.fixture(scope="session")
def study_grid_runs(cfg):
    """Every material at every production depth, on the model studies' grid."""
    grid = {"numerics.cells_per_mm": float(cfg["model_studies"]["cells_per_mm"])}
    return {(m, float(d)): _run(cfg, m, d, grid)
            for m in MATERIALS for d in cfg["depths_mm"]}


@pytest.fixture(scope="session")
def sections(study_grid_runs):
    return {key: metrics.linear_section(ds) for key, ds in study_grid_runs.items()}


@pytest.mark.parametrize("material", MATERIALS)
def test_slope_falls_and_origin_never_moves_earlier_with_depth(material, cfg, sections):
    depths = sorted(float(d) for d in cfg["depths_mm"])
    found = [(d, sections[(material, d)]) for d in depths if sections[(material, d)]["found"]]
    assert len(found) >= 6, f"{material}: a section at {[d for d, _ in found]} mm only"
    # once found, found at every deeper layer: the section does not come and go
    assert [d for d, _ in found] == depths[-len(found):]
    slope = np.array([r["slope_Pa_s"] for _, r in found])
    origin = np.array([r["origin_s"] for _, r in found])
    assert np.all(np.diff(slope) < 0), (material, slope)
    assert np.all(np.diff(origin) >= 0), (material, origin)


def test_shallow_layers_of_high_permeability_give_no_section(sections):
    # N1, N2 at 10 mm: the end-wall trace is the reflected-shock jump and its ringing
    for material in ("N1", "N2"):
        r = sections[(material, 10.0)]
        assert not r["found"] and np.isnan(r["slope_Pa_s"])


@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_halving_or_doubling_the_tolerance_moves_the_slope_less_than_5_percent(
        factor, study_grid_runs, sections):
    compared = 0
    for key, ds in study_grid_runs.items():
        base = sections[key]
        other = metrics.linear_section(ds, tol=0.02 * factor)
        if base["found"] and other["found"]:
            compared += 1
            assert abs(other["slope_Pa_s"] / base["slope_Pa_s"] - 1.0) < 0.05, key
    assert compared >= 30


def test_halving_the_rate_window_moves_the_slope_less_than_5_percent(study_grid_runs,
                                                                     sections):
    # doubling it (0.2 ms) is not asked: it moves N1 at 50 mm by 6.5 %, whose section
    # (0.17 ms, right behind the jump) is shorter than such a window
    compared = 0
    for key, ds in study_grid_runs.items():
        base = sections[key]
        other = metrics.linear_section(ds, rate_window=0.5e-4)
        if base["found"] and other["found"]:
            compared += 1
            assert abs(other["slope_Pa_s"] / base["slope_Pa_s"] - 1.0) < 0.05, key
    assert compared >= 30


# a high-, a middle- and a low-permeability layer, each where the section ends before
# 1 ms (the runs stop at 1.5 ms to save time)
GRID_CASES = (("N1", 84.0), ("N2", 65.0), ("N4", 37.0))


@pytest.mark.parametrize("material,depth_mm", GRID_CASES)
def test_grid_2_4_8_cells_per_mm_agree(material, depth_mm, cfg):
    out = {}
    for cpm in (2.0, 4.0, 8.0):
        ds = _run(cfg, material, depth_mm, {"numerics.cells_per_mm": cpm,
                                            "output.t_end_ms": 1.5})
        out[cpm] = metrics.linear_section(ds)
        assert out[cpm]["found"], (material, depth_mm, cpm)
    ref = out[8.0]
    for cpm in (2.0, 4.0):
        assert abs(out[cpm]["slope_Pa_s"] / ref["slope_Pa_s"] - 1.0) < 0.03, cpm
        assert abs(out[cpm]["origin_s"] - ref["origin_s"]) < 5e-5, cpm
