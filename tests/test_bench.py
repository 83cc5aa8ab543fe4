"""The bench's production cases run the figures' deformable level, read from the config."""

from pathlib import Path

import yaml

from shockbed import bench
from shockbed.scene import Scene

ROOT = Path(__file__).resolve().parents[1]


def test_the_production_cases_are_the_configs_deformable_level():
    with open(ROOT / "config" / "config.yaml") as fh:
        level = yaml.safe_load(fh)["model_studies"]["beyond"]["deformable"]
    options = bench.production_options()
    assert {**options, "model.skeleton": "deformable"} == level
    scene = Scene().with_overrides(bench.DEFORMABLE_SCENE).with_overrides(
        {"model.skeleton": "deformable", **options, "model.skeleton_law": "plastic"})
    assert (scene.numerics.grain_flux, scene.model.skeleton_law) == ("continuous", "plastic")
    assert {"deformable_production", "deformable_production_plastic"} <= set(bench.CASES)
