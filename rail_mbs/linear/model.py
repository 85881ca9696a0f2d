"""Linear vertical vehicle model assembled from the element list (docs/theory.md §1).

``M Z'' + C Z' + K Z = K_w z_w + C_w z_w'``, Z in the public DOF order, z_w the four wheelset
inputs (front to back). State space: X = [Z; Z'], X' = A X + B u, u = [z_w; z_w'].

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

__all__ = ["LinearModel", "state_matrix", "check_floor_points"]


def check_floor_points(vehicle: Vehicle, points) -> tuple:
    """The extra floor points (m, body-local x) as floats; each finite, distinct from the
    others and, on a car body of known length, on the body (|x| <= L/2)."""
    out = []
    half = None if vehicle.car_body.length is None else 0.5 * vehicle.car_body.length
    for x in points:
        x = float(x)
        if not np.isfinite(x):
            raise InputError(f"floor point x = {x!r}: must be a finite position in m")
        if half is not None and abs(x) > half + 1e-12:
            raise InputError(f"floor point x = {x:g} m: beyond the car body's end (car_body."
                             f"length / 2 = {half:g} m)")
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
        return cls(vehicle, dof_names(vehicle), M, C, K, K_w, C_w, points, body_list)

    @property
    def outputs(self) -> tuple:
        """Output names: :data:`OUTPUTS`, then the extra floor points."""
        return OUTPUTS + tuple(floor_point_name(x) for x in self.points)

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom (8 with absorber, 6 without; + bending modes)."""
        return self.M.shape[0]

    def state_space(self):
        """``(A, B)`` of X' = A X + B u with X = [Z; Z'], u = [z_w; z_w']."""
        n = self.n_dof
        Minv = np.linalg.inv(self.M)
        A = state_matrix(self.M, self.C, self.K)
        B = np.block([[np.zeros((n, 8))], [Minv @ self.K_w, Minv @ self.C_w]])
        return A, B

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
            jw = 1j * omega[:, None, None]
            dynamic = self.K[None] + jw * self.C[None] + (jw ** 2) * self.M[None]
            rhs = self.K_w[None] + jw * self.C_w[None]
            H = np.linalg.solve(dynamic, rhs)
            return H if rows is None else np.asarray(rows) @ H
        if method != "modal":
            raise ValueError(f"receptance method '{method}': use 'solve' or 'modal'")
        n = self.n_dof
        A, B = self.state_space()
        lam, V = np.linalg.eig(A)
        WB = np.linalg.solve(V, B)                          # (2n, 8): [per z_w | per z_w']
        RV = V[:n] if rows is None else np.asarray(rows) @ V[:n]   # (r, 2n)
        r = RV.shape[0]
        G = 1.0 / (1j * omega[:, None] - lam[None, :])     # (f, 2n) modal transfer functions
        # u = [z_w; i w z_w]: per wheel, modal input WB[:, :4] + i w WB[:, 4:]
        P_disp = (RV[:, :, None] * WB[None, :, :4]).transpose(1, 0, 2).reshape(2 * n, r * 4)
        P_rate = (RV[:, :, None] * WB[None, :, 4:]).transpose(1, 0, 2).reshape(2 * n, r * 4)
        return (G @ P_disp + 1j * omega[:, None] * (G @ P_rate)).reshape(len(omega), r, 4)

    def static_response(self, wheel_displacements) -> np.ndarray:
        """Static Z for constant wheel displacements z_w (m): K Z = K_w z_w."""
        return np.linalg.solve(self.K, self.K_w @ np.asarray(wheel_displacements, dtype=float))
