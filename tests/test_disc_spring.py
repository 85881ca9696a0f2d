"""Almen–László disc spring and stacks (docs/theory.md §6)."""

import math

import numpy as np
import pytest

from rail_mbs.isolator.disc_spring import (
    QUASI_ZERO_ALPHA,
    DiscGeometryWarning,
    DiscSpring,
    DiscStack,
    diameter_ratio_factors,
)
from rail_mbs.errors import InputError, SnapThroughError

MM = 1e-3


@pytest.fixture
def disc_100():
    """D = 100 mm, d = 50 mm, t = 4 mm, h0 = 4 mm (alpha = 1), spring steel."""
    return DiscSpring(100 * MM, 50 * MM, 4 * MM, 4 * MM)


def test_k1_kappa_force_and_stiffness_against_hand_values(disc_100):
    # By hand: C = 2, ln 2 = 0.6931472, (C+1)/(C-1) - 2/ln C = 3 - 2.8853901 = 0.1146099,
    # ((C-1)/C)^2 = 0.25, K1 = 0.25 / (pi * 0.1146099) = 0.694333.
    assert disc_100.K1 == pytest.approx(0.694333, rel=2e-6)
    # 4E/(1-nu^2) = 4 * 206e9 / 0.91 = 9.054945e11 Pa; t^4 = 2.56e-10 m^4; D^2 = 0.01 m^2:
    # kappa = 9.054945e11 * 2.56e-10 / (0.694333 * 0.01) = 231.8066 / 6.94333e-3 = 33385.5 N.
    assert disc_100.kappa == pytest.approx(33385.5, rel=1e-5)
    # x = 2 mm: x* = 0.5, alpha = 1: 0.5*0.125 - 1.5*0.25 + 2*0.5 = 0.6875 -> F = 22952.5 N
    assert disc_100.force(2 * MM) == pytest.approx(22952.5, rel=1e-5)
    # k = (kappa/t) (1.5*0.25 - 3*0.5 + 2) = 8.346375e6 * 0.875 = 7.30308e6 N/m
    assert disc_100.stiffness(2 * MM) == pytest.approx(7.30308e6, rel=1e-5)
    # flat (x = h0): F = kappa*alpha = 33385.5 N, k = (kappa/t)(1 - 1/2) = 4.17319e6 N/m
    assert disc_100.force(4 * MM) == pytest.approx(33385.5, rel=1e-5)
    assert disc_100.flat_force == pytest.approx(33385.5, rel=1e-5)
    assert disc_100.stiffness(4 * MM) == pytest.approx(4.17319e6, rel=1e-5)
    assert disc_100.flat_deflection == 4 * MM
    assert disc_100.force(0.0) == 0.0


def test_stress_om_against_hand_value(disc_100):
    # sigma_OM(h0) = -4E/(1-nu^2) t^2/(K1 D^2) (h0/t) 3/pi
    #             = -9.054945e11 * 1.6e-5 / 6.94333e-3 * 1 * 0.9549297 = -1.99255e9 Pa
    assert disc_100.stresses(4 * MM)["sigma_OM"] == pytest.approx(-1.99255e9, rel=1e-5)
    k1, k2, k3 = diameter_ratio_factors(2.0)
    # K2 = (6/pi)(1/ln2 - 1)/ln2 = 1.219777, K3 = (3/pi)/ln2 = 1.377672
    assert (k2, k3) == pytest.approx((1.219777, 1.377672), rel=1e-6)
    s = disc_100.stresses(1 * MM)
    assert s["sigma_I"] < 0 and s["sigma_OM"] < 0       # upper face in compression
    assert s["sigma_II"] > 0 and s["sigma_III"] > 0     # lower edges in tension
    # DIN 2092 corners at x = 1 mm: factor -4E/(1-nu^2) t^2/(K1 D^2) x/t = -2.086594e9 * 0.25
    # = -5.21648e8 Pa, lever h0/t - x/(2t) = 0.875, K2 * 0.875 = 1.067305, K2 - 2 K3 = -1.535567:
    # I  = f (1.067305 + 1.377672)            = -1.275419e9 Pa
    # II = f (1.067305 - 1.377672)            =  1.61902e8 Pa
    # III = f/2 (-1.535567 * 0.875 - 1.377672) = 7.09779e8 Pa
    # IV  = f/2 (-1.535567 * 0.875 + 1.377672) = -8.8813e6 Pa
    assert s["sigma_I"] == pytest.approx(-1.275419e9, rel=1e-5)
    assert s["sigma_II"] == pytest.approx(1.61902e8, rel=1e-5)
    assert s["sigma_III"] == pytest.approx(7.09779e8, rel=1e-5)
    assert s["sigma_IV"] == pytest.approx(-8.8813e6, rel=1e-4)
    disc_100.check_static_stress(2 * MM)                # -996 MPa: fine
    with pytest.raises(InputError, match="sigma_OM"):
        disc_100.check_static_stress(4 * MM)            # -1993 MPa > 1600 MPa


@pytest.mark.parametrize("geometry", [
    (100, 50, 4, 4), (160, 82, 3.75, 5.25), (50, 25.4, 1.0, 2.5), (250, 127, 5, 0.0)])
def test_stiffness_is_the_derivative_of_force(geometry):
    disc = DiscSpring(*(g * MM for g in geometry))
    x = np.linspace(0.0, 2.0 * max(disc.free_height_m, disc.thickness_m), 41)
    step = 1e-7
    numeric = (disc.force(x + step) - disc.force(x - step)) / (2 * step)
    scale = disc.kappa / disc.thickness_m
    np.testing.assert_allclose(disc.stiffness(x), numeric, rtol=0, atol=1e-6 * scale)


@pytest.mark.parametrize("alpha", [1.5, 2.0, 2.5, 3.0])
def test_negative_stiffness_range_matches_closed_form(alpha):
    t = 2 * MM
    disc = DiscSpring(100 * MM, 50 * MM, t, alpha * t)
    lo, hi = disc.negative_stiffness_range()
    root = math.sqrt(3 * alpha ** 2 - 6)
    assert lo == pytest.approx(t * (3 * alpha - root) / 3, rel=1e-12)
    assert hi == pytest.approx(t * (3 * alpha + root) / 3, rel=1e-12)
    scale = disc.kappa / t
    # k_d vanishes at both ends, is negative inside (smallest when flat) and positive outside
    assert abs(disc.stiffness(lo)) < 1e-9 * scale and abs(disc.stiffness(hi)) < 1e-9 * scale
    assert disc.stiffness(0.5 * (lo + hi)) < 0
    assert disc.stiffness(alpha * t) == pytest.approx(scale * (1 - alpha ** 2 / 2), rel=1e-12)
    assert disc.stiffness(0.99 * lo) > 0 and disc.stiffness(1.01 * hi) > 0
    inside = np.linspace(lo, hi, 50)[1:-1]
    assert np.all(disc.stiffness(inside) < 0)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 1.0, 1.3, QUASI_ZERO_ALPHA])
def test_no_negative_stiffness_for_alpha_up_to_sqrt2(alpha):
    t = 2 * MM
    disc = DiscSpring(100 * MM, 50 * MM, t, alpha * t)
    assert disc.negative_stiffness_range() is None
    x = np.linspace(0.0, 3 * t, 601)
    assert disc.stiffness(x).min() >= -1e-9 * disc.kappa / t


def test_geometry_validation():
    with pytest.raises(InputError, match="inner_diameter_m"):
        DiscSpring(50 * MM, 50 * MM, 2 * MM, 1 * MM)
    with pytest.raises(InputError, match="thickness_m"):
        DiscSpring(100 * MM, 50 * MM, 0.0, 1 * MM)
    with pytest.raises(InputError, match="free_height_m"):
        DiscSpring(100 * MM, 50 * MM, 2 * MM, -1 * MM)
    with pytest.raises(InputError, match="inner_diameter_m"):
        DiscSpring(100 * MM, 0.0, 2 * MM, 1 * MM)
    with pytest.raises(InputError, match="youngs_modulus_pa"):
        DiscSpring(100 * MM, 50 * MM, 2 * MM, 1 * MM, youngs_modulus_pa=-1.0)
    with pytest.raises(InputError, match="poisson_ratio"):
        DiscSpring(100 * MM, 50 * MM, 2 * MM, 1 * MM, poisson_ratio=0.5)


@pytest.mark.parametrize("inner_mm", [80.0, 20.0])
def test_diameter_ratio_outside_usual_range_warns(inner_mm):
    with pytest.warns(DiscGeometryWarning, match="D/d"):
        disc = DiscSpring(100 * MM, inner_mm * MM, 2 * MM, 2 * MM)
    assert disc.kappa > 0


def test_stack_force_and_stiffness_in_series_and_parallel(disc_100):
    stack = DiscStack(disc_100, series=3, parallel=2)
    # 3 in series share X = 6 mm: each disc at 2 mm; 2 in parallel double the force
    assert stack.force(6 * MM) == pytest.approx(2 * 22952.5, rel=1e-5)
    assert stack.stiffness(6 * MM) == pytest.approx(2 / 3 * 7.30308e6, rel=1e-5)
    np.testing.assert_allclose(stack.force([0.0, 3 * MM]),
                               [0.0, 2 * float(disc_100.force(1 * MM))])
    assert stack.flat_deflection == pytest.approx(12 * MM)
    assert stack.number_of_discs == 6
    with pytest.raises(InputError, match="series"):
        DiscStack(disc_100, series=0)
    with pytest.raises(InputError, match="parallel"):
        DiscStack(disc_100, parallel=1.5)


def test_series_stack_of_snapping_discs_is_rejected():
    snapping = DiscSpring(100 * MM, 50 * MM, 2 * MM, 4 * MM)        # alpha = 2
    with pytest.raises(SnapThroughError, match=r"in series.*sqrt\(2\)"):
        DiscStack(snapping, series=2)
    # singly or nested in parallel is allowed
    assert DiscStack(snapping, series=1, parallel=3).force(4 * MM) == pytest.approx(
        3 * float(snapping.force(4 * MM)))
    # the quasi-zero disc (alpha = sqrt 2) may be stacked in series
    quasi_zero = DiscSpring(100 * MM, 50 * MM, 2 * MM, math.sqrt(2) * 2 * MM)
    assert DiscStack(quasi_zero, series=10).series == 10
