"""One immutable description of a run, validated when it is built.

A :class:`Scene` holds everything a simulation depends on: the layer (a
Table 1 material, optionally with its diameter or porosity overridden), the
incident shock and ambient state, the probe positions, the model options and
the numerics.  Every field is checked in ``__post_init__``: a bad value raises
``ValueError`` naming the field and what is allowed.  Scenes are built from
nested dicts (the workflow's config) or changed with dotted keys
(``scene.with_overrides({"model.drag": "none"})``, the CLI's ``--set``).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field, fields

from .materials import MATERIALS, get_material
from .numerics.fluxes import FLUX_CODES
from .numerics.porosity_jump import INTERFACE_CODES
from .numerics.reconstruction import LIMITER_CODES
from .numerics.sources import DRAG_CODES, ENERGY_CODES, HEAT_CODES, NUSSELT_CODES, SOURCE_CODES
from .numerics.stepper import TIME_CODES

MAX_DEPTH_MM = 140.0   # the test section is 0.14 m long
# Stable Courant numbers: Godunov and MUSCL-Hancock up to 1; MUSCL with SSP-RK2
# is TVD only up to 1/2 (forward-Euler TVD limit of limited slopes, SSP coefficient 1).
CFL_LIMITS = {("hancock", 1): 1.0, ("hancock", 2): 1.0, ("ssprk2", 1): 1.0, ("ssprk2", 2): 0.5}


def _check_choice(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} = {value!r} is not valid; choose one of {sorted(choices)}")


def _check_range(name, value, lo, hi, lo_open=False, hi_open=False, unit=""):
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
    if not ok:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        raise ValueError(f"{name} = {value!r} is out of range; allowed {left}{lo}, {hi}{right} {unit}".rstrip())


@dataclass(frozen=True)
class Layer:
    """The granular layer: a Table 1 material on the end-wall.

    ``d_mm``, ``eps`` and ``solid_cp`` default (None) to the material's values;
    set them to build synthetic layers (permeability sweeps, uncertainty).
    """

    material: str = "N2"
    depth_mm: float = 84.0
    d_mm: float | None = None
    eps: float | None = None
    solid_cp: float | None = None

    def __post_init__(self):
        _check_choice("layer.material", self.material, MATERIALS.keys())
        _check_range("layer.depth_mm", self.depth_mm, 0.0, MAX_DEPTH_MM, lo_open=True, unit="mm")
        if self.d_mm is not None:
            _check_range("layer.d_mm", self.d_mm, 0.0, 20.0, lo_open=True, unit="mm")
        if self.eps is not None:
            _check_range("layer.eps", self.eps, 0.0, 1.0, lo_open=True, hi_open=True)
        if self.solid_cp is not None:
            _check_range("layer.solid_cp", self.solid_cp, 0.0, 1e5, lo_open=True, unit="J/(kg K)")

    @property
    def props(self):
        """Resolved layer properties: material with any overrides applied."""
        m = get_material(self.material)
        return m, (self.d_mm if self.d_mm is not None else m.d_mm), \
            (self.eps if self.eps is not None else m.eps), \
            (self.solid_cp if self.solid_cp is not None else m.solid_cp)


@dataclass(frozen=True)
class Ambient:
    """Ambient state of the channel gas. ASSUMPTION: the paper gives neither value."""

    p1: float = 1.0e5
    T1: float = 293.0

    def __post_init__(self):
        _check_range("ambient.p1", self.p1, 1.0e3, 1.0e7, unit="Pa")
        _check_range("ambient.T1", self.T1, 150.0, 1000.0, unit="K")


@dataclass(frozen=True)
class Probes:
    """Transducer positions in mm from the end-wall.

    ASSUMPTION: only T3 (18 mm above T4) is given by the paper; G, T1, T2 are
    assumed (physics.md section 1).  G must lie above the layer; T1-T3 are
    side-wall transducers inside the layer and are recorded only at depths
    that cover them (the dataset lists the ones left out); T4 is on the
    end-wall.
    """

    G_mm: float = 160.0
    T1_mm: float = 98.0
    T2_mm: float = 58.0
    T3_mm: float = 18.0
    T4_mm: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            _check_range(f"probes.{f.name}", getattr(self, f.name), 0.0, 2000.0, unit="mm")

    def positions(self):
        """All probes as {name: mm}."""
        return {f.name[:-3]: getattr(self, f.name) for f in fields(self)}


EQUATIONS = ("euler", "filtration")

#: ``model.skeleton``: the paper's rigid layer, or grains that move (beyond the paper)
SKELETONS = ("rigid", "deformable")

DEFAULT_SKELETON_WAVE_SPEED = 200.0
"""Default dry-skeleton wave speed in m/s (``model.skeleton_wave_speed``).

An ASSUMPTION, not in the paper: P-wave speeds of loose dry sand and glass
beads at 0.01-0.1 MPa (Bachrach, Dvorkin & Nur 1998, Geophysics 63(4); 2000,
Geophysics 65(2); Zimmer et al. 2007, Geophysics 72(1)) are 40 to a few
hundred m/s; uncertain by a factor of about 2 (100-400 m/s).
:mod:`shockbed.numerics.skeleton` holds the stress law it sets."""

#: allowed ``model.skeleton_wave_speed`` (m/s); the top stands for the rigid limit
SKELETON_WAVE_SPEED_RANGE = (1.0, 1.0e6)


@dataclass(frozen=True)
class Model:
    """Physical model options (defaults: the paper's model, consistent energy).

    ``equations`` selects the level of the model hierarchy: ``euler`` (the
    paper's gas dynamics in the pores and the column, with the drag and heat
    options below) or ``filtration`` (:mod:`shockbed.models.filtration`: the
    Darcy-Forchheimer pressure equation in the layer, implicit in time,
    coupled at the surface to the gas column through the wave relation of the
    incident state).  ``heat_exchange``: ``colburn`` (the paper's [8]-[12]),
    ``none`` (adiabatic gas), ``isothermal`` (instant equilibrium with the
    solid, energy conserved).  ``nusselt_floor`` (``none``, ``2``, ``wakao``)
    puts a floor under the Colburn coefficient, which vanishes in stagnant
    gas; it applies to ``colburn`` only.

    ``skeleton``: ``rigid`` (the paper's assumptions 9-10) or ``deformable``
    (:mod:`shockbed.models.deformable`, beyond the paper: the grains move and
    carry an intergranular stress when compressed, whose small-strain wave
    speed is ``skeleton_wave_speed`` in m/s; Euler equations and the
    consistent energy source only).  :attr:`level` names the model level the
    options select.
    """

    drag: str = "ergun"
    heat_exchange: str = "colburn"
    energy_source: str = "consistent"
    ergun_A: float = 180.0
    ergun_B: float = 1.8
    nusselt_floor: str = "none"
    equations: str = "euler"
    skeleton: str = "rigid"
    skeleton_wave_speed: float = DEFAULT_SKELETON_WAVE_SPEED

    def __post_init__(self):
        _check_choice("model.drag", self.drag, DRAG_CODES)
        _check_choice("model.heat_exchange", self.heat_exchange, HEAT_CODES)
        _check_choice("model.energy_source", self.energy_source, ENERGY_CODES)
        _check_range("model.ergun_A", self.ergun_A, 0.0, 1e4)
        _check_range("model.ergun_B", self.ergun_B, 0.0, 100.0)
        _check_choice("model.nusselt_floor", self.nusselt_floor, NUSSELT_CODES)
        _check_choice("model.equations", self.equations, EQUATIONS)
        _check_choice("model.skeleton", self.skeleton, SKELETONS)
        _check_range("model.skeleton_wave_speed", self.skeleton_wave_speed,
                     *SKELETON_WAVE_SPEED_RANGE, unit="m/s")
        if self.skeleton == "deformable":
            if self.equations != "euler":
                raise ValueError(f"model.equations = {self.equations!r}: model.skeleton = "
                                 f"'deformable' implements 'euler' only")
        if self.nusselt_floor != "none" and self.heat_exchange != "colburn":
            raise ValueError(f"model.nusselt_floor = {self.nusselt_floor!r} applies to "
                             f"model.heat_exchange = 'colburn' only (got "
                             f"{self.heat_exchange!r}); set model.nusselt_floor = 'none'")
        if self.equations == "filtration":
            if self.drag == "none":
                raise ValueError("model.equations = 'filtration' needs a drag law: "
                                 "model.drag must be 'ergun' or 'darcy'")
            if self.energy_source != "consistent" or self.nusselt_floor != "none":
                raise ValueError("model.equations = 'filtration' has no energy equation: "
                                 "model.energy_source must be 'consistent' and "
                                 "model.nusselt_floor 'none'")

    @property
    def level(self) -> str:
        """Name of the model level these options select (``euler``, ``filtration``, ``deformable``)."""
        return "deformable" if self.skeleton == "deformable" else self.equations


@dataclass(frozen=True)
class Numerics:
    """Discretisation options."""

    cells_per_mm: float = 4.0
    cfl: float = 0.8
    flux: str = "hllc"
    order: int = 2
    limiter: str = "vanleer"
    interface: str = "wellbalanced"
    sources: str = "exact"
    time_integration: str = "hancock"
    allow_unstable_cfl: bool = False   # only for stability studies that probe the limit
    filtration_dt_us: float = 5.0      # time step of the implicit filtration level

    def __post_init__(self):
        _check_range("numerics.cells_per_mm", self.cells_per_mm, 0.05, 100.0)
        _check_choice("numerics.flux", self.flux, FLUX_CODES)
        _check_choice("numerics.order", self.order, (1, 2))
        _check_choice("numerics.limiter", self.limiter, LIMITER_CODES)
        _check_choice("numerics.interface", self.interface, INTERFACE_CODES)
        _check_choice("numerics.sources", self.sources, SOURCE_CODES)
        _check_choice("numerics.allow_unstable_cfl", self.allow_unstable_cfl, (True, False))
        _check_choice("numerics.time_integration", self.time_integration, TIME_CODES)
        limit = CFL_LIMITS[(self.time_integration, self.order)]
        if self.cfl > limit and not self.allow_unstable_cfl:
            raise ValueError(f"numerics.cfl = {self.cfl!r} is above the stable limit of "
                             f"{self.time_integration} at order {self.order}: allowed (0, {limit}]")
        _check_range("numerics.cfl", self.cfl, 0.0, 10.0, lo_open=True)
        _check_range("numerics.filtration_dt_us", self.filtration_dt_us, 0.01, 1000.0, unit="us")


#: the options the deformable skeleton implements: (section, field, the one value allowed)
DEFORMABLE_ONLY = (("model", "energy_source", "consistent"), ("numerics", "sources", "exact"),
                   ("numerics", "time_integration", "hancock"),
                   ("numerics", "interface", "wellbalanced"))


def check_deformable(model: Model, numerics: Numerics):
    """Refuse, in one line, an option the deformable skeleton does not implement.

    Raises
    ------
    ValueError
        Naming the field, its value and the one value allowed.
    """
    for section, name, only in DEFORMABLE_ONLY:
        value = getattr(model if section == "model" else numerics, name)
        if value != only:
            raise ValueError(f"{section}.{name} = {value!r}: model.skeleton = 'deformable' "
                             f"implements {only!r} only")


@dataclass(frozen=True)
class Output:
    """What is recorded: probe traces on a uniform time grid, optionally the field."""

    t_end_ms: float = 6.0
    sample_us: float = 2.0
    field: bool = False
    field_dt_us: float = 10.0
    field_dx_mm: float = 1.0
    field_x_max_mm: float = 300.0

    def __post_init__(self):
        _check_range("output.t_end_ms", self.t_end_ms, 0.0, 100.0, lo_open=True, unit="ms")
        _check_range("output.sample_us", self.sample_us, 0.01, 1000.0, unit="us")
        _check_choice("output.field", self.field, (True, False))
        _check_range("output.field_dt_us", self.field_dt_us, 0.1, 10000.0, unit="us")
        _check_range("output.field_dx_mm", self.field_dx_mm, 0.01, 100.0, unit="mm")
        _check_range("output.field_x_max_mm", self.field_x_max_mm, 1.0, 1.0e5, unit="mm")


TUBES = ("column", "shock_tube")


@dataclass(frozen=True)
class Geometry:
    """The gas ahead of the layer.

    ``tube = "column"`` (the default, the short scene): a gas column of
    ``column_mm`` from the layer surface to a transmissive far boundary, the
    incident shock started ``shock_offset_mm`` above probe G with the ideal
    post-shock state behind it (an unlimited test time).  ``tube =
    "shock_tube"``: the full tube of the paper's section 2, a channel of
    ``channel_mm`` from the end-wall (layer included) to the diaphragm and a
    driver of ``driver_mm`` closed at its end; the driver holds the same gas at
    T1 and the pressure ratio ``diaphragm_ratio`` (None: the ideal shock-tube
    relation for ``ms``, :func:`shockbed.gas.diaphragm_pressure_ratio`).
    """

    column_mm: float = 1200.0
    shock_offset_mm: float = 5.0
    tube: str = "column"
    channel_mm: float = 1500.0
    driver_mm: float = 800.0
    diaphragm_ratio: float | None = None

    def __post_init__(self):
        _check_range("geometry.column_mm", self.column_mm, 10.0, 1.0e5, unit="mm")
        _check_range("geometry.shock_offset_mm", self.shock_offset_mm, 0.0, 1.0e4, unit="mm")
        _check_choice("geometry.tube", self.tube, TUBES)
        _check_range("geometry.channel_mm", self.channel_mm, 10.0, 1.0e5, unit="mm")
        _check_range("geometry.driver_mm", self.driver_mm, 10.0, 1.0e5, unit="mm")
        if self.diaphragm_ratio is not None:
            _check_range("geometry.diaphragm_ratio", self.diaphragm_ratio, 1.0, 1.0e4,
                         lo_open=True)


_SECTIONS = {"layer": Layer, "ambient": Ambient, "probes": Probes, "model": Model,
             "numerics": Numerics, "output": Output, "geometry": Geometry}


@dataclass(frozen=True)
class Scene:
    """A complete, validated description of one simulation."""

    ms: float = 1.3
    layer: Layer = field(default_factory=Layer)
    ambient: Ambient = field(default_factory=Ambient)
    probes: Probes = field(default_factory=Probes)
    model: Model = field(default_factory=Model)
    numerics: Numerics = field(default_factory=Numerics)
    output: Output = field(default_factory=Output)
    geometry: Geometry = field(default_factory=Geometry)

    def __post_init__(self):
        _check_range("ms", self.ms, 1.0, 5.0, lo_open=True)
        depth = self.layer.depth_mm
        if self.probes.G_mm <= depth:
            raise ValueError(f"probes.G_mm = {self.probes.G_mm} must lie above the layer "
                             f"(> layer.depth_mm = {depth}); G is the side-wall probe ahead of the layer")
        if self.probes.T4_mm > depth:
            raise ValueError(f"probes.T4_mm = {self.probes.T4_mm} lies deeper than the layer "
                             f"allows: it must be within [0, {depth}] mm (T4 is the end-wall probe)")
        if self.model.skeleton == "deformable":
            check_deformable(self.model, self.numerics)
        geo = self.geometry
        if geo.tube == "shock_tube":
            if self.probes.G_mm >= geo.channel_mm - 5.0:
                raise ValueError(f"probes.G_mm = {self.probes.G_mm} must lie inside the "
                                 f"channel (geometry.channel_mm = {geo.channel_mm})")
            if self.model.equations != "euler":
                raise ValueError("geometry.tube = 'shock_tube' needs model.equations = 'euler' "
                                 "(the filtration level has no gas column)")
        else:
            top = depth + geo.column_mm
            start = self.probes.G_mm + geo.shock_offset_mm
            if start >= top - 5.0:
                raise ValueError(f"the incident shock starts at {start} mm, beyond the domain "
                                 f"(0, {top}] mm: raise geometry.column_mm above "
                                 f"{start - depth + 5.0}")

    # -- construction -------------------------------------------------------
    @classmethod
    def from_dict(cls, data: dict) -> "Scene":
        """Build a scene from a nested dict; unknown keys are errors."""
        data = dict(data or {})
        kwargs = {}
        for key, value in data.items():
            if key in _SECTIONS:
                section = _SECTIONS[key]
                valid = {f.name for f in fields(section)}
                unknown = set(value or {}) - valid
                if unknown:
                    raise ValueError(f"unknown key(s) {sorted(unknown)} in '{key}'; valid: {sorted(valid)}")
                kwargs[key] = section(**(value or {}))
            elif key == "ms":
                kwargs[key] = value
            else:
                raise ValueError(f"unknown scene key {key!r}; valid: {sorted(['ms', *_SECTIONS])}")
        return cls(**kwargs)

    def to_dict(self) -> dict:
        """Nested dict of every field (the inverse of :meth:`from_dict`)."""
        return dataclasses.asdict(self)

    def to_json(self) -> str:
        """The full scene as JSON (stored as provenance in every output file)."""
        return json.dumps(self.to_dict(), sort_keys=True)

    def with_overrides(self, overrides: dict) -> "Scene":
        """A copy with dotted keys replaced, e.g. ``{"numerics.limiter": "mc"}``.

        String values (from the command line) are converted to the field's type.
        """
        data = self.to_dict()
        for key, value in overrides.items():
            parts = key.split(".")
            if len(parts) == 1 and parts[0] == "ms":
                data["ms"] = _convert("ms", value, float)
                continue
            if len(parts) != 2 or parts[0] not in _SECTIONS:
                raise ValueError(f"unknown key {key!r}; use 'ms' or SECTION.FIELD with SECTION in "
                                 f"{sorted(_SECTIONS)}")
            section, name = parts
            types = {f.name: f.type for f in fields(_SECTIONS[section])}
            if name not in types:
                raise ValueError(f"unknown key {key!r}; valid fields of '{section}': {sorted(types)}")
            data[section][name] = _convert(key, value, types[name])
        return Scene.from_dict(data)


def _convert(key, value, type_name):
    """Convert a command-line string to the annotated field type."""
    if not isinstance(value, str):
        return value
    text = value.strip()
    kind = str(type_name)
    try:
        if text.lower() in ("none", "null") and "None" in kind:
            return None
        if kind.startswith("bool"):
            if text.lower() in ("true", "1", "yes", "on"):
                return True
            if text.lower() in ("false", "0", "no", "off"):
                return False
            raise ValueError
        if kind.startswith("int"):
            return int(text)
        if kind.startswith("float"):
            return float(text)
    except ValueError:
        raise ValueError(f"{key} = {value!r} is not a valid {kind}") from None
    return text
