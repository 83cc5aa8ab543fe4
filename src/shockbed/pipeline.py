"""What the Snakemake workflow calls: scenes from the config, run, tabulate, plot.

The workflow (``Snakefile`` and ``workflow/rules/*.smk``) only decides *which*
files to build; every step is a function here, so that pytest can call it and
the scripts under ``workflow/scripts/`` stay a few lines long.

Two variants share one config: ``production`` (the config as written, outputs
under ``results/``) and ``smoke`` (the config's ``smoke`` section merged on
top, outputs under ``results/smoke/``). Paths use integer millimetres,
``{root}/runs/{material}_L{depth:03d}.nc``.

Functions
---------
variant_config, check_config
    The config of a variant, and the checks the JSON schema cannot express.
scene_for, sweep_scene(s), field_scene, porosity_scene(s), scene_json
    Validated scene dicts (:class:`shockbed.scene.Scene`) for every run.
run_targets, sweep_targets, field_targets, porosity_targets, figure_inputs, all_targets
    File lists for the rules.
at_level, level_of_path
    Run files of a model level (``{root}/runs_<level>/``; the levels and the per-figure
    choice: :mod:`shockbed.studies.hierarchy`).
run_one, metrics_csv, claims_ledger, make_figure
    The work of the simulation, metrics, claims and figure rules.
figure_note, caption_assumptions
    Assumption text drawn under each figure and added to its report caption.
logged
    Send a script's output and any traceback to its log file.
"""

from __future__ import annotations

import contextlib
import copy
import json
import math
import traceback
from pathlib import Path

#: output root of each variant (smoke never writes into the production tree)
ROOTS = {"production": "results", "smoke": "results/smoke"}
VARIANTS = {root: variant for variant, root in ROOTS.items()}
FIGURE_NUMBERS = tuple(range(2, 14))

# layer depths (mm) and materials the paper's figures are drawn at
FIG02_CASES = (("N2", 22), ("N2", 84), ("N4", 22), ("N4", 84))
FIG03_DEPTH = 37
DEEP_DEPTH = 138
ALL_MATERIALS = ("N1", "N2", "N3", "N4", "N5")
FIG07_MATERIALS = ("N1", "N2", "N3")
FIG08_MATERIALS = ("N4", "N5")
FIG05_MATERIALS = ("N2", "N4")

#: metrics tables: file stem -> value of the ``study`` column (read by shockbed.claims)
STUDIES = {"runs": "production", "sweep": "f_sweep", "porosity": "porosity"}


# ------------------------------------------------------------------ config
def _merge(base: dict, override: dict) -> dict:
    """Recursive dict merge; ``override`` wins, lists are replaced whole."""
    out = copy.deepcopy(base)
    for key, value in (override or {}).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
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
        return _merge(base, config.get("smoke", {}))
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
    need = {d for _, d in FIG02_CASES} | {FIG03_DEPTH, DEEP_DEPTH}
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
    porosity_scenes(cfg)


def table1_path() -> Path:
    """The Table 1 CSV the simulations read (an input of the simulation rules)."""
    from .materials import data_path

    return data_path()


# ------------------------------------------------------------------ scenes
def _validated(data: dict) -> dict:
    from .scene import Scene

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
    from .scene import Scene

    layer = {"material": str(material), "depth_mm": float(depth_mm)}
    scene = Scene.from_dict(_merge(cfg["scene"], {"layer": layer}))
    return scene.with_overrides(overrides or {}).to_dict()


def sweep_diameters(cfg: dict) -> list[float]:
    """Particle diameters (mm) of the permeability sweep of figure 3.

    The Carman-Kozeny permeability ``f = d^2 eps^3 / (180 (1 - eps)^2)`` is spread
    log-uniformly from ``f_min_mm2`` to ``f_max_mm2`` at the base material's
    porosity, and inverted for ``d``.
    """
    from .materials import get_material

    sw = cfg["permeability_sweep"]
    eps = get_material(sw["material"]).eps
    n = int(sw["points"])
    lo, hi = math.log(sw["f_min_mm2"]), math.log(sw["f_max_mm2"])
    fs = [math.exp(lo + (hi - lo) * i / (n - 1)) for i in range(n)] if n > 1 else [math.exp(lo)]
    return [math.sqrt(f * 180.0 * (1.0 - eps) ** 2 / eps ** 3) for f in fs]


def sweep_scenes(cfg: dict) -> list[dict]:
    """Scene dicts of the permeability sweep (synthetic layers, one per diameter)."""
    sw = cfg["permeability_sweep"]
    return [_validated(_merge(cfg["scene"], {"layer": {
        "material": sw["material"], "depth_mm": float(sw["depth_mm"]), "d_mm": d}}))
        for d in sweep_diameters(cfg)]


def sweep_scene(cfg: dict, index: int) -> dict:
    """Scene dict of sweep point ``index`` (0-based, in order of increasing f)."""
    scenes = sweep_scenes(cfg)
    if not 0 <= int(index) < len(scenes):
        raise ValueError(f"sweep point {index} does not exist: permeability_sweep.points = "
                         f"{len(scenes)}")
    return scenes[int(index)]


def field_scene(cfg: dict, material: str, depth_mm: float | None = None) -> dict:
    """Scene dict of a run that also records the pressure field (figure 6).

    ``depth_mm`` defaults to ``field_runs.depth_mm``.
    """
    fr = cfg["field_runs"]
    depth = float(fr["depth_mm"] if depth_mm is None else depth_mm)
    return _validated(_merge(cfg["scene"], {
        "layer": {"material": str(material), "depth_mm": depth},
        "output": {**fr.get("output", {}), "field": True}}))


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
    from .materials import get_material

    if len(tag) < 2 or tag[0] not in "mp" or not tag[1:].isdigit():
        raise ValueError(f"porosity tag {tag!r} is not valid; use m10 (-10 %) or p10 (+10 %)")
    change = (-1 if tag[0] == "m" else 1) * int(tag[1:]) / 100.0
    depth = float(cfg["porosity_study"]["depth_mm"] if depth_mm is None else depth_mm)
    eps = get_material(material).eps * (1.0 + change)
    return _validated(_merge(cfg["scene"], {"layer": {
        "material": str(material), "depth_mm": depth, "eps": eps}}))


def porosity_scenes(cfg: dict) -> dict:
    """Scene dicts of the porosity study of claim M1, keyed ``(material, tag)``."""
    ps = cfg["porosity_study"]
    return {(m, porosity_tag(c)): porosity_scene(cfg, m, porosity_tag(c))
            for m in ps["materials"] for c in ps["relative_changes"]}


def scene_json(scene: dict) -> str:
    """Canonical JSON of a scene: the ``params`` value that makes reruns exact."""
    return json.dumps(scene, sort_keys=True)


# ------------------------------------------------------------------ paths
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
    """The run file of ``path`` (``{root}/runs/...`` or ``{root}/sweep/...``) at a model level.

    The full model keeps the paths as they are; another level ``X`` lives under
    ``{root}/runs_X/`` and ``{root}/sweep_X/`` (the field runs are always full).
    """
    if level == "full":
        return path
    head, _, name = path.rpartition("/")
    base, _, kind = head.rpartition("/")
    if kind not in ("runs", "sweep"):
        raise ValueError(f"{path}: only runs and sweep files exist at model levels")
    return f"{base}/{kind}_{level}/{name}"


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
        field runs of figure 6 are always full.

    Returns
    -------
    dict
        ``runs`` (run files) and, for figure 3, ``sweep`` (sweep runs); for
        figure 6, ``field`` (field runs). Each a list of paths.
    """
    out = _figure_inputs(cfg, root, number)
    if level != "full":
        out = {k: ([at_level(p, level) for p in v] if k in ("runs", "sweep") else v)
               for k, v in out.items()}
    return out


def _figure_inputs(cfg: dict, root: str, number: int) -> dict:
    if number == 2:
        return {"runs": [run_path(root, m, d) for m, d in FIG02_CASES]}
    if number == 3:
        return {"runs": run_targets(cfg, root, ALL_MATERIALS, [FIG03_DEPTH]),
                "sweep": sweep_targets(cfg, root)}
    if number == 4:
        return {"runs": run_targets(cfg, root, ALL_MATERIALS, [DEEP_DEPTH])}
    if number == 5:
        return {"runs": run_targets(cfg, root, FIG05_MATERIALS, [DEEP_DEPTH])}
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
    out += [f"{root}/metrics/{stem}.csv" for stem in STUDIES]
    out += [f"{root}/claims.csv", f"{root}/claims.md"]
    return out


# ------------------------------------------------------------------ work
@contextlib.contextmanager
def logged(path):
    """Redirect stdout and stderr to the log file ``path``; log any traceback.

    Parameters
    ----------
    path : str or path-like
        The rule's ``log:`` file (its folder is created).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", encoding="utf-8") as fh, \
            contextlib.redirect_stdout(fh), contextlib.redirect_stderr(fh):
        try:
            yield fh
        except BaseException:
            traceback.print_exc(file=fh)
            raise


def run_one(scene, out_path) -> Path:
    """Simulate one scene and write its netCDF file atomically.

    Parameters
    ----------
    scene : dict or str
        Scene dict, or its JSON (:func:`scene_json`).
    out_path : str or path-like
        Target ``.nc`` file.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from .io import write_dataset
    from .scene import Scene
    from .simulate import simulate

    data = json.loads(scene) if isinstance(scene, str) else scene
    sc = Scene.from_dict(data)
    ds = simulate(sc, progress=lambda msg: print(msg, flush=True))
    path = write_dataset(ds, out_path)
    a = ds.attrs
    print(f"{path}: {a['cells']} cells, {a['steps']} steps, wall {a['wall_time_s']:.2f} s")
    return path


def _atomic_csv(df, path) -> Path:
    from .io import atomic_output

    with atomic_output(path) as tmp:
        df.to_csv(tmp, index=False)
    return Path(path)


def metrics_csv(nc_paths, out_csv, study: str = "production", valid: dict | None = None) -> Path:
    """Tabulate :func:`shockbed.metrics.run_metrics` over run files into a CSV.

    Parameters
    ----------
    nc_paths : sequence of path-like
        Run files.
    out_csv : path-like
        Target CSV (written atomically).
    study : str
        Value of the added ``study`` column (``production``, ``f_sweep`` or
        ``porosity``; :func:`shockbed.claims.production_runs` reads it).
    valid : dict, optional
        ``level -> observables`` the model-hierarchy study validated that level for;
        the columns of other observables are blanked in rows of that level
        (:func:`shockbed.studies.hierarchy.blank_unvalidated`). The ``level`` column
        comes from the run file's folder.

    Returns
    -------
    pathlib.Path
    """
    import pandas as pd

    from .io import read_dataset
    from .metrics import run_metrics

    rows = [{"study": study, "level": level_of_path(p), **run_metrics(read_dataset(p))}
            for p in nc_paths]
    df = pd.DataFrame(rows)
    if not df.empty:
        df = df.sort_values(["material", "depth_mm"], kind="stable").reset_index(drop=True)
    if valid is None and not df.empty and (df["level"] != "full").any():
        # rows at another model level: blank what the hierarchy study did not validate
        # (the choice file is an input of the rule that builds this table)
        from .studies.hierarchy import read_choice, validated

        choice = Path(out_csv).parent.parent / "studies" / "model_choice.csv"
        valid = validated(read_choice(choice))
    if valid:
        from .studies.hierarchy import blank_unvalidated

        df = blank_unvalidated(df, valid)
    print(f"{len(df)} runs ({study}) -> {out_csv}")
    return _atomic_csv(df, out_csv)


def read_tables(paths):
    """Concatenate metrics CSVs (each carries its ``study`` column)."""
    import pandas as pd

    frames = [pd.read_csv(p) for p in paths]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def claims_ledger(tables, run_files, table1, digitised_dir, out_csv, out_md) -> list[dict]:
    """Evaluate the claims ledger and write it as CSV and markdown.

    Parameters
    ----------
    tables : sequence of path-like
        Metrics CSVs (runs, sweep, porosity) and, optionally, the shock-tube study's
        claim windows (a table with a ``claim`` column:
        :func:`shockbed.studies.shock_tube.claim_windows`), which set the window of
        claims R2, R3 and S2.
    run_files : sequence of path-like
        Production run files (claim M2 compares their model sections, per model
        level; the windowed claims recompute their levels from them).
    table1 : path-like
        Table 1 CSV (claims T1, T2).
    digitised_dir : path-like
        Folder of digitised points (claim E2); may be empty.
    out_csv, out_md : path-like
        Ledger files.

    Returns
    -------
    list of dict
        The ledger rows.
    """
    import pandas as pd

    from .claims import apply_test_windows, evaluate_claims, load_digitised, write_ledger
    from .io import read_dataset

    frames = [pd.read_csv(p) for p in tables]
    windows = [f for f in frames if "claim" in f.columns]     # shock-tube study
    frames = [f for f in frames if "claim" not in f.columns]
    runs = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    files = list(run_files)
    datasets = [read_dataset(p) for p in files]
    levels = [level_of_path(p) for p in files]
    if windows:
        runs = apply_test_windows(runs, windows[0], datasets, levels)
    rows = evaluate_claims(runs, datasets=datasets, materials=str(table1),
                           digitised=load_digitised(digitised_dir), levels=levels)
    write_ledger(rows, out_csv, out_md)
    for r in rows:
        print(f"{r['id']}: {r['outcome']}")
    return rows


def digitised_frames(digitised_dir, number: int) -> list:
    """Digitised curves of one figure as the DataFrames :mod:`shockbed.figures` overlays."""
    import pandas as pd

    from .claims import load_digitised

    frames = []
    for s in load_digitised(digitised_dir):
        meta = {k: v for k, v in s.meta.items() if str(v).strip() != ""}
        digits = "".join(ch for ch in str(meta.get("figure", "")) if ch.isdigit())
        if not digits or int(digits) != number:
            continue
        df = pd.DataFrame({"x": s.x, "y": s.y})
        df.attrs.update(meta)
        for src, dst in (("x_units", "x_unit"), ("y_units", "y_unit")):
            if src in meta:
                df.attrs[dst] = meta[src]
        frames.append(df)
    return frames


def make_figure(number: int, inputs: dict, out_png, note: str = "", digitised_dir=None):
    """Draw one paper figure from run files; save it as PNG and PDF.

    Parameters
    ----------
    number : int
        Paper figure number, 2-13.
    inputs : mapping
        As :func:`figure_inputs` returns: ``runs``, ``sweep``, ``field`` lists of
        run files (only those the figure needs). The metrics rows figures 3 and
        7-13 plot are computed from them (:func:`shockbed.metrics.metrics_table`).
        Optionally ``bands`` (the uncertainty-bands CSV) and ``trace_bands``
        (figure 5), drawn by :func:`shockbed.figures.model_studies.add_bands`;
        other keys (``choice``) are ignored.
    out_png : path-like
        Target PNG; the PDF is written next to it.
    note : str
        Assumptions drawn under the axes (:func:`figure_note`).
    digitised_dir : path-like, optional
        Folder of digitised points, overlaid when it holds any for this figure.

    Returns
    -------
    (pathlib.Path, pathlib.Path)
        The PNG and PDF written.
    """
    from .figures import FIGURES, save_figure
    from .io import read_dataset
    from .metrics import metrics_table

    def load(key):
        return [read_dataset(p) for p in inputs.get(key, []) or []]

    runs = load("runs")
    runs_ds = {(ds.attrs["material"], float(ds.attrs["depth_mm"])): ds for ds in runs}
    kw = {"note": note,
          "digitised": digitised_frames(digitised_dir, number) if digitised_dir else None}

    func = FIGURES[number]
    table = metrics_table(runs) if number in (3, 7, 8, 9, 10, 11, 12, 13) else None
    if number in (2, 4, 5):
        fig = func(runs_ds, **kw)
    elif number == 3:
        fig = func(table, metrics_table(load("sweep")), **kw)
    elif number == 6:
        fig = func({ds.attrs["material"]: ds for ds in load("field")}, **kw)
    elif number in (7, 8):
        fig = func(runs_ds, table, **kw)
    else:
        fig = func(table, **kw)
    if inputs.get("bands"):
        import pandas as pd
        import xarray as xr

        from .figures.model_studies import add_bands

        bands_file = inputs["bands"]
        bands = pd.read_csv(bands_file[0] if isinstance(bands_file, (list, tuple)) else bands_file)
        traces = [xr.load_dataset(p) for p in inputs.get("trace_bands", []) or []]
        n = add_bands(fig, number, bands=bands, trace_bands=traces, runs=table, runs_ds=runs_ds)
        print(f"figure {number}: {n} uncertainty bands")
    written = save_figure(fig, out_png)
    print(f"figure {number} -> {', '.join(map(str, written))}")
    return written


# ------------------------------------------------------------------ text
def _assumed(cfg: dict) -> dict:
    sc = cfg["scene"]
    pr, amb = sc.get("probes", {}), sc.get("ambient", {})
    mantissa, exponent = f"{amb.get('p1', 1.0e5):.3e}".split("e")
    mantissa = mantissa.rstrip("0") + ("0" if mantissa.rstrip("0").endswith(".") else "")
    cpm = sc.get("numerics", {}).get("cells_per_mm", 4.0)
    return {
        "probes": ", ".join(f"{k[:-3]} = {pr[k]:g}" for k in ("G_mm", "T1_mm", "T2_mm", "T3_mm")
                            if k in pr) + " mm",
        "ambient": f"p1 = {mantissa}e{int(exponent)} Pa, T1 = {amb.get('T1', 293.0):g} K",
        "grid": f"{cpm:g} cell{'' if cpm == 1 else 's'}/mm",
        "ms": f"Ms = {sc.get('ms', 1.3):g}",
    }


def _solid_cp() -> str:
    from .materials import MATERIALS

    return ", ".join(f"{m.id} {m.name} {m.solid_cp:g}" for m in MATERIALS.values())


def figure_note(cfg: dict, variant: str = "production") -> str:
    """Short grey text drawn under every figure: what rests on assumptions.

    Parameters
    ----------
    cfg : dict
        A variant config.
    variant : str
        ``smoke`` adds a warning that the grid is too coarse to interpret.
    """
    a = _assumed(cfg)
    text = (f"Computed (shockbed, rigid layer, no fitted parameters), {a['ms']}, {a['grid']}. "
            f"Assumed: probes {a['probes']}; {a['ambient']}; solid heat capacities.")
    if variant == "smoke":
        text = "SMOKE TEST (coarse grid, not for interpretation). " + text
    return text


def caption_assumptions(cfg: dict, variant: str = "production") -> str:
    """reStructuredText paragraph of the assumptions, appended to each report caption."""
    a = _assumed(cfg)
    text = (f"**Assumptions** (not in the paper): probe positions {a['probes']} above the "
            f"end-wall (only T3 = 18 mm above T4 is stated); ambient state {a['ambient']}; "
            f"solid heat capacities ({_solid_cp()} J/(kg K)); the layer is rigid (no "
            "compaction wave, no T5 stress). "
            f"Grid: {a['grid']}; incident shock {a['ms']}.")
    if variant == "smoke":
        text += " **Smoke run**: coarse grid and fewer depths, a test of the pipeline only."
    return text
