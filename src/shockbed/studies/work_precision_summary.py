"""The work-precision study's table and its markdown summary.

:mod:`shockbed.studies.work_precision` runs every method on every grid and writes
one row per run and quantity.  This module holds what follows from those rows
alone, with no run, scene or file: the vocabulary of the table
(:data:`REFERENCE`, the quantities), the helpers on plain arrays that read it
(:func:`observed_order`, :func:`pair_orders`, :func:`pareto_mask`,
:func:`cost_at_error`), the finished table (:func:`finish_table`: observed
orders and the Pareto front) and the summary (:func:`summary_markdown`: how far
the production grid is from converged, which default the numbers justify, the
observed orders, the failed runs and the gas-column check).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

#: quantities of the shock scenes, and of the Sod problem
TRACE_QUANTITIES = ("G", "T4")
METRIC_QUANTITIES = ("C_R", "C_E", "T4_slope")
SCENE_QUANTITIES = TRACE_QUANTITIES + METRIC_QUANTITIES
SOD_QUANTITY = "sod_density"
#: the quantities a method's speed is judged by (full traces, not single numbers)
JUDGED_QUANTITIES = TRACE_QUANTITIES + (SOD_QUANTITY,)
#: the ``method`` of the rows of a case's reference run
REFERENCE = "reference"
#: the quantities of the convergence section, in its order, and their names there
CONVERGENCE_ORDER = (("C_R", "C_R"), ("C_E", "C_E"), ("T4_slope", "T4 slope"), ("G", "G"),
                     ("T4", "T4"))


# =========================================================== helpers on plain arrays
def _finite_positive(h, err):
    h = np.asarray(h, dtype=float)
    e = np.asarray(err, dtype=float)
    keep = np.isfinite(h) & np.isfinite(e) & (h > 0) & (e > 0)
    return h[keep], e[keep]


def observed_order(h, err) -> float:
    """Least-squares slope of log(error) against log(h): the observed order.

    Parameters
    ----------
    h, err : array_like
        Grid spacings and errors; pairs with a non-finite or non-positive
        value are left out.

    Returns
    -------
    float
        The order, NaN with fewer than two usable pairs.
    """
    h, e = _finite_positive(h, err)
    if np.unique(h).size < 2:
        return math.nan
    return float(np.polyfit(np.log(h), np.log(e), 1)[0])


def pair_orders(h, err) -> np.ndarray:
    """Order between each grid and the next coarser one, log(e_c/e_f)/log(h_c/h_f).

    Parameters
    ----------
    h, err : array_like
        Grid spacings and errors, in any order.

    Returns
    -------
    ndarray
        One value per input pair, in the input order; NaN for the coarsest
        grid and where an error is not finite and positive.
    """
    h = np.asarray(h, dtype=float)
    e = np.asarray(err, dtype=float)
    out = np.full(h.size, math.nan)
    order = np.argsort(-h)               # coarse to fine
    for prev, cur in zip(order[:-1], order[1:]):
        ok = all(np.isfinite(x) and x > 0 for x in (h[prev], h[cur], e[prev], e[cur]))
        if ok and h[prev] != h[cur]:
            out[cur] = math.log(e[prev] / e[cur]) / math.log(h[prev] / h[cur])
    return out


def pareto_mask(cost, err) -> np.ndarray:
    """Points not dominated in (cost, error): no other point is cheaper and at least as accurate.

    Parameters
    ----------
    cost, err : array_like
        Cost (wall time) and error of each point; non-finite points are never
        on the front.

    Returns
    -------
    ndarray of bool
    """
    c = np.asarray(cost, dtype=float)
    e = np.asarray(err, dtype=float)
    ok = np.isfinite(c) & np.isfinite(e)
    mask = np.zeros(c.size, dtype=bool)
    best = math.inf
    for i in sorted(np.flatnonzero(ok), key=lambda k: (c[k], e[k])):
        if e[i] < best:
            mask[i] = True
            best = e[i]
    return mask


def cost_at_error(cost, err, target) -> float:
    """Cost at which a refinement path first reaches ``target``, interpolated log-log.

    Parameters
    ----------
    cost, err : array_like
        Cost and error of one method on its grids.
    target : float
        The error to reach.

    Returns
    -------
    float
        Walking from the cheapest run, the cost where the error first falls to
        ``target`` (log-linear interpolation between the two runs that bracket
        it); the cheapest run's cost if it already does; NaN if no run does.
    """
    c = np.asarray(cost, dtype=float)
    e = np.asarray(err, dtype=float)
    ok = np.isfinite(c) & np.isfinite(e) & (c > 0) & (e > 0)
    c, e = c[ok], e[ok]
    if c.size == 0 or not (math.isfinite(target) and target > 0):
        return math.nan
    order = np.argsort(c)
    c, e = c[order], e[order]
    if e[0] <= target:
        return float(c[0])
    for k in range(1, c.size):
        if e[k] <= target:
            w = math.log(target / e[k - 1]) / math.log(e[k] / e[k - 1])
            return float(math.exp(math.log(c[k - 1]) + w * math.log(c[k] / c[k - 1])))
    return math.nan


# =========================================================== the finished table
def finish_table(parts):
    """Concatenate case tables and add orders, Pareto flags and the default's markers.

    Parameters
    ----------
    parts : sequence of pandas.DataFrame
        Outputs of :func:`shockbed.studies.work_precision.run_case` and
        :func:`~shockbed.studies.work_precision.run_sod`.

    Returns
    -------
    pandas.DataFrame
        :data:`shockbed.studies.work_precision.COLUMNS` plus ``order_fit``
        (observed order of the method over all its grids), ``order_pair``
        (against the next coarser grid) and ``pareto`` (on the cost-error front
        of its case and quantity).
    """
    df = pd.concat(list(parts), ignore_index=True)
    df["order_fit"] = math.nan
    df["order_pair"] = math.nan
    df["pareto"] = False
    is_method = df["method"] != REFERENCE
    for _, idx in df[is_method].groupby(["case", "method", "quantity"]).groups.items():
        sub = df.loc[idx]
        df.loc[idx, "order_fit"] = observed_order(sub["dx"], sub["error"])
        df.loc[idx, "order_pair"] = pair_orders(sub["dx"], sub["error"])
    for _, idx in df[is_method].groupby(["case", "quantity"]).groups.items():
        sub = df.loc[idx]
        df.loc[idx, "pareto"] = pareto_mask(sub["wall_s"], sub["error"])
    return df


# =========================================================== the summary
def _pct(x):
    return f"{100.0 * x:.2g} %" if math.isfinite(x) else "n/a"


def _num(x, fmt=".3g"):
    return format(x, fmt) if isinstance(x, (int, float)) and math.isfinite(x) else "n/a"


def _when(t, t_check):
    return f"{t * 1e3:.2f} ms" if math.isfinite(t) else f"not before {t_check * 1e3:.2f} ms"


def _sod_target_cells(rows, default):
    """The Sod grid whose error sets the target: the middle one of the default's grids."""
    cells = sorted(rows[(rows["case"] == "sod") & (rows["method"] == default)]["cells"])
    return int(cells[len(cells) // 2]) if cells else 0


def _target_error(sub, default, prod, case):
    """The default's error on the production grid (Sod: on its middle grid)."""
    d = sub[sub["method"] == default]
    if case == "sod":
        row = d[d["cells"] == _sod_target_cells(sub, default)]
        return float(row["error"].iloc[0]) if len(row) else math.nan
    row = d[d["cells_per_mm"] == prod]
    return float(row["error"].iloc[0]) if len(row) else math.nan


def _case_quantities(method_rows, materials, quantities):
    """(case, quantity) pairs: each material with each of ``quantities``, then Sod if it ran."""
    return [(c, q) for c in materials for q in quantities] + \
        ([("sod", SOD_QUANTITY)] if (method_rows["case"] == "sod").any() else [])


def _setup_lines(df, method_rows, info, labels):
    """The title, the study's set-up and its reference runs."""
    default, prod, ref_cpm = info["default_method"], info["production_cells_per_mm"], \
        info["reference_cells_per_mm"]
    lines = ["# Work-precision study (computed; do not edit by hand)", ""]
    lines.append(
        f"Scenes: {', '.join(info['materials'])} at L = {info['depth_mm']:g} mm, gas column "
        f"{info['column_mm']:g} mm, t_end = {info['t_end_ms']:g} ms; grids "
        f"{', '.join(f'{x:g}' for x in info['levels'])} cells/mm against a reference at "
        f"{ref_cpm:g} cells/mm ({ref_cpm / prod:g}x the production grid of {prod:g} cells/mm) "
        f"with {labels.get(default, default)}; Sod on "
        f"{', '.join(str(c) for c in info['sod_cells'])} cells against the exact solution. "
        f"Wall time of the compiled loop, fastest of up to {info['timing']['repeats']} runs; "
        "compilation / numba-cache loading took "
        f"{_num(float(method_rows['compile_s'].median()), '.2f')} s "
        "per process (median), not included.")
    refs = df[df["method"] == REFERENCE].drop_duplicates("case")
    if len(refs):
        lines += ["", "Reference runs: " + "; ".join(
            f"{r['case']} {int(r['cells'])} cells x {int(r['steps'])} steps in "
            f"{r['wall_s']:.0f} s" for _, r in refs.iterrows()) + "."]
    return lines


def _convergence_lines(method_rows, info):
    """The default's errors on the production grid, per material."""
    default, prod = info["default_method"], info["production_cells_per_mm"]
    lines = ["## How far the production grid is from converged", ""]
    at = method_rows[(method_rows["method"] == default) & (method_rows["cells_per_mm"] == prod)]
    for case in info["materials"]:
        sub = at[at["case"] == case].set_index("quantity")
        if sub.empty:
            continue
        text = "; ".join(_error_text(sub.loc[q], q, name) for q, name in CONVERGENCE_ORDER)
        lines.append(f"- {case}, {prod:g} cells/mm: {text}.")
    return lines


def _error_text(row, quantity, name):
    """One quantity's error in words: a trace's relative L1, a metric's value against the
    reference's."""
    if row["status"] != "ok":
        return f"{name}: {row['status']}"
    if quantity in TRACE_QUANTITIES:
        return f"{name} trace within {_pct(row['error'])} (relative L1)"
    return (f"{name} within {_pct(row['error'])} of the reference "
            f"({_num(row['value'], '.4g')} against {_num(row['reference_value'], '.4g')})")


def _cost_lines(method_rows, info, labels):
    """The cost-ratio table of every method against the default.

    Returns
    -------
    (list of str, dict)
        The lines, and per method its cost ratio on each judged (case, quantity).
    """
    default, prod = info["default_method"], info["production_cells_per_mm"]
    lines = ["## Which default the numbers justify", ""]
    sod_grid = _sod_target_cells(method_rows, default)
    lines.append(f"Cost of each method to reach the error of the default ({labels.get(default)}) "
                 f"on the production grid (Sod: on {sod_grid} cells), relative to the default's "
                 "cost (log-log interpolation along each method's grids; n/a: not reached on the "
                 "grids run):")
    lines.append("")
    cases = _case_quantities(method_rows, info["materials"], TRACE_QUANTITIES)
    header = "| method | " + " | ".join(f"{c} {q}" for c, q in cases) + " | on Pareto front |"
    lines += [header, "|" + "---|" * (len(cases) + 2)]
    ratios = {}
    for m in method_rows["method"].unique():
        cells, on_front = [], 0
        for c, q in cases:
            sub = method_rows[(method_rows["case"] == c) & (method_rows["quantity"] == q)]
            target = _target_error(sub, default, prod, c)
            mine = sub[sub["method"] == m]
            cost = cost_at_error(mine["wall_s"], mine["error"], target)
            own = cost_at_error(sub[sub["method"] == default]["wall_s"],
                                sub[sub["method"] == default]["error"], target)
            r = cost / own if math.isfinite(cost) and own > 0 else math.nan
            ratios.setdefault(m, []).append(r)
            cells.append(_num(r, ".2f"))
            on_front += int(mine["pareto"].any())
        lines.append(f"| {labels[m]} | " + " | ".join(cells) + f" | {on_front}/{len(cases)} |")
    lines.append("")
    cheaper = [f"{labels[m]} on {c} {q} ({_num(r[k], '.2f')})"
               for m, r in ratios.items() if m != default
               for k, (c, q) in enumerate(cases) if math.isfinite(r[k]) and r[k] < 1.0]
    if cheaper:
        lines.append("Cheaper than the default on single quantities: " + "; ".join(cheaper) + ".")
        lines.append("")
    return lines, ratios


def _verdict_lines(ratios, info, labels):
    """Each alternative faster, slower or a tie (median cost ratio), and the conclusion."""
    default = info["default_method"]
    med = {m: float(np.median([x if math.isfinite(x) else math.inf for x in r]))
           for m, r in ratios.items()}
    tol = float(info["timing"].get("tie_tolerance", 0.0))
    lines = [f"Verdict per alternative, from the median cost ratio over the quantities (a "
             f"quantity not reached counts as infinitely expensive; ratios within "
             f"{_pct(tol)} of 1 are ties: wall times on a shared machine vary by that much "
             "between runs):", ""]
    verdicts = {}
    for m, r in med.items():
        if m == default:
            continue
        if r > 1.0 + tol:
            verdicts[m] = "slower"
            text = (f"the default is faster (median ratio {_num(r, '.2f')})" if math.isfinite(r)
                    else "the default is faster (the alternative misses its accuracy on most "
                    "quantities)")
        elif r < 1.0 / (1.0 + tol):
            verdicts[m] = "faster"
            text = f"faster than the default (median ratio {_num(r, '.2f')})"
        else:
            verdicts[m] = "tie"
            text = f"a tie within the timing noise (median ratio {_num(r, '.2f')})"
        lines.append(f"- {labels[m]}: {text}.")
    lines.append("")
    faster = [labels[m] for m, v in verdicts.items() if v == "faster"]
    ties = [labels[m] for m, v in verdicts.items() if v == "tie"]
    if faster:
        lines.append("The numbers do not justify the default: " + ", ".join(faster) +
                     " reach its accuracy at clearly less wall time.")
    elif ties:
        lines.append("The numbers justify the default against every alternative but "
                     + ", ".join(ties) + ", which cost the same within the timing noise.")
    else:
        lines.append("The numbers justify the default: every alternative needs clearly more "
                     "wall time to reach its accuracy.")
    return lines


def _order_lines(method_rows, info, labels):
    """The observed order of every method and quantity (fit over all grids)."""
    lines = ["## Observed orders (least-squares fit over all grids)", ""]
    qs = _case_quantities(method_rows, info["materials"], SCENE_QUANTITIES)
    lines += ["| method | " + " | ".join(f"{c} {q}" for c, q in qs) + " |",
              "|" + "---|" * (len(qs) + 1)]
    for m in method_rows["method"].unique():
        vals = []
        for c, q in qs:
            sub = method_rows[(method_rows["case"] == c) & (method_rows["quantity"] == q)
                              & (method_rows["method"] == m)]
            vals.append(_num(float(sub["order_fit"].iloc[0]), ".2f") if len(sub) else "n/a")
        lines.append(f"| {labels[m]} | " + " | ".join(vals) + " |")
    return lines


def _failed_lines(method_rows):
    """One line per run that failed (grid, method, the first words of its error)."""
    failed = method_rows[method_rows["status"] != "ok"].drop_duplicates(
        ["case", "method", "cells_per_mm", "cells"])
    lines = ["## Failed runs", ""]
    if failed.empty:
        lines.append("None.")
    for _, r in failed.iterrows():
        grid = f"{r['cells_per_mm']:g} cells/mm" if math.isfinite(r["cells_per_mm"]) else \
            f"{int(r['cells'])} cells"
        lines.append(f"- {r['case']}, {r['label']}, {grid}: {r['status']}")
    return lines


def _column_lines(column):
    """The gas-column check: the study column against the long one."""
    return ["## Gas column", "",
            f"The study column of {column['column_mm']:g} mm against the "
            f"{column['long_column_mm']:g} mm "
            f"one: the formula puts the far-boundary reflection at G at "
            f"{column['arrival_G_formula_s'] * 1e3:.2f} ms; the traces first differ by more than "
            f"{column['tolerance_fraction']:g} (p5 - p1) at "
            f"{_when(column['first_difference_G_s'], column['t_check_s'])} at G and "
            f"{_when(column['first_difference_T4_s'], column['t_check_s'])} at T4; within the "
            f"window to {column['t_end_s'] * 1e3:g} ms they differ by at most "
            f"{_num(column['max_difference_window_G'], '.2g')} (G) and "
            f"{_num(column['max_difference_window_T4'], '.2g')} (T4) of p5 - p1."]


def summary_markdown(df, info: dict, column: dict) -> str:
    """The study's summary for the README, every number taken from ``df``.

    Parameters
    ----------
    df : pandas.DataFrame
        :func:`finish_table`.
    info : dict
        :func:`shockbed.studies.work_precision.spec_combine`: the default
        method, production and reference grids, the study scene.
    column : dict
        :func:`shockbed.studies.work_precision.column_check`.

    Returns
    -------
    str
        Markdown.
    """
    labels = df.drop_duplicates("method").set_index("method")["label"].to_dict()
    method_rows = df[df["method"] != REFERENCE]
    cost, ratios = _cost_lines(method_rows, info, labels)
    sections = (_convergence_lines(method_rows, info),
                cost + _verdict_lines(ratios, info, labels),
                _order_lines(method_rows, info, labels),
                _failed_lines(method_rows),
                _column_lines(column))
    lines = _setup_lines(df, method_rows, info, labels)
    for section in sections:
        lines += [""] + section
    return "\n".join(lines) + "\n"
