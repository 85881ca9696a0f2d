"""High-static-low-dynamic-stiffness (HSLDS) isolator: rubber in parallel with a pre-compressed
disc-spring stack (docs/theory.md §6).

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
* **Full travel.** Between its stops the mount follows the law above. With
  :class:`MountStops` it carries one law over the whole travel:

      F(u) = k_z u + n_p F_d((X_pre + u)/n_s) + k_b s(u − u_b) − k_r s(u_r − u)

  with the smooth ramp s(x) = ε ln(1 + e^{x/ε}) (the softplus, C^∞, written overflow-safe as
  max(x, 0) + ε ln(1 + e^{−|x|/ε})). The **rebound stop** at u_r (default 0: the preload bolt
  or seat that holds the stack at X_pre, i.e. where the preloaded stack would unload) and the
  **bump stop** at u_b (a rubber pad at a clearance beyond equilibrium) are elastic springs
  k_r, k_b; a stop damping (N s/m) acts only while in contact (:meth:`HSLDSIsolator.stop_damping_force`).
  Beyond the rebound stop the stack and rubber law is continued: its tangent there is below
  1 % of the stop's. The stack's **construction** lets every disc pass through flat: in a
  series stack the discs are separated by spacer rings at alternating inner and outer rims (a
  single disc sits on an outer-rim seat and is loaded at its inner rim), so each disc may
  deflect on towards its mirrored cone, x ≤ 2h₀; that is the construction's own limit
  (``travel_m``), and the bump stop must lie before it. A plain face-to-face series stack
  would go solid at flat, which is exactly the design's equilibrium.
* Without stops the law is only the loaded branch (valid for 0 ≤ u ≤ ``travel_m``):
  :meth:`HSLDSIsolator.check_stability` refuses working ranges that leave it.
* :meth:`HSLDSIsolator.force_law` is the single force law shared with the Exudyn model and the
  :func:`scipy.integrate.solve_ivp` reference: the cubic in Horner form with Python-float
  coefficients, plus the stop terms written with ``max``, ``abs``, ``exp`` and ``log``, taken
  from numpy for numbers and arrays and from ``exudyn.symbolic`` for symbolic values, so the
  same code evaluates floats, numpy arrays and compiled Exudyn expressions.

The design routine is :func:`rail_mbs.isolator.design.design_isolator`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..checks import positive
from ..errors import InputError, IsolatorDesignError, SnapThroughError
from ..lazy import scipy_optimize
from ..plotting import new_figure
from .disc_spring import DiscStack

__all__ = [
    "HSLDSIsolator",
    "MountStops",
    "softplus",
    "logistic",
    "MountCurve",
]



#: Default smoothing length ε of the stop contact ramp (m): the stop's force rises from
#: k ε ln 2 at the clearance to k·x a few ε beyond it; 0.2 mm keeps generalized-α's Newton
#: iteration at one or two iterations per step at stop contact with a 1 ms step.
STOP_SMOOTHING_M = 2e-4


class _NumpyMath:
    """max/abs/exp/log on floats and arrays (the numpy side of :meth:`HSLDSIsolator.force_law`)."""

    @staticmethod
    def max(x, y):
        return np.maximum(x, y)

    abs = staticmethod(np.abs)
    exp = staticmethod(np.exp)
    log = staticmethod(np.log)


def _math_for(value):
    """numpy for numbers and arrays, ``exudyn.symbolic`` for symbolic values (same names)."""
    if isinstance(value, (int, float, np.ndarray, np.generic)):
        return _NumpyMath
    import exudyn

    return exudyn.symbolic


def softplus(x, smoothing_m, math_=None):
    """Smooth ramp ε ln(1 + e^{x/ε}) (m) of a penetration ``x`` (m), overflow-safe.

    Written ``max(x, 0) + ε ln(1 + e^{−|x|/ε})``: no exponential of a large positive number,
    so it holds for any x. It tends to max(x, 0) away from 0 (error below ε e^{−|x|/ε}), is
    ε ln 2 at x = 0 and has the logistic :func:`logistic` as its slope (C^∞).
    ``math_`` supplies ``max``, ``abs``, ``exp``, ``log`` (default: chosen from ``x``).
    """
    m = _math_for(x) if math_ is None else math_
    eps = float(smoothing_m)
    return m.max(x, 0.0) + eps * m.log(1.0 + m.exp(m.abs(x) * (-1.0 / eps)))


def logistic(x, smoothing_m, math_=None):
    """Slope of :func:`softplus`, 1/(1 + e^{−x/ε}), overflow-safe (dimensionless, 0 … 1)."""
    m = _math_for(x) if math_ is None else math_
    eps = float(smoothing_m)
    return m.exp(m.max(-x, 0.0) * (-1.0 / eps)) / (1.0 + m.exp(m.abs(x) * (-1.0 / eps)))


@dataclass(frozen=True)
class MountStops:
    """The rebound and bump stops of one HSLDS mount (elastic, optionally damped, smooth).

    Positions are compressions u of the mount from its installed state (m), as everywhere in
    this module; the stops act outside [``rebound_deflection_m``, ``bump_deflection_m``].

    Attributes
    ----------
    bump_deflection_m : float
        u_b (m): where the bump (compression) stop's rubber pad is reached.
    rebound_stiffness_n_per_m, bump_stiffness_n_per_m : float
        Contact stiffness of each stop (N/m), > 0.
    rebound_deflection_m : float
        u_r (m), ≤ 0: where the rebound stop is reached; 0 (default) is the installed state,
        where the preload bolt takes the stack's force back (the preloaded stack would unload).
        A negative value is free play of the bolt.
    rebound_damping_n_s_per_m, bump_damping_n_s_per_m : float
        Viscous damping of each stop while in contact (N s/m), default 0 (elastic stops).
    smoothing_m : float
        ε (m) of the contact ramp :func:`softplus`, default :data:`STOP_SMOOTHING_M`.
    """

    bump_deflection_m: float
    rebound_stiffness_n_per_m: float
    bump_stiffness_n_per_m: float
    rebound_deflection_m: float = 0.0
    rebound_damping_n_s_per_m: float = 0.0
    bump_damping_n_s_per_m: float = 0.0
    smoothing_m: float = STOP_SMOOTHING_M

    def __post_init__(self):
        for name in ("rebound_stiffness_n_per_m", "bump_stiffness_n_per_m", "smoothing_m"):
            positive(name, getattr(self, name), "m" if name == "smoothing_m" else "N/m")
        for name in ("rebound_damping_n_s_per_m", "bump_damping_n_s_per_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise InputError(f"{name} must be a finite number >= 0 N s/m, got {value!r}")
        u_r, u_b = float(self.rebound_deflection_m), float(self.bump_deflection_m)
        if not (math.isfinite(u_r) and u_r <= 0.0):
            raise InputError(f"rebound_deflection_m must be <= 0 m (at or below the installed "
                             f"state), got {self.rebound_deflection_m!r}")
        if not (math.isfinite(u_b) and u_b > u_r):
            raise InputError(f"bump_deflection_m must lie above the rebound stop "
                             f"({u_r:.6g} m), got {self.bump_deflection_m!r}")

    @property
    def damped(self) -> bool:
        """True when either stop has a damping."""
        return self.rebound_damping_n_s_per_m > 0.0 or self.bump_damping_n_s_per_m > 0.0

    def elastic_force(self, u, math_=None):
        """Stop force (N) at compression ``u`` (m): k_b s(u − u_b) − k_r s(u_r − u)."""
        m = _math_for(u) if math_ is None else math_
        eps = self.smoothing_m
        return (self.bump_stiffness_n_per_m * softplus(u - self.bump_deflection_m, eps, m)
                - self.rebound_stiffness_n_per_m
                * softplus(self.rebound_deflection_m - u, eps, m))

    def damping_force(self, u, velocity, math_=None):
        """Stop damping force (N) at compression ``u`` (m) and rate ``velocity`` (m/s).

        c_b σ(u − u_b) u̇ + c_r σ(u_r − u) u̇, σ the :func:`logistic` (contact share, C^∞)."""
        m = _math_for(u) if math_ is None else math_
        eps = self.smoothing_m
        return velocity * (self.bump_damping_n_s_per_m
                           * logistic(u - self.bump_deflection_m, eps, m)
                           + self.rebound_damping_n_s_per_m
                           * logistic(self.rebound_deflection_m - u, eps, m))

    def tangent_stiffness(self, u):
        """d(elastic_force)/du (N/m) at ``u`` (m), numpy."""
        eps = self.smoothing_m
        return (self.bump_stiffness_n_per_m * logistic(u - self.bump_deflection_m, eps)
                + self.rebound_stiffness_n_per_m * logistic(self.rebound_deflection_m - u, eps))

    def in_contact(self, u):
        """True where ``u`` (m) lies beyond either stop's clearance."""
        u = np.asarray(u, dtype=float)
        return (u < self.rebound_deflection_m) | (u > self.bump_deflection_m)

    def to_json(self) -> dict:
        """The stop parameters (SI)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: dict) -> "MountStops":
        """Inverse of :meth:`to_json`."""
        return cls(**{f.name: float(data[f.name]) for f in dataclasses.fields(cls)
                      if f.name in data})


@dataclass
class MountCurve:
    """One mount's force and tangent over its whole travel (SI), from :meth:`HSLDSIsolator.curve`.

    Attributes
    ----------
    deflection_m : ndarray
        Compression u of the mount from its installed state (m).
    force_n, tangent_stiffness_n_per_m : ndarray
        The mount's whole force F(u) (rubber, stack and stops, N) and dF/du (N/m).
    stop_force_n : ndarray
        The stops' share of ``force_n`` (N).
    static_load_n, static_deflection_m : float
        The load W (N) and the equilibrium u_eq under it (m).
    stops : MountStops or None
    travel_m : float
        The stack construction's own limit of compression (m).
    """

    deflection_m: np.ndarray
    force_n: np.ndarray
    tangent_stiffness_n_per_m: np.ndarray
    stop_force_n: np.ndarray
    static_load_n: float
    static_deflection_m: float
    stops: MountStops | None
    travel_m: float

    def stops_json(self) -> dict | None:
        """``{"rebound": {...}, "bump": {...}, "smoothing_m"}``: each stop's position u (m),
        its clearance from equilibrium (m), contact stiffness (N/m) and damping (N s/m)."""
        st = self.stops
        if st is None:
            return None
        u_eq = self.static_deflection_m
        return {
            "rebound": {"deflection_m": st.rebound_deflection_m,
                        "clearance_m": u_eq - st.rebound_deflection_m,
                        "stiffness_n_per_m": st.rebound_stiffness_n_per_m,
                        "damping_n_s_per_m": st.rebound_damping_n_s_per_m},
            "bump": {"deflection_m": st.bump_deflection_m,
                     "clearance_m": st.bump_deflection_m - u_eq,
                     "stiffness_n_per_m": st.bump_stiffness_n_per_m,
                     "damping_n_s_per_m": st.bump_damping_n_s_per_m},
            "smoothing_m": st.smoothing_m,
        }

    def to_json(self) -> dict:
        """The ``rail-mbs isolator curve --json`` document."""
        return {"deflection_m": self.deflection_m.tolist(), "force_n": self.force_n.tolist(),
                "tangent_stiffness_n_per_m": self.tangent_stiffness_n_per_m.tolist(),
                "stop_force_n": self.stop_force_n.tolist(),
                "static_load_n": self.static_load_n,
                "static_deflection_m": self.static_deflection_m,
                "tangent_stiffness_at_equilibrium_n_per_m": float(
                    np.interp(self.static_deflection_m, self.deflection_m,
                              self.tangent_stiffness_n_per_m)),
                "stops": self.stops_json(), "construction_travel_m": self.travel_m}

    def plot(self):
        """Force and tangent stiffness over the travel, stops marked (a matplotlib Figure)."""

        fig, axes = new_figure(1, 2, width=12.0, height=4.4)
        ax_force, ax_stiff = axes.flat
        u_mm = 1e3 * self.deflection_m
        ax_force.plot(u_mm, self.force_n / 1e3, label="mount force (rubber + stack + stops)")
        ax_force.plot(u_mm, (self.force_n - self.stop_force_n) / 1e3, "--", lw=0.9,
                      label="rubber + stack alone")
        ax_force.axhline(self.static_load_n / 1e3, color="0.5", lw=0.8, ls=":",
                         label=f"static load {self.static_load_n / 1e3:.4g} kN")
        ax_stiff.semilogy(u_mm, self.tangent_stiffness_n_per_m / 1e3, label="tangent stiffness")
        for ax in (ax_force, ax_stiff):
            ax.axvline(1e3 * self.static_deflection_m, color="k", lw=0.8,
                       label=f"equilibrium u_eq = {1e3 * self.static_deflection_m:.4g} mm")
            if self.stops is not None:
                ax.axvline(1e3 * self.stops.rebound_deflection_m, color="tab:red", ls="--", lw=0.8,
                           label="rebound stop")
                ax.axvline(1e3 * self.stops.bump_deflection_m, color="tab:purple", ls="--", lw=0.8,
                           label="bump stop")
            ax.set_xlabel("compression from the installed state u (mm)")
        ax_force.set_ylabel("force (kN)")
        span = np.percentile(self.force_n - self.stop_force_n, [0, 100]) / 1e3
        ax_force.set_ylim(min(span[0], 0.0) - 0.5 * (span[1] - span[0]),
                          span[1] + 0.5 * (span[1] - span[0]))
        ax_force.set_title("HSLDS mount over its whole travel")
        ax_stiff.set_ylabel("tangent stiffness (kN/m)")
        ax_stiff.set_title("stops stiffen the mount at both ends")
        ax_force.legend(fontsize=7)
        ax_stiff.legend(fontsize=7)
        fig.tight_layout()
        return fig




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
    stops : MountStops, optional
        Rebound and bump stops: with them :meth:`force_law` holds over the whole travel;
        without (default) it is the loaded branch only. The bump stop must lie within the
        construction's travel (``travel_m``).

    Notes
    -----
    See the module docstring for the sign conventions. All methods taking ``u`` accept scalars
    or numpy arrays (m).
    """

    def __init__(self, rubber_stiffness_n_per_m, stack: DiscStack, preload_deflection_m,
                 max_disc_deflection_m=None, stops: MountStops | None = None):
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
        if stops is not None:
            if not isinstance(stops, MountStops):
                raise InputError(f"stops must be MountStops, got {type(stops).__name__}")
            if stops.bump_deflection_m > self.travel_m:
                raise InputError(
                    f"the bump stop at u = {stops.bump_deflection_m * 1e3:.4g} mm lies beyond the "
                    f"stack's own travel {self.travel_m * 1e3:.4g} mm (every disc at "
                    f"{x_max * 1e3:.4g} mm from free): the construction would go solid first")
            if stops.rebound_deflection_m < -x_pre:
                raise InputError(
                    f"the rebound stop at u = {stops.rebound_deflection_m * 1e3:.4g} mm lies below "
                    f"the stack's free length (preload {x_pre * 1e3:.4g} mm)")
        self.stops = stops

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
                             disc_deflection_at_equilibrium_m, max_disc_deflection_m=None,
                             stops: MountStops | None = None):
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
        max_disc_deflection_m, stops : optional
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
        return cls(k_z, stack, x_pre, max_disc_deflection_m=max_disc_deflection_m, stops=stops)

    def with_stops(self, stops: MountStops | None) -> "HSLDSIsolator":
        """The same mount with other stops (None: the loaded-branch law alone)."""
        return HSLDSIsolator(self.rubber_stiffness_n_per_m, self.stack, self.preload_deflection_m,
                             max_disc_deflection_m=self.max_disc_deflection_m, stops=stops)

    # -- the force law ------------------------------------------------------------------------
    @property
    def force_law_coefficients(self) -> tuple[float, float, float, float]:
        """(a0, a1, a2, a3) of F(u) = a0 + a1 u + a2 u² + a3 u³ (N, N/m, N/m², N/m³)."""
        return self._coefficients

    def loaded_force(self, u):
        """Rubber and stack force k_z u + n_p F_d((X_pre + u)/n_s) (N), the law between the
        stops, as ``a0 + u*(a1 + u*(a2 + u*a3))`` (floats, arrays or symbolic values)."""
        a0, a1, a2, a3 = self._coefficients
        return a0 + u * (a1 + u * (a2 + u * a3))

    def force_law(self, u):
        """Total elastic supporting force F(u) (N) at compression ``u`` (m) from the installed
        state: rubber, stack and (with :attr:`stops`) both stops.

        ``u`` may be a float, a numpy array or an ``exudyn.symbolic.Real`` (then the result is
        a symbolic expression that Exudyn compiles into a user function); the same arithmetic
        runs in each. With stops it holds over the whole travel; without, on the loaded
        branch 0 ≤ u ≤ ``travel_m``.
        """
        force = self.loaded_force(u)
        if self.stops is not None:
            force = force + self.stops.elastic_force(u)
        return force

    def stop_damping_force(self, u, velocity):
        """Damping force of the stops (N) at ``u`` (m), ``velocity`` du/dt (m/s); 0 without
        stop damping. Same arithmetic for numbers, arrays and symbolic values."""
        if self.stops is None or not self.stops.damped:
            return 0.0 * velocity
        return self.stops.damping_force(u, velocity)

    def stop_force(self, u, velocity=0.0):
        """Force of the stops alone (N, elastic + damping) at ``u`` (m), numpy."""
        u = np.asarray(u, dtype=float)
        if self.stops is None:
            return np.zeros_like(u)
        return self.stops.elastic_force(u) + self.stops.damping_force(
            u, np.asarray(velocity, dtype=float))

    def force(self, u):
        """Total supporting force (N) at compression ``u`` (m); same law as :meth:`force_law`."""
        return self.force_law(np.asarray(u, dtype=float) if not np.isscalar(u) else float(u))

    def tangent_stiffness(self, u):
        """dF/du (N/m) at compression ``u`` (m), stops included."""
        _, a1, a2, a3 = self._coefficients
        u = np.asarray(u, dtype=float) if not np.isscalar(u) else float(u)
        k = a1 + u * (2.0 * a2 + u * 3.0 * a3)
        if self.stops is not None:
            k = k + self.stops.tangent_stiffness(u)
        return k

    @property
    def lower_limit_m(self) -> float:
        """Lower end of the range the mount works in (m): the rebound stop, else 0."""
        return self.stops.rebound_deflection_m if self.stops is not None else 0.0

    @property
    def upper_limit_m(self) -> float:
        """Upper end (m): the bump stop, else the construction's travel ``travel_m``."""
        return self.stops.bump_deflection_m if self.stops is not None else self.travel_m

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
        """Largest compression u (m) the construction allows: every disc at
        ``max_disc_deflection_m`` (its mirrored cone by default)."""
        return self.stack.series * self.max_disc_deflection_m - self.preload_deflection_m

    def curve(self, load_n, beyond_m: float = 0.010, points: int = 1201) -> MountCurve:
        """Force and tangent over the travel, from ``beyond_m`` (m) past the rebound stop to
        ``beyond_m`` past the bump stop (without stops: the loaded branch 0 … ``travel_m``).

        Parameters
        ----------
        load_n : float
            Static load W on the mount (N), for the equilibrium u_eq.
        beyond_m : float
            How far past each stop the curve runs (m), default 10 mm.
        points : int
            Samples, uniform in u.
        """
        u_eq = self.static_equilibrium(load_n)
        if self.stops is None:
            lo, hi = 0.0, self.travel_m
        else:
            lo, hi = self.lower_limit_m - float(beyond_m), self.upper_limit_m + float(beyond_m)
        u = np.linspace(lo, hi, int(points))
        return MountCurve(deflection_m=u, force_n=np.asarray(self.force(u)),
                          tangent_stiffness_n_per_m=np.asarray(self.tangent_stiffness(u)),
                          stop_force_n=self.stop_force(u), static_load_n=float(load_n),
                          static_deflection_m=float(u_eq), stops=self.stops,
                          travel_m=self.travel_m)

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
        """Every compression u (m) between the stops (without stops: in [0, ``travel_m``]) with
        F(u) = ``load_n`` (N).

        Returns
        -------
        numpy.ndarray
            Sorted roots; more than one means the mount can jump between equilibria.
        """
        load = float(load_n)
        lo, hi = self.lower_limit_m, self.upper_limit_m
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
                candidate = scipy_optimize().brentq(lambda u: float(self.force_law(u)) - load, left, right,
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
        if load < float(self.force_law(self.lower_limit_m)):
            raise IsolatorDesignError(
                f"load {load:.6g} N is below the isolator's preload {self.preload_force_n:.6g} N: "
                "it stays on its preload stop")
        hi = self.upper_limit_m
        raise IsolatorDesignError(
            f"load {load:.6g} N exceeds what the isolator carries within its travel "
            f"({hi * 1e3:.4g} mm{', the bump stop' if self.stops is not None else ''}, "
            f"{float(self.force_law(hi)):.6g} N)")

    def linearised_stiffness(self, load_n) -> float:
        """Tangent stiffness (N/m) at the static equilibrium under ``load_n`` (N): the spring
        constant of the linear model."""
        return float(self.tangent_stiffness(self.static_equilibrium(load_n)))

    def check_stability(self, load_n, working_range_m) -> float:
        """Refuse snap-through under ``load_n`` (N) over ±``working_range_m`` (m).

        Rules, in this order: (1) one equilibrium only in the travel; (2) total tangent
        stiffness positive over u_eq ± working range; (3) the working range stays between the
        stops (without stops: on the loaded branch u ≥ 0 and within the travel).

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
        if u_lo < self.lower_limit_m:
            raise IsolatorDesignError(
                f"the working range ±{amplitude * 1e3:.3g} mm about u_eq = {u_eq * 1e3:.4g} mm "
                "reaches below the installed state: the stack would return to its preload stop "
                "and the rubber go into tension")
        if u_hi > self.upper_limit_m:
            where = "the bump stop at" if self.stops is not None else "the travel"
            raise IsolatorDesignError(
                f"the working range ±{amplitude * 1e3:.3g} mm about u_eq = {u_eq * 1e3:.4g} mm "
                f"exceeds {where} {self.upper_limit_m * 1e3:.4g} mm")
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
            Clip to the range between the stops (without stops the loaded branch
            [0, ``travel_m``]) (default True).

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
            u_lo, u_hi = max(u_lo, self.lower_limit_m), min(u_hi, self.upper_limit_m)
        if self.stops is not None:   # the stops' smooth onsets leave the band a little earlier
            u_lo, u_hi = (self._band_edge(u_eq, end, bounds) for end in (u_lo, u_hi))
        return (u_lo, u_hi)

    def _band_edge(self, u_eq: float, end: float, bounds) -> float:
        """``end`` if the full tangent is inside ``bounds`` there, else where it leaves them
        between u_eq and ``end`` (the stops' contribution rises monotonically towards them)."""
        if not math.isfinite(end):
            return end
        k_end = float(self.tangent_stiffness(end))
        if bounds[0] <= k_end <= bounds[1]:
            return end
        bound = bounds[1] if k_end > bounds[1] else bounds[0]
        return scipy_optimize().brentq(lambda u: float(self.tangent_stiffness(u)) - bound, u_eq, end,
                      xtol=1e-12, maxiter=200)

    def working_amplitude(self, load_n, tolerance=0.2, reference_stiffness_n_per_m=None) -> float:
        """Symmetric amplitude (m) of :meth:`working_range`: min(u_eq − u_lo, u_hi − u_eq)."""
        u_eq = self.static_equilibrium(load_n)
        u_lo, u_hi = self.working_range(load_n, tolerance, reference_stiffness_n_per_m)
        return min(u_eq - u_lo, u_hi - u_eq)

    def __repr__(self) -> str:
        return (f"HSLDSIsolator(rubber_stiffness_n_per_m={self.rubber_stiffness_n_per_m!r}, "
                f"stack={self.stack!r}, preload_deflection_m={self.preload_deflection_m!r}, "
                f"stops={self.stops!r})")
