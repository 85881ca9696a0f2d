"""The one list of bodies and force elements that drives both engines.

The linear model assembles M, C, K, K_w, C_w from it; the Exudyn model creates one rigid body per
:class:`Body` and one spring-damper (or HSLDS isolator set) per :class:`SpringDamper`.

Conventions (SPEC §1): x forward, z up; a point at body-local x has vertical displacement
``z - x*theta``. Body DOF order: ``[z_b, th_b, z_t1, th_t1, z_t2, th_t2, z_e, th_e]``.
"""

from __future__ import annotations

from dataclasses import dataclass

from .definition import Vehicle

__all__ = ["Body", "Attachment", "SpringDamper", "bodies", "force_elements", "dof_names",
           "BODY_NAMES"]

BODY_NAMES = ("car_body", "bogie_1", "bogie_2", "absorber")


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
    ``stage``: "primary", "secondary" or "absorber" (absorber supports are what HSLDS isolators
    replace in the nonlinear model).
    """

    name: str
    stage: str
    upper: Attachment
    lower: Attachment
    stiffness: float
    damping: float


def bodies(vehicle: Vehicle) -> list[Body]:
    """The rigid bodies, in DOF order (absorber last, if present)."""
    cb, bg = vehicle.car_body, vehicle.bogie
    lb = cb.bogie_half_spacing
    out = [
        Body("car_body", cb.mass, cb.pitch_inertia, 0.0, 2.0),
        Body("bogie_1", bg.mass, bg.pitch_inertia, +lb, 0.7),
        Body("bogie_2", bg.mass, bg.pitch_inertia, -lb, 0.7),
    ]
    if vehicle.absorber is not None:
        ab = vehicle.absorber
        out.append(Body("absorber", ab.mass, ab.pitch_inertia, 0.0, 1.2))
    return out


def force_elements(vehicle: Vehicle) -> list[SpringDamper]:
    """Every spring-damper of the vehicle, from its definition (SPEC §1).

    Primary w1..w4 (2 k_p, 2 c_p per wheelset, N/m and N s/m), secondary leading/trailing
    (2 k_s, 2 c_s per bogie), then the absorber front/rear supports (k_e, c_e each at ±l_e).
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
    if vehicle.absorber is not None:
        ab = vehicle.absorber
        le = ab.half_support_span
        for x_local, side in ((+le, "front"), (-le, "rear")):
            elements.append(SpringDamper(
                f"absorber {side}", "absorber", Attachment("car_body", x_local),
                Attachment("absorber", x_local), ab.stiffness_per_side, ab.damping_per_side))
    return elements


def dof_names(vehicle: Vehicle) -> list[str]:
    """Generalised coordinate names in the public DOF order."""
    names = ["z_b", "theta_b", "z_t1", "theta_t1", "z_t2", "theta_t2"]
    if vehicle.absorber is not None:
        names += ["z_e", "theta_e"]
    return names
