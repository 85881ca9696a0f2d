"""Equipment units' responses from the linear model, by the pseudo excitation method.

Per unit of ``vehicle.equipment`` (the one element list gives its supports):

* ``<name>_acc_z``, ``<name>_acc_theta``: acceleration of the unit's bounce (m/s^2) and pitch
  (rad/s^2) coordinates;
* ``<name>_front_travel``, ``<name>_rear_travel``: relative travel of each support, the
  elongation car body point minus unit point (m; positive = the support extends) — the RMS
  of this is what a mount's working range must hold (three sigma for 99.7 % of the time);
* ``<name>_front_force``, ``<name>_rear_force``: the dynamic force of each support,
  ``k e + c de/dt`` (N), with a three-element mount's series branch ``k2 i w c2/(k2 + i w c2)``
  in parallel;
* ``<name>_body_force``: the vertical force the unit puts into the car body, the sum of its
  two support forces (N) — equal to ``m_i`` times the unit's bounce acceleration (Newton on
  the unit; a test holds the two apart).

Each is one row c of the model's DOFs (travel: the support's element vector v; force:
``(k + i w c) v``), so ``S(f) = |c H(w) e(w)|^2 S_z(f)`` with the wheel lag phasors e, as
:func:`rail_mbs.linear.pem.pem_psd` does for the car body outputs. Displacements and forces
are dynamic (about the static equilibrium). These are the track's random part; a unit's own
harmonic force is a deterministic line (:func:`rail_mbs.linear.pem.harmonic_lines`).
"""

from __future__ import annotations

import numpy as np

from ..ride.psd import PSDResult
from ..units import kmh
from .model import LinearModel, support_stiffness
from .pem import default_frequency_grid, wheel_time_lags

__all__ = ["UNIT_QUANTITIES", "unit_output_names", "unit_psd", "unit_psd_speeds",
           "unit_receptance", "unit_summary",
           "predicted_travel",
           "DEFAULT_CHECK_SPEED_KMH"]

#: Speed (km/h) at which a mount's travel is predicted by default: the paper's design speed.
DEFAULT_CHECK_SPEED_KMH = 350.0

#: Quantities per unit, in column order (``<name>_<quantity>``), with their units.
UNIT_QUANTITIES = {"acc_z": "m/s^2", "acc_theta": "rad/s^2", "front_travel": "m",
                   "rear_travel": "m", "front_force": "N", "rear_force": "N",
                   "body_force": "N"}


def unit_output_names(vehicle) -> tuple:
    """Column names of :func:`unit_psd`, unit after unit in file order."""
    return tuple(f"{unit.name}_{q}" for unit in vehicle.equipment for q in UNIT_QUANTITIES)


def _unit_rows(model: LinearModel, omega: np.ndarray):
    """Displacement rows (r, n) and the factor per row and frequency (f, r) that makes each
    row's displacement response the quantity of :data:`UNIT_QUANTITIES`."""
    rows, factors = [], []
    jw = 1j * omega
    for unit in model.vehicle.equipment:
        iz, ith = (model.dofs.index(d) for d in unit.dof_names)
        for index in (iz, ith):          # accelerations: -w^2 times the displacement
            row = np.zeros(model.n_dof)
            row[index] = 1.0
            rows.append(row)
            factors.append(jw ** 2)
        elements, vectors = zip(*model.support_vectors(unit.name))   # front, rear
        for v in vectors:                # travel
            rows.append(v)
            factors.append(np.ones_like(jw))
        for v, e in zip(vectors, elements):   # support force k e + c e' (+ series branch)
            rows.append(v)
            factors.append(support_stiffness(e, omega))
        # into the car body: both supports (the same mounts on a unit's two supports)
        rows.append(vectors[0] + vectors[1])
        factors.append(support_stiffness(elements[0], omega))
    return np.array(rows).reshape(-1, model.n_dof), np.array(factors).T.reshape(len(omega), -1)


def unit_receptance(model: LinearModel, f_hz) -> np.ndarray:
    """Every unit quantity per unit displacement of each wheel, (len(f), r, 4) complex, in
    :func:`unit_output_names` order; independent of speed (a speed sweep computes it once)."""
    f_hz = np.atleast_1d(np.asarray(f_hz, dtype=float))
    rows, factors = _unit_rows(model, 2 * np.pi * f_hz)
    return factors[:, :, None] * model.receptance(f_hz, method="modal", rows=rows)


def unit_psd(model: LinearModel, spectrum, speed_kmh: float, f_hz=None,
             label: str = "", receptance=None) -> PSDResult:
    """One-sided PSDs of every unit's quantities (:func:`unit_output_names`) at a speed.

    Units: (m/s^2)^2/Hz, (rad/s^2)^2/Hz, m^2/Hz for travel, N^2/Hz for forces. A vehicle
    without equipment gives an empty result. ``receptance``: a precomputed
    :func:`unit_receptance` on ``f_hz``.
    """
    f_hz = default_frequency_grid() if f_hz is None else np.asarray(f_hz, dtype=float)
    names = unit_output_names(model.vehicle)
    meta = {"vehicle": model.vehicle.name, "vehicle_digest": model.vehicle.digest}
    if not names:
        return PSDResult(f_hz, {}, speed_kmh=float(speed_kmh), spectrum=spectrum.name,
                         label=label, meta=meta)
    omega = 2 * np.pi * f_hz
    speed = kmh(speed_kmh)
    H = unit_receptance(model, f_hz) if receptance is None else receptance
    phasors = np.exp(-1j * omega[:, None] * wheel_time_lags(model, speed)[None, :])
    response = np.einsum("frw,fw->fr", H, phasors)
    psd = np.abs(response) ** 2 * spectrum.temporal_psd(f_hz, speed)[:, None]
    return PSDResult(f_hz, {name: psd[:, i] for i, name in enumerate(names)},
                     speed_kmh=float(speed_kmh), spectrum=spectrum.name,
                     label=label or f"PEM {speed_kmh:g} km/h, equipment", meta=meta)


def unit_psd_speeds(model: LinearModel, spectrum, speeds_kmh, f_hz=None) -> list:
    """:func:`unit_psd` at several speeds, sharing one :func:`unit_receptance`."""
    f_hz = default_frequency_grid() if f_hz is None else np.asarray(f_hz, dtype=float)
    H = unit_receptance(model, f_hz) if model.vehicle.equipment else None
    return [unit_psd(model, spectrum, v, f_hz, receptance=H) for v in speeds_kmh]


def unit_summary(vehicle, psd: PSDResult) -> dict:
    """RMS of each unit's quantities over the PSD's grid, keyed by unit name:
    ``acceleration_rms_m_s2``, ``pitch_acceleration_rms_rad_s2``, ``travel_rms_m`` and
    ``support_force_rms_n`` (``{"front", "rear"}``), ``body_force_rms_n``."""
    def rms(name):
        return float(np.sqrt(np.trapezoid(psd[name], psd.f_hz)))

    out = {}
    for unit in vehicle.equipment:
        n = unit.name
        out[n] = {"acceleration_rms_m_s2": rms(f"{n}_acc_z"),
                  "pitch_acceleration_rms_rad_s2": rms(f"{n}_acc_theta"),
                  "travel_rms_m": {s: rms(f"{n}_{s}_travel") for s in ("front", "rear")},
                  "support_force_rms_n": {s: rms(f"{n}_{s}_force") for s in ("front", "rear")},
                  "body_force_rms_n": rms(f"{n}_body_force")}
    return out


def predicted_travel(vehicle, spectrum, speed_kmh: float, sigmas: float = 3.0) -> dict:
    """Each unit's predicted support travel at a speed: ``{unit: {"rms_m": {front, rear},
    "predicted_m": sigmas x the larger RMS}}`` (m) from :func:`unit_psd` — the amplitude a
    mount's working range and stops must hold (3 sigma: 99.7 % of the time for a Gaussian
    response)."""
    summary = unit_summary(vehicle, unit_psd(LinearModel.from_vehicle(vehicle), spectrum,
                                             speed_kmh))
    return {name: {"rms_m": dict(r["travel_rms_m"]),
                   "predicted_m": sigmas * max(r["travel_rms_m"].values())}
            for name, r in summary.items()}
