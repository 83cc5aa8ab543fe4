"""Figures of section 4.3: the end-wall gas pressure T4 (figures 7, 8 and 9-13)."""

from __future__ import annotations

import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.lines import Line2D

from ..constants import PA_PER_BAR
from ._common import (MATERIAL_IDS, DigitisedOverlay, deformable_label, depths_of, find_run,
                      get_run, gid, has_probe, linear_found, metrics_row, note_absent_probe,
                      overpressure_bar, rigid_label, skeleton_speed, tangent_line, text_fact)
from .style import (DEFORMABLE_STYLE, DOUBLE_COLUMN_IN, NOTE_COLOR, OVERPRESSURE_LABEL,
                    PAPER_MODEL, SINGLE_COLUMN_IN, TIME_LABEL, add_note, legend, legend_below,
                    material_color, new_figure, shades, styled)

NEEDS_DIGITISED = "measured: needs digitised data"
RATE_LABEL = "rate dp/dt (bar/ms)"
ORIGIN_LABEL = "origin time (ms)"
DEPTH_LABEL = "layer depth L (mm)"


def t4_vs_depth(runs_ds: dict, metrics_table, materials, *, depths=None, probe: str = "T4",
                figure: int = 7, deformable: dict | None = None, note: str = "",
                digitised=None, t_lim_ms=None):
    """End-wall traces at several depths, one panel per material, with the tangents.

    Parameters
    ----------
    runs_ds : dict
        ``(material, depth_mm) -> xarray.Dataset``.
    metrics_table : pandas.DataFrame or None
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
    deformable : dict, optional
        ``(material, depth_mm) -> Dataset`` of deformable-skeleton runs (beyond the
        paper): each drawn dash-dot in the colour of the rigid trace of its depth, one
        legend entry per stiffness (``skeleton_wave_speed_m_s`` of the run files).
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
    beside = bool(deformable)  # legends go under the axes (more entries)
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 3.5 if beside else 2.6, 1, len(materials),
                           sharey=True)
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
        speeds = []  # stiffnesses of the deformable traces drawn, in order
        absent = []    # depths whose run has no trace of the probe (dropped from the scene)
        for depth, c in zip(ls, colors):
            ds = get_run(runs_ds, mat, depth)
            if not has_probe(ds, probe):
                absent.append((depth, ds))
                continue
            t, dp = overpressure_bar(ds, probe)
            ax.plot(t, dp, color=c, label=f"computed: L = {depth:g} mm",
                    gid=gid("computed", mat, depth, probe))
            dfm = find_run(deformable, mat, depth)
            if dfm is not None and has_probe(dfm, probe):
                c_s = skeleton_speed(dfm)
                td, dpd = overpressure_bar(dfm, probe)
                ax.plot(td, dpd, color=c, **DEFORMABLE_STYLE,
                        label=deformable_label(f"{probe}, L = {depth:g} mm", c_s),
                        gid=gid("deformable", mat, depth, probe))
                speeds += [c_s] if c_s not in speeds else []
            row = metrics_row(metrics_table, mat, depth)
            if linear_found(row):
                tx, ty = tangent_line(row, t, dp)
                (tline,) = ax.plot(tx, ty, color="black", ls="--", lw=0.8,
                                   label="computed: tangent,\nlinear part",
                                   gid=gid("tangent", mat, depth, probe))
                tangent = tangent or tline
            ov.draw(ax, dict(material=mat, depth_mm=depth, probe=probe), units=("ms", "bar"))
        # one tangent entry, after the traces
        handles = [h for h in ax.get_legend_handles_labels()[0]
                   if not str(h.get_gid()).startswith(("tangent", "deformable"))]
        if inline:
            handles = [Line2D([], [], color=material_color(mat),
                              label=rigid_label(f"{probe}\n(shade: L)", bool(speeds)))]
            depth_colorbar(fig, ax, ls, colors, mat)
        elif speeds:  # the rigid traces keep one entry per depth; the model is named once
            handles.insert(0, text_fact(f"solid: {PAPER_MODEL}"))
        # the deformable traces: one line-style entry per stiffness, in the material colour
        handles += [Line2D([], [], color=material_color(mat), **DEFORMABLE_STYLE,
                           label=deformable_label(f"skeleton, {probe}", c_s, sep="\n"))
                    for c_s in speeds]
        if tangent is not None:
            handles.append(tangent)
        if j == 0:
            handles.append(text_fact("paper (text): the linear part\nlengthens with L"))
        if beside:
            legend_below(ax, handles, fontsize=5.5)
        else:
            ax.legend(handles=handles, loc="lower right" if inline else "best",
                      fontsize=5 if inline else 6)
        if absent:
            note_absent_probe(ax, absent[0][1], probe, y=0.9)
            ax.text(0.5, 0.82, "L = " + ", ".join(f"{d:g}" for d, _ in absent) + " mm",
                    transform=ax.transAxes, ha="center", fontsize=6.5, color="0.35")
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
    n = len(depths)
    sm = ScalarMappable(norm=BoundaryNorm(np.arange(n + 1) - 0.5, n), cmap=ListedColormap(colors))
    cb = fig.colorbar(sm, ax=ax, ticks=np.arange(n), fraction=0.08, pad=0.02, aspect=30)
    cb.ax.set_yticklabels([f"{d:g}" for d in depths], fontsize=5)
    cb.ax.tick_params(length=1.5, pad=1)
    cb.set_label(DEPTH_LABEL, fontsize=6)
    cb.ax.set_gid(f"depth_colorbar|{name}")
    return cb


@styled
def fig07(runs_ds: dict, metrics_table, materials=("N1", "N2", "N3"), depths=None, *,
          deformable: dict | None = None, note: str = "", digitised=None, t_lim_ms=None):
    """Figure 7: end-wall T4 for N1-N3 at several depths (see :func:`t4_vs_depth`)."""
    return t4_vs_depth(runs_ds, metrics_table, materials, depths=depths, figure=7,
                       deformable=deformable, note=note, digitised=digitised,
                       t_lim_ms=t_lim_ms)


@styled
def fig08(runs_ds: dict, metrics_table, materials=("N4", "N5"), depths=None, *,
          deformable: dict | None = None, note: str = "", digitised=None, t_lim_ms=None):
    """Figure 8: end-wall T4 for N4 and N5 at several depths (see :func:`t4_vs_depth`)."""
    return t4_vs_depth(runs_ds, metrics_table, materials, depths=depths, figure=8,
                       deformable=deformable, note=note, digitised=digitised,
                       t_lim_ms=t_lim_ms)


@styled
def linear_section_vs_depth(metrics_table, material: str, *, figure: int | None = None,
                            deformable=None, deformable_origin: bool = False,
                            note: str = "", digitised=None):
    """Figures 9-13: the linear part of T4 against the layer depth, for one material.

    Parameters
    ----------
    metrics_table : pandas.DataFrame
        Metrics rows (material, depth_mm, origin_s, slope_Pa_s, linear_found).
    material : str
        Material id N1..N5.
    figure : int, optional
        Paper figure number for matching digitised frames (default 9 + index of N1..N5).
    deformable : pandas.DataFrame, optional
        Metrics rows of deformable-skeleton runs (beyond the paper; the columns of
        :func:`shockbed.metrics.skeleton_metrics`, ``T5_max_time_s`` and
        ``skeleton_wave_speed_m_s``): panel (a) gains the time of the T5 maximum
        against L, one line per stiffness, as in the paper's caption.
    deformable_origin : bool
        Also draw the origin of the linear part of the deformable T4 (small crosses,
        labelled as such). Off by default: those origins jump with L (N2: 0.28 ms at
        84 mm, 1.85 ms at 100 mm), under investigation.
    note : str
        Small grey text under the axes.
    digitised : list of pandas.DataFrame, optional
        Measured points with ``panel`` "a" (x = L mm, y = ms) or "b" (x = L mm,
        y = bar/ms); without them each panel says that measurements need digitising.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: (a) computed origin time of the linear part, (b) computed rate, as
        open points (the paper's rigid model); with ``deformable``, (a) also holds the
        time of the T5 (stress) maximum of the deformable level.
    """
    if figure is None:
        figure = {"N1": 9, "N2": 10, "N3": 11, "N4": 12, "N5": 13}.get(str(material), 0)
    rows = metrics_table[metrics_table["material"].astype(str) == str(material)].sort_values(
        "depth_mm")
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
    dfm = _material_rows(deformable, material)
    beside = dfm is not None
    ax_a.plot(L, origin_ms, label=rigid_label("origin of the linear part of T4", beside),
              gid=gid("computed", material, "origin"), **point)
    ax_b.plot(L, rate, label=rigid_label("rate of the linear part of T4", beside),
              gid=gid("computed", material, "rate"), **point)
    if beside:
        _deformable_series(ax_a, dfm, material, deformable_origin)
    extra = {
        ax_a: text_fact("paper (text): origin after the T5 stress maximum"
                        + ("" if beside else ";\nT5 not computed (rigid skeleton)")),
        ax_b: text_fact("paper (text): computed ≈ measured for L > L*"),
    }
    for ax, panel, units in ((ax_a, "a", ("mm", "ms")), (ax_b, "b", ("mm", "bar/ms"))):
        if not ov.draw(ax, dict(material=material, panel=panel), require=("panel",),
                       units=units):
            ax.text(0.98, 0.04, NEEDS_DIGITISED, transform=ax.transAxes, ha="right",
                    va="bottom", fontsize=6, color=NOTE_COLOR, gid="needs_digitised")
        # the origin rises with L, the rate falls: each legend where its points are not
        legend(ax, [*ax.get_legend_handles_labels()[0], extra[ax]],
               loc="upper left" if ax is ax_a else "upper right", fontsize=6)
    missing = rows[~ok]["depth_mm"].to_numpy(float) if len(rows) else []
    if len(missing):
        ax_b.text(0.02, 0.04, "no linear part found\nat L = "
                  + ", ".join(f"{d:g}" for d in missing) + " mm", transform=ax_b.transAxes,
                  fontsize=6, color=NOTE_COLOR, va="bottom", gid="no_linear")
    ax_a.set_title(f"(a) {material}: origin of the linear part of T4"
                   + (", T5 maximum" if beside else ""))
    ax_b.set_title(f"(b) {material}: end-wall pressure-rise rate")
    ax_a.set_ylabel(ORIGIN_LABEL if not beside else "time (ms)")
    ax_b.set_ylabel(RATE_LABEL)
    ax_b.set_xlabel(DEPTH_LABEL)
    for ax in (ax_a, ax_b):
        ax.margins(x=0.08, y=0.25)
    if beside:  # the legend has five more lines: room above the points for it
        lo, hi = ax_a.get_ylim()
        ax_a.set_ylim(lo, lo + 1.8 * (hi - lo))
    ov.warn_unused()
    add_note(fig, note)
    return fig


def _material_rows(table, material):
    """The rows of ``material`` in a metrics table sorted by depth, or None (no table/rows)."""
    if table is None or len(table) == 0:
        return None
    rows = table[table["material"].astype(str) == str(material)].sort_values("depth_mm")
    return rows if len(rows) else None


def _deformable_series(ax, rows, material, with_origin: bool) -> None:
    """Panel (a) of figures 9-13: the deformable level's T5-maximum times (a line and
    filled points per stiffness, as the paper's solid lines), optionally its origins."""
    c = material_color(material)
    speeds = [skeleton_speed(r) for _, r in rows.iterrows()]
    for c_s in dict.fromkeys(speeds):
        sel = rows[[v == c_s for v in speeds]]
        ax.plot(sel["depth_mm"].to_numpy(float), sel["T5_max_time_s"].to_numpy(float) * 1e3,
                color=c, marker="s", ms=3, **DEFORMABLE_STYLE,
                label=deformable_label("skeleton,\ntime of the T5 maximum", c_s),
                gid=gid("deformable", material, "T5_max", c_s))
        if with_origin:
            ok = np.array([linear_found(r) for _, r in sel.iterrows()], dtype=bool)
            ax.plot(sel["depth_mm"].to_numpy(float)[ok],
                    sel["origin_s"].to_numpy(float)[ok] * 1e3, color=c, marker="x", ms=3.5,
                    ls="none",
                    label=deformable_label("skeleton,\norigin of the linear part of T4",
                                           c_s),
                    gid=gid("deformable", material, "origin", c_s))


def _material_figure(number: int, material: str):
    """Paper figure ``number`` (9-13): :func:`linear_section_vs_depth` for ``material``."""
    def figure(metrics_table, *, deformable=None, note: str = "", digitised=None):
        return linear_section_vs_depth(metrics_table, material, figure=number,
                                       deformable=deformable, note=note, digitised=digitised)

    figure.__name__ = figure.__qualname__ = f"fig{number:02d}"
    figure.__doc__ = (f"Figure {number}: linear part of T4 against L for {material} "
                      "(:func:`linear_section_vs_depth`).")
    return figure


fig09, fig10, fig11, fig12, fig13 = (_material_figure(9 + k, m)
                                     for k, m in enumerate(MATERIAL_IDS))


__all__ = ["t4_vs_depth", "depth_colorbar", "fig07", "fig08", "linear_section_vs_depth",
           "fig09", "fig10", "fig11", "fig12", "fig13"]
