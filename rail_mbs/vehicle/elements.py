"""The one list of bodies and force elements that drives both engines.

The linear model assembles M, C, K, K_w, C_w from it; the Exudyn model creates one body per
:class:`Body` and one spring-damper (or HSLDS isolator set) per :class:`SpringDamper`.

Conventions (docs/theory.md §1): x forward, z up; a point at body-local x has vertical displacement
``z - x*theta``. Body DOF order: ``[z_b, th_b, z_t1, th_t1, z_t2, th_t2]``, then
``z_<name>, theta_<name>`` of each equipment unit in file order (``z_e, theta_e`` for the
``[absorber]`` short form), then the bending coordinates ``q_b1, q_b2, ...`` of a flexible car
body.

Equipment (docs/theory.md §10): each unit of ``vehicle.equipment`` is a :class:`Body` named as
the unit, centred at its ``position``, and two :class:`SpringDamper` supports of stage
``"absorber"`` named ``<name> front`` and ``<name> rear`` (``unit`` = the unit's name), each
from the car body point at ``position ± half_support_span`` (upper end, rigid motion plus the
bending shapes there) to the unit point at ``± half_support_span`` (lower end) with the unit's
``stiffness_per_support`` and ``damping_per_support``. Its element vector is
``body(x) - (e_z - s l e_theta)``, assembled as ``k v v^T`` and ``c v v^T``. Front supports come
before rear ones, unit after unit; the short form gives today's ``absorber front`` and
``absorber rear``.

Flexible body (:class:`BeamBending`): a uniform free-free Euler-Bernoulli beam of length L,
mass m and bending stiffness EI. Its bending modes have ``cos(beta_k L) cosh(beta_k L) = 1``,
natural frequencies ``f_k = (beta_k L)^2 / (2 pi L^2) sqrt(EI L / m)`` and shapes (xi = x + L/2)
``phi_k = cosh(beta_k xi) + cos(beta_k xi) - sigma_k (sinh(beta_k xi) + sin(beta_k xi))``,
``sigma_k = (cosh beta_k L - cos beta_k L)/(sinh beta_k L - sin beta_k L)``, for which
``int_0^L phi_k^2 dxi = L``: each modal mass is m (Blevins, *Formulas for natural frequency and
mode shape*, table 8-1). The modes are orthogonal to the rigid bounce and
pitch of a uniform beam, so the body's mass matrix stays diagonal; the rigid pitch keeps the
vehicle's J_b. A point at x moves ``z - x theta + sum_k phi_k(x) q_k``; a force F there acts on
q_k with ``phi_k(x) F``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..lazy import scipy_optimize
from .definition import Vehicle

__all__ = ["Body", "BeamBending", "Attachment", "SpringDamper", "bodies", "force_elements",
           "dof_names", "dof_slices", "point_gradient", "free_free_beta_l", "BODY_NAMES",
           "BENDING_ORDINALS"]

BODY_NAMES = ("car_body", "bogie_1", "bogie_2", "absorber")
#: Names of the bending modes in mode names ("car body first bending", ...).
BENDING_ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh",
                    "eighth", "ninth", "tenth")


@lru_cache(maxsize=None)
def free_free_beta_l(k: int) -> float:
    """k-th root (k = 1, 2, ...) of ``cos(x) cosh(x) = 1``: beta_k L of the free-free beam.

    4.73004, 7.85320, 10.99561, ... (near (k + 1/2) pi).
    """
    if k < 1:
        raise ValueError(f"bending mode number {k}: must be >= 1")
    guess = (k + 0.5) * math.pi
    # cos x - 1/cosh x, with 1/cosh x = 2 e^-x / (1 + e^-2x): no overflow for large x
    return scipy_optimize().brentq(lambda x: math.cos(x) - 2.0 * math.exp(-x) / (1.0 + math.exp(-2.0 * x)),
                  guess - 0.4, guess + 0.4, xtol=1e-14)


@dataclass(frozen=True)
class BeamBending:
    """The bending of a uniform free-free Euler-Bernoulli beam body (modal representation).

    ``length_m`` L (m), ``mass`` m (kg, the body mass: each modal mass), ``bending_stiffness``
    EI (N m^2), ``damping_ratio`` zeta of every bending mode, ``n_modes`` how many.
    """

    length_m: float
    mass: float
    bending_stiffness: float
    damping_ratio: float
    n_modes: int

    def beta_l(self) -> np.ndarray:
        """beta_k L of the modes k = 1 ... n_modes."""
        return np.array([free_free_beta_l(k) for k in range(1, self.n_modes + 1)])

    def natural_frequencies_hz(self) -> np.ndarray:
        """Free-free natural frequencies f_k (Hz): ``(beta_k L)^2/(2 pi L^2) sqrt(EI L/m)``."""
        L = self.length_m
        return self.beta_l() ** 2 / (2 * math.pi * L ** 2) * math.sqrt(
            self.bending_stiffness * L / self.mass)

    def modal_mass(self) -> np.ndarray:
        """Modal masses (kg): the body mass for every mode (shapes with int phi^2 = L)."""
        return np.full(self.n_modes, self.mass)

    def modal_stiffness(self) -> np.ndarray:
        """Modal stiffnesses m omega_k^2 (N/m)."""
        return self.mass * (2 * math.pi * self.natural_frequencies_hz()) ** 2

    def modal_damping(self) -> np.ndarray:
        """Modal damping 2 zeta m omega_k (N s/m)."""
        return 2 * self.damping_ratio * self.mass * 2 * math.pi * self.natural_frequencies_hz()

    def shapes(self, x_m) -> np.ndarray:
        """phi_k(x) at body-local x (m, centre 0), shape (n_modes, len(x)); 2 at the ends.

        Written so that nothing overflows or cancels for the higher modes:
        ``cosh a - sigma sinh a = ((1 - sigma) e^a + (1 + sigma) e^-a)/2`` with ``1 - sigma``
        from its own exact expression.
        """
        x = np.atleast_1d(np.asarray(x_m, dtype=float))
        L = self.length_m
        xi = (x + 0.5 * L) / L                       # 0 ... 1
        out = np.empty((self.n_modes, x.size))
        for i, bl in enumerate(self.beta_l()):
            denominator = math.sinh(bl) - math.sin(bl)
            sigma = (math.cosh(bl) - math.cos(bl)) / denominator
            one_minus_sigma = (-math.exp(-bl) - math.sin(bl) + math.cos(bl)) / denominator
            a = bl * xi
            hyperbolic = 0.5 * (one_minus_sigma * np.exp(a) + (1.0 + sigma) * np.exp(-a))
            out[i] = hyperbolic + np.cos(a) - sigma * np.sin(a)
        return out


@dataclass(frozen=True)
class Body:
    """A rigid body moving in bounce and pitch.

    ``x_m``: position of its centre in the car-body frame (m, forward positive).
    ``height_m``: nominal height of its centre above rail (m) — used only to lay the bodies out
    in the multibody model; the vertical springs are of zero length so it does not enter the
    dynamics.
    """

    name: str
    mass: float
    pitch_inertia: float
    x_m: float
    height_m: float
    bending: BeamBending | None = None   # a flexible body's bending modes

    @property
    def n_bending(self) -> int:
        """Number of bending coordinates (0 for a rigid body)."""
        return 0 if self.bending is None else self.bending.n_modes


@dataclass(frozen=True)
class Attachment:
    """Where an element end is attached: a body point (``body``, ``x_m`` body-local) or the
    ``wheel``-th wheelset input (0..3, front to back), which follows the track."""

    body: str | None = None
    x_m: float = 0.0
    wheel: int | None = None

    @property
    def is_wheel(self) -> bool:
        return self.wheel is not None


@dataclass(frozen=True)
class SpringDamper:
    """A vertical linear spring and viscous damper between ``upper`` and ``lower``.

    The stiffness and damping are the planar (both-sides lumped) values. Elongation is
    ``z_upper_point - z_lower_point``; the force on the upper end is ``-k*e - c*de/dt``.
    ``stage``: "primary", "secondary" or "absorber" (an equipment unit's supports: what HSLDS
    isolators replace in the nonlinear model); ``unit``: the equipment unit a support carries
    ("" for the vehicle's own suspension). ``series_stiffness`` k2 and ``series_damping`` c2:
    a three-element mount's series branch in parallel with k and c (0, 0: none); its force is
    ``-k2 (e - y)`` with the damper's displacement y, ``c2 y' = k2 (e - y)``.
    """

    name: str
    stage: str
    upper: Attachment
    lower: Attachment
    stiffness: float
    damping: float
    unit: str = ""
    series_stiffness: float = 0.0
    series_damping: float = 0.0

    @property
    def has_series_branch(self) -> bool:
        """True for a three-element mount whose series branch carries force (k2, c2 > 0)."""
        return self.series_stiffness > 0.0 and self.series_damping > 0.0


def bodies(vehicle: Vehicle) -> list[Body]:
    """The rigid bodies, in DOF order: car body, bogies, then each equipment unit (file order)."""
    cb, bg = vehicle.car_body, vehicle.bogie
    lb = cb.bogie_half_spacing
    bending = None
    if cb.is_flexible:
        bending = BeamBending(cb.length, cb.mass, cb.bending_stiffness,
                              cb.bending_damping_ratio, cb.bending_modes)
    out = [
        Body("car_body", cb.mass, cb.pitch_inertia, 0.0, 2.0, bending),
        Body("bogie_1", bg.mass, bg.pitch_inertia, +lb, 0.7),
        Body("bogie_2", bg.mass, bg.pitch_inertia, -lb, 0.7),
    ]
    for unit in vehicle.equipment:
        out.append(Body(unit.name, unit.mass, unit.pitch_inertia, unit.position, 1.2))
    return out


def force_elements(vehicle: Vehicle) -> list[SpringDamper]:
    """Every spring-damper of the vehicle, from its definition (docs/theory.md §1).

    Primary w1..w4 (2 k_p, 2 c_p per wheelset, N/m and N s/m), secondary leading/trailing
    (2 k_s, 2 c_s per bogie), then each equipment unit's front and rear supports (k_i, c_i
    each, at x_i ± l_i on the car body and ± l_i on the unit).
    """
    lb, lw = vehicle.car_body.bogie_half_spacing, vehicle.bogie.half_wheelbase
    kp, cp = 2 * vehicle.primary.stiffness, 2 * vehicle.primary.damping
    ks, cs = 2 * vehicle.secondary.stiffness, 2 * vehicle.secondary.damping
    elements = []
    wheel = 0
    for bogie in ("bogie_1", "bogie_2"):
        for x_local in (+lw, -lw):  # front axle of the bogie first
            elements.append(SpringDamper(
                f"primary w{wheel + 1}", "primary", Attachment(bogie, x_local),
                Attachment(wheel=wheel), kp, cp))
            wheel += 1
    for x_car, bogie, side in ((+lb, "bogie_1", "leading"), (-lb, "bogie_2", "trailing")):
        elements.append(SpringDamper(
            f"secondary {side}", "secondary", Attachment("car_body", x_car),
            Attachment(bogie, 0.0), ks, cs))
    for unit in vehicle.equipment:
        span = unit.half_support_span
        for x_local, name in zip((+span, -span), unit.support_names):
            elements.append(SpringDamper(
                name, "absorber", Attachment("car_body", unit.position + x_local),
                Attachment(unit.name, x_local), unit.stiffness_per_support,
                unit.damping_per_support, unit.name, *unit.series_branch()))
    return elements


def dof_names(vehicle: Vehicle) -> list[str]:
    """Generalised coordinate names in the public DOF order (bending coordinates last)."""
    names = ["z_b", "theta_b", "z_t1", "theta_t1", "z_t2", "theta_t2"]
    for unit in vehicle.equipment:
        names += list(unit.dof_names)
    names += [f"q_b{k}" for k in range(1, vehicle.car_body.bending_modes + 1)]
    return names


def dof_slices(body_list) -> dict:
    """Body name -> (index of z, index of theta, indices of its bending coordinates).

    Rigid coordinates two per body in body order, then the bending coordinates of each
    flexible body in body order (the public DOF order).
    """
    out, next_bending = {}, 2 * len(body_list)
    for i, body in enumerate(body_list):
        out[body.name] = (2 * i, 2 * i + 1, list(range(next_bending,
                                                       next_bending + body.n_bending)))
        next_bending += body.n_bending
    return out


def point_gradient(body_list, body: str, x_m: float) -> np.ndarray:
    """Row v with ``v . Z`` the vertical displacement of the point at body-local x (m).

    ``z - x theta`` for a rigid body, plus ``sum_k phi_k(x) q_k`` for a flexible one.
    """
    slices = dof_slices(body_list)
    n = sum(2 + b.n_bending for b in body_list)
    v = np.zeros(n)
    iz, ith, iq = slices[body]
    v[iz], v[ith] = 1.0, -float(x_m)
    if iq:
        flexible = next(b for b in body_list if b.name == body).bending
        v[iq] = flexible.shapes(x_m)[:, 0]
    return v
