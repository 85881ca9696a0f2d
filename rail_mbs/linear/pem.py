"""Pseudo excitation method (docs/theory.md §3): car-body acceleration PSDs of the linear model.

For a stationary, fully coherent track input with wheel time lags t_i, the pseudo excitation
``z_w(w) = sqrt(S_z(f)) [exp(-i w t_1) ... exp(-i w t_4)]`` gives the response Z(w) = H(w) z_w,
and the one-sided output PSD is ``|w^2 c Z|^2`` — equal to ``c H S_in H^H c^T``. All frequencies
are evaluated in one batched solve; the receptance H does not depend on speed, so a speed sweep
re-uses it.

An equipment unit's own harmonic force F sin(2 pi f t) (:attr:`LinearModel.sources`) is a
deterministic line beside the PSD: amplitude ``w^2 |c H_F(w)| F`` at each output, with H_F the
displacement per newton on the unit's bounce (:func:`harmonic_lines`); it does not depend on
speed.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..ride.psd import HarmonicLine, PSDResult
from ..scenario import check_speed_kmh
from ..track.spectra import Spectrum, load_spectrum
from ..units import kmh
from ..vehicle.definition import Vehicle
from .model import LinearModel

__all__ = ["default_frequency_grid", "wheel_time_lags", "pem_psd", "pem_psd_speeds",
           "output_receptance", "output_acceleration_response", "harmonic_lines",
           "kmh"]


def default_frequency_grid(f_min: float = 0.1, f_max: float = 40.0, fine_step: float = 0.005,
                           coarse_step: float = 0.02, f_fine_max: float = 5.0) -> np.ndarray:
    """docs/theory.md §3 grid in Hz: ``fine_step`` up to ``f_fine_max`` (narrow car-body peaks), then coarse."""
    fine = np.arange(f_min, f_fine_max, fine_step)
    coarse = np.arange(f_fine_max, f_max + 0.5 * coarse_step, coarse_step)
    return np.concatenate([fine, coarse])


def wheel_time_lags(model: LinearModel, speed_m_s: float) -> np.ndarray:
    """t_i = (x_w1 - x_wi)/V in s, front to back."""
    return np.asarray(model.vehicle.wheel_lags_m) / speed_m_s


def output_receptance(model: LinearModel, f_hz) -> np.ndarray:
    """Acceleration of each output per unit displacement of each wheel, (len(f), r, 4) with
    r = ``len(model.outputs)`` (5 plus the model's extra floor points).

    ``-w^2 c H(w)`` in (m/s^2)/m (pitch (rad/s^2)/m), by the modal route of
    :meth:`LinearModel.receptance` with the output rows c contracted first: two small matrix
    products instead of a linear solve per frequency (equal to ``method="solve"`` to
    round-off; tests/test_pem.py checks it against the cross-spectral route). It does not
    depend on speed: a speed sweep computes it once.
    """
    f_hz = np.atleast_1d(np.asarray(f_hz, dtype=float))
    H = model.receptance(f_hz, method="modal", rows=model.output_rows())
    return -((2 * np.pi * f_hz) ** 2)[:, None, None] * H


def output_acceleration_response(model: LinearModel, f_hz, speed_m_s: float,
                                 receptance=None) -> np.ndarray:
    """Acceleration of each output per unit (sqrt-PSD) pseudo excitation, (len(f), r), complex.

    ``-w^2 c H(w) e(w)`` with e the lag phasors; multiply by sqrt(S_z) for the pseudo response.
    ``receptance``: a precomputed :func:`output_receptance` on the same grid.
    """
    f_hz = np.atleast_1d(np.asarray(f_hz, dtype=float))
    omega = 2 * np.pi * f_hz
    Ha = output_receptance(model, f_hz) if receptance is None else receptance
    phasors = np.exp(-1j * omega[:, None] * wheel_time_lags(model, speed_m_s)[None, :])
    return np.einsum("fow,fw->fo", Ha, phasors)


def harmonic_lines(model: LinearModel) -> tuple:
    """The :class:`HarmonicLine` of each unit's own force in ``model.outputs``: acceleration
    amplitude ``w^2 |c H_F(w)| F`` at the force's frequency (m/s², pitch rad/s²)."""
    rows = model.output_rows()
    out = []
    for source in model.sources:
        omega = 2 * np.pi * source.frequency_hz
        H = model.force_receptance([source.frequency_hz], source.unit, rows)[0]
        amplitude = omega ** 2 * np.abs(H) * source.amplitude_n
        out.append(HarmonicLine(source.unit, float(source.frequency_hz),
                                {name: float(a) for name, a in zip(model.outputs, amplitude)}))
    return tuple(out)


def pem_psd(model: LinearModel, spectrum, speed_kmh, f_hz=None, receptance=None,
            label: str = ""):
    """One-sided acceleration PSDs of the car-body outputs (``model.outputs``) at a speed, or
    at each of several speeds (one receptance solve for all).

    Parameters
    ----------
    model : the linear vehicle model (a :class:`Vehicle` is taken as
        ``LinearModel.from_vehicle(vehicle)``).
    spectrum : a :class:`rail_mbs.track.spectra.Spectrum` (or its name); its temporal PSD
        ``S_z(f, V)`` (m^2/Hz, zero outside its wavelength band) drives all four wheelsets
        with their time lags.
    speed_kmh : vehicle speed in km/h (0 < v <= 1000), or a sequence of speeds.
    f_hz : frequency grid in Hz, finite and >= 0 (default :func:`default_frequency_grid`).
    receptance : optional precomputed :func:`output_receptance` on ``f_hz``.

    Returns
    -------
    PSDResult with (m/s^2)^2/Hz for bounce/centre/leading/trailing (and the extra floor
    points) and (rad/s^2)^2/Hz for pitch; ``lines``: the units' own harmonic lines
    (:func:`harmonic_lines`), beside the PSD. For a sequence of speeds, a list of them in
    its order.
    """
    if np.ndim(speed_kmh):   # several speeds: one receptance solve for all
        model, spectrum, _, f_hz = _pem_arguments(model, spectrum, 1.0, f_hz)
        Ha = output_receptance(model, f_hz) if receptance is None else receptance
        return [pem_psd(model, spectrum, float(v), f_hz, Ha, label)
                for v in np.ravel(speed_kmh)]
    model, spectrum, speed_kmh, f_hz = _pem_arguments(model, spectrum, speed_kmh, f_hz)
    speed = kmh(speed_kmh)
    response = output_acceleration_response(model, f_hz, speed, receptance)
    s_z = spectrum.temporal_psd(f_hz, speed)
    psd = np.abs(response) ** 2 * s_z[:, None]
    return PSDResult(f_hz, {name: psd[:, i] for i, name in enumerate(model.outputs)},
                     speed_kmh=float(speed_kmh), spectrum=spectrum.name,
                     label=label or f"PEM {speed_kmh:g} km/h",
                     meta={"vehicle": model.vehicle.name, "vehicle_digest": model.vehicle.digest},
                     lines=harmonic_lines(model))


def _pem_arguments(model, spectrum, speed_kmh, f_hz):
    """The PEM's arguments checked (and a vehicle or spectrum name taken for what it names):
    a :class:`TypeError` or :class:`InputError` naming the argument and what it takes."""
    if isinstance(model, Vehicle):
        model = LinearModel.from_vehicle(model)
    if not isinstance(model, LinearModel):
        raise TypeError(f"model must be a LinearModel (or a Vehicle), got "
                        f"{type(model).__name__}")
    if isinstance(spectrum, str):
        spectrum = load_spectrum(spectrum)
    if not isinstance(spectrum, Spectrum):
        raise TypeError(f"spectrum must be a Spectrum or a spectrum name, got "
                        f"{type(spectrum).__name__}")
    speed_kmh = check_speed_kmh(speed_kmh)
    if f_hz is None:
        return model, spectrum, speed_kmh, default_frequency_grid()
    try:
        f_hz = np.asarray(f_hz, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"f_hz must be an array of frequencies in Hz, got {f_hz!r}") from None
    if f_hz.ndim != 1 or f_hz.size == 0 or not np.all(np.isfinite(f_hz)) or np.any(f_hz < 0):
        raise InputError(f"f_hz must be a non-empty 1-D array of finite frequencies >= 0 Hz, "
                         f"got {np.array2string(np.ravel(f_hz)[:6], precision=4)}"
                         + (" ..." if f_hz.size > 6 else ""))
    return model, spectrum, speed_kmh, f_hz


def pem_psd_speeds(model: LinearModel, spectrum, speeds_kmh, f_hz=None) -> list[PSDResult]:
    """:func:`pem_psd` at several speeds, sharing one batched receptance solve."""
    model, spectrum, _, f_hz = _pem_arguments(model, spectrum, 1.0, f_hz)
    Ha = output_receptance(model, f_hz)
    return [pem_psd(model, spectrum, v, f_hz, receptance=Ha) for v in speeds_kmh]
