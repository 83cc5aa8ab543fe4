"""The ledger: outcome vocabulary, the claims' statements, the registry of checks, the
helpers every check shares, the evaluation of all claims and the ledger files.

A check is one function registered with :func:`claim`; the ledger evaluates the claims
in the order of :data:`CLAIMS`, calling each check with the inputs its registry line
names (:data:`INPUTS`). Adding a claim takes its statement in :data:`CLAIMS` (and in
``data/claims.csv``) and one decorated function.
"""
from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from io import StringIO
from pathlib import Path

import numpy as np
import pandas as pd

from ..io import atomic_output
from ..models.deformable import LEVEL as DEFORMABLE

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
NOT_TESTABLE = "not testable with this model"
NEEDS_DIGITISED = "needs digitised data"
#: the input a check needs is absent (e.g. no run at L = 138 mm); not a verdict
MISSING = "not evaluated (missing input)"
OUTCOMES = (REPRODUCED, NOT_REPRODUCED, NOT_TESTABLE, NEEDS_DIGITISED, MISSING)

#: id -> (section, paraphrased statement); the same text as data/claims.csv. The order
#: is the ledger's.
CLAIMS: dict[str, tuple[str, str]] = {
    "T1": ("2 (Table 1)", "Porosity is computed from the particle and bulk densities as "
           "1 - rho_c/rho_p and the permeability f from the Carman-Kozeny relation [1]."),
    "T2": ("4.3", "The particle response time rho_p d^2/(18 mu) is about 50 s for N1, "
           "26 s for N3 and at most 8.5 s for N2, N4 and N5."),
    "G1": ("4.1", "Above the layer (probe G) the trace shows the incident-shock jump, then "
           "the jump of the shock reflected from the layer, then a gradual rise towards the "
           "rigid-wall reflected pressure P6."),
    "G2": ("4.1", "The lower the permeability or the deeper the layer, the smoother the "
           "pressure profile behind the reflected shock (N2 at L = 22 mm vs 84 mm)."),
    "R1": ("4.1", "The reflection coefficient C_R = (P_R - P2)/(P6 - P2) is below one and "
           "decreases as the layer permeability f increases (L = 37 +- 2 mm)."),
    "R2": ("4.1", "At L = 37 mm the maximum quasi-steady pressure P_e at G equals P6 within "
           "+-3 % (C_E between 0.97 and 1.03)."),
    "R3": ("4.1", "For deeper layers the pressure at G does not reach P6 within the ~3 ms "
           "test time."),
    "S1": ("4.2", "At L = 138 mm the side-wall traces T1-T3 inside the layer are smooth, "
           "like a spreading compression fan, without sharp fronts."),
    "S2": ("4.2", "Within the test time the gas inside N2 reaches about 2.3 bar while inside "
           "a long N4 sample it reaches only about half of that; the computations show "
           "about the same."),
    "S2a": ("4.2", "Within the test time the gas inside N2 reaches about 2.3 bar (read as "
            "absolute pressure) while inside a long N4 sample it reaches only about half of "
            "that."),
    "S2t": ("4.2", "Within the test time the gas inside a long N4 sample stays well below "
            "the level reached inside N2 (the tendency of S2, whatever the reading of the "
            "level)."),
    "E1": ("4.3", "The duration of the almost linear part of the end-wall signal T4 grows "
           "strongly with L; for short layers it is shorter than the 3 ms test time."),
    "E2": ("4.3", "Beyond a layer depth L* computed and measured end-wall pressure rates of "
           "the linear part agree (filtration dominates); for shallower layers they differ "
           "(piston effect of the compaction wave)."),
    "M1": ("3.2", "The model is insensitive to changes of the porosity of up to 10 %."),
    "M2": ("4; 5", "No adjustable parameters are used: the model parameters are the same "
           "for all materials and depths."),
    "X1": ("4.2", "The measured T4 signal shows a sharp rise more than twice the "
           "simultaneous T3 pressure; the filtration model does not reproduce it, and it is "
           "attributed to the compaction wave."),
    "C1": ("4.3", "In N2 the compaction wave lags the transmitted wave: it reaches the "
           "end-wall after the transmitted wave's reflection there (the inertia of the "
           "layer); in N4 the two travel at nearly the same speed and arrive almost "
           "together."),
    "C2": ("4.3; 5", "The linear filtration part of the end-wall signal T4 begins after the "
           "maximum of the end-wall stress T5."),
    "C3": ("4.3; 5", "Below a depth L* the piston effect of the compaction wave makes the "
           "end-wall pressure rate differ from the filtration model's; beyond L* the two "
           "agree."),
    "C4": ("4.3", "After the stress maximum, T5 and T4 settle to the same equilibrium "
           "pressure, about P5 (N2, near location A)."),
    "C5": ("4.3", "After the maximum, the compressive stress signal decreases but the "
           "porosity increases until the signals from transducers T4 and T5 register the "
           "same equilibrium pressure."),
    "C6": ("4.3", "The residual effect of the compaction wave makes the signals measured by "
           "T4 higher than the calculated ones (the rigid filtration model) during the test "
           "time."),
    "C7": ("4.3", "The effect of the compaction wave on the end-wall gas pressure is "
           "stronger for the materials with smaller tau_p (N2, N4, N5) than for N1 and N3."),
}

DEPTH_TOL = 2.0           # mm: a run "at L = 37 mm" lies within 37 +- 2 mm

#: what a check may ask for (``needs`` of :func:`claim`): name -> (type, description), the
#: Parameters entry of the checks that do not document their own
INPUTS: dict[str, tuple[str, str]] = {
    "table": ("pandas.DataFrame", "Metrics table (:func:`shockbed.metrics.metrics_table`), "
              "all studies."),
    "materials": ("DataFrame, list of dict or path, optional", "Table 1 rows."),
    "datasets": ("iterable of xarray.Dataset, optional", "The production runs."),
    "levels": ("iterable of str, optional", "The model level of each dataset."),
    "digitised": ("list of DigitisedSet, optional", "Digitised points."),
    "deformable": ("pandas.DataFrame", "Metrics table of the deformable level (run_metrics "
                   "rows with the :func:`shockbed.metrics.skeleton_metrics` columns), one "
                   "stiffness."),
    "rigid": ("pandas.DataFrame", "Metrics table of the rigid (paper's) model, production "
              "rows."),
}


# ------------------------------------------------------------------ registry
@dataclass(frozen=True)
class Claim:
    """One registered check.

    Attributes
    ----------
    id : str
        Claim id, a key of :data:`CLAIMS`.
    check : callable
        ``check(*inputs) -> dict`` (a ledger row), inputs in the order of ``needs``.
    needs : tuple of str
        Keys of :data:`INPUTS`.
    """

    id: str
    check: Callable[..., dict]
    needs: tuple[str, ...]


#: id -> registered check, filled by the decorator :func:`claim`
REGISTRY: dict[str, Claim] = {}


def _inputs_doc(needs: tuple[str, ...]) -> str:
    """The Parameters and Returns sections of a check that takes ``needs``."""
    params = "".join(f"    {n} : {INPUTS[n][0]}\n        {INPUTS[n][1]}\n" for n in needs)
    return ("\n\n    Parameters\n    ----------\n" + params
            + "\n    Returns\n    -------\n    dict\n        Ledger row.\n    ")


def claim(cid: str, needs: Iterable[str] = ("table",)):
    """Decorator: register a function as the check of claim ``cid``.

    Parameters
    ----------
    cid : str
        Claim id; its statement must be in :data:`CLAIMS`.
    needs : iterable of str
        The inputs the check takes, positionally in this order (keys of :data:`INPUTS`).

    Returns
    -------
    callable
        The decorator. It returns the function, its docstring completed with the
        Parameters and Returns sections when it has none.
    """
    needs = tuple(needs)
    if cid not in CLAIMS:
        raise KeyError(f"claim {cid!r} has no statement in CLAIMS")
    if unknown := [n for n in needs if n not in INPUTS]:
        raise ValueError(f"claim {cid!r} needs unknown inputs {unknown}")

    def register(fn):
        if cid in REGISTRY:
            raise ValueError(f"claim {cid!r} is registered twice "
                             f"({REGISTRY[cid].check.__qualname__}, {fn.__qualname__})")
        if "Parameters" not in (fn.__doc__ or ""):
            fn.__doc__ = (fn.__doc__ or "").rstrip() + _inputs_doc(needs)
        REGISTRY[cid] = Claim(cid, fn, needs)
        return fn
    return register


def evaluate(ids: Iterable[str], inputs: dict) -> list[dict]:
    """Ledger rows of the claims ``ids``, each check given the inputs it needs.

    Parameters
    ----------
    ids : iterable of str
        Claim ids, in the order of the rows.
    inputs : dict
        Values of the keys of :data:`INPUTS` the checks need.

    Returns
    -------
    list of dict
        Ledger rows.
    """
    rows = []
    dropped = _dropped_note(inputs.get("table"))
    for cid in ids:
        if cid not in REGISTRY:
            raise KeyError(f"claim {cid!r} has no registered check")
        entry = REGISTRY[cid]
        row = entry.check(*(inputs[n] for n in entry.needs))
        if dropped and "table" in entry.needs:
            row["notes"] = f"{row['notes']}; {dropped}" if row.get("notes") else dropped
        rows.append(row)
    return rows


def _dropped_note(table) -> str:
    """A note on the runs of the table without some of the paper's probes ('' if none).

    Their metrics that need a dropped probe are NaN (``probes_dropped`` column of
    :func:`shockbed.metrics.run_metrics`), so a claim on them can only be missing.
    """
    if table is None or "probes_dropped" not in getattr(table, "columns", ()):
        return ""
    names = sorted({p for v in table["probes_dropped"].dropna() for p in str(v).split()})
    if not names:
        return ""
    runs = int(table["probes_dropped"].fillna("").astype(str).str.strip().astype(bool).sum())
    return (f"{runs} run(s) without probe(s) {', '.join(names)} (dropped from the scene): "
            f"their metrics that need them are NaN")


def deformable_ids() -> list[str]:
    """Ids of the claims that read the deformable-skeleton level, in ledger order."""
    return [cid for cid in CLAIMS if cid in REGISTRY and "deformable" in REGISTRY[cid].needs]


def check_one_stiffness(deformable: pd.DataFrame | None) -> None:
    """Raise ValueError if the deformable rows mix skeleton stiffnesses of one material:
    each claim reads one deformable run per case (with per-material stiffness,
    ``model.skeleton_wave_speed_scaling = 'hertz'``, the materials' speeds differ)."""
    if deformable is not None and len(deformable) and "skeleton_wave_speed_m_s" in deformable:
        by = deformable["material"] if "material" in deformable else pd.Series(
            "", index=deformable.index)
        for material, speeds in deformable["skeleton_wave_speed_m_s"].groupby(by):
            speeds = speeds.dropna().unique()
            if len(speeds) > 1:
                raise ValueError(f"compaction_claims: one stiffness at a time, got "
                                 f"{sorted(float(c) for c in speeds)} for {material or 'the runs'}")


# ------------------------------------------------------------------ row helpers
def ledger_row(cid: str, simulated: str, test: str, outcome: str, notes: str = "",
               headline: str = "") -> dict:
    """One ledger row.

    Parameters
    ----------
    cid : str
        Claim id (its statement comes from :data:`CLAIMS`).
    simulated, test, notes : str
        The ledger's texts.
    outcome : str
        One of :data:`OUTCOMES`.
    headline : str, optional
        The number behind the verdict, in a few words: kept by the compaction study's
        table, not by the ledger files.

    Returns
    -------
    dict
        ``id, statement, simulated, test, outcome, notes`` (and ``headline``).
    """
    if outcome not in OUTCOMES:
        raise ValueError(f"unknown outcome {outcome!r}")
    out = {"id": cid, "statement": CLAIMS[cid][1], "simulated": simulated, "test": test,
           "outcome": outcome, "notes": notes}
    if headline:
        out["headline"] = headline
    return out


def missing_row(cid: str, test: str, what: str) -> dict:
    """The "missing input" row of a claim (``what`` says which input)."""
    return ledger_row(cid, "", test, MISSING, what)


def outcome_of(ok: bool) -> str:
    """The outcome of a test that was evaluated."""
    return REPRODUCED if ok else NOT_REPRODUCED


def fmt(v: float, spec: str = ".3g") -> str:
    """A number as text (``nan`` for a non-finite one; text that is no number as is)."""
    try:
        v = float(v)
    except (TypeError, ValueError):
        return str(v)
    return "nan" if not math.isfinite(v) else format(v, spec)


def absent_columns(table: pd.DataFrame | None, cols: Iterable[str]) -> list[str]:
    """The columns of ``cols`` the table lacks (all of them without a table)."""
    if table is None:
        return list(cols)
    return [c for c in cols if c not in table.columns]


def lacking_row(cid: str, test: str, table: pd.DataFrame | None, cols) -> dict | None:
    """The "missing input" row of a claim whose metrics table lacks ``cols``, else None."""
    absent = absent_columns(table, cols)
    return missing_row(cid, test, f"missing columns {absent}") if absent else None


def study_of(table: pd.DataFrame) -> pd.Series:
    """The ``study`` column, normalised (blank, lower case)."""
    return table["study"].fillna("").astype(str).str.strip().str.lower()


def production_runs(table: pd.DataFrame) -> pd.DataFrame:
    """Rows that stand for the paper's configurations (see the package notes).

    Parameters
    ----------
    table : pandas.DataFrame
        The metrics table.

    Returns
    -------
    pandas.DataFrame
        The production subset (a copy).
    """
    if table is None or table.empty:
        return pd.DataFrame(columns=[] if table is None else table.columns)
    if "study" in table.columns:
        return table[study_of(table).isin(["", "production"])].copy()
    if not {"material", "depth_mm", "eps"} <= set(table.columns):
        return table.copy()
    keep = []
    for _, gm in table.groupby("material", sort=False):
        e_all = gm["eps"].to_numpy(dtype=float).round(9)
        vals, counts = np.unique(e_all, return_counts=True)
        tied = vals[counts == counts.max()]
        nominal = tied[np.argmin(np.abs(tied - np.median(e_all)))]
        for _, g in gm.groupby("depth_mm", sort=False):
            e = g["eps"].to_numpy(dtype=float)
            keep.append(g.index[int(np.argmin(np.abs(e - nominal)))])
    return table.loc[sorted(keep)].copy()


def deformable_runs(table: pd.DataFrame | None) -> pd.DataFrame | None:
    """Rows of the deformable-skeleton level (``study`` column), None without that column."""
    if table is None or "study" not in table.columns:
        return None
    return table[study_of(table) == DEFORMABLE]


def near_depth(depth_mm: pd.Series, depth: float) -> pd.Series:
    """Which depths lie within :data:`DEPTH_TOL` of ``depth``."""
    return np.abs(depth_mm.astype(float) - depth) <= DEPTH_TOL


def at_depth(table: pd.DataFrame, depth: float) -> pd.DataFrame:
    """Rows at ``depth`` +- :data:`DEPTH_TOL`."""
    return table[near_depth(table["depth_mm"], depth)]


def with_values(table: pd.DataFrame, cols) -> tuple[pd.DataFrame, int]:
    """Rows with every column of ``cols`` present, and how many were left out.

    A run computed at a cheaper model level carries only the metrics the model-hierarchy
    study validated for it; the others are blank, and a claim does not count them.
    """
    keep = table[list(cols)].notna().all(axis=1)
    return table[keep], int((~keep).sum())


def as_bool(values: pd.Series) -> pd.Series:
    """Booleans of a column that may have come back from a CSV as text."""
    return values.map(lambda v: v is True or str(v).strip().lower() in ("true", "1", "1.0"))


def strictly(values: np.ndarray, increasing: bool) -> bool:
    """Whether ``values`` strictly increase (or, ``increasing=False``, decrease)."""
    d = np.diff(np.asarray(values, dtype=float))
    return bool(np.all(d > 0) if increasing else np.all(d < 0))


# ------------------------------------------------------------------ the ledger
def evaluate_claims(
    table: pd.DataFrame,
    datasets: Iterable | None = None,
    materials=None,
    digitised: list | None = None,
    levels: Iterable | None = None,
) -> list[dict]:
    """Evaluate every claim, in the order of :data:`CLAIMS`.

    Parameters
    ----------
    table : pandas.DataFrame
        Metrics table (:func:`shockbed.metrics.metrics_table`); rows with ``study ==
        "deformable"`` are the deformable-skeleton level (claims C1-C7, X1: see
        :func:`shockbed.claims.compaction_claims`), compared with the production rows.
    datasets : iterable of xarray.Dataset, optional
        Production runs (claim M2).
    materials : DataFrame, list of dict or path, optional
        Table 1 rows (claims T1, T2).
    digitised : list of DigitisedSet, optional
        Digitised points (claim E2).
    levels : iterable of str, optional
        Model level of each dataset (claim M2 compares the model within a level).

    Returns
    -------
    list of dict
        Ledger rows.
    """
    deformable = deformable_runs(table)
    check_one_stiffness(deformable)
    inputs = {"table": table, "materials": materials, "datasets": datasets,
              "levels": levels, "digitised": digitised, "deformable": deformable,
              "rigid": production_runs(table) if table is not None else None}
    return evaluate(CLAIMS, inputs)


def _write_text(path: Path, text: str) -> None:
    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_ledger(rows: list[dict], csv_path, md_path) -> None:
    """Write the ledger as CSV and as a markdown table (both atomically).

    Parameters
    ----------
    rows : list of dict
        Rows from :func:`evaluate_claims`.
    csv_path, md_path : str or path-like
        Output files (e.g. results/claims.csv, results/claims.md).
    """
    cols = ["id", "statement", "simulated", "test", "outcome", "notes"]
    buf = StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({c: r.get(c, "") for c in cols})
    _write_text(Path(csv_path), buf.getvalue())

    def cell(v) -> str:
        return str(v).replace("|", "\\|").replace("\n", " ")

    counts = {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES}
    lines = ["# Claims ledger", "",
             "Each statement of the paper (paraphrased), the simulated quantity, the test "
             "fixed before the runs, and the outcome. A failed claim is a finding.", "",
             ", ".join(f"{o}: {n}" for o, n in counts.items() if n), "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r.get(c, "")) for c in cols) + " |" for r in rows]
    _write_text(Path(md_path), "\n".join(lines) + "\n")
