"""Figures of the model studies, and uncertainty bands on the paper's figures.

- :func:`hierarchy_figure`: each level's worst difference from the full model per
  observable, in units of its tolerance, and its cost;
- :func:`shock_tube_figure`: G and T4 in the short scene and in the full tube, with
  the time at which they part (the end of the test time);
- :func:`sensitivity_figure`: one-at-a-time sensitivity of each metric to each input;
- :func:`add_bands`: uncertainty bands drawn onto figures 3, 5 and 9-13 (found by the
  artist ids the figure functions give their computed series).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib import colormaps
from matplotlib.collections import PolyCollection
from matplotlib.patches import Patch

from ..constants import PA_PER_BAR
from ._common import note_absent_probe
from .style import (DOUBLE_COLUMN_IN, OVERPRESSURE_LABEL, TIME_LABEL, add_note, legend,
                    legend_place, material_color, new_figure, styled)

OBS_LABELS = {"G": "G trace", "T1": "T1 trace", "T2": "T2 trace", "T3": "T3 trace",
              "T4": "T4 trace", "C_R": "$C_R$", "C_E": "$C_E$", "slope": "T4 slope",
              "origin": "T4 origin"}
BAND_ALPHA = 0.25
CAP = 1.0e3   # a ratio drawn at this height is infinite or off the axis


@styled
def hierarchy_figure(study, summary, choice, cfg, observables, *, note: str = ""):
    """Worst difference/tolerance per level and observable (log scale), and the cost.

    Parameters
    ----------
    study, summary, choice : pandas.DataFrame
        Tables of :mod:`shockbed.studies.hierarchy` (long table, per-level summary,
        per-figure choice).
    cfg : dict
        Variant config (tolerances for the labels).
    observables : sequence of str
        The observables compared, in the order drawn (the summary has a
        ``ratio_<observable>`` column for each).
    note : str
        Small grey text under the axes.
    """
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 3.0, 1, 2, gridspec_kw={"width_ratios": [3, 1]})
    ax, ax_c = axes[0, 0], axes[0, 1]
    levels = list(summary["level"])
    colors = [colormaps["tab10"](k % 10) for k in range(len(levels))]
    x = np.arange(len(observables))
    width = 0.8 / max(1, len(levels))
    for k, (_, row) in enumerate(summary.iterrows()):
        ratios = np.array([row.get(f"ratio_{o}", np.nan) for o in observables], dtype=float)
        shown = np.where(np.isnan(ratios), np.nan,
                         np.where(np.isfinite(ratios), np.clip(ratios, 1e-3, CAP), CAP))
        ax.bar(x + (k - (len(levels) - 1) / 2) * width, shown, width, color=colors[k],
               label=_level_label(row), hatch=HATCH.get(row["kind"]), edgecolor="white",
               lw=0.2, gid=f"ratio|{row['level']}")
    ax.axhline(1.0, color="black", lw=0.8, ls="--")
    ax.text(len(observables) - 0.5, 1.1, "tolerance", ha="right", va="bottom", fontsize=6)
    ax.set_yscale("log")
    ax.set_xticks(x, [OBS_LABELS[o] for o in observables], rotation=30, ha="right")
    ax.set_ylabel("worst difference / tolerance")
    ax.set_ylim(5e-4, 3 * CAP)
    tol = cfg["model_studies"]["tolerances"]
    ax.set_title("Difference from the full model (tolerances: traces "
                 f"{tol['trace']:.0%} of p5-p1 mean, C_R, C_E {tol['C_R']:g}, slope "
                 f"{tol['slope']:.0%}, origin {tol['origin_s'] * 1e6:g} us)", fontsize=7)
    ax.legend(fontsize=5.5, ncol=2, loc="upper left")
    speed = summary["speedup"].to_numpy(float)
    ax_c.barh(np.arange(len(levels)), speed, color=colors, gid="speedup")
    for k, v in enumerate(speed):
        ax_c.text(v, k, f" {v:.3g}x", va="center", fontsize=6)
    ax_c.set_yticks(np.arange(len(levels)), levels)
    ax_c.set_xscale("log")
    low = min(0.5, 0.5 * np.nanmin(speed)) if np.isfinite(speed).any() else 0.5
    ax_c.set_xlim(low, max(10.0, 5 * np.nanmax(speed)) if np.isfinite(speed).any() else 10.0)
    ax_c.axvline(1.0, color="black", lw=0.8)
    ax_c.set_xlabel("speed-up over the full model")
    ax_c.set_title("Cost (study grid)", fontsize=7)
    chosen = ", ".join(f"fig {int(r['figure'])}: {r['level']}" for _, r in choice.iterrows())
    add_note(fig, f"Model used per figure: {chosen}. {_skeleton_text(choice)}Bars at {CAP:g}: "
             "the observable exists in one model only (e.g. no linear part of T4) or exceeds "
             "the axis. Hatched: alternatives (other models, never chosen); cross-hatched: "
             "beyond the paper (more complete models, reported, never chosen). " + note)
    return fig


HATCH = {"alternative": "////", "beyond": "xxxx"}


def _level_label(row) -> str:
    """Legend entry of one model of the hierarchy figure (a beyond level names its
    assumed stiffness)."""
    if row["kind"] == "beyond":
        speed = row.get("skeleton_wave_speed_m_s", math.nan)
        stiff = f"ASSUMED c_s = {speed:g} m/s, " if math.isfinite(speed) else ""
        return f"{row['level']} (beyond the paper,\n{stiff}{row['n_cases']} cases)"
    return f"{row['level']} ({row['kind']}, {row['n_cases']} cases)"


def _skeleton_text(choice) -> str:
    """Which figures' scenes need a moving skeleton (the choice's skeleton_needed)."""
    if "skeleton_needed" not in choice:
        return ""
    parts = []
    for value, text in ((True, "needed"), (False, "not needed")):
        figs = [str(int(r["figure"])) for _, r in choice.iterrows()
                if _truth(r["skeleton_needed"]) is value]
        if figs:
            parts.append(f"{text} for figs {', '.join(figs)}")
    return ("Moving skeleton (rigid model against deformable, same tolerances): "
            + "; ".join(parts) + ". ") if parts else ""


def _truth(value):
    """True/False of a skeleton_needed cell (bool, or its CSV text), None when empty."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    text = str(value).strip().lower()
    return {"true": True, "false": False}.get(text)


@styled
def shock_tube_figure(datasets, table, *, note: str = ""):
    """G and T4 overpressure in the short scene and the full tube, one column per case."""
    n = max(1, len(datasets))
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 4.2, 2, n, sharex=True)
    for j, ds in enumerate(datasets):
        a = ds.attrs
        p1 = float(a["p1"])
        t = ds.time.values * 1e3
        for i, probe in enumerate(("G", "T4")):
            ax = axes[i, j]
            if probe not in [str(p) for p in ds.probe.values]:
                note_absent_probe(ax, ds, probe)
                continue
            ax.plot(t, (ds.pressure_short.sel(probe=probe) - p1) / PA_PER_BAR, color="0.3",
                    label="short scene (column)", gid=f"short|{a['material']}|{probe}")
            ax.plot(t, (ds.pressure_tube.sel(probe=probe) - p1) / PA_PER_BAR,
                    color=material_color(a["material"]), ls="--", label="full tube",
                    gid=f"tube|{a['material']}|{probe}")
            dep = float(a.get(f"departure_{probe}_s", math.nan))
            if math.isfinite(dep):
                ax.axvline(dep * 1e3, color="black", lw=0.7, ls=":")
                ax.text(dep * 1e3, 0.02, f" part > {a['threshold']:.1%}\n at {dep * 1e3:.2f} ms",
                        transform=ax.get_xaxis_transform(), fontsize=6)
            ax.set_title(f"{a['material']}, L = {a['depth_mm']:g} mm: {probe}", fontsize=7)
            if j == 0:
                ax.set_ylabel(OVERPRESSURE_LABEL)
            if i == 1:
                ax.set_xlabel(TIME_LABEL)
            ax.legend(fontsize=6, loc="lower right")
    if len(table):
        tt = table["test_time_G_s"].to_numpy(float) * 1e3
        text = (f"Emergent test time at G (departure minus the reflected-shock passage): "
                f"{np.nanmin(tt):.2f}-{np.nanmax(tt):.2f} ms; the paper: about 3 ms. "
                "Driver 0.8 m, channel 1.5 m, p4/p1 = "
                f"{float(table['diaphragm_ratio'].iloc[0]):.3f} "
                "(ideal relation for Ms = 1.3; the real 0.55 MPa driver reached 1.3 only "
                "through losses). ")
    else:
        text = ""
    add_note(fig, text + note)
    return fig


@styled
def sensitivity_figure(sensitivity, *, note: str = ""):
    """Largest one-at-a-time delta of each metric per input (horizontal bars per metric)."""
    metrics = list(dict.fromkeys(sensitivity["metric"])) if len(sensitivity) else []
    n = max(1, len(metrics))
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 2.4, 1, n)
    units = {"C_R": "|d C_R|", "C_E": "|d C_E|", "slope": "|d slope| / slope",
             "origin": "|d origin| (ms)"}
    for ax, m in zip(axes[0], metrics):
        g = sensitivity[sensitivity["metric"] == m].sort_values("median_abs_delta")
        scale = 1e3 if m == "origin" else 1.0
        y = np.arange(len(g))
        ax.barh(y, g["median_abs_delta"].to_numpy(float) * scale, color="0.5",
                gid=f"sensitivity|{m}")
        ax.plot(g["max_abs_delta"].to_numpy(float) * scale, y, "k|", ms=6,
                gid=f"sensitivity_max|{m}")
        ax.set_yticks(y, list(g["input"]))
        ax.set_xscale("log")
        ax.set_xlabel(units.get(m, m), fontsize=7)
        ax.set_title(m, fontsize=7)
    add_note(fig, "One-at-a-time sensitivity: each input alone over its range. Bars: median "
             "over materials and depths; ticks: the largest (for the T4 slope and origin a "
             "jump of the detected linear section). " + note)
    return fig


# ------------------------------------------------------------------ bands on figures
def _find(fig, gid_value):
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_gid() == gid_value:
                return ax, line
    return None, None


def _bar(container, gid_value):
    """Give the artists of an error bar an id (containers carry none)."""
    for artist in (*container.lines[1], *container.lines[2]):
        artist.set_gid(gid_value)
    return container


def _fmt_depth(d):
    d = float(d)
    return str(int(d)) if d.is_integer() else str(d)


def add_bands(fig, number: int, bands=None, trace_bands=None, metrics_table=None,
              runs_ds=None) -> int:
    """Draw uncertainty bands onto paper figure ``number`` (3, 5, 9-13); return how many.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure as drawn by :mod:`shockbed.figures`.
    number : int
        Its paper figure number.
    bands : pandas.DataFrame, optional
        :func:`shockbed.studies.uncertainty.bands` (lower/upper deltas per case).
    trace_bands : list of xarray.Dataset, optional
        :func:`shockbed.studies.uncertainty.trace_bands` of the figure-5 cases.
    metrics_table : pandas.DataFrame, optional
        Production metrics rows (the values the deltas are added to).
    runs_ds : dict, optional
        ``(material, depth) -> Dataset`` of the production runs (figure 5).
    """
    drawn = 0
    if number == 3 and bands is not None and metrics_table is not None:
        for _, b in bands.iterrows():
            for coef, dx in (("C_R", 0.97), ("C_E", 1.03)):
                depth = _fmt_depth(b["depth_mm"])
                ax, line = _find(fig, f"computed|{b['material']}|{depth}|{coef}")
                if line is None:
                    continue
                x, y = line.get_xdata()[0], line.get_ydata()[0]
                lo, hi = float(b[f"lower_{coef}"]), float(b[f"upper_{coef}"])
                _bar(ax.errorbar([x * dx], [y], yerr=[[-lo], [hi]], fmt="none",
                                 ecolor=line.get_markeredgecolor(), elinewidth=0.8,
                                 capsize=1.5), f"band|{b['material']}|{coef}")
                drawn += 1
    if number in range(9, 14) and bands is not None:
        material = ("N1", "N2", "N3", "N4", "N5")[number - 9]
        sub = bands[bands["material"] == material]
        for kind, metric, scale in (("origin", "origin", 1e3), ("rate", "slope", None)):
            ax, line = _find(fig, f"computed|{material}|{kind}")
            if line is None:
                continue
            xs, ys = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            for _, b in sub.iterrows():
                k = np.flatnonzero(np.abs(xs - float(b["depth_mm"])) < 0.5)
                if not k.size:
                    continue
                y = ys[k[0]]
                lo, hi = float(b[f"lower_{metric}"]), float(b[f"upper_{metric}"])
                if metric == "slope":
                    lo, hi = lo * y, hi * y          # relative delta on the production rate
                else:
                    lo, hi = lo * scale, hi * scale  # s -> ms
                _bar(ax.errorbar([xs[k[0]]], [y], yerr=[[-lo], [hi]], fmt="none",
                                 ecolor=material_color(material), elinewidth=0.8, capsize=2),
                     f"band|{material}|{metric}|{_fmt_depth(b['depth_mm'])}")
                drawn += 1
    if number == 5 and trace_bands:
        for tb in trace_bands:
            material = tb.attrs.get("material")
            for name in tb.data_vars:
                if not str(name).startswith("upper_"):
                    continue
                key = str(name)[len("upper_"):]
                depth, probe = key.split("_")
                depth = float(depth[1:])
                ax, line = _find(fig, f"computed|{material}|{_fmt_depth(depth)}|{probe}")
                if line is None:
                    continue
                t = np.asarray(line.get_xdata(), float)
                y = np.asarray(line.get_ydata(), float)
                tt = tb[f"time_{key}"].values * 1e3
                lo = np.interp(t, tt, tb[f"lower_{key}"].values) / PA_PER_BAR
                hi = np.interp(t, tt, tb[f"upper_{key}"].values) / PA_PER_BAR
                ax.fill_between(t, y + lo, y + hi, color=line.get_color(), alpha=BAND_ALPHA,
                                lw=0, gid=f"band|{material}|{probe}")
                drawn += 1
    if drawn:
        _legend_entry(fig, "input uncertainty (one-at-a-time, RSS)")
    return drawn


def _band_handle(ax):
    """A legend handle that looks like the axes' first band: its error bar or its fill."""
    for c in ax.containers:     # error bars (figures 3, 9-13): the bar itself is the handle
        if any(str(a.get_gid()).startswith("band|") for a in c.lines[2]):
            return c
    for a in ax.collections:    # filled band (figure 5): a patch of its colour and alpha
        if isinstance(a, PolyCollection) and str(a.get_gid()).startswith("band|"):
            return Patch(facecolor=a.get_facecolor()[0], edgecolor="none")
    return None


def _legend_entry(fig, label):
    """Add one entry, drawn like the band it names, to the legend of every axes with one."""
    for ax in fig.axes:
        handle = _band_handle(ax)
        old = ax.get_legend()
        if handle is None or old is None:
            continue
        handles = list(old.legend_handles)
        labels = [t.get_text() for t in old.get_texts()]
        handles.append(handle)
        labels.append(label)
        # the same place: its corner and its anchor, in axes fractions (a legend under the
        # axes stays there; the anchor's own box would not follow the layout)
        loc, ncols = legend_place(old)
        anchor = old.get_bbox_to_anchor().transformed(ax.transAxes.inverted()).bounds
        legend(ax, handles, labels, loc=loc, bbox_to_anchor=anchor,
               fontsize=old.get_texts()[0].get_fontsize() if labels[:-1] else 6,
               ncols=ncols, borderaxespad=old.borderaxespad,
               frameon=old.get_frame_on())  # drawn outside the style's rc context
