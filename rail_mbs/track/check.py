"""Verification of track profiles against their spectrum, and the paper's Fig. 4.

Analysis functions take arrays/objects and return arrays or small result objects; the plot
functions build a matplotlib figure from them (the caller saves it, e.g. with
:func:`rail_mbs.io.save_figure`).

- :func:`estimate_spatial_psd` - Welch estimate of S_Ω from a profile.
- :func:`band_ratios` - octave-band ratios of the estimated to the target PSD.
- :func:`rms_check` - the profile's RMS beside sqrt(band_variance()) of its spectrum.
- :func:`plot_check` - estimated vs target PSD and the band ratios (``rail-mbs track check``).
- :func:`plot_fig4` - spatial spectrum and temporal spectrum at 350 km/h (paper Fig. 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..checks import positive
from ..errors import ProfileError
from ..plotting import new_figure
from .profile import TrackProfile
from .spectra import Spectrum, load_spectrum

__all__ = [
    "estimate_spatial_psd",
    "band_ratios",
    "rms_check",
    "OctaveBandRatios",
    "RmsCheck",
    "octave_band_edges",
    "plot_check",
    "plot_fig4",
    "MIN_RELIABLE_LINES",
]

#: A band whose Welch estimate has fewer spectral lines than this is flagged unreliable.
MIN_RELIABLE_LINES = 8

_TWO_PI = 2.0 * math.pi


def _record(profile: TrackProfile, start_m: float | None) -> tuple[np.ndarray, float]:
    i0, start = profile._start_index(start_m)
    z = profile.z_m[i0:]
    if z.size < 16:
        raise ProfileError(f"profile {profile.source!r}: fewer than 16 points after x = {start:g} m "
                           f"(length {profile.length_m:g} m)")
    return z, i0 * profile.dx_m


def _nperseg(n_points: int, segment_m: float, dx_m: float) -> int:
    """Welch segment length in points for ``segment_m`` (m): at least 16, at most the record."""
    return int(min(n_points, max(16, round(segment_m / dx_m))))


def estimate_spatial_psd(profile: TrackProfile, segment_m: float | None = None,
                         start_m: float | None = None, detrend: str | bool = "linear"):
    """Welch estimate of the one-sided spatial PSD S_Ω of a profile.

    Parameters
    ----------
    profile : TrackProfile
        The profile (z in m on a grid of step dx in m).
    segment_m : float, optional
        Welch segment length, m. Default: a quarter of the analysed record (7 half-overlapping
        segments). The frequency resolution is 2π/segment_m rad/m.
    start_m : float, optional
        Skip the record before this position, m. Default: the profile's fade-in length.
    detrend : {"linear", "constant", False}, default "linear"
        Per-segment detrending (as :func:`scipy.signal.welch`).

    Returns
    -------
    omega : ndarray
        Angular spatial frequency Ω, rad/m.
    S_omega : ndarray
        PSD estimate, m²/(rad/m) (Hann window, 50 % overlap, density scaling).
    """
    z, _ = _record(profile, start_m)
    record_m = z.size * profile.dx_m
    segment = record_m / 4.0 if segment_m is None else float(segment_m)
    if not segment > 0:
        raise ProfileError(f"segment_m must be positive, got {segment_m!r}")
    nperseg = _nperseg(z.size, segment, profile.dx_m)
    import scipy.signal  # only here: the Welch check is the one user of scipy.signal

    n, S_n = scipy.signal.welch(z, fs=1.0 / profile.dx_m, window="hann", nperseg=nperseg,
                                noverlap=nperseg // 2, detrend=detrend, scaling="density")
    return _TWO_PI * n, S_n / _TWO_PI


def octave_band_edges(omega_min: float, omega_max: float) -> np.ndarray:
    """Edges of octave bands from ``omega_min`` upwards, the last one ending at ``omega_max``.

    A last partial band shorter than a quarter octave is merged into the band below it.
    Units are those of the input (rad/m).
    """
    n_octaves = math.log2(omega_max / omega_min)
    n_full = int(math.floor(n_octaves + 1e-9))
    edges = list(omega_min * 2.0 ** np.arange(n_full + 1))
    if n_octaves - n_full > 0.25 or n_full == 0:
        edges.append(omega_max)
    else:
        edges[-1] = omega_max
    return np.asarray(edges)


@dataclass
class OctaveBandRatios:
    """Octave-band comparison of an estimated PSD with its target.

    Attributes
    ----------
    omega_low, omega_high : ndarray
        Band edges, rad/m.
    ratio : ndarray
        Σ S_est / Σ S_target over the Welch lines in each band (a power ratio, 1 = match).
    n_lines : ndarray of int
        Number of Welch lines in each band.
    estimated_variance, target_variance : ndarray
        Variance in each band, m²: the estimate Σ S_est ΔΩ and the exact integral of the target.
    segment_m : float
        Welch segment length used, m.
    """

    omega_low: np.ndarray
    omega_high: np.ndarray
    ratio: np.ndarray
    n_lines: np.ndarray
    estimated_variance: np.ndarray
    target_variance: np.ndarray
    segment_m: float

    @property
    def lambda_long_m(self) -> np.ndarray:
        """Longest wavelength of each band, m."""
        return _TWO_PI / self.omega_low

    @property
    def lambda_short_m(self) -> np.ndarray:
        """Shortest wavelength of each band, m."""
        return _TWO_PI / self.omega_high

    @property
    def reliable(self) -> np.ndarray:
        """True where the band has at least ``MIN_RELIABLE_LINES`` Welch lines."""
        return self.n_lines >= MIN_RELIABLE_LINES

    def within(self, tolerance: float = 0.2) -> bool:
        """True if every reliable band's ratio is within 1 ± tolerance."""
        ok = np.abs(self.ratio - 1.0) <= tolerance
        return bool(np.all(ok[self.reliable]))

    def __len__(self) -> int:
        return len(self.ratio)


def band_ratios(profile: TrackProfile, spectrum, segment_m: float | None = None,
                start_m: float | None = None) -> OctaveBandRatios:
    """Octave-band ratios of the Welch PSD estimate of ``profile`` to the target spectrum.

    Parameters
    ----------
    profile : TrackProfile
    spectrum : Spectrum or str
        Target spectrum; the bands run from its Ω_min = 2π/λ_max upwards in octaves to Ω_max.
    segment_m : float, optional
        Welch segment length, m. Default: 16 λ_max (16 lines in the lowest octave), but at
        most a quarter of the record and at least 1/16 of it.
    start_m : float, optional
        Skip the record before this position, m (default: the profile's fade-in).

    Returns
    -------
    OctaveBandRatios
    """
    spectrum = load_spectrum(spectrum)
    z, _ = _record(profile, start_m)
    record_m = z.size * profile.dx_m
    if segment_m is None:
        segment_m = min(record_m / 4.0, max(16.0 * spectrum.lambda_max_m, record_m / 16.0))
    omega, S_est = estimate_spatial_psd(profile, segment_m=segment_m, start_m=start_m)
    edges = octave_band_edges(spectrum.omega_min, spectrum.omega_max)
    lows, highs = edges[:-1], edges[1:]
    S_target = spectrum.S_omega(omega)
    d_omega = omega[1] - omega[0]
    ratio, n_lines, est_var = [], [], []
    for i, (lo, hi) in enumerate(zip(lows, highs)):
        last = i == len(lows) - 1
        lines = (omega >= lo) & ((omega <= hi) if last else (omega < hi))
        target_sum = float(np.sum(S_target[lines]))
        ratio.append(float(np.sum(S_est[lines])) / target_sum if target_sum > 0 else math.nan)
        n_lines.append(int(np.count_nonzero(lines)))
        est_var.append(float(np.sum(S_est[lines])) * d_omega)
    nperseg = _nperseg(z.size, segment_m, profile.dx_m)
    return OctaveBandRatios(omega_low=lows, omega_high=highs, ratio=np.array(ratio),
                            n_lines=np.array(n_lines), estimated_variance=np.array(est_var),
                            target_variance=np.asarray(spectrum.variance_between(lows, highs)),
                            segment_m=nperseg * profile.dx_m)


@dataclass
class RmsCheck:
    """RMS of a profile beside the RMS its spectrum predicts.

    Attributes
    ----------
    rms_m : float
        RMS of z about zero over the analysed record, m.
    band_limited_rms_m : float
        RMS of the record's content inside the spectrum's band (FFT band-pass of the record), m;
        close to ``rms_m`` for a synthesised profile (within about 1 %: the record is not a whole
        period of the series, so a little power leaks out of the band), smaller for measured
        profiles with content outside the band.
    target_rms_m : float
        sqrt(Spectrum.band_variance()), m.
    start_m, record_m : float
        Start and length of the analysed record, m.
    """

    rms_m: float
    band_limited_rms_m: float
    target_rms_m: float
    start_m: float
    record_m: float

    @property
    def ratio(self) -> float:
        """rms_m / target_rms_m."""
        return self.rms_m / self.target_rms_m

    @property
    def band_limited_ratio(self) -> float:
        """band_limited_rms_m / target_rms_m."""
        return self.band_limited_rms_m / self.target_rms_m


def rms_check(profile: TrackProfile, spectrum, start_m: float | None = None) -> RmsCheck:
    """Compare the profile RMS (after the fade-in) with sqrt(band_variance()) of ``spectrum``.

    Parameters
    ----------
    profile : TrackProfile
    spectrum : Spectrum or str
    start_m : float, optional
        Skip the record before this position, m (default: the profile's fade-in).

    Returns
    -------
    RmsCheck
    """
    spectrum = load_spectrum(spectrum)
    z, start = _record(profile, start_m)
    n = z.size
    spectrum_z = np.fft.rfft(z)
    omega = _TWO_PI * np.fft.rfftfreq(n, d=profile.dx_m)
    in_band = (omega >= spectrum.omega_min) & (omega <= spectrum.omega_max)
    weights = np.full(omega.size, 2.0)
    weights[0] = 1.0
    if n % 2 == 0:
        weights[-1] = 1.0
    band_variance = float(np.sum(weights[in_band] * np.abs(spectrum_z[in_band]) ** 2)) / n**2
    return RmsCheck(rms_m=float(np.sqrt(np.mean(z * z))),
                    band_limited_rms_m=math.sqrt(band_variance),
                    target_rms_m=spectrum.band_rms(), start_m=start, record_m=n * profile.dx_m)


# --------------------------------------------------------------------------------------------
# Plots

def plot_check(profile: TrackProfile, spectrum, segment_m: float | None = None,
               start_m: float | None = None, title: str | None = None):
    """Figure: Welch estimate vs target S_Ω (top) and octave-band ratios (bottom).

    Returns
    -------
    matplotlib.figure.Figure
    """

    spectrum = load_spectrum(spectrum)
    ratios = band_ratios(profile, spectrum, segment_m=segment_m, start_m=start_m)
    rms = rms_check(profile, spectrum, start_m=start_m)
    omega, S_est = estimate_spatial_psd(profile, segment_m=ratios.segment_m, start_m=start_m)
    fig, axes = new_figure(2, 1, width=7.0, height=7.0)
    ax_psd, ax_ratio = axes.flat
    keep = omega > 0
    ax_psd.loglog(omega[keep], S_est[keep], color="0.55", lw=0.8,
                  label=f"profile, Welch ({ratios.segment_m:.0f} m segments)")
    grid = np.geomspace(spectrum.omega_min / 2, spectrum.omega_max * 2, 600)
    ax_psd.loglog(grid, spectrum.S_omega(grid), color="C3", lw=1.6, label=f"target {spectrum.label}")
    ax_psd.set_xlim(grid[0], grid[-1])
    in_band = S_est[keep & (omega >= spectrum.omega_min) & (omega <= spectrum.omega_max)]
    if in_band.size:
        ax_psd.set_ylim(in_band.min() / 10, in_band.max() * 10)
    for edge in (spectrum.omega_min, spectrum.omega_max):
        ax_psd.axvline(edge, color="k", ls=":", lw=0.8)
    ax_psd.set_xlabel("spatial angular frequency Ω (rad/m)")
    ax_psd.set_ylabel("S_Ω (m²/(rad/m))")
    ax_psd.legend(loc="lower left", fontsize=8)
    ax_psd.set_title(title or f"{profile.source}\nRMS {rms.rms_m * 1e3:.3f} mm vs target "
                              f"{rms.target_rms_m * 1e3:.3f} mm (ratio {rms.ratio:.3f})", fontsize=8)

    colors = ["C0" if ok else "0.7" for ok in ratios.reliable]
    widths = ratios.omega_high - ratios.omega_low
    ax_ratio.bar(ratios.omega_low, ratios.ratio, width=widths * 0.9, align="edge", color=colors)
    ax_ratio.set_xscale("log")
    ax_ratio.axhline(1.0, color="k", lw=0.8)
    for level in (0.8, 1.2):
        ax_ratio.axhline(level, color="C3", ls="--", lw=0.8)
    ax_ratio.set_xlim(grid[0], grid[-1])
    ax_ratio.set_ylim(0, max(1.6, float(np.nanmax(ratios.ratio)) * 1.1))
    ax_ratio.set_xlabel("spatial angular frequency Ω (rad/m)")
    ax_ratio.set_ylabel("estimated / target PSD")
    ax_ratio.set_title("octave bands (grey: fewer than "
                       f"{MIN_RELIABLE_LINES} Welch lines); dashed: ±20 %", fontsize=8)
    for ax in (ax_psd, ax_ratio):   # wavelength λ = 2π/Ω on top: what a track engineer reads
        top = ax.secondary_xaxis("top", functions=(_wavelength, _wavelength))
        top.set_xlabel("wavelength λ (m)", fontsize=8)
    fig.tight_layout()
    return fig


def _wavelength(omega):
    """λ = 2π/Ω (m from rad/m, and back: the map is its own inverse)."""
    omega = np.asarray(omega, dtype=float)
    with np.errstate(divide="ignore"):
        return 2 * np.pi / np.where(omega == 0, np.nan, omega)


def plot_fig4(spectrum="german-high", speed_kmh: float = 350.0, profile: TrackProfile | None = None,
              f_range_hz: tuple[float, float] = (0.1, 100.0)):
    """The paper's Fig. 4: the track spectrum in space and in time at ``speed_kmh``.

    Left: S_Ω(Ω) in m²/(rad/m) over Ω in rad/m (solid inside the band, dashed outside it).
    Right: the temporal PSD S_z(f) = (2π/V) S_Ω(2πf/V) in m²/Hz at V = speed_kmh / 3.6 m/s.

    Parameters
    ----------
    spectrum : Spectrum, str, or a sequence of them, default "german-high"
        One or more spectra to draw.
    speed_kmh : float, default 350
        Train speed for the temporal spectrum, km/h.
    profile : TrackProfile, optional
        If given, its Welch estimate is drawn in both panels.
    f_range_hz : (float, float), default (0.1, 100)
        Frequency axis of the temporal panel, Hz.

    Returns
    -------
    matplotlib.figure.Figure
    """

    spectra = ([spectrum] if isinstance(spectrum, (str, Spectrum)) or not hasattr(spectrum, "__iter__")
               else list(spectrum))
    spectra = [load_spectrum(s) for s in spectra]
    speed = positive("speed_kmh", speed_kmh, "km/h", ProfileError) / 3.6
    fig, axes = new_figure(1, 2, width=11.0, height=4.2)
    ax_space, ax_time = axes.flat
    f = np.geomspace(f_range_hz[0], f_range_hz[1], 800)
    for i, s in enumerate(spectra):
        color = f"C{i}"
        grid = np.geomspace(s.omega_min / 3, s.omega_max * 3, 800)
        ax_space.loglog(grid, s.S_omega(grid, band=False), color=color, ls="--", lw=0.8, alpha=0.6)
        inside = (grid >= s.omega_min) & (grid <= s.omega_max)
        ax_space.loglog(grid[inside], s.S_omega(grid[inside]), color=color, lw=1.8,
                        label=f"{s.label} ({s.lambda_min_m:g}–{s.lambda_max_m:g} m)")
        band_f = (f >= speed / s.lambda_max_m) & (f <= speed / s.lambda_min_m)
        ax_time.loglog(f, s.temporal_psd(f, speed, band=False), color=color, ls="--", lw=0.8,
                       alpha=0.6)
        ax_time.loglog(f[band_f], s.temporal_psd(f[band_f], speed), color=color, lw=1.8,
                       label=f"{s.label}, {speed_kmh:g} km/h")
    if profile is not None:
        omega, S_est = estimate_spatial_psd(profile)
        keep = omega > 0
        ax_space.loglog(omega[keep], S_est[keep], color="0.5", lw=0.6, label="profile (Welch)")
        f_est = omega[keep] * speed / _TWO_PI
        ax_time.loglog(f_est, S_est[keep] * _TWO_PI / speed, color="0.5", lw=0.6,
                       label="profile (Welch)")
    ax_space.set_xlabel("spatial angular frequency Ω (rad/m)")
    ax_space.set_ylabel("S_Ω (m²/(rad/m))")
    ax_space.set_title("(a) spatial spectrum (dashed: outside the band)", fontsize=9)
    ax_space.legend(fontsize=8, loc="lower left")
    ax_time.set_xlim(*f_range_hz)
    ax_time.set_xlabel("frequency f (Hz)")
    ax_time.set_ylabel("S_z (m²/Hz)")
    ax_time.set_title(f"(b) temporal spectrum at {speed_kmh:g} km/h: S_z = (2π/V) S_Ω(2πf/V)",
                      fontsize=9)
    ax_time.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    return fig
