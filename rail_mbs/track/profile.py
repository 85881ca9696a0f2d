"""Track profiles: seeded synthesis from a spectrum, measured profiles, and wheel inputs.

A :class:`TrackProfile` is a vertical irregularity z(x) with its exact slope dz/dx on a uniform
grid that starts at x = 0. It comes from :func:`synthesize_profile` (docs/theory.md §2: harmonic
superposition with random phases, evaluated by inverse FFT) or from :func:`load_profile_csv`
(measured data, any spacing, resampled). :class:`WheelInputs` turns a profile, the wheelset
positions and a speed into the displacement and velocity under each wheelset as functions of
time - the input of the time-domain (Exudyn) model.

Conventions
-----------
- x is the distance along the track in metres, z is up, in metres; slopes are dimensionless.
- The track is level (z = 0, dz/dx = 0) before x = 0. Synthesised profiles fade in with a
  cosine over the first ``fade_in_m`` metres, so z(0) = 0 and dz/dx(0) = 0 and the wheels run
  from level track onto the profile without a step.
- Wheel i, at distance d_i = x_w1 - x_wi behind wheel 1, sees z_wi(t) = z(x0 + V t - d_i) and
  ż_wi(t) = V dz/dx(x0 + V t - d_i) (docs/theory.md §2).

Examples
--------
>>> from rail_mbs.track.profile import synthesize_profile, WheelInputs
>>> profile = synthesize_profile("german-high", 5000.0, seed=1)     # dx = 0.125 m
>>> wheels = WheelInputs(profile, [10.15, 7.65, -7.65, -10.15], speed_m_s=350 / 3.6)
>>> round(wheels.duration_s, 2)                                     # s
51.43
>>> z, zdot = wheels.evaluate([0.0, 1.0, 2.0])                      # (3, 4) arrays, m and m/s
>>> z.shape
(3, 4)
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import math
import operator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.fft

from ..checks import non_negative, positive
from ..errors import InputError, ProfileError, closest
from ..io import write_csv
from .events import evaluate_events, events_from_list
from .spectra import load_spectrum

__all__ = [
    "TrackProfile",
    "synthesize_profile",
    "load_profile_csv",
    "level_profile",
    "parse_columns",
    "WheelInputs",
    "MIN_PROFILE_POINTS",
    "CSV_COLUMNS",
    "Z_UNITS",
    "X_UNITS",
    "MAX_GAP_FACTOR",
]

#: Fewest data rows a measured profile may have.
MIN_PROFILE_POINTS = 4
#: Columns a profile CSV may have (x_m and z_m required; dzdx optional).
CSV_COLUMNS = ("x_m", "z_m", "dzdx")
#: Units a measured profile's heights may be in -> factor to m.
Z_UNITS = {"m": 1.0, "mm": 1e-3}
#: Units a measured profile's chainage may be in -> factor to m.
X_UNITS = {"m": 1.0, "km": 1e3}
#: A spacing of more than this many median spacings in a measured profile is a gap.
MAX_GAP_FACTOR = 10.0
# Largest synthesised grid (points): 5e7 points are 400 MB per array.
_MAX_POINTS = 50_000_000


# --------------------------------------------------------------------------------------------
@dataclass(eq=False, repr=False)
class TrackProfile:
    """Vertical track irregularity on a uniform grid starting at x = 0.

    Parameters
    ----------
    x_m : ndarray
        Positions, m: ``x_m[i] = i * dx_m``.
    z_m : ndarray
        Irregularity (vertical profile, z up), m.
    dzdx : ndarray
        Slope dz/dx at the grid points, dimensionless (exact for synthesised profiles).
    dx_m : float
        Grid step, m.
    source : str
        Where the profile came from (spectrum, seed, file), for reports.
    seed : int or None
        Seed of the random phases (synthesised profiles), else None.
    spectrum_name : str or None
        Name of the spectrum it was synthesised from, else None.
    fade_in_m : float
        Length of the cosine fade-in at the start, m (0 for measured profiles). Statistics of
        the profile should skip this stretch.
    chainage_start_m : float
        Track chainage of grid point x = 0, m: the first position of a measured file; 0 for a
        synthesised profile (chainage 0 is where the leading wheelset starts). Events are
        placed on chainage.
    info : dict or None
        Where a measured profile came from (:func:`load_profile_csv`): path, sha256, columns,
        units.
    """

    x_m: np.ndarray
    z_m: np.ndarray
    dzdx: np.ndarray
    dx_m: float
    source: str = ""
    seed: int | None = None
    spectrum_name: str | None = None
    fade_in_m: float = 0.0
    chainage_start_m: float = 0.0
    info: dict | None = None

    def __post_init__(self):
        self.x_m = np.ascontiguousarray(self.x_m, dtype=float)
        self.z_m = np.ascontiguousarray(self.z_m, dtype=float)
        self.dzdx = np.ascontiguousarray(self.dzdx, dtype=float)
        self.dx_m = float(self.dx_m)
        n = self.x_m.size
        if self.x_m.ndim != 1 or self.z_m.shape != (n,) or self.dzdx.shape != (n,):
            raise ProfileError(f"profile {self.source!r}: x_m, z_m and dzdx must be 1-D arrays of "
                               f"equal length, got shapes {self.x_m.shape}, {self.z_m.shape}, "
                               f"{self.dzdx.shape}")
        if n < 2:
            raise ProfileError(f"profile {self.source!r}: needs at least 2 points, got {n}")
        if not (self.dx_m > 0 and math.isfinite(self.dx_m)):
            raise ProfileError(f"profile {self.source!r}: dx_m must be positive, got {self.dx_m}")
        if self.x_m[0] != 0.0 or np.max(np.abs(self.x_m - np.arange(n) * self.dx_m)) > 1e-6 * self.dx_m:
            raise ProfileError(f"profile {self.source!r}: x_m must be the uniform grid "
                               f"0, dx, 2 dx, ... with dx = {self.dx_m:g} m")
        if not (np.all(np.isfinite(self.z_m)) and np.all(np.isfinite(self.dzdx))):
            raise ProfileError(f"profile {self.source!r}: z_m and dzdx must be finite")
        self.chainage_start_m = float(self.chainage_start_m)
        if not math.isfinite(self.chainage_start_m):
            raise ProfileError(f"profile {self.source!r}: chainage_start_m must be finite")

    def __repr__(self) -> str:
        return (f"TrackProfile({self.n_points} points, dx = {self.dx_m:g} m, length "
                f"{self.length_m:g} m, source={self.source!r})")

    @property
    def length_m(self) -> float:
        """Position of the last grid point, m."""
        return float(self.x_m[-1])

    @property
    def n_points(self) -> int:
        """Number of grid points."""
        return int(self.x_m.size)

    def at(self, x):
        """Irregularity and slope at positions ``x`` (m) by linear interpolation; vectorised.

        z and dz/dx are each interpolated linearly between grid points (the slope is the
        interpolated exact slope, not the slope of the interpolated z). Positions before
        x = 0 see level track (0, 0).

        Parameters
        ----------
        x : float or array_like
            Positions along the track, m.

        Returns
        -------
        z : float or ndarray
            Irregularity, m, shape of ``x``.
        dzdx : float or ndarray
            Slope, dimensionless.

        Raises
        ------
        ProfileError
            A position beyond the end of the profile, or not a number.
        """
        x_arr = np.asarray(x, dtype=float)
        z, slope = _interpolate(x_arr, self.dx_m, self.z_m, self.dzdx, self.source)
        if x_arr.ndim == 0:
            return float(z), float(slope)
        return z, slope

    def scaled(self, factor: float) -> "TrackProfile":
        """A copy with z and dz/dx multiplied by ``factor`` (dimensionless)."""
        factor = float(factor)
        if not math.isfinite(factor):
            raise ProfileError(f"scale factor must be finite, got {factor}")
        return dataclasses.replace(self, z_m=self.z_m * factor, dzdx=self.dzdx * factor,
                                   source=f"{self.source} x {factor:g}")

    def with_fade_in(self, fade_in_m: float) -> "TrackProfile":
        """A copy faded in by a cosine over the first ``fade_in_m`` metres (exact slope).

        Useful for measured profiles, which start at an arbitrary z(0): after the fade,
        z(0) = 0 and dz/dx(0) = 0 so wheels run from level track onto it without a step.
        """
        fade = _checked_fade(fade_in_m, self.length_m)
        z, slope = _apply_fade_in(self.x_m, self.z_m, self.dzdx, fade)
        return dataclasses.replace(self, z_m=z, dzdx=slope, fade_in_m=max(fade, self.fade_in_m),
                                   source=f"{self.source}, faded in over {fade:g} m")

    def to_csv(self, path) -> Path:
        """Write ``x_m,z_m,dzdx`` (m, m, -) atomically; returns the path."""
        return write_csv(path, list(CSV_COLUMNS), [self.x_m, self.z_m, self.dzdx], fmt="%.12g")

    def rms(self, start_m: float | None = None) -> float:
        """RMS of z about zero from ``start_m`` (m, ≥ 0; default: after the fade-in) to the end, m."""
        i0, start = self._start_index(start_m)
        z = self.z_m[i0:]
        if z.size == 0:
            raise ProfileError(f"profile {self.source!r}: nothing left after x = {start:g} m")
        return float(np.sqrt(np.mean(z * z)))

    def _start_index(self, start_m: float | None) -> tuple[int, float]:
        """(index of the first grid point at or after ``start_m``, start_m), start_m in m ≥ 0;
        ``None`` means the end of the fade-in. Shared with :mod:`rail_mbs.track.check`."""
        start = self.fade_in_m if start_m is None else non_negative("start_m", start_m, "m",
                                                                    ProfileError)
        return int(math.ceil(start / self.dx_m - 1e-9)), start


def _interpolate(x, dx, z_grid, slope_grid, label, z_steps=None, slope_steps=None):
    """Linear interpolation on the grid i*dx; level (0) before x = 0; error beyond the end.

    ``z_steps``/``slope_steps`` are the precomputed ``np.diff`` of the grids (saves a gather per
    point when the same grid is interpolated many times). Positions are scaled by 1/dx in the
    same way as :meth:`WheelInputs.evaluate_scalar`, so both paths give identical numbers.
    """
    x = np.asarray(x, dtype=float)
    shape = x.shape
    end = z_grid.size - 1
    u = x.reshape(-1) * (1.0 / dx)
    if u.size:
        u_max = float(np.max(u))
        if not math.isfinite(u_max) or not np.all(np.isfinite(u)):
            raise ProfileError(f"profile {label!r}: positions must be finite numbers")
        if u_max > end * (1 + 1e-12) + 1e-9:
            raise ProfileError(f"profile {label!r}: position x = {float(np.max(x)):.6g} m is "
                               f"beyond the end of the profile at x = {end * dx:.6g} m")
        before = u < 0.0
        any_before = bool(np.any(before))
    else:
        any_before = False
    if any_before:
        u = np.maximum(u, 0.0)
    j = u.astype(np.intp)
    np.minimum(j, end - 1, out=j)
    frac = u - j
    if z_steps is None:
        z_steps = np.take(z_grid, j + 1) - np.take(z_grid, j)
        slope_steps = np.take(slope_grid, j + 1) - np.take(slope_grid, j)
    else:
        z_steps = np.take(z_steps, j)
        slope_steps = np.take(slope_steps, j)
    z = np.take(z_grid, j)
    z += frac * z_steps
    slope = np.take(slope_grid, j)
    slope += frac * slope_steps
    if any_before:
        z[before] = 0.0
        slope[before] = 0.0
    return z.reshape(shape), slope.reshape(shape)


def _checked_fade(fade_in_m, length_m) -> float:
    fade = float(fade_in_m)
    if not (fade >= 0.0 and math.isfinite(fade)):
        raise ProfileError(f"fade_in_m must be >= 0 m, got {fade_in_m!r}")
    if fade > length_m:
        raise ProfileError(f"fade_in_m = {fade:g} m is longer than the profile ({length_m:g} m); "
                           f"pass a shorter fade_in_m (0 for none)")
    return fade


def _apply_fade_in(x, z, slope, fade):
    """w z and d(w z)/dx = w' z + w z' with w = (1 - cos(pi x / fade)) / 2 on [0, fade]."""
    if fade == 0.0:
        return z.copy(), slope.copy()
    n_fade = int(np.searchsorted(x, fade, side="left"))
    phase = np.pi * x[:n_fade] / fade
    w = 0.5 * (1.0 - np.cos(phase))
    dw = 0.5 * np.pi / fade * np.sin(phase)
    z_out = z.copy()
    slope_out = slope.copy()
    slope_out[:n_fade] = dw * z[:n_fade] + w * slope[:n_fade] + 0.0   # + 0.0: no "-0" in files
    z_out[:n_fade] = w * z[:n_fade] + 0.0
    return z_out, slope_out


# --------------------------------------------------------------------------------------------
def synthesize_profile(spectrum, length_m: float, dx_m: float | None = None, seed: int | None = 0,
                       fade_in_m: float = 50.0) -> TrackProfile:
    """Synthesise a band-limited random profile with the given spectrum (docs/theory.md §2).

    z(x) = Σ_k a_k cos(Ω_k x + φ_k) with Ω_k = k ΔΩ, phases φ_k ~ U(0, 2π) from
    ``numpy.random.default_rng(seed)``, evaluated at all grid points at once by an inverse real
    FFT (O(N log N)); the slope is the spectral derivative Σ -a_k Ω_k sin(Ω_k x + φ_k), exact
    for the series. Only harmonics with Ω_k inside the band [2π/λ_max, 2π/λ_min] are present.

    The amplitude uses a_k² / 2 = the exact integral of S_Ω over the frequency cell of harmonic
    k (cells are the midpoints between neighbouring harmonics, the outer cells ending at the
    band limits). For ΔΩ → 0 this is the textbook √(2 S_Ω(Ω_k) ΔΩ); for finite ΔΩ it makes the
    variance of a full period equal :meth:`Spectrum.band_variance` exactly, with no bias at the
    steep low-frequency end.

    FFT period: the series is periodic with period P = N_fft dx, where N_fft ≥ the number of
    grid points is a fast FFT length and P ≥ 4 λ_max (and ΔΩ ≤ band width / 8). A profile
    shorter than that is the first stretch of one period, i.e. a window of a longer random
    track: it keeps its correct long-wave content, so no minimum length is imposed. Note,
    however, that a record shorter than a few λ_max cannot show its own spectrum at the long-
    wave end (:func:`rail_mbs.track.check.band_ratios` flags such bands).

    Parameters
    ----------
    spectrum : Spectrum or str
        The target spectrum (a name or path is loaded with :func:`load_spectrum`).
    length_m : float
        Profile length, m (> 0). The grid is 0 ... length_m inclusive.
    dx_m : float, optional
        Grid step, m. Default λ_min/8. It must not exceed λ_min/2 (Nyquist). If length_m is not
        a multiple of dx_m the step is reduced slightly so that the grid ends at length_m.
    seed : int or None, default 0
        Seed for ``numpy.random.default_rng`` (non-negative int). Same seed, spectrum, length and
        dx give a bit-identical profile. ``None`` draws fresh entropy; the seed used is stored in
        the profile so the run can be repeated.
    fade_in_m : float, default 50.0
        Length of the cosine fade-in, m (0 for none; at most length_m). Applied as w(x) z(x)
        with w = (1 - cos(π x / fade_in_m))/2, slope w' z + w z' exactly; z(0) = dz/dx(0) = 0.

    Returns
    -------
    TrackProfile

    Raises
    ------
    ProfileError
        length_m ≤ 0, dx_m ≤ 0 or > λ_min/2, fade_in_m out of range, a bad seed, or a grid of
        more than 5e7 points.
    """
    spectrum = load_spectrum(spectrum)
    length = positive("length_m", length_m, "m", ProfileError)
    lambda_min = spectrum.lambda_min_m
    dx_requested = lambda_min / 8.0 if dx_m is None else positive("dx_m", dx_m, "m", ProfileError)
    if dx_requested > lambda_min / 2.0 * (1 + 1e-12):
        raise ProfileError(f"dx_m = {dx_requested:g} m is larger than lambda_min/2 = "
                           f"{lambda_min / 2:g} m of spectrum '{spectrum.name}' (the shortest "
                           f"wavelength would alias); use dx_m <= {lambda_min / 8:g} m (lambda_min/8)")
    fade = _checked_fade(fade_in_m, length)
    n_intervals = max(1, math.ceil(length / dx_requested - 1e-9))
    if n_intervals + 1 > _MAX_POINTS:
        raise ProfileError(f"{n_intervals + 1} grid points requested (length {length:g} m, dx "
                           f"{dx_requested:g} m); at most {_MAX_POINTS} are allowed")
    dx = length / n_intervals
    n_points = n_intervals + 1
    seed = _checked_seed(seed)

    band_width = spectrum.omega_max - spectrum.omega_min
    period_needed = max(4.0 * spectrum.lambda_max_m, 8.0 * 2.0 * math.pi / band_width)
    n_fft = scipy.fft.next_fast_len(max(n_points, math.ceil(period_needed / dx)), real=True)
    d_omega = 2.0 * math.pi / (n_fft * dx)
    n_bins = n_fft // 2 + 1
    omega = np.arange(n_bins) * d_omega

    rng = np.random.default_rng(seed)
    phases = rng.random(n_bins) * (2.0 * math.pi)   # drawn for every bin: band-independent

    in_band = (omega >= spectrum.omega_min) & (omega <= spectrum.omega_max)
    in_band[0] = False
    if n_fft % 2 == 0:
        in_band[-1] = False        # the Nyquist line cannot carry a random phase
    k = np.flatnonzero(in_band)
    if k.size == 0:  # cannot happen with the period chosen above; kept as a guard
        raise ProfileError(f"no harmonic falls inside the band of '{spectrum.name}'")
    centres = omega[k]
    edges = np.concatenate([[spectrum.omega_min], 0.5 * (centres[:-1] + centres[1:]),
                            [spectrum.omega_max]])
    cell_variance = spectrum.variance_between(edges[:-1], edges[1:])
    amplitude = np.sqrt(2.0 * cell_variance)

    coefficients = np.zeros(n_bins, dtype=complex)
    coefficients[k] = (0.5 * n_fft) * amplitude * np.exp(1j * phases[k])
    z = scipy.fft.irfft(coefficients, n=n_fft)[:n_points]
    coefficients[k] *= 1j * centres
    slope = scipy.fft.irfft(coefficients, n=n_fft)[:n_points]

    x = np.arange(n_points) * dx
    z, slope = _apply_fade_in(x, z, slope, fade)
    source = (f"synthesised from {spectrum.label}, seed {seed}, length {length:g} m, "
              f"dx {dx:g} m, fade-in {fade:g} m")
    return TrackProfile(x_m=x, z_m=z, dzdx=slope, dx_m=dx, source=source, seed=seed,
                        spectrum_name=spectrum.name, fade_in_m=fade)


def level_profile(length_m: float) -> TrackProfile:
    """Level track (z = 0) from chainage 0 to ``length_m`` (m): the base for events alone."""
    length = positive("length_m", length_m, "m", ProfileError)
    return TrackProfile(x_m=[0.0, length], z_m=[0.0, 0.0], dzdx=[0.0, 0.0], dx_m=length,
                        source=f"level track, length {length:g} m")


def _checked_seed(seed):
    if seed is None:
        return int(np.random.SeedSequence().entropy)
    try:
        seed_int = operator.index(seed)
    except TypeError:
        raise ProfileError(f"seed must be a non-negative integer or None, got {seed!r}") from None
    if isinstance(seed, bool) or seed_int < 0:
        raise ProfileError(f"seed must be a non-negative integer or None, got {seed!r}")
    return seed_int


# --------------------------------------------------------------------------------------------
def load_profile_csv(path, dx_m: float | None = None, columns=None, z_unit: str = "m",
                     x_unit: str = "m", max_gap_factor: float = MAX_GAP_FACTOR) -> TrackProfile:
    """Read a measured profile from a CSV file and resample it to a uniform grid.

    File format: an optional block of ``#`` comment lines, then a header naming the columns,
    then one row per point, comma-separated. Blank lines and further ``#`` lines are skipped.
    Positions (chainages) must increase strictly; any spacing is allowed up to a gap rule
    (below).

    Columns: by default the header must be ``x_m`` and ``z_m`` (m), optionally ``dzdx``, in any
    order. ``columns`` names the header columns to use instead - ``(X, Z)``, or
    ``(X, ZL, ZR)`` for the left and right rail, which are averaged (this planar model sees
    the mean of the two rails) - and any other columns of the file are ignored, numeric or
    not. The slope is then the second-order finite difference of the resampled z.

    The profile is shifted so that it starts at x = 0; its first chainage is kept as
    :attr:`TrackProfile.chainage_start_m` (events are placed on the file's chainage) and the
    profile is linearly interpolated onto the grid 0, dx, ..., L (L = x_last - x_first). No
    fade-in is applied (use :meth:`TrackProfile.with_fade_in`); wheels see level track before
    x = 0, so a profile with z(0) ≠ 0 has a step there.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    dx_m : float, optional
        Grid step of the resampled profile, m. Default: the median spacing of the file's
        positions, adjusted slightly so the grid ends at L.
    columns : sequence of str or str, optional
        Header names ``(X, Z)`` or ``(X, ZL, ZR)``; a string ``"X,Z"`` is split at commas.
    z_unit : {"m", "mm"}
        Unit of the height column(s).
    x_unit : {"m", "km"}
        Unit of the chainage column.
    max_gap_factor : float, default 10
        A spacing larger than this many median spacings is a gap in the data (an error: the
        profile there would be a straight line nobody measured).

    Returns
    -------
    TrackProfile
        With :attr:`TrackProfile.info` = ``{path, sha256, columns, units, rows,
        chainage_start_m, chainage_end_m}`` (chainages in m).

    Raises
    ------
    ProfileError
        Naming the file and the line: unreadable file, missing/unknown/duplicate columns,
        malformed rows (wrong number of fields, an empty field - a gap -, not a number), NaN or
        infinite values, positions that do not increase strictly or jump by more than
        ``max_gap_factor`` median spacings, fewer than ``MIN_PROFILE_POINTS`` rows; an unknown
        unit.
    """
    path = Path(path)
    if z_unit not in Z_UNITS:
        raise ProfileError(f"{path}: z unit '{z_unit}': must be one of {', '.join(Z_UNITS)}"
                           f"{closest(str(z_unit), Z_UNITS)}")
    if x_unit not in X_UNITS:
        raise ProfileError(f"{path}: x unit '{x_unit}': must be one of {', '.join(X_UNITS)}"
                           f"{closest(str(x_unit), X_UNITS)}")
    chosen = parse_columns(columns, str(path))
    try:
        raw = path.read_bytes()
        text = raw.decode("utf-8-sig")     # a byte-order mark (spreadsheet export) is not a name
    except OSError as exc:
        raise ProfileError(f"{path}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:   # random bytes, UTF-16, Latin-1 ...
        raise ProfileError(f"{path}: not UTF-8 text (byte {exc.start} is "
                           f"0x{exc.object[exc.start]:02x}); a profile is a UTF-8 CSV file") from None

    lines = text.splitlines()
    header_index = None
    for i, line in enumerate(lines):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            header_index = i
            break
    if header_index is None:
        raise ProfileError(f"{path}: empty file; expected a header 'x_m,z_m[,dzdx]' and data rows")
    header = [name.strip() for name in lines[header_index].split(",")]
    where = f"{path}, line {header_index + 1}"
    if _all_numbers(header):
        raise ProfileError(f"{where}: the first line must be a header naming the columns "
                           f"(x_m, z_m[, dzdx], or any names with --columns X,Z), found data "
                           f"'{lines[header_index].strip()}'")
    duplicates = sorted({c for c in header if header.count(c) > 1})
    problems = []
    if chosen is None:
        unknown = [f"'{name}'{closest(name, CSV_COLUMNS)}" for name in header
                   if name not in CSV_COLUMNS]
        if unknown:
            problems.append(f"unknown column{'s' if len(unknown) > 1 else ''} "
                            f"{', '.join(unknown)}; allowed: {', '.join(CSV_COLUMNS)} (or name "
                            f"the columns to use with --columns X,Z)")
        for name in ("x_m", "z_m"):
            if name not in header and not problems:
                problems.append(f"missing column '{name}' in the header (columns: "
                                f"{', '.join(header)}); name the columns with --columns X,Z")
        use = ["x_m", "z_m"] + (["dzdx"] if "dzdx" in header else [])
        if duplicates:
            problems.append(f"duplicate column(s) {', '.join(duplicates)}")
    else:
        for name in chosen:
            if name not in header:
                problems.append(f"no column '{name}'{closest(name, header)}; the header has "
                                f"{', '.join(header)}")
            elif name in duplicates:
                problems.append(f"column '{name}' appears more than once in the header")
        use = list(chosen)
    if problems:
        raise ProfileError(f"{where}: " + "; ".join(problems))

    line_numbers = []
    data_lines = []
    for i in range(header_index + 1, len(lines)):
        stripped = lines[i].strip()
        if stripped and not stripped.startswith("#"):
            line_numbers.append(i + 1)
            data_lines.append(stripped)
    n_rows = len(data_lines)
    if n_rows < MIN_PROFILE_POINTS:
        raise ProfileError(f"{path}: {n_rows} data row(s); a profile needs at least "
                           f"{MIN_PROFILE_POINTS}")
    indices = [header.index(name) for name in use]
    data = _parse_rows(path, data_lines, line_numbers, header, indices)

    bad = ~np.isfinite(data)
    if np.any(bad):
        row, col = np.argwhere(bad)[0]
        raise ProfileError(f"{path}, line {line_numbers[row]}: {use[col]} is "
                           f"'{data_lines[row].split(',')[indices[col]].strip()}'; NaN and "
                           f"infinite values are not allowed")
    x_name = use[0]
    x = data[:, 0] * X_UNITS[x_unit]
    if chosen is not None and len(chosen) == 3:
        z = 0.5 * (data[:, 1] + data[:, 2]) * Z_UNITS[z_unit]
    else:
        z = data[:, 1] * Z_UNITS[z_unit]
    steps = np.diff(x)
    if np.any(steps <= 0):
        row = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise ProfileError(f"{path}, line {line_numbers[row]}: positions must increase strictly; "
                           f"{x_name} = {data[row, 0]:.10g} follows {x_name} = "
                           f"{data[row - 1, 0]:.10g} on line {line_numbers[row - 1]}")
    median_step = float(np.median(steps))
    gap_factor = positive("max_gap_factor", max_gap_factor, "", ProfileError)
    if np.any(steps > gap_factor * median_step):
        row = int(np.flatnonzero(steps > gap_factor * median_step)[0]) + 1
        raise ProfileError(f"{path}, line {line_numbers[row]}: a gap in the data: {x_name} jumps "
                           f"by {steps[row - 1] / X_UNITS[x_unit]:.6g} {x_unit} from line "
                           f"{line_numbers[row - 1]}, more than {gap_factor:g} times the median "
                           f"spacing ({median_step / X_UNITS[x_unit]:.6g} {x_unit})")

    offset = float(x[0])
    x_rel = x - offset
    length = float(x_rel[-1])
    step = median_step if dx_m is None else positive("dx_m", dx_m, "m", ProfileError)
    n_intervals = max(1, int(round(length / step)))
    if n_intervals + 1 > _MAX_POINTS:
        raise ProfileError(f"{path}: resampling to dx = {step:g} m needs {n_intervals + 1} points; "
                           f"at most {_MAX_POINTS} are allowed (pass a larger dx_m)")
    dx = length / n_intervals
    grid = np.arange(n_intervals + 1) * dx
    z_grid = np.interp(grid, x_rel, z)
    if "dzdx" in use:
        slope_grid = np.interp(grid, x_rel, data[:, use.index("dzdx")])
        slope_note = "slope from the file"
    else:
        slope_grid = np.gradient(z_grid, dx, edge_order=2)
        slope_note = "slope by finite differences"
    shift = f", x shifted by {-offset:g} m" if offset != 0.0 else ""
    mean_note = f", mean of {use[1]} and {use[2]}" if len(use) == 3 and "dzdx" not in use else ""
    source = (f"{path.name} ({n_rows} rows, resampled to dx {dx:g} m{shift}, {slope_note}"
              f"{mean_note})")
    info = {"path": str(path), "sha256": hashlib.sha256(raw).hexdigest(), "columns": use,
            "units": {"x": x_unit, "z": z_unit}, "rows": n_rows,
            "chainage_start_m": offset, "chainage_end_m": float(x[-1])}
    return TrackProfile(x_m=grid, z_m=z_grid, dzdx=slope_grid, dx_m=dx, source=source,
                        chainage_start_m=offset, info=info)


def parse_columns(columns, origin: str = "columns"):
    """``None`` or a tuple of 2 (X, Z) or 3 (X, ZL, ZR) header names from a sequence or "X,Z"."""
    if columns is None:
        return None
    names = columns.split(",") if isinstance(columns, str) else list(columns)
    if not all(isinstance(n, str) for n in names):
        raise ProfileError(f"{origin}: columns must be header names, got {columns!r}")
    names = tuple(n.strip() for n in names)
    if len(names) not in (2, 3) or not all(names):
        raise ProfileError(f"{origin}: columns '{','.join(names)}': give X,Z (chainage, height) "
                           f"or X,ZL,ZR (chainage, left and right rail, averaged)")
    if len(set(names)) != len(names):
        raise ProfileError(f"{origin}: columns '{','.join(names)}' name a column twice")
    return names


def _all_numbers(fields) -> bool:
    try:
        for field in fields:
            float(field)
    except ValueError:
        return False
    return True


def _parse_rows(path, data_lines, line_numbers, header, indices):
    """The used columns of the rows as floats, fast; on failure name the first bad line."""
    n_columns = len(header)
    try:
        data = np.loadtxt(io.StringIO("\n".join(data_lines)), delimiter=",", ndmin=2,
                          usecols=indices)
        if data.shape == (len(data_lines), len(indices)) and all(
                line.count(",") == n_columns - 1 for line in data_lines):
            return data
    except ValueError:
        pass
    for line, lineno in zip(data_lines, line_numbers):
        fields = line.split(",")
        if len(fields) != n_columns:
            raise ProfileError(f"{path}, line {lineno}: {len(fields)} field(s), the header has "
                               f"{n_columns}: '{line}'")
        for i in indices:
            field = fields[i].strip()
            if not field:
                raise ProfileError(f"{path}, line {lineno}: {header[i]} is empty (a gap in the "
                                   f"data); every row needs a number in each column used")
            try:
                float(field)
            except ValueError:
                raise ProfileError(f"{path}, line {lineno}: '{field}' is not a number "
                                   f"({header[i]})") from None
    raise ProfileError(f"{path}: could not parse the data rows")  # pragma: no cover

# --------------------------------------------------------------------------------------------
class WheelInputs:
    """Displacement and velocity of the track under each wheelset, as functions of time.

    Wheel 1 (the leading wheelset) is at track position x0 + V t; wheel i, a distance
    d_i = x_w1 - x_wi behind it, is at x0 + V t - d_i and sees

        z_wi(t) = s z(x0 + V t - d_i),      ż_wi(t) = s V dz/dx(x0 + V t - d_i),

    with s the ``scale`` factor. The track is level before x = 0 (z = 0, dz/dx = 0): with the
    default x0 = 0 all wheels start on level track, and each trailing wheel reaches the profile
    d_i / V later than wheel 1 (its time lag t_i = d_i / V, docs/theory.md §3).

    Parameters
    ----------
    profile : TrackProfile
        The irregularity.
    wheel_positions_m : sequence of float, or an object with a ``wheel_positions_m`` attribute
        Wheelset positions in the car-body frame, x forward, front to back, m; for the paper's
        vehicle [l_b + l_w, l_b - l_w, -l_b + l_w, -l_b - l_w]. A
        :class:`rail_mbs.vehicle.definition.Vehicle` may be passed directly.
    speed_m_s : float
        Vehicle speed V, m/s (> 0).
    scale : float, default 1.0
        Factor on the irregularity (e.g. for amplitude studies), dimensionless.
    start_x_m : float, default 0.0
        Track position x0 of wheel 1 at t = 0, m (≤ the profile end).
    events : sequence of TrackEvent (or their mappings / ``kind:key=v`` strings), optional
        Discrete events superposed on the profile (:mod:`rail_mbs.track.events`), placed on
        the track's chainage (grid position x is chainage x + ``profile.chainage_start_m``).
        They are evaluated in closed form at each wheel's position, with their analytic
        slope, and are not multiplied by ``scale``.

    Notes
    -----
    Interpolation is linear in z and in dz/dx separately (:meth:`TrackProfile.at`). Times after
    wheel 1 has passed the end of the profile (``t > duration_s``) raise :class:`ProfileError`.
    :meth:`evaluate_scalar` is a pure-Python path for one time at a time (per-step calls from
    the Exudyn model); it caches the last time it was called with.
    """

    def __init__(self, profile: TrackProfile, wheel_positions_m, speed_m_s: float,
                 scale: float = 1.0, start_x_m: float = 0.0, events=()):
        if not isinstance(profile, TrackProfile):
            raise InputError(f"profile must be a TrackProfile, got {type(profile).__name__}")
        positions = getattr(wheel_positions_m, "wheel_positions_m", wheel_positions_m)
        try:
            positions = np.asarray(positions, dtype=float).ravel()
        except (TypeError, ValueError):
            raise InputError(f"wheel_positions_m must be a sequence of positions in m, got "
                             f"{wheel_positions_m!r}") from None
        if positions.size == 0 or not np.all(np.isfinite(positions)):
            raise InputError(f"wheel_positions_m must be finite positions in m, got {positions.tolist()}")
        lags = positions[0] - positions
        if np.any(lags < 0):
            raise InputError(f"wheel_positions_m must be ordered front to back (wheel 1 leading, "
                             f"x forward), got {positions.tolist()}")
        speed = positive("speed_m_s", speed_m_s, "m/s")
        scale = float(scale)
        start = float(start_x_m)
        if not (math.isfinite(scale) and math.isfinite(start)):
            raise InputError(f"scale and start_x_m must be finite, got {scale!r}, {start!r}")
        if start > profile.length_m:
            raise ProfileError(f"start_x_m = {start:g} m is beyond the end of the profile "
                               f"({profile.length_m:g} m)")
        self.profile = profile
        self.wheel_positions_m = positions
        self.speed_m_s = speed
        self.scale = scale
        self.start_x_m = start
        self.lags_m = lags
        self.events = events_from_list(events or ())
        self._chainage_offset = profile.chainage_start_m
        self._z = profile.z_m * scale
        self._zdot = profile.dzdx * (scale * speed)
        # pure-Python data for the scalar path, built on its first call (Python lists index
        # fastest; they cost about 64 bytes per grid point)
        self._z_list = None
        self._zdot_list = None
        self._z_steps = None     # np.diff of the grids for the vectorised path, built on use
        self._zdot_steps = None
        self._lags = tuple(float(d) for d in lags)
        self._inv_dx = 1.0 / profile.dx_m
        self._last_index = profile.n_points - 2
        self._x_end = profile.length_m
        self._x_end_tolerance = profile.length_m + 1e-9 * profile.dx_m
        self._cached_t = None
        self._cached = None

    @property
    def n_wheels(self) -> int:
        """Number of wheelsets."""
        return int(self.lags_m.size)

    @property
    def delays_s(self) -> np.ndarray:
        """Time lag of each wheelset behind wheel 1, t_i = d_i / V, s."""
        return self.lags_m / self.speed_m_s

    @property
    def duration_s(self) -> float:
        """Time until wheel 1 reaches the end of the profile, s."""
        return (self._x_end - self.start_x_m) / self.speed_m_s

    def event_schedule(self) -> list:
        """Each event (:meth:`TrackEvent.to_json`: kind, sizes, ``at``, ``end``, chainages in m)
        with ``t_leading_arrives_s`` (wheel 1 reaches its start) and ``t_trailing_leaves_s``
        (the last wheelset passes its end), s."""
        out = []
        for event in self.events:
            start = event.at_m - self._chainage_offset - self.start_x_m
            end = event.end_m - self._chainage_offset - self.start_x_m + float(self.lags_m[-1])
            item = event.to_json()
            item["t_leading_arrives_s"] = start / self.speed_m_s
            item["t_trailing_leaves_s"] = end / self.speed_m_s
            out.append(item)
        return out

    def positions_m(self, t):
        """Track position of each wheelset at times ``t`` (s): shape t.shape + (n_wheels,), m."""
        t_arr = np.asarray(t, dtype=float)
        return self.start_x_m + self.speed_m_s * t_arr[..., None] - self.lags_m

    def evaluate(self, t):
        """Displacement (m) and velocity (m/s) under each wheelset at times ``t`` (s).

        Parameters
        ----------
        t : float or array_like
            Times, s.

        Returns
        -------
        z : ndarray
            Shape ``t.shape + (n_wheels,)``, i.e. (len(t), 4) for a 1-D time array, m.
        zdot : ndarray
            Same shape, m/s (= V dz/dx times the scale).

        Raises
        ------
        ProfileError
            A time at which wheel 1 is beyond the end of the profile, or a non-finite time.
        """
        t_arr = np.asarray(t, dtype=float)
        if t_arr.size:
            if not np.all(np.isfinite(t_arr)):
                raise ProfileError("times must be finite numbers (s)")
            t_max = float(np.max(t_arr))
            if self.start_x_m + self.speed_m_s * t_max > self._x_end_tolerance:
                raise ProfileError(self._beyond_end_message(t_max))
        x = self.positions_m(t_arr)
        if self._z_steps is None:
            self._z_steps = np.diff(self._z)
            self._zdot_steps = np.diff(self._zdot)
        z, zdot = _interpolate(x, self.profile.dx_m, self._z, self._zdot, self.profile.source,
                               self._z_steps, self._zdot_steps)
        if self.events:
            z_event, slope_event = evaluate_events(self.events, x + self._chainage_offset)
            z = z + z_event
            zdot = zdot + self.speed_m_s * slope_event
        return z, zdot

    def displacement(self, t):
        """Displacement under each wheelset, m; shape ``t.shape + (n_wheels,)``."""
        return self.evaluate(t)[0]

    def velocity(self, t):
        """Vertical velocity under each wheelset (V dz/dx), m/s; shape ``t.shape + (n_wheels,)``."""
        return self.evaluate(t)[1]

    def evaluate_scalar(self, t: float):
        """Fast path for one time ``t`` (s): ``(z, zdot)``, each a tuple of n_wheels floats.

        Same values as :meth:`evaluate` (m and m/s) without NumPy overhead; the result for the
        last ``t`` is cached (user functions are often called several times per step).
        """
        if t == self._cached_t:
            return self._cached
        t = float(t)
        lead = self.start_x_m + self.speed_m_s * t
        if not lead <= self._x_end_tolerance:       # also catches NaN
            raise ProfileError(self._beyond_end_message(t))
        z_data = self._z_list
        if z_data is None:
            z_data = self._z_list = self._z.tolist()
            self._zdot_list = self._zdot.tolist()
        zdot_data = self._zdot_list
        inv_dx = self._inv_dx
        last = self._last_index
        z_out = []
        zdot_out = []
        for lag in self._lags:
            x = lead - lag
            if x < 0.0:
                z_out.append(0.0)
                zdot_out.append(0.0)
                continue
            u = x * inv_dx
            j = int(u)
            if j > last:
                j = last
            frac = u - j
            z0 = z_data[j]
            v0 = zdot_data[j]
            z_out.append(z0 + frac * (z_data[j + 1] - z0))
            zdot_out.append(v0 + frac * (zdot_data[j + 1] - v0))
        if self.events:
            speed = self.speed_m_s
            offset = self._chainage_offset
            for i, lag in enumerate(self._lags):
                chainage = lead - lag + offset
                for event in self.events:
                    dz, slope = event.evaluate_scalar(chainage)
                    z_out[i] += dz
                    zdot_out[i] += speed * slope
        result = (tuple(z_out), tuple(zdot_out))
        self._cached_t = t
        self._cached = result
        return result

    def _beyond_end_message(self, t) -> str:
        return (f"t = {float(t):.6g} s is beyond the end of the track profile: wheel 1 reaches its "
                f"end (x = {self._x_end:g} m) at t = {self.duration_s:.6g} s at "
                f"{self.speed_m_s:g} m/s; synthesise a longer profile")

    def __repr__(self) -> str:
        return (f"WheelInputs({self.n_wheels} wheelsets, V = {self.speed_m_s:g} m/s, "
                f"lags {np.round(self.lags_m, 4).tolist()} m, duration {self.duration_s:.4g} s)")
