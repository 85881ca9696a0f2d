"""The one vocabulary of results: car-body outputs, ride points, frequency bands, key spellings.

Every engine, study, sweep, file and report names outputs, points and bands from here, so a
key is spelt one way everywhere (``band_label(0.3, 3.0)`` is ``"0.3-3 Hz"`` in nested JSON,
``band_suffix(0.3, 3.0)`` is ``"0.3_3"`` in flat metric names such as ``bounce_rms_0.3_3``).
"""

from __future__ import annotations

__all__ = [
    "OUTPUTS", "OUTPUT_UNITS", "OUTPUT_TITLES", "POINTS", "POINT_TITLES", "POINT_SIDES",
    "BANDS_HZ", "RIGID_BAND_HZ", "band_label", "band_suffix", "floor_point_name", "output_unit",
]

#: Car-body outputs: bounce z_b'', pitch θ_b'' (the rigid coordinates), and the vertical floor
#: acceleration at the car-body centre (x = 0), above the leading bogie (x = +l_b) and above the
#: trailing bogie (x = -l_b), with the bending of a flexible body.
OUTPUTS = ("bounce", "pitch", "centre", "leading", "trailing")
OUTPUT_UNITS = {"bounce": "m/s^2", "pitch": "rad/s^2", "centre": "m/s^2", "leading": "m/s^2",
                "trailing": "m/s^2"}
OUTPUT_TITLES = {"bounce": "car body bounce", "pitch": "car body pitch",
                 "centre": "car body centre", "leading": "above leading bogie",
                 "trailing": "above trailing bogie"}

#: Ride points (floor points at which ride indices are evaluated) and their position as a
#: multiple of the half bogie-centre distance l_b (x = side · l_b, x forward).
POINTS = ("centre", "leading", "trailing")
POINT_SIDES = {"centre": 0.0, "leading": +1.0, "trailing": -1.0}
POINT_TITLES = {p: OUTPUT_TITLES[p] for p in POINTS}

#: Frequency bands (Hz) of band-RMS comparisons: the rigid car-body modes, and the bogie modes.
BANDS_HZ = ((0.3, 3.0), (3.0, 20.0))
RIGID_BAND_HZ = BANDS_HZ[0]


def band_label(lo: float, hi: float) -> str:
    """Key of a band in nested results: ``band_label(0.3, 3.0) == "0.3-3 Hz"``."""
    return f"{lo:g}-{hi:g} Hz"


def band_suffix(lo: float, hi: float) -> str:
    """Suffix of a band in flat metric names: ``band_suffix(0.3, 3.0) == "0.3_3"``."""
    return f"{lo:g}_{hi:g}"


def floor_point_name(x_m: float) -> str:
    """Output name of an extra car-body floor point at body-local x (m), e.g. ``floor_x+3.5``."""
    return f"floor_x{float(x_m):+g}"


def output_unit(name: str) -> str:
    """Unit of an output's acceleration: rad/s^2 for pitch, m/s^2 for every floor point."""
    return OUTPUT_UNITS.get(name, "m/s^2")
