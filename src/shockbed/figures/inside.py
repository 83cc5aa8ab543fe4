"""Figures of sections 4.2-4.3: the gas pressure inside the layer (figures 4, 5 and 6)."""

from __future__ import annotations

import numpy as np
from matplotlib import patheffects

from ..constants import DEEP_DEPTH_MM, PA_PER_BAR
from ._common import (MATERIAL_IDS, DigitisedOverlay, deformable_label, find_run,
                      absent_probe_text, get_run, gid, has_probe, note_absent_probe,
                      overpressure_bar, probe_x_mm, rigid_label, skeleton_speed, text_fact)
from .style import (BEYOND_PAPER, DEFORMABLE_STYLE, DOUBLE_COLUMN_IN, FIELD_CMAP,
                    OVERPRESSURE_LABEL, PAPER_MODEL, T5_STYLE, TEXT_FACT_COLOR, TIME_LABEL,
                    add_note, legend, legend_below, material_color, new_figure, styled)

# Section 4.2: "P_e ~ 2.3 bar" inside N2, "only half of this value" inside long N4; the
# text does not say whether it reads gauge or absolute pressure (docs/model.md, Assumptions).
#: the text's levels (bar), panel, label and reading: "gauge" (an overpressure, the
#: equilibrium value P5) or "absolute" (drawn at level - p1); claims S2 and S2a
FIG05_REFERENCES = ((2.3, "N2", "paper (text), gauge: $P_e$ ≈ 2.3 bar", "gauge"),
                    (1.15, "N4", "paper (text), gauge: about half", "gauge"),
                    (2.3, "N2", "paper (text), absolute: 2.3 bar", "absolute"),
                    (1.15, "N4", "paper (text), absolute: about half", "absolute"))
_READING_STYLE = {"gauge": ":", "absolute": "-."}
COMPACTION_COLOR = "#E69F00"  # Okabe-Ito orange: stands out on viridis
NOT_MODELLED = "compaction wave and T5 (stress) not computed\nby this rigid-skeleton model"


@styled
def fig04(runs_ds: dict, depth: float = DEEP_DEPTH_MM, *, materials=MATERIAL_IDS,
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
        x_mm, dropped = None, None
        for mat in materials:
            ds = get_run(runs_ds, mat, depth)
            if not has_probe(ds, probe):
                if "not covered" not in absent_probe_text(ds, probe):
                    dropped = ds
                continue
            t, dp = overpressure_bar(ds, probe)
            f = ds.attrs.get("f_mm2")
            lab = f"computed: {mat}" + (f" (f = {float(f):.2g} mm²)" if f is not None else "")
            ax.plot(t, dp, color=material_color(mat), label=lab,
                    gid=gid("computed", mat, depth, probe))
            x_mm = probe_x_mm(ds, probe)
            ov.draw(ax, dict(material=mat, depth_mm=depth, probe=probe), units=("ms", "bar"))
        where = f", x = {x_mm:.0f} mm" if x_mm is not None else " (not inside the layer)"
        if dropped is not None:
            note_absent_probe(ax, dropped, probe, y=0.9)
            where = f", x = {x_mm:.0f} mm" if x_mm is not None else " (dropped)"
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
def fig05(runs_ds: dict, depth: float = DEEP_DEPTH_MM, *, materials=("N2", "N4"),
          probes=("T3", "T4"), references=FIG05_REFERENCES, deformable: dict | None = None,
          note: str = "", digitised=None, t_lim_ms=None):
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
    deformable : dict, optional
        ``(material, depth_mm) -> Dataset`` of deformable-skeleton runs (beyond the
        paper): their T4 is drawn dash-dot beside the paper's rigid model, labelled with
        the run's assumed ``skeleton_wave_speed_m_s``. Without it, the rigid model alone.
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
    beside = bool(deformable)  # legends go under the axes: more entries, rising traces
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 3.7 if beside else 2.6, 1, len(materials),
                           sharey=True)
    ov = DigitisedOverlay(digitised, figure=5)
    styles = {"T4": "-", "T3": "--"}
    for j, (ax, mat) in enumerate(zip(axes[0], materials)):
        ds = get_run(runs_ds, mat, depth)
        dfm = find_run(deformable, mat, depth)
        for k, probe in enumerate(probes):
            if not has_probe(ds, probe):
                if "not covered" not in absent_probe_text(ds, probe):
                    note_absent_probe(ax, ds, probe, y=0.92 - 0.08 * k)
                continue
            t, dp = overpressure_bar(ds, probe)
            ax.plot(t, dp, color=material_color(mat), ls=styles.get(probe, ":"),
                    label=rigid_label(f"{probe} (x = {probe_x_mm(ds, probe):.0f} mm)",
                                      dfm is not None),
                    gid=gid("computed", mat, depth, probe))
            ov.draw(ax, dict(material=mat, depth_mm=depth, probe=probe), units=("ms", "bar"))
        if dfm is not None and has_probe(dfm, "T4"):
            t, dp = overpressure_bar(dfm, "T4")
            ax.plot(t, dp, color=material_color(mat), **DEFORMABLE_STYLE,
                    label=deformable_label("skeleton, T4", skeleton_speed(dfm), sep="\n"),
                    gid=gid("deformable", mat, depth, "T4"))
        for level, ref_mat, label, reading in references:
            if str(ref_mat) == str(mat):
                y = level - (float(ds.attrs["p1"]) / PA_PER_BAR if reading == "absolute" else 0)
                ax.axhline(y, color=TEXT_FACT_COLOR, ls=_READING_STYLE[reading], lw=0.9,
                           label=label, gid=gid("text", mat, reading, level))
        spike = ("paper (text): measured T4 spike > 2× T3\n(compaction wave)"
                 + ("" if dfm is not None else " — not in this model"))
        handles = [*ax.get_legend_handles_labels()[0], text_fact(spike)]
        if beside:
            legend_below(ax, handles)
        else:
            legend(ax, handles, loc="best", fontsize=6)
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
    return x, _first_time(above, t)


def _first_time(above: np.ndarray, t: np.ndarray, where=True) -> np.ndarray:
    """Per column of ``above`` (time, x), the first time it holds; NaN where it never
    does, already does at the first stored time, or ``where`` is False."""
    idx = above.argmax(axis=0)
    ok = above.any(axis=0) & (idx > 0) & where
    return np.where(ok, t[idx], np.nan)


def compaction_front(ds, frac: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Compaction-wave path: first time |eps - eps0| at each x exceeds a threshold.

    eps0 is the porosity at the first stored time (the layer at rest, before the
    incident shock reaches it). The threshold is ``frac`` times the typical largest
    change inside the layer: the median over its cells (eps0 < 1) of max_t |eps - eps0|.
    A fraction of the change itself, not a fixed strain, so that the same rule finds the
    front at any skeleton stiffness (the strain scales as 1 / c_s^2); the median, not the
    maximum, because the cell at the end-wall and the cells the grains leave at the
    surface change far more (up to 0.5) than the bulk; 5 % as for the transmitted wave
    (:func:`first_arrival`) and the arrivals of :func:`shockbed.metrics.skeleton_metrics`.

    Parameters
    ----------
    ds : xarray.Dataset
        A deformable-skeleton run with ``porosity_field(time_field, x)``.
    frac : float
        Threshold as a fraction of the layer's typical largest porosity change.

    Returns
    -------
    (x_mm, t_ms) : numpy arrays
        ``t_ms`` is NaN outside the layer, where the threshold is never exceeded, or where
        it is already exceeded at the first stored time.
    """
    if "porosity_field" not in ds.variables:
        raise KeyError(f"run {ds.attrs.get('material')}/{ds.attrs.get('depth_mm')} mm has no "
                       "porosity_field (a deformable run with output.field=true)")
    ef = np.asarray(ds["porosity_field"].transpose("time_field", "x").values, dtype=float)
    t = np.asarray(ds["time_field"].values, dtype=float) * 1e3
    x = np.asarray(ds["x"].values, dtype=float) * 1e3
    change = np.abs(ef - ef[0])
    layer = ef[0] < 1.0
    scale = float(np.median(change[:, layer].max(axis=0))) if layer.any() else 0.0
    return x, _first_time(change > frac * scale, t, where=layer & (scale > 0))


@styled
def fig06(field_ds: dict, *, materials=("N2", "N4"), threshold: float = 0.05,
          field_deformable: dict | None = None, note: str = "", digitised=None):
    """Figure 6: x-t wave diagrams of the overpressure and the end-wall traces T4 (and T5).

    Parameters
    ----------
    field_ds : dict
        ``material -> xarray.Dataset`` with ``pressure_field(time_field, x)`` (paper:
        L = 138 mm); the T4 trace comes from ``pressure`` when the Dataset has it, else
        from the field at the x nearest the end-wall.
    materials : sequence of str
        Columns of the figure.
    threshold : float
        Fraction of p2 - p1 defining the drawn transmitted-wave path (see
        :func:`first_arrival`), and of the typical porosity change defining the
        compaction path (:func:`compaction_front`).
    field_deformable : dict, optional
        ``material -> Dataset`` of deformable-skeleton field runs (beyond the paper) with
        ``porosity_field`` and ``pressure_field``. Adds, per material, their wave diagram
        with the transmitted-wave and compaction-wave paths, their T4 beside the rigid
        one, and their end-wall stress T5 (``wall_stress``) under T4.
    note : str
        Small grey text under the axes.
    digitised : list of pandas.DataFrame, optional
        Digitised points: ``panel="wave"`` (x = t ms, y = x mm) on the diagrams, probe or
        panel ``"T4"`` (ms, bar overpressure) on the traces.

    Returns
    -------
    matplotlib.figure.Figure
        Without ``field_deformable``: ``2 * len(materials)`` axes (diagrams on top, T4
        below; the rigid model has no compaction wave and no stress) plus a colour bar.
        With it: four rows (rigid diagram, deformable diagram, T4, T5) plus a colour bar.
    """
    n = len(materials)
    dfm = None
    if field_deformable:
        missing = [m for m in materials if m not in field_deformable]
        if missing:
            raise KeyError(f"field_deformable lacks {missing}; has {sorted(field_deformable)}")
        dfm = {m: field_deformable[m] for m in materials}
    if dfm is None:
        fig, axes = new_figure(DOUBLE_COLUMN_IN, 4.6, 2, n, sharex="col",
                               gridspec_kw=dict(height_ratios=[2.1, 1.0]))
        diagrams, t4_axes, t5_axes = axes[:1], axes[1], None
    else:
        fig, axes = new_figure(DOUBLE_COLUMN_IN, 8.2, 4, n, sharex="col",
                               gridspec_kw=dict(height_ratios=[2.0, 2.0, 1.1, 1.1]))
        diagrams, t4_axes, t5_axes = axes[:2], axes[2], axes[3]
        for ax in t5_axes[1:]:
            ax.sharey(t5_axes[0])
    for ax in t4_axes[1:]:
        ax.sharey(t4_axes[0])  # T4 traces on one scale, to compare materials
    ov = DigitisedOverlay(digitised, figure=6)
    fields = {m: field_ds[m] for m in materials}
    rows = [fields] + ([dfm] if dfm else [])
    dps = [{m: (ds["pressure_field"].transpose("time_field", "x").values
                - float(ds.attrs["p1"])) / PA_PER_BAR for m, ds in row.items()} for row in rows]
    vmin = min(0.0, min(float(np.nanmin(v)) for d in dps for v in d.values()))
    vmax = max(float(np.nanmax(v)) for d in dps for v in d.values())
    mesh = None
    for j, mat in enumerate(materials):
        for r, (row, dp) in enumerate(zip(rows, dps)):
            ds, top = row[mat], diagrams[r, j]
            deformable = r == 1
            mesh = _wave_diagram(top, ds, dp[mat], mat, threshold, vmin, vmax,
                                 deformable=deformable, beside=dfm is not None)
            if not deformable:
                ov.draw(top, dict(material=mat, panel="wave"), require=("panel",),
                        units=("ms", "mm"))
            leg = top.legend(loc="upper left", fontsize=6, frameon=True, framealpha=0.85,
                             edgecolor="none")
            leg.set_gid("legend")

        ds, depth = fields[mat], fields[mat].attrs.get("depth_mm")
        bottom = t4_axes[j]
        tt, dp = _t4_trace(ds)
        bottom.plot(tt, dp, color=material_color(mat),
                    label=rigid_label("T4 (end-wall)", dfm is not None),
                    gid=gid("computed", mat, depth, "T4"))
        ov.draw(bottom, dict(material=mat, probe="T4", panel="T4"), units=("ms", "bar"))
        if dfm is None:
            bottom.legend(handles=[*bottom.get_legend_handles_labels()[0],
                                   text_fact("paper (text): measured T4/T5 show the\n"
                                             "compaction-wave spike (not modelled)")],
                          loc="lower right", fontsize=6)
            _time_axis(bottom, ds)
            continue
        d = dfm[mat]
        c_s = skeleton_speed(d)
        tt, dp = _t4_trace(d)
        bottom.plot(tt, dp, color=material_color(mat), **DEFORMABLE_STYLE,
                    label=deformable_label("skeleton, T4", c_s, sep="\n"),
                    gid=gid("deformable", mat, depth, "T4"))
        bottom.legend(loc="upper left", fontsize=6)
        bottom.set_ylabel("T4: p − p₁ (bar)")  # short: the rows below are low
        t5 = t5_axes[j]
        t5.plot(np.asarray(d["time"].values, dtype=float) * 1e3,
                (np.asarray(d["wall_stress"].values, dtype=float) - float(d.attrs["p1"]))
                / PA_PER_BAR, color=material_color(mat), **T5_STYLE,
                label=deformable_label("skeleton, T5 (end-wall\nstress, gas + grains)", c_s,
                                       sep="\n"),
                gid=gid("deformable", mat, depth, "T5"))
        t5.legend(handles=[*t5.get_legend_handles_labels()[0],
                           text_fact("paper (text): T5 peaks, then falls until\n"
                                     "T4 and T5 read the same $P_e$ ≈ $P_5$")],
                  loc="upper right", fontsize=6, frameon=True, framealpha=0.85,
                  edgecolor="none")
        t5.set_ylabel("T5: stress − p₁ (bar)")
        _time_axis(t5, ds)
    if t5_axes is not None:  # head room for the legends above the stress traces
        lo, hi = t5_axes[0].get_ylim()
        t5_axes[0].set_ylim(lo, lo + 1.7 * (hi - lo))
    cb = fig.colorbar(mesh, ax=list(diagrams[0]), location="top", shrink=0.5, aspect=40,
                      pad=0.02)
    cb.set_label(OVERPRESSURE_LABEL)
    ov.warn_unused()
    add_note(fig, note)
    return fig


def _time_axis(ax, ds):
    t = np.asarray(ds["time_field"].values, dtype=float) * 1e3
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(ax.get_ylabel() or OVERPRESSURE_LABEL)
    ax.set_xlim(t.min(), t.max())


def _wave_diagram(ax, ds, dp, mat, threshold, vmin, vmax, *, deformable: bool, beside: bool):
    """One x-t diagram: the overpressure field, the transmitted-wave path, for a
    deformable run the compaction-wave path; returns the colour mesh."""
    t = np.asarray(ds["time_field"].values, dtype=float) * 1e3
    x = np.asarray(ds["x"].values, dtype=float) * 1e3
    kind = "deformable" if deformable else "field"
    mesh = ax.pcolormesh(t, x, dp.T, shading="nearest", cmap=FIELD_CMAP, vmin=vmin, vmax=vmax,
                         rasterized=True, gid=gid(kind, mat))
    stroke = [patheffects.withStroke(linewidth=2.4, foreground="black")]
    xs, ts = first_arrival(ds, threshold)
    ax.plot(ts, xs, color="white", ls=":", lw=1.4, path_effects=stroke,
            label=f"transmitted wave: first p − p₁ > {threshold:.0%} of p₂ − p₁",
            gid=gid("path" if not deformable else "path_deformable", mat))
    depth = ds.attrs.get("depth_mm")
    if deformable:
        xc, tc = compaction_front(ds, threshold)
        ax.plot(tc, xc, color=COMPACTION_COLOR, ls="--", lw=1.3, path_effects=stroke,
                label=f"compaction wave: first |ε − ε₀| > {threshold:.0%} of its\n"
                      "typical maximum in the layer",
                gid=gid("compaction", mat))
    if depth is not None:
        ax.axhline(float(depth), color="white", lw=0.7, ls="--", label="layer surface x = L",
                   gid=gid("surface" if not deformable else "surface_deformable", mat))
    ax.set_ylim(x.min(), x.max())
    where = f", L = {float(depth):g} mm" if depth is not None else ""
    if deformable:
        ax.set_title(f"{mat}{where}: deformable skeleton\n({BEYOND_PAPER}, "
                     f"$c_s$ = {skeleton_speed(ds):g} m/s assumed)")
    else:
        ax.set_title(f"{mat}{where}" + (f": {PAPER_MODEL} (rigid skeleton)" if beside else ""))
    ax.set_ylabel("distance from end-wall x (mm)")
    if not beside:
        ax.text(0.98, 0.03, NOT_MODELLED, transform=ax.transAxes, ha="right", va="bottom",
                fontsize=6, color="black",
                bbox=dict(boxstyle="round,pad=0.25", fc="white", ec="none", alpha=0.8))
    return mesh


def _t4_trace(ds):
    if "pressure" in ds and has_probe(ds, "T4"):
        return overpressure_bar(ds, "T4")
    pf = ds["pressure_field"].transpose("time_field", "x")
    i = int(np.argmin(np.abs(np.asarray(ds["x"].values, dtype=float))))
    t = np.asarray(ds["time_field"].values, dtype=float) * 1e3
    return t, (np.asarray(pf.values[:, i], dtype=float) - float(ds.attrs["p1"])) / PA_PER_BAR


__all__ = ["fig04", "fig05", "fig06", "first_arrival", "compaction_front",
           "FIG05_REFERENCES"]
