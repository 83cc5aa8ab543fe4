"""The compaction study: claims C1-C7 and X1 against the skeleton stiffness.

The deformable-skeleton level has one assumed parameter, the dry-skeleton wave speed
``model.skeleton_wave_speed`` (c_s, default 200 m/s, uncertain by a factor of about 2:
docs/deformable.md). This study runs, for every material of ``compaction_study``, the
rigid model (the paper's) and the deformable level at each c_s of ``wave_speeds_m_s``
on the study grid, at every study depth, to the production scene's end time (claim C4
reads 5-6 ms). It keeps each run's :func:`shockbed.metrics.run_metrics` row (with the
:func:`shockbed.metrics.skeleton_metrics` columns) and its wall time, and evaluates the
claims per stiffness with :func:`shockbed.claims.compaction_claims` -- the function the
ledger uses at the default stiffness. No fitting: the table reports what each stiffness
gives.

Outputs (:func:`targets`): ``{root}/studies/compaction.csv`` (one row per claim and
stiffness: outcome, the number behind it, the ledger texts, the cost of that stiffness),
``{root}/studies/compaction_runs.csv`` (one row per run) and
``{root}/figures/compaction.png/.pdf``.
"""

from __future__ import annotations

import math
import time

import pandas as pd

from ..claims import compaction_claims, compaction_ids
from ..constants import DEEP_DEPTH_MM, FIG03_DEPTH_MM
from ..io import write_csv
from ..metrics import against_reference, run_metrics
from ..runs import DEFORMABLE, deformable_overrides, scene_for
from ..scene import DEFAULT_SKELETON_WAVE_SPEED, Scene
from ..simulate import simulate
from .rule_files import file_list

#: the ``skeleton`` column of the study's runs: the rigid model (the paper's), or the
#: deformable level (:data:`shockbed.runs.DEFORMABLE`) at one of the study's stiffnesses
RIGID = "rigid"
KEYS = ("cells_per_mm", "materials", "depths_mm", "wave_speeds_m_s")
#: the claims need these cases (C1: N2, N4 at 138 mm; C4: N2 at 37 mm)
NEEDED_MATERIALS = ("N2", "N4")
NEEDED_DEPTHS = (FIG03_DEPTH_MM, DEEP_DEPTH_MM)
#: claim C4 averages 5-6 ms: the runs must reach it
T_END_MIN_MS = 6.0


# ------------------------------------------------------------------ config
def study_config(cfg: dict) -> dict:
    """The ``compaction_study`` section of a variant config (KeyError names what is missing)."""
    if "compaction_study" not in cfg:
        raise KeyError("compaction_study is missing")
    cs = cfg["compaction_study"]
    for key in KEYS:
        if key not in cs:
            raise KeyError(f"compaction_study.{key} is missing")
    return cs


def study_scene(cfg: dict, material: str, depth_mm: float, wave_speed: float | None) -> dict:
    """Scene of one study run: the production scene on the study grid, rigid when
    ``wave_speed`` is None, else deformable with that skeleton wave speed (m/s)."""
    over = {} if wave_speed is None else {**deformable_overrides(cfg),
                                          "model.skeleton_wave_speed": float(wave_speed)}
    over["numerics.cells_per_mm"] = float(study_config(cfg)["cells_per_mm"])   # its own grid
    return scene_for(cfg, material, depth_mm, over)


def check(cfg: dict) -> None:
    """Checks the schema cannot express; builds every study scene once.

    Raises
    ------
    KeyError, ValueError
        Naming the key and the allowed values.
    """
    cs = study_config(cfg)
    lacking = [m for m in NEEDED_MATERIALS if m not in cs["materials"]]
    if lacking:
        raise ValueError(f"compaction_study.materials lacks {lacking} (claims C1, C4 need N2 "
                         "and N4)")
    lacking = [d for d in NEEDED_DEPTHS if d not in cs["depths_mm"]]
    if lacking:
        raise ValueError(f"compaction_study.depths_mm lacks {lacking} mm (claims C1, C4 read "
                         "37 and 138 mm)")
    t_end = float(cfg["scene"]["output"]["t_end_ms"])
    if t_end < T_END_MIN_MS:
        raise ValueError(f"compaction_study: scene.output.t_end_ms = {t_end:g} must be >= "
                         f"{T_END_MIN_MS:g} (claim C4 reads 5-6 ms)")
    for material in cs["materials"]:
        for depth in cs["depths_mm"]:
            for c in [None, *cs["wave_speeds_m_s"]]:
                study_scene(cfg, material, depth, c)


# ------------------------------------------------------------------ the runs
def spec_material(cfg: dict, material: str) -> dict:
    """Everything one study job needs: the scenes of one material, rigid and at each c_s."""
    cs = study_config(cfg)
    speeds = [float(c) for c in cs["wave_speeds_m_s"]]
    return {"material": material, "depths_mm": [int(d) for d in cs["depths_mm"]],
            "wave_speeds_m_s": speeds,
            "scenes": {RIGID: {str(d): study_scene(cfg, material, d, None)
                               for d in cs["depths_mm"]},
                       **{f"{c:g}": {str(d): study_scene(cfg, material, d, c)
                                     for d in cs["depths_mm"]} for c in speeds}}}


def run_material(spec: dict, progress=print) -> pd.DataFrame:
    """Run the rigid model and every stiffness of one material at every study depth.

    Returns
    -------
    pandas.DataFrame
        One row per run: ``skeleton`` (rigid/deformable), ``c_s_m_s`` (NaN for rigid),
        the :func:`shockbed.metrics.run_metrics` columns, for a deformable run its T4
        against the rigid run's (:func:`shockbed.metrics.against_reference`, claims C3,
        C6, C7), and the cost
        ``wall_s`` (the compiled loop), ``total_s`` (the call), ``steps``.
    """
    rows = []
    keys = [(RIGID, None)] + [(f"{c:g}", c) for c in spec["wave_speeds_m_s"]]
    for depth in spec["depths_mm"]:
        rigid = None
        for key, c in keys:         # the rigid run first: its section sets C3's interval
            scene = Scene.from_dict(spec["scenes"][key][str(depth)])
            start = time.perf_counter()
            ds = simulate(scene)
            total = time.perf_counter() - start
            row = {"skeleton": RIGID if c is None else DEFORMABLE,
                   "c_s_m_s": math.nan if c is None else float(c),
                   **run_metrics(ds), "wall_s": float(ds.attrs["wall_time_s"]),
                   "total_s": float(total), "steps": int(ds.attrs["steps"])}
            if c is None:
                rigid = ds
            else:
                row.update(against_reference(ds, rigid))
            rows.append(row)
            if progress:
                progress(f"{spec['material']} L={depth} {key}: wall {row['wall_s']:.2f} s")
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ the tables
def _cases(df: pd.DataFrame) -> set:
    """The (material, depth) cases of a run table."""
    return set(zip(df["material"], df["depth_mm"].astype(float)))


def cost_ratio(run_table: pd.DataFrame, c_s: float) -> float:
    """Summed wall time of the deformable runs at ``c_s`` over that of the rigid runs of
    the same cases (``run_table``: rows of :func:`run_material`)."""
    d = run_table[(run_table["skeleton"] == DEFORMABLE) & (run_table["c_s_m_s"] == float(c_s))]
    r = run_table[run_table["skeleton"] == RIGID]
    r = r[[k in _cases(d) for k in zip(r["material"], r["depth_mm"].astype(float))]]
    wall = float(r["wall_s"].sum())
    return float(d["wall_s"].sum()) / wall if wall > 0 else math.nan


def claims_table(run_table: pd.DataFrame, default_c_s: float | None = None) -> pd.DataFrame:
    """The claims on the deformable level (:func:`~shockbed.claims.compaction_ids`: C1-C7,
    X1) at each stiffness of ``run_table`` (the ledger's function per c_s).

    Parameters
    ----------
    run_table : pandas.DataFrame
        Rows of :func:`run_material` for all materials.
    default_c_s : float, optional
        The scene's default stiffness, flagged in column ``default``.

    Returns
    -------
    pandas.DataFrame
        ``claim, c_s_m_s, default, outcome, headline, cost_ratio, simulated, test,
        notes`` (one row per claim and stiffness, claims in the order of
        :func:`~shockbed.claims.compaction_ids`).
    """
    rigid = run_table[run_table["skeleton"] == RIGID]
    rows = []
    for c in sorted(run_table.loc[run_table["skeleton"] == DEFORMABLE, "c_s_m_s"].unique()):
        d = run_table[(run_table["skeleton"] == DEFORMABLE) & (run_table["c_s_m_s"] == c)]
        cost = cost_ratio(run_table, c)
        for r in compaction_claims(d, rigid[[k in _cases(d) for k in
                                             zip(rigid["material"], rigid["depth_mm"])]]):
            rows.append({"claim": r["id"], "c_s_m_s": float(c),
                         "default": default_c_s is not None and float(c) == float(default_c_s),
                         "outcome": r["outcome"], "headline": r.get("headline", ""),
                         "cost_ratio": cost, "simulated": r["simulated"], "test": r["test"],
                         "notes": r["notes"],
                         **{f"l_star_mm_{m}": v for m, v in r.get("l_star_mm", {}).items()}})
    out = pd.DataFrame(rows)
    order = {cid: k for k, cid in enumerate(compaction_ids())}
    return out.sort_values(["claim", "c_s_m_s"], key=lambda s: s.map(order) if s.name ==
                           "claim" else s, kind="stable").reset_index(drop=True)


def markdown(table: pd.DataFrame) -> str:
    """The claims-against-stiffness table as markdown (rows: claims, columns: c_s)."""
    speeds = sorted(table["c_s_m_s"].unique())
    default = {float(c) for c in table.loc[table["default"].astype(bool), "c_s_m_s"]}
    head = ["claim"] + [f"{c:g} m/s" + (" (default)" if c in default else "") for c in speeds]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for cid, g in table.groupby("claim", sort=False):
        cell = {float(c): f"{o}: {h}" for c, o, h in zip(g["c_s_m_s"], g["outcome"], g["headline"])}
        lines.append("| " + " | ".join([cid] + [cell.get(c, "") for c in speeds]) + " |")
    cost = table.drop_duplicates("c_s_m_s").set_index("c_s_m_s")["cost_ratio"]
    lines.append("| cost (deformable/rigid wall time) | "
                 + " | ".join(f"{cost[c]:.2f}" for c in speeds) + " |")
    return "\n".join(lines) + "\n"


def combine(case_csvs, default_c_s, out_table, out_runs, figure=None, note: str = ""):
    """Gather the per-material tables, evaluate the claims per stiffness, write the
    tables and the figure (each atomically)."""
    run_table = pd.concat([pd.read_csv(p) for p in case_csvs], ignore_index=True)
    write_csv(run_table, out_runs)
    table = claims_table(run_table, default_c_s)
    write_csv(table, out_table)
    if figure:
        # matplotlib only here: the rules import this module to build their specs
        from ..figures.compaction import compaction_figure
        from ..figures.style import save_figure

        save_figure(compaction_figure(table, run_table, note=note), figure)
    print(markdown(table))
    return table


def task(name: str, inputs: dict, outputs: dict, spec: dict) -> None:
    """Entry point of the study rules (workflow/rules/studies_*.smk)."""
    if name == "material":
        write_csv(run_material(spec), outputs["csv"])
    elif name == "combine":
        combine(file_list(inputs["cases"]), spec["default_c_s"], outputs["table"],
                outputs["runs"], outputs.get("png"), note=spec.get("note", ""))
    else:
        raise ValueError(f"unknown task {name!r} of the compaction study")


def combine_spec(cfg: dict) -> dict:
    """What the combine step needs of a variant config: the default stiffness."""
    model = cfg["scene"].get("model", {})
    return {"default_c_s": float(model.get("skeleton_wave_speed", DEFAULT_SKELETON_WAVE_SPEED))}


def targets(cfg: dict, root: str) -> list[str]:
    """Outputs of the compaction study of a variant."""
    return [f"{root}/studies/compaction.csv", f"{root}/studies/compaction_runs.csv",
            f"{root}/figures/compaction.png", f"{root}/figures/compaction.pdf"]
