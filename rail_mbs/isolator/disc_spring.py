"""Disc (Belleville) springs after Almen and László, single and stacked (docs/theory.md §6).

A disc of outer diameter D, inner diameter d, thickness t and free cone height h₀, made of a
material with Young's modulus E and Poisson ratio ν, deflected by x from its free shape (no
contact flats, DIN 2092 / EN 16984 with K₄ = 1), carries

    C  = D/d,   α = h₀/t,   x* = x/t
    K₁ = (1/π) ((C−1)/C)² / ((C+1)/(C−1) − 2/ln C)
    κ  = 4E/(1−ν²) · t⁴/(K₁ D²)                                   [N]
    F_d(x) = κ [ ½ x*³ − (3/2) α x*² + (α²+1) x* ]
    k_d(x) = (κ/t) [ (3/2) x*² − 3α x* + α² + 1 ]

so that the disc carries F_d(h₀) = κ α when flat, where its tangent is smallest,
k_d(h₀) = (κ/t)(1 − α²/2): negative for α > √2, zero ("quasi-zero stiffness") at α = √2.
The formulas are used beyond flat (h₀ < x ≤ 2h₀: the disc passes through flat towards its
mirror image), which needs seats that leave room for it (edge rings; in a series stack,
spacer rings between the discs, since face-to-face discs go solid at x = h₀).

Stresses are the nominal DIN 2092 values at the four cross-section corners I–IV and at the
point OM (upper face, mid-radius). The static check compares |σ_OM| with
:data:`SPRING_STEEL_SIGMA_OM_LIMIT_PA` (1600 MPa, the yield strength of the usual spring steels
C75S / 51CrV4 that DIN 2093 and the Schnorr handbook use as the bound on σ_OM).

References
----------
.. [1] J. O. Almen, A. László, "The uniform-section disk spring", Trans. ASME 58 (1936) 305–314.
.. [2] DIN 2092:2006 / DIN EN 16984:2017, Disc springs — Calculation.
.. [3] DIN 2093:2006 / DIN EN 16983:2017, Disc springs — Quality specifications, dimensions.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..checks import positive as _positive
from ..errors import InputError, SnapThroughError

__all__ = [
    "DiscSpring",
    "DiscStack",
    "DiscGeometryWarning",
    "SPRING_STEEL_YOUNGS_MODULUS_PA",
    "SPRING_STEEL_POISSON_RATIO",
    "SPRING_STEEL_SIGMA_OM_LIMIT_PA",
    "QUASI_ZERO_ALPHA",
    "diameter_ratio_factors",
]

SPRING_STEEL_YOUNGS_MODULUS_PA = 206e9
SPRING_STEEL_POISSON_RATIO = 0.3
#: Static bound on the compressive stress |σ_OM| (Pa): yield strength of C75S / 51CrV4.
SPRING_STEEL_SIGMA_OM_LIMIT_PA = 1.6e9
#: h₀/t at which the flattened disc has zero tangent stiffness.
QUASI_ZERO_ALPHA = math.sqrt(2.0)
# relative slack on α ≤ √2 so that a disc designed as exactly quasi-zero is not refused on
# round-off of h₀/t
_ALPHA_SLACK = 1e-9
_DIAMETER_RATIO_RANGE = (1.5, 4.0)


class DiscGeometryWarning(UserWarning):
    """A disc geometry outside the range where the Almen–László formulas are usually trusted."""


def diameter_ratio_factors(diameter_ratio: float) -> tuple[float, float, float]:
    """DIN 2092 factors K₁, K₂, K₃ of the diameter ratio C = D/d (no contact flats).

    Parameters
    ----------
    diameter_ratio : float
        C = D/d, > 1.

    Returns
    -------
    (K1, K2, K3) : tuple of float
        K₁ = (1/π)((C−1)/C)² / ((C+1)/(C−1) − 2/ln C), K₂ = (6/π)((C−1)/ln C − 1)/ln C,
        K₃ = (3/π)(C−1)/ln C. Dimensionless.
    """
    c = float(diameter_ratio)
    if not c > 1.0:
        raise InputError(f"diameter ratio D/d must be > 1, got {c!r}")
    log_c = math.log(c)
    k1 = (1.0 / math.pi) * ((c - 1.0) / c) ** 2 / ((c + 1.0) / (c - 1.0) - 2.0 / log_c)
    k2 = (6.0 / math.pi) * ((c - 1.0) / log_c - 1.0) / log_c
    k3 = (3.0 / math.pi) * (c - 1.0) / log_c
    return k1, k2, k3


class DiscSpring:
    """One conical disc spring (Almen–László, no contact flats).

    Parameters
    ----------
    outer_diameter_m : float
        D, outer diameter (m).
    inner_diameter_m : float
        d, inner diameter (m), 0 < d < D.
    thickness_m : float
        t, sheet thickness (m), > 0.
    free_height_m : float
        h₀, free cone height (inner height of the unloaded cone, without t) (m), ≥ 0.
    youngs_modulus_pa : float, optional
        E (Pa), default 206 GPa (spring steel).
    poisson_ratio : float, optional
        ν, default 0.3; must lie in (0, 0.5).

    Raises
    ------
    rail_mbs.errors.InputError
        For a geometry or material that breaks D > d > 0, t > 0, h₀ ≥ 0, E > 0, 0 < ν < 0.5.

    Warns
    -----
    DiscGeometryWarning
        When D/d lies outside 1.5–4, the range in which the formulas are usually applied.

    Notes
    -----
    Deflection ``x`` is measured from the free (unloaded) shape, positive when the cone is
    pressed flatter, in m; force is the axial load on the disc edges in N, positive in
    compression. Every method takes scalars or arrays.
    """

    def __init__(self, outer_diameter_m, inner_diameter_m, thickness_m, free_height_m,
                 youngs_modulus_pa=SPRING_STEEL_YOUNGS_MODULUS_PA,
                 poisson_ratio=SPRING_STEEL_POISSON_RATIO):
        self.outer_diameter_m = _positive("outer_diameter_m", outer_diameter_m, "m")
        self.inner_diameter_m = _positive("inner_diameter_m", inner_diameter_m, "m")
        if not self.inner_diameter_m < self.outer_diameter_m:
            raise InputError(
                f"inner_diameter_m must be smaller than outer_diameter_m, got d = "
                f"{self.inner_diameter_m!r} m >= D = {self.outer_diameter_m!r} m")
        self.thickness_m = _positive("thickness_m", thickness_m, "m")
        try:
            h0 = float(free_height_m)
        except (TypeError, ValueError):
            raise InputError(f"free_height_m must be a number in m, got {free_height_m!r}") \
                from None
        if not (h0 >= 0.0 and math.isfinite(h0)):
            raise InputError(f"free_height_m must be >= 0 and finite (m), got {free_height_m!r}")
        self.free_height_m = h0
        self.youngs_modulus_pa = _positive("youngs_modulus_pa", youngs_modulus_pa, "Pa")
        nu = _positive("poisson_ratio", poisson_ratio, "1")
        if not nu < 0.5:
            raise InputError(f"poisson_ratio must lie in (0, 0.5), got {poisson_ratio!r}")
        self.poisson_ratio = nu
        low, high = _DIAMETER_RATIO_RANGE
        if not low <= self.diameter_ratio <= high:
            warnings.warn(
                f"disc diameter ratio D/d = {self.diameter_ratio:.3g} is outside {low}–{high}, "
                "where the Almen–László formulas are usually applied", DiscGeometryWarning,
                stacklevel=2)
        self._k1, self._k2, self._k3 = diameter_ratio_factors(self.diameter_ratio)

    # -- geometry and constants ---------------------------------------------------------------
    @property
    def diameter_ratio(self) -> float:
        """C = D/d (dimensionless)."""
        return self.outer_diameter_m / self.inner_diameter_m

    @property
    def alpha(self) -> float:
        """α = h₀/t, the cone-height ratio that shapes the curve (dimensionless)."""
        return self.free_height_m / self.thickness_m

    @property
    def K1(self) -> float:  # noqa: N802 - the standard's symbol
        """DIN 2092 factor K₁ of the diameter ratio (dimensionless)."""
        return self._k1

    @property
    def K2(self) -> float:  # noqa: N802
        """DIN 2092 factor K₂ (stresses; dimensionless)."""
        return self._k2

    @property
    def K3(self) -> float:  # noqa: N802
        """DIN 2092 factor K₃ (stresses; dimensionless)."""
        return self._k3

    @property
    def plate_modulus_pa(self) -> float:
        """4E/(1−ν²) (Pa), the factor common to force and stresses."""
        return 4.0 * self.youngs_modulus_pa / (1.0 - self.poisson_ratio ** 2)

    @property
    def kappa(self) -> float:
        """κ = 4E/(1−ν²) · t⁴/(K₁ D²) (N): the force scale of F_d."""
        return self.plate_modulus_pa * self.thickness_m ** 4 \
            / (self._k1 * self.outer_diameter_m ** 2)

    @property
    def flat_deflection(self) -> float:
        """Deflection at which the disc is flat, x = h₀ (m)."""
        return self.free_height_m

    @property
    def flat_force(self) -> float:
        """F_d(h₀) = κ α (N), the force that flattens the disc."""
        return self.kappa * self.alpha

    @property
    def flat_stiffness(self) -> float:
        """k_d(h₀) = (κ/t)(1 − α²/2) (N/m), the smallest tangent stiffness."""
        return self.kappa / self.thickness_m * (1.0 - 0.5 * self.alpha ** 2)

    @property
    def free_overall_height_m(self) -> float:
        """l₀ = t + h₀ (m), the height of the unloaded disc."""
        return self.thickness_m + self.free_height_m

    @property
    def volume_m3(self) -> float:
        """Volume of the disc, π/4 (D² − d²) t (m³)."""
        return math.pi / 4.0 * (self.outer_diameter_m ** 2 - self.inner_diameter_m ** 2) \
            * self.thickness_m

    # -- force and stiffness ------------------------------------------------------------------
    def force(self, x):
        """Axial force F_d(x) (N) at deflection ``x`` (m) from the free shape."""
        xs = np.asarray(x, dtype=float) / self.thickness_m
        a = self.alpha
        return self.kappa * xs * (0.5 * xs * xs - 1.5 * a * xs + (a * a + 1.0))

    def stiffness(self, x):
        """Tangent stiffness k_d(x) = dF_d/dx (N/m) at deflection ``x`` (m)."""
        xs = np.asarray(x, dtype=float) / self.thickness_m
        a = self.alpha
        return self.kappa / self.thickness_m * (1.5 * xs * xs - 3.0 * a * xs + a * a + 1.0)

    def negative_stiffness_range(self):
        """Deflection interval (m) where k_d < 0, from the closed form, or ``None``.

        Returns
        -------
        None or (x_lo, x_hi)
            ``None`` for α ≤ √2 (the tangent never drops below zero; at α = √2 it just
            touches zero when flat); otherwise x/t ∈ ((3α − √(3α² − 6))/3, (3α + √(3α² − 6))/3),
            returned in m.
        """
        a = self.alpha
        if a <= QUASI_ZERO_ALPHA * (1.0 + _ALPHA_SLACK):
            return None
        half_width = math.sqrt(3.0 * a * a - 6.0) / 3.0
        return ((a - half_width) * self.thickness_m, (a + half_width) * self.thickness_m)

    # -- stresses -----------------------------------------------------------------------------
    def stresses(self, x) -> dict:
        """Nominal DIN 2092 stresses (Pa) at deflection ``x`` (m), negative = compressive.

        Returns
        -------
        dict
            ``"sigma_OM"`` (upper face at mid-radius, the static reference), ``"sigma_I"``
            (upper inner edge), ``"sigma_II"`` (lower inner edge), ``"sigma_III"`` (lower outer
            edge), ``"sigma_IV"`` (upper outer edge); each a float or array like ``x``.
            σ_II and σ_III are the tensile stresses that govern fatigue.
        """
        xs = np.asarray(x, dtype=float) / self.thickness_m
        scale = -self.plate_modulus_pa * self.thickness_m ** 2 \
            / (self._k1 * self.outer_diameter_m ** 2) * xs
        lever = self.alpha - 0.5 * xs
        k2, k3, c = self._k2, self._k3, self.diameter_ratio
        return {
            "sigma_OM": scale * 3.0 / math.pi,
            "sigma_I": scale * (k2 * lever + k3),
            "sigma_II": scale * (k2 * lever - k3),
            "sigma_III": scale / c * ((k2 - 2.0 * k3) * lever - k3),
            "sigma_IV": scale / c * ((k2 - 2.0 * k3) * lever + k3),
        }

    def check_static_stress(self, x_max, limit_pa=SPRING_STEEL_SIGMA_OM_LIMIT_PA) -> float:
        """Check |σ_OM| at the largest deflection ``x_max`` (m) against ``limit_pa`` (Pa).

        Returns
        -------
        float
            |σ_OM(x_max)| in Pa.

        Raises
        ------
        rail_mbs.errors.InputError
            When the stress exceeds the limit.
        """
        sigma = abs(float(self.stresses(x_max)["sigma_OM"]))
        if sigma > limit_pa:
            raise InputError(
                f"disc stress |sigma_OM| = {sigma / 1e6:.0f} MPa at deflection "
                f"{float(x_max) * 1e3:.3g} mm exceeds the spring-steel limit "
                f"{limit_pa / 1e6:.0f} MPa")
        return sigma

    def as_dict(self) -> dict:
        """Geometry and material (SI) as a plain dict."""
        return {
            "outer_diameter_m": self.outer_diameter_m,
            "inner_diameter_m": self.inner_diameter_m,
            "thickness_m": self.thickness_m,
            "free_height_m": self.free_height_m,
            "youngs_modulus_pa": self.youngs_modulus_pa,
            "poisson_ratio": self.poisson_ratio,
        }

    def __repr__(self) -> str:
        return (f"DiscSpring(outer_diameter_m={self.outer_diameter_m!r}, "
                f"inner_diameter_m={self.inner_diameter_m!r}, thickness_m={self.thickness_m!r}, "
                f"free_height_m={self.free_height_m!r}, "
                f"youngs_modulus_pa={self.youngs_modulus_pa!r}, "
                f"poisson_ratio={self.poisson_ratio!r})")


class DiscStack:
    """Identical discs, ``series`` stacked in series (alternating) and ``parallel`` nested.

    With total stack deflection X (m) shared equally by the series discs,
    F = n_p F_d(X/n_s) and k = (n_p/n_s) k_d(X/n_s).

    Parameters
    ----------
    disc : DiscSpring
        The disc.
    series : int, optional
        n_s ≥ 1, discs (or nested packets) in series.
    parallel : int, optional
        n_p ≥ 1, discs nested in parallel in each packet (friction between nested discs is
        neglected).

    Raises
    ------
    rail_mbs.errors.SnapThroughError
        For a disc with α > √2 in a series stack (n_s > 1): where its own tangent is negative
        the equal sharing of X is unstable (one disc snaps flat, another springs back), so
        such discs may only be used singly or nested in parallel (docs/theory.md §6).
    rail_mbs.errors.InputError
        For counts that are not positive integers.
    """

    def __init__(self, disc: DiscSpring, series: int = 1, parallel: int = 1):
        if not isinstance(disc, DiscSpring):
            raise InputError(f"disc must be a DiscSpring, got {type(disc).__name__}")
        for name, value in (("series", series), ("parallel", parallel)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise InputError(f"{name} must be an integer >= 1, got {value!r}")
        series, parallel = int(series), int(parallel)
        if series > 1 and disc.alpha > QUASI_ZERO_ALPHA * (1.0 + _ALPHA_SLACK):
            raise SnapThroughError(
                f"a disc with h0/t = {disc.alpha:.4g} > sqrt(2) has a negative tangent "
                f"stiffness near flat and cannot be stacked {series} in series (the discs would "
                "snap one by one); use it singly or nested in parallel, or use discs with "
                "h0/t <= sqrt(2) in series")
        self.disc = disc
        self.series = series
        self.parallel = parallel

    @property
    def number_of_discs(self) -> int:
        """n_s · n_p."""
        return self.series * self.parallel

    @property
    def flat_deflection(self) -> float:
        """Stack deflection with every disc flat, n_s h₀ (m)."""
        return self.series * self.disc.free_height_m

    @property
    def free_length_m(self) -> float:
        """Unloaded stack length n_s (n_p t + h₀) (m), without seats or spacer rings."""
        return self.series * (self.parallel * self.disc.thickness_m + self.disc.free_height_m)

    def disc_deflection(self, stack_deflection):
        """Deflection of each disc, X/n_s (m), for a stack deflection ``X`` (m)."""
        return np.asarray(stack_deflection, dtype=float) / self.series

    def force(self, stack_deflection):
        """Stack force F = n_p F_d(X/n_s) (N) at total stack deflection ``X`` (m)."""
        return self.parallel * self.disc.force(self.disc_deflection(stack_deflection))

    def stiffness(self, stack_deflection):
        """Stack tangent stiffness k = (n_p/n_s) k_d(X/n_s) (N/m) at deflection ``X`` (m)."""
        return self.parallel / self.series \
            * self.disc.stiffness(self.disc_deflection(stack_deflection))

    def as_dict(self) -> dict:
        """Disc geometry, material and the counts as a plain dict (SI)."""
        out = self.disc.as_dict()
        out["series"] = self.series
        out["parallel"] = self.parallel
        return out

    def __repr__(self) -> str:
        return f"DiscStack({self.disc!r}, series={self.series}, parallel={self.parallel})"
