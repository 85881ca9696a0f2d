"""Result keys as words with units, for the report's tables and provenance lines.

Result keys carry their SI unit in their name (``mount_stiffness_n_per_m``); a reader wants
"mount stiffness 26.38 kN/m". One table of unit suffixes turns the first into the second.
"""

from __future__ import annotations

import math
import re

__all__ = ["readable_label", "readable_value", "readable_pair", "readable_range"]

# Unit suffixes of result keys (SI in the key) -> (unit shown, factor to that unit).
_UNIT_SUFFIXES = (
    ("_n_s_per_m", "kN s/m", 1e-3), ("_n_m_per_rad", "kN m/rad", 1e-3),
    ("_n_per_m", "kN/m", 1e-3), ("_kg_m2", "kg m²", 1.0), ("_m_s2", "m/s²", 1.0),
    ("_rad_s2", "rad/s²", 1.0), ("_kmh", "km/h", 1.0), ("_hz", "Hz", 1.0), ("_kg", "kg", 1.0),
    ("_mm", "mm", 1.0), ("_m", "m", 1.0), ("_n", "kN", 1e-3), ("_s", "s", 1.0),
)
# Keys whose plain reading is not their words.
_KEY_WORDS = {"sperling": "Sperling index W_z", "seed": "track seed", "nmv_z": "N_MV,z",
              "wb_rms": "W_b-weighted RMS"}
# Absorber parameters (vehicle file keys, SI without a suffix): words, unit, factor.
_PARAMETERS = {"stiffness_per_side": ("k_e per side", "kN/m", 1e-3),
               "damping_per_side": ("c_e per side", "kN s/m", 1e-3),
               "half_support_span": ("l_e", "m", 1.0)}
_BAND = re.compile(r"_(\d+(?:\.\d+)?)_(\d+(?:\.\d+)?)$")


def readable_label(key: str) -> tuple[str, str, float]:
    """A result key as words, with its unit and the factor to it.

    ``"mount_stiffness_n_per_m"`` → ``("mount stiffness", "kN/m", 1e-3)``;
    ``"bounce_ratio_0.3_3"`` → ``("bounce ratio 0.3–3 Hz", "", 1.0)``.
    """
    if key in _PARAMETERS:
        return _PARAMETERS[key]
    name, unit, factor = str(key), "", 1.0
    for suffix, shown, scale in _UNIT_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            name, unit, factor = name[: -len(suffix)], shown, scale
            break
    band = _BAND.search(name)
    if band:
        name = f"{name[: band.start()]} {band.group(1)}–{band.group(2)} Hz"
    return _KEY_WORDS.get(name, name.replace("_", " ")), unit, factor


def _number_text(value, unit: str = "", factor: float = 1.0) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        return "–"
    v = value * factor
    if unit == "m" and abs(v) < 0.1:  # deflections, travels: in mm
        v, unit = v * 1e3, "mm"
    text = f"{v:d}" if isinstance(v, int) else f"{v:.4g}" if abs(v) < 1e5 else f"{v:.3e}"
    return f"{text} {unit}".strip()


def readable_value(key: str, value) -> str:
    """A result value in the unit of :func:`readable_label` (dicts as ``name value`` lists).

    ``readable_value("mount_stiffness_n_per_m", 26380.0)`` → ``"26.38 kN/m"``.
    """
    _, unit, factor = readable_label(key)
    if isinstance(value, dict):
        return ", ".join(f"{readable_label(k)[0]} {readable_value(key, v)}"
                         for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return ", ".join(_number_text(v, unit, factor) for v in value)
    return _number_text(value, unit, factor)


def readable_pair(key: str, value) -> str:
    """``"mount stiffness 26.38 kN/m"`` for ``("mount_stiffness_n_per_m", 26380.0)``."""
    return f"{readable_label(key)[0]} {readable_value(key, value)}"


def readable_range(key: str, low, high) -> str:
    """``"k_e per side 9.4–235 kN/m"`` for ``("stiffness_per_side", 9400.0, 235000.0)``."""
    label, unit, factor = readable_label(key)
    return (f"{label} {_number_text(low, '', factor)}–{_number_text(high, '', factor)} "
            f"{unit}").strip()
