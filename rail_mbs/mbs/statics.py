"""Closed-form statics of the small-angle vehicle equations (docs/theory.md §7): the starting
point of Exudyn's static solve, the static wheel loads and the contacts' static compression,
shared by the Exudyn build and the solve_ivp reference."""

from __future__ import annotations

import numpy as np

from ..vehicle.definition import GRAVITY
from ..vehicle.elements import dof_slices, point_gradient
from .equipment import secant_stiffness

__all__ = ["small_angle_equilibrium", "static_contact_deflections", "static_wheel_loads",
           "static_track_deflections"]


def small_angle_equilibrium(body_list, element_list, vehicle=None, mount=None,
                            wheel_z=None) -> np.ndarray:
    """Static equilibrium of the small-angle equations in the project's DOFs (m, rad).

    Displacements from the assembled (reference) configuration under gravity, DOF order of
    ``body_list`` ([z, θ] per body, then the bending coordinates of a flexible body).

    ``K Z = F_g`` assembled from the element list (z − xθ kinematics, as the linear model).
    ``mount``: the HSLDS mount of the equipment supports, one for every unit or a mapping
    unit name -> mount (:func:`rail_mbs.mbs.equipment.unit_mounts`; units not in it are
    linear). Each HSLDS support enters with its secant stiffness ``(m_i g/2)/u_eq``
    (:func:`rail_mbs.mbs.equipment.secant_stiffness`), which carries the exact support force
    at u_eq (a unit sits symmetrically on its two supports, so each carries m_i g/2 whatever
    the stiffness). This is only the starting point of ``SolveStatic``. ``wheel_z`` (m, one
    per wheel): the wheel ends displaced by that much (default 0, on the rail).
    """
    n = sum(2 + b.n_bending for b in body_list)
    K = np.zeros((n, n))
    gravity = np.zeros(n)
    for body, (iz, _, iq) in zip(body_list, dof_slices(body_list).values()):
        gravity[iz] = -body.mass * GRAVITY   # uniform: no modal force on the bending modes
        if iq:
            K[iq, iq] = body.bending.modal_stiffness()
    secants = _support_secants(vehicle, mount)
    force = gravity.copy()
    for element in element_list:
        v = np.zeros(n)
        for attachment, sign in ((element.upper, 1.0), (element.lower, -1.0)):
            if not attachment.is_wheel:
                v += sign * point_gradient(body_list, attachment.body, attachment.x_m)
        k = element.stiffness
        if element.stage == "absorber" and element.unit in secants:
            k = secants[element.unit] if secants[element.unit] is not None \
                else element.stiffness
        K += k * np.outer(v, v)
        if wheel_z is not None and element.lower.is_wheel:   # elongation v q − z_w
            force += k * float(wheel_z[element.lower.wheel]) * v
    try:
        return np.linalg.solve(K, force)
    except np.linalg.LinAlgError:
        return np.zeros(n)


def _support_secants(vehicle, mount) -> dict:
    """Unit name -> secant stiffness of its HSLDS supports (None: u_eq not positive)."""
    if mount is None or vehicle is None:
        return {}
    mounts = mount if isinstance(mount, dict) else {u.name: mount for u in vehicle.equipment}
    return {unit.name: secant_stiffness(unit, mounts[unit.name])
            for unit in vehicle.equipment if unit.name in mounts}


def static_contact_deflections(body_list, element_list, equilibrium, wheelset) -> np.ndarray:
    """Closed-form contact compression δ₀ = (W/C_H)^{2/3} of each wheel (m), wheel order.

    W, one wheel's load, is :func:`static_wheel_loads` at ``equilibrium`` (small-angle DOFs,
    the wheels on the rail); ``wheelset``: the vehicle's (mass, C_H). The vehicle is
    statically determinate on its four wheelsets, so the loads do not depend on the wheels'
    heights."""
    loads = static_wheel_loads(body_list, element_list, equilibrium, wheelset.mass)
    return (np.maximum(loads, 0.0) / wheelset.hertz_coefficient) ** (2 / 3)


def static_wheel_loads(body_list, element_list, equilibrium, wheelset_mass_kg: float):
    """Static load of one wheel of each wheelset (N, wheel order, 0 for a wheel without a
    primary element): half of the primary element's compression force at ``equilibrium``
    (small-angle DOFs, the wheels on the rail) plus half the wheelset's weight."""
    loads = np.zeros(4)
    for element in element_list:
        if element.lower.is_wheel:
            row = point_gradient(body_list, element.upper.body, element.upper.x_m)
            primary = -element.stiffness * float(row @ equilibrium[:row.size])   # compression
            loads[element.lower.wheel] = 0.5 * (primary + wheelset_mass_kg * GRAVITY)
    return loads


def static_track_deflections(body_list, element_list, equilibrium, wheelset, track) -> np.ndarray:
    """How far the lumped track sinks under each wheel at rest, (W + M_t g)/K_t (m, wheel
    order): one wheel's load W (:func:`static_wheel_loads`) and the track mass's own weight on
    the track spring (per wheel; the statically determinate vehicle's loads do not depend on
    the track)."""
    loads = static_wheel_loads(body_list, element_list, equilibrium, wheelset.mass)
    return (loads + track.mass * GRAVITY) / track.stiffness
