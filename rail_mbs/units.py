"""Unit conversions at the edges of the package: speeds are given in km/h, computed in m/s."""

from __future__ import annotations

__all__ = ["kmh"]


def kmh(speed_kmh: float) -> float:
    """km/h -> m/s."""
    return float(speed_kmh) / 3.6
