"""Scene validation: every field refuses a bad value with a message that names it."""

import pytest

from shockbed.scene import Scene

BAD_VALUES = [
    ("ms", 0.9, "ms"),
    ("ms", 1.0, "ms"),
    ("layer.material", "N9", "layer.material"),
    ("layer.depth_mm", 0.0, "layer.depth_mm"),
    ("layer.depth_mm", -5.0, "layer.depth_mm"),
    ("layer.depth_mm", 500.0, "layer.depth_mm"),
    ("layer.d_mm", 0.0, "layer.d_mm"),
    ("layer.eps", 1.0, "layer.eps"),
    ("layer.eps", 0.0, "layer.eps"),
    ("layer.solid_cp", -1.0, "layer.solid_cp"),
    ("ambient.p1", 0.0, "ambient.p1"),
    ("ambient.T1", 10.0, "ambient.T1"),
    ("probes.G_mm", -1.0, "probes.G_mm"),
    ("probes.G_mm", 50.0, "probes.G_mm"),      # inside the 84 mm layer
    ("probes.T4_mm", 100.0, "probes.T4_mm"),   # deeper than the layer allows
    ("probes.T1_mm", float("nan"), "probes.T1_mm"),
    ("model.drag", "stokes", "model.drag"),
    ("model.heat_exchange", "ranz", "model.heat_exchange"),
    ("model.energy_source", "both", "model.energy_source"),
    ("model.ergun_A", -1.0, "model.ergun_A"),
    ("model.ergun_B", -0.5, "model.ergun_B"),
    ("numerics.cells_per_mm", 0.0, "numerics.cells_per_mm"),
    ("numerics.cfl", 1.2, "numerics.cfl"),
    ("numerics.cfl", 0.0, "numerics.cfl"),
    ("numerics.flux", "roe", "numerics.flux"),
    ("numerics.order", 3, "numerics.order"),
    ("numerics.limiter", "koren", "numerics.limiter"),
    ("numerics.interface", "smooth", "numerics.interface"),
    ("numerics.sources", "implicit", "numerics.sources"),
    ("numerics.time_integration", "rk4", "numerics.time_integration"),
    ("numerics.allow_unstable_cfl", "perhaps", "numerics.allow_unstable_cfl"),
    ("output.t_end_ms", 0.0, "output.t_end_ms"),
    ("output.sample_us", 0.0, "output.sample_us"),
    ("output.field", "maybe", "output.field"),
    ("output.field_dt_us", 0.0, "output.field_dt_us"),
    ("output.field_dx_mm", 0.0, "output.field_dx_mm"),
    ("geometry.column_mm", 1.0, "geometry.column_mm"),
    ("geometry.shock_offset_mm", -1.0, "geometry.shock_offset_mm"),
    ("model.skeleton", "elastic", "model.skeleton"),
    ("model.skeleton_wave_speed", 0.0, "model.skeleton_wave_speed"),
    ("model.skeleton_wave_speed", -200.0, "model.skeleton_wave_speed"),
    ("model.skeleton_wave_speed", 2.0e6, "model.skeleton_wave_speed"),
    ("model.skeleton_wave_speed", float("inf"), "model.skeleton_wave_speed"),
]


@pytest.mark.parametrize("key,value,name", BAD_VALUES)
def test_bad_value_is_refused_with_its_name(key, value, name):
    with pytest.raises(ValueError, match=name.replace(".", r"\.")):
        Scene().with_overrides({key: value})


def test_cfl_message_states_the_stable_limit_of_the_scheme():
    with pytest.raises(ValueError, match=r"stable limit of hancock at order 2: allowed \(0, 1\.0\]"):
        Scene().with_overrides({"numerics.cfl": 1.2})
    with pytest.raises(ValueError, match=r"stable limit of ssprk2 at order 2: allowed \(0, 0\.5\]"):
        Scene().with_overrides({"numerics.time_integration": "ssprk2", "numerics.cfl": 0.8})
    # a stability study may step over the limit on purpose, never by accident
    scene = Scene().with_overrides({"numerics.cfl": 1.2, "numerics.allow_unstable_cfl": True})
    assert scene.numerics.cfl == 1.2


def test_unknown_keys_list_the_valid_ones():
    with pytest.raises(ValueError, match="valid fields of 'model'.*ergun_B"):
        Scene().with_overrides({"model.dragg": "none"})
    with pytest.raises(ValueError, match="unknown key"):
        Scene().with_overrides({"solver.cfl": 0.5})
    with pytest.raises(ValueError, match="unknown key"):
        Scene.from_dict({"numerics": {"cfll": 0.5}})


def test_wave_speed_message_states_the_range():
    with pytest.raises(ValueError, match=r"model\.skeleton_wave_speed = 0\.5 is out of range; "
                                         r"allowed \[1\.0, 1000000\.0\] m/s"):
        Scene().with_overrides({"model.skeleton": "deformable", "model.skeleton_wave_speed": "0.5"})


@pytest.mark.parametrize("key,value", [
    ("model.equations", "filtration"), ("model.energy_source", "paper"),
    ("numerics.sources", "explicit"), ("numerics.time_integration", "ssprk2"),
    ("numerics.interface", "naive"), ("layer.eps", 0.3)])
def test_options_the_deformable_skeleton_does_not_implement_are_refused(key, value):
    overrides = {key: value, "numerics.cfl": 0.5}
    Scene().with_overrides(overrides)                     # valid for the rigid layer
    shown = f"'{value}'" if isinstance(value, str) else f"{value:g}"
    with pytest.raises(ValueError, match=rf"{key.replace('.', '[.]')} = {shown}.*"
                                         r"model\.skeleton = 'deformable'"):
        Scene().with_overrides({**overrides, "model.skeleton": "deformable"})


def test_the_grain_flux_is_a_choice_for_both_skeleton_laws():
    assert Scene().numerics.grain_flux == "lax_friedrichs"
    with pytest.raises(ValueError, match=r"numerics\.grain_flux = 'lf' is not valid; "
                                         r"choose one of \['continuous', 'lax_friedrichs'\]"):
        Scene().with_overrides({"numerics.grain_flux": "lf"})
    base = {"model.skeleton": "deformable", "numerics.grain_flux": "continuous"}
    assert Scene().with_overrides(base).numerics.grain_flux == "continuous"
    plastic = Scene().with_overrides({**base, "model.skeleton_law": "plastic"})
    assert (plastic.numerics.grain_flux, plastic.model.skeleton_law) == ("continuous", "plastic")


def test_the_skeleton_selects_the_level():
    assert Scene().model.level == "euler"
    assert Scene().with_overrides({"model.equations": "filtration"}).model.level == "filtration"
    deformable = Scene().with_overrides({"model.skeleton": "deformable",
                                         "model.skeleton_wave_speed": "400"})
    assert deformable.model.level == "deformable" and deformable.model.skeleton_wave_speed == 400.0
    assert Scene.from_dict(deformable.to_dict()) == deformable


def test_to_dict_is_dataclasses_asdict_with_the_probes_as_a_mapping():
    """The hand-written copy (the Snakefile's start-up) gives asdict's dict, key order and
    value types included, and copies a mutable value instead of sharing it."""
    import dataclasses

    from shockbed.scene import _copied

    for scene in (Scene(), Scene().with_overrides({"model.skeleton": "deformable",
                                                  "geometry.layer_offset_mm": 10.0,
                                                  "probes.P1_mm": 40.0, "layer.d_mm": None})):
        expected = dataclasses.asdict(scene)
        expected["probes"] = scene.probes.to_dict()
        got = scene.to_dict()
        assert repr(got) == repr(expected)
    value = [1.0, 2.0]
    assert _copied(value) == value and _copied(value) is not value


def test_no_overrides_is_the_scene_itself():
    scene = Scene().with_overrides({"layer.material": "N4"})
    assert scene.with_overrides({}) is scene


def test_shock_must_start_inside_the_domain():
    with pytest.raises(ValueError, match="geometry.column_mm"):
        Scene().with_overrides({"geometry.column_mm": 50.0})


def test_strings_from_the_command_line_are_converted():
    scene = Scene().with_overrides({"numerics.order": "1", "numerics.cfl": "0.5",
                                    "output.field": "true", "layer.eps": "0.41", "layer.d_mm": "none"})
    assert scene.numerics.order == 1 and scene.numerics.cfl == 0.5
    assert scene.output.field is True and scene.layer.eps == 0.41 and scene.layer.d_mm is None
    with pytest.raises(ValueError, match="numerics.order"):
        Scene().with_overrides({"numerics.order": "two"})


def test_round_trip_through_dict_and_json():
    import json

    scene = Scene().with_overrides({"layer.material": "N4", "model.ergun_B": 4.0})
    assert Scene.from_dict(scene.to_dict()) == scene
    assert json.loads(scene.to_json())["model"]["ergun_B"] == 4.0


def _text_form(value):
    """What a user types for a value on the command line (``--set key=TEXT``)."""
    return "none" if value is None else str(value)


def test_every_scalar_field_converts_from_its_text_form():
    # `shockbed run --set ms=1.5` once kept the text '1.5' (the converter was given the
    # class float, not the annotation string); every scalar field round-trips its text
    from dataclasses import fields

    from shockbed.scene import _SECTIONS

    base = Scene.from_dict({"layer": {"material": "N2", "depth_mm": 37.0}})
    keys = {"ms": base.ms}
    for section, cls in _SECTIONS.items():
        if section == "probes":
            keys.update({f"probes.{k}": v for k, v in base.to_dict()["probes"].items()})
            continue
        for f in fields(cls):
            value = getattr(getattr(base, section), f.name)
            if isinstance(value, (bool, int, float, str)) or value is None:
                keys[f"{section}.{f.name}"] = value
    assert len(keys) > 40
    for key, value in keys.items():
        got = base.with_overrides({key: _text_form(value)})
        section, _, name = key.rpartition(".")
        out = got.to_dict()[section][name] if section else got.to_dict()[name]
        assert out == value and type(out) is type(value), (key, value, out)


def test_ms_from_text_is_a_number():
    assert Scene.from_dict({"layer": {"material": "N2", "depth_mm": 37.0}}).with_overrides(
        {"ms": "1.5"}).ms == 1.5


def test_a_layer_off_the_end_wall_must_fit_the_test_section_and_keeps_g_ahead_of_it():
    offset = {"geometry.layer_offset_mm": 30.0, "layer.depth_mm": 50.0}
    scene = Scene().with_overrides(offset)
    assert scene.far_face_mm == 80.0 and scene.geometry.support == "near face"
    with pytest.raises(ValueError, match=r"far face .* 30.0 \+ 120.0 = 150.0 mm is beyond the "
                                         r"test section .* allowed depth \(0, 110\] mm"):
        Scene().with_overrides({"geometry.layer_offset_mm": 30.0, "layer.depth_mm": 120.0})
    with pytest.raises(ValueError, match=r"probes.G_mm = 75.0 must lie above the layer \(> 80.0"):
        scene.with_overrides({"probes.G_mm": 75.0})
    with pytest.raises(ValueError, match="filtration.*offset 0"):
        scene.with_overrides({"model.equations": "filtration"})
    assert Scene().with_overrides({"geometry.gravity_m_s2": -9.81}).geometry.support == "far face"
    assert scene.with_overrides({"geometry.gravity_m_s2": 0}).geometry.support == "none"


def test_the_skeleton_limit_packing_is_a_field_that_lets_a_denser_layer_run():
    dense = {"model.skeleton": "deformable", "layer.eps": 0.35}
    with pytest.raises(ValueError, match="model.skeleton_phi_max = 0.64"):
        Scene().with_overrides(dense)
    assert Scene().with_overrides({**dense, "model.skeleton_phi_max": 0.7}).model.skeleton_phi_max == 0.7
    with pytest.raises(ValueError, match=r"model.skeleton_phi_max = 0.8 is out of range"):
        Scene().with_overrides({"model.skeleton_phi_max": 0.8})
