"""Figures 5-13 with the deformable-skeleton level (beyond the paper) beside the rigid one.

Synthetic runs as in test_figures.py, made "deformable" by a ``wall_stress`` trace (T5),
a ``porosity_field`` with a front placed by hand, and a stiffness attribute that differs
per material, so that a label carrying the right number can only come from the run file.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import shockbed.figures as F  # noqa: E402
from shockbed.figures import model_studies  # noqa: E402
from shockbed.metrics import skeleton_metrics  # noqa: E402

from helpers.figures import (DEPTHS, F_MM2, P1, add_field, legend_texts, line,  # noqa: E402
                             make_run, overlapping_texts, overpressure)

#: a different assumed stiffness per material (m/s): labels must read it from the run
SPEED = {"N1": 150.0, "N2": 250.0, "N3": 350.0, "N4": 450.0, "N5": 1600.0}
FRONT_SPEED = 120.0  # m/s, the synthetic compaction front


def make_deformable(material: str, depth_mm: float):
    """A run with a T4 differing from the rigid one, a T5 whose peak time depends on L."""
    ds = make_run(material, depth_mm)
    t = ds.time.values
    t4 = ds.pressure.sel(probe="T4").values
    t_peak = 2e-4 + depth_mm * 1.5e-5
    t5 = t4 + 2e5 * np.exp(-((t - t_peak) / 1e-4) ** 2)
    pressure = ds.pressure.copy()
    pressure.loc[dict(probe="T4")] = t4 + 3e4 * np.exp(-((t - t_peak) / 2e-4) ** 2)
    ds = ds.assign(pressure=pressure, wall_stress=("time", t5))
    ds.attrs.update(skeleton_wave_speed_m_s=SPEED[material], skeleton="deformable",
                    model_level="deformable skeleton, beyond the paper")
    return ds


def add_porosity(ds, wall_jump: bool = True):
    """Field run with a porosity front at t_f(x) = (L - x) / FRONT_SPEED inside the layer:
    eps0 before it, eps0 - 0.01 after; the wall cell and the surface cell change far more
    (0.2), as the grains do there in real runs."""
    ds = add_field(ds)
    L = ds.attrs["depth_mm"] / 1e3
    x, tf = ds.x.values, ds.time_field.values
    eps0 = np.where(x < L, ds.attrs["eps"], 1.0)
    t_front = (L - x) / FRONT_SPEED
    eps = np.where((tf[:, None] > t_front[None, :]) & (x[None, :] < L), eps0 - 0.01, eps0)
    if wall_jump:
        inside = np.flatnonzero(x < L)
        for j in (inside[0], inside[-1]):
            eps[:, j] = np.where(tf > t_front[j], eps0[j] - 0.2, eps0[j])
    return ds.assign(porosity_field=(("time_field", "x"), eps))


@pytest.fixture(scope="module")
def runs_ds():
    return {(m, d): make_run(m, d) for m in F_MM2 for d in DEPTHS}


@pytest.fixture(scope="module")
def dfm_ds():
    return {(m, d): make_deformable(m, d) for m in F_MM2 for d in DEPTHS}


@pytest.fixture(scope="module")
def runs(runs_ds):
    rows = [dict(material=m, depth_mm=d, origin_s=1e-3 + d * 1e-5, duration_s=5e-4,
                 slope_Pa_s=1e7 * (1 + d / 100), linear_found=True)
            for (m, d) in runs_ds]
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def dfm_table(dfm_ds):
    """Metrics rows of the deformable runs as run_metrics gives them: skeleton_metrics."""
    rows = [dict(material=m, depth_mm=d, origin_s=2e-3, linear_found=True,
                 **skeleton_metrics(ds)) for (m, d), ds in dfm_ds.items()]
    return pd.DataFrame(rows)


def deformable_lines(fig):
    return [ln for ax in fig.axes for ln in ax.get_lines()
            if str(ln.get_gid()).startswith("deformable")]


def check_labels(fig, material_of):
    """Every deformable line says "beyond the paper" and its own run's stiffness."""
    found = deformable_lines(fig)
    assert found
    for ln in found:
        mat = material_of(ln.get_gid())
        assert "beyond the paper" in ln.get_label(), ln.get_label()
        assert f"= {SPEED[mat]:g} m/s" in ln.get_label(), (ln.get_gid(), ln.get_label())
    texts = legend_texts(fig)
    for mat in {material_of(ln.get_gid()) for ln in found}:
        assert any("beyond the paper" in t and f"= {SPEED[mat]:g} m/s" in t for t in texts)


def material_of(gid_value):
    return gid_value.split("|")[1]


# ------------------------------------------------------------------ figure 6
def test_compaction_front_from_the_porosity_field(runs_ds):
    ds = add_porosity(runs_ds[("N2", 138.0)])
    x_mm, t_ms = F.compaction_front(ds)
    tf, x = ds.time_field.values, ds.x.values
    L = 0.138
    for j in range(len(x)):
        if x[j] >= L:
            assert np.isnan(t_ms[j])
            continue
        after = np.flatnonzero(tf > (L - x[j]) / FRONT_SPEED)
        expect = tf[after[0]] * 1e3 if len(after) and after[0] > 0 else np.nan
        np.testing.assert_allclose(t_ms[j], expect, err_msg=f"x = {x[j]}")
    assert np.isfinite(t_ms[x < L]).sum() >= 5
    # the front moves at FRONT_SPEED (not at the transmitted wave's 200 m/s)
    ok = np.isfinite(t_ms)
    slope = np.polyfit(t_ms[ok] * 1e-3, x_mm[ok] * 1e-3, 1)[0]
    assert abs(-slope / FRONT_SPEED - 1) < 0.15
    # a bulk change below 5 % of the typical one is not a front
    still = ds.assign(porosity_field=ds.porosity_field * 0 + ds.porosity_field[0])
    assert np.isnan(F.compaction_front(still)[1]).all()


def test_fig06_draws_compaction_and_transmitted_paths_and_t5(runs_ds):
    rigid = {m: add_field(runs_ds[(m, 138.0)]) for m in ("N2", "N4")}
    dfm = {m: add_porosity(make_deformable(m, 138.0)) for m in ("N2", "N4")}
    fig = F.fig06(rigid, field_deformable=dfm, note="a note")
    assert len(fig.axes) == 9  # 2 x (rigid diagram, deformable diagram, T4, T5) + colour bar
    for m in ("N2", "N4"):
        comp = line(fig, f"compaction|{m}")
        x_mm, t_ms = F.compaction_front(dfm[m])
        np.testing.assert_allclose(comp.get_xdata(), t_ms)
        np.testing.assert_allclose(comp.get_ydata(), x_mm)
        trans = line(fig, f"path_deformable|{m}")
        np.testing.assert_allclose(trans.get_xdata(), F.first_arrival(dfm[m])[1])
        assert comp.get_linestyle() != trans.get_linestyle()
        t5 = line(fig, f"deformable|{m}|138|T5")
        np.testing.assert_allclose(t5.get_ydata(), (dfm[m].wall_stress.values - P1) / 1e5)
        t4 = line(fig, f"deformable|{m}|138|T4")
        np.testing.assert_allclose(t4.get_ydata(), overpressure(dfm[m], "T4"))
        # the rigid diagram and trace are the paper's model, unchanged
        np.testing.assert_allclose(line(fig, f"computed|{m}|138|T4").get_ydata(),
                                   overpressure(rigid[m], "T4"))
        assert line(fig, f"path|{m}").get_linestyle() == ":"
    t5_ax = line(fig, "deformable|N2|138|T5").axes
    t4_ax = line(fig, "deformable|N2|138|T4").axes
    assert t5_ax.get_position().y1 < t4_ax.get_position().y0  # T5 under T4
    alltext = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    assert "not computed" not in alltext  # the deformable level supplies them now
    titles = " ".join(ax.get_title() for ax in fig.axes)
    assert "the paper's model" in titles and "beyond the paper" in titles
    assert "= 250 m/s" in titles and "= 450 m/s" in titles
    check_labels(fig, material_of)
    assert overlapping_texts(fig) == []


# ------------------------------------------------------------------ figures 9-13
@pytest.mark.parametrize("number, material", [(9, "N1"), (10, "N2"), (11, "N3"), (12, "N4"),
                                              (13, "N5")])
def test_fig09_to_13_t5_maximum_is_skeleton_metrics(number, material, runs, dfm_ds,
                                                    dfm_table):
    fig = F.FIGURES[number](runs, deformable=dfm_table, note="a note")
    t5 = line(fig, f"deformable|{material}|T5_max|{SPEED[material]:g}")
    expect = [skeleton_metrics(dfm_ds[(material, d)])["T5_max_time_s"] * 1e3 for d in DEPTHS]
    np.testing.assert_allclose(t5.get_xdata(), DEPTHS)
    np.testing.assert_allclose(t5.get_ydata(), expect)
    # the synthetic peak sits at 0.2 ms + 15 us/mm; the metric times its onset (95 % of
    # the first maximum), on the rising side of the peak and less than 0.1 ms before it
    peaks = np.array([0.2 + 0.015 * d for d in DEPTHS])
    assert np.all((np.array(expect) <= peaks + 0.005) & (np.array(expect) >= peaks - 0.1))
    assert t5.axes is fig.axes[0]  # panel (a), beside the rigid origin
    rows = runs[runs.material == material].sort_values("depth_mm")
    np.testing.assert_allclose(line(fig, f"computed|{material}|origin").get_ydata(),
                               rows.origin_s * 1e3)
    assert not [ln for ln in deformable_lines(fig) if "|origin|" in ln.get_gid()]
    check_labels(fig, material_of)
    assert overlapping_texts(fig) == []


def test_deformable_origin_is_marked_when_asked(runs, dfm_table):
    fig = F.linear_section_vs_depth(runs, "N4", deformable=dfm_table, deformable_origin=True)
    org = line(fig, "deformable|N4|origin|450")
    np.testing.assert_allclose(org.get_ydata(), 2.0)
    assert org.get_linestyle() == "None" and org.get_marker() == "x"
    assert "origin of the linear part" in org.get_label() and "beyond the paper" in \
        org.get_label()


# ------------------------------------------------------------------ figures 5, 7, 8
def test_fig05_deformable_t4_beside_the_papers_model(runs_ds, dfm_ds):
    fig = F.fig05(runs_ds, deformable=dfm_ds)
    for m in ("N2", "N4"):
        np.testing.assert_allclose(line(fig, f"deformable|{m}|138|T4").get_ydata(),
                                   overpressure(dfm_ds[(m, 138.0)], "T4"))
        rigid = line(fig, f"computed|{m}|138|T4")
        np.testing.assert_allclose(rigid.get_ydata(), overpressure(runs_ds[(m, 138.0)], "T4"))
        assert "the paper's model" in rigid.get_label()
    check_labels(fig, material_of)
    assert not any("not in this model" in t for t in legend_texts(fig))
    assert overlapping_texts(fig) == []


@pytest.mark.parametrize("func, mats", [(F.fig07, ("N1", "N2", "N3")), (F.fig08, ("N4", "N5"))])
@pytest.mark.parametrize("many", [False, True])
def test_fig07_fig08_deformable_dash_in_the_depth_colour(func, mats, many, runs_ds, dfm_ds,
                                                         runs):
    depths = (10.0, 15.0, 22.0, 30.0, 37.0, 50.0, 65.0, 84.0, 100.0, 120.0, 138.0) \
        if many else DEPTHS
    rig = {(m, d): runs_ds[(m, DEPTHS[k % 4])] for m in mats for k, d in enumerate(depths)}
    dfm = {(m, d): dfm_ds[(m, DEPTHS[k % 4])] for m in mats for k, d in enumerate(depths)}
    fig = func(rig, runs, deformable=dfm, note="a note")
    for m in mats:
        for d in depths:
            r = line(fig, f"computed|{m}|{d:g}|T4")
            x = line(fig, f"deformable|{m}|{d:g}|T4")
            assert x.get_color() == r.get_color() and x.get_linestyle() != r.get_linestyle()
            np.testing.assert_allclose(x.get_ydata(), overpressure(dfm[(m, d)], "T4"))
    check_labels(fig, material_of)
    # one line-style entry per panel, not one per depth
    texts = legend_texts(fig)
    assert sum("beyond the paper" in t for t in texts) == len(mats)
    assert overlapping_texts(fig) == []


def test_a_run_without_its_stiffness_is_refused(runs_ds, dfm_ds):
    bad = {k: v.copy() for k, v in dfm_ds.items()}
    del bad[("N2", 138.0)].attrs["skeleton_wave_speed_m_s"]
    with pytest.raises(ValueError, match="skeleton_wave_speed_m_s"):
        F.fig05(runs_ds, deformable=bad)


# ------------------------------------------------------------------ without the level
@pytest.mark.parametrize("number", [5, 7, 8, 9, 12])
def test_without_deformable_inputs_as_before(number, runs_ds, runs):
    args = (runs_ds,) if number == 5 else (runs_ds, runs) if number in (7, 8) else (runs,)
    old = F.FIGURES[number](*args)
    for none in (None, {}):
        fig = F.FIGURES[number](*args, deformable=none)
        assert not deformable_lines(fig)
        assert legend_texts(fig) == legend_texts(old)
        assert not any("beyond the paper" in t or "paper's model" in t
                       for t in legend_texts(fig))
        assert [ax.get_title() for ax in fig.axes] == [ax.get_title() for ax in old.axes]
        assert fig.get_size_inches().tolist() == old.get_size_inches().tolist()


def test_fig06_without_deformable_inputs_as_before(runs_ds):
    rigid = {m: add_field(runs_ds[(m, 138.0)]) for m in ("N2", "N4")}
    fig = F.fig06(rigid, field_deformable=None)
    assert len(fig.axes) == 5 and not deformable_lines(fig)
    alltext = " ".join(t.get_text() for ax in fig.axes for t in ax.texts).replace("\n", " ")
    assert "compaction wave and T5 (stress) not computed" in alltext


def test_bands_still_find_the_rigid_curves(runs_ds, dfm_ds, runs, dfm_table):
    """The uncertainty bands belong to the paper's model: drawn on the rigid points."""
    bands = pd.DataFrame({"material": ["N4"], "depth_mm": [37.0], "lower_origin": [-1e-5],
                          "upper_origin": [1e-5], "lower_slope": [-0.05],
                          "upper_slope": [0.05]})
    fig = F.fig12(runs, deformable=dfm_table)
    assert model_studies.add_bands(fig, 12, bands=bands, metrics_table=runs) == 2
    assert any("input uncertainty" in t for t in legend_texts(fig))


# ------------------------------------------------------------------ pipeline wiring
def test_make_figure_passes_the_deformable_inputs(tmp_path, monkeypatch):
    from shockbed import pipeline

    drawn = {}

    def keep(fig, path):
        drawn[Path(path).stem] = fig
        return Path(path), Path(path).with_suffix(".pdf")

    monkeypatch.setattr(F, "save_figure", keep)
    files = {}
    for kind, make in (("rigid", make_run), ("dfm", make_deformable)):
        for d in (37.0, 84.0):
            p = tmp_path / kind / f"N4_L{int(d):03d}.nc"
            p.parent.mkdir(exist_ok=True)
            make("N4", d).to_netcdf(p)
            files.setdefault(kind, []).append(str(p))
    pipeline.make_figure(12, {"runs": files["rigid"], "deformable": files["dfm"]},
                         tmp_path / "fig12.png")
    t5 = line(drawn["fig12"], "deformable|N4|T5_max|450")
    expect = [skeleton_metrics(make_deformable("N4", d))["T5_max_time_s"] * 1e3
              for d in (37.0, 84.0)]
    np.testing.assert_allclose(t5.get_ydata(), expect)
    pipeline.make_figure(8, {"runs": files["rigid"], "deformable": files["dfm"]},
                         tmp_path / "fig08.png")
    assert len(deformable_lines(drawn["fig08"])) == 2
    pipeline.make_figure(12, {"runs": files["rigid"]}, tmp_path / "fig12b.png")
    assert not deformable_lines(drawn["fig12b"])


def test_band_entry_keeps_figure_5_legend_under_the_axes(runs_ds, dfm_ds):
    fig = F.fig05(runs_ds, deformable=dfm_ds)
    for ax in fig.axes:
        t = next(ln for ln in ax.get_lines() if ln.get_gid() and ln.get_gid().endswith("|T4")
                 and ln.get_gid().startswith("computed"))
        ax.fill_between(t.get_xdata(), t.get_ydata() - 0.1, t.get_ydata() + 0.1,
                        color=t.get_color(), alpha=0.25, lw=0, gid="band|x|T4")
    model_studies._legend_entry(fig, "input uncertainty")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        leg = ax.get_legend()
        assert "input uncertainty" in [t.get_text() for t in leg.get_texts()]
        assert leg.get_window_extent(renderer).y1 < ax.get_window_extent(renderer).y0
    assert overlapping_texts(fig) == []
