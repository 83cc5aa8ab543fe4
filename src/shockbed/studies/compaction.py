"""The compaction study: claims C1-C7 and X1 against the skeleton's physics.

The deformable-skeleton level's assumed parameters are the dry-skeleton wave speed
``model.skeleton_wave_speed`` (c_s, default 200 m/s, uncertain by a factor of about 2:
docs/deformable.md) and the dissipative options the paper names: side-wall friction
(``model.wall_friction``), compaction viscosity (``model.compaction_viscosity``), the
per-material stiffness (``model.skeleton_wave_speed_scaling``) and, after the merge, the
skeleton's law. ``compaction_study.option_sets`` holds named sets of deformable scene
overrides (parsed by :func:`shockbed.studies.convergence.named_sets`, the convergence
study's parser), each with an optional subset of ``materials``, ``depths_mm`` and
``wave_speeds_m_s`` (default: the study's full lists). For every option set and material
the study runs the rigid model (the paper's) and the deformable level at each c_s of
the set, on the study grid, at every depth of the set, to the production scene's end
time (claim C4 reads 5-6 ms). It keeps each run's :func:`shockbed.metrics.run_metrics`
row and its wall time, and evaluates the claims per option set and stiffness with
:func:`shockbed.claims.compaction_claims` -- the function the ledger uses at the default
stiffness -- one row per claim, reading, option set and c_s. No fitting: the table
reports what each point gives.

Outputs (:func:`targets`): ``{root}/studies/compaction.csv`` (claims table),
``{root}/studies/compaction_runs.csv`` (one row per run),
``{root}/studies/compaction_c1_region.csv`` (C1 for every pair (c_N2, c_N4) of an option
set's runs at 138 mm: :func:`c1_region`), ``{root}/studies/compaction.md`` (the table and,
per option set, the c_s at which every claim is reproduced: :func:`consistent_region`)
and ``{root}/figures/compaction.png/.pdf`` (the table at a glance),
``{root}/figures/compaction_stiffness.png/.pdf`` (the numbers behind the first option set's
verdicts against c_s).
"""

from __future__ import annotations

import math
import time

import pandas as pd

from ..claims import compaction_claims, compaction_ids
from ..claims.compaction import check_C1
from ..constants import DEEP_DEPTH_MM, FIG03_DEPTH_MM
from ..io import atomic_output, read_dataset, write_csv, write_netcdf
from ..materials import data_path
from ..metrics import against_reference, run_metrics
from ..runs import DEFORMABLE, require_scene
from ..scene import DEFAULT_SKELETON_WAVE_SPEED, Scene, effective_wave_speed
from ..simulate import simulate
from .convergence import named_sets
from .convergence import study_scene as convergence_scene
from .rule_files import config_section, file_list

#: the ``skeleton`` column of the study's runs: the rigid model (the paper's), or the
#: deformable level (:data:`shockbed.runs.DEFORMABLE`) at one of the study's stiffnesses
RIGID = "rigid"
KEYS = ("cells_per_mm", "materials", "depths_mm", "wave_speeds_m_s", "option_sets")
#: what an option set may narrow (default: the study's full list)
SUBSET_KEYS = ("materials", "depths_mm", "wave_speeds_m_s")
#: the claims need these cases (C1, C6: N2, N4 at 138 mm; C4: N2 at 37 mm; C7: all five
#: at 37 and 138 mm, checked by the claim itself)
NEEDED_MATERIALS = ("N2", "N4")
NEEDED_DEPTHS = (FIG03_DEPTH_MM, DEEP_DEPTH_MM)
#: claim C4 averages 5-6 ms: the runs must reach it
T_END_MIN_MS = 6.0
#: the study's claims (C1-C7 and X1), the set of "everything the paper saw"
CLAIMS = tuple(compaction_ids())


# ------------------------------------------------------------------ config
def study_config(cfg: dict) -> dict:
    """The ``compaction_study`` section of a variant config (KeyError names what is missing)."""
    return config_section(cfg, "compaction_study", KEYS)


def option_sets(cfg: dict) -> dict:
    """Name -> {overrides, materials, depths_mm, wave_speeds_m_s} of each option set, in
    config order (the subset keys default to the study's full lists)."""
    cs = study_config(cfg)
    sets = named_sets(cs["option_sets"], "compaction_study.option_sets")
    return {name: {"overrides": e["overrides"],
                   **{k: list(e.get(k) or cs[k]) for k in SUBSET_KEYS}}
            for name, e in sets.items()}


def _resolved(scene: dict) -> dict:
    """A deformable scene with its material's skeleton wave speed written out
    (:func:`shockbed.scene.effective_wave_speed`) and the scaling set to uniform: the run
    is the same whether or not the level resolves the scaling itself."""
    model = scene.get("model", {})
    if model.get("skeleton_wave_speed_scaling", "uniform") == "uniform":
        return scene
    c = effective_wave_speed(Scene.from_dict(scene))
    return {**scene, "model": {**model, "skeleton_wave_speed": c,
                               "skeleton_wave_speed_scaling": "uniform"}}


def study_scene(cfg: dict, material: str, depth_mm: float, wave_speed: float | None,
                overrides: dict | None = None) -> dict:
    """Scene of one study run: the production scene on the study grid, rigid when
    ``wave_speed`` is None, else deformable with that skeleton wave speed (m/s; the
    reference material's under ``hertz`` scaling) and the option set's ``overrides``."""
    scene = convergence_scene(cfg, material, depth_mm, study_config(cfg)["cells_per_mm"],
                              wave_speed, overrides)             # on the study's own grid
    return scene if wave_speed is None else _resolved(scene)


def check(cfg: dict) -> None:
    """Checks the schema cannot express; builds every study scene once.

    Raises
    ------
    KeyError, ValueError
        Naming the key and the allowed values.
    """
    for name, s in option_sets(cfg).items():
        where = "compaction_study" + ("" if name == next(iter(option_sets(cfg)))
                                      else f".option_sets[{name}]")
        lacking = [m for m in NEEDED_MATERIALS if m not in s["materials"]]
        if lacking:
            raise ValueError(f"{where}.materials lacks {lacking} (claims C1, C4 need N2 "
                             "and N4)")
        lacking = [d for d in NEEDED_DEPTHS if d not in s["depths_mm"]]
        if lacking:
            raise ValueError(f"{where}.depths_mm lacks {lacking} mm (claims C1, C4 read "
                             "37 and 138 mm)")
    t_end = float(cfg["scene"]["output"]["t_end_ms"])
    if t_end < T_END_MIN_MS:
        raise ValueError(f"compaction_study: scene.output.t_end_ms = {t_end:g} must be >= "
                         f"{T_END_MIN_MS:g} (claim C4 reads 5-6 ms)")
    for s in option_sets(cfg).values():
        for material in s["materials"]:
            for depth in s["depths_mm"]:
                for c in [None, *s["wave_speeds_m_s"]]:
                    study_scene(cfg, material, depth, c, s["overrides"])


# ------------------------------------------------------------------ the runs
def spec_material(cfg: dict, material: str, option_set: str | None = None) -> dict:
    """Everything one study job needs: the scenes of one material and option set (default:
    the first), rigid and at each c_s of the set."""
    sets = option_sets(cfg)
    name = next(iter(sets)) if option_set is None else option_set
    if name not in sets:
        raise ValueError(f"compaction_study.option_sets has no set {name!r}: {list(sets)}")
    s = sets[name]
    if material not in s["materials"]:
        raise ValueError(f"compaction_study.option_sets[{name}] does not run {material}: "
                         f"{s['materials']}")
    speeds = [float(c) for c in s["wave_speeds_m_s"]]
    depths = [int(d) for d in s["depths_mm"]]
    return {"option_set": name, "material": material, "depths_mm": depths,
            "wave_speeds_m_s": speeds,
            "scenes": {RIGID: {str(d): study_scene(cfg, material, d, None) for d in depths},
                       **{f"{c:g}": {str(d): study_scene(cfg, material, d, c, s["overrides"])
                                     for d in depths} for c in speeds}}}


def spec_rigid(cfg: dict, material: str, depth: str | int) -> dict:
    """The rigid study scene of one material and depth: one run every option set shares."""
    return {"scene": study_scene(cfg, material, int(depth), None)}


def rigid_path(root: str, material: str, depth: int) -> str:
    """The rigid run file of one case, shared by the option sets' jobs."""
    return f"{root}/studies/compaction/rigid/{material}_L{int(depth):03d}.nc"


def _rigid_run(spec: dict, depth: int, rigid_files: dict | None):
    """(the rigid run of ``depth``, the call's seconds): read from its shared file when
    given (its scene checked against the study's), else computed here."""
    if rigid_files is None:
        start = time.perf_counter()
        ds = simulate(Scene.from_dict(spec["scenes"][RIGID][str(depth)]))
        return ds, time.perf_counter() - start
    path = rigid_files[int(depth)]
    ds = read_dataset(path)
    require_scene(ds, spec["scenes"][RIGID][str(depth)], path,
                  f"the rigid study scene of {spec['material']} at {depth} mm")
    return ds, math.nan


def run_material(spec: dict, progress=print, rigid_files: dict | None = None) -> pd.DataFrame:
    """Run the rigid model and every stiffness of one material and option set at every
    depth of the set.

    ``rigid_files`` (depth in mm -> run file of :func:`spec_rigid`'s scene) gives the
    rigid runs the option sets share (rule ``compaction_rigid``); without it they are
    computed here. A shared run's ``total_s`` is NaN (its call was another job's).

    Returns
    -------
    pandas.DataFrame
        One row per run: ``option_set``, ``skeleton`` (rigid/deformable), ``c_s_m_s``
        (the scene's c_s, the reference material's under hertz scaling; NaN for rigid),
        ``c_material_m_s`` (the material's own skeleton wave speed), the
        :func:`shockbed.metrics.run_metrics` columns, for a deformable run its T4
        against the rigid run's (:func:`shockbed.metrics.against_reference`, claims C3,
        C6, C7), and the cost ``wall_s`` (the compiled loop), ``total_s`` (the call),
        ``steps``.
    """
    rows = []
    keys = [(RIGID, None)] + [(f"{c:g}", c) for c in spec["wave_speeds_m_s"]]
    for depth in spec["depths_mm"]:
        rigid = None
        for key, c in keys:         # the rigid run first: its section sets C3's interval
            scene = Scene.from_dict(spec["scenes"][key][str(depth)])
            if c is None:
                ds, total = _rigid_run(spec, depth, rigid_files)
            else:
                start = time.perf_counter()
                ds = simulate(scene)
                total = time.perf_counter() - start
            row = {"option_set": spec.get("option_set", "elastic"),
                   "skeleton": RIGID if c is None else DEFORMABLE,
                   "c_s_m_s": math.nan if c is None else float(c),
                   "c_material_m_s": math.nan if c is None else effective_wave_speed(scene),
                   **run_metrics(ds), "wall_s": float(ds.attrs["wall_time_s"]),
                   "total_s": float(total), "steps": int(ds.attrs["steps"])}
            if c is None:
                rigid = ds
            else:
                row.update(against_reference(ds, rigid))
            rows.append(row)
            if progress:
                progress(f"{spec.get('option_set', '')} {spec['material']} L={depth} {key}: "
                         f"wall {row['wall_s']:.2f} s")
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ the tables
def _cases(df: pd.DataFrame) -> set:
    """The (material, depth) cases of a run table."""
    return set(zip(df["material"], df["depth_mm"].astype(float)))


def _of_cases(rigid: pd.DataFrame, d: pd.DataFrame) -> pd.DataFrame:
    """The rigid rows of the cases of ``d``."""
    return rigid[[k in _cases(d) for k in zip(rigid["material"], rigid["depth_mm"].astype(float))]]


def _sets(run_table: pd.DataFrame) -> dict:
    """Option set -> its rows, in the order of the table (one set "elastic" without the
    ``option_set`` column: a table of before the option sets)."""
    if "option_set" not in run_table:
        return {"elastic": run_table}
    return {name: run_table[run_table["option_set"] == name]
            for name in dict.fromkeys(run_table["option_set"])}


def cost_ratio(run_table: pd.DataFrame, c_s: float) -> float:
    """Summed wall time of the deformable runs at ``c_s`` over that of the rigid runs of
    the same cases (``run_table``: rows of :func:`run_material` of one option set)."""
    d = run_table[(run_table["skeleton"] == DEFORMABLE) & (run_table["c_s_m_s"] == float(c_s))]
    wall = float(_of_cases(run_table[run_table["skeleton"] == RIGID], d)["wall_s"].sum())
    return float(d["wall_s"].sum()) / wall if wall > 0 else math.nan


def _readings(r: dict) -> dict:
    """A claim row's readings (the test's first), or its outcome alone as ``test``."""
    return r.get("readings") or {"test": r["outcome"]}


def claims_table(run_table: pd.DataFrame, default_c_s: float | None = None) -> pd.DataFrame:
    """The claims on the deformable level (:func:`~shockbed.claims.compaction_ids`: C1-C7,
    X1) for each option set and stiffness of ``run_table``, every reading (the ledger's
    function per option set and c_s).

    Parameters
    ----------
    run_table : pandas.DataFrame
        Rows of :func:`run_material` for all materials and option sets.
    default_c_s : float, optional
        The scene's default stiffness, flagged in column ``default`` (in the first
        option set: the production scene's options).

    Returns
    -------
    pandas.DataFrame
        ``option_set, claim, reading, main, c_s_m_s, default, outcome, headline,
        cost_ratio, simulated, test, notes`` (one row per option set, claim, reading
        and stiffness; ``main``: the reading of the claim's test, the ledger's verdict;
        sets in table order, claims in the order of :func:`~shockbed.claims.compaction_ids`,
        readings in the claim's order).
    """
    rows = []
    for k, (name, tab) in enumerate(_sets(run_table).items()):
        rigid = tab[tab["skeleton"] == RIGID]
        for c in sorted(tab.loc[tab["skeleton"] == DEFORMABLE, "c_s_m_s"].unique()):
            d = tab[(tab["skeleton"] == DEFORMABLE) & (tab["c_s_m_s"] == c)]
            cost = cost_ratio(tab, c)
            for r in compaction_claims(d, _of_cases(rigid, d)):
                for j, (reading, outcome) in enumerate(_readings(r).items()):
                    rows.append({
                        "option_set": name, "claim": r["id"], "reading": reading,
                        "main": j == 0, "c_s_m_s": float(c),
                        "default": k == 0 and default_c_s is not None
                        and float(c) == float(default_c_s),
                        "outcome": outcome, "headline": r.get("headline", "") if j == 0 else "",
                        "cost_ratio": cost, "simulated": r["simulated"], "test": r["test"],
                        "notes": r["notes"], "_set": k, "_reading": j,
                        **{f"l_star_mm_{m}": v for m, v in r.get("l_star_mm", {}).items()}})
    out = pd.DataFrame(rows)
    order = {cid: k for k, cid in enumerate(compaction_ids())}
    out["_claim"] = out["claim"].map(order)
    return (out.sort_values(["_set", "_claim", "_reading", "c_s_m_s"], kind="stable")
            .drop(columns=["_set", "_claim", "_reading"]).reset_index(drop=True))


def c1_region(run_table: pd.DataFrame) -> pd.DataFrame:
    """Claim C1 (:func:`shockbed.claims.compaction.check_C1`, the ledger's) for every pair
    of an option set's N2 and N4 runs at 138 mm: each material's own skeleton wave speed
    may differ (per-material stiffness), so C1 is read on the (c_N2, c_N4) plane.

    Returns
    -------
    pandas.DataFrame
        ``option_set, c_N2_m_s, c_N4_m_s`` (the materials' own speeds), ``c_s_N2_m_s,
        c_s_N4_m_s`` (the scene's c_s of each run), ``outcome`` (C1's test), one
        ``reading: <name>`` column per reading, ``headline``.
    """
    rows = []
    for name, tab in _sets(run_table).items():
        d = tab[(tab["skeleton"] == DEFORMABLE)
                & ((tab["depth_mm"].astype(float) - DEEP_DEPTH_MM).abs() <= 2.0)]
        n2, n4 = (d[d["material"] == m] for m in ("N2", "N4"))
        for _, a in n2.iterrows():
            for _, b in n4.iterrows():
                r = check_C1(pd.DataFrame([a, b]))
                own = [float(x.get("c_material_m_s", x["c_s_m_s"])) for x in (a, b)]
                rows.append({"option_set": name, "c_N2_m_s": own[0], "c_N4_m_s": own[1],
                             "c_s_N2_m_s": float(a["c_s_m_s"]),
                             "c_s_N4_m_s": float(b["c_s_m_s"]), "outcome": r["outcome"],
                             **{f"reading: {k}": v for k, v in _readings(r).items()},
                             "headline": r.get("headline", "")})
    return pd.DataFrame(rows)


def consistent_region(table: pd.DataFrame, main_only: bool = True) -> dict:
    """Per option set, the c_s at which every claim of :data:`CLAIMS` is reproduced: under
    each claim's test (``main_only``), or under at least one of its readings."""
    t = table[table["main"].astype(bool)] if main_only else table
    out = {}
    for name, g in t.groupby("option_set", sort=False):
        ok = g.assign(ok=g["outcome"] == "reproduced").groupby(["c_s_m_s", "claim"])["ok"].any()
        out[name] = [float(c) for c, per in ok.groupby(level=0)
                     if set(per.index.get_level_values(1)) >= set(CLAIMS) and per.all()]
    return out


def markdown(table: pd.DataFrame) -> str:
    """The claims table as markdown: rows option set, claim, reading; columns c_s."""
    speeds = sorted(table["c_s_m_s"].unique())
    default = {float(c) for c in table.loc[table["default"].astype(bool), "c_s_m_s"]}
    head = ["option set", "claim", "reading"] + [
        f"{c:g} m/s" + (" (default)" if c in default else "") for c in speeds]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (name, cid, reading), g in table.groupby(["option_set", "claim", "reading"],
                                                 sort=False):
        cell = {float(c): f"{o}" + (f": {h}" if isinstance(h, str) and h else "")
                for c, o, h in zip(g["c_s_m_s"], g["outcome"], g["headline"])}
        lines.append("| " + " | ".join([name, cid, reading] + [cell.get(c, "") for c in speeds])
                     + " |")
    for name, g in table.groupby("option_set", sort=False):
        cost = g.drop_duplicates("c_s_m_s").set_index("c_s_m_s")["cost_ratio"]
        lines.append(f"| {name} | cost | deformable/rigid wall time | "
                     + " | ".join(f"{cost[c]:.2f}" if c in cost else "" for c in speeds) + " |")
    return "\n".join(lines) + "\n"


def summary(table: pd.DataFrame, region: pd.DataFrame) -> str:
    """The study's summary: per option set, the c_s consistent with everything the paper
    saw (C1-C7, X1), and the (c_N2, c_N4) pairs where C1 passes; then the table."""
    strict, loose = consistent_region(table), consistent_region(table, main_only=False)
    lines = ["# Compaction study: claims against the skeleton's physics", "",
             "c_s at which every claim of " + ", ".join(CLAIMS) + " is reproduced:", ""]
    for name in strict:
        lines.append(f"- {name}: under each claim's test: "
                     f"{', '.join(f'{c:g}' for c in strict[name]) or 'none'} m/s; under some "
                     f"reading of each: {', '.join(f'{c:g}' for c in loose[name]) or 'none'}")
    lines += ["", "C1 on the (c_N2, c_N4) plane (N2 and N4 at 138 mm, each material's own "
              "speed), the pairs where it passes:", ""]
    for name, g in region.groupby("option_set", sort=False) if len(region) else []:
        ok = g[g["outcome"] == "reproduced"]
        lines.append(f"- {name}: {len(ok)}/{len(g)} pairs: " + (", ".join(
            f"({a:.4g}, {b:.4g})" for a, b in zip(ok["c_N2_m_s"], ok["c_N4_m_s"])) or "none"))
    return "\n".join(lines) + "\n\n" + markdown(table)


def combine(case_csvs, default_c_s, out_table, out_runs, figure=None, note: str = "",
            out_region=None, out_md=None, figure_stiffness=None):
    """Gather the per-(option set, material) tables, evaluate the claims per option set
    and stiffness, write the tables, the summary and the figures (each atomically)."""
    run_table = pd.concat([pd.read_csv(p) for p in case_csvs], ignore_index=True)
    write_csv(run_table, out_runs)
    table = claims_table(run_table, default_c_s)
    write_csv(table, out_table)
    region = c1_region(run_table)
    if out_region:
        write_csv(region, out_region)
    text = summary(table, region)
    if out_md:
        with atomic_output(out_md) as tmp:
            tmp.write_text(text)
    if figure or figure_stiffness:
        # matplotlib only here: the rules import this module to build their specs
        from ..figures.compaction import compaction_figure, stiffness_figure
        from ..figures.style import save_figure

        if figure:
            save_figure(compaction_figure(table, region, consistent_region(table), note=note),
                        figure)
        if figure_stiffness:
            first = next(iter(_sets(run_table)))
            save_figure(stiffness_figure(table[table["option_set"] == first],
                                         _sets(run_table)[first], note=note),
                        figure_stiffness)
    print(text)
    return table


def task(name: str, inputs: dict, outputs: dict, spec: dict) -> None:
    """Entry point of the study rules (workflow/rules/studies_*.smk)."""
    if name == "rigid":
        write_netcdf(simulate(Scene.from_dict(spec["scene"])), outputs["nc"])
    elif name == "material":
        files = file_list(inputs["rigid"])
        write_csv(run_material(spec, rigid_files=dict(zip(spec["depths_mm"], files))),
                  outputs["csv"])
    elif name == "combine":
        combine(file_list(inputs["cases"]), spec["default_c_s"], outputs["table"],
                outputs["runs"], outputs.get("png"), note=spec.get("note", ""),
                out_region=outputs.get("region"), out_md=outputs.get("md"),
                figure_stiffness=outputs.get("stiffness_png"))
    else:
        raise ValueError(f"unknown task {name!r} of the compaction study")


def combine_spec(cfg: dict) -> dict:
    """What the combine step needs of a variant config: the default stiffness."""
    model = cfg["scene"].get("model", {})
    return {"default_c_s": float(model.get("skeleton_wave_speed", DEFAULT_SKELETON_WAVE_SPEED))}


def moduli_file() -> str:
    """The grain-moduli table the hertz scaling reads (an input of every study job)."""
    return str(data_path("grain_moduli.csv"))


def rigid_files(cfg: dict, root: str, option_set: str, material: str) -> list[str]:
    """The shared rigid run files one (option set, material) job reads, in its depths' order."""
    return [rigid_path(root, material, d) for d in option_sets(cfg)[option_set]["depths_mm"]]


def case_files(cfg: dict, root: str) -> list[str]:
    """The per-job tables: one per option set and material of the set."""
    return [f"{root}/studies/compaction/{name}/{m}.csv"
            for name, s in option_sets(cfg).items() for m in s["materials"]]


def targets(cfg: dict, root: str) -> list[str]:
    """Outputs of the compaction study of a variant."""
    return [f"{root}/studies/compaction.csv", f"{root}/studies/compaction_runs.csv",
            f"{root}/studies/compaction_c1_region.csv", f"{root}/studies/compaction.md",
            f"{root}/figures/compaction.png", f"{root}/figures/compaction.pdf",
            f"{root}/figures/compaction_stiffness.png", f"{root}/figures/compaction_stiffness.pdf"]
