"""model.skeleton_wave_speed_scaling: uniform (one c_s) and hertz (per material, Hertz-Mindlin)."""

import csv
import math
from pathlib import Path

import pytest

from shockbed.materials import HERTZ_REFERENCE, grain_moduli, hertz_wave_speed_ratio
from shockbed.scene import Scene, effective_wave_speed

ROOT = Path(__file__).resolve().parents[1]


def _scene(material, scaling=None, c=200.0, **layer):
    model = {"skeleton": "deformable", "skeleton_wave_speed": c}
    if scaling is not None:
        model["skeleton_wave_speed_scaling"] = scaling
    return Scene.from_dict({"layer": {"material": material, "depth_mm": 37.0, **layer},
                            "model": model})


def test_every_table1_material_has_a_sourced_modulus():
    with open(ROOT / "data" / "grain_moduli.csv", newline="") as fh:
        rows = {r["id"]: r for r in csv.DictReader(fh)}
    assert sorted(rows) == ["N1", "N2", "N3", "N4", "N5"]
    for r in rows.values():
        assert r["source"].startswith("ASSUMED") and "memory" in r["source"]
        assert 0.0 < float(r["poisson"]) < 0.5 and float(r["E_GPa"]) > 0.0
    # the porosity corrections, by hand: Gibson & Ashby for the 76 % porous alumina,
    # Mackenzie for the 6 % porous iron
    assert float(rows["N2"]["E_GPa"]) == pytest.approx(380.0 * (0.96 / 3.95) ** 2, rel=5e-4)
    p = 1.0 - 7.41 / 7.87
    assert float(rows["N4"]["E_GPa"]) == pytest.approx(211.0 * (1 - 1.9 * p + 0.9 * p * p),
                                                       rel=5e-4)


def test_hertz_ratio_against_a_hand_computation():
    # (E/(1-nu^2))^(1/3) (rho_ref/rho)^(1/2) with the file's E, nu and Table 1's rho_p
    e2 = 22.45 / (1 - 0.33 ** 2)
    hand = {"N1": (3.0 / (1 - 0.38 ** 2) / e2) ** (1 / 3) * math.sqrt(0.96 / 1.40),
            "N3": (188.2 / (1 - 0.29 ** 2) / e2) ** (1 / 3) * math.sqrt(0.96 / 7.41),
            "N5": (24.1 / (1 - 0.28 ** 2) / e2) ** (1 / 3) * math.sqrt(0.96 / 1.90)}
    assert HERTZ_REFERENCE == "N2" and hertz_wave_speed_ratio("N2") == 1.0
    for m, r in hand.items():
        assert hertz_wave_speed_ratio(m) == pytest.approx(r, rel=1e-12)
    assert hand["N1"] == pytest.approx(0.4291, abs=1e-4)
    assert hand["N3"] == pytest.approx(0.7245, abs=1e-4)
    assert hertz_wave_speed_ratio("N4") == hertz_wave_speed_ratio("N3")   # the same iron
    # the scene's speed: the reference's c_s times the ratio
    assert effective_wave_speed(_scene("N4", "hertz")) == pytest.approx(200.0 * hand["N3"])
    assert effective_wave_speed(_scene("N2", "hertz")) == 200.0


def test_uniform_is_the_default_and_unchanged():
    for m in ("N1", "N2", "N4", "N5"):
        s = _scene(m, c=321.5)
        assert s.model.skeleton_wave_speed_scaling == "uniform"
        assert effective_wave_speed(s) == 321.5           # the field itself, bit for bit
        assert effective_wave_speed(_scene(m, "uniform", c=321.5)) == 321.5
    assert grain_moduli()["N2"].contact_modulus == pytest.approx(22.45e9 / (1 - 0.33 ** 2))


def test_bad_scaling_is_rejected():
    with pytest.raises(ValueError, match="model.skeleton_wave_speed_scaling"):
        _scene("N2", "mindlin")
    with pytest.raises(ValueError, match="'hertz' needs a Table 1 material"):
        Scene.from_dict({"layer": {"material": "custom", "depth_mm": 37.0, "d_mm": 1.0,
                                   "rho_p_g_cm3": 2.5, "solid_cp": 800.0, "eps": 0.4},
                         "model": {"skeleton": "deformable",
                                   "skeleton_wave_speed_scaling": "hertz"}})
    # the scaled speed must stay in the field's range: N1 scales by 0.43
    with pytest.raises(ValueError, match=r"skeleton_wave_speed \(scaled by 'hertz'\)"):
        _scene("N1", "hertz", c=2.0)


def test_the_deformable_level_runs_at_the_materials_own_speed():
    # the level itself (not only the study) takes the scaled speed of its material
    from shockbed.models import deformable
    scene = Scene().with_overrides({"layer.material": "N4", "layer.depth_mm": 37.0,
                                    "model.skeleton": "deformable",
                                    "model.skeleton_wave_speed_scaling": "hertz"})
    setup = deformable.build(scene)
    assert setup.skeleton.wave_speed == effective_wave_speed(scene)
    assert setup.skeleton.wave_speed != scene.model.skeleton_wave_speed
