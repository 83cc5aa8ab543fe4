"""Tests of shockbed.figures on small synthetic runs in the shared Dataset schema.

The synthetic traces are shapes, not physics: the tests check that each figure draws
exactly the data it is given (overpressure in bar, time in ms), labels its axes with
units, separates computed from text-quoted content, never shows measured points unless
digitised frames are passed, and that save_figure writes PNG + PDF atomically.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

try:
    import shockbed.figures as F
except ImportError:  # package not installed: use the source tree
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    import shockbed.figures as F

from helpers.figures import (DEPTHS, F_MM2, P1, P2, P5, add_field, legend_texts,  # noqa: E402
                             line, make_run, overlapping_texts, overpressure)


@pytest.fixture(scope="module")
def runs_ds():
    return {(m, d): make_run(m, d) for m in F_MM2 for d in DEPTHS}


@pytest.fixture(scope="module")
def runs(runs_ds):
    rows = []
    for (m, d), ds in runs_ds.items():
        found = not (m == "N1" and d == 22.0)  # one run without a linear section
        rows.append(dict(material=m, depth_mm=d, eps=0.4, d_mm=1.0, f_mm2=F_MM2[m],
                         C_R=0.9 - 40 * F_MM2[m] - d / 1e3, C_E=0.95 + F_MM2[m],
                         P_R=2.5e5, P_e=3.0e5, P2=P2, P6=P5,
                         slope_Pa_s=1e7 * (1 + d / 100) if found else np.nan,
                         origin_s=1e-3 + d * 1e-5 if found else np.nan,
                         duration_s=5e-4 + d * 1e-5 if found else np.nan,
                         linear_found=found, cells=400, dx=5e-4, flux="hllc", order=2,
                         limiter="minmod"))
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def sweep():
    f = np.logspace(-4, -2, 9)
    return pd.DataFrame(dict(f_mm2=f[::-1], C_R=(0.9 - 30 * f)[::-1], C_E=(0.96 + f)[::-1]))


@pytest.fixture(scope="module")
def field_ds(runs_ds):
    return {m: add_field(runs_ds[(m, 138.0)]) for m in ("N2", "N4")}


def digitised_frame(**attrs) -> pd.DataFrame:
    df = pd.DataFrame(dict(x=[0.5, 1.0, 1.5], y=[0.8, 1.2, 1.4]))
    df.attrs.update(attrs)
    return df


# ------------------------------------------------------------------ helpers
def all_labels(fig: Figure) -> list[str]:
    labels = [str(a.get_label()) for ax in fig.axes for a in ax.get_children()]
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None:
            labels += [t.get_text() for t in leg.get_texts()]
    return labels


def check_common(fig: Figure, n_axes: int) -> None:
    assert isinstance(fig, Figure)
    assert len(fig.axes) == n_axes
    assert fig.get_figwidth() in (F.SINGLE_COLUMN_IN, F.DOUBLE_COLUMN_IN)
    xl = [ax.get_xlabel() for ax in fig.axes if ax.get_xlabel()]
    yl = [ax.get_ylabel() for ax in fig.axes if ax.get_ylabel()]
    assert xl and yl
    for lab in xl + yl:
        assert "(" in lab and lab.rstrip().endswith(")"), f"label without unit: {lab!r}"
    texts = legend_texts(fig)
    assert any(t.startswith("computed") for t in texts), texts
    assert any("(text)" in t for t in texts), texts
    assert not any("measured" in lab.lower() and "digitised" in lab.lower()
                   for lab in all_labels(fig) if not lab.startswith("measured: needs"))
    fig.canvas.draw()  # layout and rendering must not fail


def test_fig02_traces_are_overpressure_in_bar(runs_ds):
    fig = F.fig02(runs_ds, note="computed; probe positions assumed: G 160 mm")
    check_common(fig, 4)
    ds = runs_ds[("N2", 22.0)]
    ln = line(fig, "computed|N2|22|G")
    np.testing.assert_allclose(ln.get_ydata(), overpressure(ds, "G"))
    np.testing.assert_allclose(ln.get_xdata(), ds.time.values * 1e3)
    assert all("overpressure p − p₁ (bar)" == ax.get_ylabel() for ax in fig.axes)
    assert all(ax.get_xlabel() == "time t (ms)" for ax in fig.axes)
    p6 = line(fig, "P6|N4|84")
    np.testing.assert_allclose(p6.get_ydata(), (P5 - P1) / 1e5)
    notes = [t for t in fig.texts if t.get_gid() == "note"]
    assert len(notes) == 1 and "G 160 mm" in notes[0].get_text()


def test_fig02_two_cases_and_missing_case(runs_ds):
    fig = F.fig02(runs_ds, cases=[("N2", 22), ("N4", 84)])
    check_common(fig, 2)
    with pytest.raises(KeyError, match="N2 at L = 50"):
        F.fig02(runs_ds, cases=[("N2", 50)])


def test_fig02_digitised_overlay_only_where_matching(runs_ds):
    frames = [digitised_frame(figure=2, panel="a", material="N2", depth_mm=22, probe="G")]
    fig = F.fig02(runs_ds, digitised=frames)
    measured = [ln for ax in fig.axes for ln in ax.get_lines()
                if ln.get_label() == "measured (digitised)"]
    assert len(measured) == 1
    assert measured[0].get_color() == "black" and measured[0].get_linestyle() == "None"
    np.testing.assert_allclose(measured[0].get_ydata(), frames[0]["y"])
    assert measured[0].axes is fig.axes[0]
    with pytest.warns(UserWarning, match="matched no panel"):
        F.fig02(runs_ds, digitised=[digitised_frame(figure=2, material="N5", depth_mm=22)])
    with pytest.raises(ValueError, match="y_unit"):
        F.fig02(runs_ds, digitised=[digitised_frame(material="N2", depth_mm=22, y_unit="Pa")])


def test_fig03_coefficients_vs_permeability(runs, sweep):
    fig = F.fig03(runs, sweep, note="computed")
    check_common(fig, 1)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and "mm²" in ax.get_xlabel()
    s = sweep.sort_values("f_mm2")
    cr = line(fig, "sweep|C_R")
    np.testing.assert_allclose(cr.get_xdata(), s.f_mm2)
    np.testing.assert_allclose(cr.get_ydata(), s.C_R)
    for m in F_MM2:
        row = runs[(runs.material == m) & (runs.depth_mm == 37.0)].iloc[0]
        pt = line(fig, f"computed|{m}|37|C_R")
        assert pt.get_marker() == "o" and pt.get_markerfacecolor() in ("white", "w", (1, 1, 1, 1))
        np.testing.assert_allclose(pt.get_ydata(), [row.C_R])
        np.testing.assert_allclose(pt.get_xdata(), [row.f_mm2])
    band = [p for p in ax.patches if p.get_gid() == "CE_band"]
    assert len(band) == 1
    fig.canvas.draw()
    (_, y0), (_, y1) = ax.transData.inverted().transform(band[0].get_window_extent().get_points())
    np.testing.assert_allclose([y0, y1], [0.97, 1.03], atol=2e-3)
    assert any("experiment (text)" in t and "± 3 %" in t for t in legend_texts(fig))
    annotations = {t.get_text() for t in ax.texts}
    assert set(F_MM2) <= annotations


def test_fig03_without_sweep(runs):
    fig = F.fig03(runs)
    assert len(fig.axes) == 1 and not [ln for ln in fig.axes[0].get_lines()
                                       if str(ln.get_gid()).startswith("sweep")]


def test_fig04_side_wall_probes(runs_ds):
    fig = F.fig04(runs_ds)
    check_common(fig, 3)
    for probe in ("T1", "T2", "T3"):
        for m in F_MM2:
            ln = line(fig, f"computed|{m}|138|{probe}")
            np.testing.assert_allclose(ln.get_ydata(), overpressure(runs_ds[(m, 138.0)], probe))
            assert ln.get_color() == F.MATERIAL_COLORS[m]
    assert "x = 98 mm" in fig.axes[0].get_title()


def test_fig05_references(runs_ds):
    fig = F.fig05(runs_ds)
    check_common(fig, 2)
    # both readings of S2: gauge levels as drawn, absolute ones less p1
    np.testing.assert_allclose(line(fig, "text|N2|gauge|2.3").get_ydata(), 2.3)
    np.testing.assert_allclose(line(fig, "text|N4|gauge|1.15").get_ydata(), 1.15)
    np.testing.assert_allclose(line(fig, "text|N2|absolute|2.3").get_ydata(), 2.3 - P1 / 1e5)
    np.testing.assert_allclose(line(fig, "text|N4|absolute|1.15").get_ydata(), 1.15 - P1 / 1e5)
    assert line(fig, "text|N2|gauge|2.3").get_linestyle() != \
        line(fig, "text|N2|absolute|2.3").get_linestyle()
    texts = legend_texts(fig)
    assert any("paper (text), gauge: $P_e$ ≈ 2.3 bar" in t for t in texts)
    assert any("paper (text), absolute: about half" in t for t in texts)
    ln = line(fig, "computed|N4|138|T3")
    np.testing.assert_allclose(ln.get_ydata(), overpressure(runs_ds[("N4", 138.0)], "T3"))


def test_fig06_wave_diagram(field_ds):
    fig = F.fig06(field_ds, note="computed")
    check_common(fig, 5)  # 2 diagrams, 2 traces, 1 colour bar
    ds = field_ds["N2"]
    path = line(fig, "path|N2")
    dp = ds.pressure_field.values - P1
    thr = 0.05 * (P2 - P1)
    t = ds.time_field.values * 1e3
    expect = []
    for j in range(dp.shape[1]):
        above = np.nonzero(dp[:, j] > thr)[0]
        expect.append(t[above[0]] if len(above) and above[0] > 0 else np.nan)
    np.testing.assert_allclose(path.get_xdata(), expect)
    np.testing.assert_allclose(path.get_ydata(), ds.x.values * 1e3)
    assert path.get_linestyle() == ":"
    inside = ds.x.values < 0.138
    assert np.all(np.isfinite(np.asarray(expect)[inside][:-1]))
    mesh = [c for ax in fig.axes for c in ax.collections if c.get_gid() == "field|N4"][0]
    np.testing.assert_allclose(np.asarray(mesh.get_array()).reshape(-1),
                               ((field_ds["N4"].pressure_field.values - P1) / 1e5).T.reshape(-1))
    t4 = line(fig, "computed|N4|138|T4")
    np.testing.assert_allclose(t4.get_ydata(), overpressure(field_ds["N4"], "T4"))
    alltext = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    assert "compaction wave and T5 (stress) not computed" in alltext.replace("\n", " ")
    assert "(mm)" in fig.axes[0].get_ylabel() and "(ms)" in fig.axes[1].get_xlabel() + \
        fig.axes[2].get_xlabel() + fig.axes[3].get_xlabel()


def test_fig06_t4_from_field_when_no_probe(field_ds):
    ds = field_ds["N2"].drop_vars(["pressure", "temperature", "velocity"])
    fig = F.fig06({"N2": ds, "N4": field_ds["N4"]})
    t4 = line(fig, "computed|N2|138|T4")
    np.testing.assert_allclose(t4.get_ydata(), (ds.pressure_field.values[:, 0] - P1) / 1e5)


@pytest.mark.parametrize("func, mats", [(F.fig07, ("N1", "N2", "N3")), (F.fig08, ("N4", "N5"))])
def test_fig07_fig08_tangents(func, mats, runs_ds, runs):
    fig = func(runs_ds, runs)
    check_common(fig, len(mats))
    m = mats[-1]
    ds = runs_ds[(m, 84.0)]
    ln = line(fig, f"computed|{m}|84|T4")
    np.testing.assert_allclose(ln.get_ydata(), overpressure(ds, "T4"))
    row = runs[(runs.material == m) & (runs.depth_mm == 84.0)].iloc[0]
    tan = line(fig, f"tangent|{m}|84|T4")
    t0 = row.origin_s * 1e3
    p0 = np.interp(t0, ds.time.values * 1e3, overpressure(ds, "T4"))
    np.testing.assert_allclose(tan.get_xdata(), [t0, t0 + row.duration_s * 1e3])
    np.testing.assert_allclose(tan.get_ydata(),
                               [p0, p0 + row.slope_Pa_s * row.duration_s / 1e5])
    assert tan.get_linestyle() == "--"
    n_lines = [ln for ln in fig.axes[0].get_lines() if str(ln.get_gid()).startswith("computed")]
    assert len(n_lines) == len(DEPTHS)


def test_fig07_selected_depths_and_missing_linear(runs_ds, runs):
    fig = F.fig07(runs_ds, runs, depths=(22, 138))
    assert len([ln for ln in fig.axes[0].get_lines()
                if str(ln.get_gid()).startswith("computed")]) == 2
    gids = {ln.get_gid() for ax in fig.axes for ln in ax.get_lines()}
    assert "tangent|N1|22|T4" not in gids and "tangent|N1|138|T4" in gids
    fig = F.fig07(runs_ds, None, materials=("N2",))  # no metrics: traces only
    assert len(fig.axes) == 1


@pytest.mark.parametrize("name, material", [("fig09", "N1"), ("fig10", "N2"), ("fig11", "N3"),
                                            ("fig12", "N4"), ("fig13", "N5")])
def test_fig09_to_fig13(name, material, runs):
    fig = getattr(F, name)(runs, note="computed")
    check_common(fig, 2)
    rows = runs[(runs.material == material) & runs.linear_found].sort_values("depth_mm")
    rate = line(fig, f"computed|{material}|rate")
    np.testing.assert_allclose(rate.get_xdata(), rows.depth_mm)
    np.testing.assert_allclose(rate.get_ydata(), rows.slope_Pa_s / 1e5 / 1e3)
    assert rate.get_markerfacecolor() in ("white", "w", (1, 1, 1, 1))
    origin = line(fig, f"computed|{material}|origin")
    np.testing.assert_allclose(origin.get_ydata(), rows.origin_s * 1e3)
    needs = [t for ax in fig.axes for t in ax.texts if t.get_gid() == "needs_digitised"]
    assert len(needs) == 2 and needs[0].get_text() == "measured: needs digitised data"
    assert "bar/ms" in fig.axes[1].get_ylabel() and "(mm)" in fig.axes[1].get_xlabel()
    if material == "N1":
        assert any(t.get_gid() == "no_linear" for t in fig.axes[1].texts)


def test_linear_section_digitised_panels(runs):
    frames = [digitised_frame(figure=12, panel="(b)", material="N4"),
              digitised_frame(figure=12, panel="a", material="N4", x_unit="mm")]
    fig = F.linear_section_vs_depth(runs, "N4", digitised=frames)
    for ax in fig.axes:
        measured = [ln for ln in ax.get_lines() if ln.get_label() == "measured (digitised)"]
        assert len(measured) == 1
        assert not [t for t in ax.texts if t.get_gid() == "needs_digitised"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        F.fig12(runs, digitised=frames)
    with pytest.warns(UserWarning):  # wrong figure number: not drawn, reported
        F.fig13(runs, digitised=frames)


# ------------------------------------------------------------------ style and saving
def test_palette_and_style_are_local():
    assert list(F.MATERIAL_COLORS) == ["N1", "N2", "N3", "N4", "N5"]
    assert len(set(F.MATERIAL_COLORS.values())) == 5
    before = dict(matplotlib.rcParams)
    F.fig03(pd.DataFrame(columns=["material", "depth_mm", "f_mm2", "C_R", "C_E"]))
    assert matplotlib.rcParams["font.size"] == before["font.size"]


def test_save_figure_atomic(tmp_path, runs):
    fig = F.fig10(runs, note="computed")
    png, pdf = F.save_figure(fig, tmp_path / "sub" / "fig10.png")
    assert png == tmp_path / "sub" / "fig10.png" and pdf == png.with_suffix(".pdf")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000
    assert pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 1000
    assert sorted(p.name for p in png.parent.iterdir()) == ["fig10.pdf", "fig10.png"]
    img = matplotlib.image.imread(png)
    assert img.shape[1] == round(F.SINGLE_COLUMN_IN * 300)
    with pytest.raises(ValueError):
        F.save_figure(fig, tmp_path / "fig10.pdf")


@pytest.mark.parametrize("func, mats", [(F.fig07, ("N1", "N2", "N3")), (F.fig08, ("N4", "N5"))])
def test_fig07_fig08_depth_labels_never_overlap(func, mats, runs_ds, runs):
    # the 11 production depths (the traces of the 4 test depths, reused)
    many = (10.0, 15.0, 22.0, 30.0, 37.0, 50.0, 65.0, 84.0, 100.0, 120.0, 138.0)
    ds11 = {(m, d): runs_ds[(m, DEPTHS[k % len(DEPTHS)])]
            for m in mats for k, d in enumerate(many)}
    fig = func(ds11, runs, note="a note")
    bars = [ax for ax in fig.axes if str(ax.get_gid()).startswith("depth_colorbar")]
    assert len(bars) == len(mats)
    for ax in bars:     # every depth named once, in order
        assert [t.get_text() for t in ax.get_yticklabels()] == [f"{d:g}" for d in many]
    assert overlapping_texts(fig) == []


def test_band_legend_entries_look_like_their_bands(runs_ds):
    """Figure 5's band is a fill of the trace's colour, figures 9-13's an error bar."""
    from matplotlib.patches import Patch

    from shockbed.figures import model_studies
    from shockbed.figures.model_studies import add_bands

    fig = F.fig05(runs_ds)
    for ax in fig.axes:
        t = next(ln for ln in ax.get_lines() if str(ln.get_gid()).endswith("|T4"))
        ax.fill_between(t.get_xdata(), t.get_ydata() - 0.1, t.get_ydata() + 0.1,
                        color=t.get_color(), alpha=0.25, lw=0, gid="band|x|T4")
    model_studies._legend_entry(fig, "input uncertainty")
    for ax in fig.axes:
        leg = ax.get_legend()
        k = [t.get_text() for t in leg.get_texts()].index("input uncertainty")
        handle = leg.legend_handles[k]
        band = next(c for c in ax.collections if c.get_gid() == "band|x|T4")
        assert isinstance(handle, Patch)
        np.testing.assert_allclose(handle.get_facecolor(), band.get_facecolor()[0])
    runs = pd.DataFrame({"material": ["N4"] * 2, "depth_mm": [37.0, 84.0],
                         "origin_s": [3e-4, 1e-3], "duration_s": [1e-3, 2e-3],
                         "slope_Pa_s": [1.7e8, 5e7], "linear_found": [True] * 2})
    bands = pd.DataFrame({"material": ["N4"], "depth_mm": [37.0], "lower_origin": [-1e-5],
                          "upper_origin": [1e-5], "lower_slope": [-0.05], "upper_slope": [0.05]})
    fig = F.fig12(runs)
    assert add_bands(fig, 12, bands=bands, metrics_table=runs) == 2
    for ax in fig.axes:     # drawn as a vertical bar of the band's colour, not a patch
        leg = ax.get_legend()
        labels = [t.get_text() for t in leg.get_texts()]
        handle = leg.legend_handles[labels.index("input uncertainty (one-at-a-time, RSS)")]
        bar = next(c for c in ax.collections if str(c.get_gid()).startswith("band|"))
        assert not isinstance(handle, Patch)
        np.testing.assert_allclose(handle.get_color()[0], bar.get_color()[0])


@pytest.mark.parametrize("name, material", [("fig09", "N1"), ("fig10", "N2"), ("fig11", "N3"),
                                            ("fig12", "N4"), ("fig13", "N5")])
def test_fig09_to_fig13_texts_never_overlap(name, material, runs):
    # five depths without a section (the production N1, N2 case): the note is long
    rows = runs.copy()
    extra = pd.DataFrame([dict(material=material, depth_mm=d, linear_found=False,
                               origin_s=np.nan, duration_s=np.nan, slope_Pa_s=np.nan)
                          for d in (10.0, 15.0, 30.0)])
    fig = getattr(F, name)(pd.concat([rows, extra], ignore_index=True), note="a note")
    assert overlapping_texts(fig) == []


def test_band_entry_keeps_the_legend_place_and_columns():
    """A legend that gains the band entry keeps its corner, its anchor and its columns."""
    from matplotlib.patches import Patch

    from shockbed.figures import model_studies
    from shockbed.figures.style import legend, legend_place, new_figure

    fig, axes = new_figure(3.5, 2.5)
    ax = axes[0, 0]
    for k in range(3):
        ax.plot([0, 1], [k, k + 1], label=f"line {k}")
    ax.fill_between([0, 1], [0, 1], [1, 2], alpha=0.25, gid="band|x|T4")
    old = legend(ax, loc="lower right", ncols=2, fontsize=6)
    fig.canvas.draw()
    corner = ax.transAxes.inverted().transform(old.get_window_extent().p1)[0]
    model_studies._legend_entry(fig, "input uncertainty")
    new = ax.get_legend()
    assert new is not old and legend_place(new) == ("lower right", 2)
    assert [t.get_text() for t in new.get_texts()][-1] == "input uncertainty"
    assert isinstance(new.legend_handles[-1], Patch)
    fig.canvas.draw()
    assert ax.transAxes.inverted().transform(new.get_window_extent().p1)[0] == \
        pytest.approx(corner, abs=1e-3)        # the right edge stays put
    ax.legend(loc="upper left")                # not drawn by style.legend: place unknown
    with pytest.raises(KeyError, match="style.legend"):
        model_studies._legend_entry(fig, "input uncertainty")
