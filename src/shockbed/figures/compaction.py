"""Figure of the compaction study: claims C1-C7, X1 against the skeleton stiffness.

:func:`compaction_figure` draws the outcome of each claim at each stiffness c_s (the
table of :func:`shockbed.studies.compaction.claims_table`), the numbers the verdicts
rest on against c_s (C1's delays, T5's maximum, X1's T4/T3 ratio, C3's L*) and the cost
of the deformable level relative to the rigid model.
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
def compaction_figure(table, run_table, *, note: str = ""):
    """Claims against the skeleton stiffness, the numbers behind them, and the cost.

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
