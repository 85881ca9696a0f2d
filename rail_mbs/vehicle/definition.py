"""Vehicle definitions: data with their sources, loaded from TOML and validated.

A vehicle file (``models/<name>.toml``) has the sections below; every key is SI with the unit
fixed by the schema (no unit strings in values). Unknown keys are errors with the closest valid
key suggested; all errors are collected and reported together, each naming the file, the key
path and the rule broken. See ``docs/vehicle-schema.md`` for the same table in prose.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from ..checks import check_choice
from ..data import load_toml
from ..errors import VehicleFileError, closest
from .checks import (PLAUSIBLE_FIRST_BENDING_HZ, available_models, check_first_bending,
                     check_overrides, resolve_model_path)
from .equipment import (EQUIPMENT_RANGES, EQUIPMENT_SCHEMA, ISOLATOR_KINDS, EquipmentUnit,
                        absorber_override_target, check_equipment_list, check_value,
                        range_message, support_extent_m, support_overlaps, unit_from_table)

__all__ = [
    "GRAVITY",
    "MAX_BENDING_MODES",
    "DEFAULT_BENDING_DAMPING_RATIO",
    "SCHEMA",
    "Vehicle",
    "CarBody",
    "Bogie",
    "Suspension",
    "Absorber",
    "EquipmentUnit",
    "EQUIPMENT_SCHEMA",
    "ISOLATOR_KINDS",
    "MountHardware",
    "Wheelset",
    "DEFAULT_WHEELSET_MASS",
    "DEFAULT_WHEEL_RADIUS",
    "hertz_coefficient",
    "PLAUSIBLE_RANGES",
    "PLAUSIBLE_FIRST_BENDING_HZ",
    "available_models",
    "resolve_model_path",
]

GRAVITY = 9.81  # m/s^2, standard value used for all static loads
#: Most free-free bending modes a vehicle file may ask for: beyond ~10 the Euler-Bernoulli beam
#: (no shear, no rotary inertia) is no model of a car body, and the modes lie far above the
#: ride-comfort band.
MAX_BENDING_MODES = 10

# Rules: "positive" (> 0, finite), "nonnegative" (>= 0, finite), "text", "isolator", "mounts",
# "count" (integer >= 1). (section, key) -> (rule, unit, meaning). Sections "absorber",
# "hslds_mount" and "wheelset" are optional. The ``[[equipment]]`` list and its
# ``[hslds_mounts.<name>]`` tables have their own rules (rail_mbs.vehicle.equipment).
SCHEMA: dict[str, dict[str, tuple[str, str, str]]] = {
    "meta": {
        "name": ("text", "", "short name"),
        "description": ("text", "", "one line"),
        "source": ("text", "", "where the numbers come from"),
    },
    "car_body": {
        "mass": ("positive", "kg", "car body mass m_b"),
        "pitch_inertia": ("positive", "kg m^2", "car body pitch inertia J_b"),
        "bogie_half_spacing": ("positive", "m", "half the bogie-centre distance l_b"),
        "length": ("positive", "m", "car body length L of the free-free beam (flexible body)"),
        "bending_stiffness": ("positive", "N m^2", "vertical bending stiffness EI of the "
                                                   "uniform beam (flexible body)"),
        "bending_damping_ratio": ("ratio", "", "modal damping ratio of each bending mode, "
                                               "0 <= zeta < 1 (default 0.02)"),
        "bending_modes": ("bending_modes", "", "number of free-free bending modes, 0 (rigid "
                                               f"body, the default) ... {MAX_BENDING_MODES}"),
    },
    "bogie": {
        "mass": ("positive", "kg", "bogie frame mass m_t (each)"),
        "pitch_inertia": ("positive", "kg m^2", "bogie frame pitch inertia J_t (each)"),
        "half_wheelbase": ("positive", "m", "half the wheelbase l_w"),
    },
    "primary": {
        "stiffness_per_axle_box": ("nonnegative", "N/m", "k_p; each wheelset carries 2 k_p"),
        "damping_per_axle_box": ("nonnegative", "N s/m", "c_p; each wheelset carries 2 c_p"),
    },
    "secondary": {
        "stiffness_per_side": ("nonnegative", "N/m", "k_s; each bogie carries 2 k_s"),
        "damping_per_side": ("nonnegative", "N s/m", "c_s; each bogie carries 2 c_s"),
    },
    "absorber": {
        "mass": ("positive", "kg", "absorber (equipment) mass m_e"),
        "pitch_inertia": ("positive", "kg m^2", "absorber pitch inertia J_e"),
        "stiffness_per_support": ("nonnegative", "N/m", "k_e, all the mounts of one support "
                                                        "(supports at +/- l_e)"),
        "damping_per_support": ("nonnegative", "N s/m", "c_e, all the mounts of one support"),
        "stiffness_per_side": ("nonnegative", "N/m", "old name of stiffness_per_support (k_e "
                                                     "per support)"),
        "damping_per_side": ("nonnegative", "N s/m", "old name of damping_per_support (c_e "
                                                     "per support)"),
        "half_support_span": ("positive", "m", "half the absorber support span l_e"),
        "isolator": ("isolator", "", "'linear' or 'hslds' (nonlinear model only)"),
        "mounts": ("mounts", "", "number of isolators in all, an even number >= 2"),
        "working_range": ("positive", "m", "HSLDS design: amplitude of relative motion over "
                                           "which the mount stiffness stays within +/-20 %"),
    },
    # one HSLDS mount as built (all mounts identical), instead of the automatic design
    "hslds_mount": {
        "outer_diameter": ("positive", "m", "disc outer diameter D"),
        "inner_diameter": ("positive", "m", "disc inner diameter d"),
        "thickness": ("positive", "m", "disc sheet thickness t"),
        "free_height": ("nonnegative", "m", "disc free cone height h0 (without t)"),
        "series": ("count", "", "discs in series in the stack"),
        "parallel": ("count", "", "discs nested in parallel at each place of the stack"),
        "youngs_modulus": ("positive", "Pa", "disc material E (default 206e9)"),
        "poisson_ratio": ("positive", "", "disc material Poisson ratio (default 0.3)"),
        "rubber_stiffness": ("positive", "N/m", "rubber element k_z in parallel with the stack"),
        "preload_deflection": ("nonnegative", "m", "stack compression from free as installed "
                                                   "(give this or seat_height)"),
        "seat_height": ("positive", "m", "installed length of the disc stack alone, without "
                                         "seats or spacer rings (give this or "
                                         "preload_deflection)"),
        "bump_stop_deflection": ("positive", "m", "mount compression from the installed state "
                                                  "at which the bump stop is reached"),
        "bump_stop_stiffness": ("positive", "N/m", "bump stop contact stiffness"),
        "bump_stop_damping": ("nonnegative", "N s/m", "bump stop damping in contact "
                                                      "(default 0: elastic)"),
        "rebound_stop_free_play": ("nonnegative", "m", "extension below the installed state "
                                                       "before the rebound stop (default 0)"),
        "rebound_stop_stiffness": ("positive", "N/m", "rebound stop contact stiffness"),
        "rebound_stop_damping": ("nonnegative", "N s/m", "rebound stop damping in contact "
                                                         "(default 0: elastic)"),
        "stop_smoothing": ("positive", "m", "length of the smooth contact onset (default "
                                            "0.2 mm)"),
        "max_disc_deflection": ("positive", "m", "largest deflection of each disc from free "
                                                 "the construction allows (default 2 h0)"),
    },
    # the wheelsets as bodies on Hertzian wheel-rail contacts (a run with wheelsets = true)
    "wheelset": {
        "mass": ("positive", "kg", "unsprung mass of one wheelset m_w, with its axle boxes "
                                   "(default 1900)"),
        "wheel_radius": ("positive", "m", "wheel rolling radius R (default 0.43)"),
        "contact_coefficient": ("positive", "N/m^1.5", "Hertz coefficient C_H of one wheel's "
                                                       "contact, F = C_H delta^1.5 (default "
                                                       "from R, Zhai's worn tread)"),
    },
}
#: (section, key) -> (low, high): the range of values a railway vehicle can have, in the key's
#: unit. A value outside is a unit or typing mistake (tonnes for kg, mm for m), not a study:
#: e.g. a car body of 1e300 kg removes its mode from the model, 1e-300 kg empties it.
#: Car bodies weigh 10-80 t (up to ~130 t for a loaded heavy-haul wagon), bogie frames 1-8 t,
#: suspensions 1e4-1e7 N/m; the ranges are an order of magnitude or more wider.
PLAUSIBLE_RANGES: dict[tuple[str, str], tuple[float, float]] = {
    ("car_body", "mass"): (1.0e3, 3.0e5),
    ("car_body", "pitch_inertia"): (1.0e3, 1.0e9),
    ("car_body", "bogie_half_spacing"): (0.5, 30.0),
    ("bogie", "mass"): (50.0, 5.0e4),
    ("bogie", "pitch_inertia"): (1.0, 1.0e6),
    ("bogie", "half_wheelbase"): (0.2, 5.0),
    ("primary", "stiffness_per_axle_box"): (0.0, 1.0e9),
    ("primary", "damping_per_axle_box"): (0.0, 1.0e7),
    ("secondary", "stiffness_per_side"): (0.0, 1.0e9),
    ("secondary", "damping_per_side"): (0.0, 1.0e7),
    ("absorber", "mass"): (1.0, 2.0e5),
    ("absorber", "pitch_inertia"): (1.0e-3, 1.0e8),
    ("absorber", "stiffness_per_support"): (0.0, 1.0e9),
    ("absorber", "damping_per_support"): (0.0, 1.0e7),
    ("absorber", "stiffness_per_side"): (0.0, 1.0e9),
    ("absorber", "damping_per_side"): (0.0, 1.0e7),
    ("absorber", "half_support_span"): (0.01, 30.0),
    ("absorber", "working_range"): (1.0e-4, 0.5),
    ("wheelset", "mass"): (100.0, 1.0e4),
    ("wheelset", "wheel_radius"): (0.1, 1.0),
    ("wheelset", "contact_coefficient"): (1.0e9, 1.0e13),
    **{("equipment", key): bounds for key, bounds in EQUIPMENT_RANGES.items()},
    ("car_body", "length"): (3.0, 60.0),
}
#: The ``[absorber]`` keys with two spellings: (new, old); a file gives one of each pair.
ABSORBER_KEY_ALIASES = (("stiffness_per_support", "stiffness_per_side"),
                        ("damping_per_support", "damping_per_side"))
_OPTIONAL_SECTIONS = {"meta", "absorber", "hslds_mount", "wheelset"}
_OPTIONAL_KEYS = {("meta", k) for k in SCHEMA["meta"]} | {
    ("absorber", "isolator"), ("absorber", "mounts"), ("absorber", "working_range"),
    ("absorber", "stiffness_per_support"), ("absorber", "damping_per_support"),
    ("absorber", "stiffness_per_side"), ("absorber", "damping_per_side"),
    ("car_body", "length"), ("car_body", "bending_stiffness"),
    ("car_body", "bending_damping_ratio"), ("car_body", "bending_modes")} | {
    ("hslds_mount", k) for k in ("youngs_modulus", "poisson_ratio", "preload_deflection",
                                 "seat_height", "bump_stop_damping", "rebound_stop_free_play",
                                 "rebound_stop_damping", "stop_smoothing",
                                 "max_disc_deflection")} | {
    ("wheelset", k) for k in SCHEMA["wheelset"]}
#: Default modal damping ratio of the car body's bending modes (welded aluminium/steel car
#: bodies measure 1-3 %).
DEFAULT_BENDING_DAMPING_RATIO = 0.02
#: Top-level entries besides the SCHEMA sections: the equipment list and its units' hardware.
LIST_SECTIONS = ("equipment", "hslds_mounts")
#: Unsprung mass of one wheelset of a high-speed trailer car (wheelset, axle boxes, brake
#: discs), kg.
DEFAULT_WHEELSET_MASS = 1900.0
#: Rolling radius of a new high-speed wheel (860 mm diameter), m.
DEFAULT_WHEEL_RADIUS = 0.43


def hertz_coefficient(wheel_radius_m: float) -> float:
    """Hertz coefficient C_H (N/m^1.5) of one wheel on the rail, F = C_H δ^1.5.

    Zhai's constant for a worn (LM) tread on a 60 kg/m rail, G = 4.57 R^-0.149 × 10⁻⁸ m/N^(2/3)
    with R the wheel radius in m, gives δ = G F^(2/3), i.e. C_H = G^-3/2 (8.5e10 N/m^1.5 for
    R = 0.43 m; W. Zhai, Vehicle–Track Coupled Dynamics, 2020).
    """
    g = 4.57e-8 * float(wheel_radius_m) ** -0.149
    return g ** -1.5


@dataclass(frozen=True)
class CarBody:
    """Car body: ``mass`` m_b (kg), ``pitch_inertia`` J_b (kg m^2), ``bogie_half_spacing``
    l_b (m).

    Flexible body (``bending_modes`` > 0): a uniform free-free Euler-Bernoulli beam of
    ``length`` L (m) and ``bending_stiffness`` EI (N m^2) adds that many bending modes, each
    with modal damping ratio ``bending_damping_ratio``; the rigid bounce and pitch keep m_b and
    J_b as given. ``bending_modes = 0`` (default) is the rigid body.
    """

    mass: float
    pitch_inertia: float
    bogie_half_spacing: float
    length: float | None = None
    bending_stiffness: float | None = None
    bending_damping_ratio: float = DEFAULT_BENDING_DAMPING_RATIO
    bending_modes: int = 0

    @property
    def is_flexible(self) -> bool:
        """True when the car body has bending modes."""
        return self.bending_modes > 0

    def to_dict(self) -> dict:
        """The ``[car_body]`` table; the flexible-body keys only where they were given."""
        out = {"mass": self.mass, "pitch_inertia": self.pitch_inertia,
               "bogie_half_spacing": self.bogie_half_spacing}
        for key in ("length", "bending_stiffness"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        if self.bending_damping_ratio != DEFAULT_BENDING_DAMPING_RATIO or self.bending_modes:
            out["bending_damping_ratio"] = self.bending_damping_ratio
        if self.bending_modes:
            out["bending_modes"] = self.bending_modes
        return out


@dataclass(frozen=True)
class Bogie:
    """Bogie frame (each of two): ``mass`` m_t (kg), ``pitch_inertia`` J_t (kg m^2),
    ``half_wheelbase`` l_w (m)."""

    mass: float
    pitch_inertia: float
    half_wheelbase: float


@dataclass(frozen=True)
class Suspension:
    """A suspension stage; ``stiffness`` (N/m) and ``damping`` (N s/m) are per axle box
    (primary) or per side (secondary), i.e. half the planar value (docs/theory.md §1)."""

    stiffness: float
    damping: float


@dataclass(frozen=True)
class MountHardware:
    """One HSLDS mount as built (the ``[hslds_mount]`` section, SI; keys as in the file).

    Plain numbers; :func:`rail_mbs.isolator.design.design_hslds_mounts` turns them into the
    mount's force law. ``None`` marks an optional key that was not given."""

    outer_diameter: float
    inner_diameter: float
    thickness: float
    free_height: float
    series: int
    parallel: int
    rubber_stiffness: float
    bump_stop_deflection: float
    bump_stop_stiffness: float
    rebound_stop_stiffness: float
    preload_deflection: float | None = None
    seat_height: float | None = None
    youngs_modulus: float | None = None
    poisson_ratio: float | None = None
    bump_stop_damping: float = 0.0
    rebound_stop_free_play: float = 0.0
    rebound_stop_damping: float = 0.0
    stop_smoothing: float | None = None
    max_disc_deflection: float | None = None

    def to_dict(self) -> dict:
        """The section as a TOML-shaped mapping (keys not given left out)."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


@dataclass(frozen=True)
class Wheelset:
    """The wheelsets when they are bodies (a run with wheelsets): ``mass`` m_w (kg) of each,
    ``wheel_radius`` R (m), and the ``contact_coefficient`` C_H (N/m^1.5) of each of its two
    wheel-rail contacts (None: :func:`hertz_coefficient` of R)."""

    mass: float = DEFAULT_WHEELSET_MASS
    wheel_radius: float = DEFAULT_WHEEL_RADIUS
    contact_coefficient: float | None = None

    @property
    def hertz_coefficient(self) -> float:
        """C_H of one wheel, N/m^1.5: the given one, or Zhai's from the wheel radius."""
        return self.contact_coefficient if self.contact_coefficient is not None \
            else hertz_coefficient(self.wheel_radius)

    def to_dict(self) -> dict:
        """The ``[wheelset]`` table (keys not given left out)."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


#: The short form's unit (``[absorber]``) is an :class:`EquipmentUnit` like every other.
Absorber = EquipmentUnit


@dataclass(frozen=True)
class Vehicle:
    """A validated vehicle definition (SI). Build with :meth:`load` or :meth:`from_dict`.

    ``equipment``: the under-frame units (:class:`EquipmentUnit`) in file order, from
    ``[[equipment]]`` or the short form ``[absorber]`` (one unit named ``absorber`` at the
    centre); empty for the bare car. ``hslds_mount``: the short form's ``[hslds_mount]``
    hardware; ``hslds_mounts``: ``(name, hardware)`` pairs of the ``[hslds_mounts.<name>]``
    tables (:meth:`mount_hardware` answers for either form).
    """

    name: str
    car_body: CarBody
    bogie: Bogie
    primary: Suspension
    secondary: Suspension
    equipment: tuple = ()
    source: str = ""
    description: str = ""
    path: str = ""
    hslds_mount: MountHardware | None = None
    wheelset: Wheelset = Wheelset()
    hslds_mounts: tuple = ()

    # ---------------------------------------------------------------- construction
    @classmethod
    def load(cls, name_or_path: str | Path | None = None) -> "Vehicle":
        """Load a vehicle by name (``models/<name>.toml``) or path; default ``crh-trailer``."""
        path = resolve_model_path(name_or_path or "crh-trailer")
        data = load_toml(path, VehicleFileError)
        return cls.from_dict(data, origin=str(path))

    @classmethod
    def from_dict(cls, data: dict, origin: str = "<dict>") -> "Vehicle":
        """Validate a parsed vehicle mapping; raise :class:`VehicleFileError` listing every problem."""
        errors = _validate(data, origin)
        if errors:
            raise VehicleFileError("; ".join(errors) if len(errors) < 2 else
                                   f"{len(errors)} problems: " + "; ".join(errors))
        cb, bg, pr, se = (data[s] for s in ("car_body", "bogie", "primary", "secondary"))
        meta = data.get("meta", {})
        if "absorber" in data:
            equipment = (unit_from_table(data["absorber"], short_form=True),)
        else:
            equipment = tuple(unit_from_table(t) for t in data.get("equipment", ()))
        return cls(
            name=meta.get("name", Path(origin).stem),
            car_body=CarBody(
                float(cb["mass"]), float(cb["pitch_inertia"]), float(cb["bogie_half_spacing"]),
                None if "length" not in cb else float(cb["length"]),
                None if "bending_stiffness" not in cb else float(cb["bending_stiffness"]),
                float(cb.get("bending_damping_ratio", DEFAULT_BENDING_DAMPING_RATIO)),
                int(cb.get("bending_modes", 0))),
            bogie=Bogie(float(bg["mass"]), float(bg["pitch_inertia"]), float(bg["half_wheelbase"])),
            primary=Suspension(float(pr["stiffness_per_axle_box"]), float(pr["damping_per_axle_box"])),
            secondary=Suspension(float(se["stiffness_per_side"]), float(se["damping_per_side"])),
            equipment=equipment,
            source=meta.get("source", ""),
            description=meta.get("description", ""),
            path=origin,
            hslds_mount=_mount_hardware(data.get("hslds_mount")),
            wheelset=Wheelset(**{k: float(v) for k, v in data.get("wheelset", {}).items()}),
            hslds_mounts=tuple((name, _mount_hardware(table)) for name, table
                               in data.get("hslds_mounts", {}).items()),
        )

    def to_dict(self) -> dict:
        """The vehicle as a TOML-shaped mapping (round-trips through :meth:`from_dict`).

        The short form stays ``[absorber]`` with its historical key names, so the digest of
        a vehicle does not depend on which spelling its file used."""
        out = {
            "meta": {"name": self.name, "description": self.description, "source": self.source},
            "car_body": self.car_body.to_dict(),
            "bogie": dataclasses.asdict(self.bogie),
            "primary": {"stiffness_per_axle_box": self.primary.stiffness,
                        "damping_per_axle_box": self.primary.damping},
            "secondary": {"stiffness_per_side": self.secondary.stiffness,
                          "damping_per_side": self.secondary.damping},
        }
        if self.is_short_form:
            out["absorber"] = self.equipment[0].to_dict()
        elif self.equipment:
            out["equipment"] = [unit.to_dict() for unit in self.equipment]
        if self.hslds_mount is not None:
            out["hslds_mount"] = self.hslds_mount.to_dict()
        if self.hslds_mounts:
            out["hslds_mounts"] = {name: hw.to_dict() for name, hw in self.hslds_mounts}
        if self.wheelset != Wheelset():   # the defaults are left out (digests stay as they were)
            out["wheelset"] = self.wheelset.to_dict()
        return out

    @property
    def digest(self) -> str:
        """SHA-256 (hex) of the vehicle's physical data (every section but ``meta``): two
        vehicles with the same digest give the same results, whatever their names."""
        physical = {k: v for k, v in self.to_dict().items() if k != "meta"}
        text = json.dumps(physical, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    def with_overrides(self, overrides: dict) -> "Vehicle":
        """A copy with dotted keys replaced, e.g. ``{"absorber.stiffness_per_support": 5e4}``
        or, for a unit of the equipment list, ``{"equipment.converter_front.position": 3.0}``.

        The result is validated like a file; a misspelt key is an error with a suggestion.
        Its name says what changed, e.g. ``crh-trailer (absorber.stiffness_per_side = 5e+04)``
        (only values that differ from this vehicle's; the name is kept when none does), so two
        variants in one plot or table can be told apart. ``absorber.stiffness_per_support`` and
        its old name ``absorber.stiffness_per_side`` (so too the damping) set the same value;
        on an ``[[equipment]]`` list ``absorber.<key>`` sets the key of :attr:`absorber`.
        """
        check_overrides(overrides)
        data = self.to_dict()
        changed = []
        for dotted, value in overrides.items():
            table, key = self._override_target(data, str(dotted))
            if table.get(key) != value:
                shown = f"{value:.6g}" if isinstance(value, float) else f"{value}"
                changed.append(f"{dotted} = {shown}")
            table[key] = value
        if changed:
            data["meta"]["name"] = f"{self.name} ({', '.join(changed)})"
        return Vehicle.from_dict(data, origin=f"{self.path or self.name} (with overrides)")

    def _override_target(self, data: dict, dotted: str) -> tuple[dict, str]:
        """The table of ``data`` (a :meth:`to_dict` mapping) an override key writes, and the
        key in it; raises :class:`VehicleFileError` for a key that names nothing here."""
        section, _, key = dotted.partition(".")
        if section == "equipment":
            name, _, key = key.partition(".")
            units = {t["name"]: t for t in data.get("equipment", ())}
            if name not in units:
                raise VehicleFileError(
                    f"override '{dotted}': this vehicle has no equipment unit '{name}'"
                    f"{closest(name, units)} (units: {', '.join(units) or 'none'})")
            if key not in EQUIPMENT_SCHEMA or key == "name":
                raise VehicleFileError(f"override '{dotted}': not a key of an equipment unit"
                                       f"{closest(key, EQUIPMENT_SCHEMA)}")
            return units[name], key
        if section not in SCHEMA or not key:
            raise VehicleFileError(
                f"override '{dotted}': not a vehicle parameter (use section.key, or "
                f"equipment.<unit>.key; sections: {', '.join(SCHEMA)}){closest(section, SCHEMA)}")
        if section == "absorber" and "absorber" not in data:   # the list: its primary unit
            table, unit_key = absorber_override_target(data, key, self.absorber)
            if table is None:
                raise VehicleFileError(f"override '{dotted}': this vehicle has no absorber")
            return table, unit_key
        if section == "hslds_mount" and "hslds_mount" not in data:
            units = data.get("hslds_mounts", {})   # the list: its absorber's hardware
            if self.absorber is not None and self.absorber.name in units:
                return units[self.absorber.name], key
            raise VehicleFileError(
                f"override '{dotted}': this vehicle has no [hslds_mount] section (its mount "
                "is designed automatically; freeze it with `rail-mbs isolator design ... "
                "--toml`)")
        table = data.setdefault(section, {})
        if section == "absorber":   # one spelling per value: the other one goes
            for new, old in ABSORBER_KEY_ALIASES:
                if key in (new, old):
                    table.pop(old if key == new else new, None)
        return table, key

    def without_absorber(self) -> "Vehicle":
        """The bare car: every unit and its suspension removed, their mass not added elsewhere."""
        return dataclasses.replace(self, equipment=(), hslds_mount=None, hslds_mounts=())

    def without_unit(self, name: str) -> "Vehicle":
        """Without equipment unit ``name`` and its mounts (the main system the unit acts on)."""
        self.unit(name)   # a clear error for a name the vehicle has not
        short = self.is_short_form
        return dataclasses.replace(
            self, equipment=tuple(u for u in self.equipment if u.name != name),
            hslds_mount=None if short else self.hslds_mount,
            hslds_mounts=tuple((n, hw) for n, hw in self.hslds_mounts if n != name))

    def with_isolator(self, kind: str, unit: str | None = None) -> "Vehicle":
        """A copy with every unit's isolator kind (``"linear"`` or ``"hslds"``) replaced, or
        only that of the unit named ``unit``."""
        check_choice("isolator", kind, ISOLATOR_KINDS, VehicleFileError)
        chosen = [u for u in self.equipment if unit is None or u.name == unit]
        if kind == "hslds":
            for unit in chosen:
                if unit.stiffness_per_support == 0:
                    key = "absorber.stiffness_per_support" if unit.short_form \
                        else f"equipment.{unit.name}.stiffness_per_support"
                    raise VehicleFileError(
                        f"{self.path or self.name}: {key} = 0: an HSLDS mount (isolator "
                        "'hslds') is designed for a positive stiffness")
        return dataclasses.replace(self, equipment=tuple(
            dataclasses.replace(u, isolator=kind) if u in chosen else u for u in self.equipment))

    def hslds_case(self) -> tuple["Vehicle", str | None]:
        """(vehicle, isolator argument) of a single-unit HSLDS study: every unit on HSLDS
        mounts for one unit; with several, only :attr:`absorber` (stiff mounts of other units,
        e.g. 8 Hz converters, admit no HSLDS design), the others as in the file."""
        if len(self.equipment) <= 1:
            return self, "hslds"
        return self.with_isolator("hslds", unit=self.absorber.name), None

    # ---------------------------------------------------------------- equipment
    is_short_form = property(lambda self: len(self.equipment) == 1 and self.equipment[0].short_form,
                             doc="True for the ``[absorber]`` short form (one centred unit).")

    @property
    def absorber(self) -> EquipmentUnit | None:
        """The unit that single-unit studies use: the only one, or the heaviest of several
        (the first of equal ones); None for the bare car."""
        if not self.equipment:
            return None
        return max(self.equipment, key=lambda unit: unit.mass)

    def unit(self, name: str) -> EquipmentUnit:
        """The equipment unit called ``name`` (VehicleFileError naming the units if none)."""
        for unit in self.equipment:
            if unit.name == name:
                return unit
        names = [u.name for u in self.equipment]
        raise VehicleFileError(f"{self.path or self.name}: no equipment unit '{name}'"
                               f"{closest(name, names)} (units: {', '.join(names) or 'none'})")

    def mount_hardware(self, name: str) -> MountHardware | None:
        """The HSLDS hardware of unit ``name`` as built: ``[hslds_mounts.<name>]``, or the
        short form's ``[hslds_mount]``; None when its mounts are designed automatically."""
        if self.is_short_form and name == self.equipment[0].name:
            return self.hslds_mount
        return dict(self.hslds_mounts).get(name)

    warnings = property(lambda self: support_overlaps(self.equipment),
                        doc="What the file allows but an engineer should look at.")

    # ---------------------------------------------------------------- geometry
    @property
    def has_absorber(self) -> bool:
        """True when the vehicle carries equipment (the 8-DOF vehicle of the short form)."""
        return bool(self.equipment)

    @property
    def wheel_positions_m(self) -> tuple[float, float, float, float]:
        """Wheelset positions in the car-body frame, x forward, front to back (w1..w4), m."""
        lb, lw = self.car_body.bogie_half_spacing, self.bogie.half_wheelbase
        return (lb + lw, lb - lw, -lb + lw, -lb - lw)

    @property
    def wheel_lags_m(self) -> tuple[float, ...]:
        """Distance of each wheelset behind the leading one, d_i = x_w1 - x_wi, m."""
        x = self.wheel_positions_m
        return tuple(x[0] - xi for xi in x)


def _validate(data: dict, origin: str) -> list[str]:
    errors: list[str] = []
    if not isinstance(data, dict):
        return [f"{origin}: a vehicle file must be a TOML table"]
    known = tuple(SCHEMA) + LIST_SECTIONS
    for section in data:
        if section not in known:
            what = f"section [{section}]" if isinstance(data[section], dict) \
                else f"top-level key '{section}'"
            errors.append(f"{origin}: unknown {what}{closest(section, known)}; sections: "
                          f"{', '.join(known)}")
    for section, keys in SCHEMA.items():
        table = data.get(section)
        if table is None:
            if section not in _OPTIONAL_SECTIONS:
                errors.append(f"{origin}: missing section [{section}]")
            continue
        errors += _check_table(table, section, keys, origin)
    errors += _check_absorber_spelling(data, origin)
    unit_names = []
    if "equipment" in data:
        list_errors, unit_names = check_equipment_list(data["equipment"], origin)
        errors += list_errors
        if "absorber" in data:
            errors.append(f"{origin}: give either [absorber] (one unit at the car body centre) "
                          "or [[equipment]], not both")
    if not errors:
        errors += _check_flexible_body(data, origin) + _check_supports_on_body(data, origin)
    return errors + _check_mount_section(data, origin) + _check_unit_mounts(data, origin,
                                                                            unit_names)


def _check_table(table, section: str, keys: dict, origin: str) -> list[str]:
    """Every key of one table against its rules: unknown, missing, value and range."""
    if not isinstance(table, dict):
        return [f"{origin}: [{section}] must be a table"]
    schema_section = section.split(".")[0]   # hslds_mounts.<name> has [hslds_mount]'s rules
    schema_section = "hslds_mount" if schema_section == "hslds_mounts" else schema_section
    errors = []
    for key in table:
        if key not in keys:
            errors.append(f"{origin}: unknown key {section}.{key}{closest(key, keys)}")
    for key, (rule, unit, meaning) in keys.items():
        where = f"{origin}: {section}.{key}"
        if key not in table:
            if (schema_section, key) not in _OPTIONAL_KEYS:
                errors.append(f"{where} is missing ({meaning}, {unit})")
            continue
        value = table[key]
        message = _check_value(rule, value, unit) or \
            range_message(PLAUSIBLE_RANGES.get((schema_section, key)), value, unit)
        if message:
            errors.append(f"{where} = {value!r}: {message}")
    return errors


def _check_absorber_spelling(data: dict, origin: str) -> list[str]:
    """``[absorber]`` gives each of k_e and c_e once, by its new name or its old one; an HSLDS
    absorber needs a positive stiffness."""
    absorber = data.get("absorber")
    if not isinstance(absorber, dict):
        return []
    errors = []
    for new, old in ABSORBER_KEY_ALIASES:
        given = [k for k in (new, old) if k in absorber]
        if len(given) != 1:
            rule, unit, meaning = SCHEMA["absorber"][new]
            errors.append(f"{origin}: absorber.{new} " + (
                "is missing" if not given else f"and its old name absorber.{old} are both "
                "given (give one)") + f" ({meaning}, {unit})")
    key = "stiffness_per_support" if "stiffness_per_support" in absorber else "stiffness_per_side"
    if absorber.get("isolator") == "hslds" and absorber.get(key) == 0:
        errors.append(f"{origin}: absorber.{key} = 0: an HSLDS mount "
                      "(absorber.isolator = 'hslds') is designed for a positive stiffness")
    return errors


def _check_flexible_body(data: dict, origin: str) -> list[str]:
    """A flexible car body needs its length and EI, and the bogies on the beam."""
    cb = data["car_body"]
    if not cb.get("bending_modes", 0):
        return []
    errors = [f"{origin}: car_body.{key} is missing ({SCHEMA['car_body'][key][2]}, "
              f"{SCHEMA['car_body'][key][1]}): car_body.bending_modes = {cb['bending_modes']} "
              "makes the car body a beam" for key in ("length", "bending_stiffness")
              if key not in cb]
    if errors:
        return errors
    errors += check_first_bending(cb, origin)
    half = 0.5 * cb["length"]
    if cb["bogie_half_spacing"] > half:
        errors.append(f"{origin}: car_body.bogie_half_spacing = {cb['bogie_half_spacing']!r} "
                      f"lies beyond the car body's end (car_body.length / 2 = {half:g} m): "
                      "every attachment must be on the beam")
    return errors


def _check_supports_on_body(data: dict, origin: str) -> list[str]:
    """Both supports of every unit within the car body: ±``car_body.length``/2 when given,
    else within the bogie centres ± 5 m."""
    extent, what = support_extent_m(data["car_body"])
    if isinstance(data.get("absorber"), dict):
        units = [("absorber.half_support_span", 0.0, data["absorber"]["half_support_span"])]
    else:
        units = [(f"equipment.{t['name']}.position", t["position"], t["half_support_span"])
                 for t in data.get("equipment", ())]
    errors = []
    for key, position, span in units:
        for side, x in (("front", position + span), ("rear", position - span)):
            if abs(x) > extent + 1e-12:
                errors.append(f"{origin}: {key}: the {side} support at x = {x:+g} m lies "
                              f"beyond the car body's end ({what} = {extent:g} m): every "
                              "support must be on the car body")
    return errors


def _mount_hardware(table: dict | None) -> MountHardware | None:
    if table is None:
        return None
    fields = {f.name for f in dataclasses.fields(MountHardware)}
    return MountHardware(**{k: (int(v) if k in ("series", "parallel") else float(v))
                            for k, v in table.items() if k in fields})


def _preload_rule(table: dict, section: str, origin: str) -> list[str]:
    """Rules across a mount table's keys: one of preload_deflection/seat_height; d < D."""
    given = [k for k in ("preload_deflection", "seat_height") if k in table]
    errors = [] if len(given) == 1 else [
        f"{origin}: {section}: give exactly one of preload_deflection and seat_height "
        f"(got {', '.join(given) or 'neither'})"]
    d, D = table.get("inner_diameter"), table.get("outer_diameter")
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (d, D)) and d >= D:
        errors.append(f"{origin}: {section}.inner_diameter = {d:g} m: must be smaller than "
                      f"{section}.outer_diameter = {D:g} m (an annular disc)")
    return errors


def _check_mount_section(data: dict, origin: str) -> list[str]:
    """Rules across keys of [hslds_mount]: it needs [absorber], and exactly one of
    preload_deflection and seat_height."""
    table = data.get("hslds_mount")
    if not isinstance(table, dict):
        return []
    errors = []
    if "absorber" not in data:
        errors.append(f"{origin}: [hslds_mount] needs an [absorber] section (the mounts carry it)"
                      + ("; the units of [[equipment]] take [hslds_mounts.<name>]"
                         if "equipment" in data else ""))
    return errors + _preload_rule(table, "hslds_mount", origin)


def _check_unit_mounts(data: dict, origin: str, unit_names) -> list[str]:
    """``[hslds_mounts.<name>]``: one table per unit of the list, each with the
    ``[hslds_mount]`` keys and rules."""
    mounts = data.get("hslds_mounts")
    if mounts is None:
        return []
    if not isinstance(mounts, dict):
        return [f"{origin}: hslds_mounts must hold one table per unit, [hslds_mounts.<name>]"]
    errors = []
    for name, table in mounts.items():
        section = f"hslds_mounts.{name}"
        if name not in unit_names:
            errors.append(f"{origin}: [{section}]: no equipment unit '{name}'"
                          f"{closest(str(name), unit_names)} (units: "
                          f"{', '.join(unit_names) or 'none'})")
        errors += _check_table(table, section, SCHEMA["hslds_mount"], origin)
        if isinstance(table, dict):
            errors += _preload_rule(table, section, origin)
    return errors


def _check_value(rule: str, value, unit: str) -> str | None:
    if rule == "bending_modes":
        if isinstance(value, bool) or not isinstance(value, int) or not \
                0 <= value <= MAX_BENDING_MODES:
            return f"must be an integer from 0 (rigid body) to {MAX_BENDING_MODES}"
        return None
    return check_value(rule, value, unit)
