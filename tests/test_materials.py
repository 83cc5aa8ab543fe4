"""Tests for shockbed.materials: Table 1 and claims T1, T2."""

import shutil

import pytest

from shockbed import materials
from shockbed.materials import MATERIALS, carman_kozeny_f, get_material, load_materials

IDS = ["N1", "N2", "N3", "N4", "N5"]


def test_table_as_printed():
    assert list(MATERIALS) == IDS
    n4 = get_material("N4")  # OCR row "1 Fe 0.45" is N4
    assert (n4.name, n4.d_mm, n4.rho_p, n4.rho_c, n4.eps_printed, n4.f_printed_mm2) == (
        "Fe", 0.45, 7410.0, 4460.0, 0.40, 0.00018
    )
    n2 = get_material("N2")
    assert (n2.name, n2.d_mm, n2.rho_p, n2.rho_c, n2.eps_printed, n2.f_printed_mm2) == (
        "Al2O3", 1.67, 960.0, 510.0, 0.46, 0.00496
    )
    assert [m.name for m in MATERIALS.values()] == ["PVC", "Al2O3", "Fe", "Fe", "Potash"]


def test_units_and_assumed_heat_capacities():
    m = get_material("N1")
    assert m.d == pytest.approx(3.33e-3, rel=1e-14)
    assert m.f_m2 == pytest.approx(0.00954e-6, rel=1e-14)
    assert m.eps == m.eps_printed
    cps = {k: v.solid_cp for k, v in MATERIALS.items()}
    assert cps == {"N1": 940.0, "N2": 775.0, "N3": 449.0, "N4": 449.0, "N5": 690.0}
    assert all("ASSUMPTION" in v.solid_cp_source for v in MATERIALS.values())


@pytest.mark.parametrize("mid", ["N1", "N3", "N4", "N5"])
def test_claim_T1_porosity(mid):
    m = get_material(mid)
    assert abs(m.eps_recomputed - m.eps_printed) < 0.01


def test_claim_T1_porosity_N2_documented_deviation():
    m = get_material("N2")
    assert m.eps_recomputed == pytest.approx(1 - 0.51 / 0.96, rel=1e-14)
    assert round(m.eps_recomputed, 3) == 0.469
    assert abs(m.eps_recomputed - 0.46) < 0.011


@pytest.mark.parametrize("mid", IDS)
def test_claim_T1_permeability(mid):
    m = get_material(mid)
    assert abs(m.f_recomputed_mm2 / m.f_printed_mm2 - 1.0) < 0.15


def test_carman_kozeny_formula():
    assert carman_kozeny_f(1.0, 0.5) == pytest.approx(1.0 / 180.0 * 0.125 / 0.25, rel=1e-14)
    # Units follow d: metres in, square metres out.
    m = get_material("N3")
    assert carman_kozeny_f(m.d, m.eps) == pytest.approx(m.f_recomputed_mm2 * 1e-6, rel=1e-12)


@pytest.mark.parametrize("mid, tau", [("N1", 50.0), ("N3", 26.0)])
def test_claim_T2_tau_p_quoted(mid, tau):
    assert get_material(mid).tau_p() == pytest.approx(tau, rel=0.05)


@pytest.mark.parametrize("mid", ["N2", "N4", "N5"])
def test_claim_T2_tau_p_at_most(mid):
    assert get_material(mid).tau_p() <= 8.5 * 1.05


def test_tau_p_maximum_of_small_group_is_N2():
    taus = {k: get_material(k).tau_p() for k in ("N2", "N4", "N5")}
    assert max(taus, key=taus.get) == "N2"
    assert taus["N2"] == pytest.approx(8.5, rel=0.05)


def test_tau_p_scales_with_mu():
    m = get_material("N1")
    assert m.tau_p(mu=2 * 1.71e-5) == pytest.approx(m.tau_p() / 2, rel=1e-14)
    with pytest.raises(ValueError, match="mu"):
        m.tau_p(mu=0.0)


def test_unknown_id_lists_valid_ids():
    with pytest.raises(ValueError) as info:
        get_material("N9")
    msg = str(info.value)
    assert "N9" in msg
    assert all(i in msg for i in IDS)


def test_table_rows():
    rows = materials.table_rows()
    assert [r["id"] for r in rows] == IDS
    r2 = rows[1]
    assert r2["eps_recomputed"] == pytest.approx(0.46875, rel=1e-12)
    assert r2["tau_p_s"] == pytest.approx(get_material("N2").tau_p(), rel=1e-14)
    assert r2["f_rel_dev"] == pytest.approx(r2["f_recomputed_mm2"] / 0.00496 - 1, rel=1e-12)


def test_data_dir_override(tmp_path, monkeypatch):
    src = materials.data_path()
    shutil.copy(src, tmp_path / "table1.csv")
    monkeypatch.setenv("SHOCKBED_DATA_DIR", str(tmp_path))
    assert materials.data_path() == tmp_path / "table1.csv"
    assert load_materials() == load_materials(src)


def test_missing_data_file(tmp_path, monkeypatch):
    monkeypatch.setenv("SHOCKBED_DATA_DIR", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="SHOCKBED_DATA_DIR"):
        materials.data_path()


def test_missing_column(tmp_path):
    bad = tmp_path / "table1.csv"
    bad.write_text("id,material\nN1,PVC\n")
    with pytest.raises(ValueError, match="missing column"):
        load_materials(bad)
