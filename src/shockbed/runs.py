"""The runs a config asks for: their scenes, their files and what each figure reads.

Everything here is a function of the workflow config alone (no run, no file
read), shared by the workflow (``workflow/rules/*.smk``), the work steps of
:mod:`shockbed.pipeline` and the studies of :mod:`shockbed.studies`.

Two variants share one config: ``production`` (the config as written, outputs
under ``results/``) and ``smoke`` (the config's ``smoke`` section merged on
top, outputs under ``results/smoke/``). Paths use integer millimetres,
``{root}/runs/{material}_L{depth:03d}.nc``.

Functions
---------
merge, variant_config, check_config
    Config merging, the config of a variant, and the checks the JSON schema cannot
    express.
scene_for, sweep_scene(s), field_scene, porosity_scene(s), scene_json
    Validated scene dicts (:class:`shockbed.scene.Scene`) for every run.
run_path, run_targets, sweep_targets, field_targets, porosity_targets, figure_inputs,
all_targets
    File lists for the rules.
at_level, level_of_path
    Run files of a model level (``{root}/runs_<level>/``; the levels and the per-figure
    choice: :mod:`shockbed.studies.hierarchy`).
deformable_overrides, deformable_targets, field_deformable_targets
    The deformable skeleton (beyond the paper): the production runs of every material and
    depth at ``{root}/runs_deformable/``, the field runs at ``{root}/field_deformable/``,
    drawn beside the rigid model in figures 5-13 (:data:`DEFORMABLE_FIGURES`).
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

from .constants import DEEP_DEPTH_MM, FIG02_CASES, FIG03_DEPTH_MM
from .materials import carman_kozeny_f, data_path, get_material
from .models.deformable import LEVEL as DEFORMABLE
from .scene import Scene, canonical_json

#: output root of each variant (smoke never writes into the production tree)
ROOTS = {"production": "results", "smoke": "results/smoke"}
VARIANTS = {root: variant for variant, root in ROOTS.items()}
FIGURE_NUMBERS = tuple(range(2, 14))

# materials the paper's figures are drawn at (figure 2's cases: constants.FIG02_CASES)
ALL_MATERIALS = ("N1", "N2", "N3", "N4", "N5")
FIG07_MATERIALS = ("N1", "N2", "N3")
FIG08_MATERIALS = ("N4", "N5")
FIG05_MATERIALS = ("N2", "N4")

# DEFORMABLE (imported from the level itself): the deformable skeleton's model level
# (``model_studies.beyond`` of the config), more complete than the paper's model, drawn
# beside it, never chosen for a figure
#: figures that draw the deformable level beside the rigid one (figure 6 from its field runs)
DEFORMABLE_FIGURES = (5, 6, 7, 8, 9, 10, 11, 12, 13)

#: metrics tables: file stem -> value of the ``study`` column (read by shockbed.claims);
#: the deformable table holds every deformable production run, never blanked (the level
#: is not an approximation of the full model)
METRICS_TABLES = {"runs": "production", "sweep": "f_sweep", "porosity": "porosity",
                  DEFORMABLE: DEFORMABLE}


# ------------------------------------------------------------------ config
def merge(base: dict, override: dict) -> dict:
    """Recursive dict merge into a new dict; ``override`` wins, lists are replaced whole."""
    out = copy.deepcopy(base)
    for key, value in (override or {}).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def variant_config(config: dict, variant: str = "production") -> dict:
    """The config one variant runs with.

    Parameters
    ----------
    config : dict
        The workflow config (``config/config.yaml``).
    variant : {"production", "smoke"}
        ``smoke`` merges the ``smoke`` section over the rest (nested dicts key by
        key, lists replaced).

    Returns
    -------
    dict
        A new dict without the ``smoke`` section.
    """
    if variant not in ROOTS:
        raise ValueError(f"variant {variant!r} is not valid; choose one of {sorted(ROOTS)}")
    base = {k: v for k, v in config.items() if k != "smoke"}
    if variant == "smoke":
        return merge(base, config.get("smoke", {}))
    return copy.deepcopy(base)


def check_config(cfg: dict) -> None:
    """Checks that tie the config to the figures (the schema checks each value).

    Parameters
    ----------
    cfg : dict
        A variant config (:func:`variant_config`).

    Raises
    ------
    ValueError
        Naming the key, when a depth or material a figure needs is missing, or when
        a scene the config builds is invalid (:class:`shockbed.scene.Scene` says why).
    """
    depths = set(cfg["depths_mm"])
    need = {d for _, d in FIG02_CASES} | {FIG03_DEPTH_MM, DEEP_DEPTH_MM}
    if not need <= depths:
        raise ValueError(f"depths_mm = {sorted(depths)} lacks {sorted(need - depths)} mm, "
                         "needed by figures 2-5")
    missing = set(ALL_MATERIALS) - set(cfg["materials"])
    if missing:
        raise ValueError(f"materials lacks {sorted(missing)}: figures 3-4 and 7-13 show all "
                         "five materials")
    # build every scene once, so a bad value fails before any job runs
    for m in cfg["materials"]:
        for d in cfg["depths_mm"]:
            scene_for(cfg, m, d)
    sweep_scenes(cfg)
    for m in cfg["field_runs"]["materials"]:
        field_scene(cfg, m)
        field_scene(cfg, m, overrides=deformable_overrides(cfg))
    for m in cfg["materials"]:
        for d in cfg["depths_mm"]:
            scene_for(cfg, m, d, deformable_overrides(cfg))
    porosity_scenes(cfg)


def beyond_overrides(cfg: dict, level: str) -> dict:
    """Scene overrides of the production runs of a model beyond the paper's: its
    ``model_studies.beyond`` entry on the study grid (``model_studies.cells_per_mm``).

    Why the study grid: it quarters the cost of the deformable runs in ``all`` and changes
    no claim's verdict at the default stiffness (tests/test_compaction_study.py,
    docs/deformable.md).
    """
    ms = cfg["model_studies"]
    return {**ms["beyond"][level], "numerics.cells_per_mm": float(ms["cells_per_mm"])}


def deformable_overrides(cfg: dict) -> dict:
    """Scene overrides of the deformable runs (``runs_deformable/``, ``field_deformable/``):
    :func:`beyond_overrides` of ``model_studies.beyond.deformable``.

    Raises
    ------
    ValueError
        When the config lacks it or it does not set ``model.skeleton: deformable``
        (figures 5-13 and the compaction claims draw that level).
    """
    over = ((cfg.get("model_studies") or {}).get("beyond") or {}).get(DEFORMABLE)
    if over is None or over.get("model.skeleton") != DEFORMABLE:
        raise ValueError(f"model_studies.beyond.{DEFORMABLE} must set model.skeleton: "
                         f"{DEFORMABLE} (figures 5-13 draw that level; got {over!r})")
    return beyond_overrides(cfg, DEFORMABLE)


def table1_path() -> Path:
    """The Table 1 CSV the simulations read (an input of the simulation rules)."""
    return data_path()


# ------------------------------------------------------------------ scenes
def _validated(data: dict) -> dict:
    return Scene.from_dict(data).to_dict()


def scene_for(cfg: dict, material: str, depth_mm: float, overrides: dict | None = None) -> dict:
    """Scene dict of one run: the config's scene defaults with this layer.

    Parameters
    ----------
    cfg : dict
        A variant config.
    material : str
        Table 1 id, N1..N5.
    depth_mm : float
        Layer depth in mm.
    overrides : dict, optional
        Dotted scene fields on top (``{"numerics.cells_per_mm": 2.0}``): the studies'
        grids, model levels and perturbations.

    Returns
    -------
    dict
        The full, validated scene (:meth:`shockbed.scene.Scene.to_dict`).
    """
    layer = {"material": str(material), "depth_mm": float(depth_mm)}
    base = cfg["scene"]
    # merge()'s result without its deep copy (the schema makes `layer` a mapping, and
    # from_dict only reads): the Snakefile builds thousands of scenes at start-up
    scene = Scene.from_dict({**base, "layer": {**(base.get("layer") or {}), **layer}})
    return scene.with_overrides(overrides or {}).to_dict()


def sweep_diameters(cfg: dict) -> list[float]:
    """Particle diameters (mm) of the permeability sweep of figure 3.

    The Carman-Kozeny permeability (:func:`shockbed.materials.carman_kozeny_f`) is
    spread log-uniformly from ``f_min_mm2`` to ``f_max_mm2`` at the base material's
    porosity, and inverted for ``d``: ``f`` is ``d^2`` times the permeability of a bed of
    unit grains.
    """
    sw = cfg["permeability_sweep"]
    eps = get_material(sw["material"]).eps
    n = int(sw["points"])
    lo, hi = math.log(sw["f_min_mm2"]), math.log(sw["f_max_mm2"])
    fs = [math.exp(lo + (hi - lo) * i / (n - 1)) for i in range(n)] if n > 1 else [math.exp(lo)]
    # multiplied by the reciprocal, not divided: this keeps the configured sweep's diameters
    # (and so its scenes) bit-identical to the closed form d^2 = 180 f (1 - eps)^2 / eps^3
    per_unit_d2 = 1.0 / carman_kozeny_f(1.0, eps)
    return [math.sqrt(f * per_unit_d2) for f in fs]


def sweep_scenes(cfg: dict) -> list[dict]:
    """Scene dicts of the permeability sweep (synthetic layers, one per diameter)."""
    sw = cfg["permeability_sweep"]
    return [_validated(merge(cfg["scene"], {"layer": {
        "material": sw["material"], "depth_mm": float(sw["depth_mm"]), "d_mm": d}}))
        for d in sweep_diameters(cfg)]


def sweep_scene(cfg: dict, index: int) -> dict:
    """Scene dict of sweep point ``index`` (0-based, in order of increasing f)."""
    scenes = sweep_scenes(cfg)
    if not 0 <= int(index) < len(scenes):
        raise ValueError(f"sweep point {index} does not exist: permeability_sweep.points = "
                         f"{len(scenes)}")
    return scenes[int(index)]


def field_scene(cfg: dict, material: str, depth_mm: float | None = None,
                overrides: dict | None = None) -> dict:
    """Scene dict of a run that also records the pressure field (figure 6).

    ``depth_mm`` defaults to ``field_runs.depth_mm``; ``overrides`` (dotted scene
    fields) set a model level, e.g. :func:`deformable_overrides`, on top of the field
    output settings.
    """
    fr = cfg["field_runs"]
    depth = float(fr["depth_mm"] if depth_mm is None else depth_mm)
    scene = Scene.from_dict(merge(cfg["scene"], {
        "layer": {"material": str(material), "depth_mm": depth},
        "output": {**fr.get("output", {}), "field": True}}))
    return scene.with_overrides(overrides or {}).to_dict()


def porosity_tag(change: float) -> str:
    """File-name tag of a relative porosity change: -0.10 -> "m10", 0.10 -> "p10"."""
    pct = int(round(abs(change) * 100))
    return f"{'m' if change < 0 else 'p'}{pct:02d}"


def porosity_scene(cfg: dict, material: str, tag: str, depth_mm: float | None = None) -> dict:
    """Scene dict of one porosity-study run: Table 1 porosity scaled by ``1 + change``.

    Parameters
    ----------
    cfg : dict
        A variant config.
    material : str
        Table 1 id.
    tag : str
        ``m10`` for -10 %, ``p10`` for +10 % (:func:`porosity_tag`).
    depth_mm : float, optional
        Default ``porosity_study.depth_mm``.
    """
    if len(tag) < 2 or tag[0] not in "mp" or not tag[1:].isdigit():
        raise ValueError(f"porosity tag {tag!r} is not valid; use m10 (-10 %) or p10 (+10 %)")
    change = (-1 if tag[0] == "m" else 1) * int(tag[1:]) / 100.0
    depth = float(cfg["porosity_study"]["depth_mm"] if depth_mm is None else depth_mm)
    eps = get_material(material).eps * (1.0 + change)
    return _validated(merge(cfg["scene"], {"layer": {
        "material": str(material), "depth_mm": depth, "eps": eps}}))


def porosity_scenes(cfg: dict) -> dict:
    """Scene dicts of the porosity study of claim M1, keyed ``(material, tag)``."""
    ps = cfg["porosity_study"]
    return {(m, porosity_tag(c)): porosity_scene(cfg, m, porosity_tag(c))
            for m in ps["materials"] for c in ps["relative_changes"]}


def scene_json(scene: dict) -> str:
    """Canonical JSON of a scene: the ``params`` value that makes reruns exact."""
    return canonical_json(scene)


# ------------------------------------------------------------------ paths
def require_scene(ds, scene: dict, path, what: str) -> None:
    """Refuse a run file whose scene (its ``scene`` attribute) is not ``scene``.

    Raises
    ------
    ValueError
        "``path`` is not ``what``": a comparison with it would not be of the same case.
    """
    if canonical_json(Scene.from_dict(json.loads(ds.attrs["scene"])).to_dict()) \
            != canonical_json(Scene.from_dict(scene).to_dict()):
        raise ValueError(f"{path} is not {what}")


def run_path(root: str, material: str, depth_mm: int) -> str:
    """``{root}/runs/{material}_L{depth:03d}.nc``."""
    return f"{root}/runs/{material}_L{int(depth_mm):03d}.nc"


def run_targets(cfg: dict, root: str, materials=None, depths=None) -> list[str]:
    """Run files of ``materials`` x ``depths`` (default: all of the config)."""
    return [run_path(root, m, d) for m in (materials or cfg["materials"])
            for d in (depths or cfg["depths_mm"])]


def sweep_targets(cfg: dict, root: str) -> list[str]:
    """``{root}/sweep/fNN.nc``, one per sweep point (NN = 00, 01, ...)."""
    return [f"{root}/sweep/f{i:02d}.nc" for i in range(int(cfg["permeability_sweep"]["points"]))]


def field_targets(cfg: dict, root: str) -> list[str]:
    """``{root}/field/{material}_L{depth:03d}.nc`` of the field runs."""
    d = int(cfg["field_runs"]["depth_mm"])
    return [f"{root}/field/{m}_L{d:03d}.nc" for m in cfg["field_runs"]["materials"]]


def porosity_targets(cfg: dict, root: str) -> list[str]:
    """``{root}/porosity/{material}_L{depth:03d}_eps{tag}.nc`` of the porosity study."""
    d = int(cfg["porosity_study"]["depth_mm"])
    return [f"{root}/porosity/{m}_L{d:03d}_eps{tag}.nc" for m, tag in porosity_scenes(cfg)]


def at_level(path: str, level: str) -> str:
    """The run file of ``path`` (``{root}/runs/...``, ``{root}/sweep/...`` or
    ``{root}/field/...``) at a model level.

    The full model keeps the paths as they are; another level ``X`` lives under
    ``{root}/runs_X/``, ``{root}/sweep_X/`` and ``{root}/field_X/`` (the hierarchy's
    choice never moves a field run: only the deformable level has field runs).
    """
    if level == "full":
        return path
    head, _, name = path.rpartition("/")
    base, _, kind = head.rpartition("/")
    if kind not in ("runs", "sweep", "field"):
        raise ValueError(f"{path}: only runs, sweep and field files exist at model levels")
    return f"{base}/{kind}_{level}/{name}"


def deformable_targets(cfg: dict, root: str) -> list[str]:
    """``{root}/runs_deformable/{material}_L{depth:03d}.nc``: every material and depth."""
    return [at_level(p, DEFORMABLE) for p in run_targets(cfg, root)]


def field_deformable_targets(cfg: dict, root: str) -> list[str]:
    """``{root}/field_deformable/{material}_L{depth:03d}.nc`` of the field runs."""
    return [at_level(p, DEFORMABLE) for p in field_targets(cfg, root)]


def level_of_path(path: str) -> str:
    """The model level of a run file from its folder (see :func:`at_level`)."""
    folder = str(path).replace("\\", "/").rsplit("/", 2)[-2]
    return folder.split("_", 1)[1] if "_" in folder else "full"


def figure_inputs(cfg: dict, root: str, number: int, level: str = "full") -> dict:
    """Named inputs of one figure: only the run files that figure reads.

    The figures that plot metrics (3, 7-13) compute them from these runs with
    :func:`shockbed.metrics.metrics_table`, rather than reading the full table, so
    that one figure never waits for runs it does not show.

    Parameters
    ----------
    cfg : dict
        A variant config.
    root : str
        Output root.
    number : int
        Paper figure number.
    level : str
        Model level of the figure's runs (:mod:`shockbed.studies.hierarchy`); the
        field runs of figure 6 and the deformable runs keep their level.

    Returns
    -------
    dict
        ``runs`` (run files) and, for figure 3, ``sweep`` (sweep runs); for
        figure 6, ``field`` (field runs) and ``field_deformable`` (the same scenes
        with the deformable skeleton); for figures 5 and 7-13, ``deformable`` (the
        deformable runs of the cases of ``runs``, drawn beside them). Each a list of
        paths.
    """
    out = _figure_inputs(cfg, root, number)
    if number == 6:
        out["field_deformable"] = field_deformable_targets(cfg, root)
    elif number in DEFORMABLE_FIGURES:
        out[DEFORMABLE] = [at_level(p, DEFORMABLE) for p in out["runs"]]
    if level != "full":
        out = {k: ([at_level(p, level) for p in v] if k in ("runs", "sweep") else v)
               for k, v in out.items()}
    return out


def _figure_inputs(cfg: dict, root: str, number: int) -> dict:
    if number == 2:
        return {"runs": [run_path(root, m, d) for m, d in FIG02_CASES]}
    if number == 3:
        return {"runs": run_targets(cfg, root, ALL_MATERIALS, [FIG03_DEPTH_MM]),
                "sweep": sweep_targets(cfg, root)}
    if number == 4:
        return {"runs": run_targets(cfg, root, ALL_MATERIALS, [DEEP_DEPTH_MM])}
    if number == 5:
        return {"runs": run_targets(cfg, root, FIG05_MATERIALS, [DEEP_DEPTH_MM])}
    if number == 6:
        return {"field": field_targets(cfg, root)}
    if number == 7:
        return {"runs": run_targets(cfg, root, FIG07_MATERIALS)}
    if number == 8:
        return {"runs": run_targets(cfg, root, FIG08_MATERIALS)}
    if number in range(9, 14):
        return {"runs": run_targets(cfg, root, [ALL_MATERIALS[number - 9]])}
    raise ValueError(f"no figure {number}; the paper's computed figures are 2-13")


def all_targets(cfg: dict, root: str) -> list[str]:
    """Every output of a variant: figures (PNG and PDF), metrics tables, claims ledger."""
    out = [f"{root}/figures/fig{n:02d}.{ext}" for n in FIGURE_NUMBERS for ext in ("png", "pdf")]
    out += [f"{root}/metrics/{stem}.csv" for stem in METRICS_TABLES]
    out += [f"{root}/claims.csv", f"{root}/claims.md"]
    return out
