"""Linear vertical vehicle model assembled from the element list (docs/theory.md §1).

``M Z'' + C Z' + K Z = K_w z_w + C_w z_w'``, Z in the public DOF order, z_w the four wheelset
inputs (front to back). State space: X = [Z; Z'], X' = A X + B u, u = [z_w; z_w'].

A three-element mount adds, per support, the series branch k2 + c2 with its internal state y
(the damper's displacement): force ``-k2 (e - y) v`` on the DOFs, ``c2 y' = k2 (e - y)``. In the
frequency domain it is the complex stiffness ``k2 i w c2 / (k2 + i w c2)`` in parallel with
k + i w c (:meth:`LinearModel.dynamic_stiffness`); in the state space the y's follow [Z; Z']
(:meth:`LinearModel.state_space`). An equipment unit's own harmonic force F sin(2 pi f t) acts
on its bounce DOF (:attr:`LinearModel.sources`, :meth:`LinearModel.force_vector`).

A flexible car body adds its bending coordinates q_k (modal mass m_b, stiffness m_b w_k^2,
damping 2 zeta_k m_b w_k) after the rigid DOFs; every element end on it acts through the mode
shapes at its attachment point (:func:`rail_mbs.elements.point_gradient`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..vehicle.definition import Vehicle
from ..vehicle.elements import bodies, dof_names, dof_slices, force_elements, point_gradient
from ..vehicle.outputs import OUTPUTS, floor_point_name

__all__ = ["LinearModel", "SeriesBranch", "HarmonicSource", "FRF", "state_matrix",
           "check_floor_points", "support_stiffness"]


def support_stiffness(element, omega) -> np.ndarray:
    """Complex stiffness of a support at ``omega`` (rad/s): ``k + i w c`` plus a three-element
    mount's series branch ``k2 i w c2 / (k2 + i w c2)``, N/m."""
    jw = 1j * np.asarray(omega, dtype=float)
    out = element.stiffness + jw * element.damping
    if element.has_series_branch:
        jwc = jw * element.series_damping
        out = out + element.series_stiffness * jwc / (element.series_stiffness + jwc)
    return out


@dataclass
class FRF:
    """Frequency responses of a vehicle (SI, complex, on ``f_hz``), by the dense solve of the
    dynamic stiffness (three-element mounts by their complex stiffness).

    ``points``: the car-body floor points (centre, leading, trailing, then the extra points).
    ``accelerance[unit]``: (f, points) acceleration per newton of the unit's own force,
    (m/s^2)/N. ``force_transmissibility[unit]``: (f,) force the unit's two supports put into
    the car body per newton of that force (1 at 0 Hz). ``wheel_transmissibility``: (f, points,
    4) point displacement per displacement of one wheel, the others still (``-a/(w^2 z_w)``).
    ``track_transmissibility``: (f, points) the same for the track input at ``speed_kmh`` with
    the wheelbase lags, ``sum_w T_w e^{-i w t_w}`` (None without a speed); its squared modulus
    times S_z(f) is the PEM PSD.
    """

    f_hz: np.ndarray
    points: tuple
    accelerance: dict
    force_transmissibility: dict
    wheel_transmissibility: np.ndarray
    track_transmissibility: np.ndarray | None = None
    speed_kmh: float | None = None


@dataclass(frozen=True)
class SeriesBranch:
    """The series spring k2 (N/m) and damper c2 (N s/m) of one three-element support: element
    ``name``, elongation ``e = v . Z - w . z_w``."""

    name: str
    v: np.ndarray
    w: np.ndarray
    stiffness: float
    damping: float

    def complex_stiffness(self, omega) -> np.ndarray:
        """``k2 i w c2 / (k2 + i w c2)`` at the angular frequencies ``omega`` (rad/s), N/m."""
        jwc = 1j * np.asarray(omega, dtype=float) * self.damping
        return self.stiffness * jwc / (self.stiffness + jwc)


@dataclass(frozen=True)
class HarmonicSource:
    """An equipment unit's own force ``amplitude_n`` sin(2 pi ``frequency_hz`` t) on its
    bounce DOF (index ``dof``)."""

    unit: str
    dof: int
    amplitude_n: float
    frequency_hz: float


#: Reach of a rigid car body of no stated length, in bogie half spacings l_b (a 25 m coach
#: on l_b = 8.75 m reaches 1.43 l_b).
RIGID_BODY_REACH = 2.0


def check_floor_points(vehicle: Vehicle, points) -> tuple:
    """The extra floor points (m, body-local x) as floats; each finite, distinct from the
    others and, on a car body of known length, on the body (|x| <= L/2)."""
    out = []
    half = None if vehicle.car_body.length is None else 0.5 * vehicle.car_body.length
    # a rigid body of no stated length: a car body overhangs its bogie centres by less than
    # their half spacing l_b, so its floor lies within |x| <= 2 l_b
    reach = RIGID_BODY_REACH * vehicle.car_body.bogie_half_spacing
    for x in points:
        x = float(x)
        if not np.isfinite(x):
            raise InputError(f"floor point x = {x!r}: must be a finite position in m")
        if half is not None and abs(x) > half + 1e-12:
            raise InputError(f"floor point x = {x:g} m: beyond the car body's end (car_body."
                             f"length / 2 = {half:g} m)")
        if half is None and abs(x) > reach + 1e-12:
            raise InputError(f"floor point x = {x:g} m: beyond any car body of bogie half "
                             f"spacing {vehicle.car_body.bogie_half_spacing:g} m (|x| <= "
                             f"{RIGID_BODY_REACH:g} l_b = {reach:g} m; give car_body.length "
                             "for the body's own ends)")
        if floor_point_name(x) in map(floor_point_name, out):
            raise InputError(f"floor point x = {x:g} m is given twice")
        out.append(x)
    return tuple(out)


def state_matrix(M, C, K) -> np.ndarray:
    """First-order system matrix ``A = [[0, I], [-M^-1 K, -M^-1 C]]`` of ``M q'' + C q' + K q``.

    Parameters
    ----------
    M, C, K : (n, n) array_like
        Mass (kg, kg m^2), damping (N s/m) and stiffness (N/m) matrices.

    Returns
    -------
    ndarray, shape (2n, 2n)
        A for the state ``[q; q']`` (1/s and 1/s^2 blocks).
    """
    M, C, K = (np.asarray(a, dtype=float) for a in (M, C, K))
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])


@dataclass
class LinearModel:
    """Mass, damping, stiffness and input matrices of a vehicle (SI).

    Build with ``LinearModel.from_vehicle(vehicle)``. ``K_w``, ``C_w`` have one column per
    wheelset (front to back). ``points``: extra car-body floor points (body-local x, m) whose
    vertical accelerations are outputs after the five :data:`OUTPUTS`, named by
    :func:`floor_point_name`.
    """

    vehicle: Vehicle
    dofs: list
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    K_w: np.ndarray
    C_w: np.ndarray
    points: tuple = ()
    body_list: list | None = None
    branches: tuple = ()      # SeriesBranch per three-element support
    sources: tuple = ()       # HarmonicSource per unit with an excitation

    @classmethod
    def from_vehicle(cls, vehicle: Vehicle, points=()) -> "LinearModel":
        """Assemble the matrices from the vehicle's element list (docs/theory.md §1)."""
        body_list = bodies(vehicle)
        points = check_floor_points(vehicle, points)
        n = sum(2 + b.n_bending for b in body_list)
        M = np.zeros((n, n))
        C, K = np.zeros((n, n)), np.zeros((n, n))
        for b, (iz, ith, iq) in zip(body_list, dof_slices(body_list).values()):
            M[iz, iz], M[ith, ith] = b.mass, b.pitch_inertia
            if iq:   # the beam's own modal mass, damping and stiffness
                M[iq, iq] = b.bending.modal_mass()
                C[iq, iq] = b.bending.modal_damping()
                K[iq, iq] = b.bending.modal_stiffness()
        C_w, K_w = np.zeros((n, 4)), np.zeros((n, 4))
        branches = []
        for element in force_elements(vehicle):
            # Elongation e = v . Z - w . z_w; force on the DOFs = -(k e + c e') v.
            v = np.zeros(n)
            w = np.zeros(4)
            for attachment, sign in ((element.upper, +1.0), (element.lower, -1.0)):
                if attachment.is_wheel:
                    w[attachment.wheel] -= sign
                else:   # point displacement z - x theta (+ sum phi_k(x) q_k)
                    v += sign * point_gradient(body_list, attachment.body, attachment.x_m)
            K += element.stiffness * np.outer(v, v)
            C += element.damping * np.outer(v, v)
            K_w += element.stiffness * np.outer(v, w)
            C_w += element.damping * np.outer(v, w)
            if element.has_series_branch:
                branches.append(SeriesBranch(element.name, v, w, element.series_stiffness,
                                             element.series_damping))
        names = dof_names(vehicle)
        sources = tuple(HarmonicSource(unit.name, names.index(unit.dof_names[0]),
                                       unit.excitation_amplitude, unit.excitation_frequency)
                        for unit in vehicle.equipment if unit.is_source)
        return cls(vehicle, names, M, C, K, K_w, C_w, points, body_list, tuple(branches),
                   sources)

    @property
    def outputs(self) -> tuple:
        """Output names: :data:`OUTPUTS`, then the extra floor points."""
        return OUTPUTS + tuple(floor_point_name(x) for x in self.points)

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom (8 with absorber, 6 without; + bending modes)."""
        return self.M.shape[0]

    @property
    def n_states(self) -> int:
        """Length of the state vector: 2 n_dof, plus one per three-element support."""
        return 2 * self.n_dof + len(self.branches)

    def state_space(self):
        """``(A, B)`` of X' = A X + B u with X = [Z; Z'; y], u = [z_w; z_w'].

        y: the damper displacement of each three-element support (none without), first-order
        states ``y' = (k2/c2)(v . Z - w . z_w - y)`` whose force ``-k2 (v . Z - w . z_w - y) v``
        enters Z''.
        """
        n, m = self.n_dof, len(self.branches)
        Minv = np.linalg.inv(self.M)
        A = np.zeros((2 * n + m, 2 * n + m))
        A[:2 * n, :2 * n] = state_matrix(self.M, self.C, self.K)
        B = np.zeros((2 * n + m, 8))
        B[n:2 * n] = np.hstack([Minv @ self.K_w, Minv @ self.C_w])
        for j, branch in enumerate(self.branches):
            row, rate = 2 * n + j, branch.stiffness / branch.damping
            force = Minv @ (branch.stiffness * branch.v)
            A[n:2 * n, :n] -= np.outer(force, branch.v)
            A[n:2 * n, row] += force
            B[n:2 * n, :4] += np.outer(force, branch.w)
            A[row, :n] = rate * branch.v
            A[row, row] = -rate
            B[row, :4] = -rate * branch.w
        return A, B

    def force_vector(self, unit: str) -> np.ndarray:
        """Generalised force per newton on unit ``unit``'s bounce (its ``z_`` DOF), (n_dof,)."""
        for u in self.vehicle.equipment:
            if u.name == unit:
                g = np.zeros(self.n_dof)
                g[self.dofs.index(u.dof_names[0])] = 1.0
                return g
        raise InputError(f"no equipment unit '{unit}' (units: "
                         f"{', '.join(u.name for u in self.vehicle.equipment) or 'none'})")

    def support_vectors(self, unit: str) -> list:
        """``(element, v)`` of each support of unit ``unit`` (front, rear): its elongation
        (car body point minus unit point) is ``v . Z``."""
        body_list = self.body_list or bodies(self.vehicle)
        return [(element, point_gradient(body_list, "car_body", element.upper.x_m)
                 - point_gradient(body_list, unit, element.lower.x_m))
                for element in force_elements(self.vehicle) if element.unit == unit]

    def dynamic_stiffness(self, f_hz) -> np.ndarray:
        """``K + i w C - w^2 M`` plus each series branch's complex stiffness ``kappa(w) v v^T``,
        shape (len(f), n, n), complex (N/m)."""
        omega = 2 * np.pi * np.atleast_1d(np.asarray(f_hz, dtype=float))
        jw = 1j * omega[:, None, None]
        out = self.K[None] + jw * self.C[None] + (jw ** 2) * self.M[None]
        for branch in self.branches:
            out = out + branch.complex_stiffness(omega)[:, None, None] * np.outer(
                branch.v, branch.v)[None]
        return out

    def wheel_stiffness(self, f_hz) -> np.ndarray:
        """``K_w + i w C_w`` plus each series branch's ``kappa(w) v w^T``, (len(f), n, 4)."""
        omega = 2 * np.pi * np.atleast_1d(np.asarray(f_hz, dtype=float))
        out = self.K_w[None] + 1j * omega[:, None, None] * self.C_w[None]
        for branch in self.branches:
            out = out + branch.complex_stiffness(omega)[:, None, None] * np.outer(
                branch.v, branch.w)[None]
        return out

    def force_receptance(self, f_hz, unit: str, rows=None) -> np.ndarray:
        """Displacement per newton of unit ``unit``'s own force, (len(f), n_dof) complex (m/N),
        or ``rows @`` it, (len(f), r), with output rows ``rows`` (r, n_dof)."""
        g = self.force_vector(unit)
        Z = np.linalg.solve(self.dynamic_stiffness(f_hz), np.broadcast_to(
            g, (np.size(f_hz), self.n_dof))[..., None])[..., 0]
        return Z if rows is None else Z @ np.asarray(rows).T

    def output_rows(self) -> np.ndarray:
        """Rows mapping Z (or its derivatives) to :attr:`outputs`, shape (5 + points, n).

        Bounce and pitch are the rigid coordinates z_b, theta_b; centre (x = 0), leading
        (x = +l_b), trailing (x = -l_b) and the extra points are floor points
        ``z_b - x theta_b + sum_k phi_k(x) q_k``.
        """
        lb = self.vehicle.car_body.bogie_half_spacing
        body_list = self.body_list or bodies(self.vehicle)
        rows = np.zeros((len(self.outputs), self.n_dof))
        rows[0, 0] = 1.0          # bounce
        rows[1, 1] = 1.0          # pitch
        for i, x in enumerate((0.0, +lb, -lb) + tuple(self.points)):
            rows[2 + i] = point_gradient(body_list, "car_body", x)
        return rows

    def receptance(self, f_hz, method: str = "solve", rows=None) -> np.ndarray:
        """Displacement response per unit wheel input, shape (len(f), n_dof, 4), complex.

        ``H(w) = (K - w^2 M + i w C)^-1 (K_w + i w C_w)`` in m/m (rad/m for pitch DOFs).
        ``method="solve"``: one batched linear solve over frequency (the reference);
        ``"modal"``: the same by modal superposition of the state-space eigen-decomposition
        A = V diag(lambda) V^-1, ``H = sum_k V_k (V^-1 B)_k(w) / (i w - lambda_k)`` (no solve
        per frequency; agrees to round-off for a non-defective model, several times faster on
        long grids). ``rows``: optional (r, n_dof) output rows c; then ``c H(w)``, shape
        (len(f), r, 4), is returned (the modal route contracts them before the frequency sum).
        """
        omega = 2 * np.pi * np.atleast_1d(np.asarray(f_hz, dtype=float))
        if method == "solve":
            H = np.linalg.solve(self.dynamic_stiffness(f_hz), self.wheel_stiffness(f_hz))
            return H if rows is None else np.asarray(rows) @ H
        if method != "modal":
            raise ValueError(f"receptance method '{method}': use 'solve' or 'modal'")
        n = self.n_dof
        A, B = self.state_space()
        lam, V = np.linalg.eig(A)
        ns = A.shape[0]                                     # 2n, plus the series states
        WB = np.linalg.solve(V, B)                          # (ns, 8): [per z_w | per z_w']
        RV = V[:n] if rows is None else np.asarray(rows) @ V[:n]   # (r, ns)
        r = RV.shape[0]
        G = 1.0 / (1j * omega[:, None] - lam[None, :])     # (f, ns) modal transfer functions
        # u = [z_w; i w z_w]: per wheel, modal input WB[:, :4] + i w WB[:, 4:]
        P_disp = (RV[:, :, None] * WB[None, :, :4]).transpose(1, 0, 2).reshape(ns, r * 4)
        P_rate = (RV[:, :, None] * WB[None, :, 4:]).transpose(1, 0, 2).reshape(ns, r * 4)
        return (G @ P_disp + 1j * omega[:, None] * (G @ P_rate)).reshape(len(omega), r, 4)

    def frf(self, f_hz, speed_kmh: float | None = None) -> FRF:
        """The :class:`FRF` of this model on the grid ``f_hz`` (Hz): each unit's accelerance
        and force transmissibility, the single-wheel and, at ``speed_kmh``, the track
        transmissibility of the car-body floor points."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        omega = 2 * np.pi * f
        rows = self.output_rows()[2:]
        points = self.outputs[2:]
        dynamic = self.dynamic_stiffness(f)
        wheel = rows @ np.linalg.solve(dynamic, self.wheel_stiffness(f))      # (f, p, 4)
        accelerance, transmitted = {}, {}
        for unit in self.vehicle.equipment:
            g = np.broadcast_to(self.force_vector(unit.name), (f.size, self.n_dof))
            Z = np.linalg.solve(dynamic, g[..., None])[..., 0]                # (f, n)
            accelerance[unit.name] = -(omega ** 2)[:, None] * (Z @ rows.T)
            force = np.zeros(f.size, dtype=complex)
            for element, v in self.support_vectors(unit.name):
                # on the body: -kappa e, e = body - unit
                force -= support_stiffness(element, omega) * (Z @ v)
            transmitted[unit.name] = force
        track = None
        if speed_kmh is not None:
            lags = np.asarray(self.vehicle.wheel_lags_m) / (float(speed_kmh) / 3.6)
            track = np.einsum("fpw,fw->fp", wheel, np.exp(-1j * omega[:, None] * lags[None]))
        return FRF(f, points, accelerance, transmitted, wheel, track,
                   None if speed_kmh is None else float(speed_kmh))

    def static_response(self, wheel_displacements) -> np.ndarray:
        """Static Z for constant wheel displacements z_w (m): K Z = K_w z_w."""
        return np.linalg.solve(self.K, self.K_w @ np.asarray(wheel_displacements, dtype=float))
