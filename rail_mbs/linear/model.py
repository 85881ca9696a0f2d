"""Linear vertical vehicle model assembled from the element list (SPEC §1).

``M Z'' + C Z' + K Z = K_w z_w + C_w z_w'``, Z in the public DOF order, z_w the four wheelset
inputs (front to back). State space: X = [Z; Z'], X' = A X + B u, u = [z_w; z_w'].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..vehicle.elements import bodies, dof_names, force_elements
from ..vehicle.definition import Vehicle

__all__ = ["LinearModel", "OUTPUTS", "OUTPUT_UNITS", "state_matrix"]

# Car-body outputs: bounce z_b'', pitch th_b'', and the vertical acceleration at x = 0, +l_b, -l_b.
OUTPUTS = ("bounce", "pitch", "centre", "leading", "trailing")
OUTPUT_UNITS = {"bounce": "m/s^2", "pitch": "rad/s^2", "centre": "m/s^2", "leading": "m/s^2",
                "trailing": "m/s^2"}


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
    wheelset (front to back).
    """

    vehicle: Vehicle
    dofs: list
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    K_w: np.ndarray
    C_w: np.ndarray

    @classmethod
    def from_vehicle(cls, vehicle: Vehicle) -> "LinearModel":
        """Assemble the matrices from the vehicle's element list (SPEC §1)."""
        body_list = bodies(vehicle)
        index = {b.name: i for i, b in enumerate(body_list)}
        n = 2 * len(body_list)
        M = np.zeros((n, n))
        for i, b in enumerate(body_list):
            M[2 * i, 2 * i] = b.mass
            M[2 * i + 1, 2 * i + 1] = b.pitch_inertia
        C, K = np.zeros((n, n)), np.zeros((n, n))
        C_w, K_w = np.zeros((n, 4)), np.zeros((n, 4))
        for element in force_elements(vehicle):
            # Elongation e = v . Z - w . z_w; force on the DOFs = -(k e + c e') v.
            v = np.zeros(n)
            w = np.zeros(4)
            for attachment, sign in ((element.upper, +1.0), (element.lower, -1.0)):
                if attachment.is_wheel:
                    w[attachment.wheel] -= sign
                else:
                    i = index[attachment.body]
                    v[2 * i] += sign
                    v[2 * i + 1] += -sign * attachment.x_m  # point displacement z - x*theta
            K += element.stiffness * np.outer(v, v)
            C += element.damping * np.outer(v, v)
            K_w += element.stiffness * np.outer(v, w)
            C_w += element.damping * np.outer(v, w)
        return cls(vehicle, dof_names(vehicle), M, C, K, K_w, C_w)

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom (8 with absorber, 6 without)."""
        return self.M.shape[0]

    def state_space(self):
        """``(A, B)`` of X' = A X + B u with X = [Z; Z'], u = [z_w; z_w']."""
        n = self.n_dof
        Minv = np.linalg.inv(self.M)
        A = state_matrix(self.M, self.C, self.K)
        B = np.block([[np.zeros((n, 8))], [Minv @ self.K_w, Minv @ self.C_w]])
        return A, B

    def output_rows(self) -> np.ndarray:
        """Rows mapping Z (or its derivatives) to the five :data:`OUTPUTS`, shape (5, n)."""
        lb = self.vehicle.car_body.bogie_half_spacing
        rows = np.zeros((len(OUTPUTS), self.n_dof))
        rows[0, 0] = 1.0          # bounce
        rows[1, 1] = 1.0          # pitch
        rows[2, 0] = 1.0          # centre, x = 0
        rows[3, :2] = (1.0, -lb)  # above the leading bogie, x = +l_b
        rows[4, :2] = (1.0, +lb)  # above the trailing bogie, x = -l_b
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
