"""The vehicle of a sweep case, as every engine builds it: the model file, the absorber on or off
or re-tuned for a mass / inertia ratio, and dotted vehicle keys applied last."""

from __future__ import annotations

from ..absorber.tuning import retune_absorber
from ..errors import InputError, closest
from ..vehicle.definition import Vehicle

__all__ = ["case_vehicle"]


def case_vehicle(params: dict, allowed_keys, engine: str) -> Vehicle:
    """The vehicle of one sweep case (both engines): ``model``, ``absorber`` (bool),
    ``mass_ratio``/``inertia_ratio`` (re-tuned absorber) and dotted vehicle keys, applied last.

    ``allowed_keys``: the engine's non-dotted case keys; anything else is an error with a
    suggestion. ``speed_kmh`` is required.
    """
    overrides = {k: v for k, v in params.items() if "." in k}
    unknown = set(params) - set(allowed_keys) - set(overrides)
    if unknown:
        key = sorted(unknown)[0]
        raise InputError(f"{engine} case: unknown parameter '{key}'{closest(key, allowed_keys)}")
    if "speed_kmh" not in params:
        raise InputError(f"{engine} case: 'speed_kmh' is required")
    vehicle = Vehicle.load(params.get("model"))
    if not params.get("absorber", True):
        vehicle = vehicle.without_absorber()
    elif "mass_ratio" in params or "inertia_ratio" in params:
        vehicle = retune_absorber(vehicle, params.get("mass_ratio"), params.get("inertia_ratio"))
    if overrides:
        vehicle = vehicle.with_overrides(overrides)
    return vehicle
