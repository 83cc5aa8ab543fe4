"""Digitised points: the loader of ``data/digitised`` and the scorer against a computed curve.

The files' format is documented in ``data/digitised/README.md``; :func:`score_digitised`
uses the tolerance max(digitisation error, 5 % -- the paper's pressure uncertainty).
"""
from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

PRESSURE_UNCERTAINTY = 0.05   # the paper's stated 5 %

_UNITS = {
    "s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "m": 1.0, "mm": 1e-3, "cm": 1e-2,
    "pa": 1.0, "kpa": 1e3, "mpa": 1e6, "bar": 1e5, "atm": 101325.0,
    "pa/s": 1.0, "kpa/s": 1e3, "mpa/s": 1e6, "bar/s": 1e5, "kpa/ms": 1e6, "bar/ms": 1e8,
    "mm2": 1e-6, "1": 1.0, "-": 1.0, "": 1.0,
}


def _scale(units: str) -> float | None:
    return _UNITS.get(str(units).strip().lower().replace(" ", ""))


@dataclass
class DigitisedSet:
    """Points digitised from one curve of one figure panel.

    Attributes
    ----------
    path : Path
        Source file.
    meta : dict
        Header keys (figure, panel, material, depth_mm, x_quantity, x_units, y_quantity,
        y_units, tool, tool_version, digitisation_error, ...).
    x, y : numpy.ndarray
        Points in the file's units.
    x_si, y_si : numpy.ndarray or None
        The same in SI units (None when the units are not recognised).
    error_abs_si : float
        Absolute digitisation error of y in SI units (NaN if not given).
    error_rel : float
        Relative digitisation error of y (0 if not given).
    """

    path: Path
    meta: dict
    x: np.ndarray
    y: np.ndarray
    x_si: np.ndarray | None = None
    y_si: np.ndarray | None = None
    error_abs_si: float = math.nan
    error_rel: float = 0.0


def figure_number(meta: Mapping) -> int | None:
    """The paper figure a set was digitised from (the digits of ``meta["figure"]``)."""
    digits = "".join(ch for ch in str(meta.get("figure", "")) if ch.isdigit())
    return int(digits) if digits else None


def _read_one(path: Path) -> DigitisedSet:
    meta, body = {}, []
    for line in path.read_text(encoding="utf-8").splitlines():
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            key, sep, val = s.lstrip("#").partition(":")
            if sep:
                meta[key.strip()] = val.strip()
        else:
            body.append(s)
    side = path.with_suffix(".json")
    if side.exists():
        meta.update(json.loads(side.read_text(encoding="utf-8")))
    rows = list(csv.reader(body))
    if len(rows) < 2:
        raise ValueError(f"{path}: no data rows")
    data = np.array([[float(v) for v in r[:2]] for r in rows[1:]], dtype=float)
    x, y = data[:, 0], data[:, 1]
    sx, sy = _scale(meta.get("x_units", "")), _scale(meta.get("y_units", ""))
    err_abs, err_rel = math.nan, 0.0
    if "digitisation_error" in meta and sy is not None:
        err_abs = float(meta["digitisation_error"]) * sy
    if "digitisation_error_rel" in meta:
        err_rel = float(meta["digitisation_error_rel"])
    return DigitisedSet(path=path, meta=meta, x=x, y=y,
                        x_si=None if sx is None else x * sx,
                        y_si=None if sy is None else y * sy,
                        error_abs_si=err_abs, error_rel=err_rel)


def load_digitised(folder) -> list[DigitisedSet]:
    """Read every digitised point file (``*.csv``) of a folder.

    Parameters
    ----------
    folder : str or path-like
        E.g. data/digitised. A missing folder or one without CSV files gives ``[]``.

    Returns
    -------
    list of DigitisedSet
        Sorted by file name.
    """
    folder = Path(folder)
    if not folder.is_dir():
        return []
    return [_read_one(p) for p in sorted(folder.glob("*.csv"))]


def score_digitised(
    x_points,
    y_points,
    x_curve,
    y_curve,
    *,
    error_abs: float = 0.0,
    error_rel: float = 0.0,
    uncertainty: float = PRESSURE_UNCERTAINTY,
    pass_fraction: float = 0.9,
) -> dict:
    """Compare digitised points with a computed curve.

    Parameters
    ----------
    x_points, y_points : array_like
        Digitised points (same units as the curve).
    x_curve, y_curve : array_like
        Computed curve, x increasing; interpolated linearly at the points' x. Points
        outside the curve's x range are not compared.
    error_abs : float
        Absolute digitisation error of y.
    error_rel : float
        Relative digitisation error of y.
    uncertainty : float
        The paper's relative measurement uncertainty (5 %).
    pass_fraction : float
        ``passed`` when at least this fraction of the compared points is within tolerance.

    Returns
    -------
    dict
        ``n, n_compared, n_within, fraction_within, max_rel_dev, rms_dev, passed`` and
        per-point arrays ``deviation`` (y_point - y_curve, NaN if not compared),
        ``tolerance`` and ``within``. The tolerance of a point is
        max(error_abs, error_rel |y|, uncertainty |y|).
    """
    xp, yp = np.asarray(x_points, float), np.asarray(y_points, float)
    xc, yc = np.asarray(x_curve, float), np.asarray(y_curve, float)
    order = np.argsort(xc)
    xc, yc = xc[order], yc[order]
    inside = (xp >= xc[0]) & (xp <= xc[-1]) if xc.size else np.zeros(xp.shape, bool)
    dev = np.full(xp.shape, np.nan)
    dev[inside] = yp[inside] - np.interp(xp[inside], xc, yc)
    tol = np.maximum.reduce([np.full(xp.shape, float(error_abs)),
                             error_rel * np.abs(yp), uncertainty * np.abs(yp)])
    within = inside & (np.abs(np.nan_to_num(dev, nan=np.inf)) <= tol)
    n_cmp = int(inside.sum())
    frac = within.sum() / n_cmp if n_cmp else math.nan
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(dev[inside]) / np.abs(yp[inside])
    return {
        "n": int(xp.size), "n_compared": n_cmp, "n_within": int(within.sum()),
        "fraction_within": float(frac),
        "max_rel_dev": float(np.nanmax(rel)) if n_cmp else math.nan,
        "rms_dev": float(np.sqrt(np.nanmean(dev[inside] ** 2))) if n_cmp else math.nan,
        "passed": bool(n_cmp and frac >= pass_fraction),
        "deviation": dev, "tolerance": tol, "within": within,
    }
