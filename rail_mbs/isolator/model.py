"""High-static-low-dynamic-stiffness (HSLDS) isolator: rubber in parallel with a pre-compressed
disc-spring stack (SPEC §6).

Model and conventions
---------------------
One isolator (mount) is a rubber element of stiffness k_z in parallel with a
:class:`~rail_mbs.isolator.disc_spring.DiscStack` (n_s discs in series, n_p nested in parallel).

* ``u`` (m) is the isolator's **compression measured from its installed state**, i.e. the
  configuration in which it was assembled before the absorber's weight acts on it; positive when
  the car body and the absorber move towards each other across the mount. It is the relative
  displacement a spring element between car body and absorber sees from the assembled
  configuration. The **force** (N) is the total supporting force of the mount, positive when it
  pushes the supported mass (the absorber) away from the car body, i.e. up.
* **Preload.** The stack is assembled pre-compressed by ``preload_deflection_m`` = X_pre (a
  preload bolt or adjustable seat holds it), so its deflection is X = X_pre + u and each disc's
  deflection from free is x = (X_pre + u)/n_s. The rubber is unstrained at u = 0. Hence

      F(u) = k_z u + n_p F_d((X_pre + u)/n_s),      k(u) = k_z + (n_p/n_s) k_d((X_pre + u)/n_s).

  At u = 0 the mount pushes with the preload F(0) = n_p F_d(X_pre/n_s); under a static load W the
  mount sags by u_eq, the rubber's share δ_st = (W − n_p F_d(x_eq))/k_z, with the discs at
  x_eq = (X_pre + u_eq)/n_s. :meth:`HSLDSIsolator.from_operating_point` chooses X_pre so that
  the discs sit exactly at a chosen x_eq (the design puts them flat, x_eq = h₀, where the disc
  tangent is smallest) under the load.
* **Validity.** The law above is the loaded branch: it holds while u ≥ 0. For u < 0 the
  stack would be back on its preload stop (and the rubber in tension), which the smooth law does
  not model; :meth:`HSLDSIsolator.check_stability` refuses working ranges that reach u < 0, and
  :meth:`HSLDSIsolator.working_range` clips there. The travel ends where each disc reaches its
  mirrored cone, x = 2h₀ (or x = t for a flat disc), unless ``max_disc_deflection_m`` says else.
* :meth:`HSLDSIsolator.force_law` is the single force law shared with the Exudyn model: a cubic
  in u written in Horner form with Python-float coefficients, using only ``+`` and ``*``, so it
  evaluates floats, numpy arrays and ``exudyn.symbolic.Real`` expressions alike.

The design routine (:func:`design_isolator`, in :mod:`rail_mbs.isolator.design`) is re-exported
here.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..checks import positive
from .disc_spring import DiscStack
from ..errors import InputError, IsolatorDesignError, SnapThroughError

__all__ = [
    "HSLDSIsolator",
    "design_isolator",
    "IsolatorDesign",
]


def __getattr__(name):  # lazy re-export, avoids a circular import with isolator_design
    if name in ("design_isolator", "IsolatorDesign"):
        from . import design as isolator_design

        return getattr(isolator_design, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class HSLDSIsolator:
    """Rubber of stiffness k_z in parallel with a pre-compressed disc stack.

    Parameters
    ----------
    rubber_stiffness_n_per_m : float
        k_z (N/m), > 0.
    stack : DiscStack
        The disc stack.
    preload_deflection_m : float
        X_pre (m): compression of the whole stack from its free length at u = 0 (installed
        state), 0 ≤ X_pre < the stack's travel.
    max_disc_deflection_m : float, optional
        Largest deflection of each disc from free (m) that the seats allow, which ends the
        travel; default 2h₀ (the mirrored cone), or t for a flat disc.

    Notes
    -----
    See the module docstring for the sign conventions. All methods taking ``u`` accept scalars
    or numpy arrays (m).
    """

    def __init__(self, rubber_stiffness_n_per_m, stack: DiscStack, preload_deflection_m,
                 max_disc_deflection_m=None):
        if not isinstance(stack, DiscStack):
            raise InputError(f"stack must be a DiscStack, got {type(stack).__name__}")
        k_z = positive("rubber_stiffness_n_per_m", rubber_stiffness_n_per_m, "N/m")
        disc = stack.disc
        if max_disc_deflection_m is None:
            max_disc_deflection_m = 2.0 * disc.free_height_m if disc.free_height_m > 0.0 \
                else disc.thickness_m
        x_max = positive("max_disc_deflection_m", max_disc_deflection_m, "m")
        x_pre = float(preload_deflection_m)
        if not (0.0 <= x_pre < stack.series * x_max):
            raise InputError(
                f"preload_deflection_m must lie in [0, {stack.series * x_max:.6g}) m (the stack's "
                f"travel), got {preload_deflection_m!r}")
        self.rubber_stiffness_n_per_m = k_z
        self.stack = stack
        self.preload_deflection_m = x_pre
        self.max_disc_deflection_m = x_max

        # F(u) = a0 + a1 u + a2 u² + a3 u³ with w = u/s, s = n_s t, p = X_pre/s:
        # n_p κ [½(p+w)³ − (3/2)α(p+w)² + (α²+1)(p+w)] expanded in w, plus k_z u.
        alpha, kappa = disc.alpha, disc.kappa
        n_p = float(stack.parallel)
        s = stack.series * disc.thickness_m
        p = x_pre / s
        scale = n_p * kappa
        a0 = scale * (0.5 * p ** 3 - 1.5 * alpha * p ** 2 + (alpha ** 2 + 1.0) * p)
        a1 = scale / s * (1.5 * p ** 2 - 3.0 * alpha * p + alpha ** 2 + 1.0) + k_z
        a2 = scale / s ** 2 * 1.5 * (p - alpha)
        a3 = scale / s ** 3 * 0.5
        self._coefficients = (float(a0), float(a1), float(a2), float(a3))

    # -- construction from the operating point ------------------------------------------------
    @classmethod
    def from_operating_point(cls, rubber_stiffness_n_per_m, stack: DiscStack, load_n,
                             disc_deflection_at_equilibrium_m, max_disc_deflection_m=None):
        """The isolator whose discs sit at ``disc_deflection_at_equilibrium_m`` under ``load_n``.

        Parameters
        ----------
        rubber_stiffness_n_per_m : float
            k_z (N/m).
        stack : DiscStack
            The disc stack.
        load_n : float
            Static load W on the mount (N).
        disc_deflection_at_equilibrium_m : float
            x_eq, each disc's deflection from free at the static equilibrium (m).
        max_disc_deflection_m : float, optional
            See :class:`HSLDSIsolator`.

        Returns
        -------
        HSLDSIsolator
            With u_eq = (W − n_p F_d(x_eq))/k_z and X_pre = n_s x_eq − u_eq.

        Raises
        ------
        rail_mbs.errors.IsolatorDesignError
            When the stack alone carries W or more at x_eq (u_eq ≤ 0: the mount would stay on
            its preload stop), or when x_eq needs a negative preload.
        """
        k_z = positive("rubber_stiffness_n_per_m", rubber_stiffness_n_per_m, "N/m")
        x_eq = float(disc_deflection_at_equilibrium_m)
        stack_force = float(stack.force(stack.series * x_eq))
        u_eq = (float(load_n) - stack_force) / k_z
        if not u_eq > 0.0:
            raise IsolatorDesignError(
                f"the disc stack alone carries {stack_force:.6g} N at x_eq = {x_eq * 1e3:.4g} mm, "
                f"not less than the load {float(load_n):.6g} N: the mount would stay on its "
                "preload stop")
        x_pre = stack.series * x_eq - u_eq
        if x_pre < 0.0:
            raise IsolatorDesignError(
                f"the rubber's share of the sag ({u_eq * 1e3:.4g} mm) exceeds the stack deflection "
                f"at equilibrium ({stack.series * x_eq * 1e3:.4g} mm): no preload reaches it")
        return cls(k_z, stack, x_pre, max_disc_deflection_m=max_disc_deflection_m)

    # -- the force law ------------------------------------------------------------------------
    @property
    def force_law_coefficients(self) -> tuple[float, float, float, float]:
        """(a0, a1, a2, a3) of F(u) = a0 + a1 u + a2 u² + a3 u³ (N, N/m, N/m², N/m³)."""
        return self._coefficients

    def force_law(self, u):
        """Total supporting force F(u) (N) at compression ``u`` (m) from the installed state.

        Written as ``a0 + u*(a1 + u*(a2 + u*a3))`` with Python-float coefficients and nothing
        else, so ``u`` may be a float, a numpy array or an ``exudyn.symbolic.Real`` (then the
        result is a symbolic expression that Exudyn compiles into a user function). Valid on
        the loaded branch, 0 ≤ u ≤ ``travel_m``.
        """
        a0, a1, a2, a3 = self._coefficients
        return a0 + u * (a1 + u * (a2 + u * a3))

    def force(self, u):
        """Total supporting force (N) at compression ``u`` (m); same law as :meth:`force_law`."""
        return self.force_law(np.asarray(u, dtype=float) if not np.isscalar(u) else float(u))

    def tangent_stiffness(self, u):
        """dF/du (N/m) at compression ``u`` (m)."""
        _, a1, a2, a3 = self._coefficients
        u = np.asarray(u, dtype=float) if not np.isscalar(u) else float(u)
        return a1 + u * (2.0 * a2 + u * 3.0 * a3)

    def rubber_force(self, u):
        """Force carried by the rubber, k_z u (N)."""
        return self.rubber_stiffness_n_per_m * np.asarray(u, dtype=float)

    def stack_force(self, u):
        """Force carried by the disc stack, n_p F_d((X_pre + u)/n_s) (N)."""
        return self.stack.force(self.preload_deflection_m + np.asarray(u, dtype=float))

    def disc_deflection(self, u):
        """Each disc's deflection from free, (X_pre + u)/n_s (m)."""
        return (self.preload_deflection_m + np.asarray(u, dtype=float)) / self.stack.series

    @property
    def preload_force_n(self) -> float:
        """F(0) (N): the force the stack's preload stop holds in the installed state."""
        return self._coefficients[0]

    @property
    def travel_m(self) -> float:
        """Largest compression u (m): every disc at ``max_disc_deflection_m``."""
        return self.stack.series * self.max_disc_deflection_m - self.preload_deflection_m

    # -- statics ------------------------------------------------------------------------------
    def _stationary_points(self, lo: float, hi: float) -> list[float]:
        _, a1, a2, a3 = self._coefficients
        # 3 a3 u² + 2 a2 u + a1 = 0
        disc = (2.0 * a2) ** 2 - 12.0 * a3 * a1
        if disc <= 0.0:
            return []
        root = math.sqrt(disc)
        points = sorted(((-2.0 * a2 - root) / (6.0 * a3), (-2.0 * a2 + root) / (6.0 * a3)))
        return [p for p in points if lo < p < hi]

    def equilibria(self, load_n) -> np.ndarray:
        """Every compression u (m) in the travel [0, ``travel_m``] with F(u) = ``load_n`` (N).

        Returns
        -------
        numpy.ndarray
            Sorted roots; more than one means the mount can jump between equilibria.
        """
        load = float(load_n)
        lo, hi = 0.0, self.travel_m
        knots = [lo] + self._stationary_points(lo, hi) + [hi]
        roots: list[float] = []
        for left, right in zip(knots[:-1], knots[1:]):
            f_left = float(self.force_law(left)) - load
            f_right = float(self.force_law(right)) - load
            if f_left == 0.0:
                candidate = left
            elif f_right == 0.0:
                candidate = right
            elif f_left * f_right < 0.0:
                candidate = brentq(lambda u: float(self.force_law(u)) - load, left, right,
                                   xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
            else:
                continue
            if not roots or abs(candidate - roots[-1]) > 1e-12 * max(1.0, abs(candidate)):
                roots.append(candidate)
        return np.array(roots)

    def static_equilibrium(self, load_n) -> float:
        """Compression u_eq (m) under the static load ``load_n`` (N).

        Returns the lowest root of F(u) = W in the travel: the one reached by loading the mount
        from its installed state. :meth:`equilibria` gives all of them;
        :meth:`check_stability` refuses several.

        Raises
        ------
        rail_mbs.errors.IsolatorDesignError
            When the load is below the preload (the mount stays on its stop) or above what the
            stack and rubber carry at the end of the travel.
        """
        roots = self.equilibria(load_n)
        if roots.size:
            return float(roots[0])
        load = float(load_n)
        if load < self.preload_force_n:
            raise IsolatorDesignError(
                f"load {load:.6g} N is below the isolator's preload {self.preload_force_n:.6g} N: "
                "it stays on its preload stop")
        raise IsolatorDesignError(
            f"load {load:.6g} N exceeds what the isolator carries within its travel "
            f"({self.travel_m * 1e3:.4g} mm, {float(self.force_law(self.travel_m)):.6g} N)")

    def linearised_stiffness(self, load_n) -> float:
        """Tangent stiffness (N/m) at the static equilibrium under ``load_n`` (N): the spring
        constant of the linear model."""
        return float(self.tangent_stiffness(self.static_equilibrium(load_n)))

    def check_stability(self, load_n, working_range_m) -> float:
        """Refuse snap-through under ``load_n`` (N) over ±``working_range_m`` (m).

        Rules, in this order: (1) one equilibrium only in the travel; (2) total tangent
        stiffness positive over u_eq ± working range; (3) the working range stays on the loaded
        branch (u ≥ 0) and within the travel.

        Returns
        -------
        float
            u_eq (m).

        Raises
        ------
        rail_mbs.errors.SnapThroughError
            Rules 1 and 2, saying which.
        rail_mbs.errors.IsolatorDesignError
            Rule 3.
        """
        amplitude = float(working_range_m)
        if not amplitude >= 0.0:
            raise InputError(f"working_range_m must be >= 0, got {working_range_m!r}")
        roots = self.equilibria(load_n)
        if roots.size > 1:
            where = ", ".join(f"{r * 1e3:.4g}" for r in roots)
            raise SnapThroughError(
                f"several equilibria under {float(load_n):.6g} N, at u = {where} mm: the isolator "
                "can snap between them")
        u_eq = self.static_equilibrium(load_n)
        u_lo, u_hi = u_eq - amplitude, u_eq + amplitude
        candidates = [u_lo, u_hi] + self._stationary_points(u_lo, u_hi)
        _, a1, a2, a3 = self._coefficients
        vertex = -a2 / (3.0 * a3)
        if u_lo < vertex < u_hi:
            candidates.append(vertex)
        k_values = [float(self.tangent_stiffness(u)) for u in candidates]
        k_min = min(k_values)
        if k_min <= 0.0:
            u_min = candidates[k_values.index(k_min)]
            raise SnapThroughError(
                f"negative tangent stiffness {k_min:.4g} N/m at u = {u_min * 1e3:.4g} mm, "
                f"{(u_min - u_eq) * 1e3:+.3g} mm from equilibrium, within the working range "
                f"±{amplitude * 1e3:.3g} mm: snap-through")
        if u_lo < 0.0:
            raise IsolatorDesignError(
                f"the working range ±{amplitude * 1e3:.3g} mm about u_eq = {u_eq * 1e3:.4g} mm "
                "reaches below the installed state: the stack would return to its preload stop "
                "and the rubber go into tension")
        if u_hi > self.travel_m:
            raise IsolatorDesignError(
                f"the working range ±{amplitude * 1e3:.3g} mm about u_eq = {u_eq * 1e3:.4g} mm "
                f"exceeds the travel {self.travel_m * 1e3:.4g} mm")
        return u_eq

    def working_range(self, load_n, tolerance=0.2, reference_stiffness_n_per_m=None,
                      clip_to_travel=True) -> tuple[float, float]:
        """Interval of u (m) about equilibrium where the tangent stays within ±tolerance.

        Parameters
        ----------
        load_n : float
            Static load (N).
        tolerance : float, optional
            Relative band, default 0.2 (±20 %).
        reference_stiffness_n_per_m : float, optional
            The stiffness the band is centred on (e.g. k_a,opt); default the tangent at
            equilibrium.
        clip_to_travel : bool, optional
            Clip to the loaded branch [0, ``travel_m``] (default True).

        Returns
        -------
        (u_lo, u_hi) : tuple of float
            The largest interval containing u_eq on which
            (1 − tol) k_ref ≤ k(u) ≤ (1 + tol) k_ref, in m of compression.

        Raises
        ------
        rail_mbs.errors.IsolatorDesignError
            When the tangent at equilibrium itself is outside the band.
        """
        tol = float(tolerance)
        if not 0.0 < tol < 1.0:
            raise InputError(f"tolerance must lie in (0, 1), got {tolerance!r}")
        u_eq = self.static_equilibrium(load_n)
        k_eq = float(self.tangent_stiffness(u_eq))
        k_ref = k_eq if reference_stiffness_n_per_m is None else float(reference_stiffness_n_per_m)
        if not k_ref > 0.0:
            raise IsolatorDesignError(f"reference stiffness must be positive, got {k_ref:.4g} N/m")
        bounds = ((1.0 - tol) * k_ref, (1.0 + tol) * k_ref)
        if not bounds[0] <= k_eq <= bounds[1]:
            raise IsolatorDesignError(
                f"tangent at equilibrium {k_eq:.4g} N/m is outside ±{tol:.0%} of {k_ref:.4g} N/m")
        _, a1, a2, a3 = self._coefficients
        u_lo, u_hi = -math.inf, math.inf
        for bound in bounds:  # 3 a3 u² + 2 a2 u + (a1 − bound) = 0
            disc = (2.0 * a2) ** 2 - 12.0 * a3 * (a1 - bound)
            if disc < 0.0:
                continue
            root = math.sqrt(disc)
            for r in ((-2.0 * a2 - root) / (6.0 * a3), (-2.0 * a2 + root) / (6.0 * a3)):
                if r > u_eq:
                    u_hi = min(u_hi, r)
                elif r < u_eq:
                    u_lo = max(u_lo, r)
        if clip_to_travel:
            u_lo, u_hi = max(u_lo, 0.0), min(u_hi, self.travel_m)
        return (u_lo, u_hi)

    def working_amplitude(self, load_n, tolerance=0.2, reference_stiffness_n_per_m=None) -> float:
        """Symmetric amplitude (m) of :meth:`working_range`: min(u_eq − u_lo, u_hi − u_eq)."""
        u_eq = self.static_equilibrium(load_n)
        u_lo, u_hi = self.working_range(load_n, tolerance, reference_stiffness_n_per_m)
        return min(u_eq - u_lo, u_hi - u_eq)

    def __repr__(self) -> str:
        return (f"HSLDSIsolator(rubber_stiffness_n_per_m={self.rubber_stiffness_n_per_m!r}, "
                f"stack={self.stack!r}, preload_deflection_m={self.preload_deflection_m!r})")
