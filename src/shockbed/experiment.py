"""One's own shock-tube experiment: the experiment file, its scenes, measured traces and scores.

An experiment file (YAML, checked against ``workflow/schemas/experiment.schema.yaml``
and by :class:`shockbed.scene.Scene`) names the scenes to run and the measured
trace files (:mod:`shockbed.traces`) to set beside them::

    name: glass_nitrogen          # results/experiments/<name>/ unless output_dir is given
    description: ...
    scene: {ms: 1.5, gas: {preset: nitrogen}, layer: {...}, probes: {...}, numerics: {...}}
    metrics: {reflection_probe: G, endwall_probe: E, test_time_ms: 3.0}
    shots:
      - id: ms150
        set: {ms: 1.5}            # dotted scene overrides of this shot (optional)
        traces: [traces/ms150_E.csv]   # relative to the experiment file (optional)

Each shot is one scene.  :func:`report` draws every measured trace over the
computed one at the same probe, runs the same metric functions on both
(:func:`shockbed.metrics.reflection_metrics` at the reflection probe for C_R and
C_E, :func:`shockbed.metrics.linear_section` at every traced probe and the
end-wall probe) and scores each measured trace: mean and maximum of
|p_measured - p_computed| in units of the stated measurement uncertainty, the
computed trace interpolated linearly in time onto the measured samples within
the computed record.  The score does not smooth: noise is part of the
measurement and should be part of its stated uncertainty (pure noise of
standard deviation sigma scores a mean of sigma sqrt(2/pi) / u).  The metric
functions treat noise as they do on computed traces (5-sample moving median,
robust noise floors): see their docstrings.

Every problem of the file or of a trace file is an :class:`ExperimentError`
(a ``ValueError``) with one line naming the file and the field, raised by
:func:`load` before anything runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import jsonschema
import numpy as np
import pandas as pd
import yaml

from .constants import TEST_TIME_S
from .io import atomic_output, read_dataset
from .metrics import linear_section, reflection_metrics
from .pipeline import run_one
from .scene import Scene, canonical_json
from .traces import Trace, TraceError, read_trace, trace_dataset

__all__ = ["ExperimentError", "Experiment", "Shot", "load", "schema_path", "run_shot",
           "score_trace", "shot_metrics", "report"]

SCHEMA_NAME = "experiment.schema.yaml"


class ExperimentError(ValueError):
    """An experiment file (or one of its trace files) that cannot be used."""


@dataclass
class Shot:
    """One scene of an experiment and its measured traces."""

    id: str
    scene: dict
    traces: list = field(default_factory=list)       # Trace objects


@dataclass
class Experiment:
    """A loaded, checked experiment file."""

    path: str
    name: str
    description: str
    output_dir: str
    reflection_probe: str
    endwall_probe: str | None     # None: a tube without an end-wall probe (the lifted bed)
    test_time_s: float
    shots: list

    def shot(self, shot_id: str) -> Shot:
        for s in self.shots:
            if s.id == shot_id:
                return s
        raise ExperimentError(f"{self.path}: no shot {shot_id!r}; shots: "
                              f"{', '.join(s.id for s in self.shots)}")

    def scene_json(self, shot_id: str) -> str:
        """Canonical JSON of a shot's scene (the simulation rule's params)."""
        return canonical_json(self.shot(shot_id).scene)

    def run_path(self, shot_id: str) -> str:
        return f"{self.output_dir}/runs/{shot_id}.nc"

    def figure_path(self, shot_id: str) -> str:
        return f"{self.output_dir}/figures/{shot_id}.png"

    def outputs(self) -> dict:
        """Files of the report: scores and metrics tables, one figure per shot."""
        return {"scores": f"{self.output_dir}/scores.csv",
                "metrics": f"{self.output_dir}/metrics.csv",
                "figures": [self.figure_path(s.id) for s in self.shots]}

    def trace_files(self) -> list[str]:
        return [t.path for s in self.shots for t in s.traces]


def schema_path() -> Path:
    """The experiment file's JSON schema (in the repository's workflow/schemas/)."""
    return Path(__file__).resolve().parents[2] / "workflow" / "schemas" / SCHEMA_NAME


def _schema_error(path, data):
    schema = yaml.safe_load(schema_path().read_text(encoding="utf-8"))
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(data),
                    key=lambda e: list(map(str, e.absolute_path)))
    if not errors:
        return None
    err = errors[0]
    where = ".".join(str(p) if not isinstance(p, int) else f"[{p}]"
                     for p in err.absolute_path).replace(".[", "[")
    if err.validator == "required":
        missing = err.message.split("'")[1] if "'" in err.message else err.message
        name = f"{where}.{missing}" if where else missing
        return f"{path}: field '{name}' is missing"
    if err.validator == "additionalProperties":
        return f"{path}: {where or 'top level'}: {err.message}"
    return f"{path}: field '{where or '(top level)'}': {err.message}"


def load(path) -> Experiment:
    """Read and check an experiment file and every trace file it names.

    Parameters
    ----------
    path : path-like
        The YAML file.

    Returns
    -------
    Experiment

    Raises
    ------
    ExperimentError
        One line naming the file and the field.
    """
    path = Path(path)
    if not path.is_file():
        raise ExperimentError(f"{path}: experiment file does not exist")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ExperimentError(f"{path}: not valid YAML ({' '.join(str(exc).split())})") from None
    if not isinstance(data, dict):
        raise ExperimentError(f"{path}: an experiment file is a mapping (name, scene, shots, ...)")
    message = _schema_error(path, data)
    if message:
        raise ExperimentError(message)
    base = data.get("scene") or {}
    try:
        base_scene = Scene.from_dict(base)
    except ValueError as exc:
        raise ExperimentError(f"{path}: scene: {exc}") from None
    met = data.get("metrics") or {}
    refl = met.get("reflection_probe", "G")
    wall = met.get("endwall_probe", "T4")
    out_dir = data.get("output_dir") or f"results/experiments/{data['name']}"
    shots, ids = [], set()
    for k, item in enumerate(data["shots"]):
        sid = str(item["id"])
        if sid in ids:
            raise ExperimentError(f"{path}: field 'shots[{k}].id': {sid!r} is used twice")
        ids.add(sid)
        try:
            scene = base_scene.with_overrides(item.get("set") or {})
        except ValueError as exc:
            raise ExperimentError(f"{path}: field 'shots[{k}].set' (shot {sid}): {exc}") from None
        names = list(scene.probes.positions())
        for key, probe in (("reflection_probe", refl), ("endwall_probe", wall)):
            if probe is not None and probe not in names:
                raise ExperimentError(f"{path}: field 'metrics.{key}' = {probe!r} is not a probe "
                                      f"of shot {sid} (defined: {', '.join(names)})")
        traces = []
        for j, rel in enumerate(item.get("traces") or []):
            tpath = (path.parent / rel) if not Path(rel).is_absolute() else Path(rel)
            try:
                tr = read_trace(tpath)
            except TraceError as exc:
                raise ExperimentError(str(exc)) from None
            if tr.probe not in names:
                raise ExperimentError(f"{tpath}: header field 'probe' = {tr.probe!r} is not a "
                                      f"probe of the experiment (shot {sid} defines: "
                                      f"{', '.join(names)})")
            traces.append(tr)
        shots.append(Shot(sid, scene.to_dict(), traces))
    return Experiment(str(path), str(data["name"]), str(data.get("description", "")), out_dir,
                      refl, wall, _test_time_s(met), shots)


def _test_time_s(metrics: dict) -> float:
    """The experiment's test time (s): ``metrics.test_time_ms``, default the paper's."""
    if "test_time_ms" in metrics:
        return float(metrics["test_time_ms"]) * 1e-3
    return TEST_TIME_S


# --------------------------------------------------------------------- work
def run_shot(exp: Experiment, shot_id: str, out_path=None):
    """Simulate one shot and write its run file (default :meth:`Experiment.run_path`)."""
    return run_one(exp.scene_json(shot_id), out_path or exp.run_path(shot_id))


def score_trace(computed, trace: Trace) -> dict:
    """Score one measured trace against the computed trace at its probe.

    Parameters
    ----------
    computed : xarray.Dataset
        The shot's run.
    trace : Trace
        The measured trace.

    Returns
    -------
    dict
        ``n`` (measured samples within the computed record), ``t_from_s``, ``t_to_s``,
        ``uncertainty_Pa``, and, in units of that uncertainty, ``mean_abs``, ``max_abs``
        (of |p_measured - p_computed|) and ``mean`` (signed: measured above computed
        is positive).
    """
    p1 = float(computed.attrs["p1"])
    tc = np.asarray(computed["time"].values, dtype=float)
    pc = np.asarray(computed["pressure"].sel(probe=trace.probe).values, dtype=float)
    keep = (trace.t >= tc[0]) & (trace.t <= tc[-1])
    u = trace.uncertainty_Pa(p1)
    out = {"n": int(keep.sum()), "uncertainty_Pa": u, "t_from_s": math.nan, "t_to_s": math.nan,
           "mean_abs": math.nan, "max_abs": math.nan, "mean": math.nan}
    if not keep.any():
        return out
    diff = trace.absolute(p1)[keep] - np.interp(trace.t[keep], tc, pc)
    out.update(t_from_s=float(trace.t[keep][0]), t_to_s=float(trace.t[keep][-1]),
               mean_abs=float(np.mean(np.abs(diff)) / u), max_abs=float(np.max(np.abs(diff)) / u),
               mean=float(np.mean(diff) / u))
    return out


_REFL_KEYS = ("C_R", "C_E", "P_R", "P_e", "P2", "t_R")
_LIN_KEYS = ("found", "slope_Pa_s", "origin_s", "duration_s")


def _metric_row(ds, probe, exp):
    row = {k: math.nan for k in _REFL_KEYS}
    if probe == exp.reflection_probe:
        refl = reflection_metrics(ds, exp.test_time_s, probe=probe)
        row.update({k: refl[k] for k in _REFL_KEYS})
    lin = linear_section(ds, probe)
    row.update({f"linear_{k}" if k == "found" else k: lin[k] for k in _LIN_KEYS})
    return row


def shot_metrics(exp: Experiment, shot: Shot, computed) -> list[dict]:
    """Metric rows of one shot: computed and measured side by side, per probe.

    The probes are the reflection and end-wall probes (if the experiment names
    one) and every probe with a measured trace; the measured side goes through the same functions
    (:func:`shockbed.traces.trace_dataset` gives it the run's p1, p2, p5).
    """
    probes = [p for p in [str(x) for x in computed.probe.values]
              if p in (exp.reflection_probe, exp.endwall_probe)
              or any(t.probe == p for t in shot.traces)]
    rows = []
    for probe in probes:
        rows.append({"shot": shot.id, "probe": probe, "side": "computed", "file": "",
                     **_metric_row(computed, probe, exp)})
        for tr in shot.traces:
            if tr.probe == probe:
                rows.append({"shot": shot.id, "probe": probe, "side": "measured",
                             "file": tr.path,
                             **_metric_row(trace_dataset(tr, computed.attrs), probe, exp)})
    return rows


SCORE_COLUMNS = ("shot", "probe", "file", "n", "t_from_s", "t_to_s", "uncertainty_Pa",
                 "mean_abs", "max_abs", "mean")


def _shot_label(shot_id: str, ds) -> str:
    """A shot's name in the figures' legends: its id, and its model level if that differs."""
    from .figures.experiment import run_level
    level = run_level(ds)
    return shot_id if shot_id == level else f"{shot_id} ({level})"


def report(exp: Experiment, run_files: dict | None = None, out: dict | None = None) -> dict:
    """Metrics table, score table and one figure per shot from the shots' run files.

    Parameters
    ----------
    exp : Experiment
        The loaded experiment.
    run_files : dict, optional
        shot id -> run file (default :meth:`Experiment.run_path`).
    out : dict, optional
        ``scores``, ``metrics`` (CSV paths) and ``figures`` (PNG per shot, in shot
        order); default :meth:`Experiment.outputs`.

    Returns
    -------
    dict
        The DataFrames ``scores`` and ``metrics``.
    """
    # lazy: matplotlib takes half a second to import, and the workflow imports this
    # module to read the experiment file at every start
    from .figures.experiment import experiment_figure
    from .figures.style import save_figure

    out = out or exp.outputs()
    run_files = run_files or {s.id: exp.run_path(s.id) for s in exp.shots}
    metric_rows, score_rows, figures = [], [], []
    runs = {shot.id: read_dataset(run_files[shot.id]) for shot in exp.shots}
    for shot, png in zip(exp.shots, out["figures"]):
        ds = runs[shot.id]
        metric_rows += shot_metrics(exp, shot, ds)
        for tr in shot.traces:
            score_rows.append({"shot": shot.id, "probe": tr.probe, "file": tr.path,
                               **score_trace(ds, tr)})
        note = (f"Experiment {exp.name}, shot {shot.id}: computed (shockbed, no fitted "
                f"parameters), {ds.attrs.get('gas', 'air')}, Ms = {ds.attrs['ms']:g}, "
                f"layer {ds.attrs['material']} {ds.attrs['depth_mm']:g} mm. "
                + ("Measured: " + ", ".join(Path(t.path).name for t in shot.traces)
                   if shot.traces else "No measured trace in the experiment file."))
        # the other shots beside this one (the same tube at another level, say)
        others = [(_shot_label(s.id, runs[s.id]), runs[s.id]) for s in exp.shots
                  if s.id != shot.id]
        figures.append((experiment_figure(ds, shot.traces, note=note, others=others,
                                          label=_shot_label(shot.id, ds)), png))
    metrics = pd.DataFrame(metric_rows)
    scores = pd.DataFrame(score_rows, columns=list(SCORE_COLUMNS))
    for key, df in (("metrics", metrics), ("scores", scores)):
        with atomic_output(out[key]) as tmp:
            df.to_csv(tmp, index=False)
    for fig, png in figures:
        save_figure(fig, png)
    print(f"{exp.name}: {len(exp.shots)} shot(s), {len(score_rows)} measured trace(s) scored "
          f"-> {out['scores']}")
    return {"scores": scores, "metrics": metrics}
