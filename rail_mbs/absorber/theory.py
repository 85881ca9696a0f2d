"""Two-degree-of-freedom dynamic vibration absorber (DVA) theory (docs/theory.md §5).

A main system (one car-body mode: mass or pitch inertia M, natural angular frequency ω_main,
undamped) carries an absorber (mass or inertia ``μ M`` on a spring and a damper). With

* ``μ``  mass (or inertia) ratio,
* ``β = ω_absorber/ω_main`` frequency ratio (ω_absorber of the absorber on a fixed base),
* ``λ = ω/ω_main`` forcing frequency ratio,
* ``ζ = c/(2 m_a ω_main)`` absorber damping ratio **referred to the main frequency** (bounce;
  for pitch ``ζ = c_θ/(2 J_a ω_main)``, which for two supports of damping c at ±l_e is the
  paper's ``c l_e²/(J_a ω_main)``),

the squared acceleration amplification of the main mass under harmonic excitation is
(docs/theory.md §5; Den Hartog's displacement amplification times λ⁴, i.e. the accelerance
``|ẍ_main| / (F/M)``, which tends to 1 at high frequency)::

    |A/θ_st|² = λ⁴ [(β²−λ²)² + (2ζλ)²]
                / ([(1−λ²)(β²−λ²) − μβ²λ²]² + (2ζλ)² (1 − λ² − μλ²)²)

Results derived here (x = λ²; checked numerically in tests/test_absorber.py):

* fixed points P, Q (all ζ curves cross): roots of
  ``(2+μ) x² − 2 (1 + β²(1+μ)) x + 2β² = 0``; height ``|A/θ_st| = x/|1 − (1+μ)x|``;
* equal heights ⇔ ``β_opt = 1/√(1+μ)``; then ``x_{P,Q} = (2 ∓ √(2μ/(1+μ)))/(2+μ)`` and both
  heights are ``√(2/(μ(1+μ)))``;
* the damping that makes the curve horizontal at P or Q (Den Hartog's construction) is
  ``ζ² = 3 (x − β²)²/(4x)``; the mean of the two is
  ``ζ_DH² = 3μ / (4 (1+μ)(2+μ))`` (in terms of the absorber's own damping ratio
  ``ζ/β``: ``3μ/(8(1 + μ/2))``).

The optimal damping is computed numerically as the minimax of the peak at β_opt
(:func:`optimal_damping_ratio`) and compared with ζ_DH (:func:`optimal_damping_ratio_closed_form`):
for μ = 0.1 they agree to 0.06 % (0.18008 vs 0.18019). The minimax peak, 4.3233, is 1.4 %
above the fixed-point height 4.2640: one damping value cannot make P and Q both maxima
(ζ_P = 0.1598 makes P a maximum, ζ_Q = 0.1985 makes Q one).

Random excitation ("beyond", :func:`h2_optimum`): for a base-excited main system under white
base velocity, the variance of the main mass's absolute acceleration is, in closed form
(the fourth-order spectral integral I₄; unit intensity, ω_main = 1)::

    σ² = [1 − 2β² + (1+μ)β⁴ + 4ζ²] / (4 μ ζ)

minimised by ``β = 1/√(1+μ)`` (the same frequency tuning as the harmonic optimum) and
``ζ = ½ √(μ/(1+μ))`` (absorber's own ratio ζ/β = √μ/2), with ``σ²_min = 1/√(μ(1+μ))``.

References
----------
.. [1] J. P. Den Hartog, *Mechanical Vibrations*, 4th ed., McGraw-Hill, 1956, §3.3
   (fixed points, equal-height tuning, optimal damping).
.. [2] J. E. Brock, "A note on the damped vibration absorber", J. Appl. Mech. 13 (1946) A284.
.. [3] G. B. Warburton, "Optimum absorber parameters for various combinations of response
   and excitation parameters", Earthq. Eng. Struct. Dyn. 10 (1982) 381–401 (H2 optima).
.. [4] T. Asami, O. Nishihara and A. M. Baz, "Analytical solutions to H∞ and H2
   optimization of dynamic vibration absorbers attached to damped linear systems",
   J. Vib. Acoust. 124 (2002) 284–295.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg

from ..checks import positive as _positive
from ..errors import InputError
from ..lazy import scipy_optimize

__all__ = [
    "amplification_squared",
    "amplification",
    "fixed_points",
    "optimal_frequency_ratio",
    "fixed_point_damping_ratios",
    "optimal_damping_ratio_closed_form",
    "optimal_damping_ratio",
    "fixed_point_height",
    "peak_amplification",
    "AbsorberTuning",
    "tune",
    "H2_RESPONSES",
    "H2Tuning",
    "h2_variance",
    "h2_optimum",
    "h2_optimum_closed_form",
    "AbsorberSuspension",
    "absorber_suspension",
    "support_half_span_for_pitch",
]


# ------------------------------------------------------------------------------------------
# Harmonic (H∞) theory
# ------------------------------------------------------------------------------------------



def amplification_squared(lam, mass_ratio, frequency_ratio, damping_ratio):
    """Squared acceleration amplification ``|A/θ_st|²`` of the main mass (docs/theory.md §5).

    Parameters
    ----------
    lam : array_like
        Forcing frequency ratio λ = ω/ω_main (≥ 0).
    mass_ratio : array_like
        μ = m_absorber/m_main (or J_absorber/J_main), > 0.
    frequency_ratio : array_like
        β = ω_absorber/ω_main.
    damping_ratio : array_like
        ζ = c/(2 m_a ω_main) ≥ 0; ``numpy.inf`` gives the limit of a rigidly attached
        absorber, ``λ⁴/(1 − (1+μ)λ²)²``. Arguments broadcast.

    Returns
    -------
    ndarray or float
        Dimensionless; ``inf`` at an undamped resonance.
    """
    x = np.asarray(lam, dtype=float) ** 2
    mu = np.asarray(mass_ratio, dtype=float)
    b2 = np.asarray(frequency_ratio, dtype=float) ** 2
    z = np.asarray(damping_ratio, dtype=float)
    if np.any(z < 0):
        raise InputError(f"damping_ratio must be >= 0, got {damping_ratio!r}")
    rigid = np.isinf(z)
    zf = np.where(rigid, 0.0, z)
    with np.errstate(divide="ignore", invalid="ignore"):
        f_rigid = 1.0 - (1.0 + mu) * x
        num = x * x * ((b2 - x) ** 2 + 4.0 * zf * zf * x)
        den = ((1.0 - x) * (b2 - x) - mu * b2 * x) ** 2 + 4.0 * zf * zf * x * f_rigid**2
        finite = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.inf)
        limit = np.where(f_rigid != 0, x * x / np.where(f_rigid != 0, f_rigid, 1.0) ** 2,
                         np.inf)
        out = np.where(rigid, limit, finite)
    return out if out.ndim else float(out)


def amplification(lam, mass_ratio, frequency_ratio, damping_ratio):
    """Acceleration amplification ``|A/θ_st|`` (the square root of
    :func:`amplification_squared`; same arguments)."""
    return np.sqrt(amplification_squared(lam, mass_ratio, frequency_ratio, damping_ratio))


def fixed_points(mass_ratio, frequency_ratio):
    """Fixed points P and Q, where the curves of every damping ratio cross.

    Equating the ζ = 0 and ζ = ∞ curves gives, with x = λ²,
    ``(2+μ) x² − 2 (1 + β²(1+μ)) x + 2β² = 0``; the height there (any ζ) is
    ``|A/θ_st| = x/|1 − (1+μ)x|``.

    Parameters
    ----------
    mass_ratio : float
        μ > 0.
    frequency_ratio : float
        β > 0.

    Returns
    -------
    lam_p, lam_q : float
        Frequency ratios of P (lower) and Q (upper).
    heights : tuple of float
        ``(|A/θ_st|_P, |A/θ_st|_Q)`` — amplitudes, not squared.
    """
    mu = _positive("mass_ratio", mass_ratio)
    b2 = _positive("frequency_ratio", frequency_ratio) ** 2
    a, half_b, c = 2.0 + mu, -(1.0 + b2 * (1.0 + mu)), 2.0 * b2
    disc = half_b * half_b - a * c  # > 0 for μ > 0 (sum of squares argument)
    root = math.sqrt(disc)
    x_q = (-half_b + root) / a
    x_p = c / (a * x_q)  # product of the roots; avoids cancellation
    heights = tuple(x / abs(1.0 - (1.0 + mu) * x) for x in (x_p, x_q))
    return math.sqrt(x_p), math.sqrt(x_q), heights


def optimal_frequency_ratio(mass_ratio):
    """Equal-height tuning ``β_opt = 1/√(1+μ)`` (P and Q equally high; docs/theory.md §5).

    For Den Hartog's *displacement* amplification the equal-height tuning is 1/(1+μ); the λ⁴
    of the acceleration amplification moves it to 1/√(1+μ).
    """
    return 1.0 / math.sqrt(1.0 + _positive("mass_ratio", mass_ratio))


def fixed_point_height(mass_ratio):
    """Height ``√(2/(μ(1+μ)))`` of P and Q at β_opt: a lower bound of the peak for any ζ."""
    mu = _positive("mass_ratio", mass_ratio)
    return math.sqrt(2.0 / (mu * (1.0 + mu)))


def fixed_point_damping_ratios(mass_ratio):
    """Damping ratios that put a horizontal tangent at P, and at Q (β = β_opt).

    Closed form (derived in the module docstring): ``ζ² = 3 (x − β²)²/(4x)`` at
    ``x = λ_P²`` and ``x = λ_Q²``.

    Returns
    -------
    zeta_p, zeta_q : float
        ζ (referred to ω_main) for a maximum at P and at Q; ζ_P < ζ_opt < ζ_Q.
    """
    mu = _positive("mass_ratio", mass_ratio)
    b2 = 1.0 / (1.0 + mu)
    lam_p, lam_q, _ = fixed_points(mu, math.sqrt(b2))
    return tuple(math.sqrt(3.0 * (x - b2) ** 2 / (4.0 * x)) for x in (lam_p**2, lam_q**2))


def optimal_damping_ratio_closed_form(mass_ratio):
    """Den Hartog-style closed form ``ζ_DH = √(3μ/(4(1+μ)(2+μ)))`` (mean of ζ_P², ζ_Q²).

    Compare :func:`optimal_damping_ratio` (numerical minimax): they differ by 0.06 % at
    μ = 0.1 and 0.015 % at μ = 0.154.
    """
    mu = _positive("mass_ratio", mass_ratio)
    return math.sqrt(3.0 * mu / (4.0 * (1.0 + mu) * (2.0 + mu)))


def _local_peak(lo, hi, mu, beta, zeta, n=2001):
    """Largest |A/θ_st|² on [lo, hi]: grid search refined by a bounded scalar search."""
    lam = np.linspace(lo, hi, n)
    val = amplification_squared(lam, mu, beta, zeta)
    i = int(np.argmax(val))
    if not np.isfinite(val[i]):
        return float(lam[i]), math.inf
    a, b = lam[max(i - 1, 0)], lam[min(i + 1, n - 1)]
    res = scipy_optimize().minimize_scalar(
        lambda s: -amplification_squared(s, mu, beta, zeta), bounds=(a, b),
        method="bounded", options={"xatol": 1e-13 * max(1.0, b)})
    if -res.fun >= val[i]:
        return float(res.x), float(-res.fun)
    return float(lam[i]), float(val[i])


def _peaks_left_right(mu, beta, zeta):
    lam_p, lam_q, _ = fixed_points(mu, beta)
    mid = 0.5 * (lam_p + lam_q)
    width = lam_q - lam_p
    hi = max(3.0, 3.0 * lam_q)
    # coarse over the whole range plus a fine grid around P and Q
    left = max(_local_peak(0.0, mid, mu, beta, zeta),
               _local_peak(max(0.0, lam_p - 2.0 * width), mid, mu, beta, zeta),
               key=lambda t: t[1])
    right = max(_local_peak(mid, hi, mu, beta, zeta),
                _local_peak(mid, lam_q + 2.0 * width, mu, beta, zeta),
                key=lambda t: t[1])
    return left, right


def peak_amplification(mass_ratio, frequency_ratio, damping_ratio):
    """Peak over λ of the acceleration amplification ``|A/θ_st|`` (amplitude, not squared).

    Parameters
    ----------
    mass_ratio, frequency_ratio, damping_ratio : float
        μ, β, ζ as in :func:`amplification_squared`.

    Returns
    -------
    float
        ``max_λ |A/θ_st|``; ``inf`` for ζ = 0 or ζ = ∞ (undamped resonance).
    """
    mu = _positive("mass_ratio", mass_ratio)
    beta = _positive("frequency_ratio", frequency_ratio)
    zeta = float(damping_ratio)
    if not zeta > 0:
        if zeta == 0:
            return math.inf
        raise InputError(f"damping_ratio must be >= 0, got {damping_ratio!r}")
    if math.isinf(zeta):
        return math.inf
    (_, left), (_, right) = _peaks_left_right(mu, beta, zeta)
    return math.sqrt(max(left, right))


@functools.lru_cache(maxsize=256)
def _optimal_damping(mu):
    beta = 1.0 / math.sqrt(1.0 + mu)
    zeta_p, zeta_q = fixed_point_damping_ratios(mu)

    def unbalance(zeta):
        (_, left), (_, right) = _peaks_left_right(mu, beta, zeta)
        return math.sqrt(left) - math.sqrt(right)

    # at ζ_P the peak near P is P itself and the one near Q is higher: unbalance < 0;
    # at ζ_Q the reverse. The minimax is where the two peaks are equal.
    lo, hi = zeta_p, zeta_q
    if unbalance(lo) < 0 < unbalance(hi):
        zeta = scipy_optimize().brentq(unbalance, lo, hi, xtol=1e-14, rtol=1e-13)
    else:  # not expected; fall back to a direct minimax
        res = scipy_optimize().minimize_scalar(
            lambda z: peak_amplification(mu, beta, z), bounds=(0.5 * lo, 1.5 * hi),
            method="bounded", options={"xatol": 1e-12})
        zeta = float(res.x)
    return zeta, peak_amplification(mu, beta, zeta)


def optimal_damping_ratio(mass_ratio):
    """Optimal absorber damping ζ_opt at β_opt: the minimax of the peak amplification.

    Computed numerically: ζ is found (Brent) where the two resonance peaks, near P and
    near Q, are equally high; that minimises the larger of the two. The bracket is
    [ζ_P, ζ_Q] of :func:`fixed_point_damping_ratios`.

    Parameters
    ----------
    mass_ratio : float
        μ > 0.

    Returns
    -------
    float
        ζ_opt = c/(2 m_a ω_main). Close to :func:`optimal_damping_ratio_closed_form`
        (0.18008 vs 0.18019 for μ = 0.1).
    """
    return _optimal_damping(_positive("mass_ratio", mass_ratio))[0]


@dataclass(frozen=True)
class AbsorberTuning:
    """An absorber tuning (dimensionless).

    Attributes
    ----------
    mass_ratio : float
        μ.
    frequency_ratio : float
        β = ω_absorber/ω_main.
    zeta_main : float
        ζ_main = c/(2 m_a ω_main), the damping ratio referred to the main system's frequency
        (docs/theory.md §5); not the absorber's own, ζ_own = c/(2 m_a ω_a) = ζ_main/β.
    peak_amplification : float
        Peak over λ of ``|A/θ_st|`` (amplitude, not squared) with this tuning.
    """

    mass_ratio: float
    frequency_ratio: float
    zeta_main: float
    peak_amplification: float

    def to_json(self) -> dict:
        """JSON-ready dict with exactly the keys ``mass_ratio, frequency_ratio,
        damping_ratio, peak_amplification`` (the ``absorber tune --json`` contract)."""
        return {"mass_ratio": float(self.mass_ratio),
                "frequency_ratio": float(self.frequency_ratio),
                "damping_ratio": float(self.zeta_main),
                "peak_amplification": float(self.peak_amplification)}


def tune(mass_ratio) -> AbsorberTuning:
    """Optimal harmonic (H∞-type) tuning for a mass ratio: β_opt = 1/√(1+μ) (equal P and
    Q) and the numerical minimax damping at β_opt.

    Parameters
    ----------
    mass_ratio : float
        μ > 0 (m_e/m_b for bounce, J_e/J_b for pitch).

    Returns
    -------
    AbsorberTuning
        ``peak_amplification`` is the peak of |A/θ_st| (not squared) at the optimum,
        slightly above :func:`fixed_point_height`.

    Examples
    --------
    >>> t = tune(0.1)
    >>> round(t.frequency_ratio, 6), round(t.zeta_main, 4)
    (0.953463, 0.1801)
    """
    mu = _positive("mass_ratio", mass_ratio)
    zeta, peak = _optimal_damping(mu)
    return AbsorberTuning(mass_ratio=mu, frequency_ratio=optimal_frequency_ratio(mu),
                          zeta_main=zeta, peak_amplification=peak)


# ------------------------------------------------------------------------------------------
# Random excitation (H2), base-excited main system
# ------------------------------------------------------------------------------------------

#: Responses :func:`h2_variance` knows, with the white-noise input each assumes.
H2_RESPONSES = {
    "absolute_acceleration": "absolute acceleration of the main mass; white base velocity",
    "relative_displacement": "main-mass displacement relative to the base; white base "
                             "acceleration",
}


def _check_response(response):
    if response not in H2_RESPONSES:
        raise InputError(f"unknown response {response!r}; expected one of "
                         f"{', '.join(repr(r) for r in H2_RESPONSES)}")


def _h2_state_space(mu, beta, zeta, response):
    """Non-dimensional model: M = 1, ω_main = 1, absorber mass μ, k_a = μβ², c_a = 2ζμ.

    States q = [x1 − y, x2 − y, ẋ1 or ż1, ẋ2 or ż2] as needed by the input.
    """
    k_a, c_a = mu * beta * beta, 2.0 * zeta * mu
    # forces on main (1) and absorber (2) from relative coordinates r1, r2 and velocities
    stiff = np.array([[-(1.0 + k_a), k_a], [k_a / mu, -k_a / mu]])
    damp = np.array([[-c_a, c_a], [c_a / mu, -c_a / mu]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [stiff, damp]])
    if response == "absolute_acceleration":
        # velocities are absolute (ẋ_i); ṙ_i = ẋ_i − v_base; the base velocity is the input
        b = np.array([-1.0, -1.0, 0.0, 0.0])
        c = a[2].copy()  # ẍ1
    else:
        _check_response(response)
        # velocities are relative (ṙ_i); the base acceleration enters as an inertia load
        b = np.array([0.0, 0.0, -1.0, -1.0])
        c = np.array([1.0, 0.0, 0.0, 0.0])
    return a, b, c


def h2_variance(mass_ratio, frequency_ratio, damping_ratio,
                response="absolute_acceleration"):
    """Stationary variance of the main system's response to white noise (non-dimensional).

    The main system (M = 1, ω_main = 1, undamped) is **base-excited**; the absorber
    (μ, β, ζ as in docs/theory.md §5) sits on the main mass. Input: white noise of unit intensity
    (E[w(t) w(t')] = δ(t − t')), the base velocity for ``"absolute_acceleration"`` (track
    irregularity is roughly white in velocity in the car-body range) or the base
    acceleration for ``"relative_displacement"``. Computed from the Lyapunov equation
    ``A P + P Aᵀ + B Bᵀ = 0``, σ² = C P Cᵀ. For ``"absolute_acceleration"`` this equals
    the closed form ``[1 − 2β² + (1+μ)β⁴ + 4ζ²]/(4μζ)`` (module docstring).

    Returns
    -------
    float
        σ² in units of ω_main-normalised response; ``inf`` if ζ ≤ 0 or the system is
        unstable.
    """
    mu = _positive("mass_ratio", mass_ratio)
    beta = _positive("frequency_ratio", frequency_ratio)
    zeta = float(damping_ratio)
    if not (zeta > 0 and math.isfinite(zeta)):
        return math.inf
    a, b, c = _h2_state_space(mu, beta, zeta, response)
    if np.max(np.linalg.eigvals(a).real) >= 0:
        return math.inf
    p = scipy.linalg.solve_continuous_lyapunov(a, -np.outer(b, b))
    return float(c @ p @ c)


@dataclass(frozen=True)
class H2Tuning:
    """Tuning that minimises a response variance under white-noise excitation.

    Attributes
    ----------
    mass_ratio, frequency_ratio, damping_ratio : float
        μ, β, ζ (ζ referred to ω_main, as docs/theory.md §5).
    response : str
        Which variance is minimised (a key of :data:`H2_RESPONSES`).
    variance : float
        The minimised non-dimensional variance (see :func:`h2_variance`).
    """

    mass_ratio: float
    frequency_ratio: float
    damping_ratio: float
    response: str
    variance: float

    def to_json(self) -> dict:
        """JSON-ready dict of the fields."""
        return asdict(self)


@functools.lru_cache(maxsize=256)
def _h2_optimum(mu, response):
    start = tune(mu)

    def objective(v):
        return math.log(h2_variance(mu, math.exp(v[0]), math.exp(v[1]), response))

    res = scipy_optimize().minimize(
        objective, x0=[math.log(start.frequency_ratio), math.log(start.zeta_main)],
        method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 4000})
    beta, zeta = (math.exp(v) for v in res.x)
    return beta, zeta, h2_variance(mu, beta, zeta, response)


def h2_optimum(mass_ratio, response="absolute_acceleration") -> H2Tuning:
    """H2 (random-excitation) optimum of a base-excited main system ("beyond the paper").

    Minimises :func:`h2_variance` over β and ζ numerically (Nelder–Mead on log β, log ζ,
    started from the harmonic optimum). The default minimises the **variance of the main
    mass's absolute acceleration under white base velocity** — the ride-comfort measure for a
    car body on a track whose irregularity is roughly white in velocity; its optimum is
    ``β = 1/√(1+μ)``, ``ζ = ½√(μ/(1+μ))`` in closed form. The alternative
    ``"relative_displacement"`` (white base acceleration) has Warburton's closed form.
    Both closed forms (:func:`h2_optimum_closed_form`) check the numerics in the tests.

    Parameters
    ----------
    mass_ratio : float
        μ > 0.
    response : str, optional
        A key of :data:`H2_RESPONSES`.

    Returns
    -------
    H2Tuning
    """
    mu = _positive("mass_ratio", mass_ratio)
    _check_response(response)
    beta, zeta, var = _h2_optimum(mu, response)
    return H2Tuning(mass_ratio=mu, frequency_ratio=beta, damping_ratio=zeta,
                    response=response, variance=var)


def h2_optimum_closed_form(mass_ratio, response="absolute_acceleration"):
    """Closed-form H2 optimum (β, ζ) of the base-excited main system.

    * ``"absolute_acceleration"`` (white base velocity): ``β = 1/√(1+μ)``,
      ``ζ = ½√(μ/(1+μ))`` — derived here from ``σ² = [1 − 2β² + (1+μ)β⁴ + 4ζ²]/(4μζ)``
      (∂/∂β² = 0 gives β, then ∂/∂ζ = 0 gives ζ); minimum ``σ² = 1/√(μ(1+μ))``.
    * ``"relative_displacement"`` (white base acceleration), Warburton (1982):
      ``β = √(1 − μ/2)/(1+μ)`` and, for the absorber's own damping ratio,
      ``ζ_a = c/(2 m_a ω_a) = √(μ(1 − μ/4)/(4(1+μ)(1 − μ/2)))`` (μ < 2).

    ζ is returned referred to ω_main (docs/theory.md §5's definition), i.e. β ζ_a.

    Returns
    -------
    frequency_ratio, damping_ratio : float

    References
    ----------
    Warburton (1982), table 1 (undamped main system).
    """
    mu = _positive("mass_ratio", mass_ratio)
    _check_response(response)
    if response == "absolute_acceleration":
        return 1.0 / math.sqrt(1.0 + mu), 0.5 * math.sqrt(mu / (1.0 + mu))
    if mu >= 2.0:
        raise InputError(f"the closed form needs mass_ratio < 2, got {mass_ratio!r}")
    beta = math.sqrt(1.0 - mu / 2.0) / (1.0 + mu)
    zeta_own = math.sqrt(mu * (1.0 - mu / 4.0) / (4.0 * (1.0 + mu) * (1.0 - mu / 2.0)))
    return beta, beta * zeta_own


# ------------------------------------------------------------------------------------------
# Physical suspension of the absorber
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class AbsorberSuspension:
    """Stiffness and damping of an absorber suspension for one mode.

    Attributes
    ----------
    mode : str
        ``"bounce"`` or ``"pitch"``.
    absorber_mass_or_inertia : float
        m_a = μ M in kg (bounce) or J_a = μ J in kg m² (pitch).
    main_frequency_hz, absorber_frequency_hz : float
        f_main and β f_main in Hz.
    frequency_ratio, damping_ratio : float
        β and ζ of the tuning used (ζ referred to ω_main).
    stiffness : float
        Bounce: total vertical stiffness ``m_a (β ω_main)²`` in N/m. Pitch: rotational
        stiffness ``J_a (β ω_main)²`` in N m/rad.
    damping : float
        Bounce: total ``2 ζ m_a ω_main`` in N s/m. Pitch: rotational ``2 ζ J_a ω_main`` in
        N m s/rad (⇔ the paper's ``ζ = c l_e²/(J_a ω_main)`` for two supports of damping c).
    n_supports : int
        Number of identical supports sharing it.
    support_half_span_m : float or None
        l_e for pitch (supports at ±l_e, half of them at each end); None for bounce.
    stiffness_per_support, damping_per_support : float or None
        Bounce: total / n. Pitch: rotational / (n l_e²) in N/m and N s/m, or None when no
        span is given.
    """

    mode: str
    absorber_mass_or_inertia: float
    main_frequency_hz: float
    absorber_frequency_hz: float
    frequency_ratio: float
    damping_ratio: float
    stiffness: float
    damping: float
    n_supports: int
    support_half_span_m: float | None
    stiffness_per_support: float | None
    damping_per_support: float | None

    def to_json(self) -> dict:
        """JSON-ready dict of the fields."""
        return asdict(self)


def _check_n_supports(n_supports):
    if not (isinstance(n_supports, (int, np.integer)) and n_supports >= 1):
        raise InputError(f"n_supports must be a positive integer, got {n_supports!r}")


def absorber_suspension(main_mass_or_inertia, main_frequency_hz, mass_ratio, tuning=None,
                        *, mode="bounce", n_supports=2, support_half_span_m=None
                        ) -> AbsorberSuspension:
    """Stiffness and damping that realise a tuning on a physical main system.

    Bounce: ``k_total = m_a (β ω_main)²``, ``c_total = 2 ζ m_a ω_main`` with
    ``m_a = μ M`` (docs/theory.md §5's ζ). Pitch: ``k_θ = J_a (β ω_main)²``, ``c_θ = 2 ζ J_a ω_main``
    with ``J_a = μ J``; supports of stiffness k and damping c at ±l_e (n in all, n/2 at each
    end) give ``k_θ = n k l_e²``, ``c_θ = n c l_e²`` — for n = 2 the paper's
    ``ζ = c l_e²/(J_a ω_main)``.

    Parameters
    ----------
    main_mass_or_inertia : float
        Main (car-body) mass in kg, or pitch inertia in kg m².
    main_frequency_hz : float
        Natural frequency of the main mode (car-body bounce or pitch) in Hz.
    mass_ratio : float
        μ = m_e/m_b (bounce) or J_e/J_b (pitch).
    tuning : AbsorberTuning or H2Tuning, optional
        Default :func:`tune` (mass_ratio). Its mass ratio must equal ``mass_ratio``.
    mode : {"bounce", "pitch"}, optional
    n_supports : int, optional
        Number of identical supports (default 2).
    support_half_span_m : float, optional
        l_e in m; needed for per-support values in pitch (ignored for bounce).

    Returns
    -------
    AbsorberSuspension
    """
    main = _positive("main_mass_or_inertia", main_mass_or_inertia)
    f_main = _positive("main_frequency_hz", main_frequency_hz)
    mu = _positive("mass_ratio", mass_ratio)
    if mode not in ("bounce", "pitch"):
        raise InputError(f"mode must be 'bounce' or 'pitch', got {mode!r}")
    _check_n_supports(n_supports)
    if tuning is None:
        tuning = tune(mu)
    elif not math.isclose(float(tuning.mass_ratio), mu, rel_tol=1e-9):
        raise InputError(f"tuning is for mass_ratio {tuning.mass_ratio!r}, "
                         f"not {mass_ratio!r}")
    beta, zeta = float(tuning.frequency_ratio), float(tuning.zeta_main)
    omega = 2.0 * math.pi * f_main
    absorber = mu * main
    stiffness = absorber * (beta * omega) ** 2
    damping = 2.0 * zeta * absorber * omega
    span = None
    if mode == "bounce":
        k_each, c_each = stiffness / n_supports, damping / n_supports
    elif support_half_span_m is None:
        k_each = c_each = None
    else:
        span = _positive("support_half_span_m", support_half_span_m)
        k_each = stiffness / (n_supports * span * span)
        c_each = damping / (n_supports * span * span)
    return AbsorberSuspension(
        mode=mode, absorber_mass_or_inertia=absorber, main_frequency_hz=f_main,
        absorber_frequency_hz=beta * f_main, frequency_ratio=beta, damping_ratio=zeta,
        stiffness=stiffness, damping=damping, n_supports=int(n_supports),
        support_half_span_m=span, stiffness_per_support=k_each, damping_per_support=c_each)


def support_half_span_for_pitch(rotational_stiffness, stiffness_per_support, n_supports=2):
    """Half span l_e that gives a rotational stiffness with given support stiffness.

    ``k_θ = n k l_e²`` (n supports, half at each of ±l_e) ⇒ ``l_e = √(k_θ/(n k))`` in m.
    Use it to tune pitch with the supports already sized for bounce.
    """
    k_theta = _positive("rotational_stiffness", rotational_stiffness)
    k = _positive("stiffness_per_support", stiffness_per_support)
    _check_n_supports(n_supports)
    return math.sqrt(k_theta / (n_supports * k))
