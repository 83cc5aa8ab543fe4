"""The model levels share one interface, and each reads only the scene fields it declares."""

import dataclasses

import numpy as np
import pytest

from shockbed import scene as scene_module
from shockbed.models import ProbeRun
from shockbed.scene import Scene
from shockbed.simulate import LEVELS, simulate

SMALL = {"numerics.cells_per_mm": 1.0, "layer.depth_mm": 37.0, "output.t_end_ms": 1.0}


def _scene_fields():
    """Every SECTION and SECTION.FIELD of a scene, and ``ms``."""
    out = set()
    for f in dataclasses.fields(Scene):
        value = getattr(Scene(), f.name)
        out.add(f.name)
        if dataclasses.is_dataclass(value):
            out |= {f"{f.name}.{g.name}" for g in dataclasses.fields(value)}
    return out


def _reads(level, key):
    """Whether ``key`` (SECTION.FIELD) is among the fields a level declares it reads."""
    return key in level.READS or key.split(".")[0] in level.READS


def test_every_model_equation_has_a_level_with_the_entry_points():
    assert set(LEVELS) == set(scene_module.EQUATIONS)
    fields = _scene_fields()
    for name, level in LEVELS.items():
        assert level.LEVEL == name
        assert callable(level.build) and callable(level.solve)
        assert set(level.READS) <= fields, set(level.READS) - fields


@pytest.mark.parametrize("equations,unread,read", [
    # fields the filtration level does not read leave it unchanged; its own time step does not
    ("filtration", {"numerics.flux": "hll", "numerics.limiter": "mc", "numerics.cfl": 0.4,
                    "geometry.column_mm": 900.0, "output.field_dt_us": 20.0},
     {"numerics.filtration_dt_us": 10.0}),
    # the Euler level ignores the filtration time step; the limiter it reads changes the run
    ("euler", {"numerics.filtration_dt_us": 50.0}, {"numerics.limiter": "minmod"}),
])
def test_a_level_reads_what_it_declares(equations, unread, read):
    level = LEVELS[equations]
    base = Scene().with_overrides({**SMALL, "model.equations": equations})
    for key in unread:
        assert not _reads(level, key), key
    for key in read:
        assert _reads(level, key), key
    ref = level.solve(level.build(base))
    assert isinstance(ref, ProbeRun) and ref.samples.shape == (len(ref.names), 3, ref.time.size)
    same = level.solve(level.build(base.with_overrides(unread)))
    assert np.array_equal(same.samples, ref.samples) and np.array_equal(same.time, ref.time)
    other = level.solve(level.build(base.with_overrides(read)))
    assert not np.array_equal(other.samples, ref.samples)


def test_levels_share_the_sample_grid_and_the_probes():
    euler = simulate(Scene().with_overrides(SMALL))
    filtration = simulate(Scene().with_overrides({**SMALL, "model.equations": "filtration"}))
    assert list(euler.probe.values) == list(filtration.probe.values)
    assert np.array_equal(euler.time.values, filtration.time.values)
    assert np.array_equal(euler.x_probe.values, filtration.x_probe.values)
    assert set(euler.attrs) - set(filtration.attrs) == set()
