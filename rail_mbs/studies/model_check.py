"""A vehicle checked before a run: masses, static loads and deflections, mounts, the Exudyn
static equilibrium against the linear model, the lowest modes, and warnings in plain words.

:func:`check_model` returns a :class:`ModelCheck`; ``rail-mbs model check`` prints it (or its
JSON) and exits 0 with warnings, 2 when an error makes the model unusable.

Static loads are those of the small-angle equations under gravity, ``K Z = F_g``, solved on
the element list the linear and the Exudyn model are both built from; each element's load is
``−k e`` with e its elongation (upper minus lower point), positive when it carries weight
(the absorber supports carry the equipment hung under the car body). For the symmetric
vehicle this is the hand count m g / k per level: a primary axle box carries
(m_b + m_e + 2 m_t) g / 8, a secondary side (m_b + m_e) g / 4, an absorber support m_e g / 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..absorber import theory as absorber_theory
from ..absorber.tuning import main_system_frequencies
from ..errors import InputError, IsolatorDesignError, RunError, SnapThroughError
from ..isolator.design import design_hslds_mounts
from ..linear.equipment import DEFAULT_CHECK_SPEED_KMH, predicted_travel
from ..linear.modal import modal_analysis
from ..linear.model import LinearModel
from ..mbs.build import build_exudyn_vehicle
from ..tables import markdown_table
from ..track.spectra import load_spectrum
from ..vehicle.definition import GRAVITY, Vehicle
from ..vehicle.elements import bodies, dof_slices, force_elements, point_gradient

__all__ = ["ModelCheck", "check_model", "static_equilibrium", "LEVEL_NAMES"]

#: Suspension levels, as element stages, with what one unit of the level is.
LEVEL_NAMES = {"primary": "axle box", "secondary": "side", "absorber": "support"}
#: The planar elements lump this many units of a level (both sides / axle boxes of a wheelset).
_UNITS_PER_ELEMENT = {"primary": 2, "secondary": 2, "absorber": 1}
#: Exudyn and linear static displacements must agree to this (m, rad): same element list.
STATIC_AGREEMENT = 1e-6
#: A tuned absorber frequency this far (relative) from the fixed-point optimum is worth a word.
TUNING_TOLERANCE = 0.10
#: Modes with less damping than this (fraction of critical) ring for long after a bump.
LOW_DAMPING_RATIO = 0.02
#: A linear absorber support sagging more than this under the equipment (m) is impractical.
LINEAR_MOUNT_SAG_LIMIT_M = 0.05


@dataclass
class ModelCheck:
    """What :func:`check_model` found (SI units).

    Attributes
    ----------
    vehicle : str
        Vehicle name.
    masses : dict
        ``{body: {"mass_kg", "pitch_inertia_kg_m2"}}`` plus ``total_mass_kg``.
    levels : list of dict
        Per suspension level: ``level``, ``unit`` (axle box, side, support), ``units``,
        ``stiffness_per_unit_n_per_m``, ``static_load_per_unit_n``,
        ``static_deflection_m`` (from the linear equilibrium), ``hand_static_deflection_m``
        (m g / k by hand).
    sag : dict
        Static sag of the bodies' centres from the unloaded configuration, m (positive down).
    mounts : dict or None
        The absorber mounts: kind, count, load per mount; HSLDS: preload, u_eq, tangent,
        target, working interval and range against the request.
    exudyn : dict or None
        Exudyn static equilibrium against the linear one: largest difference (m, rad) over the
        car body and bogies, and the support deflections.
    modes : list of dict
        The lowest modes (name, damped and natural frequency in Hz, damping ratio).
    tuning : dict or None
        Absorber frequencies against the fixed-point optimum for its mass ratios.
    units : list of dict
        Per equipment unit (file order): ``name``, ``position_m``, ``mass_kg``, ``isolator``,
        ``static_sag_m`` (its centre), ``supports`` (name, x, static load N and deflection m),
        ``mount`` (linear: stiffness and sag per mount; HSLDS: the design's u_eq, tangent,
        working range and stop clearances) and ``travel`` (the linear model's RMS travel per
        support and its 3 sigma ``predicted_m`` at ``speed_kmh`` on ``spectrum`` against the
        ``working_range_m`` and the stops).
    warnings, errors : list of str
        In plain words.
    """

    vehicle: str
    masses: dict
    levels: list
    sag: dict
    mounts: dict | None = None
    exudyn: dict | None = None
    modes: list = field(default_factory=list)
    tuning: dict | None = None
    units: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    errors: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """No errors (warnings allowed)."""
        return not self.errors

    def to_json(self) -> dict:
        return {"vehicle": self.vehicle, "ok": self.ok, "masses": self.masses,
                "levels": self.levels, "sag_m": self.sag, "mounts": self.mounts,
                "exudyn_static": self.exudyn, "modes": self.modes, "tuning": self.tuning,
                "units": self.units,
                "warnings": list(self.warnings), "errors": list(self.errors)}

    def table_markdown(self) -> str:
        """The static loads and deflections per level as a Markdown table."""
        return markdown_table(
            ["level", "per", "units", "k per unit (N/m)", "static load (N)",
             "static deflection (mm)"],
            [[row["level"], row["unit"], row["units"], f"{row['stiffness_per_unit_n_per_m']:.4g}",
              f"{row['static_load_per_unit_n']:.5g}", f"{1e3 * row['static_deflection_m']:.4g}"]
             for row in self.levels]) + "\n"

    def format_text(self) -> str:
        """The plain-text report of ``rail-mbs model check``."""
        out = [f"model check: {self.vehicle}", "", "masses and inertias"]
        wide = max([12] + [len(body) for body in self.masses])      # unit names may be long
        for body, m in self.masses.items():
            if isinstance(m, dict):
                out.append(f"  {body:<{wide}} {m['mass_kg']:>10.1f} kg   "
                           f"{m['pitch_inertia_kg_m2']:>12.4g} kg m^2")
        out.append(f"  {'total':<{wide}} {self.masses['total_mass_kg']:>10.1f} kg")
        out += ["", "static load and deflection per suspension level (under gravity)"]
        wide = max([10] + [len(row["level"]) for row in self.levels])
        out.append(f"  {'level':<{wide}} {'per':<9} {'k (N/m)':>11} {'load (N)':>11} "
                   f"{'deflection (mm)':>16} {'by hand m g/k':>14}")
        for row in self.levels:
            out.append(f"  {row['level']:<{wide}} {row['unit']:<9} "
                       f"{row['stiffness_per_unit_n_per_m']:>11.4g} "
                       f"{row['static_load_per_unit_n']:>11.5g} "
                       f"{1e3 * row['static_deflection_m']:>16.2f} "
                       f"{1e3 * row['hand_static_deflection_m']:>14.2f}")
        if self.mounts is not None and self.mounts["kind"] == "hslds" \
                and "static_deflection_m" in self.mounts:
            out.append(f"  (absorber row: the linear model's spring k_e; the HSLDS mounts carry "
                       f"the load with {1e3 * self.mounts['static_deflection_m']:.1f} mm, below)")
        out.append("  sag of the centres: " + ", ".join(
            f"{name} {1e3 * value:.1f} mm" for name, value in self.sag.items()))
        if self.mounts is not None:
            m = self.mounts
            out += ["", f"absorber mounts: {m['count']} x {m['kind']}, "
                        f"{m['load_per_mount_n']:.5g} N each"]
            if m["kind"] == "hslds" and "tangent_stiffness_n_per_m" in m:
                out.append(f"  preload force {m['preload_force_n']:.5g} N (stack pre-compressed "
                           f"{1e3 * m['preload_deflection_m']:.2f} mm); sag under the load "
                           f"{1e3 * m['static_deflection_m']:.2f} mm (a linear mount of the same "
                           f"stiffness: {1e3 * m['linear_static_deflection_m']:.1f} mm)")
                out.append(f"  tangent at equilibrium {m['tangent_stiffness_n_per_m']:.5g} N/m "
                           f"(target {m['target_stiffness_n_per_m']:.5g} N/m)")
                lo, hi = m["working_interval_m"]
                out.append(f"  working interval (tangent within ±20 %) {1e3 * lo:.2f} … "
                           f"{1e3 * hi:.2f} mm: ±{1e3 * m['working_range_m']:.2f} mm about "
                           f"equilibrium, requested ±{1e3 * m['requested_working_range_m']:.2f} mm")
            elif m["kind"] == "linear":
                out.append(f"  stiffness {m['stiffness_per_mount_n_per_m']:.5g} N/m per mount, "
                           f"sag {1e3 * m['static_deflection_m']:.1f} mm")
        if self.exudyn is not None:
            e = self.exudyn
            out += ["", f"Exudyn static equilibrium ({e['isolator']} isolators) against the "
                        f"linear model: largest difference {e['max_difference']:.3g} "
                        "(m, rad; every DOF but an HSLDS-mounted absorber's)"]
            for s in e.get("supports", []):
                out.append(f"  {s['name']}: deflection {1e3 * s['static_deflection_m']:.3f} mm,"
                           f" expected {1e3 * s['expected_deflection_m']:.3f} mm")
        if self.modes:
            out += ["", "lowest modes (linear model)",
                    f"  {'mode':<40} {'f_d (Hz)':>9} {'f_n (Hz)':>9} {'zeta (%)':>9}"]
            for mode in self.modes:
                out.append(f"  {mode['name']:<40} {mode['frequency_hz']:9.3f} "
                           f"{mode['natural_frequency_hz']:9.3f} "
                           f"{100 * mode['damping_ratio']:9.2f}")
        if self.tuning is not None:
            t = self.tuning
            out += ["", "absorber tuning (fixed-point optimum for its mass and inertia ratios)"]
            for what in ("bounce", "pitch"):
                x = t[what]
                out.append(f"  {what:<7} ratio {x['mass_ratio']:.4f}: absorber "
                           f"{x['absorber_frequency_hz']:.3f} Hz, optimum "
                           f"{x['optimal_frequency_hz']:.3f} Hz "
                           f"({100 * (x['absorber_frequency_hz'] / x['optimal_frequency_hz'] - 1):+.1f} %)")
        out.append("")
        if self.errors:
            out += [f"error: {e}" for e in self.errors]
        if self.units:
            out += ["equipment units (static; predicted support travel 3 sigma, linear "
                        "model)"]
            wide = max(len(u["name"]) for u in self.units)
            for u in self.units:
                t = u["travel"]
                out.append(f"  {u['name']:<{wide}} x {u['position_m']:+6.2f} m  "
                           f"{u['mass_kg']:8.1f} kg  {u['isolator']:<6} sag "
                           f"{1e3 * u['mount']['static_deflection_m']:8.2f} mm  load "
                           f"{u['supports'][0]['static_load_n']:9.5g} N/support  travel "
                           f"{1e3 * t['predicted_m']:7.3f} mm (range "
                           f"{1e3 * t['working_range_m']:.3g} mm"
                           + (f", stops -{1e3 * t['stops']['rebound_clearance_m']:.3g}/+"
                              f"{1e3 * t['stops']['bump_clearance_m']:.3g} mm" if t["stops"]
                              else "") + f"; {t['speed_kmh']:g} km/h {t['spectrum']})")
        if self.warnings:
            out += [f"warning: {w}" for w in self.warnings]
        if not self.errors and not self.warnings:
            out.append("no warnings")
        return "\n".join(out)


#: The vehicle-file key of each suspension level's stiffness.
_STIFFNESS_KEYS = {"primary": "stiffness_per_axle_box", "secondary": "stiffness_per_side",
                   "absorber": "stiffness_per_support"}

def static_equilibrium(vehicle: Vehicle) -> tuple[np.ndarray, list]:
    """Small-angle static equilibrium under gravity and the load of every force element.

    ``K Z = F_g`` with the linear model's K (bending coordinates of a flexible car body
    included; gravity does no work on free-free bending modes, ∫φ_k = 0).

    Returns
    -------
    Z : ndarray
        DOF displacements from the unloaded configuration (m, rad), public DOF order.
    loads : list of (SpringDamper, elongation m, load N)
        Load ``−k e`` positive when the element carries weight (absorber supports: ``k e``,
        positive when carrying the hung equipment — the sense of the mount's compression).

    Raises
    ------
    InputError
        A level without stiffness: no static equilibrium.
    """
    body_list = bodies(vehicle)
    elements = force_elements(vehicle)
    zero = sorted({e.stage for e in elements if not e.stiffness > 0})
    if zero:
        keys = ", ".join(f"{stage}.{_STIFFNESS_KEYS.get(stage, 'stiffness')} = 0"
                         for stage in zero)
        raise InputError(f"{vehicle.path or vehicle.name}: {keys}: no stiffness at the "
                         f"{', '.join(zero)} level, so the vehicle has no static equilibrium; "
                         "give it a positive stiffness")
    K = LinearModel.from_vehicle(vehicle).K
    slices = dof_slices(body_list)
    gravity = np.zeros(K.shape[0])
    for body in body_list:
        gravity[slices[body.name][0]] = -body.mass * GRAVITY
    Z = np.linalg.solve(K, gravity)
    loads = []
    for element in elements:
        v = np.zeros(K.shape[0])
        for attachment, sign in ((element.upper, 1.0), (element.lower, -1.0)):
            if not attachment.is_wheel:
                v += sign * point_gradient(body_list, attachment.body, attachment.x_m)
        e = float(v @ Z)
        load = element.stiffness * e if element.stage == "absorber" else -element.stiffness * e
        loads.append((element, e, load))
    return Z, loads


def _hand_static_deflection(vehicle: Vehicle, level: str) -> tuple[float, float]:
    """(load per unit N, deflection m) of a level by hand: weight carried / units / k (the
    mean over the level's elements; an equipment unit's two supports carry m_i g / 2 each)."""
    m_b, m_t = vehicle.car_body.mass, vehicle.bogie.mass
    m_e = sum(unit.mass for unit in vehicle.equipment)
    if level == "primary":
        load, k = (m_b + m_e + 2 * m_t) * GRAVITY / 8, vehicle.primary.stiffness
    elif level == "secondary":
        load, k = (m_b + m_e) * GRAVITY / 4, vehicle.secondary.stiffness
    else:
        unit = vehicle.unit(level)
        load, k = unit.mass * GRAVITY / 2, unit.stiffness_per_support
    return load, load / k


def check_model(vehicle: Vehicle, *, exudyn: bool = True, n_modes: int = 8,
                speed_kmh: float = DEFAULT_CHECK_SPEED_KMH, spectrum=None) -> ModelCheck:
    """Check a vehicle before a run.

    Parameters
    ----------
    vehicle : Vehicle
    exudyn : bool
        Also build the Exudyn model, solve its static equilibrium (the vehicle file's
        isolators) and compare it with the linear one.
    n_modes : int
        Lowest modes reported.
    speed_kmh, spectrum : float, Spectrum
        Where each support's travel is predicted (linear model, 3 sigma; default 350 km/h on
        german-high).

    Returns
    -------
    ModelCheck
        ``errors`` lists what makes the model unusable (no static equilibrium, no HSLDS
        design, Exudyn and linear statics apart); ``warnings`` what an engineer should look at.
    """
    body_list = bodies(vehicle)
    masses = {b.name: {"mass_kg": b.mass, "pitch_inertia_kg_m2": b.pitch_inertia}
              for b in body_list}
    masses["total_mass_kg"] = float(sum(b.mass for b in body_list))
    check = ModelCheck(vehicle=vehicle.name, masses=masses, levels=[], sag={})
    try:
        Z, loads = static_equilibrium(vehicle)
    except InputError as exc:
        check.errors.append(str(exc))
        return check
    slices = dof_slices(body_list)
    for body in body_list:
        check.sag[body.name] = float(-Z[slices[body.name][0]])
    by_level: dict[str, list] = {}   # primary, secondary, then each equipment unit
    for element, e, load in loads:
        by_level.setdefault(element.unit or element.stage, []).append((element, e, load))
    check.warnings += vehicle.warnings
    for level, items in by_level.items():
        stage = items[0][0].stage
        per = _UNITS_PER_ELEMENT[stage]
        k_unit = items[0][0].stiffness / per
        load_unit = float(np.mean([load for _, _, load in items])) / per
        hand_load, hand_deflection = _hand_static_deflection(vehicle, level)
        check.levels.append({
            "level": level, "unit": LEVEL_NAMES[stage], "units": per * len(items),
            "stiffness_per_unit_n_per_m": k_unit,
            "static_load_per_unit_n": load_unit,
            "static_deflection_m": float(np.mean([abs(e) for _, e, _ in items])),
            "hand_static_load_per_unit_n": hand_load,
            "hand_static_deflection_m": hand_deflection,
            "elements": [{"name": el.name, "load_n": load, "deflection_m": abs(e)}
                         for el, e, load in items],
        })
    ab = vehicle.absorber
    if ab is not None:
        _check_mounts(vehicle, check)
        _check_tuning(vehicle, check)
    _check_units(vehicle, Z, loads, check, speed_kmh,
                 load_spectrum("german-high") if spectrum is None else spectrum)
    model = LinearModel.from_vehicle(vehicle)
    modes = modal_analysis(model.M, model.C, model.K, model.dofs)
    check.modes = [m.to_json() for m in modes[:n_modes]]
    if len(modes) < len(model.dofs):
        check.warnings.append(f"only {len(modes)} of {len(model.dofs)} modes oscillate: the "
                              "others are overdamped (a damper too strong for its spring)")
    for m in modes:
        if m.damping_ratio < LOW_DAMPING_RATIO:
            check.warnings.append(f"the {m.name} mode at {m.frequency_hz:.2f} Hz has "
                                  f"{100 * m.damping_ratio:.1f} % damping: it rings long after "
                                  "a bump")
    if exudyn and not check.errors:
        _check_exudyn(vehicle, Z, loads, check)
    return check


def _check_mounts(vehicle: Vehicle, check: ModelCheck) -> None:
    ab = vehicle.absorber
    per_mount = ab.mass * GRAVITY / ab.mounts
    mounts = {"kind": ab.isolator, "count": ab.mounts, "load_per_mount_n": per_mount}
    check.mounts = mounts
    if ab.isolator == "linear":
        k_mount = ab.stiffness_per_side / (ab.mounts // 2)
        sag = per_mount / k_mount
        mounts.update(stiffness_per_mount_n_per_m=k_mount, static_deflection_m=sag)
        if sag > LINEAR_MOUNT_SAG_LIMIT_M:
            check.warnings.append(
                f"linear absorber mounts of {k_mount:.4g} N/m sag {1e3 * sag:.0f} mm under the "
                f"equipment ({per_mount:.5g} N each): that is the price of a soft linear "
                "suspension; HSLDS mounts (absorber.isolator = \"hslds\") carry the load at the "
                "same dynamic stiffness with a small sag")
        return
    try:
        design = design_hslds_mounts(vehicle)
    except IsolatorDesignError as exc:
        check.errors.append(f"no HSLDS mount carries this absorber: {exc}")
        return
    iso = design.isolator
    lo, hi = design.working_interval_m
    mounts.update(
        preload_force_n=float(iso.preload_force_n),
        preload_deflection_m=float(iso.preload_deflection_m),
        static_deflection_m=float(design.static_deflection_m),
        linear_static_deflection_m=float(design.linear_static_deflection_m),
        tangent_stiffness_n_per_m=float(design.tangent_stiffness_n_per_m),
        target_stiffness_n_per_m=float(design.target_stiffness_n_per_m),
        working_interval_m=[float(lo), float(hi)],
        working_range_m=float(design.working_range_m),
        requested_working_range_m=float(design.requested_working_range_m),
        design=design.to_json())
    if design.working_range_m < design.requested_working_range_m * (1 - 1e-9):
        check.warnings.append(
            f"the HSLDS mounts keep their stiffness within ±20 % over ±"
            f"{1e3 * design.working_range_m:.1f} mm only, less than the ±"
            f"{1e3 * design.requested_working_range_m:.1f} mm asked for "
            "(absorber.working_range): larger motions see a stiffer or softer mount")
    if per_mount < iso.preload_force_n:
        check.errors.append(f"the load per mount {per_mount:.5g} N is below the preload "
                            f"{iso.preload_force_n:.5g} N: the mounts stay on their stops")


def _check_units(vehicle: Vehicle, Z, loads, check: ModelCheck, speed_kmh: float,
                 spectrum) -> None:
    """Per unit: static sag, support loads, mount, and the predicted travel against the
    working range and the stops."""
    if not vehicle.equipment:
        return
    dofs = LinearModel.from_vehicle(vehicle).dofs
    travel = predicted_travel(vehicle, spectrum, speed_kmh)
    for unit in vehicle.equipment:
        supports = [{"name": el.name, "x_m": el.upper.x_m, "static_load_n": load,
                     "static_deflection_m": abs(e)}
                    for el, e, load in loads if el.unit == unit.name]
        per_mount = unit.mass * GRAVITY / unit.mounts
        row = {"name": unit.name, "position_m": unit.position, "mass_kg": unit.mass,
               "isolator": unit.isolator,
               "static_sag_m": float(-Z[dofs.index(unit.dof_names[0])]),
               "supports": supports, "load_per_mount_n": per_mount}
        predicted = travel[unit.name]["predicted_m"]
        row["travel"] = {"speed_kmh": float(speed_kmh), "spectrum": spectrum.name,
                         "rms_m": travel[unit.name]["rms_m"], "predicted_m": predicted,
                         "sigmas": 3}
        working_range, stops = unit.working_range, None
        if unit.isolator == "hslds":
            try:
                design = design_hslds_mounts(vehicle, unit.name)
            except IsolatorDesignError as exc:
                check.errors.append(f"no HSLDS mount carries unit '{unit.name}': {exc}")
                design = None
                # no mount, no sag: the row says so rather than missing its key
                row["mount"] = {"kind": "hslds", "static_deflection_m": math.nan,
                                "design_error": str(exc)}
            if design is not None:
                working_range = design.working_range_m
                stops = {"rebound_clearance_m": design.rebound_stop_clearance_m,
                         "bump_clearance_m": design.bump_stop_clearance_m}
                row["mount"] = {"kind": "hslds",
                                "static_deflection_m": float(design.static_deflection_m),
                                "tangent_stiffness_n_per_m":
                                    float(design.tangent_stiffness_n_per_m),
                                "target_stiffness_n_per_m": float(design.target_stiffness_n_per_m),
                                "working_range_m": float(design.working_range_m), **stops}
        else:
            k_mount = unit.stiffness_per_support / (unit.mounts // 2)
            row["mount"] = {"kind": unit.isolator, "stiffness_per_mount_n_per_m": k_mount,
                            "static_deflection_m": per_mount / k_mount if k_mount > 0
                            else math.inf}
        row["travel"].update(working_range_m=working_range, stops=stops)
        where = f"unit '{unit.name}': 3 sigma support travel {1e3 * predicted:.3g} mm at " \
                f"{speed_kmh:g} km/h on {spectrum.name}"
        if predicted > working_range:
            check.warnings.append(f"{where} exceeds its working range "
                                  f"{1e3 * working_range:.3g} mm: the mount leaves its design "
                                  "stiffness for part of the time")
        if stops is not None and predicted > min(stops.values()):
            check.warnings.append(f"{where} reaches a stop (rebound "
                                  f"{1e3 * stops['rebound_clearance_m']:.3g} mm, bump "
                                  f"{1e3 * stops['bump_clearance_m']:.3g} mm from equilibrium)")
        check.units.append(row)


def _check_tuning(vehicle: Vehicle, check: ModelCheck) -> None:
    ab = vehicle.absorber
    f_bounce, f_pitch = main_system_frequencies(vehicle)
    mu_m = ab.mass / vehicle.car_body.mass
    mu_j = ab.pitch_inertia / vehicle.car_body.pitch_inertia
    f_abs_bounce = math.sqrt(2 * ab.stiffness_per_side / ab.mass) / (2 * math.pi)
    f_abs_pitch = math.sqrt(2 * ab.stiffness_per_side * ab.half_support_span ** 2
                            / ab.pitch_inertia) / (2 * math.pi)
    tuning = {}
    for what, mu, f_main, f_abs in (("bounce", mu_m, f_bounce, f_abs_bounce),
                                    ("pitch", mu_j, f_pitch, f_abs_pitch)):
        f_opt = absorber_theory.optimal_frequency_ratio(mu) * f_main
        tuning[what] = {"mass_ratio": mu, "main_frequency_hz": f_main,
                        "absorber_frequency_hz": f_abs, "optimal_frequency_hz": f_opt}
        if abs(f_abs / f_opt - 1) > TUNING_TOLERANCE:
            check.warnings.append(
                f"the absorber's {what} frequency {f_abs:.3f} Hz is "
                f"{100 * (f_abs / f_opt - 1):+.0f} % off the optimum {f_opt:.3f} Hz for its "
                f"{'mass' if what == 'bounce' else 'inertia'} ratio {mu:.3f} "
                "(`rail-mbs absorber tune --model ...` gives the tuned k_e, c_e, l_e)")
    check.tuning = tuning


def _check_exudyn(vehicle: Vehicle, Z: np.ndarray, loads, check: ModelCheck) -> None:
    isolator = vehicle.absorber.isolator if vehicle.absorber is not None else "linear"
    # a linear support's deflection is the linear model's; an HSLDS mount's its design point
    linear_deflection = {element.name: abs(e) for element, e, _ in loads}
    try:
        model = build_exudyn_vehicle(vehicle, isolator, with_sensors=False)
    except IsolatorDesignError:
        return   # already an error of the mount check
    try:
        q = model.solve_static()
        # the project's DOFs from Exudyn's coordinates: q = T Z (exact for these constraints)
        z_exudyn = np.linalg.lstsq(model.dof_transform(), q, rcond=None)[0]
        supports = [{"name": s.name, "static_deflection_m": float(s.static_deflection_m),
                     "expected_deflection_m": float(
                         s.design_deflection_m if isolator == "hslds"
                         else linear_deflection[s.name])}
                    for s in model.supports]
    except (SnapThroughError, RunError) as exc:
        check.errors.append(f"the Exudyn model finds no static equilibrium: {exc}")
        return
    finally:
        model.close()
    # the absorber supports carry m_e g / 2 each whatever the mount law, so every other DOF
    # agrees for HSLDS mounts too; the absorber itself sits on its own mount law
    dofs = list(LinearModel.from_vehicle(vehicle).dofs)
    skip = {d for unit in vehicle.equipment for d in unit.dof_names} if isolator == "hslds" \
        else set()
    compare = [i for i, name in enumerate(dofs) if name not in skip]
    difference = float(np.max(np.abs(z_exudyn[compare] - Z[compare])))
    check.exudyn = {"isolator": isolator, "max_difference": difference, "dofs": dofs,
                    "exudyn_m_rad": [float(x) for x in z_exudyn],
                    "linear_m_rad": [float(x) for x in Z], "supports": supports}
    if not difference <= STATIC_AGREEMENT:
        check.errors.append(f"the Exudyn static equilibrium differs from the linear model's by "
                            f"{difference:.3g} (m, rad): the two models are not the same vehicle")
    for s in supports:
        if abs(s["static_deflection_m"] - s["expected_deflection_m"]) > STATIC_AGREEMENT:
            check.errors.append(f"{s['name']} settles at {1e3 * s['static_deflection_m']:.4g} "
                                f"mm, not at its design point "
                                f"{1e3 * s['expected_deflection_m']:.4g} mm")
