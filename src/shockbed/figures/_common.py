"""Data access shared by the figure modules: runs, traces, metric rows, digitised overlays.

Everything here reads the shared Dataset schema (absolute pressures in Pa, times in s)
and converts to what the figures plot: overpressure p - p1 in bar and time in ms.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
from matplotlib.lines import Line2D

from ..constants import PA_PER_BAR
from .style import BEYOND_PAPER, MEASURED_LABEL, MEASURED_STYLE, PAPER_MODEL

MATERIAL_IDS = ("N1", "N2", "N3", "N4", "N5")
DEPTH_TOL_MM = 0.5  # layer depths are quoted to +-1 mm; 0.5 keeps neighbours apart


def gid(*parts) -> str:
    """Artist id used to find a drawn series again (tests, post-processing)."""
    return "|".join(_fmt(p) for p in parts)


def _fmt(p) -> str:
    if isinstance(p, (float, np.floating)) and float(p).is_integer():
        return str(int(p))
    return str(p)


def get_run(runs_ds: dict, material: str, depth_mm: float, tol_mm: float = DEPTH_TOL_MM):
    """The Dataset of ``runs_ds`` keyed ``(material, depth_mm)``, the depth matched within
    ``tol_mm``."""
    best, best_err = None, None
    for key, ds in runs_ds.items():
        m, d = key
        err = abs(float(d) - float(depth_mm))
        if str(m) == str(material) and err <= tol_mm and (best_err is None or err < best_err):
            best, best_err = ds, err
    if best is None:
        avail = ", ".join(f"{m}/{_fmt(float(d))} mm" for m, d in sorted(runs_ds, key=str))
        raise KeyError(f"no run for {material} at L = {depth_mm} mm; available: {avail or 'none'}")
    return best


def find_run(runs_ds, material: str, depth_mm: float, tol_mm: float = DEPTH_TOL_MM):
    """Like :func:`get_run`, but None when ``runs_ds`` is None or holds no such run."""
    try:
        return get_run(runs_ds, material, depth_mm, tol_mm) if runs_ds else None
    except KeyError:
        return None


def skeleton_speed(source) -> float:
    """The assumed dry-skeleton wave speed (m/s) of a deformable run or metrics row.

    Read from the run file's attribute (a Dataset) or the metrics column (a row) named
    ``skeleton_wave_speed_m_s``, never assumed: a deformable curve's label names the
    stiffness its run was made with.
    """
    meta = source.attrs if hasattr(source, "data_vars") else source
    value = meta.get("skeleton_wave_speed_m_s")
    if value is None or not np.isfinite(float(value)):
        raise ValueError(f"deformable run {meta.get('material')}/{meta.get('depth_mm')} mm "
                         "lacks skeleton_wave_speed_m_s: not a run of "
                         "model.skeleton=deformable")
    return float(value)


def deformable_label(what: str, speed_m_s: float, sep: str = " ") -> str:
    """Label of a deformable-skeleton curve: beyond the paper, with its assumed stiffness."""
    return f"{BEYOND_PAPER}: deformable {what},{sep}$c_s$ = {speed_m_s:g} m/s (assumed)"


def rigid_label(what: str, beside_deformable: bool) -> str:
    """Label of the rigid model's curve; it names the paper's model beside a deformable one."""
    return f"computed, {PAPER_MODEL}: {what}" if beside_deformable else f"computed: {what}"


def depths_of(runs_ds: dict, material: str) -> list[float]:
    """Sorted layer depths (mm) available for ``material``."""
    return sorted({float(d) for m, d in runs_ds if str(m) == str(material)})


def has_probe(ds, probe: str) -> bool:
    """Whether the run holds ``probe`` (a probe not covered by the layer is left out)."""
    return "probe" in ds.coords and probe in [str(p) for p in ds["probe"].values]


def absent_probe_text(ds, probe: str) -> str:
    """Why a run has no trace of ``probe``: the layer does not cover it, or the scene dropped it."""
    if probe in str(ds.attrs.get("probes_not_covered", "")).split():
        return f"{probe}: not recorded (the layer does not cover it)"
    return f"{probe}: not in this run (dropped from the scene, probes.{probe}_mm = none)"


def note_absent_probe(ax, ds, probe: str, y: float = 0.5) -> None:
    """Write :func:`absent_probe_text` in a panel that would show ``probe``'s trace."""
    ax.text(0.5, y, absent_probe_text(ds, probe), transform=ax.transAxes, ha="center",
            va="center", fontsize=6.5, color="0.35", wrap=True, gid=f"absent|{probe}")


def time_ms(ds) -> np.ndarray:
    """The run's sample times in ms."""
    return np.asarray(ds["time"].values, dtype=float) * 1e3


def overpressure_bar(ds, probe: str) -> tuple[np.ndarray, np.ndarray]:
    """(t in ms, p - p1 in bar) of one probe trace; p1 is ``ds.attrs["p1"]``."""
    if not has_probe(ds, probe):
        have = [str(p) for p in ds["probe"].values] if "probe" in ds.coords else []
        raise KeyError(f"probe {probe!r} not in run {ds.attrs.get('material')}/"
                       f"{ds.attrs.get('depth_mm')} mm (has {have})")
    p = np.asarray(ds["pressure"].sel(probe=probe).values, dtype=float)
    return time_ms(ds), (p - float(ds.attrs["p1"])) / PA_PER_BAR


def probe_x_mm(ds, probe: str) -> float:
    """Distance of ``probe`` from the end-wall (mm)."""
    return float(ds["x_probe"].sel(probe=probe).values) * 1e3


def metrics_row(metrics_table, material: str, depth_mm: float, tol_mm: float = DEPTH_TOL_MM):
    """The row of a metrics table (a pandas Series) nearest to ``(material, depth_mm)``, or
    None."""
    if metrics_table is None or len(metrics_table) == 0:
        return None
    sel = metrics_table[metrics_table["material"].astype(str) == str(material)]
    if len(sel) == 0:
        return None
    err = (sel["depth_mm"].astype(float) - float(depth_mm)).abs()
    if err.min() > tol_mm:
        return None
    return sel.loc[err.idxmin()]


def linear_found(row) -> bool:
    """True when a metrics row holds a usable linear section."""
    if row is None:
        return False
    flag = row.get("linear_found", True)
    if isinstance(flag, str):
        flag = flag.strip().lower() in ("true", "1", "yes")
    vals = [row.get(k, np.nan) for k in ("origin_s", "duration_s", "slope_Pa_s")]
    return bool(flag) and all(np.isfinite(float(v)) for v in vals)


def tangent_line(row, t_ms: np.ndarray, dp_bar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """End points (ms, bar) of the tangent of a linear section over its duration.

    The line starts at the trace value at ``origin_s`` (interpolated) and rises with
    ``slope_Pa_s`` for ``duration_s``.
    """
    t0, dur, slope = (float(row[k]) for k in ("origin_s", "duration_s", "slope_Pa_s"))
    p0 = float(np.interp(t0 * 1e3, t_ms, dp_bar))
    ts = np.array([t0, t0 + dur])
    return ts * 1e3, p0 + slope * (ts - t0) / PA_PER_BAR


def text_fact(label: str) -> Line2D:
    """Legend entry without a mark: a statement quoted from the paper's text."""
    return Line2D([], [], linestyle="none", marker=None, label=label)


# ---------------------------------------------------------------- digitised data
def _figure_number(value) -> int | None:
    m = re.search(r"\d+", str(value))
    return int(m.group()) if m else None


def _norm(value) -> str:
    return str(value).strip().strip("()").lower().replace("²", "2").replace(" ", "")


def _meta(df) -> dict:
    meta = dict(getattr(df, "attrs", {}) or {})
    extra = getattr(df, "metadata", None)  # tolerate a .metadata dict as well
    if isinstance(extra, dict):
        meta = {**extra, **meta}
    return meta


class DigitisedOverlay:
    """Overlay digitised measurements, as black markers, on the matching panels.

    Each frame has columns ``x`` and ``y`` in the units of the panel's axes (e.g. ms and
    bar overpressure; mm and bar/ms) and metadata in ``DataFrame.attrs``: ``figure``,
    ``panel``, ``material``, ``depth_mm``, optionally ``probe`` and ``x_unit``/``y_unit``.
    A frame is drawn on a panel when every metadata key the panel describes agrees;
    keys the frame does not carry are not checked unless the panel requires them.
    Frames matching no panel are reported with a warning rather than dropped silently.
    """

    def __init__(self, digitised, figure: int):
        self.figure = figure
        self.frames = list(digitised or [])
        for df in self.frames:
            missing = {"x", "y"} - set(df.columns)
            if missing:
                raise ValueError(f"digitised frame lacks columns {sorted(missing)}: {_meta(df)}")
        self.used = [False] * len(self.frames)
        self._labelled: set[int] = set()  # axes already holding the legend entry

    def draw(self, ax, keys: dict, require=(), units: tuple[str, str] | None = None) -> int:
        """Draw the frames matching ``keys`` on ``ax``; return how many were drawn."""
        n = 0
        for i, df in enumerate(self.frames):
            meta = _meta(df)
            if not self._matches(meta, keys, require):
                continue
            _check_units(meta, units)
            label = "_nolegend_" if id(ax) in self._labelled else MEASURED_LABEL
            self._labelled.add(id(ax))
            ax.plot(df["x"].to_numpy(float), df["y"].to_numpy(float), label=label,
                    gid=gid("measured", *keys.values()), **MEASURED_STYLE)
            self.used[i] = True
            n += 1
        return n

    def _matches(self, meta: dict, keys: dict, require) -> bool:
        if "figure" in meta and _figure_number(meta["figure"]) != self.figure:
            return False
        if any(k not in meta for k in require):
            return False
        for k, v in keys.items():
            if k not in meta or v is None:
                continue
            if k == "depth_mm":
                if abs(float(meta[k]) - float(v)) > 1.0:
                    return False
            elif _norm(meta[k]) != _norm(v):
                return False
        return True

    def warn_unused(self) -> None:
        """Warn about the frames that matched no panel (never dropped silently)."""
        left = [_meta(df) for df, u in zip(self.frames, self.used) if not u]
        if left:
            warnings.warn(f"figure {self.figure}: {len(left)} digitised frame(s) matched no "
                          f"panel and were not drawn: {left}", stacklevel=3)


def _check_units(meta: dict, units) -> None:
    if units is None:
        return
    for key, want in zip(("x_unit", "y_unit"), units):
        if key in meta and want and _norm(meta[key]) != _norm(want):
            raise ValueError(f"digitised frame {meta} has {key}={meta[key]!r}; "
                             f"this panel plots {want!r}")
