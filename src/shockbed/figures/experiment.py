"""One's own experiment: measured traces drawn over the computed ones, one panel per probe.

An experiment's shots may run the same tube at different model levels (the lifted
bed: the rigid layer and the deformable one); each shot's figure then draws the
other shots' traces beside its own at the same probes, and, when a run recorded
where its layer's faces went (``layer_faces(time, face)`` in m, the deformable
level's free faces), a last panel with their x-t paths (a rigid layer's faces
stay where the scene put them: drawn as lines).
"""

from __future__ import annotations

import json

import numpy as np

from ..constants import PA_PER_BAR
from ._common import note_absent_probe
from .style import DOUBLE_COLUMN_IN, add_note, new_figure, styled

# a recorded trace (dense samples): a thin black line over the computed one
MEASURED = dict(color="black", linewidth=0.7, alpha=0.85)
#: colours of the shots' computed traces, in the order given (the figure's own first)
SHOT_COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7")


def run_level(ds) -> str:
    """The model level of a run, from its scene: ``rigid``, ``deformable`` or ``filtration``."""
    try:
        model = json.loads(ds.attrs.get("scene", "{}")).get("model", {})
    except (TypeError, ValueError):
        model = {}
    if model.get("skeleton") == "deformable":
        return "deformable"
    return "filtration" if model.get("equations") == "filtration" else "rigid"


def face_paths(ds):
    """(t in ms, positions in mm (n_times, n_faces)) of the layer's faces, or None.

    From ``layer_faces(time, face)`` (m) if the run has it; else, for a run of a
    layer off the end-wall, its two fixed faces (``layer_offset_mm`` and that plus
    ``depth_mm``) over the run's time.
    """
    t_ms = np.asarray(ds["time"].values, dtype=float) * 1e3
    if "layer_faces" in ds.variables:
        faces = ds["layer_faces"].transpose(..., "face") if "face" in ds["layer_faces"].dims \
            else ds["layer_faces"]
        t_faces = np.asarray(ds[faces.dims[0]].values, dtype=float) * 1e3
        return t_faces, np.asarray(faces.values, dtype=float) * 1e3
    if "layer_offset_mm" not in ds.attrs:
        return None
    near = float(ds.attrs["layer_offset_mm"])
    far = near + float(ds.attrs["depth_mm"])
    return t_ms, np.column_stack([np.full(t_ms.size, near), np.full(t_ms.size, far)])


def _trace_panel(ax, runs, probe, traces, p1):
    """One probe's computed traces (every run of ``runs``) and its measured ones."""
    drawn = False
    for k, (label, run) in enumerate(runs):
        if probe not in [str(p) for p in run.probe.values]:
            continue
        t_ms = np.asarray(run["time"].values, dtype=float) * 1e3
        p = (np.asarray(run["pressure"].sel(probe=probe).values, float) - p1) / PA_PER_BAR
        ax.plot(t_ms, p, color=SHOT_COLORS[k % len(SHOT_COLORS)], ls="-" if k == 0 else "--",
                label=f"computed: {label}", gid=f"computed|{label}|{probe}")
        drawn = True
    if not drawn:
        note_absent_probe(ax, runs[0][1], probe)
    for tr in traces:
        if tr.probe == probe:
            ax.plot(tr.t * 1e3, (tr.absolute(p1) - p1) / PA_PER_BAR, **MEASURED,
                    label="measured", gid=f"measured|{probe}")


def _faces_panel(ax, runs):
    """x-t paths of every run's layer faces (mm from the end-wall)."""
    for k, (label, run) in enumerate(runs):
        paths = face_paths(run)
        if paths is None:
            continue
        t_ms, x_mm = paths
        for j in range(x_mm.shape[1]):
            ax.plot(t_ms, x_mm[:, j], color=SHOT_COLORS[k % len(SHOT_COLORS)],
                    ls="-" if k == 0 else "--", label=f"{label}" if j == 0 else None,
                    gid=f"faces|{label}|{j}")
    ax.set_title("layer faces")
    ax.set_ylabel("x (mm from the end-wall)")
    ax.set_xlabel("t (ms)")
    ax.legend(loc="best", fontsize=6)


@styled
def experiment_figure(ds, traces=(), *, note: str = "", others=(), label: str | None = None):
    """Overpressure at every probe of a run, each measured trace over its probe's computed one.

    Parameters
    ----------
    ds : xarray.Dataset
        The computed run (its shot's).
    traces : sequence of shockbed.traces.Trace
        Measured traces (each drawn in the panel of its probe).
    note : str
        Text under the axes.
    others : sequence of (str, xarray.Dataset)
        Other shots' runs (label, run), drawn dashed at the same probes (e.g. the
        same tube at another model level).  The run's own label is its level
        (:func:`run_level`) unless ``label`` is given.
    label : str, optional
        The run's own label in the legends.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per probe of ``ds``, and a last one with the x-t paths of the
        layer faces if a run recorded them or its layer lies off the end-wall.
    """
    runs = [(label or run_level(ds), ds), *others]
    probes = [str(p) for p in ds.probe.values]
    with_faces = any(face_paths(run) is not None for _, run in runs)
    panels = len(probes) + int(with_faces)
    ncols = min(3, panels)
    nrows = int(np.ceil(panels / ncols))
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 1.9 * nrows + 0.6, nrows, ncols)
    p1 = float(ds.attrs["p1"])
    for k, ax in enumerate(axes.flat):
        if k >= panels:
            ax.set_visible(False)
            continue
        if k == len(probes):
            _faces_panel(ax, runs)
            continue
        probe = probes[k]
        x_mm = float(ds["x_probe"].sel(probe=probe)) * 1e3
        _trace_panel(ax, runs, probe, traces, p1)
        ax.set_title(f"{probe} ({x_mm:g} mm)")
        if k % ncols == 0:
            ax.set_ylabel("p - p1 (bar)")
        if k >= panels - ncols:
            ax.set_xlabel("t (ms)")
        if k == 0 or any(tr.probe == probe for tr in traces):
            ax.legend(loc="lower right")
    add_note(fig, note)
    return fig
