"""Under-frame equipment units: the ``[[equipment]]`` list of a vehicle file, and its rules.

Each unit is a rigid body in bounce and pitch (``mass`` m_i, ``pitch_inertia`` J_i) whose centre
is at body-local ``position`` x_i (m, forward positive) under the car body, on two supports at
x_i ± ``half_support_span`` l_i. ``stiffness_per_support`` k_i and ``damping_per_support`` c_i
are all the mounts of one support together (both sides of the vehicle lumped). ``isolator``,
``mounts`` and ``working_range`` choose and size the mounts of the nonlinear model, as for the
short form below; a unit's HSLDS hardware, when frozen, is the vehicle file's
``[hslds_mounts.<name>]`` table (the ``[hslds_mount]`` keys).

The interface every engine uses (:class:`EquipmentUnit`, ``Vehicle.equipment`` in file order):

* DOFs ``z_<name>``, ``theta_<name>`` (:attr:`EquipmentUnit.dof_names`), after the six vehicle
  DOFs, unit after unit in file order, before a flexible body's bending coordinates;
* a body named ``<name>`` centred at ``position``;
* two support elements ``<name> front`` (at x_i + l_i) and ``<name> rear`` (at x_i - l_i),
  stage ``"absorber"``, upper end the car body point, lower end the unit point
  (:attr:`EquipmentUnit.support_names`, :attr:`EquipmentUnit.support_positions_m`);
* modes named ``"<name> bounce"`` and ``"<name> pitch"``.

The short form ``[absorber]`` is one unit named ``absorber`` at position 0 (``short_form``): it
keeps the historical DOF names ``z_e``, ``theta_e``; its body, supports (``absorber front``,
``absorber rear``) and modes (``absorber bounce``) already follow the rules above.

This module holds the value rules shared by every section of a vehicle file
(:func:`check_value`, :func:`range_message`), so that the list and the tables are checked alike.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from ..errors import closest

__all__ = ["EquipmentUnit", "EQUIPMENT_SCHEMA", "EQUIPMENT_RANGES", "EQUIPMENT_REQUIRED",
           "ISOLATOR_KINDS", "UNIT_NAME_PATTERN", "RESERVED_UNIT_NAMES", "check_value",
           "range_message", "check_equipment_list", "support_overlaps", "unit_from_table",
           "support_extent_m", "DEFAULT_MOUNTS", "DEFAULT_WORKING_RANGE",
           "EXCITATION_RANGE_HZ", "check_unit_source",
           "UNIT_ISOLATOR_KINDS"]

ISOLATOR_KINDS = ("linear", "hslds")
#: A unit of the equipment list may also take the three-element mount (linear, rate-dependent).
UNIT_ISOLATOR_KINDS = ISOLATOR_KINDS + ("three-element",)
#: The analysed frequency range of the linear routes, Hz: a unit's excitation lies inside it.
EXCITATION_RANGE_HZ = (0.0, 40.0)
#: Isolators in all per unit when a file does not say (two at each support).
DEFAULT_MOUNTS = 4
#: HSLDS design requirement when a file does not say, m (the isolator design default).
DEFAULT_WORKING_RANGE = 0.015
UNIT_NAME_PATTERN = re.compile(r"[a-z0-9_-]+")
#: Names a unit may not take: the vehicle's own bodies, and names whose DOFs (``z_<name>``)
#: would be the car body's or a bogie's.
RESERVED_UNIT_NAMES = ("car_body", "bogie_1", "bogie_2", "b", "t1", "t2")

# key -> (rule, unit, meaning), rules as in the vehicle sections.
EQUIPMENT_SCHEMA: dict[str, tuple[str, str, str]] = {
    "name": ("unit_name", "", "unique, [a-z0-9_-]+: names the unit's DOFs, modes, outputs, "
                              "metrics and override keys"),
    "mass": ("positive", "kg", "unit mass m_i"),
    "pitch_inertia": ("positive", "kg m^2", "unit pitch inertia J_i"),
    "position": ("number", "m", "body-local x of the unit's centre, forward positive"),
    "half_support_span": ("positive", "m", "supports at position +/- this span, l_i"),
    "stiffness_per_support": ("nonnegative", "N/m", "k_i, all the mounts of one support"),
    "damping_per_support": ("nonnegative", "N s/m", "c_i, all the mounts of one support"),
    "isolator": ("unit_isolator", "", "'linear', 'hslds' (nonlinear model only) or "
                                 "'three-element' (k parallel to k2 in series with c2)"),
    "mounts": ("mounts", "", "number of isolators of this unit, an even number >= 2"),
    "working_range": ("positive", "m", "HSLDS design: amplitude of relative motion over which "
                                       "the mount stiffness stays within +/-20 %"),
    "series_stiffness_per_support": ("positive", "N/m", "k2 of a three-element mount, in "
                                                         "series with its damper c2"),
    "series_damping_per_support": ("nonnegative", "N s/m", "c2 of a three-element mount"),
    "excitation_amplitude": ("nonnegative", "N", "amplitude F of the unit's own harmonic "
                                                 "force F sin(2 pi f t) on its bounce"),
    "excitation_frequency": ("positive", "Hz", "frequency f of that force"),
}
EQUIPMENT_REQUIRED = ("name", "mass", "pitch_inertia", "position", "half_support_span",
                      "stiffness_per_support", "damping_per_support")
#: key -> (low, high), as the vehicle's plausible ranges (a value outside is a unit mistake).
EQUIPMENT_RANGES: dict[str, tuple[float, float]] = {
    "mass": (1.0, 2.0e5),
    "pitch_inertia": (1.0e-3, 1.0e8),
    "position": (-40.0, 40.0),
    "half_support_span": (0.01, 30.0),
    "stiffness_per_support": (0.0, 1.0e9),
    "damping_per_support": (0.0, 1.0e7),
    "working_range": (1.0e-4, 0.5),
    "series_stiffness_per_support": (0.0, 1.0e11),
    "series_damping_per_support": (0.0, 1.0e7),
    "excitation_amplitude": (0.0, 1.0e6),
}


@dataclass(frozen=True)
class EquipmentUnit:
    """One under-frame equipment unit (SI): ``mass`` m_i (kg), ``pitch_inertia`` J_i (kg m^2),
    centre at body-local ``position`` x_i (m), supports at x_i ± ``half_support_span`` l_i (m),
    each with ``stiffness_per_support`` k_i (N/m) and ``damping_per_support`` c_i (N s/m);
    ``isolator`` kind, ``mounts`` (isolators in all, half per support) and the HSLDS
    ``working_range`` (m) for the nonlinear model. ``short_form``: loaded from ``[absorber]``
    (DOF names ``z_e``, ``theta_e``)."""

    name: str
    mass: float
    pitch_inertia: float
    position: float
    half_support_span: float
    stiffness_per_support: float
    damping_per_support: float
    isolator: str = "linear"
    mounts: int = DEFAULT_MOUNTS
    working_range: float = DEFAULT_WORKING_RANGE
    short_form: bool = False
    series_stiffness_per_support: float = 0.0
    series_damping_per_support: float = 0.0
    excitation_amplitude: float = 0.0
    excitation_frequency: float = 0.0

    @property
    def is_source(self) -> bool:
        """True when the unit shakes the car body with its own harmonic force."""
        return self.excitation_amplitude > 0.0

    @property
    def is_three_element(self) -> bool:
        """True for a three-element mount (k parallel to k2 in series with c2)."""
        return self.isolator == "three-element"

    def series_branch(self) -> tuple[float, float]:
        """(k2, c2) of each support's series branch (N/m, N s/m), (0, 0) without one."""
        if not self.is_three_element:
            return 0.0, 0.0
        return self.series_stiffness_per_support, self.series_damping_per_support

    # the short form's historical key names (k_e, c_e per support)
    @property
    def stiffness_per_side(self) -> float:
        """Old name of :attr:`stiffness_per_support` (it always was per support), N/m."""
        return self.stiffness_per_support

    @property
    def damping_per_side(self) -> float:
        """Old name of :attr:`damping_per_support`, N s/m."""
        return self.damping_per_support

    @property
    def dof_names(self) -> tuple[str, str]:
        """Its bounce and pitch DOF names: ``z_<name>``, ``theta_<name>`` (``z_e``,
        ``theta_e`` for the short form)."""
        return ("z_e", "theta_e") if self.short_form else (f"z_{self.name}", f"theta_{self.name}")

    @property
    def support_names(self) -> tuple[str, str]:
        """Element names of its supports, front then rear: ``<name> front``, ``<name> rear``."""
        return (f"{self.name} front", f"{self.name} rear")

    @property
    def support_positions_m(self) -> tuple[float, float]:
        """Body-local x of its supports, front (x_i + l_i) then rear (x_i - l_i), m."""
        return (self.position + self.half_support_span, self.position - self.half_support_span)

    def to_dict(self) -> dict:
        """Its ``[[equipment]]`` entry (the short form: its ``[absorber]`` table, with the
        historical key names, so a vehicle's digest does not change with the key spelling)."""
        if self.short_form:
            return {"mass": self.mass, "pitch_inertia": self.pitch_inertia,
                    "stiffness_per_side": self.stiffness_per_support,
                    "damping_per_side": self.damping_per_support,
                    "half_support_span": self.half_support_span, "isolator": self.isolator,
                    "mounts": self.mounts, "working_range": self.working_range}
        out = {"name": self.name, "mass": self.mass, "pitch_inertia": self.pitch_inertia,
               "position": self.position, "half_support_span": self.half_support_span,
               "stiffness_per_support": self.stiffness_per_support,
               "damping_per_support": self.damping_per_support, "isolator": self.isolator,
               "mounts": self.mounts, "working_range": self.working_range}
        # the optional keys only when set, so that a file without them keeps its digest
        if self.is_three_element:
            out["series_stiffness_per_support"] = self.series_stiffness_per_support
            out["series_damping_per_support"] = self.series_damping_per_support
        if self.excitation_frequency > 0.0:
            out["excitation_amplitude"] = self.excitation_amplitude
            out["excitation_frequency"] = self.excitation_frequency
        return out


def unit_from_table(table: dict, short_form: bool = False) -> EquipmentUnit:
    """An :class:`EquipmentUnit` from a validated ``[[equipment]]`` entry, or from the
    ``[absorber]`` table (``short_form``: name ``absorber``, position 0, either key spelling)."""
    if short_form:
        name, position = "absorber", 0.0
        stiffness = table.get("stiffness_per_support", table.get("stiffness_per_side"))
        damping = table.get("damping_per_support", table.get("damping_per_side"))
    else:
        name, position = table["name"], table["position"]
        stiffness, damping = table["stiffness_per_support"], table["damping_per_support"]
    return EquipmentUnit(
        str(name), float(table["mass"]), float(table["pitch_inertia"]), float(position),
        float(table["half_support_span"]), float(stiffness), float(damping),
        table.get("isolator", "linear"), int(table.get("mounts", DEFAULT_MOUNTS)),
        float(table.get("working_range", DEFAULT_WORKING_RANGE)), short_form,
        float(table.get("series_stiffness_per_support", 0.0)),
        float(table.get("series_damping_per_support", 0.0)),
        float(table.get("excitation_amplitude", 0.0)),
        float(table.get("excitation_frequency", 0.0)))


def support_extent_m(car_body: dict) -> tuple[float, str]:
    """How far from the car body centre a support may sit (m), and what sets it: half the
    ``car_body.length`` when given, else the bogie centres plus 5 m (the body's overhang)."""
    if isinstance(car_body.get("length"), (int, float)) and car_body["length"] > 0:
        return 0.5 * float(car_body["length"]), "car_body.length / 2"
    return float(car_body["bogie_half_spacing"]) + 5.0, "car_body.bogie_half_spacing + 5 m"


def check_equipment_list(items, origin: str) -> tuple[list[str], list[str]]:
    """Errors of an ``[[equipment]]`` list (every key of every unit), and the names of its
    units in file order (those with a valid name). The supports' place on the body is checked
    with the car body (:func:`support_extent_m`)."""
    if not isinstance(items, list) or not all(isinstance(t, dict) for t in items):
        return [f"{origin}: equipment must be an array of tables ([[equipment]] entries)"], []
    errors, names = [], []
    for i, table in enumerate(items):
        name = table.get("name")
        good_name = isinstance(name, str) and UNIT_NAME_PATTERN.fullmatch(name) is not None
        label = f"equipment.{name}" if good_name else f"equipment[{i}]"
        for key in table:
            if key not in EQUIPMENT_SCHEMA:
                errors.append(f"{origin}: unknown key {label}.{key}"
                              f"{closest(key, EQUIPMENT_SCHEMA)}")
        for key, (rule, unit, meaning) in EQUIPMENT_SCHEMA.items():
            if key not in table:
                if key in EQUIPMENT_REQUIRED:
                    errors.append(f"{origin}: {label}.{key} is missing ({meaning}"
                                  f"{', ' + unit if unit else ''})")
                continue
            value = table[key]
            message = check_value(rule, value, unit) or range_message(
                EQUIPMENT_RANGES.get(key), value, unit)
            if message:
                errors.append(f"{origin}: {label}.{key} = {value!r}: {message}")
        if good_name:
            if name in names:
                errors.append(f"{origin}: {label}.name = {name!r}: must be unique (two units "
                              "of that name)")
            names.append(name)
        if table.get("isolator") == "hslds" and table.get("stiffness_per_support") == 0:
            errors.append(f"{origin}: {label}.stiffness_per_support = 0: an HSLDS mount "
                          f"({label}.isolator = 'hslds') is designed for a positive stiffness")
        errors += check_unit_source(table, f"{origin}: {label}")
    return errors, names


def check_unit_source(table: dict, where: str) -> list[str]:
    """Errors of a unit's pairs of optional keys: the harmonic excitation (amplitude and
    frequency together, the frequency inside :data:`EXCITATION_RANGE_HZ`) and the three-element
    mount (its series spring and damper given exactly when ``isolator = 'three-element'``)."""
    errors = []
    given = [key in table for key in ("excitation_amplitude", "excitation_frequency")]
    if any(given) and not all(given):
        errors.append(f"{where}: give excitation_amplitude (N) and excitation_frequency (Hz) "
                      "together")
    f = table.get("excitation_frequency")
    lo, hi = EXCITATION_RANGE_HZ
    if isinstance(f, (int, float)) and not isinstance(f, bool) and f > 0 and not f <= hi:
        errors.append(f"{where}.excitation_frequency = {f!r}: beyond the analysed range "
                      f"{lo:g}-{hi:g} Hz (the frequency grid of the linear routes; must be "
                      f"> {lo:g} and <= {hi:g} Hz)")
    series = [key for key in ("series_stiffness_per_support", "series_damping_per_support")
              if key in table]
    if table.get("isolator") == "three-element":
        for key in ("series_stiffness_per_support", "series_damping_per_support"):
            if key not in table:
                errors.append(f"{where}.{key} is missing (isolator = 'three-element': k2 in "
                              "series with c2)")
    elif series:
        errors.append(f"{where}.{series[0]}: only for isolator = 'three-element'")
    return errors


def support_overlaps(units) -> list[str]:
    """Warnings for units whose support spans overlap (side by side is normal in a planar
    model, so this is no error: say it, so that a typing mistake is seen)."""
    out = []
    for i, a in enumerate(units):
        for b in units[i + 1:]:
            a_rear, a_front = sorted(a.support_positions_m)
            b_rear, b_front = sorted(b.support_positions_m)
            if a_rear <= b_front and b_rear <= a_front:
                out.append(f"equipment units '{a.name}' ({a_rear:+g} ... {a_front:+g} m) and "
                           f"'{b.name}' ({b_rear:+g} ... {b_front:+g} m) have overlapping "
                           "supports (side by side in the planar model)")
    return out


def range_message(bounds, value, unit: str) -> str | None:
    """The rule broken by a number outside its plausible range ``bounds`` = (low, high), or
    None (also when there are no bounds or the value is no number)."""
    if bounds is None or isinstance(value, bool) or not isinstance(value, (int, float)) \
            or bounds[0] <= value <= bounds[1]:
        return None
    return (f"outside the plausible range {bounds[0]:g}-{bounds[1]:g} {unit} of a railway "
            "vehicle (a unit mistake?)")


def check_value(rule: str, value, unit: str) -> str | None:
    """The rule a value of a vehicle file breaks, in words, or None.

    Rules: ``positive`` (> 0, finite), ``nonnegative`` (>= 0), ``number`` (finite), ``text``,
    ``unit_name``, ``isolator`` (``unit_isolator``: also a three-element mount), ``mounts``
    (even integer >= 2), ``count`` (integer >= 1),
    ``ratio`` (0 <= zeta < 1).
    """
    if rule == "text":
        return None if isinstance(value, str) else "must be a string"
    if rule == "unit_name":
        if not isinstance(value, str) or UNIT_NAME_PATTERN.fullmatch(value) is None:
            return "must be a name of lower-case letters, digits, '_' and '-'"
        if value in RESERVED_UNIT_NAMES:
            return f"is taken by the vehicle itself (reserved: {', '.join(RESERVED_UNIT_NAMES)})"
        return None
    if rule in ("isolator", "unit_isolator"):
        kinds = ISOLATOR_KINDS if rule == "isolator" else UNIT_ISOLATOR_KINDS
        if value not in kinds:
            return f"must be one of {', '.join(kinds)}{closest(str(value), kinds)}"
        return None
    if rule == "ratio":
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not (0.0 <= value < 1.0):
            return "must be a damping ratio, 0 <= zeta < 1 (fraction of critical)"
        return None
    if rule == "count":
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            return "must be an integer >= 1"
        return None
    if rule == "mounts":
        if isinstance(value, bool) or not isinstance(value, int) or value < 2 or value % 2:
            return "must be an even integer >= 2 (half the isolators at each support)"
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"must be a number in {unit} (SI; no unit strings)"
    if not math.isfinite(value):
        return ("must be finite (TOML reads a number beyond 1.8e308, such as 1e400, as inf)"
                if math.isinf(value) else "must be finite")
    if rule == "positive" and not value > 0:
        return f"must be positive ({unit})"
    if rule == "nonnegative" and value < 0:
        return f"must not be negative ({unit})"
    return None


#: ``absorber.<key>`` spellings that name a unit's key otherwise (the short form's old names).
ABSORBER_TO_UNIT_KEYS = {"stiffness_per_side": "stiffness_per_support",
                         "damping_per_side": "damping_per_support"}


def primary_unit_table(units: list):
    """The ``[[equipment]]`` entry single-unit studies use: the heaviest (the first of equal
    ones), as ``Vehicle.absorber``; None for no units."""
    if not units:
        return None
    return max(units, key=lambda table: table["mass"])


def absorber_override_target(data: dict, key: str, unit=None):
    """For a vehicle mapping with an ``[[equipment]]`` list, the unit table and key an
    ``absorber.<key>`` override sets: the key of ``unit`` (the vehicle's absorber before any
    override, so that a change of masses does not move the target), else of the primary unit
    (:func:`primary_unit_table`), old spellings translated; (None, key) without units."""
    units = data.get("equipment", [])
    table = next((t for t in units if t["name"] == unit.name), None) if unit is not None \
        else primary_unit_table(units)
    return table, ABSORBER_TO_UNIT_KEYS.get(key, key)
