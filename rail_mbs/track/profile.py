"""Track profiles: seeded synthesis from a spectrum, measured profiles, and wheel inputs.

A :class:`TrackProfile` is a vertical irregularity z(x) with its exact slope dz/dx on a uniform
grid that starts at x = 0. It comes from :func:`synthesize_profile` (SPEC section 2: harmonic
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
  ż_wi(t) = V dz/dx(x0 + V t - d_i) (SPEC section 2).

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
from .spectra import load_spectrum

__all__ = [
    "TrackProfile",
    "synthesize_profile",
    "load_profile_csv",
    "WheelInputs",
    "MIN_PROFILE_POINTS",
    "CSV_COLUMNS",
]

#: Fewest data rows a measured profile may have.
MIN_PROFILE_POINTS = 4
#: Columns a profile CSV may have (x_m and z_m required; dzdx optional).
CSV_COLUMNS = ("x_m", "z_m", "dzdx")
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
    """

    x_m: np.ndarray
    z_m: np.ndarray
    dzdx: np.ndarray
    dx_m: float
    source: str = ""
    seed: int | None = None
    spectrum_name: str | None = None
    fade_in_m: float = 0.0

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
    """Synthesise a band-limited random profile with the given spectrum (SPEC section 2).

    z(x) = Σ_k a_k cos(Ω_k x + φ_k) with Ω_k = k ΔΩ, phases φ_k ~ U(0, 2π) from
    ``numpy.random.default_rng(seed)``, evaluated at all grid points at once by an inverse real
    FFT (O(N log N)); the slope is the spectral derivative Σ -a_k Ω_k sin(Ω_k x + φ_k), exact
    for the series. Only harmonics with Ω_k inside the band [2π/λ_max, 2π/λ_min] are present.

    The amplitude uses a_k² / 2 = the exact integral of S_Ω over the frequency cell of harmonic
    k (cells are the midpoints between neighbouring harmonics, the outer cells ending at the
    band limits). For ΔΩ → 0 this is the SPEC's √(2 S_Ω(Ω_k) ΔΩ); for finite ΔΩ it makes the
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
def load_profile_csv(path, dx_m: float | None = None) -> TrackProfile:
    """Read a measured profile from a CSV file and resample it to a uniform grid.

    File format: an optional block of ``#`` comment lines, then a header naming the columns
    (``x_m`` and ``z_m`` required, ``dzdx`` optional, in any order), then one row per point,
    comma-separated. Blank lines and further ``#`` lines are skipped. Positions must increase
    strictly; any spacing is allowed.

    The profile is shifted so that it starts at x = 0 (the offset is recorded in ``source``)
    and linearly interpolated onto the grid 0, dx, ..., L (L = x_last - x_first). If the file
    has no ``dzdx`` column the slope is the second-order finite difference of the resampled z.
    No fade-in is applied (use :meth:`TrackProfile.with_fade_in`); note that wheels see level
    track before x = 0, so a profile with z(0) ≠ 0 has a step there.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.
    dx_m : float, optional
        Grid step of the resampled profile, m. Default: the median spacing of the file's
        positions, adjusted slightly so the grid ends at L.

    Returns
    -------
    TrackProfile

    Raises
    ------
    ProfileError
        Naming the file and the line: unreadable file, missing/unknown/duplicate columns,
        malformed rows (wrong number of fields, not a number), NaN or infinite values,
        positions that do not increase strictly, fewer than ``MIN_PROFILE_POINTS`` rows.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ProfileError(f"{path}: cannot read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ProfileError(f"{path}: not a text file") from None

    lines = text.splitlines()
    header_index = None
    for i, line in enumerate(lines):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            header_index = i
            break
    if header_index is None:
        raise ProfileError(f"{path}: empty file; expected a header 'x_m,z_m[,dzdx]' and data rows")
    columns = [name.strip() for name in lines[header_index].split(",")]
    problems = []
    for name in columns:
        if name not in CSV_COLUMNS:
            try:
                float(name)
                problems.append(f"the first line must be a header naming the columns "
                                f"({', '.join(CSV_COLUMNS)}), found data '{lines[header_index].strip()}'")
                break
            except ValueError:
                problems.append(f"unknown column '{name}'{closest(name, CSV_COLUMNS)}; allowed: "
                                f"{', '.join(CSV_COLUMNS)}")
    for name in ("x_m", "z_m"):
        if name not in columns and not problems:
            problems.append(f"missing column '{name}' in the header")
    duplicates = sorted({c for c in columns if columns.count(c) > 1})
    if duplicates:
        problems.append(f"duplicate column(s) {', '.join(duplicates)}")
    if problems:
        raise ProfileError(f"{path}, line {header_index + 1}: " + "; ".join(problems))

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
    data = _parse_rows(path, data_lines, line_numbers, len(columns))

    bad = ~np.isfinite(data)
    if np.any(bad):
        row, col = np.argwhere(bad)[0]
        raise ProfileError(f"{path}, line {line_numbers[row]}: {columns[col]} is "
                           f"'{data_lines[row].split(',')[col].strip()}'; NaN and infinite values "
                           f"are not allowed")
    x = data[:, columns.index("x_m")]
    z = data[:, columns.index("z_m")]
    steps = np.diff(x)
    if np.any(steps <= 0):
        row = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise ProfileError(f"{path}, line {line_numbers[row]}: positions must increase strictly; "
                           f"x_m = {x[row]:.10g} follows x_m = {x[row - 1]:.10g} on line "
                           f"{line_numbers[row - 1]}")

    offset = float(x[0])
    x_rel = x - offset
    length = float(x_rel[-1])
    step = float(np.median(steps)) if dx_m is None else positive("dx_m", dx_m, "m", ProfileError)
    n_intervals = max(1, int(round(length / step)))
    if n_intervals + 1 > _MAX_POINTS:
        raise ProfileError(f"{path}: resampling to dx = {step:g} m needs {n_intervals + 1} points; "
                           f"at most {_MAX_POINTS} are allowed (pass a larger dx_m)")
    dx = length / n_intervals
    grid = np.arange(n_intervals + 1) * dx
    z_grid = np.interp(grid, x_rel, z)
    if "dzdx" in columns:
        slope_grid = np.interp(grid, x_rel, data[:, columns.index("dzdx")])
        slope_note = "slope from the file"
    else:
        slope_grid = np.gradient(z_grid, dx, edge_order=2)
        slope_note = "slope by finite differences"
    shift = f", x shifted by {-offset:g} m" if offset != 0.0 else ""
    source = f"{path.name} ({n_rows} rows, resampled to dx {dx:g} m{shift}, {slope_note})"
    return TrackProfile(x_m=grid, z_m=z_grid, dzdx=slope_grid, dx_m=dx, source=source)


def _parse_rows(path, data_lines, line_numbers, n_columns):
    """Parse comma-separated rows fast; on failure, find and name the first bad line."""
    try:
        data = np.loadtxt(io.StringIO("\n".join(data_lines)), delimiter=",", ndmin=2)
        if data.shape[1] == n_columns:
            return data
    except ValueError:
        pass
    for line, lineno in zip(data_lines, line_numbers):
        fields = line.split(",")
        if len(fields) != n_columns:
            raise ProfileError(f"{path}, line {lineno}: {len(fields)} field(s), the header has "
                               f"{n_columns}: '{line}'")
        for field in fields:
            try:
                float(field)
            except ValueError:
                raise ProfileError(f"{path}, line {lineno}: '{field.strip()}' is not a number") from None
    raise ProfileError(f"{path}: could not parse the data rows")  # pragma: no cover


# --------------------------------------------------------------------------------------------
class WheelInputs:
    """Displacement and velocity of the track under each wheelset, as functions of time.

    Wheel 1 (the leading wheelset) is at track position x0 + V t; wheel i, a distance
    d_i = x_w1 - x_wi behind it, is at x0 + V t - d_i and sees

        z_wi(t) = s z(x0 + V t - d_i),      ż_wi(t) = s V dz/dx(x0 + V t - d_i),

    with s the ``scale`` factor. The track is level before x = 0 (z = 0, dz/dx = 0): with the
    default x0 = 0 all wheels start on level track, and each trailing wheel reaches the profile
    d_i / V later than wheel 1 (its time lag t_i = d_i / V, SPEC section 3).

    Parameters
    ----------
    profile : TrackProfile
        The irregularity.
    wheel_positions_m : sequence of float, or an object with a ``wheel_positions_m`` attribute
        Wheelset positions in the car-body frame, x forward, front to back, m; for the SPEC's
        vehicle [l_b + l_w, l_b - l_w, -l_b + l_w, -l_b - l_w]. A
        :class:`rail_mbs.vehicle.definition.Vehicle` may be passed directly.
    speed_m_s : float
        Vehicle speed V, m/s (> 0).
    scale : float, default 1.0
        Factor on the irregularity (e.g. for amplitude studies), dimensionless.
    start_x_m : float, default 0.0
        Track position x0 of wheel 1 at t = 0, m (≤ the profile end).

    Notes
    -----
    Interpolation is linear in z and in dz/dx separately (:meth:`TrackProfile.at`). Times after
    wheel 1 has passed the end of the profile (``t > duration_s``) raise :class:`ProfileError`.
    :meth:`evaluate_scalar` is a pure-Python path for one time at a time (per-step calls from
    the Exudyn model); it caches the last time it was called with.
    """

    def __init__(self, profile: TrackProfile, wheel_positions_m, speed_m_s: float,
                 scale: float = 1.0, start_x_m: float = 0.0):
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
        return _interpolate(x, self.profile.dx_m, self._z, self._zdot, self.profile.source,
                            self._z_steps, self._zdot_steps)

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
