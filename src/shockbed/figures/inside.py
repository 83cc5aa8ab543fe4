"""Figures of sections 4.2-4.3: the gas pressure inside the layer (figures 4, 5 and 6)."""

from __future__ import annotations

import numpy as np
from matplotlib import patheffects

from ._common import (MATERIAL_IDS, PA_PER_BAR, DigitisedOverlay, get_run, gid, has_probe,
                      overpressure_bar, probe_x_mm, text_fact)
from .style import (DOUBLE_COLUMN_IN, FIELD_CMAP, OVERPRESSURE_LABEL, TEXT_FACT_COLOR,
                    TIME_LABEL, add_note, material_color, new_figure, styled)

# Section 4.2: "P_e ~ 2.3 bar" inside N2, "only half of this value" inside long N4
# (read as overpressures, see notes/physics.md section 1).
#: the text's levels (bar), panel, label and reading: "gauge" (an overpressure, the
#: equilibrium value P5) or "absolute" (drawn at level - p1); claims S2 and S2a
FIG05_REFERENCES = ((2.3, "N2", "paper (text), gauge: $P_e$ ≈ 2.3 bar", "gauge"),
                    (1.15, "N4", "paper (text), gauge: about half", "gauge"),
                    (2.3, "N2", "paper (text), absolute: 2.3 bar", "absolute"),
                    (1.15, "N4", "paper (text), absolute: about half", "absolute"))
_READING_STYLE = {"gauge": ":", "absolute": "-."}
NOT_MODELLED = "compaction wave and T5 (stress) not computed\nby this rigid-skeleton model"


@styled
def fig04(runs_ds: dict, depth: float = 138, *, materials=MATERIAL_IDS,
          probes=("T1", "T2", "T3"), note: str = "", digitised=None, t_lim_ms=None):
    """Figure 4: side-wall traces T1-T3 inside the layer for all materials at L = ``depth``.

    Parameters
    ----------
    runs_ds : dict
        ``(material, depth_mm) -> xarray.Dataset``.
    depth : float
        Layer depth in mm (paper: 138).
    materials, probes : sequences of str
        Lines per panel (one colour per material) and panels (one per probe).
    note : str
        Small grey text under the axes.
    digitised : list of pandas.DataFrame, optional
        Digitised mean measured traces (x ms, y bar overpressure).
    t_lim_ms : (float, float), optional

    Returns
    -------
    matplotlib.figure.Figure
        One axes per probe, sharing the overpressure axis.
    """
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 2.5, 1, len(probes), sharey=True)
    ov = DigitisedOverlay(digitised, figure=4)
    for j, (ax, probe) in enumerate(zip(axes[0], probes)):
        x_mm = None
        for mat in materials:
            ds = get_run(runs_ds, mat, depth)
            if not has_probe(ds, probe):
                continue
            t, dp = overpressure_bar(ds, probe)
            f = ds.attrs.get("f_mm2")
            lab = f"computed: {mat}" + (f" (f = {float(f):.2g} mm²)" if f is not None else "")
            ax.plot(t, dp, color=material_color(mat), label=lab,
                    gid=gid("computed", mat, depth, probe))
            x_mm = probe_x_mm(ds, probe)
            ov.draw(ax, dict(material=mat, depth_mm=depth, probe=probe), units=("ms", "bar"))
        where = f", x = {x_mm:.0f} mm" if x_mm is not None else " (not inside the layer)"
        ax.set_title(f"{probe}{where}, L = {depth:g} mm")
        ax.set_xlabel(TIME_LABEL)
        if j == 0:
            ax.set_ylabel(OVERPRESSURE_LABEL)
        if t_lim_ms is not None:
            ax.set_xlim(*t_lim_ms)
    handles, _ = axes[0, 0].get_legend_handles_labels()
    handles.append(text_fact("paper (text): T1–T3 smooth, a spreading\n"
                             "compression fan; computed ≈ measured"))
    measured = [h for a in axes[0] for h in a.get_lines() if h.get_label().startswith("measured")]
    if measured and measured[0] not in handles:
        handles.append(measured[0])
    axes[0, 0].legend(handles=handles, loc="best", fontsize=6)
    ov.warn_unused()
    add_note(fig, note)
    return fig


@styled
def fig05(runs_ds: dict, depth: float = 138, *, materials=("N2", "N4"), probes=("T3", "T4"),
          references=FIG05_REFERENCES, note: str = "", digitised=None, t_lim_ms=None):
    """Figure 5: T3 (side-wall, 18 mm from the end-wall) and T4 (end-wall) for N2 and N4.

    Parameters
    ----------
    runs_ds : dict
        ``(material, depth_mm) -> xarray.Dataset``.
    depth : float
        Layer depth in mm (paper: 138).
    materials, probes : sequences of str
        Panels (one per material) and lines (T4 solid, T3 dashed).
    references : sequence of (float, str, str, str)
        Text-quoted levels ``(bar, material panel, label, reading)``; default the text's
        P_e ~ 2.3 bar for N2 and "about half" (1.15 bar) for N4 under both readings:
        ``"gauge"`` (drawn as that overpressure) and ``"absolute"`` (drawn at level - p1).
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
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 2.6, 1, len(materials), sharey=True)
    ov = DigitisedOverlay(digitised, figure=5)
    styles = {"T4": "-", "T3": "--"}
    for j, (ax, mat) in enumerate(zip(axes[0], materials)):
        ds = get_run(runs_ds, mat, depth)
        for probe in probes:
            if not has_probe(ds, probe):
                continue
            t, dp = overpressure_bar(ds, probe)
            ax.plot(t, dp, color=material_color(mat), ls=styles.get(probe, ":"),
                    label=f"computed: {probe} (x = {probe_x_mm(ds, probe):.0f} mm)",
                    gid=gid("computed", mat, depth, probe))
            ov.draw(ax, dict(material=mat, depth_mm=depth, probe=probe), units=("ms", "bar"))
        for level, ref_mat, label, reading in references:
            if str(ref_mat) == str(mat):
                y = level - (float(ds.attrs["p1"]) / PA_PER_BAR if reading == "absolute" else 0)
                ax.axhline(y, color=TEXT_FACT_COLOR, ls=_READING_STYLE[reading], lw=0.9,
                           label=label, gid=gid("text", mat, reading, level))
        ax.legend(handles=[*ax.get_legend_handles_labels()[0],
                           text_fact("paper (text): measured T4 spike > 2× T3\n"
                                     "(compaction wave) — not in this model")],
                  loc="best", fontsize=6)
        ax.set_title(f"{mat}, L = {depth:g} mm")
        ax.set_xlabel(TIME_LABEL)
        if j == 0:
            ax.set_ylabel(OVERPRESSURE_LABEL)
        if t_lim_ms is not None:
            ax.set_xlim(*t_lim_ms)
    ov.warn_unused()
    add_note(fig, note)
    return fig


def first_arrival(ds, frac: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Computed wave path: first time the overpressure at each x exceeds ``frac``*(p2 - p1).

    Parameters
    ----------
    ds : xarray.Dataset
        With ``pressure_field(time_field, x)`` and attrs p1, p2.
    frac : float
        Threshold as a fraction of the incident-shock overpressure.

    Returns
    -------
    (x_mm, t_ms) : numpy arrays
        ``t_ms`` is NaN where the threshold is never exceeded or is already exceeded at
        the first stored time (arrival outside the stored window). Inside the layer the
        path is the transmitted wave, above it the incident shock.
    """
    pf = ds["pressure_field"].transpose("time_field", "x")
    t = np.asarray(ds["time_field"].values, dtype=float) * 1e3
    x = np.asarray(ds["x"].values, dtype=float) * 1e3
    above = (np.asarray(pf.values, dtype=float) - float(ds.attrs["p1"])) > (
        frac * (float(ds.attrs["p2"]) - float(ds.attrs["p1"])))
    idx = above.argmax(axis=0)
    ok = above.any(axis=0) & (idx > 0)
    return x, np.where(ok, t[idx], np.nan)


@styled
def fig06(field_ds: dict, *, materials=("N2", "N4"), threshold: float = 0.05,
          note: str = "", digitised=None):
    """Figure 6: x-t wave diagrams of the overpressure and the end-wall trace T4.

    Parameters
    ----------
    field_ds : dict
        ``material -> xarray.Dataset`` with ``pressure_field(time_field, x)`` (paper:
        L = 138 mm); the T4 trace comes from ``pressure`` when the Dataset has it, else
        from the field at the x nearest the end-wall.
    materials : sequence of str
        Columns of the figure.
    threshold : float
        Fraction of p2 - p1 defining the drawn wave path (see :func:`first_arrival`).
    note : str
        Small grey text under the axes.
    digitised : list of pandas.DataFrame, optional
        Digitised points: ``panel="wave"`` (x = t ms, y = x mm) on the diagrams, probe or
        panel ``"T4"`` (ms, bar overpressure) on the traces.

    Returns
    -------
    matplotlib.figure.Figure
        ``2 * len(materials)`` axes (diagrams on top, T4 traces below) plus one
        colour-bar axes. The compaction wave and T5 are not drawn: this model has no
        moving skeleton and no stress.
    """
    n = len(materials)
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 4.6, 2, n, sharex="col",
                           gridspec_kw=dict(height_ratios=[2.1, 1.0]))
    for ax in axes[1, 1:]:
        ax.sharey(axes[1, 0])  # T4 traces on one scale, to compare materials
    ov = DigitisedOverlay(digitised, figure=6)
    fields = {m: field_ds[m] for m in materials}
    dps = {m: (ds["pressure_field"].transpose("time_field", "x").values - float(ds.attrs["p1"]))
           / PA_PER_BAR for m, ds in fields.items()}
    vmin = min(0.0, min(float(np.nanmin(v)) for v in dps.values()))
    vmax = max(float(np.nanmax(v)) for v in dps.values())
    mesh = None
    for j, mat in enumerate(materials):
        ds, top, bottom = fields[mat], axes[0, j], axes[1, j]
        t = np.asarray(ds["time_field"].values, dtype=float) * 1e3
        x = np.asarray(ds["x"].values, dtype=float) * 1e3
        mesh = top.pcolormesh(t, x, dps[mat].T, shading="nearest", cmap=FIELD_CMAP,
                              vmin=vmin, vmax=vmax, rasterized=True, gid=gid("field", mat))
        xs, ts = first_arrival(ds, threshold)
        top.plot(ts, xs, color="white", ls=":", lw=1.4,
                 path_effects=[patheffects.withStroke(linewidth=2.4, foreground="black")],
                 label=f"computed: first p − p₁ > {threshold:.0%} of p₂ − p₁",
                 gid=gid("path", mat))
        depth = ds.attrs.get("depth_mm")
        if depth is not None:
            top.axhline(float(depth), color="white", lw=0.7, ls="--",
                        label="layer surface x = L", gid=gid("surface", mat))
        top.set_ylim(x.min(), x.max())
        top.set_title(f"{mat}" + (f", L = {float(depth):g} mm" if depth is not None else ""))
        top.set_ylabel("distance from end-wall x (mm)")
        top.text(0.98, 0.03, NOT_MODELLED, transform=top.transAxes, ha="right", va="bottom",
                 fontsize=6, color="black",
                 bbox=dict(boxstyle="round,pad=0.25", fc="white", ec="none", alpha=0.8))
        ov.draw(top, dict(material=mat, panel="wave"), require=("panel",), units=("ms", "mm"))
        leg = top.legend(loc="upper left", fontsize=6, frameon=True, framealpha=0.85,
                         edgecolor="none")
        leg.set_gid("legend")

        tt, dp = _t4_trace(ds)
        bottom.plot(tt, dp, color=material_color(mat), label="computed: T4 (end-wall)",
                    gid=gid("computed", mat, depth, "T4"))
        ov.draw(bottom, dict(material=mat, probe="T4", panel="T4"), units=("ms", "bar"))
        bottom.legend(handles=[*bottom.get_legend_handles_labels()[0],
                               text_fact("paper (text): measured T4/T5 show the\n"
                                         "compaction-wave spike (not modelled)")],
                      loc="lower right", fontsize=6)
        bottom.set_xlabel(TIME_LABEL)
        bottom.set_ylabel(OVERPRESSURE_LABEL)
        bottom.set_xlim(t.min(), t.max())
    cb = fig.colorbar(mesh, ax=list(axes[0]), location="top", shrink=0.5, aspect=40, pad=0.02)
    cb.set_label(OVERPRESSURE_LABEL)
    ov.warn_unused()
    add_note(fig, note)
    return fig


def _t4_trace(ds):
    if "pressure" in ds and has_probe(ds, "T4"):
        return overpressure_bar(ds, "T4")
    pf = ds["pressure_field"].transpose("time_field", "x")
    i = int(np.argmin(np.abs(np.asarray(ds["x"].values, dtype=float))))
    t = np.asarray(ds["time_field"].values, dtype=float) * 1e3
    return t, (np.asarray(pf.values[:, i], dtype=float) - float(ds.attrs["p1"])) / PA_PER_BAR


__all__ = ["fig04", "fig05", "fig06", "first_arrival", "FIG05_REFERENCES"]
