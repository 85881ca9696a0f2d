"""Rules of a vehicle definition that stand apart from its schema: where a vehicle file is
found (a name in ``models/`` or a path), the first bending a flexible car body may have, and
what ``with_overrides`` takes."""

from __future__ import annotations

import math
from pathlib import Path

from ..data import data_dir
from ..errors import VehicleFileError, closest

__all__ = ["available_models", "resolve_model_path", "PLAUSIBLE_FIRST_BENDING_HZ",
           "check_first_bending", "check_overrides"]

#: First free-free bending frequency a car body can have, Hz (low, high): ~8-12 Hz for
#: high-speed coaches, 2 Hz for a long, soft freight wagon; an EI outside is a unit slip
#: (N mm^2 for N m^2 is 1e6) that removes the mode from the ride band or drowns it.
PLAUSIBLE_FIRST_BENDING_HZ = (2.0, 60.0)
#: beta_1 L of the free-free beam (first root of cos x cosh x = 1).
_FREE_FREE_BETA1_L = 4.730040744862704


def available_models() -> list[str]:
    """Names of the vehicle definitions shipped in ``models/``."""
    return sorted(p.stem for p in data_dir("models").glob("*.toml"))


def resolve_model_path(name_or_path: str | Path) -> Path:
    """A vehicle name in ``models/`` or a path to a TOML file."""
    text = str(name_or_path)
    candidate = Path(text).expanduser()
    if candidate.suffix == ".toml" or candidate.exists() or "/" in text:
        if candidate.is_dir():
            raise VehicleFileError(f"{text}: a folder, not a vehicle file (give a .toml file "
                                   "or a name in models/)")
        if not candidate.is_file():
            raise VehicleFileError(f"{text}: vehicle file not found")
        return candidate
    path = data_dir("models") / f"{text}.toml"
    if not path.is_file():
        names = available_models()
        raise VehicleFileError(f"unknown vehicle '{text}'{closest(text, names)}; "
                               f"available: {', '.join(names)} (or give a path to a .toml file)")
    return path


def check_first_bending(cb: dict, origin: str) -> list[str]:
    """EI must give the body's first bending inside :data:`PLAUSIBLE_FIRST_BENDING_HZ`:
    f_1 = (beta_1 L)^2 / (2 pi L^2) sqrt(EI L / m) for its mass m and length L."""
    mass, length, ei = cb["mass"], cb["length"], cb["bending_stiffness"]
    scale = _FREE_FREE_BETA1_L ** 2 / (2 * math.pi * length ** 2) * math.sqrt(length / mass)
    f1 = scale * math.sqrt(ei)
    low, high = PLAUSIBLE_FIRST_BENDING_HZ
    if low <= f1 <= high:
        return []
    return [f"{origin}: car_body.bending_stiffness = {ei!r}: gives a first bending frequency of "
            f"{f1:.4g} Hz for a body of {mass:g} kg and {length:g} m; a railway car body bends "
            f"first at {low:g}-{high:g} Hz (EI {(low / scale) ** 2:.3g}-{(high / scale) ** 2:.3g}"
            " N m^2 for this body): a unit mistake (N mm^2?)"]


def check_overrides(overrides) -> None:
    """``with_overrides`` takes a dict of dotted keys: a :class:`TypeError` otherwise."""
    if not isinstance(overrides, dict):
        raise TypeError(f"overrides must be a dict of dotted keys and values, e.g. "
                        f"{{'absorber.stiffness_per_side': 5e4}}, got {type(overrides).__name__}")
