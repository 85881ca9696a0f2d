"""The ``linear`` sweep engine: one case is the linear model's PEM PSD at one speed, its ride
indices at the car-body points and its band RMS (source paper Sections 2–3)."""

from __future__ import annotations

from ..linear.equipment import unit_psd, unit_summary
from ..linear.model import LinearModel
from ..linear.pem import pem_psd
from ..ride.indices import RIDE_KINDS, point_ride_indices
from ..track.spectra import load_spectrum
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, POINTS
from .cases import case_vehicle

__all__ = ["METRICS", "UNIT_METRICS", "CASE_KEYS", "evaluate_case", "unit_metrics"]

METRICS = tuple(f"{kind}.{point}" for kind in RIDE_KINDS for point in POINTS) + tuple(
    f"band_rms.{o}_{lo:g}_{hi:g}" for o in OUTPUTS for lo, hi in BANDS_HZ)
#: Per-unit metrics, ``equipment.<unit>.<quantity>`` (RMS over the PSD grid, SI): the unit's
#: bounce acceleration, each support's relative travel and force, the force into the car body.
UNIT_METRICS = ("acc_rms", "acc_theta_rms", "travel_rms_front", "travel_rms_rear",
                "support_force_rms_front", "support_force_rms_rear", "body_force_rms")
CASE_KEYS = {"model", "absorber", "spectrum", "speed_kmh", "window_s", "mass_ratio",
              "inertia_ratio"}


def evaluate_case(params: dict) -> dict:
    """One linear case for the sweep machinery.

    ``params``: ``model`` (name or path), ``absorber`` (bool, default True), ``spectrum``
    (default german-high), ``speed_kmh`` (required), ``window_s`` (frequency-line Sperling,
    default 5), optional ``mass_ratio``/``inertia_ratio`` (re-tuned absorber, docs/theory.md
    §5), and any vehicle parameter by dotted key (``absorber.stiffness_per_side`` ...),
    applied last.
    Returns nested metrics ``{"sperling": {point: W}, ..., "band_rms": {...}}``, and for a
    vehicle with equipment ``{"equipment": {unit: {quantity: value}}}`` (:data:`UNIT_METRICS`).
    """
    vehicle = case_vehicle(params, CASE_KEYS, "linear")
    spectrum = load_spectrum(params.get("spectrum", "german-high"))
    model = LinearModel.from_vehicle(vehicle)
    result = pem_psd(model, spectrum, float(params["speed_kmh"]))
    out = point_ride_indices(result, float(params.get("window_s", 5.0)), POINTS)
    out["band_rms"] = {f"{name}_{lo:g}_{hi:g}": result.band_rms(name, lo, hi)
                       for name in result.psd for lo, hi in BANDS_HZ}
    if vehicle.equipment:
        out["equipment"] = unit_metrics(vehicle, unit_psd(model, spectrum,
                                                          float(params["speed_kmh"])))
    return out


def unit_metrics(vehicle, psd) -> dict:
    """:data:`UNIT_METRICS` of every unit from its PSDs (:func:`unit_psd`)."""
    out = {}
    for name, r in unit_summary(vehicle, psd).items():
        out[name] = {"acc_rms": r["acceleration_rms_m_s2"],
                     "acc_theta_rms": r["pitch_acceleration_rms_rad_s2"],
                     "travel_rms_front": r["travel_rms_m"]["front"],
                     "travel_rms_rear": r["travel_rms_m"]["rear"],
                     "support_force_rms_front": r["support_force_rms_n"]["front"],
                     "support_force_rms_rear": r["support_force_rms_n"]["rear"],
                     "body_force_rms": r["body_force_rms_n"]}
    return out
