"""Figures of the numerical studies: work-precision and stability maps.

Not figures of the paper: they show how the numerical methods of shockbed
trade accuracy for wall time (:func:`work_precision_figure`) and where they
fail (:func:`stability_figure`), from the tables of
:mod:`shockbed.studies.work_precision` and :mod:`shockbed.studies.stability`.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

from .style import DOUBLE_COLUMN_IN, add_note, new_figure, styled

# Okabe-Ito (plus grey): one colour per method, the default drawn in black
METHOD_COLORS = ("#000000", "#E69F00", "#56B4E9", "#009E73", "#0072B2", "#D55E00", "#CC79A7",
                 "#F0E442", "#777777", "#882255")
METHOD_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "h")
STATUS_COLORS = {"stable": "#009E73", "oscillating": "#E69F00", "failed": "#D55E00"}
QUANTITY_LABELS = {"G": "G trace, rel. L1", "T4": "T4 trace, rel. L1", "C_R": "C_R, rel. error",
                   "C_E": "C_E, rel. error", "T4_slope": "T4 slope, rel. error",
                   "sod_density": "Sod density, rel. L1"}
FLOOR = 1e-17   # exact zeros on log axes


def _log_ticks(axis):
    """Labels on 1-2-5 ticks only (no crowded minor labels on short log ranges)."""
    axis.set_major_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(LogFormatterSciNotation(labelOnlyBase=False))
    axis.set_minor_formatter(NullFormatter())


def _method_styles(methods, default):
    ordered = [default] + [m for m in methods if m != default]
    return {m: (METHOD_COLORS[i % len(METHOD_COLORS)], METHOD_MARKERS[i % len(METHOD_MARKERS)])
            for i, m in enumerate(ordered)}


def _draw_work_precision(ax, sub, styles, default, production):
    for method, rows in sub.groupby("method", sort=False):
        rows = rows[(rows["status"] == "ok") & (rows["error"] > 0)].sort_values("wall_s")
        if rows.empty:
            continue
        color, marker = styles[method]
        ax.plot(rows["wall_s"], rows["error"], color=color, marker=marker, ms=3,
                lw=1.4 if method == default else 0.8, gid=f"wp:{method}")
        if method == default and production is not None:
            prod = rows[np.isclose(rows["cells_per_mm"], production)]
            ax.plot(prod["wall_s"], prod["error"], marker="*", ms=9, color="black",
                    mfc="white", ls="none", zorder=5)
    front = sub[sub["pareto"].astype(bool)].sort_values("wall_s")
    if len(front):
        ax.step(front["wall_s"], front["error"], where="post", color="0.5", ls="--", lw=0.7,
                zorder=0)
    ax.set_xscale("log")
    ax.set_yscale("log")
    _log_ticks(ax.xaxis)
    _log_ticks(ax.yaxis)


@styled
def work_precision_figure(df, *, default: str, production_cells_per_mm=None, note: str = ""):
    """Error against wall time, one line per method; Pareto front dashed.

    Parameters
    ----------
    df : pandas.DataFrame
        :func:`shockbed.studies.work_precision_summary.finish_table`.
    default : str
        The production method (drawn in black; its production-grid run a star).
    production_cells_per_mm : float, optional
        The production grid.
    note : str
        Grey text under the axes.

    Returns
    -------
    matplotlib.figure.Figure
        Columns: the study materials (rows G and T4 trace, C_R, C_E, T4 slope),
        then Sod (error against wall time and against cells) and the observed
        orders of the trace errors.
    """
    method_rows = df[df["method"] != "reference"]
    materials = [c for c in dict.fromkeys(method_rows["case"]) if c != "sod"]
    has_sod = (method_rows["case"] == "sod").any()
    quantities = ("G", "T4", "C_R", "C_E", "T4_slope")
    ncols = len(materials) + 1
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 9.0, len(quantities), ncols)
    methods = list(dict.fromkeys(method_rows["method"]))
    styles = _method_styles(methods, default)
    labels = method_rows.drop_duplicates("method").set_index("method")["label"].to_dict()
    for j, case in enumerate(materials):
        for i, q in enumerate(quantities):
            ax = axes[i, j]
            sub = method_rows[(method_rows["case"] == case) & (method_rows["quantity"] == q)]
            _draw_work_precision(ax, sub, styles, default, production_cells_per_mm)
            if i == 0:
                ax.set_title(case)
            if j == 0:
                ax.set_ylabel(QUANTITY_LABELS[q])
            if i == len(quantities) - 1:
                ax.set_xlabel("wall time (s)")
    side = axes[:, -1]
    if has_sod:
        sod = method_rows[method_rows["case"] == "sod"]
        _draw_work_precision(side[0], sod, styles, default, None)
        side[0].set_title("Sod (exact solution)")
        side[0].set_xlabel("wall time (s)")
        side[0].set_ylabel(QUANTITY_LABELS["sod_density"])
        for method, rows in sod.groupby("method", sort=False):
            rows = rows[(rows["status"] == "ok") & (rows["error"] > 0)].sort_values("cells")
            color, marker = styles[method]
            side[1].plot(rows["cells"], rows["error"], color=color, marker=marker, ms=3,
                         lw=1.4 if method == default else 0.8)
        side[1].set_xscale("log")
        side[1].set_yscale("log")
        _log_ticks(side[1].xaxis)
        _log_ticks(side[1].yaxis)
        side[1].set_xlabel("cells")
        side[1].set_ylabel(QUANTITY_LABELS["sod_density"])
    else:
        side[0].axis("off")
        side[1].axis("off")
    # observed orders of the trace errors
    ax = side[2]
    groups = [(c, q) for c in materials for q in ("G", "T4")] + \
        ([("sod", "sod_density")] if has_sod else [])
    width = 0.8 / max(1, len(methods))
    for k, method in enumerate(methods):
        vals = []
        for c, q in groups:
            sub = method_rows[(method_rows["case"] == c) & (method_rows["quantity"] == q)
                              & (method_rows["method"] == method)]
            vals.append(float(sub["order_fit"].iloc[0]) if len(sub) else math.nan)
        ax.bar(np.arange(len(groups)) + (k - (len(methods) - 1) / 2) * width, vals, width,
               color=styles[method][0])
    ax.set_xticks(np.arange(len(groups)))
    ax.set_xticklabels([f"{c}\n{q.replace('sod_density', 'rho')}" for c, q in groups],
                       fontsize=6)
    ax.set_ylabel("observed order")
    ax.axhline(0.0, color="0.3", lw=0.5)
    for ax in side[3:]:
        ax.axis("off")
    handles = [Line2D([], [], color=styles[m][0], marker=styles[m][1], ms=3,
                      lw=1.4 if m == default else 0.8, label=labels[m]) for m in methods]
    handles += [Line2D([], [], color="0.5", ls="--", lw=0.7, label="Pareto front"),
                Line2D([], [], marker="*", ms=8, color="black", mfc="white", ls="none",
                       label="default, production grid")]
    side[3].legend(handles=handles, loc="upper left", fontsize=5.5, frameon=False)
    add_note(fig, note)
    return fig


def _status_grid(ax, table, xs, ys, xlabel, ylabels):
    codes = {s: i for i, s in enumerate(STATUS_COLORS)}
    grid = np.full((len(ys), len(xs)), np.nan)
    for (y, x), status in table.items():
        grid[ys.index(y), xs.index(x)] = codes[status]
    cmap = ListedColormap(list(STATUS_COLORS.values()))
    ax.imshow(grid, cmap=cmap, vmin=-0.5, vmax=len(STATUS_COLORS) - 0.5, aspect="auto",
              interpolation="nearest")
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([f"{x:g}" for x in xs], fontsize=6)
    ax.set_yticks(range(len(ys)))
    ax.set_yticklabels(ylabels, fontsize=5.5)
    ax.set_xlabel(xlabel)
    ax.tick_params(top=False, right=False)


def _scheme_label(row):
    recon = "1st order" if int(row["order"]) == 1 else row["limiter"]
    return f"{row['flux']} {recon}"


@styled
def stability_figure(df, *, limits: dict, note: str = ""):
    """Stability maps: Courant number, source stiffness, porosity jump, Mach number.

    Parameters
    ----------
    df : pandas.DataFrame
        :func:`shockbed.studies.stability.combine` (rows of every part).
    limits : dict
        The thresholds of the criteria (drawn as lines, named in the note).
    note : str
        Grey text under the axes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 8.5, 3, 2)
    cfl = df[df["part"] == "cfl"]
    for ax, ti, title in ((axes[0, 0], "hancock", "MUSCL-Hancock / Godunov"),
                          (axes[0, 1], "ssprk2", "MUSCL + SSP-RK2")):
        sub = cfl[cfl["time_integration"] == ti]
        if sub.empty:
            ax.axis("off")
            continue
        xs = sorted(sub["cfl"].unique())
        ys = list(dict.fromkeys(_scheme_label(r) for _, r in sub.iterrows()))
        table = {(_scheme_label(r), r["cfl"]): r["status"] for _, r in sub.iterrows()}
        _status_grid(ax, table, xs, ys, "CFL number", ys)
        ax.set_title(f"Sod: {title}")

    ax = axes[1, 0]
    src = df[df["part"] == "sources"]
    grids = sorted(src["cells_per_mm"].dropna().unique())
    rows = ("exact", "explicit")
    for k, method in enumerate(rows):
        sub = src[src["sources"] == method]
        for status, color in STATUS_COLORS.items():
            s = sub[sub["status"] == status]
            if s.empty:
                continue
            y = k + 0.25 * np.array([grids.index(g) for g in s["cells_per_mm"]]) / max(
                1, len(grids) - 1) - 0.125
            ax.scatter(s["stiffness"], y, color=color, s=12, marker="o")
    for s in (1.0, 2.0):
        ax.axvline(s, color="0.7", lw=0.5)
    ax.set_xscale("log")
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([f"{r} sources" for r in rows])
    ax.set_ylim(-0.5, len(rows) - 0.5)
    ax.set_xlabel("source stiffness S = dt x max(drag, heat-exchange rate)")
    ax.set_title("Source integration (shock scene; rows: " +
                 ", ".join(f"{g:g}" for g in grids) + " cells/mm, bottom to top)", fontsize=7)
    _log_ticks(ax.xaxis)

    ax = axes[1, 1]
    itf = df[df["part"] == "interface"]
    cats = []
    for _, r in itf.iterrows():
        cat = f"rest eps {r['eps']:.2g}" if r["case"] == "rest" else \
            f"{r['material']} {r['cells_per_mm']:g}/mm"
        cats.append(cat)
    itf = itf.assign(cat=cats)
    xs = list(dict.fromkeys(cats))
    for interface, marker in (("wellbalanced", "o"), ("naive", "x")):
        s = itf[itf["interface"] == interface]
        ax.scatter([xs.index(c) for c in s["cat"]],
                   np.clip(s["spurious_velocity"].astype(float).fillna(1.0), FLOOR, None),
                   marker=marker, s=16, label=interface,
                   c=[STATUS_COLORS[x] for x in s["status"]])
    ax.axhline(limits["spurious_velocity"], color="0.4", ls=":", lw=0.7)
    ax.set_yscale("log")
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels(xs, rotation=60, ha="right", fontsize=5.5)
    ax.set_ylabel(f"spurious max |u| / a (0 at {FLOOR:g})")
    ax.set_title("Porosity jump at rest")
    ax.legend(fontsize=5.5)

    ax = axes[2, 0]
    shock = itf[(itf["case"] == "shock") & (itf["interface"] != "wellbalanced")]
    for material, s in shock.groupby("material"):
        s = s.sort_values("cells_per_mm")
        ax.plot(s["cells_per_mm"], s["dC_R"], marker="x",
                label=f"{material}: naive - well-balanced")
    ax.axhline(0.0, color="0.4", lw=0.5)
    ax.set_xscale("log")
    _log_ticks(ax.xaxis)
    ax.set_xlabel("cells/mm")
    ax.set_ylabel("change of C_R")
    ax.set_title("Error the naive jump puts into C_R")
    if len(shock):
        ax.legend(fontsize=5.5)

    ax = axes[2, 1]
    mach = df[df["part"] == "mach"]
    if len(mach):
        xs = sorted(mach["ms"].unique())
        keys = list(dict.fromkeys(f"{r['material']} {r['interface']}" for _, r in mach.iterrows()))
        table = {(f"{r['material']} {r['interface']}", r["ms"]): r["status"]
                 for _, r in mach.iterrows()}
        _status_grid(ax, table, xs, keys, "incident Mach number Ms", keys)
        for _, r in mach[mach["category"] == "supersonic jump"].iterrows():
            ax.text(xs.index(r["ms"]), keys.index(f"{r['material']} {r['interface']}"), "S",
                    ha="center", va="center", fontsize=6, color="white")
        ax.set_title("Positivity against Ms (S: supersonic entry)")
        ax.set_ylabel("")
    else:
        ax.axis("off")
    fig.legend(handles=[Patch(color=c, label=s) for s, c in STATUS_COLORS.items()],
               loc="outside upper center", ncol=3, fontsize=6.5)
    add_note(fig, note)
    return fig
