"""The Exudyn model's equations integrated by :func:`scipy.integrate.solve_ivp` (a reference).

The same vehicle, element list, HSLDS force law, gravity and wheel inputs as
:func:`rail_mbs.mbs.simulation.simulate`, written as first-order ODEs in the project's DOFs with
small-angle kinematics (a point at body-local x moves by z − xθ, plus Σ φ_k(x) q_k on a
flexible car body)::

    M q'' = F_g − K_lin q − C q' + K_w z_w + C_w z_w' − Σ_s v_s (n_s F(v_s·q))

q: displacements from the assembled configuration (so v_s·q is the compression u of support
s from the installed state); ``K_lin`` and ``C`` from every element except the HSLDS spring
part (the support damping c_i stays in C). Each equipment unit's supports carry the unit's own
mount and count (n_s = mounts/2; :mod:`rail_mbs.mbs.equipment`). With wheelsets
(``scenario.wheelsets``) their heights z_w join q (after the bodies' DOFs), the primary elements end on them instead of on the
rail, and each wheelset carries m_w and stands on the rail through its two Hertz contacts,
``2 C_H max(z_r − z_w, 0)^{3/2}`` upward (z_w = 0 where the contact just touches). Used by ``scripts/benchmark_exudyn.py`` for the
speed comparison and as an independent check of the Exudyn results (the two differ only by
the O(θ²) geometry Exudyn keeps and by integration error).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..checks import check_choice
from ..isolator.design import design_hslds_mounts
from ..scenario import Scenario
from ..track.structure import load_track_structure
from ..vehicle.definition import GRAVITY, ISOLATOR_KINDS, Vehicle
from ..vehicle.elements import bodies, dof_slices, force_elements, point_gradient
from .result import SimulationResult
from .equipment import model_isolator_kind, support_channel, unit_isolator_kinds, unit_mounts
from .simulation import track_inputs
from .statics import (small_angle_equilibrium, static_contact_deflections, static_track_deflections,
                      static_wheel_loads)
from .track_forces import lowpassed_force_signals

__all__ = ["solve_ivp_reference"]


def _matrices(vehicle: Vehicle, hslds_units, wheelsets: bool = False, track=None):
    """M, K, C, K_w, C_w in the public DOFs (a flexible car body's modal coordinates last,
    its forces through the mode shapes; with ``wheelsets`` the four wheelset heights after
    them, K_w = C_w = 0, and on a lumped ``track`` the four track masses' heights after those,
    each 2 M_t on 2 K_t, 2 C_t to ground), the HSLDS supports' rows v_s per unit
    (``hslds_units``: the names of the units on HSLDS mounts; unit name -> array of rows),
    gravity, and the rows v of every equipment support (its compression v·q), element name ->
    row."""
    body_list = bodies(vehicle)
    slices = dof_slices(body_list)
    n_bodies = sum(2 + b.n_bending for b in body_list)
    n = n_bodies + (4 if wheelsets else 0) + (4 if track is not None else 0)
    M, K, C = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    gravity = np.zeros(n)
    for b, (iz, ith, iq) in zip(body_list, slices.values()):
        M[iz, iz], M[ith, ith] = b.mass, b.pitch_inertia
        gravity[iz] = -GRAVITY * b.mass
        if iq:
            M[iq, iq] = b.bending.modal_mass()
            K[iq, iq] = b.bending.modal_stiffness()
            C[iq, iq] = b.bending.modal_damping()
    if wheelsets:
        for i in range(4):
            M[n_bodies + i, n_bodies + i] = vehicle.wheelset.mass
            gravity[n_bodies + i] = -GRAVITY * vehicle.wheelset.mass
    if track is not None:   # two rails under the planar wheelset
        for i in range(n_bodies + 4, n_bodies + 8):
            M[i, i], K[i, i], C[i, i] = 2 * track.mass, 2 * track.stiffness, 2 * track.damping
            gravity[i] = -GRAVITY * 2 * track.mass
    Kw, Cw = np.zeros((n, 4)), np.zeros((n, 4))
    supports, absorber_rows = {}, {}
    for element in force_elements(vehicle):
        v, w = np.zeros(n), np.zeros(4)
        for attachment, sign in ((element.upper, 1.0), (element.lower, -1.0)):
            if attachment.is_wheel and wheelsets:
                v[n_bodies + attachment.wheel] += sign
            elif attachment.is_wheel:
                w[attachment.wheel] -= sign
            else:
                v[:n_bodies] += sign * point_gradient(body_list, attachment.body, attachment.x_m)
        C += element.damping * np.outer(v, v)
        Cw += element.damping * np.outer(v, w)
        if element.stage == "absorber":
            absorber_rows[element.name] = v
            if element.unit in hslds_units:
                supports.setdefault(element.unit, []).append(v)
                continue
        K += element.stiffness * np.outer(v, v)
        Kw += element.stiffness * np.outer(v, w)
    return (body_list, M, K, C, Kw, Cw,
            {unit: np.array(rows).reshape(-1, n) for unit, rows in supports.items()}, gravity,
            absorber_rows, n_bodies)


def _mount_force(mount, u, u_rate):
    """One mount's force (N): the full-travel elastic law and, if any, its stops' damping."""
    force = mount.force_law(u)
    stops = getattr(mount, "stops", None)
    if stops is not None and stops.damped:
        force = force + mount.stop_damping_force(u, u_rate)
    return force


def solve_ivp_reference(vehicle: Vehicle | None = None, scenario: Scenario | None = None, *,
                        isolator: str | None = "hslds", method: str = "RK45", rtol: float = 1e-6,
                        atol: float = 1e-9, isolator_model=None) -> SimulationResult:
    """Integrate the vehicle's equations with ``scipy.integrate.solve_ivp``.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default the paper's vehicle.
    scenario : Scenario, optional
        Track, speed, duration; ``dt_s`` is the output sampling step, s.
    isolator : {"hslds", "linear"} or None
        HSLDS mounts (designed as in the Exudyn model) or linear supports for every
        equipment unit; None: each unit's own ``isolator``.
    method, rtol, atol
        Passed to ``solve_ivp`` (atol in m and m/s).
    isolator_model : object, optional
        The mount to use instead of the designed one (as in
        :func:`rail_mbs.simulation.simulate`), for every unit (implies ``isolator="hslds"``)
        or a mapping unit name -> mount.

    Returns
    -------
    SimulationResult
        Car-body signals (``car_body_acc_*``) and the support deflections
        (``<unit>_<side>_deflection``, the short form's ``isolator_<side>_deflection``:
        compression from the installed state); wall times as
        measured; ``user_function`` is ``"solve_ivp <method>"``; ``newton_iterations`` holds
        the number of right-hand-side evaluations (there is no Newton iteration).

    Raises
    ------
    InputError
        Unknown isolator kind.
    """
    from scipy.integrate import solve_ivp

    if isolator is not None:
        check_choice("isolator", isolator, ISOLATOR_KINDS)
    if isolator_model is not None and not isinstance(isolator_model, dict):
        isolator = "hslds"
    vehicle = Vehicle.load() if vehicle is None else vehicle
    scenario = Scenario() if scenario is None else scenario
    started = time.perf_counter()
    kinds = unit_isolator_kinds(vehicle, isolator)
    if isinstance(isolator_model, dict):
        kinds.update({name: "hslds" for name in isolator_model if name in kinds})
    mounts, _ = unit_mounts(vehicle, kinds, isolator_model)
    wheelsets = bool(scenario.wheelsets)
    track = load_track_structure(scenario.track_structure)
    track = None if track.is_rigid else track
    body_list, M, K, C, Kw, Cw, V, gravity, absorber_rows, n_bodies = _matrices(
        vehicle, mounts, wheelsets, track)
    n = M.shape[0]
    contact = 2.0 * vehicle.wheelset.hertz_coefficient   # both wheels of a wheelset
    # per HSLDS unit: its mount, the mounts at each support, its supports' rows
    groups = [(mounts[unit.name], float(unit.mounts // 2), V[unit.name])
              for unit in vehicle.equipment if unit.name in mounts]
    inputs = track_inputs(vehicle, scenario)
    elements = force_elements(vehicle)
    q0 = small_angle_equilibrium(body_list, elements, vehicle, mounts)
    if wheelsets:   # on the compressed contacts: δ₀ = (W/C_H)^{2/3} under each wheel's load W
        wheel_load = static_wheel_loads(body_list, elements, q0, vehicle.wheelset.mass)
        delta0 = static_contact_deflections(body_list, elements, q0, vehicle.wheelset)
        z_w0 = -delta0
        z_t0 = np.zeros(0)
        if track is not None:   # on the track masses, sunk by (W + M_t g)/K_t
            z_t0 = -static_track_deflections(body_list, elements, q0, vehicle.wheelset, track)
            z_w0 = z_w0 + z_t0
        q0 = np.concatenate([small_angle_equilibrium(body_list, elements, vehicle, mounts,
                                                     wheel_z=z_w0), z_w0, z_t0])
    m_inv = 1.0 / np.diag(M)
    evaluate = inputs.evaluate_scalar

    wheelset_rows = slice(n_bodies, n_bodies + 4)
    track_rows = slice(n_bodies + 4, n_bodies + 8)

    def contact_force(z_rail, q):   # upward on each wheelset, N (both wheels)
        rail = np.asarray(z_rail) + (q[track_rows] if track is not None else 0.0)
        d = np.maximum(rail - q[wheelset_rows], 0.0)
        return contact * d * np.sqrt(d)

    def generalized_force(t, q, qd):
        z, zd = evaluate(t)
        f = gravity - K @ q - C @ qd + Kw @ np.asarray(z) + Cw @ np.asarray(zd)
        for mount, count, rows in groups:
            f = f - rows.T @ (count * _mount_force(mount, rows @ q, rows @ qd))
        if wheelsets:
            contact_now = contact_force(z, q)
            f[wheelset_rows] += contact_now
            if track is not None:   # and down on the track masses
                f[track_rows] -= contact_now
        return f

    def rhs(t, x):
        q, qd = x[:n], x[n:]
        return np.concatenate([qd, m_inv * generalized_force(t, q, qd)])

    dt = scenario.dt_s
    t_eval = np.arange(scenario.steps + 1) * dt
    solve_start = time.perf_counter()
    solution = solve_ivp(rhs, (0.0, t_eval[-1]), np.concatenate([q0, np.zeros(n)]),
                         method=method, t_eval=t_eval, rtol=rtol, atol=atol)
    wall = time.perf_counter() - solve_start
    if not solution.success:
        raise RuntimeError(f"solve_ivp failed: {solution.message}")
    q, qd = solution.y[:n], solution.y[n:]
    z, zd = inputs.evaluate(t_eval)
    force = (gravity[:, None] - K @ q - C @ qd + Kw @ z.T + Cw @ zd.T)
    for mount, count, rows in groups:
        force = force - rows.T @ (count * _mount_force(mount, rows @ q, rows @ qd))
    if wheelsets:
        wheel_rail = np.stack([contact_force(z[j], q[:, j]) for j in range(q.shape[1])], 1)
        force[wheelset_rows] += wheel_rail
        if track is not None:
            force[track_rows] -= wheel_rail
    qdd = m_inv[:, None] * force
    lb = vehicle.car_body.bogie_half_spacing
    floor = {name: point_gradient(body_list, "car_body", x) @ qdd[:n_bodies]
             for name, x in (("centre", 0.0), ("leading", lb), ("trailing", -lb))}
    signals = {"car_body_acc_centre": floor["centre"], "car_body_acc_bounce": qdd[0],
               "car_body_acc_pitch": qdd[1], "car_body_acc_leading": floor["leading"],
               "car_body_acc_trailing": floor["trailing"]}
    for unit in vehicle.equipment:   # each unit's support compression (front, rear) = v . q
        for side, name in zip(("front", "rear"), unit.support_names):
            signals[f"{support_channel(unit, side)}_deflection"] = absorber_rows[name] @ q
    if wheelsets:   # one wheel's force on the rail, and the heights from equilibrium
        for i in range(4):
            signals[f"wheel_rail_force_w{i + 1}"] = 0.5 * wheel_rail[i]
            signals[f"wheelset_z_w{i + 1}"] = q[n_bodies + i] - q0[n_bodies + i]
            if track is not None:   # the rail's rise and one wheel's force into the track
                j = n_bodies + 4 + i
                signals[f"rail_z_w{i + 1}"] = q[j] - q0[j]
                signals[f"track_force_w{i + 1}"] = -track.stiffness * q[j] \
                    - track.damping * qd[j] - track.mass * GRAVITY
    signals.update(lowpassed_force_signals(signals, 1.0 / dt))
    return SimulationResult(
        time_s=t_eval, signals={k: np.ascontiguousarray(v) for k, v in signals.items()},
        fs_hz=1.0 / dt, scenario=scenario, vehicle_name=vehicle.name, vehicle=vehicle,
        isolator=model_isolator_kind({name: "hslds" if name in mounts else "linear"
                                      for name in kinds}),
        user_function=f"solve_ivp {method}", wall_time_s=time.perf_counter() - started,
        integration_wall_time_s=wall, steps=int(solution.t.size - 1),
        newton_iterations=int(solution.nfev), track_source=inputs.profile.source,
        profile=inputs.profile.info, events=inputs.event_schedule(),
        wheelset_contacts=[] if not wheelsets else [
            {"name": f"w{i + 1}", "x_m": vehicle.wheel_positions_m[i],
             "mass_kg": vehicle.wheelset.mass,
             "contact_coefficient_n_per_m1_5": 0.5 * contact,
             "static_wheel_load_n": float(wheel_load[i]),
             "static_deflection_m": float(delta0[i]),
             "contact_stiffness_n_per_m": float(0.75 * contact * math.sqrt(delta0[i]))}
            for i in range(4)],
        track_structure=track.to_json() if track is not None else None)
