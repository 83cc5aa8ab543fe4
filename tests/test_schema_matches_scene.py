"""The config schema repeats the scene's choices (so a bad config fails before any job):
the two lists must be the same, or one of them has drifted."""

import re
from pathlib import Path

import pytest
import yaml

from shockbed.scene import Scene

SCHEMA = Path(__file__).resolve().parents[1] / "workflow" / "schemas" / "config.schema.yaml"


def _scene_enums():
    scene = yaml.safe_load(SCHEMA.read_text())["$defs"]["scene"]["properties"]
    for section, spec in scene.items():
        for name, field in (spec.get("properties") or {}).items():
            if "enum" in field:
                yield f"{section}.{name}", field["enum"]


ENUMS = list(_scene_enums())


def test_the_schema_lists_choices_at_all():
    assert {"numerics.flux", "numerics.limiter", "model.drag"} <= {k for k, _ in ENUMS}


@pytest.mark.parametrize("key,choices", ENUMS, ids=[k for k, _ in ENUMS])
def test_schema_choices_equal_the_scene_choices(key, choices):
    base = Scene().with_overrides({"numerics.cfl": 0.5})   # stable for every scheme
    for value in choices:
        base.with_overrides({key: value})             # every schema choice is a valid scene
    with pytest.raises(ValueError) as refused:
        base.with_overrides({key: "not-a-choice"})
    listed = re.search(r"choose one of \[(.*)\]", str(refused.value))
    if listed:                                        # and the scene accepts no other
        scene_choices = {s.strip().strip("'") for s in listed.group(1).split(",")}
        assert scene_choices == {str(c) for c in choices}


def test_the_schema_names_every_scene_field():
    """A field added to the scene but not to the schema would be refused in a config."""
    scene = yaml.safe_load(SCHEMA.read_text())["$defs"]["scene"]["properties"]
    for section, values in Scene().to_dict().items():
        # the layer's material and depth are set per run; only its materials file is config
        if isinstance(values, dict) and section not in ("probes", "layer"):
            listed = set((scene[section].get("properties") or {}))
            # the unstable-CFL switch is the stability study's own, never a config default
            wanted = set(values) - {"allow_unstable_cfl"}
            assert wanted <= listed, (section, sorted(wanted - listed))
