"""The equipment units in the Exudyn model and the solve_ivp reference (docs/theory.md §7, §10).

Each unit of ``vehicle.equipment`` is one rigid body on its own two supports. What the model
needs to know about the units beyond the element list lives here, once for both routes:

* which isolator each unit's supports carry (:func:`unit_isolator_kinds`: the unit's own
  ``isolator``, or one kind given for every unit, as ``--isolator`` does), and the HSLDS
  mount of each HSLDS unit (:func:`unit_mounts`: designed from the unit's own static load
  m_i g/2 per support, or its ``[hslds_mounts.<name>]`` hardware);
* the names of its history channels (:func:`support_channel`): the body ``<name>_z``,
  ``<name>_theta``, ``<name>_acc_z``, ``<name>_acc_theta``; each support
  ``<name>_front_deflection``, ``<name>_front_force``, ... and the force the unit puts into
  the car body, ``<name>_car_body_force``. The short form ``[absorber]`` keeps today's
  names: ``absorber_z``, ... and ``isolator_front_deflection``, ``isolator_rear_force``, ...;
* what a run reports per unit (:func:`equipment_motion`).
"""

from __future__ import annotations

import math

import numpy as np

from ..checks import check_choice
from ..errors import IsolatorDesignError
from ..isolator.design import design_hslds_mounts
from ..vehicle.definition import GRAVITY, Vehicle
from ..vehicle.equipment import UNIT_ISOLATOR_KINDS

__all__ = ["unit_isolator_kinds", "unit_mounts", "model_isolator_kind", "support_channel",
           "secant_stiffness", "channel_of_support", "equipment_motion",
           "MIXED_ISOLATORS"]

#: What a model whose units carry different isolator kinds reports as its ``isolator``.
MIXED_ISOLATORS = "mixed"


def unit_isolator_kinds(vehicle: Vehicle, isolator: str | None = None) -> dict:
    """Unit name -> isolator kind (``"linear"``, ``"hslds"``, or a unit's own
    ``"three-element"``: linear elements with their series branch): ``isolator`` for every
    unit when given (it overrides each unit's own), else each unit's ``isolator``."""
    if isolator is not None:
        check_choice("isolator", isolator, UNIT_ISOLATOR_KINDS)
    if isolator == "three-element":   # linear elements (the series branches: the element list)
        isolator = "linear"
    return {unit.name: isolator or unit.isolator for unit in vehicle.equipment}


def model_isolator_kind(kinds: dict) -> str:
    """The model's ``isolator`` word: ``"none"`` without units, the one kind all units
    share (a three-element mount counts as ``"linear"``: linear elements), or
    :data:`MIXED_ISOLATORS`."""
    values = {"linear" if kind == "three-element" else kind for kind in kinds.values()}
    if not values:
        return "none"
    return values.pop() if len(values) == 1 else MIXED_ISOLATORS


def unit_mounts(vehicle: Vehicle, kinds: dict, isolator_model=None) -> tuple[dict, dict]:
    """The HSLDS mount of every HSLDS unit, and the designs made for them.

    ``kinds``: :func:`unit_isolator_kinds`. ``isolator_model``: one mount used for every
    HSLDS unit instead of its design, or a mapping unit name -> mount (units not in it are
    designed).

    Returns
    -------
    mounts : dict
        Unit name -> mount (anything with ``force_law``, ``tangent_stiffness`` and
        ``static_equilibrium``, as :class:`rail_mbs.isolator.model.HSLDSIsolator`), HSLDS
        units only.
    designs : dict
        Unit name -> :class:`rail_mbs.isolator.design.IsolatorDesign` of the units whose
        mount was designed (or built from their hardware) here.
    """
    given = isolator_model if isinstance(isolator_model, dict) else {}
    mounts, designs = {}, {}
    for unit in vehicle.equipment:
        if kinds.get(unit.name) != "hslds":
            continue
        if isolator_model is not None and not isinstance(isolator_model, dict):
            mounts[unit.name] = isolator_model
        elif unit.name in given:
            mounts[unit.name] = given[unit.name]
        else:
            try:
                designs[unit.name] = design_hslds_mounts(vehicle, unit.name)
            except IsolatorDesignError as exc:   # say which unit, when there are several
                if unit.short_form:
                    raise
                raise IsolatorDesignError(f"equipment unit '{unit.name}': {exc}") from None
            mounts[unit.name] = designs[unit.name].isolator
    return mounts, designs


def secant_stiffness(unit, mount) -> float | None:
    """A support's secant stiffness at its HSLDS equilibrium, ``(m_i g/2)/u_eq`` (N/m): it
    carries the support's exact static force there (None when u_eq is not positive)."""
    u_eq = float(mount.static_equilibrium(unit.mass * GRAVITY / unit.mounts))
    return unit.mass * GRAVITY / 2.0 / u_eq if u_eq > 0.0 else None


def support_channel(unit, side: str) -> str:
    """Prefix of a support's history channels: ``<name>_<side>`` (``side`` "front" or
    "rear"); the short form's ``isolator_<side>``."""
    return f"isolator_{side}" if unit.short_form else f"{unit.name}_{side}"


def channel_of_support(support: dict) -> str:
    """The channel prefix of a support as a result records it (its ``to_json``:
    ``<unit>_front``, ``isolator_front``, ...); a result written before supports said it:
    ``isolator_<side>``."""
    return support.get("channel") or f"isolator_{support['name'].split()[-1]}"


def equipment_motion(result, discard_s: float | None = None) -> list:
    """Per equipment unit of a run (file order): how it moved and what it put into the car body.

    ``result``: a :class:`rail_mbs.mbs.result.SimulationResult`; ``discard_s`` its run-in
    (default :meth:`~rail_mbs.mbs.result.SimulationResult.default_discard_s`).

    Returns
    -------
    list of dict
        ``name``, ``supports`` (its support names), the RMS of its bounce and pitch
        accelerations after the run-in (``acceleration_rms_m_s2``,
        ``pitch_acceleration_rms_rad_s2``) and its largest |bounce acceleration| after the
        transient start (``acceleration_peak_m_s2``); per support (``{"front": .., "rear":
        ..}``) the relative travel, RMS of u − u_static and its largest magnitude in the
        transient window (``travel_rms_m``, ``travel_max_m``), and the support force about
        its static value m_i g/2, RMS and largest (``support_force_rms_n``,
        ``support_force_amplitude_n``); the force it puts into the car body (both supports)
        about m_i g, ``body_force_rms_n`` and ``body_force_amplitude_n``. NaN where the run
        has no such channel.
    """
    discard = result.default_discard_s() if discard_s is None else float(discard_s)
    after = int(round(discard * result.fs_hz))
    transient = int(round(result.transient_start_s(discard) * result.fs_hz))

    def window(name, start=after):
        return result.signals[name][start:] if name in result.signals else np.zeros(0)

    units = {}
    for support in result.supports:
        units.setdefault(support.get("unit") or "absorber", []).append(support)
    motion = {m["name"]: m for m in result.isolator_motion(discard)}
    out = []
    for unit, supports in units.items():
        peak = window(f"{unit}_acc_z", transient)
        item = {"name": unit, "supports": [s["name"] for s in supports],
                "acceleration_rms_m_s2": _rms_about(window(f"{unit}_acc_z"), None),
                "pitch_acceleration_rms_rad_s2": _rms_about(window(f"{unit}_acc_theta"), None),
                "acceleration_peak_m_s2": float(np.max(np.abs(peak))) if peak.size
                else math.nan,
                "travel_rms_m": {}, "travel_max_m": {}, "support_force_rms_n": {},
                "support_force_amplitude_n": {}}
        for s in supports:
            side, moved = s["name"].split()[-1], motion.get(s["name"], {})
            item["travel_rms_m"][side] = moved.get("rms_m", math.nan)
            item["travel_max_m"][side] = moved.get("travel_max_m", math.nan)
            force = window(f"{channel_of_support(s)}_force")
            item["support_force_rms_n"][side] = _rms_about(force, s["static_load_n"])
            item["support_force_amplitude_n"][side] = _largest_about(force, s["static_load_n"])
        total = window(f"{unit}_car_body_force")
        static = sum(s["static_load_n"] for s in supports)
        item["body_force_rms_n"] = _rms_about(total, static)
        item["body_force_amplitude_n"] = _largest_about(total, static)
        out.append(item)
    return out


def _rms_about(x: np.ndarray, value) -> float:
    """RMS of x about ``value`` (None: about its mean); NaN for an empty window."""
    if not x.size:
        return math.nan
    return float(np.std(x)) if value is None else float(np.sqrt(np.mean((x - value) ** 2)))


def _largest_about(x: np.ndarray, value: float) -> float:
    """Largest |x − value|; NaN for an empty window."""
    return float(np.max(np.abs(x - value))) if x.size else math.nan
