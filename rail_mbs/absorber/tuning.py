"""The absorber of a vehicle tuned in physical units: k_e, c_e per support and l_e.

The fixed-point tuning (:func:`rail_mbs.absorber.theory.tune`: β = 1/√(1+μ), ζ by minimax)
for the vehicle's own mass ratio μ_m = m_e/m_b on the car-body bounce mode of the vehicle
without absorber, and for its inertia ratio μ_J = J_e/J_b on the car-body pitch mode, made
physical by :func:`retune_absorber`: the two supports together give
k = m_e (β ω_b)², so each support k_e = (2π f_opt)² m_e / 2 and each of the n mounts
(2π f_opt)² m_e / n; c_e = ζ m_e ω_b per support; the pitch absorber is tuned by its support
half-span, 2 k_e l_e² = J_e (β_J ω_p)².
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, closest
from ..linear.modal import modal_analysis
from ..linear.model import LinearModel
from ..tables import markdown_table
from ..vehicle.definition import Vehicle
from ..vehicle.elements import point_gradient
from . import theory as absorber_theory

__all__ = ["PhysicalTuning", "tune_vehicle_absorber", "main_system_frequencies",
           "retune_absorber", "zeta_own", "UnitTuning", "tune_unit", "car_body_modes"]


def zeta_own(absorber) -> float:
    """The equipment's damping ratio against its own suspension frequency, ζ_own = c/(2√(k m_e))
    with k = 2 k_e and c = 2 c_e (both supports). Not the absorber theory's ζ, which refers the
    damping to the main system's frequency (c = 2 ζ m_e ω_b)."""
    return absorber.damping_per_side / math.sqrt(absorber.stiffness_per_side * absorber.mass
                                                 / 2.0) / 2.0


def main_system_frequencies(vehicle: Vehicle) -> tuple[float, float]:
    """Undamped car-body bounce and pitch natural frequencies (Hz) of the vehicle without
    absorber: the "main system" the absorber is tuned to (docs/theory.md §5)."""
    model = LinearModel.from_vehicle(vehicle.without_absorber())
    modes = modal_analysis(model.M, np.zeros_like(model.C), model.K, model.dofs)
    by_name = {m.name: m.natural_frequency_hz for m in modes}
    return by_name["car body bounce"], by_name["car body pitch"]


def retune_absorber(vehicle: Vehicle, mass_ratio: float | None = None,
                    inertia_ratio: float | None = None) -> Vehicle:
    """Re-size and re-tune the absorber for mass ratio mu_m = m_e/m_b and inertia ratio
    mu_J = J_e/J_b (docs/theory.md §5; defaults: the vehicle's own ratios).

    Bounce: the two supports together give k = m_e (beta_m w_b)^2 and c = 2 zeta_m m_e w_b with
    the fixed-point optimum (beta, zeta) for mu_m and w_b the car-body bounce frequency of the
    vehicle without absorber. Pitch: with k_e fixed by bounce, the support half-span l_e is
    chosen so that 2 k_e l_e^2 = J_e (beta_J w_p)^2 — the pitch absorber is tuned by its span;
    its damping then follows from c_e (one damper per support cannot tune both).
    """
    base = vehicle.absorber
    if base is None:
        raise InputError("retune_absorber: the vehicle has no absorber section")
    mass_ratio = base.mass / vehicle.car_body.mass if mass_ratio is None else float(mass_ratio)
    inertia_ratio = (base.pitch_inertia / vehicle.car_body.pitch_inertia if inertia_ratio is None
                     else float(inertia_ratio))
    f_bounce, f_pitch = main_system_frequencies(vehicle)
    mass = mass_ratio * vehicle.car_body.mass
    inertia = inertia_ratio * vehicle.car_body.pitch_inertia
    bounce = absorber_theory.absorber_suspension(vehicle.car_body.mass, f_bounce, mass_ratio,
                                                 mode="bounce")
    pitch = absorber_theory.absorber_suspension(vehicle.car_body.pitch_inertia, f_pitch,
                                                inertia_ratio, mode="pitch")
    k_side = bounce.stiffness_per_support
    span = absorber_theory.support_half_span_for_pitch(pitch.stiffness, k_side)
    return vehicle.with_overrides({
        "absorber.mass": mass, "absorber.pitch_inertia": inertia,
        "absorber.stiffness_per_side": k_side, "absorber.damping_per_side": bounce.damping_per_support,
        "absorber.half_support_span": span,
    })


@dataclass(frozen=True)
class PhysicalTuning:
    """The tuned absorber suspension of a vehicle (SI) beside the vehicle file's values.

    Attributes
    ----------
    vehicle : str
    bounce, pitch : AbsorberTuning
        Dimensionless optima for μ_m and μ_J.
    main_bounce_hz, main_pitch_hz : float
        Undamped car-body bounce and pitch frequencies without absorber, Hz.
    stiffness_per_side_n_per_m, damping_per_side_n_s_per_m : float
        k_e, c_e per support (N/m, N s/m).
    stiffness_per_mount_n_per_m : float
        k_e / (mounts/2) (N/m).
    half_support_span_m : float
        l_e (m).
    pitch_damping_ratio : float
        The pitch damping ratio c_e l_e² ·2 / (2 J_e ω_p) that c_e gives at l_e (one damper per
        support cannot tune both modes).
    file : dict
        The vehicle file's k_e, c_e, l_e.
    mounts : int
    """

    vehicle: str
    bounce: object
    pitch: object
    main_bounce_hz: float
    main_pitch_hz: float
    stiffness_per_side_n_per_m: float
    damping_per_side_n_s_per_m: float
    stiffness_per_mount_n_per_m: float
    half_support_span_m: float
    pitch_damping_ratio: float
    file: dict
    mounts: int

    @property
    def overrides(self) -> dict:
        """The tuned values as vehicle overrides (``Vehicle.with_overrides``)."""
        return {"absorber.stiffness_per_side": self.stiffness_per_side_n_per_m,
                "absorber.damping_per_side": self.damping_per_side_n_s_per_m,
                "absorber.half_support_span": self.half_support_span_m}

    def to_json(self) -> dict:
        return {
            "vehicle": self.vehicle,
            "bounce": {**self.bounce.to_json(), "main_frequency_hz": self.main_bounce_hz,
                       "absorber_frequency_hz": self.bounce.frequency_ratio * self.main_bounce_hz},
            "pitch": {**self.pitch.to_json(), "main_frequency_hz": self.main_pitch_hz,
                      "absorber_frequency_hz": self.pitch.frequency_ratio * self.main_pitch_hz,
                      "achieved_damping_ratio": self.pitch_damping_ratio},
            "stiffness_per_side_n_per_m": self.stiffness_per_side_n_per_m,
            "damping_per_side_n_s_per_m": self.damping_per_side_n_s_per_m,
            "stiffness_per_mount_n_per_m": self.stiffness_per_mount_n_per_m,
            "mounts": self.mounts,
            "half_support_span_m": self.half_support_span_m,
            "vehicle_file": dict(self.file),
            "overrides": self.overrides,
        }

    def table_markdown(self) -> str:
        rows = [("k_e per support (N/m)", self.stiffness_per_side_n_per_m,
                 self.file["stiffness_per_side_n_per_m"]),
                ("c_e per support (N s/m)", self.damping_per_side_n_s_per_m,
                 self.file["damping_per_side_n_s_per_m"]),
                ("l_e half support span (m)", self.half_support_span_m,
                 self.file["half_support_span_m"])]
        return markdown_table(["quantity", "tuned", "vehicle file"],
                              [[name, f"{tuned:.5g}", f"{now:.5g}"]
                               for name, tuned, now in rows]) + "\n"


def tune_vehicle_absorber(vehicle: Vehicle) -> PhysicalTuning:
    """Tune a vehicle's absorber for its own mass and inertia ratios (see the module text).

    Raises
    ------
    InputError
        The vehicle has no absorber.
    """
    ab = vehicle.absorber
    if ab is None:
        raise InputError(f"{vehicle.name}: no [absorber] section to tune")
    mu_m = ab.mass / vehicle.car_body.mass
    mu_j = ab.pitch_inertia / vehicle.car_body.pitch_inertia
    f_bounce, f_pitch = main_system_frequencies(vehicle)
    tuned = retune_absorber(vehicle).absorber
    pitch = absorber_theory.tune(mu_j)
    omega_p = 2 * math.pi * f_pitch
    achieved = 2 * tuned.damping_per_side * tuned.half_support_span ** 2 / (
        2 * ab.pitch_inertia * omega_p)
    return PhysicalTuning(
        vehicle=vehicle.name, bounce=absorber_theory.tune(mu_m), pitch=pitch,
        main_bounce_hz=f_bounce, main_pitch_hz=f_pitch,
        stiffness_per_side_n_per_m=tuned.stiffness_per_side,
        damping_per_side_n_s_per_m=tuned.damping_per_side,
        stiffness_per_mount_n_per_m=tuned.stiffness_per_side / (ab.mounts // 2),
        half_support_span_m=tuned.half_support_span, pitch_damping_ratio=achieved,
        file={"stiffness_per_side_n_per_m": ab.stiffness_per_side,
              "damping_per_side_n_s_per_m": ab.damping_per_side,
              "half_support_span_m": ab.half_support_span},
        mounts=ab.mounts)


# ------------------------------------------------------------------------ one unit of several
@dataclass(frozen=True)
class UnitTuning:
    """The fixed-point tuning of one equipment unit's bounce against the car-body mode it
    targets (SI).

    The main system is the vehicle without this unit (the other units stay). The mass ratio is
    ``mu = m_u / M_eff`` with ``M_eff = phi^T M phi / (u . phi)^2`` the target mode's effective
    mass at the unit: its modal mass over the squared mode displacement at the unit's supports
    (``u``: the mean of the two support points' gradients, bending included) — the centre's
    value only for a unit at the centre. Then ``beta = 1/sqrt(1+mu)``, ``f = beta f_mode``, each
    support ``k = m_u (2 pi f)^2 / 2`` and ``c = zeta m_u omega_mode``.
    """

    vehicle: str
    unit: str
    target_mode: str
    target_frequency_hz: float
    effective_mass_kg: float
    tuning: object                     # AbsorberTuning for mu
    unit_frequency_hz: float           # the unit's bounce on a fixed body, as in the file
    stiffness_per_support_n_per_m: float
    damping_per_support_n_s_per_m: float
    mounts: int
    file: dict
    override_prefix: str

    @property
    def tuned_frequency_hz(self) -> float:
        """The unit's tuned bounce frequency on a fixed body, beta f_mode (Hz)."""
        return self.tuning.frequency_ratio * self.target_frequency_hz

    @property
    def overrides(self) -> dict:
        """The tuned values as vehicle overrides (``Vehicle.with_overrides``)."""
        return {f"{self.override_prefix}.stiffness_per_support": self.stiffness_per_support_n_per_m,
                f"{self.override_prefix}.damping_per_support": self.damping_per_support_n_s_per_m}

    def to_json(self) -> dict:
        return {"vehicle": self.vehicle, "unit": self.unit,
                "target_mode": {"name": self.target_mode,
                                "frequency_hz": self.target_frequency_hz,
                                "effective_mass_kg": self.effective_mass_kg},
                **self.tuning.to_json(),
                "unit_frequency_hz": self.unit_frequency_hz,
                "tuned_frequency_hz": self.tuned_frequency_hz,
                "stiffness_per_support_n_per_m": self.stiffness_per_support_n_per_m,
                "damping_per_support_n_s_per_m": self.damping_per_support_n_s_per_m,
                "stiffness_per_mount_n_per_m":
                    self.stiffness_per_support_n_per_m / (self.mounts // 2),
                "mounts": self.mounts, "vehicle_file": dict(self.file),
                "overrides": self.overrides}


def car_body_modes(vehicle: Vehicle) -> list:
    """The undamped modes of a vehicle named for the car body (bounce, pitch, bending)."""
    model = LinearModel.from_vehicle(vehicle)
    modes = modal_analysis(model.M, np.zeros_like(model.C), model.K, model.dofs)
    return [m for m in modes if m.name.startswith("car body")], model


def tune_unit(vehicle: Vehicle, name: str, mode: str | None = None) -> UnitTuning:
    """Tune unit ``name`` of ``vehicle`` against car-body mode ``mode`` (default: the car-body
    mode of the main system nearest to the unit's own bounce frequency, on a log scale).

    Raises
    ------
    InputError
        No such unit or mode; a mode the unit's supports do not move (a node).
    """
    unit = vehicle.unit(name)
    candidates, model = car_body_modes(vehicle.without_unit(name))
    if not candidates:
        raise InputError(f"{vehicle.name}: the main system has no car-body mode to target")
    own_hz = math.sqrt(2 * unit.stiffness_per_support / unit.mass) / (2 * math.pi)
    if mode is None:
        target = min(candidates, key=lambda m: abs(math.log(max(own_hz, 1e-6)
                                                            / m.natural_frequency_hz)))
    else:
        names = [m.name for m in candidates]
        if mode not in names:
            raise InputError(f"mode '{mode}': not a car-body mode of {vehicle.name} without "
                             f"'{name}'{closest(mode, names)} (modes: {', '.join(names)})")
        target = candidates[names.index(mode)]
    phi = target.shape
    u = 0.5 * sum(point_gradient(model.body_list, "car_body", x)
                  for x in unit.support_positions_m)
    modal_mass = float(np.real(np.conj(phi) @ model.M @ phi))
    at_unit = abs(u @ phi) ** 2
    if not at_unit > 1e-12 * modal_mass / vehicle.car_body.mass:   # M_eff beyond 1e12 m_b
        raise InputError(f"unit '{name}' at x = {unit.position:+g} m sits on a node of the "
                         f"{target.name} mode: it cannot act on that mode")
    effective = modal_mass / at_unit
    tuning = absorber_theory.tune(unit.mass / effective)
    omega = 2 * math.pi * target.natural_frequency_hz
    tuned = tuning.frequency_ratio * omega
    return UnitTuning(
        vehicle=vehicle.name, unit=name, target_mode=target.name,
        target_frequency_hz=target.natural_frequency_hz, effective_mass_kg=effective, tuning=tuning, unit_frequency_hz=own_hz,
        stiffness_per_support_n_per_m=unit.mass * tuned ** 2 / 2,
        damping_per_support_n_s_per_m=tuning.zeta_main * unit.mass * omega,
        mounts=unit.mounts,
        file={"stiffness_per_support_n_per_m": unit.stiffness_per_support,
              "damping_per_support_n_s_per_m": unit.damping_per_support},
        override_prefix="absorber" if unit.short_form else f"equipment.{name}")
