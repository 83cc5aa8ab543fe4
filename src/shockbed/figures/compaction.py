"""Figures of the compaction study: claims C1-C7, X1 against the skeleton's physics.

:func:`compaction_figure` shows the table of
:func:`shockbed.studies.compaction.claims_table` at a glance: each claim and reading
(rows) against each option set and stiffness c_s (columns), coloured reproduced / not /
n.a., and claim C1 on the (c_N2, c_N4) plane (:func:`shockbed.studies.compaction.c1_region`).
:func:`stiffness_figure` draws, for one option set, the outcome of each claim's test at
each c_s, the numbers the verdicts rest on against c_s (C1's delays, T5's maximum, X1's
T4/T3 ratio, C3's L*) and the cost of the deformable level relative to the rigid model.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.patches import Rectangle

from ..constants import DEEP_DEPTH_MM, PA_PER_BAR
from .style import DOUBLE_COLUMN_IN, add_note, material_color, new_figure, styled

OUTCOME_STYLE = {          # outcome -> (face colour, cell text)
    "reproduced": ("#009E73", "yes"),
    "not reproduced": ("#D55E00", "no"),
    "not evaluated (missing input)": ("#BBBBBB", "n/a"),
    "not testable with this model": ("#BBBBBB", "n/t"),
}


def _per_material(run_table, column, depth=None, reduce="first"):
    """{material: (c_s array, values)} of the deformable rows of ``run_table`` (at
    ``depth`` or reduced over depths with ``reduce`` = "max")."""
    d = run_table[run_table["skeleton"] == "deformable"]
    if depth is not None:
        d = d[np.abs(d["depth_mm"].astype(float) - depth) <= 2.0]
    out = {}
    for mat, g in d.groupby("material"):
        g = g.groupby("c_s_m_s")[column].max() if reduce == "max" else \
            g.groupby("c_s_m_s")[column].first()
        out[mat] = (g.index.to_numpy(float), g.to_numpy(float))
    return out


def _log_x(ax, speeds):
    ax.set_xscale("log", base=2)
    ax.set_xticks(speeds)
    ax.set_xticklabels([f"{c:g}" for c in speeds])
    ax.minorticks_off()
    ax.set_xlabel("skeleton wave speed $c_s$ (m/s)")


@styled
def stiffness_figure(table, run_table, *, note: str = ""):
    """Claims against the skeleton stiffness, the numbers behind them, and the cost (one
    option set).

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`shockbed.studies.compaction.claims_table` (claim, c_s_m_s, default,
        outcome, cost_ratio, l_star_mm_<material>).
    run_table : pandas.DataFrame
        The study's per-run rows (skeleton, c_s_m_s, material, depth_mm, the
        run_metrics columns, wall_s).
    note : str
        Small grey text under the axes.
    """
    if "main" in table:
        table = table[table["main"].astype(bool)]      # each claim's test
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 5.6, 2, 3)
    speeds = sorted(float(c) for c in table["c_s_m_s"].unique())
    default = {float(c) for c in table.loc[table["default"].astype(bool), "c_s_m_s"]}
    materials = sorted(run_table["material"].unique())

    # (a) outcome of each claim at each stiffness
    ax = axes[0, 0]
    claims = list(dict.fromkeys(table["claim"]))
    for i, cid in enumerate(claims):
        for j, c in enumerate(speeds):
            row = table[(table["claim"] == cid) & (table["c_s_m_s"] == c)]
            face, text = OUTCOME_STYLE.get(row["outcome"].iloc[0] if len(row) else "",
                                           ("white", ""))
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor=face, edgecolor="white",
                                   lw=1.5))
            ax.text(j, i, text, ha="center", va="center", fontsize=7, color="white")
    ax.set_xlim(-0.5, len(speeds) - 0.5)
    ax.set_ylim(len(claims) - 0.5, -0.5)
    ax.set_xticks(range(len(speeds)))
    ax.set_xticklabels([f"{c:g}" + ("*" if c in default else "") for c in speeds])
    ax.set_yticks(range(len(claims)))
    ax.set_yticklabels(claims)
    ax.set_xlabel("$c_s$ (m/s; * default)")
    ax.set_title("(a) claim reproduced?", loc="left")

    # (b) C1: compaction-front delay at the end-wall, 138 mm
    ax = axes[0, 1]
    for mat, (c, v) in _per_material(run_table, "compaction_delay_s", float(DEEP_DEPTH_MM)).items():
        ax.plot(c, v * 1e3, "o-", color=material_color(mat), label=mat,
                lw=1.6 if mat in ("N2", "N4") else 0.8, ms=3)
    ax.axhline(0.1, color="k", ls=":", lw=0.8)
    ax.axhline(0.0, color="grey", lw=0.5)
    ax.set_ylabel("compaction minus transmitted arrival (ms)")
    ax.set_title("(b) C1: delay, L = 138 mm", loc="left")
    ax.legend(fontsize=6, ncol=2)
    _log_x(ax, speeds)

    # (c) T5 maximum (0-3 ms) at 138 mm, against the rigid-wall P5
    ax = axes[0, 2]
    for mat, (c, v) in _per_material(run_table, "T5_max_Pa", float(DEEP_DEPTH_MM)).items():
        ax.plot(c, v / PA_PER_BAR, "o-", color=material_color(mat), label=mat, ms=3, lw=1)
    p5 = float(run_table["p5"].iloc[0]) if "p5" in run_table and len(run_table) else math.nan
    ax.axhline(p5 / PA_PER_BAR, color="k", ls=":", lw=0.8)
    ax.text(speeds[0], p5 / PA_PER_BAR, " P5", va="bottom", fontsize=6)
    ax.set_ylabel("first maximum of T5 (bar)")
    ax.set_title("(c) T5 maximum, L = 138 mm", loc="left")
    _log_x(ax, speeds)

    # (d) X1: max T4/T3 over the depths with T3 in the layer
    ax = axes[1, 0]
    for mat, (c, v) in _per_material(run_table, "T4_T3_ratio_max", reduce="max").items():
        ax.plot(c, v, "o-", color=material_color(mat), label=mat, ms=3,
                lw=1.6 if mat in ("N2", "N4") else 0.8)
        rig = run_table[(run_table["skeleton"] == "rigid") & (run_table["material"] == mat)]
        if len(rig):
            ax.axhline(float(rig["T4_T3_ratio_max"].max()), color=material_color(mat), ls="--",
                       lw=0.6)
    ax.axhline(2.0, color="k", ls=":", lw=0.8)
    ax.set_ylabel("max (T4 - p1)/(T3 - p1), 0-3 ms")
    ax.set_title("(d) X1: T4/T3 (dashed: rigid)", loc="left")
    _log_x(ax, speeds)

    # (e) C3: L* per material (none: drawn at the top)
    ax = axes[1, 1]
    depths = sorted(run_table["depth_mm"].astype(float).unique())
    top = depths[-1] + 20.0
    for mat in materials:
        col = f"l_star_mm_{mat}"
        if col not in table:
            continue
        g = table[table["claim"] == "C3"].sort_values("c_s_m_s")
        v = g[col].to_numpy(float)
        ax.plot(g["c_s_m_s"], np.where(np.isnan(v), top, v), "o-", color=material_color(mat),
                label=mat, ms=3, lw=0.9)
    ax.axhline(top - 10.0, color="grey", lw=0.5)
    ax.set_yticks(depths[::2] + [top])
    ax.set_yticklabels([f"{d:g}" for d in depths[::2]] + ["none"])
    ax.set_ylabel("L* (mm)")
    ax.set_title("(e) C3: L*", loc="left")
    _log_x(ax, speeds)

    # (f) cost: deformable over rigid wall time, same cases
    ax = axes[1, 2]
    cost = table.drop_duplicates("c_s_m_s").sort_values("c_s_m_s")
    ax.plot(cost["c_s_m_s"], cost["cost_ratio"], "ko-", ms=3, label="all cases")
    rig = run_table[run_table["skeleton"] == "rigid"].groupby("material")["wall_s"].sum()
    d = run_table[run_table["skeleton"] == "deformable"].groupby(
        ["material", "c_s_m_s"])["wall_s"].sum()
    for mat in materials:
        if mat in rig and rig[mat] > 0:
            g = d.loc[mat]
            ax.plot(g.index, g.to_numpy() / rig[mat], "o-", color=material_color(mat), ms=2,
                    lw=0.6)
    ax.set_ylim(bottom=0)
    ax.set_ylabel("wall time, deformable / rigid")
    ax.set_title("(f) cost", loc="left")
    _log_x(ax, speeds)
    add_note(fig, note)
    return fig


def _grid(ax, table, consistent):
    """Claims and readings (rows) against option set and c_s (columns), coloured by outcome."""
    cols = list(dict.fromkeys(zip(table["option_set"], table["c_s_m_s"].astype(float))))
    rows = list(dict.fromkeys(zip(table["claim"], table["reading"])))
    cell = {(r.claim, r.reading, r.option_set, float(r.c_s_m_s)): r.outcome
            for r in table.itertuples()}
    for i, (cid, reading) in enumerate(rows):
        for j, (name, c) in enumerate(cols):
            face, text = OUTCOME_STYLE.get(cell.get((cid, reading, name, c), ""), ("white", ""))
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor=face, edgecolor="white",
                                   lw=0.6))
    ax.set_xlim(-0.5, len(cols) - 0.5)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xticks(range(len(cols)))
    ax.set_xticklabels([f"{c:g}" + (" *" if c in consistent.get(n, []) else "")
                        for n, c in cols], rotation=90, fontsize=5)
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels([f"{cid}: {r}" if r != "test" else cid for cid, r in rows], fontsize=5)
    starts = [j for j, (n, _) in enumerate(cols) if j == 0 or cols[j - 1][0] != n]
    for k, j in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else len(cols)
        # slanted: the subset sets have four columns, narrower than their names
        ax.text(j - 0.4, -0.8, cols[j][0], ha="left", va="bottom", fontsize=6, rotation=30,
                rotation_mode="anchor")
        if j:
            ax.axvline(j - 0.5, color="k", lw=0.8)
    claim_starts = [i for i, (cid, _) in enumerate(rows) if i and rows[i - 1][0] != cid]
    for i in claim_starts:
        ax.axhline(i - 0.5, color="k", lw=0.4)
    ax.set_xlabel("option set and $c_s$ (m/s; * every claim reproduced)")


def _cell_of(c, log_edges):
    """Cell coordinate of speed ``c`` on cells at log2 speeds ``log_edges``, extrapolated
    linearly in log2 beyond them (a hertz point below the softest cell)."""
    k = np.arange(len(log_edges), dtype=float)
    v = float(np.log2(c))
    if len(log_edges) < 2 or log_edges[0] <= v <= log_edges[-1]:
        return float(np.interp(v, log_edges, k))
    lo, hi = (0, 1) if v < log_edges[0] else (-2, -1)
    return float(k[lo] + (v - log_edges[lo]) * (k[hi] - k[lo]) / (log_edges[hi] - log_edges[lo]))


def _region(ax, region):
    """C1 on the (c_N2, c_N4) plane: cells of the first option set, markers of the others."""
    if region is None or not len(region):
        ax.text(0.5, 0.5, "no N2/N4 runs at 138 mm", ha="center", transform=ax.transAxes)
        return
    names = list(dict.fromkeys(region["option_set"]))
    first = region[region["option_set"] == names[0]]
    xs = sorted(first["c_N2_m_s"].unique())
    ys = sorted(first["c_N4_m_s"].unique())
    for r in first.itertuples():
        face, text = OUTCOME_STYLE.get(r.outcome, ("white", ""))
        ax.add_patch(Rectangle((xs.index(r.c_N2_m_s) - 0.5, ys.index(r.c_N4_m_s) - 0.5), 1, 1,
                               facecolor=face, edgecolor="white", lw=1.0))
        ax.text(xs.index(r.c_N2_m_s) - 0.45, ys.index(r.c_N4_m_s) - 0.45, text, ha="left",
                va="bottom", fontsize=5, color="white")
    # the other sets' pairs at the same c_s for both (their own speeds), on the log axes
    lx, ly = np.log2(xs), np.log2(ys)
    markers = "osD^v<>p"
    for k, name in enumerate(names[1:]):
        g = region[(region["option_set"] == name)
                   & (region["c_s_N2_m_s"] == region["c_s_N4_m_s"])]
        for r in g.itertuples():
            # side by side: the sets' points often share a cell
            x = _cell_of(r.c_N2_m_s, lx) + 0.16 * (k - (len(names) - 2) / 2)
            y = _cell_of(r.c_N4_m_s, ly)
            ax.plot(x, y, markers[k % len(markers)], ms=3.5, mec="k", mew=0.5,
                    mfc=OUTCOME_STYLE.get(r.outcome, ("white", ""))[0],
                    label=name if r.Index == g.index[0] else None)
    ax.set_xlim(-0.6, len(xs) - 0.4)
    ax.set_ylim(-0.6, len(ys) - 0.4)
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([f"{c:.4g}" for c in xs], fontsize=6, rotation=90)
    ax.set_yticks(range(len(ys)))
    ax.set_yticklabels([f"{c:.4g}" for c in ys], fontsize=6)
    ax.set_xlabel("$c_{N2}$ (m/s)")
    ax.set_ylabel("$c_{N4}$ (m/s)")
    if len(names) > 1:
        ax.legend(fontsize=5, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2,
                  title="equal $c_s$", title_fontsize=5)


@styled
def compaction_figure(table, region=None, consistent=None, *, note: str = ""):
    """The compaction study at a glance: the claims table and C1's (c_N2, c_N4) region.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`shockbed.studies.compaction.claims_table` (option_set, claim, reading,
        c_s_m_s, outcome).
    region : pandas.DataFrame, optional
        :func:`shockbed.studies.compaction.c1_region`.
    consistent : dict, optional
        :func:`shockbed.studies.compaction.consistent_region` (starred in the grid).
    note : str
        Small grey text under the axes.
    """
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 5.8, 1, 2, width_ratios=[3.0, 1.25])
    axes = axes[0]
    _grid(axes[0], table, consistent or {})
    axes[0].set_title("(a) claims, readings: reproduced (green), not (red), n.a. (grey)",
                      loc="left", pad=40, fontsize=7)
    _region(axes[1], region)
    first = region["option_set"].iloc[0] if region is not None and len(region) else ""
    axes[1].set_title(f"(b) C1 at {DEEP_DEPTH_MM:g} mm\n(cells: {first})", loc="left",
                      fontsize=7)
    add_note(fig, note)
    return fig
