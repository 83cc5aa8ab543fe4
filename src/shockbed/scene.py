"""One immutable description of a run, validated when it is built.

A :class:`Scene` holds everything a simulation depends on: the layer (a
Table 1 material, optionally with its diameter, porosity, density or heat
capacity overridden, a material of one's own materials file, or a ``custom``
layer given by its own numbers), the gas (a named preset, any constant
overridable), the incident shock and ambient state, the probes (any list of
named positions; the paper's five by default), the model options and the
numerics.  Every field is checked in ``__post_init__``: a bad value raises
``ValueError`` naming the field and what is allowed.  Scenes are built from
nested dicts (the workflow's config) or changed with dotted keys
(``scene.with_overrides({"model.drag": "none"})``, the CLI's ``--set``).
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import re
from dataclasses import dataclass, field, fields

from . import gas as _gas
from .materials import (HERTZ_REFERENCE, custom_material, get_material, hertz_wave_speed_ratio,
                        materials_from)
from .numerics.fluxes import FLUX_CODES
from .numerics.grain_flux import GRAIN_FLUX_CODES
from .numerics.porosity_jump import INTERFACE_CODES
from .numerics.reconstruction import LIMITER_CODES
from .numerics.sources import DRAG_CODES, ENERGY_CODES, HEAT_CODES, NUSSELT_CODES, SOURCE_CODES
from .numerics.stepper import TIME_CODES

MAX_DEPTH_MM = 140.0   # the paper's test section is 0.14 m long (geometry.test_section_mm)
# Stable Courant numbers: Godunov and MUSCL-Hancock up to 1; MUSCL with SSP-RK2
# is TVD only up to 1/2 (forward-Euler TVD limit of limited slopes, SSP coefficient 1).
CFL_LIMITS = {("hancock", 1): 1.0, ("hancock", 2): 1.0, ("ssprk2", 1): 1.0, ("ssprk2", 2): 0.5}


def canonical_json(obj) -> str:
    """The one text form of a scene or spec (sorted keys): what Snakemake's params compare.

    Rerun detection depends on every writer producing the same text for the same
    content, so every scene and study spec goes through this function.
    """
    return json.dumps(obj, sort_keys=True)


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


CUSTOM = "custom"


@dataclass(frozen=True)
class Layer:
    """The granular layer (on the end-wall, or off it: ``geometry.layer_offset_mm``).

    ``material`` is a Table 1 code (N1-N5), a code of ``materials_file`` (a CSV
    in Table 1's format), or ``custom``: a layer by its own numbers, which
    needs ``d_mm``, ``rho_p_g_cm3``, ``solid_cp`` and one of ``eps`` and
    ``rho_c_g_cm3`` (eq. [1]: eps = 1 - rho_c / rho_p).  For a named material
    ``d_mm``, ``eps``, ``rho_p_g_cm3`` and ``solid_cp`` default (None) to its
    values; set them to build synthetic layers (permeability sweeps,
    uncertainty).  The depth is bounded by ``geometry.test_section_mm``.
    """

    material: str = "N2"
    depth_mm: float = 84.0
    d_mm: float | None = None
    eps: float | None = None
    solid_cp: float | None = None
    rho_p_g_cm3: float | None = None
    rho_c_g_cm3: float | None = None
    materials_file: str | None = None

    def __post_init__(self):
        if self.material != CUSTOM:
            try:
                known = materials_from(self.materials_file)
            except (OSError, ValueError) as exc:
                raise ValueError(f"layer.materials_file: {exc}") from None
            _check_choice("layer.material", self.material, [*known, CUSTOM])
        _check_range("layer.depth_mm", self.depth_mm, 0.0, 1.0e5, lo_open=True, unit="mm")
        if self.d_mm is not None:
            _check_range("layer.d_mm", self.d_mm, 0.0, 20.0, lo_open=True, unit="mm")
        if self.eps is not None:
            _check_range("layer.eps", self.eps, 0.0, 1.0, lo_open=True, hi_open=True)
        if self.solid_cp is not None:
            _check_range("layer.solid_cp", self.solid_cp, 0.0, 1e5, lo_open=True, unit="J/(kg K)")
        if self.rho_p_g_cm3 is not None:
            _check_range("layer.rho_p_g_cm3", self.rho_p_g_cm3, 0.0, 30.0, lo_open=True,
                         unit="g/cm3")
        if self.rho_c_g_cm3 is not None:
            if self.material != CUSTOM:
                raise ValueError("layer.rho_c_g_cm3 is for layer.material = 'custom' only; "
                                 "a named material's porosity is set with layer.eps")
            _check_range("layer.rho_c_g_cm3", self.rho_c_g_cm3, 0.0, 30.0, lo_open=True,
                         unit="g/cm3")
        if self.material == CUSTOM:
            need = {"layer.d_mm": self.d_mm, "layer.rho_p_g_cm3": self.rho_p_g_cm3,
                    "layer.solid_cp": self.solid_cp}
            missing = [k for k, v in need.items() if v is None]
            if self.eps is None and self.rho_c_g_cm3 is None:
                missing.append("layer.eps or layer.rho_c_g_cm3")
            if missing:
                raise ValueError(f"layer.material = 'custom' needs {', '.join(missing)} "
                                 "(d in mm, rho_p in g/cm3, solid_cp in J/(kg K))")
            if self.eps is not None and self.rho_c_g_cm3 is not None:
                raise ValueError("layer.material = 'custom' takes one of layer.eps and "
                                 "layer.rho_c_g_cm3, not both (eq. [1] ties them)")
            if self.rho_c_g_cm3 is not None and not self.rho_c_g_cm3 < self.rho_p_g_cm3:
                raise ValueError(f"layer.rho_c_g_cm3 = {self.rho_c_g_cm3} must be below "
                                 f"layer.rho_p_g_cm3 = {self.rho_p_g_cm3} (eps = 1 - rho_c/rho_p)")
            if self.materials_file is not None:
                raise ValueError("layer.materials_file names materials by code: it does not "
                                 "apply to layer.material = 'custom'")

    @property
    def props(self):
        """Resolved layer properties: (material, d_mm, eps, solid_cp) with any overrides.

        The material's ``rho_p`` carries ``rho_p_g_cm3`` when set.
        """
        if self.material == CUSTOM:
            rho_c = None if self.rho_c_g_cm3 is None else self.rho_c_g_cm3 * 1000.0
            m = custom_material(self.d_mm, self.rho_p_g_cm3 * 1000.0, self.solid_cp,
                                eps=self.eps, rho_c=rho_c)
        else:
            m = get_material(self.material, self.materials_file)
            if self.rho_p_g_cm3 is not None:
                m = dataclasses.replace(m, rho_p=self.rho_p_g_cm3 * 1000.0)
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


#: the paper's transducers (mm from the end-wall); only T3 and T4 are the paper's numbers
PAPER_PROBES = (("G", 160.0), ("T1", 98.0), ("T2", 58.0), ("T3", 18.0), ("T4", 0.0))
_PROBE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9]*$")


@dataclass(frozen=True)
class Probes:
    """Transducers: a list of (name, position in mm from the end-wall).

    The default is the paper's five.  ASSUMPTION: only T3 (18 mm above T4)
    is given by the paper; G, T1, T2 are assumed (physics.md section 1).
    Any number of side-wall probes, above or inside the layer, in the gap
    below a layer off the end-wall, and the end-wall (0 mm) may be listed;
    names are letters and digits.  Two names keep their paper roles: ``G``
    must lie above the layer (beyond its far face), ``T4`` not beyond it;
    T1-T3 are the paper's in-layer transducers, recorded only at depths that
    cover them (the dataset lists the ones left out); a probe of any other
    name is recorded wherever it is.  In a scene dict (and the config) the
    probes are a mapping ``{NAME_mm: position}``; ``probes.NAME_mm`` in an
    override moves or adds a probe (``none`` removes it).  The list is kept
    ordered from the top down (the paper's order for its five).
    """

    entries: tuple = PAPER_PROBES

    def __post_init__(self):
        names = [n for n, _ in self.entries]
        for name, x in self.entries:
            if not (isinstance(name, str) and _PROBE_NAME.match(name)):
                raise ValueError(f"probe name {name!r} is not valid: use letters and digits, "
                                 "starting with a letter (e.g. G, T4, P12)")
            _check_range(f"probes.{name}_mm", x, 0.0, 1.0e5, unit="mm")
        if len(set(names)) != len(names):
            raise ValueError(f"probes: duplicate name(s) {sorted({n for n in names if names.count(n) > 1})}")
        if not names:
            raise ValueError("probes: at least one probe is needed")
        ordered = tuple(sorted(((n, float(x)) for n, x in self.entries),
                               key=lambda e: (-e[1], e[0])))
        object.__setattr__(self, "entries", ordered)

    def __getattr__(self, attr):
        # probes.G_mm etc., as before the list
        if attr.endswith("_mm"):
            for name, x in self.__dict__.get("entries", ()):
                if f"{name}_mm" == attr:
                    return x
        raise AttributeError(f"no probe {attr[:-3] if attr.endswith('_mm') else attr!r}")

    def positions(self):
        """All probes as {name: mm}, from the top down."""
        return dict(self.entries)

    @property
    def top_mm(self) -> float:
        """Position of the highest probe (the incident shock starts above it)."""
        return max(x for _, x in self.entries)

    def to_dict(self) -> dict:
        """``{NAME_mm: position}`` (the config's form)."""
        return {f"{name}_mm": x for name, x in self.entries}

    @classmethod
    def from_value(cls, value) -> "Probes":
        """From ``{NAME_mm: mm}`` or a list of ``[name, mm]`` / ``{name:, x_mm:}``; None: defaults."""
        if value is None:
            return cls()
        if isinstance(value, Probes):
            return value
        entries = []
        if isinstance(value, dict):
            for key, x in value.items():
                if not (isinstance(key, str) and key.endswith("_mm")):
                    raise ValueError(f"unknown key {key!r} in 'probes'; probes are NAME_mm: "
                                     "position (e.g. G_mm: 160)")
                if x is not None:       # None removes a probe
                    entries.append((key[:-3], x))
        elif isinstance(value, (list, tuple)):
            for item in value:
                if isinstance(item, dict) and set(item) == {"name", "x_mm"}:
                    entries.append((item["name"], item["x_mm"]))
                elif isinstance(item, (list, tuple)) and len(item) == 2:
                    entries.append((item[0], item[1]))
                else:
                    raise ValueError(f"probes: entry {item!r} is not [name, mm] or "
                                     "{name: ..., x_mm: ...}")
        else:
            raise ValueError(f"probes: {value!r} is neither a mapping NAME_mm: mm nor a list")
        return cls(tuple(entries))


EQUATIONS = ("euler", "filtration")

#: ``model.skeleton``: the paper's rigid layer, or grains that move (beyond the paper)
SKELETONS = ("rigid", "deformable")

DEFAULT_SKELETON_WAVE_SPEED = 200.0
"""Default dry-skeleton wave speed in m/s (``model.skeleton_wave_speed``).

An ASSUMPTION, not in the paper: P-wave speeds of loose dry sand are about 40 m/s
at the surface of a beach (Bachrach, Dvorkin & Nur 1998, Geophysics 63(4) 1234-1240)
and rise as pressure^(1/6) below 0.1 MPa (Bachrach, Dvorkin & Nur 2000, Geophysics
65(2) 559-564); laboratory dry sands and glass beads from 0.1 MPa (Zimmer et al. 2007,
Geophysics 72(1)) are a few hundred m/s (that number not checked: not in the
abstract); uncertain by a factor of about 2 (100-400 m/s).  docs/deformable.md,
"Cited values, checked (session 7)".
:mod:`shockbed.numerics.skeleton` holds the stress law it sets."""

SKELETON_PHI_MAX = 0.64
"""Limit packing of the deformable skeleton's stress law: random close packing of
equal spheres (Scott & Kilgour 1969, J. Phys. D 2, not checked; Torquato, Truskett &
Debenedetti 2000, PRL 84(10) 2064: 0.64, their maximally random jammed state).  The
stress diverges there."""

#: allowed ``model.skeleton_phi_max``: above any Table 1 packing, at most face-centred cubic
SKELETON_PHI_MAX_RANGE = (0.5, 0.7405)

#: ``model.skeleton_wave_speed_scaling``: one c_s for every material (``uniform``), or
#: per material after Hertz-Mindlin (``hertz``: :func:`effective_wave_speed`)
WAVE_SPEED_SCALINGS = ("uniform", "hertz")

#: allowed ``model.skeleton_wave_speed`` (m/s); the top stands for the rigid limit
SKELETON_WAVE_SPEED_RANGE = (1.0, 1.0e6)

#: ``model.wall_friction`` default: 0, no side-wall friction (the level's neutral value).
#: The production deformable runs set the ASSUMED mu_w = 0.3 of the paper's grains on its
#: tube's walls (config/config.yaml, model_studies.beyond.deformable; docs/deformable.md).
#: Its 0.2-0.4 range (Nedderman 1992, from memory) is not checked against any source.
DEFAULT_WALL_FRICTION = 0.0

INTERNAL_FRICTION_ANGLE_DEG = 30.0
"""Internal friction angle phi_f of the grains behind Janssen's K: an ASSUMPTION, not in the
paper.  Loose sands and glass beads measure 25-35 degrees (Nedderman 1992, Statics and
Kinematics of Granular Materials, Cambridge University Press, ch. 2; not checked against
the text: the book is not available here)."""

DEFAULT_JANSSEN_K = 1.0 - math.sin(math.radians(INTERNAL_FRICTION_ANGLE_DEG))
"""Janssen's stress ratio K (wall-normal over axial stress), ``model.janssen_k``: Jaky's
at-rest K0 in its simplified form 1 - sin(phi_f) (Jaky 1944, J. Soc. Hungarian Architects
and Engineers 78(22), 355-358, as usually cited; not checked against the journal) of
:data:`INTERNAL_FRICTION_ANGLE_DEG`, 0.5; ASSUMED."""

#: allowed ``model.wall_friction`` and ``model.janssen_k``
WALL_FRICTION_RANGE = (0.0, 2.0)
JANSSEN_K_RANGE = (0.0, 1.0)

#: allowed ``model.compaction_viscosity`` (Pa s); the issue's documented range is 1e2-1e4
#: (the issue's, not a value read in a cited source)
COMPACTION_VISCOSITY_RANGE = (0.0, 1.0e6)

#: ``model.skeleton_law``: ``elastic`` (a lossless spring, sigma(phi)) or ``plastic`` (issue 18:
#: the grains carry their largest packing phi_m; unloading follows a stiffer line)
SKELETON_LAWS = ("elastic", "plastic")

DEFAULT_UNLOADING_RATIO = 5.0
"""``model.skeleton_unloading_ratio`` r = M_u / M_L of the plastic law: the unloading
modulus over the loading law's tangent modulus at phi_m.  ASSUMED, from the literature
range of the oedometer ratio of the compression to the swelling index Cc / Cs, typically
3-10 (e.g. Muir Wood 1990, Soil Behaviour and Critical State Soil Mechanics, Cambridge
University Press; the citation not checked against the text: the book is not available
here, and no stored source states the range)."""

#: allowed ``model.skeleton_unloading_ratio`` (r >= 1: unloading at least as stiff as loading)
UNLOADING_RATIO_RANGE = (1.0, 1.0e3)

#: ``geometry.tube_width_mm`` default: the paper's square 31 mm x 31 mm tube (its section 2)
TUBE_WIDTH_MM = 31.0

GRAVITY = 9.81
"""Acceleration of gravity, m/s^2, to three digits (standard gravity is 9.80665):
``geometry.gravity_m_s2``'s default, the paper's vertical tube with the layer lying on the
end-wall below."""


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
    consistent energy source only); ``skeleton_phi_max`` is the limit packing
    of its stress law (default :data:`SKELETON_PHI_MAX`;
    ``skeleton_wave_speed_scaling``: ``uniform`` (that c_s for every material)
    or ``hertz`` (c_s is the reference material's, :data:`HERTZ_REFERENCE`, N2,
    and each material's is scaled by :func:`effective_wave_speed`); raise it for a denser
    packing, e.g. 0.65 for well-shaken glass beads).  ``wall_friction`` is the
    side-wall friction coefficient mu_w of the deformable grains (default 0:
    none; the production runs' ASSUMED 0.3 is set in the config) and
    ``janssen_k`` Janssen's ratio K of wall-normal to axial stress (default
    :data:`DEFAULT_JANSSEN_K`, Jaky's): the wall shear per volume is mu_w K
    sigma 4 / ``geometry.tube_width_mm``.  ``compaction_viscosity`` mu_c (Pa s,
    default 0: none) is the bulk viscosity of the grains' compaction,
    tau = (mu_c phi / eps) v_x (Baer & Nunziato's relaxation with
    incompressible grains).  ``skeleton_law`` (:data:`SKELETON_LAWS`, default
    ``elastic``) and ``skeleton_unloading_ratio`` (r = M_u / M_L, default
    :data:`DEFAULT_UNLOADING_RATIO`, ASSUMED; read by the plastic law only) select
    the deformable skeleton's stress law.  :attr:`level` names the
    model level the options select.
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
    skeleton_wave_speed_scaling: str = "uniform"
    skeleton_phi_max: float = SKELETON_PHI_MAX
    wall_friction: float = DEFAULT_WALL_FRICTION
    janssen_k: float = DEFAULT_JANSSEN_K
    compaction_viscosity: float = 0.0
    skeleton_law: str = "elastic"
    skeleton_unloading_ratio: float = DEFAULT_UNLOADING_RATIO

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
        _check_choice("model.skeleton_wave_speed_scaling", self.skeleton_wave_speed_scaling,
                      WAVE_SPEED_SCALINGS)
        _check_range("model.skeleton_phi_max", self.skeleton_phi_max, *SKELETON_PHI_MAX_RANGE,
                     lo_open=True)
        _check_range("model.wall_friction", self.wall_friction, *WALL_FRICTION_RANGE)
        _check_range("model.janssen_k", self.janssen_k, *JANSSEN_K_RANGE, lo_open=True)
        _check_range("model.compaction_viscosity", self.compaction_viscosity,
                     *COMPACTION_VISCOSITY_RANGE, unit="Pa s")
        _check_choice("model.skeleton_law", self.skeleton_law, SKELETON_LAWS)
        _check_range("model.skeleton_unloading_ratio", self.skeleton_unloading_ratio,
                     *UNLOADING_RATIO_RANGE)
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
    # the deformable grains' interior and free-surface fluxes (issue 18): "lax_friedrichs"
    # (sessions 1-4, bit for bit) or "continuous" (a dissipation continuous across phi0 and
    # a free-surface cell filled before it passes grains; both skeleton laws)
    grain_flux: str = "lax_friedrichs"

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
        _check_choice("numerics.grain_flux", self.grain_flux, GRAIN_FLUX_CODES)


#: the options the deformable skeleton implements: (section, field, the one value allowed)
DEFORMABLE_ONLY = (("model", "energy_source", "consistent"), ("numerics", "sources", "exact"),
                   ("numerics", "time_integration", "hancock"),
                   ("numerics", "interface", "wellbalanced"))


def effective_wave_speed(scene: "Scene") -> float:
    """The skeleton wave speed (m/s) of the scene's material.

    ``model.skeleton_wave_speed`` itself under ``model.skeleton_wave_speed_scaling =
    'uniform'`` (bit for bit); under ``'hertz'`` that speed is the reference material's
    (:data:`~shockbed.materials.HERTZ_REFERENCE`, N2) and the material's is scaled by
    :func:`shockbed.materials.hertz_wave_speed_ratio` (Hertz-Mindlin, the grain moduli
    ASSUMED in data/grain_moduli.csv), at the layer's particle density.

    Raises
    ------
    ValueError
        Under ``'hertz'``, for a material without a grain modulus (``custom``, or a
        code of a materials file that data/grain_moduli.csv lacks), or a speed the
        scaling takes out of ``model.skeleton_wave_speed``'s range.
    """
    model = scene.model
    c_s = model.skeleton_wave_speed
    if model.skeleton_wave_speed_scaling == "uniform":
        return c_s
    layer = scene.layer
    if layer.material == CUSTOM or layer.materials_file is not None:
        raise ValueError(f"model.skeleton_wave_speed_scaling = 'hertz' needs a Table 1 "
                         f"material with a grain modulus (data/grain_moduli.csv), not "
                         f"layer.material = {layer.material!r}"
                         + (" of a materials file" if layer.materials_file else ""))
    c = c_s * hertz_wave_speed_ratio(layer.material, layer.props[0].rho_p, HERTZ_REFERENCE)
    _check_range("model.skeleton_wave_speed (scaled by 'hertz')", c,
                 *SKELETON_WAVE_SPEED_RANGE, unit="m/s")
    return c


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


@dataclass(frozen=True)
class Gas:
    """The test gas: a named preset (:data:`shockbed.gas.GAS_PRESETS`), any constant overridable.

    ``preset`` is one of air (the default: the paper's constants), nitrogen,
    argon, helium, co2.  ``gamma``, ``R`` (J/(kg K)), ``viscosity_law``
    (``power``: mu_ref (T/T_ref)^mu_exponent; ``sutherland``: mu_ref
    (T/T_ref)^1.5 (T_ref + S)/(T + S)), ``mu_ref`` (Pa s), ``T_ref`` (K),
    ``mu_exponent``, ``sutherland_S`` (K) and ``k`` (W/(m K), constant)
    default (None) to the preset's.  They enter the normal-shock relations, the
    Euler equations, the Ergun drag (viscosity) and the heat exchange (c_p,
    k and the Prandtl number c_p mu(T)/k).
    """

    preset: str = "air"
    gamma: float | None = None
    R: float | None = None
    viscosity_law: str | None = None
    mu_ref: float | None = None
    T_ref: float | None = None
    mu_exponent: float | None = None
    sutherland_S: float | None = None
    k: float | None = None

    def __post_init__(self):
        _check_choice("gas.preset", self.preset, _gas.GAS_PRESETS)
        if self.gamma is not None:
            _check_range("gas.gamma", self.gamma, 1.0, 3.0, lo_open=True)
        if self.R is not None:
            _check_range("gas.R", self.R, 1.0, 1.0e5, unit="J/(kg K)")
        if self.viscosity_law is not None:
            _check_choice("gas.viscosity_law", self.viscosity_law, _gas.VISCOSITY_LAWS)
        if self.mu_ref is not None:
            _check_range("gas.mu_ref", self.mu_ref, 0.0, 1.0, lo_open=True, unit="Pa s")
        if self.T_ref is not None:
            _check_range("gas.T_ref", self.T_ref, 1.0, 1.0e4, unit="K")
        if self.mu_exponent is not None:
            _check_range("gas.mu_exponent", self.mu_exponent, 0.0, 2.0)
        if self.sutherland_S is not None:
            _check_range("gas.sutherland_S", self.sutherland_S, 0.0, 1.0e4, unit="K")
        if self.k is not None:
            _check_range("gas.k", self.k, 0.0, 100.0, lo_open=True, unit="W/(m K)")

    @property
    def props(self) -> "_gas.GasProperties":
        """The resolved gas: the preset with every field set here replacing its value."""
        base = _gas.GAS_PRESETS[self.preset]
        changes = {f.name: getattr(self, f.name) for f in fields(self)
                   if f.name != "preset" and getattr(self, f.name) is not None}
        if not changes:
            return base
        return dataclasses.replace(base, name=f"{base.name} (modified)", **changes)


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
    ``test_section_mm`` is the length of the test section that holds the
    layer, from the end-wall: the layer, offset included, may not reach
    beyond it (the paper's: 140 mm).

    ``layer_offset_mm`` is the gap between the end-wall and the layer's near
    face (0, the default: the paper's layer on the end-wall); gas fills the
    gap.  ``gravity_m_s2`` is the acceleration of gravity along the tube
    axis, positive toward the end-wall (the default, the paper's vertical
    tube with the layer lying on the end-wall); negative when the shock runs
    upward and the end-wall is at the top.  Only grains that move feel it
    (``model.skeleton = "deformable"``); a layer off the end-wall rests on a
    permeable grid at the face gravity pulls it toward (:attr:`support`).
    ``tube_width_mm`` is the side of the tube's square cross-section (the
    paper's 31 mm): its perimeter over area, 4 / width, sets the side-wall
    friction of moving grains (``model.wall_friction``).
    """

    column_mm: float = 1200.0
    shock_offset_mm: float = 5.0
    tube: str = "column"
    channel_mm: float = 1500.0
    driver_mm: float = 800.0
    diaphragm_ratio: float | None = None
    test_section_mm: float = MAX_DEPTH_MM
    layer_offset_mm: float = 0.0
    gravity_m_s2: float = GRAVITY
    tube_width_mm: float = TUBE_WIDTH_MM

    def __post_init__(self):
        _check_range("geometry.column_mm", self.column_mm, 10.0, 1.0e5, unit="mm")
        _check_range("geometry.shock_offset_mm", self.shock_offset_mm, 0.0, 1.0e4, unit="mm")
        _check_choice("geometry.tube", self.tube, TUBES)
        _check_range("geometry.channel_mm", self.channel_mm, 10.0, 1.0e5, unit="mm")
        _check_range("geometry.driver_mm", self.driver_mm, 10.0, 1.0e5, unit="mm")
        if self.diaphragm_ratio is not None:
            _check_range("geometry.diaphragm_ratio", self.diaphragm_ratio, 1.0, 1.0e4,
                         lo_open=True)
        _check_range("geometry.test_section_mm", self.test_section_mm, 1.0, 1.0e5, unit="mm")
        _check_range("geometry.layer_offset_mm", self.layer_offset_mm, 0.0, 1.0e5, unit="mm")
        _check_range("geometry.gravity_m_s2", self.gravity_m_s2, -100.0, 100.0, unit="m/s2")
        _check_range("geometry.tube_width_mm", self.tube_width_mm, 1.0, 1.0e4, unit="mm")

    @property
    def support(self) -> str:
        """What holds the grains against gravity: ``end-wall``, ``near face``, ``far face``, ``none``.

        A layer on the end-wall rests on it when gravity points toward it; a
        layer off the end-wall rests on a grid at the face gravity pulls it
        toward (the near face, at ``layer_offset_mm``, for positive gravity;
        the far face for negative); without gravity nothing holds it.
        """
        if self.gravity_m_s2 == 0.0:
            return "none"
        if self.gravity_m_s2 > 0.0:
            return "end-wall" if self.layer_offset_mm == 0.0 else "near face"
        return "far face"


_SECTIONS = {"layer": Layer, "ambient": Ambient, "probes": Probes, "model": Model,
             "numerics": Numerics, "output": Output, "geometry": Geometry, "gas": Gas}
#: each section's field names, in order: the Snakefile builds thousands of scenes, and
#: ``dataclasses.fields`` and ``asdict`` were a third of its start-up
_FIELD_NAMES = {key: tuple(f.name for f in fields(cls)) for key, cls in _SECTIONS.items()}
_SHARED = (bool, int, float, str, type(None))


def _copied(value):
    """A field's value as :func:`dataclasses.asdict` copies it (an immutable scalar is
    itself; the rest, e.g. a list, a deep copy)."""
    return value if type(value) in _SHARED else copy.deepcopy(value)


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
    gas: Gas = field(default_factory=Gas)

    def __post_init__(self):
        _check_range("ms", self.ms, 1.0, 5.0, lo_open=True)
        depth = self.layer.depth_mm
        if self.model.skeleton == "deformable":
            check_deformable(self.model, self.numerics)
            effective_wave_speed(self)      # a material without a grain modulus fails here
            eps = self.layer.props[2]
            phi_max = self.model.skeleton_phi_max
            if not 1.0 - eps < phi_max:
                raise ValueError(f"layer.eps = {eps:.4g}: model.skeleton = 'deformable' needs a "
                                 f"packing 1 - eps below the stress law's limit "
                                 f"model.skeleton_phi_max = {phi_max:g}, so eps in "
                                 f"({1.0 - phi_max:.4g}, 1)")
        geo = self.geometry
        offset = geo.layer_offset_mm
        far_face = self.far_face_mm
        if far_face > geo.test_section_mm and offset == 0.0:
            raise ValueError(f"layer.depth_mm = {depth} is longer than the test section "
                             f"(geometry.test_section_mm = {geo.test_section_mm} mm): allowed "
                             f"(0, {geo.test_section_mm}] mm")
        if far_face > geo.test_section_mm:
            raise ValueError(f"the layer's far face at geometry.layer_offset_mm + layer.depth_mm "
                             f"= {offset} + {depth} = {far_face} mm is beyond the test section "
                             f"(geometry.test_section_mm = {geo.test_section_mm} mm): allowed "
                             f"depth (0, {geo.test_section_mm - offset:g}] mm at this offset")
        if offset > 0.0 and self.model.equations == "filtration":
            raise ValueError(f"geometry.layer_offset_mm = {offset}: model.equations = "
                             "'filtration' computes a layer on the end-wall only (offset 0); "
                             "use model.equations = 'euler'")
        pos = self.probes.positions()
        if "G" in pos and pos["G"] <= far_face:
            raise ValueError(f"probes.G_mm = {pos['G']} must lie above the layer (> {far_face} "
                             f"mm, its far face); G is the side-wall probe ahead of the layer")
        if "T4" in pos and pos["T4"] > far_face:
            raise ValueError(f"probes.T4_mm = {pos['T4']} lies beyond the layer: it must be "
                             f"within [0, {far_face}] mm (T4 is the end-wall probe)")
        if self.model.equations == "filtration" and self.gas.props != _gas.AIR:
            raise ValueError(f"model.equations = 'filtration' is written for air only "
                             f"(gas.preset = {self.gas.preset!r}): use model.equations = 'euler'")
        top_probe = self.probes.top_mm
        if geo.tube == "shock_tube":
            if far_face >= geo.channel_mm - 5.0:
                raise ValueError(f"the layer's far face at {far_face} mm must lie inside the "
                                 f"channel (geometry.channel_mm = {geo.channel_mm}, domain "
                                 f"[0, {geo.channel_mm - 5.0}] mm for the layer)")
            if top_probe >= geo.channel_mm - 5.0:
                name = max(pos, key=pos.get)
                raise ValueError(f"probes.{name}_mm = {top_probe} must lie inside the "
                                 f"channel (geometry.channel_mm = {geo.channel_mm}, "
                                 f"domain [0, {geo.channel_mm - 5.0}] mm for probes)")
            if self.model.equations != "euler":
                raise ValueError("geometry.tube = 'shock_tube' needs model.equations = 'euler' "
                                 "(the filtration level has no gas column)")
        else:
            top = far_face + geo.column_mm
            sizes = (f"layer.depth_mm = {depth} + geometry.column_mm = {geo.column_mm}"
                     if offset == 0.0 else f"geometry.layer_offset_mm = {offset} + "
                     f"layer.depth_mm = {depth} + geometry.column_mm = {geo.column_mm}")
            for name, x in pos.items():
                if x > top:
                    raise ValueError(f"probes.{name}_mm = {x} lies outside the domain [0, {top}] "
                                     f"mm ({sizes})")
            start = max(top_probe, far_face) + geo.shock_offset_mm
            if start >= top - 5.0:
                raise ValueError(f"the incident shock starts at {start} mm, beyond the domain "
                                 f"(0, {top}] mm: raise geometry.column_mm above "
                                 f"{start - far_face + 5.0}")

    @property
    def far_face_mm(self) -> float:
        """Distance of the layer's far face from the end-wall (offset + depth), mm.

        The incident shock reaches this face first: t = 0 of every trace.
        """
        return self.geometry.layer_offset_mm + self.layer.depth_mm

    # -- construction -------------------------------------------------------
    @classmethod
    def from_dict(cls, data: dict) -> "Scene":
        """Build a scene from a nested dict; unknown keys are errors."""
        data = dict(data or {})
        kwargs = {}
        for key, value in data.items():
            if key == "probes":
                kwargs[key] = Probes.from_value(value)
            elif key in _SECTIONS:
                section = _SECTIONS[key]
                valid = _FIELD_NAMES[key]
                unknown = set(value or {}) - set(valid)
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
        out = {"ms": _copied(self.ms)}
        for key, names in _FIELD_NAMES.items():
            section = getattr(self, key)
            out[key] = (section.to_dict() if key == "probes"
                        else {name: _copied(getattr(section, name)) for name in names})
        return out

    def to_json(self) -> str:
        """The full scene as JSON (stored as provenance in every output file)."""
        return canonical_json(self.to_dict())

    def with_overrides(self, overrides: dict) -> "Scene":
        """A copy with dotted keys replaced, e.g. ``{"numerics.limiter": "mc"}``.

        String values (from the command line) are converted to the field's type.
        """
        if not overrides:
            return self     # frozen and valid: the copy would equal it
        data = self.to_dict()
        for key, value in overrides.items():
            parts = key.split(".")
            if len(parts) == 1 and parts[0] == "ms":
                data["ms"] = _convert("ms", value, "float")
                continue
            if len(parts) != 2 or parts[0] not in _SECTIONS:
                raise ValueError(f"unknown key {key!r}; use 'ms' or SECTION.FIELD with SECTION in "
                                 f"{sorted(_SECTIONS)}")
            section, name = parts
            if section == "probes":
                if not name.endswith("_mm"):
                    raise ValueError(f"unknown key {key!r}; probes are set as probes.NAME_mm "
                                     f"(e.g. probes.G_mm); current: {sorted(data['probes'])}")
                data["probes"][name] = _convert(key, value, "float | None")
                continue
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
