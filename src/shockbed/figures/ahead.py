"""Figures of section 4.1: the gas pressure ahead of the layer (figures 2 and 3)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from ..constants import FIG02_CASES, FIG03_DEPTH_MM, PA_PER_BAR
from ._common import DigitisedOverlay, get_run, gid, has_probe, note_absent_probe, overpressure_bar
from .style import (BAND_COLOR, DOUBLE_COLUMN_IN, OVERPRESSURE_LABEL, SINGLE_COLUMN_IN,
                    TEXT_FACT_COLOR, TIME_LABEL, add_note, legend, material_color, new_figure,
                    styled)

# Section 4.1: measured P_e within P6 +- 3 % at L = 37 +- 2 mm.
CE_BAND = (0.97, 1.03)


@styled
def fig02(runs_ds: dict, cases=FIG02_CASES, *, probe: str = "G", note: str = "",
          digitised=None, t_lim_ms=None):
    """Figure 2: side-wall trace G above the layer, one panel per (material, depth).

    Parameters
    ----------
    runs_ds : dict
        ``(material, depth_mm) -> xarray.Dataset`` in the shared schema.
    cases : sequence of (str, float)
        Panels to draw (default N2 and N4 at L = 22 and 84 mm, as in the paper).
    probe : str
        Probe to plot (default ``"G"``).
    note : str
        Small grey text under the axes (assumptions the figure rests on).
    digitised : list of pandas.DataFrame, optional
        Digitised measured traces (x in ms, y in bar overpressure); drawn as black
        markers only when given.
    t_lim_ms : (float, float), optional
        Time axis limits.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per case. Each shows the computed trace and the rigid-wall value
        P6 - p1 (``ds.attrs["p5"]``), the level the text says G rises towards.
    """
    cases = list(cases)
    ncols = 2 if len(cases) > 1 else 1
    nrows = math.ceil(len(cases) / ncols)
    width = DOUBLE_COLUMN_IN if ncols == 2 else SINGLE_COLUMN_IN
    fig, axes = new_figure(width, 1.9 * nrows + 0.3, nrows, ncols)
    ov = DigitisedOverlay(digitised, figure=2)
    flat = list(axes.flat)
    for ax, (mat, depth) in zip(flat, cases):
        ds = get_run(runs_ds, mat, depth)
        ax.set_title(f"{mat}, L = {depth:g} mm")
        if not has_probe(ds, probe):
            note_absent_probe(ax, ds, probe)
            continue
        t, dp = overpressure_bar(ds, probe)
        ax.plot(t, dp, color=material_color(mat), label=f"computed: {probe}",
                gid=gid("computed", mat, depth, probe))
        p1 = float(ds.attrs["p1"])
        ax.axhline((float(ds.attrs["p5"]) - p1) / PA_PER_BAR, color=TEXT_FACT_COLOR, ls=":",
                   lw=0.8, label="paper (text): G rises towards P₆\n(line: rigid-wall P₆ − p₁)",
                   gid=gid("P6", mat, depth))
        ov.draw(ax, dict(material=mat, depth_mm=depth, probe=probe), units=("ms", "bar"))
        ax.set_xlabel(TIME_LABEL)
        ax.set_ylabel(OVERPRESSURE_LABEL)
        if t_lim_ms is not None:
            ax.set_xlim(*t_lim_ms)
        if ax is flat[0]:
            ax.legend(loc="lower right")
    for ax in flat[len(cases):]:
        fig.delaxes(ax)
    ov.warn_unused()
    add_note(fig, note)
    return fig


@styled
def fig03(metrics_table, sweep=None, *, depth_mm: float = float(FIG03_DEPTH_MM),
          depth_tol_mm: float = 2.0, note: str = "", digitised=None):
    """Figure 3: reflection coefficients C_R and C_E against the permeability f.

    Parameters
    ----------
    metrics_table : pandas.DataFrame
        Metrics rows (columns material, depth_mm, f_mm2, C_R, C_E); the rows within
        ``depth_tol_mm`` of ``depth_mm`` are drawn, the nearest one per material.
    sweep : pandas.DataFrame, optional
        Synthetic permeability sweep with columns f_mm2, C_R (and optionally C_E),
        drawn as lines.
    depth_mm, depth_tol_mm : float
        Layer depth of the figure (the paper's L = 37 +- 2 mm).
    note : str
        Small grey text under the axes.
    digitised : list of pandas.DataFrame, optional
        Digitised measured coefficients (x = f in mm², y dimensionless).

    Returns
    -------
    matplotlib.figure.Figure
        One axes (log f). The shaded band is the text's measured range of C_E
        (P6 +- 3 %); there are no measured points unless ``digitised`` is given.
    """
    fig, axes = new_figure(SINGLE_COLUMN_IN, 2.7)
    ax = axes[0, 0]
    ov = DigitisedOverlay(digitised, figure=3)
    ax.axhspan(*CE_BAND, color=BAND_COLOR, alpha=0.25, lw=0,
               label="experiment (text): $C_E$ within $P_6$ ± 3 %", gid="CE_band")
    ys = [*CE_BAND]
    if sweep is not None and len(sweep):
        s = sweep.sort_values("f_mm2")
        ax.plot(s["f_mm2"].to_numpy(float), s["C_R"].to_numpy(float), color="black",
                label="computed: $C_R(f)$, permeability sweep", gid="sweep|C_R")
        ys += list(s["C_R"].to_numpy(float))
        if "C_E" in s:
            ax.plot(s["f_mm2"].to_numpy(float), s["C_E"].to_numpy(float), color="black",
                    ls="--", lw=0.8, label="computed: $C_E(f)$, sweep", gid="sweep|C_E")
            ys += list(s["C_E"].to_numpy(float))
    rows = _rows_at_depth(metrics_table, depth_mm, depth_tol_mm)
    f_max = float(rows["f_mm2"].astype(float).max()) if len(rows) else np.nan
    for _, row in rows.iterrows():
        mat, f = str(row["material"]), float(row["f_mm2"])
        c = material_color(mat)
        for coef, marker in (("C_R", "o"), ("C_E", "s")):
            if coef in row and np.isfinite(float(row[coef])):
                ax.plot([f], [float(row[coef])], marker=marker, mfc="white", mec=c, mew=1.0,
                        ls="none", label="_nolegend_",
                        gid=gid("computed", mat, float(row["depth_mm"]), coef))
                ys.append(float(row[coef]))
        if np.isfinite(float(row.get("C_R", np.nan))):
            right = f >= f_max  # keep the label of the most permeable inside the axes
            ax.annotate(mat, (f, float(row["C_R"])), xytext=(-4 if right else 4, -9),
                        textcoords="offset points", ha="right" if right else "left",
                        color=c, fontsize=6.5)
    ov.draw(ax, dict(depth_mm=depth_mm), units=("mm2", ""))
    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Line2D([], [], marker="o", mfc="white", mec="0.2", ls="none",
               label=f"computed: $C_R$, materials N1–N5 (L = {depth_mm:g} mm)"),
        Line2D([], [], marker="s", mfc="white", mec="0.2", ls="none",
               label="computed: $C_E$, materials N1–N5"),
    ]
    ax.set_xscale("log")
    ax.set_xlabel("permeability f (mm²)")
    ax.set_ylabel("coefficient $C_R$, $C_E$ (–)")
    finite = [y for y in ys if np.isfinite(y)]
    ax.set_ylim(min(0.0, min(finite) - 0.05), max(1.12, max(finite) + 0.05))
    legend(ax, handles, loc="lower left", fontsize=6)
    ov.warn_unused()
    add_note(fig, note)
    return fig


def _rows_at_depth(metrics_table, depth_mm: float, tol_mm: float):
    """The row nearest ``depth_mm`` (within ``tol_mm``) of each material."""
    if metrics_table is None or len(metrics_table) == 0:
        return metrics_table.iloc[0:0] if metrics_table is not None else _empty()
    err = (metrics_table["depth_mm"].astype(float) - depth_mm).abs()
    near = metrics_table.assign(_err=err)[err <= tol_mm]
    idx = near.groupby(near["material"].astype(str))["_err"].idxmin()
    return near.loc[idx.values].drop(columns="_err").sort_values("material")


def _empty():
    """A metrics table with no rows (figure 3 without runs)."""
    return pd.DataFrame(columns=["material", "depth_mm", "f_mm2", "C_R", "C_E"])


__all__ = ["fig02", "fig03", "FIG02_CASES", "CE_BAND"]
