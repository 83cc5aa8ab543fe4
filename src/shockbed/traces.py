"""Measured pressure traces: the CSV format of an experiment's trace files, read and written.

One trace per file, UTF-8, in the layout of ``data/digitised/``: a header block
of ``# key: value`` lines (units and provenance), then a CSV table whose first
line names the columns and whose first two columns are time and pressure
(further columns are ignored).

Required header keys
--------------------
``probe``               probe name, one of the experiment's probes
``x_quantity``          ``time``
``x_units``             s, ms or us
``y_quantity``          ``pressure``
``y_units``             Pa, kPa, MPa, bar, mbar or atm
``pressure_reference``  ``absolute``, or ``gauge`` (overpressure above the scene's p1)
``time_zero``           what t = 0 is in the file (text); with ``time_shift`` (in
                        ``x_units``, default 0) added, t = 0 must be the moment the
                        incident shock reaches the layer surface (the computed clock)
``uncertainty`` and/or ``uncertainty_rel``
                        the stated measurement uncertainty: absolute in ``y_units``,
                        or a fraction of the trace's overpressure range (max - min);
                        with both, the larger counts
``source``              where the data come from (laboratory, shot, publication)

Optional: ``time_shift``, ``instrument``, ``recorded_by``, ``date``, ``notes``,
``synthetic`` (``true`` for files made by a program, e.g. the tests).
"""

from __future__ import annotations

import io as _io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from .constants import PA_PER_BAR
from .io import atomic_output

__all__ = ["TIME_UNITS", "PRESSURE_UNITS", "REQUIRED_KEYS", "Trace", "TraceError",
           "read_trace", "write_trace", "trace_dataset"]

TIME_UNITS = {"s": 1.0, "ms": 1.0e-3, "us": 1.0e-6}
PRESSURE_UNITS = {"Pa": 1.0, "kPa": 1.0e3, "MPa": 1.0e6, "bar": PA_PER_BAR, "mbar": 1.0e2,
                  "atm": 101325.0}
REQUIRED_KEYS = ("probe", "x_quantity", "x_units", "y_quantity", "y_units",
                 "pressure_reference", "time_zero", "source")
REFERENCES = ("absolute", "gauge")


class TraceError(ValueError):
    """A trace file that cannot be used; the message names the file and the field."""


@dataclass
class Trace:
    """One measured trace in SI units on the computed clock.

    Attributes
    ----------
    path : str
        The file.
    probe : str
        Probe name.
    t : numpy.ndarray
        Time, s (t = 0: incident shock at the layer surface; ``time_shift`` applied).
    p : numpy.ndarray
        Pressure, Pa, absolute or gauge as ``reference`` says.
    reference : str
        ``absolute`` or ``gauge``.
    uncertainty_abs_Pa, uncertainty_rel : float
        The stated uncertainty (NaN when not given).
    meta : dict
        Every header key as read.
    """

    path: str
    probe: str
    t: np.ndarray
    p: np.ndarray
    reference: str
    uncertainty_abs_Pa: float
    uncertainty_rel: float
    meta: dict = field(default_factory=dict)

    def absolute(self, p1: float) -> np.ndarray:
        """Absolute pressure, Pa (a gauge trace is raised by the ambient ``p1``)."""
        return self.p + p1 if self.reference == "gauge" else self.p

    def uncertainty_Pa(self, p1: float) -> float:
        """The stated uncertainty in Pa: the larger of the absolute and the relative one."""
        over = self.absolute(p1) - p1
        rel = self.uncertainty_rel * float(np.max(over) - np.min(over)) \
            if math.isfinite(self.uncertainty_rel) else math.nan
        vals = [v for v in (self.uncertainty_abs_Pa, rel) if math.isfinite(v)]
        return max(vals)


def _header(lines, path):
    meta, body_start = {}, 0
    for k, line in enumerate(lines):
        text = line.strip()
        if not text:
            continue
        if not text.startswith("#"):
            body_start = k
            break
        key, sep, value = text.lstrip("#").partition(":")
        if sep:
            meta[key.strip()] = value.strip()
    else:
        body_start = len(lines)
    return meta, body_start


def _number(meta, key, path, default=math.nan):
    text = meta.get(key, "")
    if text == "":
        return default
    try:
        value = float(text)
    except ValueError:
        raise TraceError(f"{path}: header field '{key}' = {text!r} is not a number") from None
    if not math.isfinite(value) or (key.startswith("uncertainty") and value <= 0):
        raise TraceError(f"{path}: header field '{key}' = {text!r} must be a finite"
                         f"{' positive' if key.startswith('uncertainty') else ''} number")
    return value


def read_trace(path) -> Trace:
    """Read and check one trace file.

    Parameters
    ----------
    path : path-like
        The CSV file.

    Returns
    -------
    Trace

    Raises
    ------
    TraceError
        One line naming the file and the field: no header, a missing key, an
        unknown unit, no uncertainty, unreadable or non-increasing data.
    """
    path = Path(path)
    if not path.is_file():
        raise TraceError(f"{path}: trace file does not exist")
    lines = path.read_text(encoding="utf-8").splitlines()
    meta, start = _header(lines, path)
    if not meta:
        raise TraceError(f"{path}: no header: a trace file starts with '# key: value' lines "
                         f"({', '.join(REQUIRED_KEYS)}, uncertainty)")
    for key in REQUIRED_KEYS:
        if meta.get(key, "") == "":
            raise TraceError(f"{path}: header field '{key}' is missing")
    if meta["x_units"] not in TIME_UNITS:
        raise TraceError(f"{path}: header field 'x_units' = {meta['x_units']!r} is not a known "
                         f"unit; known: {', '.join(TIME_UNITS)}")
    if meta["y_units"] not in PRESSURE_UNITS:
        raise TraceError(f"{path}: header field 'y_units' = {meta['y_units']!r} is not a known "
                         f"unit; known: {', '.join(PRESSURE_UNITS)}")
    for key, want in (("x_quantity", "time"), ("y_quantity", "pressure")):
        if meta[key] != want:
            raise TraceError(f"{path}: header field '{key}' = {meta[key]!r}; a trace file "
                             f"holds {want} in this column")
    if meta["pressure_reference"] not in REFERENCES:
        raise TraceError(f"{path}: header field 'pressure_reference' = "
                         f"{meta['pressure_reference']!r}; choose one of {', '.join(REFERENCES)}")
    u_abs = _number(meta, "uncertainty", path)
    u_rel = _number(meta, "uncertainty_rel", path)
    if not (math.isfinite(u_abs) or math.isfinite(u_rel)):
        raise TraceError(f"{path}: header field 'uncertainty' (or 'uncertainty_rel') is missing: "
                         "the score is in units of the stated measurement uncertainty")
    shift = _number(meta, "time_shift", path, 0.0)
    body = "\n".join(lines[start:])
    try:
        data = np.loadtxt(_io.StringIO(body), delimiter=",", skiprows=1, ndmin=2,
                          usecols=(0, 1))
    except ValueError as exc:
        raise TraceError(f"{path}: data table: {exc}") from None
    if data.shape[0] < 8:
        raise TraceError(f"{path}: data table: {data.shape[0]} rows; at least 8 are needed")
    if not np.all(np.isfinite(data)):
        raise TraceError(f"{path}: data table: not every value is a finite number")
    xs = TIME_UNITS[meta["x_units"]]
    t = (data[:, 0] + shift) * xs
    if not np.all(np.diff(t) > 0):
        raise TraceError(f"{path}: data table: time must increase from row to row")
    ys = PRESSURE_UNITS[meta["y_units"]]
    return Trace(str(path), meta["probe"], t, data[:, 1] * ys, meta["pressure_reference"],
                 u_abs * ys if math.isfinite(u_abs) else math.nan, u_rel, meta)


def write_trace(path, t, p, meta: dict, x_units: str = "s", y_units: str = "Pa") -> Path:
    """Write a trace file (atomically) in the format :func:`read_trace` reads.

    Parameters
    ----------
    path : path-like
        Target CSV.
    t, p : array_like
        Time and pressure, already in ``x_units`` and ``y_units``.
    meta : dict
        Header keys (``probe``, ``pressure_reference``, ``time_zero``,
        ``uncertainty`` ..., ``source``); the quantities and units are added.
    """
    head = {"x_quantity": "time", "x_units": x_units, "y_quantity": "pressure",
            "y_units": y_units, **meta}
    lines = [f"# {k}: {v}" for k, v in head.items()]
    lines.append("time,pressure")
    lines += [f"{a!r},{b!r}" for a, b in zip(np.asarray(t, float).tolist(),
                                             np.asarray(p, float).tolist())]
    with atomic_output(path) as tmp:
        Path(tmp).write_text("\n".join(lines) + "\n", encoding="utf-8")
    return Path(path)


def trace_dataset(trace: Trace, attrs: dict):
    """A measured trace as a one-probe Dataset of the run schema (absolute Pa, s).

    ``attrs`` supplies what the metric functions read from a run (p1, p2, p5,
    ms), so that :func:`shockbed.metrics.reflection_metrics` and
    :func:`shockbed.metrics.linear_section` treat it like a computed trace.
    """
    p = trace.absolute(float(attrs["p1"]))
    ds = xr.Dataset({"pressure": (("probe", "time"), p[None, :])},
                    coords={"probe": [trace.probe], "time": trace.t})
    ds.attrs.update({k: attrs[k] for k in ("p1", "p2", "p5", "ms") if k in attrs})
    ds.attrs["source"] = trace.path
    return ds
