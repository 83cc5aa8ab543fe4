"""Figures of section 4.3: the end-wall gas pressure T4 (figures 7, 8 and 9-13)."""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

from ._common import (PA_PER_BAR, DigitisedOverlay, depths_of, get_run, gid, linear_found,
                      overpressure_bar, runs_row, tangent_line, text_fact)
from .style import (DOUBLE_COLUMN_IN, NOTE_COLOR, OVERPRESSURE_LABEL, SINGLE_COLUMN_IN,
                    TIME_LABEL, add_note, material_color, new_figure, shades, styled)

NEEDS_DIGITISED = "measured: needs digitised data"
RATE_LABEL = "rate dp/dt (bar/ms)"
ORIGIN_LABEL = "origin time (ms)"
DEPTH_LABEL = "layer depth L (mm)"


def t4_vs_depth(runs_ds: dict, runs, materials, *, depths=None, probe: str = "T4",
                figure: int = 7, note: str = "", digitised=None, t_lim_ms=None):
    """End-wall traces at several depths, one panel per material, with the tangents.

    Parameters
    ----------
    runs_ds : dict
        ``(material, depth_mm) -> xarray.Dataset``.
    runs : pandas.DataFrame or None
        Metrics rows (material, depth_mm, origin_s, duration_s, slope_Pa_s,
        linear_found). The dashed tangent of each linear section starts at the trace
        value at ``origin_s`` and rises with ``slope_Pa_s`` over ``duration_s``.
    materials : sequence of str
        One panel each.
    depths : sequence of float or dict, optional
        Depths (mm) to draw, the same for every material, or ``material -> depths``;
        default all depths present in ``runs_ds``.
    probe : str
        Trace (default end-wall ``"T4"``).
    figure : int
        Paper figure number (for matching digitised frames).
    note : str
        Small grey text under the axes.
    digitised : list of pandas.DataFrame, optional
        Digitised measured traces (x ms, y bar overpressure).
    t_lim_ms : (float, float), optional

    Returns
    -------
    matplotlib.figure.Figure
        One axes per material, sharing the overpressure axis.
    """
    materials = list(materials)
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 2.6, 1, len(materials), sharey=True)
    ov = DigitisedOverlay(digitised, figure=figure)
    for j, (ax, mat) in enumerate(zip(axes[0], materials)):
        if isinstance(depths, dict):
            ls = list(depths.get(mat, depths_of(runs_ds, mat)))
        else:
            ls = list(depths) if depths is not None else depths_of(runs_ds, mat)
        tangent = None
        # many depths: a colour bar names the shade of each depth (labels on the curves
        # pile up where the shallow traces rise together)
        inline = len(ls) > 5
        colors = shades(material_color(mat), len(ls))
        for depth, c in zip(ls, colors):
            ds = get_run(runs_ds, mat, depth)
            t, dp = overpressure_bar(ds, probe)
            ax.plot(t, dp, color=c, label=f"computed: L = {depth:g} mm",
                    gid=gid("computed", mat, depth, probe))
            row = runs_row(runs, mat, depth)
            if linear_found(row):
                tx, ty = tangent_line(row, t, dp)
                (tline,) = ax.plot(tx, ty, color="black", ls="--", lw=0.8,
                                   label="computed: tangent,\nlinear part",
                                   gid=gid("tangent", mat, depth, probe))
                tangent = tangent or tline
            ov.draw(ax, dict(material=mat, depth_mm=depth, probe=probe), units=("ms", "bar"))
        # one tangent entry, after the traces
        handles = [h for h in ax.get_legend_handles_labels()[0]
                   if not str(h.get_gid()).startswith("tangent")]
        if inline:
            handles = [Line2D([], [], color=material_color(mat),
                              label=f"computed: {probe}\n(shade: L)")]
            depth_colorbar(fig, ax, ls, colors, mat)
        if tangent is not None:
            handles.append(tangent)
        if j == 0:
            handles.append(text_fact("paper (text): the linear part\nlengthens with L"))
        ax.legend(handles=handles, loc="lower right" if inline else "best",
                  fontsize=5 if inline else 6)
        ax.set_title(f"{mat}: {probe} at the end-wall")
        ax.set_xlabel(TIME_LABEL)
        if j == 0:
            ax.set_ylabel(OVERPRESSURE_LABEL)
        if t_lim_ms is not None:
            ax.set_xlim(*t_lim_ms)
    ov.warn_unused()
    add_note(fig, note)
    return fig


def depth_colorbar(fig, ax, depths, colors, name: str = ""):
    """A discrete colour bar beside ``ax``: one cell and one tick label per depth."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import BoundaryNorm, ListedColormap

    n = len(depths)
    sm = ScalarMappable(norm=BoundaryNorm(np.arange(n + 1) - 0.5, n), cmap=ListedColormap(colors))
    cb = fig.colorbar(sm, ax=ax, ticks=np.arange(n), fraction=0.08, pad=0.02, aspect=30)
    cb.ax.set_yticklabels([f"{d:g}" for d in depths], fontsize=5)
    cb.ax.tick_params(length=1.5, pad=1)
    cb.set_label(DEPTH_LABEL, fontsize=6)
    cb.ax.set_gid(f"depth_colorbar|{name}")
    return cb


@styled
def fig07(runs_ds: dict, runs, materials=("N1", "N2", "N3"), depths=None, *, note: str = "",
          digitised=None, t_lim_ms=None):
    """Figure 7: end-wall T4 for N1-N3 at several depths (see :func:`t4_vs_depth`)."""
    return t4_vs_depth(runs_ds, runs, materials, depths=depths, figure=7, note=note,
                       digitised=digitised, t_lim_ms=t_lim_ms)


@styled
def fig08(runs_ds: dict, runs, materials=("N4", "N5"), depths=None, *, note: str = "",
          digitised=None, t_lim_ms=None):
    """Figure 8: end-wall T4 for N4 and N5 at several depths (see :func:`t4_vs_depth`)."""
    return t4_vs_depth(runs_ds, runs, materials, depths=depths, figure=8, note=note,
                       digitised=digitised, t_lim_ms=t_lim_ms)


@styled
def linear_section_vs_depth(runs, material: str, *, figure: int | None = None,
                            note: str = "", digitised=None):
    """Figures 9-13: the linear part of T4 against the layer depth, for one material.

    Parameters
    ----------
    runs : pandas.DataFrame
        Metrics rows (material, depth_mm, origin_s, slope_Pa_s, linear_found).
    material : str
        Material id N1..N5.
    figure : int, optional
        Paper figure number for matching digitised frames (default 9 + index of N1..N5).
    note : str
        Small grey text under the axes.
    digitised : list of pandas.DataFrame, optional
        Measured points with ``panel`` "a" (x = L mm, y = ms) or "b" (x = L mm,
        y = bar/ms); without them each panel says that measurements need digitising.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: (a) computed origin time of the linear part, (b) computed rate, as
        open points. The paper's T5 (stress) maxima in (a) cannot be computed here.
    """
    if figure is None:
        figure = {"N1": 9, "N2": 10, "N3": 11, "N4": 12, "N5": 13}.get(str(material), 0)
    rows = runs[runs["material"].astype(str) == str(material)].sort_values("depth_mm")
    ok = np.array([linear_found(r) for _, r in rows.iterrows()], dtype=bool)
    good = rows[ok] if len(rows) else rows
    L = good["depth_mm"].to_numpy(float)
    origin_ms = good["origin_s"].to_numpy(float) * 1e3
    rate = good["slope_Pa_s"].to_numpy(float) / PA_PER_BAR / 1e3  # Pa/s -> bar/ms

    fig, axes = new_figure(SINGLE_COLUMN_IN, 4.0, 2, 1, sharex=True)
    ax_a, ax_b = axes[0, 0], axes[1, 0]
    ov = DigitisedOverlay(digitised, figure=figure)
    c = material_color(material)
    point = dict(color=c, marker="o", mfc="white", mec=c, mew=1.0, lw=0.6)
    ax_a.plot(L, origin_ms, label="computed: origin of the linear part of T4",
              gid=gid("computed", material, "origin"), **point)
    ax_b.plot(L, rate, label="computed: rate of the linear part of T4",
              gid=gid("computed", material, "rate"), **point)
    extra = {
        ax_a: text_fact("paper (text): origin after the T5 stress maximum;\n"
                        "T5 not computed (rigid skeleton)"),
        ax_b: text_fact("paper (text): computed ≈ measured for L > L*"),
    }
    for ax, panel, units in ((ax_a, "a", ("mm", "ms")), (ax_b, "b", ("mm", "bar/ms"))):
        if not ov.draw(ax, dict(material=material, panel=panel), require=("panel",),
                       units=units):
            ax.text(0.98, 0.04, NEEDS_DIGITISED, transform=ax.transAxes, ha="right",
                    va="bottom", fontsize=6, color=NOTE_COLOR, gid="needs_digitised")
        # the origin rises with L, the rate falls: each legend where its points are not
        ax.legend(handles=[*ax.get_legend_handles_labels()[0], extra[ax]],
                  loc="upper left" if ax is ax_a else "upper right", fontsize=6)
    missing = rows[~ok]["depth_mm"].to_numpy(float) if len(rows) else []
    if len(missing):
        ax_b.text(0.02, 0.04, "no linear part found\nat L = "
                  + ", ".join(f"{d:g}" for d in missing) + " mm", transform=ax_b.transAxes,
                  fontsize=6, color=NOTE_COLOR, va="bottom", gid="no_linear")
    ax_a.set_title(f"(a) {material}: origin of the linear part of T4")
    ax_b.set_title(f"(b) {material}: end-wall pressure-rise rate")
    ax_a.set_ylabel(ORIGIN_LABEL)
    ax_b.set_ylabel(RATE_LABEL)
    ax_b.set_xlabel(DEPTH_LABEL)
    for ax in (ax_a, ax_b):
        ax.margins(x=0.08, y=0.25)
    ov.warn_unused()
    add_note(fig, note)
    return fig


def fig09(runs, *, note: str = "", digitised=None):
    """Figure 9: linear part of T4 against L for N1 (:func:`linear_section_vs_depth`)."""
    return linear_section_vs_depth(runs, "N1", figure=9, note=note, digitised=digitised)


def fig10(runs, *, note: str = "", digitised=None):
    """Figure 10: linear part of T4 against L for N2 (:func:`linear_section_vs_depth`)."""
    return linear_section_vs_depth(runs, "N2", figure=10, note=note, digitised=digitised)


def fig11(runs, *, note: str = "", digitised=None):
    """Figure 11: linear part of T4 against L for N3 (:func:`linear_section_vs_depth`)."""
    return linear_section_vs_depth(runs, "N3", figure=11, note=note, digitised=digitised)


def fig12(runs, *, note: str = "", digitised=None):
    """Figure 12: linear part of T4 against L for N4 (:func:`linear_section_vs_depth`)."""
    return linear_section_vs_depth(runs, "N4", figure=12, note=note, digitised=digitised)


def fig13(runs, *, note: str = "", digitised=None):
    """Figure 13: linear part of T4 against L for N5 (:func:`linear_section_vs_depth`)."""
    return linear_section_vs_depth(runs, "N5", figure=13, note=note, digitised=digitised)


__all__ = ["t4_vs_depth", "depth_colorbar", "fig07", "fig08", "linear_section_vs_depth",
           "fig09", "fig10", "fig11", "fig12", "fig13"]
