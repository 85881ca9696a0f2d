"""Covariance (Lyapunov) route to the weighted RMS and the Sperling index (docs/theory.md §4).

The whole chain is one linear state-space model driven by unit-intensity white noise w:

    w -> track shaping filter (German spectrum at speed V: z_w1)
      -> wheel time lags (cascaded Pade sections: z_w2..z_w4 and their rates)
      -> vehicle (X' = A X + B u, u = [z_w; z_w'])
      -> output point acceleration (a combination of states: no feed-through from w)
      -> weighting filter (Sperling B(s) or W_b(s)) -> y

and ``var(y) = C P C^T`` with ``A P + P A^T + B B^T = 0``. With unit intensity, the one-sided
PSD of an output is ``2 |H(i w)|^2`` per Hz, so the shaping filter ``g/((s+a)(s+b))`` with
``a = V Omega_r``, ``b = V Omega_c``, ``g^2 = pi A_v Omega_c^2 V^3`` reproduces
``S_z(f) = (2 pi / V) S(2 pi f / V)`` exactly.

The rational German spectrum has no wavelength band; the route therefore integrates the spectrum
over all wavelengths, while the spectral route honours the band. For the default band (1–500 m)
and the Sperling weighting the difference is far below the 0.01 agreement asked of the two
routes (the weighting and the vehicle remove what lies outside the band).

An equipment unit's own harmonic force F sin(w t) is deterministic: its weighted variance
``|W(iw) a(iw)|^2 F^2 / 2`` is added to the Lyapunov one, with the acceleration per newton
``a(iw)`` from the same state space, ``(iw I - A)^-1 b``, and W(iw) from the weighting's
state-space realisation (:func:`harmonic_line_variances`), not from the spectral route's
closed-form weighting.

Delays: e^{-sT} is approximated by ``n_sections`` cascaded [order/order] Pade sections of
T/n_sections each (a single high-order Pade is numerically ill-conditioned). Default: order 4,
sections of at most 0.04 s; at 200–400 km/h the Sperling indices then agree with order 2 at
0.02 s and order 5 at 0.05 s to 1e-4 (checked in tests/test_covariance.py), i.e. converged.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np
from scipy import linalg

from ..errors import InputError
from ..ride.indices import sperling_from_sigma, weighting_sections
from ..vehicle.outputs import POINTS
from .model import LinearModel
from .pem import wheel_time_lags

__all__ = ["CovarianceResult", "pade_delay", "track_shaping_filter", "weighted_variance",
           "sperling_covariance", "harmonic_line_variances"]


@dataclass
class CovarianceResult:
    """Weighted RMS per output from the Lyapunov solution, with the Pade set-up used."""

    weighted_rms: dict           # output -> sigma_w (m/s^2 weighted)
    sperling: dict               # output -> W_z (only for the Sperling weighting)
    pade_order: int
    pade_section_delay_s: float  # s, the longest delay one Pade section represents (the cap)
    n_states: int


def tf_to_ss(num, den):
    """Controllable canonical state-space ``(A, B, C, D)`` of a proper SISO transfer function.

    ``num`` and ``den`` are polynomial coefficients in s, highest power first (the convention
    of :func:`scipy.signal.tf2ss`, whose realisation this is; written here so that the
    frequency-domain routes do not import :mod:`scipy.signal`).
    """
    den = np.trim_zeros(np.atleast_1d(np.asarray(den, dtype=float)), "f")
    num = np.trim_zeros(np.atleast_1d(np.asarray(num, dtype=float)), "f")
    n = den.size - 1
    if num.size > den.size:
        raise ValueError("tf_to_ss: improper transfer function (numerator of higher order)")
    num = np.concatenate([np.zeros(den.size - num.size), num]) / den[0]
    den = den / den[0]
    d = num[0]
    if n == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[d]])
    A = np.zeros((n, n))
    A[0, :] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    C = (num[1:] - d * den[1:]).reshape(1, n)
    return A, B, C, np.array([[d]])


def pade_delay(delay_s: float, order: int = 2):
    """State-space ``(A, B, C, D)`` of the [order/order] Pade approximant of ``exp(-s T)``.

    Realised for a unit delay and then time-scaled (A/T, B/T): a companion form built directly
    from the coefficients T^k would span many orders of magnitude and ruin the Lyapunov solve.
    """
    if delay_s <= 0:
        return (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)))
    c = [factorial(2 * order - k) * factorial(order) /
         (factorial(2 * order) * factorial(k) * factorial(order - k)) for k in range(order + 1)]
    den = np.array([c[k] for k in range(order, -1, -1)])
    num = np.array([(-1) ** k * c[k] for k in range(order, -1, -1)])
    A, B, C, D = tf_to_ss(num, den)
    return A / delay_s, B / delay_s, C, D


def _cascade(blocks):
    """Series connection of SISO state-space blocks (first block first)."""
    A, B, C, D = blocks[0]
    for A2, B2, C2, D2 in blocks[1:]:
        n1, n2 = A.shape[0], A2.shape[0]
        A = np.block([[A, np.zeros((n1, n2))], [B2 @ C, A2]])
        B = np.vstack([B, B2 @ D])
        C = np.hstack([D2 @ C, C2])
        D = D2 @ D
    return A, B, C, D


def track_shaping_filter(spectrum, speed_m_s: float):
    """``(A, B, C_z, C_zdot)`` of the filter whose output under unit white noise is z_w1.

    Only the rational German spectrum (kind ``"german"``) has this exact form.
    """
    if getattr(spectrum, "kind", None) != "german":
        raise InputError(f"spectrum '{spectrum.name}': the covariance route needs the rational "
                         "German spectrum (kind 'german'); use the spectral route for others")
    k = spectrum.constants
    a, b = speed_m_s * k["omega_r"], speed_m_s * k["omega_c"]
    gain = np.sqrt(np.pi * k["A_v"] * k["omega_c"] ** 2 * speed_m_s ** 3)
    # controllable canonical form of g / (s^2 + (a+b) s + a b): states [x, x'], z = g x
    A = np.array([[0.0, 1.0], [-a * b, -(a + b)]])
    B = np.array([[0.0], [1.0]])
    C_z = np.array([[gain, 0.0]])
    C_zdot = np.array([[0.0, gain]])  # relative degree 2: z' has no feed-through from w
    return A, B, C_z, C_zdot


def _weighting_ss(weighting: str):
    """State space of a weighting filter, cascaded section by section (the expanded degree-8
    W_b polynomial would be badly scaled)."""
    if weighting not in ("sperling", "wb"):
        raise InputError(f"weighting '{weighting}': must be 'sperling' or 'wb'")
    blocks = []
    for num, den in weighting_sections(weighting):
        if len(np.trim_zeros(np.asarray(den, float), "f")) == 1:  # a static gain: no state
            blocks.append((np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                           np.array([[num[-1] / den[-1]]])))
        else:
            blocks.append(tf_to_ss(num, den))
    return _cascade(blocks)


def weighted_variance(model: LinearModel, spectrum, speed_m_s: float, weighting: str = "sperling",
                      pade_order: int = 4, section_delay_s: float = 0.04,
                      outputs=POINTS) -> CovarianceResult:
    """Variance of the weighted acceleration at each output by the Lyapunov equation.

    Parameters
    ----------
    model : linear vehicle model.
    spectrum : German (rational) spectrum, vertical.
    speed_m_s : speed in m/s.
    weighting : "sperling" (B(s), docs/theory.md §4) or "wb" (EN 12299 W_b).
    pade_order, section_delay_s : each wheel lag is a cascade of ceil(T/section_delay_s)
        [pade_order/pade_order] sections (section_delay_s in s).
    outputs : names of ``model.outputs`` to evaluate (:data:`rail_mbs.linear.model.OUTPUTS` and the
        model's extra floor points).

    Returns
    -------
    CovarianceResult
        ``weighted_rms`` in m/s^2 (rad/s^2 for pitch); ``sperling`` filled for the Sperling
        weighting only.
    """
    A_f, B_f, Cz_f, Czd_f = track_shaping_filter(spectrum, speed_m_s)
    lags = wheel_time_lags(model, speed_m_s)
    # The lag chain: wheel i+1 = delay(lags[i+1]-lags[i]) of wheel i (shares states).
    # Each chain element maps z_i -> z_{i+1}; z_{i+1}' = C A x + C B z_i + D z_i'.
    # Build the global A incrementally: states = [filter, delay_1, delay_2, delay_3]
    z_rows = [Cz_f]          # z_w1 = Cz_f x_f (as a row over the states built so far)
    zd_rows = [Czd_f]
    A_big, B_big = A_f.copy(), B_f.copy()
    for i in range(1, 4):
        T = lags[i] - lags[i - 1]
        n_sec = max(1, int(np.ceil(T / section_delay_s)))
        Ad, Bd, Cd, Dd = _cascade([pade_delay(T / n_sec, pade_order)] * n_sec)
        n_old, n_d = A_big.shape[0], Ad.shape[0]
        z_prev = np.hstack([z_rows[-1], np.zeros((1, n_old - z_rows[-1].shape[1]))])
        zd_prev = np.hstack([zd_rows[-1], np.zeros((1, n_old - zd_rows[-1].shape[1]))])
        # x_d' = Ad x_d + Bd z_prev
        A_big = np.block([[A_big, np.zeros((n_old, n_d))], [Bd @ z_prev, Ad]])
        B_big = np.vstack([B_big, np.zeros((n_d, 1))])
        z_new = np.hstack([Dd @ z_prev, Cd])
        zd_new = np.hstack([Dd @ zd_prev + Cd @ Bd @ z_prev, Cd @ Ad])
        z_rows.append(z_new)
        zd_rows.append(zd_new)
    n_in = A_big.shape[0]
    pad = lambda row: np.hstack([row, np.zeros((1, n_in - row.shape[1]))])  # noqa: E731
    U = np.vstack([pad(r) for r in z_rows] + [pad(r) for r in zd_rows])   # u = U x_in
    A_v, B_v = model.state_space()
    n = model.n_dof
    n_v = A_v.shape[0]
    A_chain = np.block([[A_big, np.zeros((n_in, n_v))], [B_v @ U, A_v]])
    B_chain = np.vstack([B_big, np.zeros((n_v, 1))])
    # Acceleration rows: second half of X' = A_v X + B_v U x_in.
    rows = model.output_rows()
    index = {name: i for i, name in enumerate(model.outputs)}
    unknown = [name for name in outputs if name not in index]
    if unknown:
        raise InputError(f"output(s) {', '.join(unknown)}: not outputs of this model (have "
                         f"{', '.join(model.outputs)})")
    acc_rows = {name: np.hstack([rows[index[name]] @ (B_v @ U)[n:2 * n],
                                 rows[index[name]] @ A_v[n:2 * n]])
                for name in outputs}
    lines = harmonic_line_variances(model, weighting, outputs)
    Aw, Bw, Cw, Dw = _weighting_ss(weighting)
    if np.any(Dw):
        raise AssertionError("weighting filters here are strictly proper")
    variances, sperling = {}, {}
    n_c, n_w = A_chain.shape[0], Aw.shape[0]
    B_all = np.vstack([B_chain, np.zeros((n_w, 1))])
    C_all = np.hstack([np.zeros((1, n_c)), Cw])
    for name in outputs:
        A_all = np.block([[A_chain, np.zeros((n_c, n_w))], [Bw @ acc_rows[name][None, :], Aw]])
        P = linalg.solve_continuous_lyapunov(A_all, -B_all @ B_all.T)
        variance = (C_all @ P @ C_all.T).item()
        if model.sources:
            variance += lines[name]
        sigma = float(np.sqrt(max(variance, 0.0)))
        variances[name] = sigma
        if weighting == "sperling":
            sperling[name] = sperling_from_sigma(sigma)
    return CovarianceResult(variances, sperling, pade_order, section_delay_s, n_c + n_w)


def harmonic_line_variances(model: LinearModel, weighting: str, outputs) -> dict:
    """Weighted variance (m/s^2)^2 of the units' own harmonic forces at each output, summed
    over the sources: ``|W(iw) r (A (iw I - A)^-1 b + b)_acc|^2 F^2 / 2`` per source, with b the
    force's input column of the state space and W(iw) the weighting's realisation."""
    A_v, _ = model.state_space()
    n = model.n_dof
    rows = model.output_rows()
    index = {name: i for i, name in enumerate(model.outputs)}
    Aw, Bw, Cw, Dw = _weighting_ss(weighting)
    out = dict.fromkeys(outputs, 0.0)
    Minv = np.linalg.inv(model.M)
    for source in model.sources:
        jw = 2j * np.pi * source.frequency_hz
        b = np.zeros(A_v.shape[0])
        b[n:2 * n] = Minv @ model.force_vector(source.unit)
        X = np.linalg.solve(jw * np.eye(A_v.shape[0]) - A_v, b)
        acceleration = rows @ (jw * X)[n:2 * n]           # per newton, each output
        W = (Cw @ np.linalg.solve(jw * np.eye(Aw.shape[0]) - Aw, Bw) + Dw).item()
        for name in outputs:
            out[name] += 0.5 * abs(W * acceleration[index[name]]) ** 2 * source.amplitude_n ** 2
    return out


def sperling_covariance(model: LinearModel, spectrum, speed_m_s: float,
                        **kw) -> CovarianceResult:
    """Sperling index W_z at centre / leading / trailing by the covariance route."""
    return weighted_variance(model, spectrum, speed_m_s, weighting="sperling", **kw)
