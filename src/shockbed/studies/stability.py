"""Stability study: where the methods of shockbed fail, and how.

Four parts, each a table of runs classified ``stable``, ``oscillating`` or
``failed`` with a ``category`` and the measured indicator in ``reason``:

``cfl``
    The Sod problem (:func:`shockbed.bench.sod`) for every flux,
    reconstruction and time integration at Courant numbers from well below to
    above the stable limit (``numerics.allow_unstable_cfl`` lets the scene
    step over it), against the exact solution.
``sources``
    The shock scene on a synthetic layer whose particle diameter and grid set
    the source stiffness ``S = dt * rate`` (drag: alpha + beta |u|; heat
    exchange: K (1/c_g + 1/c_s)), with the explicit (forward Euler) and the
    exact source integrators.
``interface``
    The naive against the well-balanced porosity jump: gas at rest in a
    closed tube across the jump (spurious velocity), and the shock scene
    (spurious velocity before the shock arrives, and the change of C_R).
``mach``
    The shock scene at incident Mach numbers up to 3 (positivity; supersonic
    flow into the layer is a reported failure category of the well-balanced
    jump solver).

Criteria (thresholds in ``numerics_studies.stability``)
-------------------------------------------------------
failed
    The run stopped with a :class:`~shockbed.models.SimulationError`: a NaN or
    a negative density or pressure (``non-physical state``), supersonic flow at
    the porosity jump (``supersonic jump``); or, for a state that should stay
    at rest, a spurious velocity ``max |u| / a > spurious_velocity_max``.
oscillating
    Sod: total-variation growth ``max_v TV(v)/TV(v_exact) - 1`` over
    v = rho, u, p above ``tv_growth_max``, or an overshoot of the exact range
    (as a fraction of it) above ``overshoot_max``.  Source integration: the
    total variation of the in-layer traces (velocity in units of the
    incident flow speed u2, pressure in units of p5 - p1) exceeds that of the
    exact-source run on the same grid and Courant number by more than
    ``trace_tv_excess_max`` (:func:`trace_tv_excess`; everything but the
    source integrator is identical, so the excess is the integrator's own;
    the exact run is the reference and is judged by positivity alone).
stable
    Neither.  In the ``mach`` part only positivity is judged.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .. import gas
from ..bench import sod, sod_exact
from ..io import write_csv
from ..metrics import reflection_metrics
from ..models import SimulationError
from ..models import euler
from ..numerics import sources
from ..scene import Numerics, Scene, canonical_json
from ..simulate import simulate
from .rule_files import file_list, one_file
from .work_precision import STUDY_NOTE

PARTS = ("cfl", "sources", "interface", "mach")
STATUSES = ("stable", "oscillating", "failed")

COLUMNS = ["part", "case", "material", "flux", "order", "limiter", "time_integration",
           "sources", "interface", "cfl", "cells_per_mm", "cells", "d_mm", "eps", "ms",
           "steps", "dt_s", "u_ref", "rate_drag", "rate_heat", "stiffness_drag",
           "stiffness_heat", "stiffness", "tv_growth", "overshoot", "tv_excess", "u_max",
           "spurious_velocity", "C_R", "dC_R", "chokes", "status", "category", "reason"]


# =========================================================== helpers on plain arrays
def total_variation(x) -> float:
    """sum |x[i+1] - x[i]|."""
    return float(np.sum(np.abs(np.diff(np.asarray(x, dtype=float)))))


def tv_growth(profiles, exact_profiles) -> float:
    """Largest relative total-variation excess of numerical profiles over exact ones.

    ``max_v TV(v) / TV(v_exact) - 1``; a monotone profile between the exact
    end values has no excess (0), whatever its smearing.
    """
    out = -math.inf
    for v, e in zip(profiles, exact_profiles):
        tv_e = total_variation(e)
        if tv_e > 0:
            out = max(out, total_variation(v) / tv_e - 1.0)
    return out


def overshoot(profiles, exact_profiles) -> float:
    """Largest excursion beyond the exact range, as a fraction of that range (0 if none)."""
    out = 0.0
    for v, e in zip(profiles, exact_profiles):
        v, e = np.asarray(v, dtype=float), np.asarray(e, dtype=float)
        span = float(e.max() - e.min())
        if span > 0:
            out = max(out, float(v.max() - e.max()) / span, float(e.min() - v.min()) / span)
    return out


def classify(failure: str | None, indicators: dict, limits: dict):
    """(status, category, reason) of a run from its failure and its indicators.

    Parameters
    ----------
    failure : str or None
        The SimulationError message of a failed run.
    indicators : dict
        Measured values, e.g. ``{"tv_growth": 0.8, "overshoot": 0.01}``.
    limits : dict
        Thresholds of the same keys (``spurious_velocity`` counts as a failure,
        the others as oscillation).
    """
    if failure is not None:
        cat = ("supersonic jump" if "supersonic" in failure else
               "non-physical state" if "non-physical" in failure else
               "max steps" if "max_steps" in failure else "error")
        return "failed", cat, failure.split(";")[0][:120]
    spurious = indicators.get("spurious_velocity")
    if spurious is not None and limits.get("spurious_velocity") is not None \
            and not spurious <= limits["spurious_velocity"]:
        return ("failed", "spurious velocity",
                f"max |u|/a = {spurious:.3g} > {limits['spurious_velocity']:g}")
    over = [(k, v) for k, v in indicators.items()
            if k != "spurious_velocity" and k in limits and not v <= limits[k]]
    if over:
        return ("oscillating", over[0][0].replace("_", " "),
                "; ".join(f"{k} = {v:.3g} > {limits[k]:g}" for k, v in over))
    return "stable", "", ""


def _row(**kw):
    """A row of :data:`COLUMNS`: empty text and NaN, then ``kw``."""
    row = {c: math.nan for c in COLUMNS}
    for c in ("part", "case", "material", "flux", "limiter", "time_integration", "sources",
              "interface", "status", "category", "reason"):
        row[c] = ""
    row.update(kw)
    return row


def _limits(spec):
    """The thresholds of the criteria a part's spec carries."""
    return spec["limits"]


# =========================================================== part: CFL (Sod)
def cfl_map(spec: dict) -> list[dict]:
    """Sod runs of every scheme at every Courant number (part ``cfl``).

    Parameters
    ----------
    spec : dict
        ``cells``, ``cfl`` (list), ``schemes`` (list of numerics dicts without
        ``cfl``) and ``limits`` (``tv_growth``, ``overshoot``).
    """
    cells = int(spec["cells"])
    ex = sod_exact(cells)
    limits = {k: _limits(spec)[k] for k in ("tv_growth", "overshoot")}
    rows = []
    for scheme in spec["schemes"]:
        for cfl in spec["cfl"]:
            num = Numerics(**scheme, cfl=float(cfl), allow_unstable_cfl=True)
            base = dict(part="cfl", case="sod", flux=num.flux, order=num.order,
                        limiter=num.limiter if num.order == 2 else "",
                        time_integration=num.time_integration, cfl=float(cfl), cells=cells)
            try:
                result, l1 = sod(cells, num)
            except SimulationError as exc:
                status, cat, reason = classify(str(exc), {}, limits)
                rows.append(_row(**base, status=status, category=cat, reason=reason))
                continue
            prof = (result.rho, result.u, result.p)
            ind = {"tv_growth": tv_growth(prof, ex), "overshoot": overshoot(prof, ex)}
            status, cat, reason = classify(None, ind, limits)
            rows.append(_row(**base, steps=result.steps, dt_s=0.2 / result.steps, **ind,
                             status=status, category=cat, reason=reason))
    return rows


# =========================================================== part: source stiffness
def source_rates(scene: dict, u_ref: float) -> dict:
    """Drag and heat-exchange rates (1/s) of a scene's layer at the post-shock gas state.

    The gas entering the layer is the incident shock's state 2; ``u_ref`` is
    the largest interstitial speed seen at the in-layer probes.  Drag:
    ``alpha + beta u_ref`` of du/dt = -alpha u - beta |u| u
    (:func:`shockbed.numerics.sources.drag_rates`); heat exchange:
    ``K (1/c_g + 1/c_s)``, the relaxation rate of the gas-solid temperature
    difference (:func:`shockbed.numerics.sources.heat_conductance`).
    """
    sc = Scene.from_dict(scene)
    material, d_mm, eps, solid_cp = sc.layer.props
    s2 = gas.normal_shock(sc.ms, sc.ambient.p1, sc.ambient.T1)
    rho, temp, d = float(s2.rho), float(s2.T), d_mm * 1e-3
    log_mu = sources.log_viscosity(temp)
    alpha, beta = sources.drag_rates(rho, math.exp(log_mu), eps, d,
                                     sources.DRAG_CODES[sc.model.drag], sc.model.ergun_A,
                                     sc.model.ergun_B)
    cv = gas.R_AIR / (gas.GAMMA - 1.0)
    cp = cv + gas.R_AIR
    k = sources.heat_conductance(rho, float(u_ref), log_mu, eps, d, cp, gas.K_AIR)
    cg = eps * rho * cv
    cs = (1.0 - eps) * material.rho_p * solid_cp
    return {"rate_drag": float(alpha + beta * abs(u_ref)),
            "rate_heat": float(k * (1.0 / cg + 1.0 / cs))}


def _in_layer_probes(ds):
    """The probes of a run inside the layer (all but G and T4)."""
    names = [str(p) for p in ds["probe"].values]
    return [p for p in names if p not in ("G", "T4")]


def trace_tv_excess(ds, ref) -> float:
    """Largest excess of total variation of the in-layer traces of ``ds`` over ``ref``.

    For each in-layer probe (all but G and T4), TV(u)/u2 - TV(u_ref)/u2 and
    TV(p)/(p5 - p1) - TV(p_ref)/(p5 - p1), u2 the incident flow speed: fixed
    physical scales, so that a trace that hardly moves (a layer too tight to
    let gas in) neither inflates nor hides the measure.
    """
    a = ref.attrs
    u2 = float(gas.normal_shock(float(a["ms"]), float(a["p1"]), float(a["T1"])).u)
    scales = {"velocity": u2, "pressure": float(a["p5"]) - float(a["p1"])}
    out = -math.inf
    for probe in _in_layer_probes(ref):
        for var, scale in scales.items():
            mine = total_variation(ds[var].sel(probe=probe).values)
            theirs = total_variation(ref[var].sel(probe=probe).values)
            out = max(out, (mine - theirs) / scale)
    return out


def _u_max(ds):
    """Largest interstitial speed (m/s) at the in-layer probes of a run."""
    return float(np.max(np.abs(ds["velocity"].sel(probe=_in_layer_probes(ds)).values)))


def source_stiffness(spec: dict) -> list[dict]:
    """Exact against explicit source integration across the stiffness (part ``sources``).

    Parameters
    ----------
    spec : dict
        ``scenes``: list of ``{"d_mm", "cells_per_mm", "exact": scene,
        "explicit": scene}``; ``limits`` (``tv_excess``).

    Notes
    -----
    The time step is the exact run's mean, (t_end - t_start) / steps (the
    explicit run on the same grid and CFL takes the same steps until it
    fails); the stiffness numbers are dt times the rates of
    :func:`source_rates` at the exact run's largest in-layer speed, and
    ``stiffness`` is the larger of the two.
    """
    limits = {"tv_excess": _limits(spec)["tv_excess"]}
    rows = []
    for case in spec["scenes"]:
        exact_ds = simulate(Scene.from_dict(case["exact"]))
        t = exact_ds["time"].values
        dt = (float(t[-1]) - float(t[0])) / max(int(exact_ds.attrs["steps"]), 1)
        u_ref = _u_max(exact_ds)
        rates = source_rates(case["exact"], u_ref)
        stiff = {"stiffness_drag": dt * rates["rate_drag"],
                 "stiffness_heat": dt * rates["rate_heat"]}
        stiff["stiffness"] = max(stiff.values())
        for method in ("exact", "explicit"):
            base = dict(part="sources", case="shock", material=case["exact"]["layer"]["material"],
                        sources=method, d_mm=float(case["d_mm"]),
                        eps=float(exact_ds.attrs["eps"]),
                        cells_per_mm=float(case["cells_per_mm"]), cells=exact_ds.attrs["cells"],
                        dt_s=dt, u_ref=u_ref, **rates, **stiff)
            try:
                ds = exact_ds if method == "exact" else simulate(Scene.from_dict(case[method]))
            except SimulationError as exc:
                status, cat, reason = classify(str(exc), {}, limits)
                rows.append(_row(**base, status=status, category=cat, reason=reason))
                continue
            ind = {"tv_excess": trace_tv_excess(ds, exact_ds)}
            status, cat, reason = classify(None, ind, limits)
            rows.append(_row(**base, steps=ds.attrs["steps"], u_max=_u_max(ds), **ind,
                             status=status, category=cat, reason=reason))
        print(f"d = {case['d_mm']:g} mm, {case['cells_per_mm']:g}/mm: S = {stiff['stiffness']:.3g}"
              f" -> exact {rows[-2]['status']}, explicit {rows[-1]['status']}", flush=True)
    return rows


# =========================================================== part: porosity jump
def rest_state(eps: float, cells: int, n_layer: int, length: float = 0.4,
               p: float = 1.5e5, t_layer: float = 280.0, t_gas: float = 320.0):
    """Gas at rest in a closed tube across the porosity jump, with a contact on it.

    Returns
    -------
    dict
        ``rho, u, p`` arrays, ``dx``, ``porous`` (:class:`~shockbed.models.euler.Porous`
        of an iron layer) and ``solid_T``.
    """
    dx = length / cells
    temperature = np.where(np.arange(cells) < n_layer, t_layer, t_gas)
    pres = np.full(cells, p)
    rho = pres / (gas.R_AIR * temperature)
    return {"rho": rho, "u": np.zeros(cells), "p": pres, "dx": dx,
            "porous": euler.Porous(n_layer, eps, 0.45e-3, (1.0 - eps) * 7410.0 * 449.0),
            "solid_T": temperature}


def spurious_velocity(u, rho, p, gamma: float = 1.4) -> float:
    """max |u| / max a of a state that should be at rest."""
    a = np.sqrt(gamma * np.asarray(p, float) / np.asarray(rho, float))
    return float(np.max(np.abs(u)) / np.max(a))


def interface_study(spec: dict) -> list[dict]:
    """Naive against well-balanced porosity jump (part ``interface``).

    Parameters
    ----------
    spec : dict
        ``rest``: ``eps`` (list), ``cells``, ``layer_fraction``, ``t_end_s``;
        ``shock``: list of ``{"material", "cells_per_mm", "scenes": {interface:
        scene}}``; ``interfaces``; ``limits`` (``spurious_velocity``).
    """
    limits = {"spurious_velocity": _limits(spec)["spurious_velocity"]}
    rows = []
    rest = spec["rest"]
    cells = int(rest["cells"])
    n_layer = int(round(rest["layer_fraction"] * cells))
    for eps in rest["eps"]:
        for interface in spec["interfaces"]:
            st = rest_state(float(eps), cells, n_layer)
            base = dict(part="interface", case="rest", interface=interface, eps=float(eps),
                        cells=cells)
            try:
                r = euler.run(st["rho"], st["u"], st["p"], st["dx"], float(rest["t_end_s"]),
                              porous=st["porous"], solid_T=st["solid_T"],
                              numerics=Numerics(interface=interface), bc_left="wall",
                              bc_right="wall")
            except SimulationError as exc:
                status, cat, reason = classify(str(exc), {}, limits)
                rows.append(_row(**base, status=status, category=cat, reason=reason))
                continue
            ind = {"spurious_velocity": spurious_velocity(r.u, r.rho, r.p)}
            status, cat, reason = classify(None, ind, limits)
            rows.append(_row(**base, steps=r.steps, **ind, status=status, category=cat,
                             reason=reason))
    for case in spec["shock"]:
        c_r = {}
        for interface in spec["interfaces"]:
            scene = case["scenes"][interface]
            base = dict(part="interface", case="shock", material=case["material"],
                        interface=interface, cells_per_mm=float(case["cells_per_mm"]))
            try:
                ds = simulate(Scene.from_dict(scene))
            except SimulationError as exc:
                status, cat, reason = classify(str(exc), {}, limits)
                rows.append(_row(**base, status=status, category=cat, reason=reason))
                continue
            # until the incident shock reaches the surface (t = 0) the layer is at rest; the
            # last samples before are left out, where the captured shock's few-cell width
            # already touches the surface
            a1 = float(gas.sound_speed(float(ds.attrs["T1"])))
            margin = 8.0 * float(ds.attrs["dx"]) / (float(ds.attrs["ms"]) * a1)
            before = ds["time"].values < -margin
            u = ds["velocity"].sel(probe=_in_layer_probes(ds)).values[:, before]
            temp = ds["temperature"].sel(probe=_in_layer_probes(ds)).values[:, before]
            a = float(gas.sound_speed(float(np.max(temp))))
            ind = {"spurious_velocity": float(np.max(np.abs(u)) / a)}
            c_r[interface] = float(reflection_metrics(ds)["C_R"])
            status, cat, reason = classify(None, ind, limits)
            rows.append(_row(**base, cells=ds.attrs["cells"], steps=ds.attrs["steps"],
                             eps=float(ds.attrs["eps"]), C_R=c_r[interface], **ind,
                             status=status, category=cat, reason=reason))
        ref = c_r.get("wellbalanced", math.nan)
        for row in rows[-len(spec["interfaces"]):]:
            if row["case"] == "shock" and math.isfinite(row["C_R"]):
                row["dC_R"] = row["C_R"] - ref
    return rows


# =========================================================== part: Mach number
def mach_study(spec: dict) -> list[dict]:
    """The shock scene at incident Mach numbers up to 3 (part ``mach``).

    Parameters
    ----------
    spec : dict
        ``scenes``: list of ``{"material", "ms", "interface", "scene"}``.

    Only positivity is judged: a run is ``stable`` when it completes.
    """
    rows = []
    for case in spec["scenes"]:
        base = dict(part="mach", case="shock", material=case["material"], ms=float(case["ms"]),
                    interface=case["interface"],
                    cells_per_mm=float(case["scene"]["numerics"]["cells_per_mm"]))
        try:
            ds = simulate(Scene.from_dict(case["scene"]))
        except SimulationError as exc:
            status, cat, reason = classify(str(exc), {}, {})
            rows.append(_row(**base, status=status, category=cat, reason=reason))
            continue
        status, cat, reason = classify(None, {}, {})
        rows.append(_row(**base, cells=ds.attrs["cells"], steps=ds.attrs["steps"],
                         eps=float(ds.attrs["eps"]), u_max=_u_max(ds),
                         chokes=ds.attrs["jump_choked_steps"], status=status, category=cat,
                         reason=reason))
    return rows


# =========================================================== orchestration
RUNNERS = {"cfl": cfl_map, "sources": source_stiffness, "interface": interface_study,
           "mach": mach_study}


def run_part(part: str, spec: dict, out_csv) -> Path:
    """Run one part and write its rows (:data:`COLUMNS`)."""
    if part not in RUNNERS:
        raise ValueError(f"unknown stability part {part!r}; choose one of {list(RUNNERS)}")
    rows = RUNNERS[part](spec)
    counts = {s: sum(r["status"] == s for r in rows) for s in STATUSES}
    print(f"stability {part}: {len(rows)} runs, {counts}")
    return _write_csv_rows(rows, out_csv)


def _write_csv_rows(rows, path):
    """A part's rows to its CSV (columns :data:`COLUMNS`), atomically."""
    return write_csv(pd.DataFrame(rows, columns=COLUMNS), path)


def combine(part_csvs, info: dict, out_csv, out_png):
    """Concatenate the parts; write the table and the stability map (PNG + PDF)."""
    # matplotlib only here: the rules import this module to build their specs
    from ..figures.studies import stability_figure
    from ..figures.style import save_figure

    df = pd.concat([pd.read_csv(p) for p in part_csvs], ignore_index=True)
    df = df[COLUMNS]
    write_csv(df, out_csv)
    save_figure(stability_figure(df, limits=info["limits"], note=info.get("note", "")), out_png)
    for part, sub in df.groupby("part", sort=False):
        print(part, sub["status"].value_counts().to_dict())
    return df


# =========================================================== workflow glue
def settings(cfg: dict) -> dict:
    """The ``numerics_studies.stability`` section of a variant config."""
    return cfg["numerics_studies"]["stability"]


def limits(cfg: dict) -> dict:
    """The thresholds of the criteria (module docstring), keyed by indicator."""
    s = settings(cfg)
    return {"tv_growth": float(s["tv_growth_max"]), "overshoot": float(s["overshoot_max"]),
            "tv_excess": float(s["trace_tv_excess_max"]),
            "spurious_velocity": float(s["spurious_velocity_max"])}


def _schemes(s: dict) -> list[dict]:
    """The numerics of every scheme of the CFL part (without ``cfl``)."""
    out = []
    for ti in s["time_integrations"]:
        for flux in s["fluxes"]:
            for recon in s["reconstructions"]:
                if recon == "o1":
                    out.append({"flux": flux, "order": 1, "time_integration": ti})
                else:
                    out.append({"flux": flux, "order": 2, "limiter": recon,
                                "time_integration": ti})
    return out


def _scene(cfg: dict, overrides: dict) -> dict:
    """The config's scene with ``overrides``, validated, as a dict."""
    return Scene.from_dict(cfg["scene"]).with_overrides(overrides).to_dict()


def _shock_overrides(block: dict) -> dict:
    """Scene overrides of the shock scene of a part (material, depth, column, end time)."""
    return {"layer.material": block["material"], "layer.depth_mm": float(block["depth_mm"]),
            "geometry.column_mm": float(block["column_mm"]),
            "output.t_end_ms": float(block["t_end_ms"])}


def spec_part(cfg: dict, part: str) -> dict:
    """params.spec of rule stability_part: every run of one part, scenes in full."""
    s = settings(cfg)
    lim = limits(cfg)
    if part == "cfl":
        return {"cells": int(s["cfl"]["sod_cells"]), "cfl": [float(c) for c in s["cfl"]["values"]],
                "schemes": _schemes(s["cfl"]), "limits": lim}
    if part == "sources":
        b = s["sources"]
        over = {**_shock_overrides(b), f"probes.{b['entry_probe']}_mm":
                float(b["depth_mm"]) - float(b["entry_probe_depth_mm"])}
        scenes = []
        for d in b["d_mm"]:
            for cpm in b["cells_per_mm"]:
                common = {**over, "layer.d_mm": float(d), "numerics.cells_per_mm": float(cpm)}
                scenes.append({"d_mm": float(d), "cells_per_mm": float(cpm),
                               "exact": _scene(cfg, {**common, "numerics.sources": "exact"}),
                               "explicit": _scene(cfg, {**common, "numerics.sources": "explicit"})})
        return {"scenes": scenes, "limits": lim}
    if part == "interface":
        b = s["interface"]
        shock = []
        for material in b["materials"]:
            for cpm in b["cells_per_mm"]:
                over = {**_shock_overrides({**b, "material": material}),
                        "geometry.shock_offset_mm": float(b["shock_offset_mm"]),
                        f"probes.{b['entry_probe']}_mm":
                            float(b["depth_mm"]) - float(b["entry_probe_depth_mm"]),
                        "numerics.cells_per_mm": float(cpm)}
                shock.append({"material": material, "cells_per_mm": float(cpm),
                              "scenes": {i: _scene(cfg, {**over, "numerics.interface": i})
                                         for i in b["interfaces"]}})
        return {"rest": {"eps": [float(e) for e in b["rest_eps"]], "cells": int(b["rest_cells"]),
                         "layer_fraction": float(b["rest_layer_fraction"]),
                         "t_end_s": float(b["rest_t_end_ms"]) * 1e-3},
                "shock": shock, "interfaces": list(b["interfaces"]), "limits": lim}
    if part == "mach":
        b = s["mach"]
        scenes = [{"material": m, "ms": float(ms), "interface": i,
                   "scene": _scene(cfg, {**_shock_overrides({**b, "material": m}),
                                         "ms": float(ms), "numerics.interface": i,
                                         "numerics.cells_per_mm": float(b["cells_per_mm"])})}
                  for m in b["materials"] for i in b["interfaces"] for ms in b["ms"]]
        return {"scenes": scenes, "limits": lim}
    raise ValueError(f"unknown stability part {part!r}; choose one of {list(PARTS)}")


def spec_combine(cfg: dict, note: str = "") -> dict:
    """params.spec of rule stability_combine (``note``: the assumptions of the figures)."""
    return {"limits": limits(cfg), "note": STUDY_NOTE + (" " + note if note else "")}


def check(cfg: dict) -> None:
    """Build every part's spec once (a bad value raises ValueError before any job)."""
    for part in PARTS:
        spec_part(cfg, part)


def part_path(root: str, part: str) -> str:
    """``{root}/studies/stability/{part}.csv``: one part's rows (rule stability_part)."""
    return f"{root}/studies/stability/{part}.csv"


def targets(cfg: dict, root: str) -> list[str]:
    """The study's final outputs under ``root``."""
    return [f"{root}/studies/stability.csv", f"{root}/figures/stability.png",
            f"{root}/figures/stability.pdf"]


def task(name: str, inputs: dict, outputs: dict, spec: dict):
    """What the rules of ``studies_numerics.smk`` call (through the study script).

    Parameters
    ----------
    name : str
        A part (:data:`PARTS`) or ``combine``.
    inputs, outputs : dict
        The rule's named inputs and outputs.
    spec : dict
        :func:`spec_part` or :func:`spec_combine`.
    """
    if name == "combine":
        return combine(file_list(inputs["parts"]), spec, one_file(outputs["csv"]),
                       one_file(outputs["png"]))
    return run_part(name, spec, one_file(outputs["csv"]))


#: canonical JSON of a spec, the ``params`` text that makes reruns exact (the rules of
#: ``studies_numerics.smk`` call it by this name)
spec_json = canonical_json
