"""Table 1 of the paper: the five granular materials and what follows from them.

The table is read from ``data/table1.csv`` at the repository root (the package
is installed editable from the repository), or from the directory named by the
environment variable ``SHOCKBED_DATA_DIR``. The values are kept as printed;
porosity and permeability are also recomputed from their defining formulas so
that the printed numbers can be checked (claim T1), and the particle response
time of section 4.3 is available as :meth:`Material.tau_p` (claim T2).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "Material",
    "carman_kozeny_f",
    "data_path",
    "load_materials",
    "materials_from",
    "custom_material",
    "get_material",
    "table_rows",
    "MATERIALS",
    "GrainModulus",
    "HERTZ_REFERENCE",
    "grain_moduli",
    "hertz_wave_speed_ratio",
]

_CSV_NAME = "table1.csv"
_COLUMNS = (
    "id",
    "material",
    "d_mm",
    "rho_p_g_cm3",
    "rho_c_g_cm3",
    "eps_printed",
    "f_mm2_printed",
    "solid_cp_J_kgK",
    "solid_cp_source",
)


def carman_kozeny_f(d, eps):
    """Permeability of a bed of monodisperse spheres, Carman-Kozeny [1].

    Parameters
    ----------
    d : float or array_like
        Particle diameter (any length unit).
    eps : float or array_like
        Porosity, ``0 < eps < 1``.

    Returns
    -------
    float or array_like
        ``d**2 / 180 * eps**3 / (1 - eps)**2`` in the unit of `d`, squared.
    """
    return d * d / 180.0 * eps**3 / (1.0 - eps) ** 2


@dataclass(frozen=True)
class Material:
    """One row of Table 1 (printed values) plus an assumed solid heat capacity.

    Attributes
    ----------
    id : str
        Code number, ``"N1"`` .. ``"N5"``.
    name : str
        Material as printed (PVC, Al2O3, Fe, Potash).
    d_mm : float
        Mean particle diameter, mm.
    rho_p : float
        Particle density, kg/m3.
    rho_c : float
        Bulk density of the layer, kg/m3.
    eps_printed : float
        Porosity as printed.
    f_printed_mm2 : float
        Permeability as printed, mm2.
    solid_cp : float
        Solid specific heat, J/(kg K). Not in the paper: an assumption.
    solid_cp_source : str
        Where `solid_cp` comes from.
    """

    id: str
    name: str
    d_mm: float
    rho_p: float
    rho_c: float
    eps_printed: float
    f_printed_mm2: float
    solid_cp: float
    solid_cp_source: str = ""

    @property
    def d(self) -> float:
        """Particle diameter, m."""
        return self.d_mm * 1.0e-3

    @property
    def eps(self) -> float:
        """Porosity used in the drag law: the printed value."""
        return self.eps_printed

    @property
    def eps_recomputed(self) -> float:
        """Porosity ``1 - rho_c / rho_p`` from the printed densities."""
        return 1.0 - self.rho_c / self.rho_p

    @property
    def f_recomputed_mm2(self) -> float:
        """Carman-Kozeny permeability [1] from printed d and eps, mm2."""
        return carman_kozeny_f(self.d_mm, self.eps_printed)

    @property
    def f_m2(self) -> float:
        """Printed permeability in m2."""
        return self.f_printed_mm2 * 1.0e-6

    def tau_p(self, mu: float = 1.71e-5) -> float:
        """Particle response time ``rho_p d**2 / (18 mu)`` of section 4.3, s.

        Parameters
        ----------
        mu : float, optional
            Gas viscosity, Pa s. The default (value of [13] at 273 K)
            reproduces the 50 s, 26 s and 8.5 s quoted in the text.
        """
        if not mu > 0.0:
            raise ValueError(f"mu (gas viscosity, Pa s) must be > 0, got {mu!r}")
        return self.rho_p * self.d**2 / (18.0 * mu)


def data_path(name: str = _CSV_NAME) -> Path:
    """Path of the Table 1 CSV file (or of another data file ``name``).

    ``$SHOCKBED_DATA_DIR/<name>`` if the variable is set, otherwise
    ``<repository>/data/<name>``.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    """
    env = os.environ.get("SHOCKBED_DATA_DIR")
    if env:
        path = Path(env) / name
        where = f"SHOCKBED_DATA_DIR={env!r}"
    else:
        path = Path(__file__).resolve().parents[2] / "data" / name
        where = "the repository data/ directory (install shockbed editable: pip install -e <repo>)"
    if not path.is_file():
        raise FileNotFoundError(
            f"data file {name} not found at {path} (looked in {where}); "
            f"set SHOCKBED_DATA_DIR to the directory holding {name}"
        )
    return path


def load_materials(path: str | os.PathLike | None = None) -> dict[str, Material]:
    """Read Table 1 from CSV.

    Parameters
    ----------
    path : path-like, optional
        CSV file; default :func:`data_path`.

    Returns
    -------
    dict of str to Material
        Keyed by id, in file order.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If a column is missing or a value cannot be parsed.

    Notes
    -----
    A file of one's own materials uses the same columns; ``eps_printed`` may be
    left empty (then eq. [1]: eps = 1 - rho_c / rho_p), and so may
    ``f_mm2_printed`` (then Carman-Kozeny [1] from d and eps) and
    ``solid_cp_source``.
    """
    path = Path(path) if path is not None else data_path()
    if not path.is_file():
        raise ValueError(f"materials file {path} does not exist")
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in _COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: missing column(s) {missing}; expected {list(_COLUMNS)}")
        out: dict[str, Material] = {}
        for line, row in enumerate(reader, start=2):
            try:
                # g/cm3 -> kg/m3
                rho_p = float(row["rho_p_g_cm3"]) * 1000.0
                rho_c = float(row["rho_c_g_cm3"]) * 1000.0
                d_mm = float(row["d_mm"])
                eps_text = (row["eps_printed"] or "").strip()
                eps = float(eps_text) if eps_text else 1.0 - rho_c / rho_p    # eq. [1]
                f_text = (row["f_mm2_printed"] or "").strip()
                mat = Material(
                    id=row["id"].strip(),
                    name=row["material"].strip(),
                    d_mm=d_mm,
                    rho_p=rho_p,
                    rho_c=rho_c,
                    eps_printed=eps,
                    f_printed_mm2=float(f_text) if f_text else carman_kozeny_f(d_mm, eps),
                    solid_cp=float(row["solid_cp_J_kgK"]),
                    solid_cp_source=(row["solid_cp_source"] or "").strip(),
                )
            except (TypeError, ValueError, ZeroDivisionError) as exc:
                raise ValueError(f"{path}, line {line}: cannot parse row {row}: {exc}") from exc
            if not (mat.d_mm > 0 and mat.rho_p > 0 and 0 < mat.eps < 1 and mat.solid_cp > 0):
                raise ValueError(f"{path}, line {line}: material {mat.id!r} needs d_mm > 0, "
                                 f"rho_p_g_cm3 > 0, 0 < eps < 1 and solid_cp_J_kgK > 0")
            out[mat.id] = mat
    return out


_cache: dict[str, Material] | None = None


def _materials() -> dict[str, Material]:
    global _cache
    if _cache is None:
        _cache = load_materials()
    return _cache


def __getattr__(name: str):
    # MATERIALS is loaded on first use, so importing the module never needs the file.
    if name == "MATERIALS":
        return _materials()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


_files: dict = {}


def materials_from(path: str | os.PathLike | None = None) -> dict[str, Material]:
    """The materials of a CSV in Table 1's format (None: Table 1), read once per file version."""
    if path is None:
        return _materials()
    p = Path(path).resolve()
    key = (str(p), p.stat().st_mtime_ns if p.is_file() else None)
    if key not in _files:
        _files[key] = load_materials(p)
    return _files[key]


def custom_material(d_mm: float, rho_p: float, solid_cp: float, eps: float | None = None,
                    rho_c: float | None = None) -> Material:
    """A layer described by its own numbers (``layer.material = custom``).

    Parameters
    ----------
    d_mm : float
        Particle diameter, mm.
    rho_p : float
        Particle density, kg/m3.
    solid_cp : float
        Solid specific heat, J/(kg K).
    eps, rho_c : float, optional
        Porosity, or the bulk density (kg/m3) that gives it by eq. [1]
        (eps = 1 - rho_c / rho_p); exactly one of them.
    """
    if (eps is None) == (rho_c is None):
        raise ValueError("a custom layer needs exactly one of layer.eps and layer.rho_c_g_cm3")
    if eps is None:
        eps = 1.0 - rho_c / rho_p
    else:
        rho_c = rho_p * (1.0 - eps)
    return Material("custom", "custom", float(d_mm), float(rho_p), float(rho_c), float(eps),
                    carman_kozeny_f(float(d_mm), float(eps)), float(solid_cp), "set by the user")


def get_material(material_id: str, path: str | os.PathLike | None = None) -> Material:
    """Material by code number, from Table 1 or from a file in its format.

    Parameters
    ----------
    material_id : str
        ``"N1"`` .. ``"N5"`` (or an id of ``path``).
    path : path-like, optional
        Materials CSV in Table 1's format (default: Table 1).

    Raises
    ------
    ValueError
        If the id is unknown; the message lists the valid ids.
    """
    mats = materials_from(path)
    try:
        return mats[material_id]
    except (KeyError, TypeError):
        where = f" in {path}" if path is not None else ""
        raise ValueError(
            f"unknown material {material_id!r}{where}; valid ids: {', '.join(mats)}"
        ) from None


def table_rows() -> list[dict]:
    """Table 1 with recomputed checks, one dict per material (for printing).

    Returns
    -------
    list of dict
        Keys: id, material, d_mm, rho_p_kg_m3, rho_c_kg_m3, eps_printed,
        eps_recomputed, f_printed_mm2, f_recomputed_mm2, f_rel_dev (recomputed
        / printed - 1), tau_p_s, solid_cp_J_kgK (assumed).
    """
    rows = []
    for m in _materials().values():
        rows.append(
            {
                "id": m.id,
                "material": m.name,
                "d_mm": m.d_mm,
                "rho_p_kg_m3": m.rho_p,
                "rho_c_kg_m3": m.rho_c,
                "eps_printed": m.eps_printed,
                "eps_recomputed": m.eps_recomputed,
                "f_printed_mm2": m.f_printed_mm2,
                "f_recomputed_mm2": m.f_recomputed_mm2,
                "f_rel_dev": m.f_recomputed_mm2 / m.f_printed_mm2 - 1.0,
                "tau_p_s": m.tau_p(),
                "solid_cp_J_kgK": m.solid_cp,
            }
        )
    return rows


# ------------------------------------------------------------------ grain moduli
_MODULI_NAME = "grain_moduli.csv"

#: the material whose skeleton wave speed is the scene's ``model.skeleton_wave_speed``
#: under ``model.skeleton_wave_speed_scaling = 'hertz'`` (porous alumina, the paper's N2)
HERTZ_REFERENCE = "N2"


@dataclass(frozen=True)
class GrainModulus:
    """Young's modulus and Poisson ratio of one material's grains (ASSUMED: not in the paper).

    Attributes
    ----------
    id : str
        Table 1 code.
    E : float
        Young's modulus of the grain, Pa, corrected for the grain's own porosity where
        the data file says so.
    poisson : float
        Poisson ratio of the grain.
    source : str
        Where the values come from (data/grain_moduli.csv).
    """

    id: str
    E: float
    poisson: float
    source: str

    @property
    def contact_modulus(self) -> float:
        """E / (1 - nu^2), Pa: the modulus of Hertz's contact of two equal spheres."""
        return self.E / (1.0 - self.poisson ** 2)


def grain_moduli(path: str | os.PathLike | None = None) -> dict[str, GrainModulus]:
    """The grain moduli of ``data/grain_moduli.csv`` (or ``path``), by Table 1 code."""
    path = Path(path) if path is not None else data_path(_MODULI_NAME)
    with open(path, newline="") as fh:
        return {r["id"]: GrainModulus(r["id"], float(r["E_GPa"]) * 1e9, float(r["poisson"]),
                                      r["source"]) for r in csv.DictReader(fh)}


def hertz_wave_speed_ratio(material_id: str, rho_p: float | None = None,
                           reference: str = HERTZ_REFERENCE) -> float:
    """Skeleton wave speed of ``material_id`` over the reference material's, Hertz-Mindlin.

    Walton's and Digby's effective medium of Hertz-Mindlin contacts (Mavko, Mukerji &
    Dvorkin 2009, The Rock Physics Handbook, 2nd ed., Cambridge Univ. Press, sec. 5.4)
    gives the dry pack's bulk modulus
    K = [n^2 (1 - eps)^2 G^2 p / (18 pi^2 (1 - nu)^2)]^(1/3), G = E / (2 (1 + nu)), so
    K ~ (E / (1 - nu^2))^(2/3) p^(1/3); with the bed's density (1 - eps) rho_p, the wave
    speed sqrt(K / rho) ~ (E / (1 - nu^2))^(1/3) rho_p^(-1/2) at the same stress p,
    packing 1 - eps and coordination number n. Hence
    c_m / c_ref = (E*_m / E*_ref)^(1/3) (rho_ref / rho_m)^(1/2), E* = E / (1 - nu^2).

    Parameters
    ----------
    material_id : str
        Table 1 code with a row in data/grain_moduli.csv.
    rho_p : float, optional
        The material's particle density, kg/m3 (default: Table 1's).
    reference : str
        The reference material (default :data:`HERTZ_REFERENCE`), at its Table 1 density.

    Raises
    ------
    ValueError
        If a material has no grain modulus.
    """
    moduli = grain_moduli()
    for m in (material_id, reference):
        if m not in moduli:
            raise ValueError(f"model.skeleton_wave_speed_scaling = 'hertz' needs the grain "
                             f"modulus of layer.material {m!r}: data/grain_moduli.csv has "
                             f"{sorted(moduli)}")
    table = {m: get_material(m) for m in (material_id, reference)}
    rho_m = float(rho_p) if rho_p is not None else table[material_id].rho_p
    ratio = moduli[material_id].contact_modulus / moduli[reference].contact_modulus
    return ratio ** (1.0 / 3.0) * math.sqrt(table[reference].rho_p / rho_m)
