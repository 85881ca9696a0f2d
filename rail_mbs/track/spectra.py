"""Track irregularity spectra: one loader, one :class:`Spectrum` object.

Every spectrum is a data file in ``irregularity/`` (one TOML each, with a ``[meta]`` block that
names its source) or a TOML file anywhere on disk with the same layout. Four formula kinds are
understood (docs/theory.md §2); all spectra are one-sided and spatial:

``german``
    S_Ω(Ω) = A Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)); A is the vertical-profile constant A_v or the
    alignment constant A_a (``direction="alignment"``). File keys: ``A_v_m2_rad_per_m``,
    ``A_a_m2_rad_per_m`` (optional), ``omega_c_rad_per_m``, ``omega_r_rad_per_m``,
    ``omega_s_rad_per_m`` (used only by the cross-level spectrum; kept for completeness).
``fra``
    S_Ω(Ω) = k A_v Ω_c² / (Ω² (Ω² + Ω_c²)). File keys: ``A_v_cm2_rad_per_m`` (as published,
    converted to m² rad/m on load) or ``A_v_m2_rad_per_m``, ``k``, ``omega_c_rad_per_m``.
``china``
    Piecewise power law in spatial frequency n = Ω/2π (cycles/m): S_n(n) = A_i n^(-k_i). File
    keys: ``n_break_per_m`` (the m interior break points), ``A_mm2_per_inv_m`` (m + 1 values,
    S in mm²/(1/m), converted to m² on load) or ``A_m2_per_inv_m``, ``k`` (m + 1 exponents).
    A break point belongs to the segment above it.
``tabulated``
    n–S_n pairs, interpolated linearly in log n – log S (a power law per interval) and
    extrapolated by the end intervals' power laws (only reachable with ``band=False``; the
    band must lie inside the table). File keys: ``n_per_m`` and ``S_n_m2_per_inv_m`` or
    ``S_n_mm2_per_inv_m``. ``irregularity/example-tabulated.toml`` is a template.

Every file also has ``kind``, ``lambda_min_m`` and ``lambda_max_m`` (the wavelength band; outside
it the spectrum is zero) and ``[meta]`` with ``name``, ``source`` and optionally ``description``,
``units``, ``notes``. Unknown keys are errors naming the file and the key.

Units: Ω in rad/m, S_Ω in m²/(rad/m); n in 1/m, S_n in m²/(1/m); f in Hz, the temporal PSD in
m²/Hz. Conversions: S_n(n) = 2π S_Ω(2πn); S_z(f) = (2π/V) S_Ω(2πf/V).

Examples
--------
>>> from rail_mbs.track.spectra import load_spectrum
>>> s = load_spectrum("german-high")
>>> round(s.band_rms() * 1e3, 2)          # RMS over the band 1-500 m, mm
7.19
>>> s.temporal_psd([1.0, 2.0], speed_m_s=350 / 3.6)   # m^2/Hz at 350 km/h
array([1.50773464e-05, 3.97662161e-06])
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..checks import check_choice, positive
from ..data import data_dir, load_toml
from ..errors import SpectrumError, closest

__all__ = ["Spectrum", "load_spectrum", "available_spectra", "KINDS", "DIRECTIONS"]

KINDS = ("german", "fra", "china", "tabulated")
DIRECTIONS = ("vertical", "alignment")

_TWO_PI = 2.0 * math.pi

# Keys every spectrum file has (top level) and the allowed [meta] keys.
_COMMON_KEYS = ("kind", "lambda_min_m", "lambda_max_m", "meta")
_META_REQUIRED = ("name", "source")
_META_OPTIONAL = ("description", "units", "notes")

# Per kind: file key -> (SI constant name, factor to SI, required?). Alternative unit spellings
# of the same constant share the SI name; exactly one of them must be present.
_FILE_KEYS = {
    "german": {
        "A_v_m2_rad_per_m": ("A_vertical", 1.0, True),
        "A_a_m2_rad_per_m": ("A_alignment", 1.0, False),
        "omega_c_rad_per_m": ("omega_c", 1.0, True),
        "omega_r_rad_per_m": ("omega_r", 1.0, True),
        "omega_s_rad_per_m": ("omega_s", 1.0, True),
    },
    "fra": {
        "A_v_cm2_rad_per_m": ("A_v", 1e-4, True),
        "A_v_m2_rad_per_m": ("A_v", 1.0, True),
        "k": ("k", 1.0, True),
        "omega_c_rad_per_m": ("omega_c", 1.0, True),
    },
    "china": {
        "n_break_per_m": ("n_break", 1.0, True),
        "A_mm2_per_inv_m": ("A", 1e-6, True),
        "A_m2_per_inv_m": ("A", 1.0, True),
        "k": ("k", 1.0, True),
    },
    "tabulated": {
        "n_per_m": ("n", 1.0, True),
        "S_n_m2_per_inv_m": ("S_n", 1.0, True),
        "S_n_mm2_per_inv_m": ("S_n", 1e-6, True),
    },
}

# Constants a Spectrum of each kind carries (SI).
_CONSTANT_NAMES = {
    "german": ("A_v", "omega_c", "omega_r", "omega_s"),
    "fra": ("A_v", "k", "omega_c"),
    "china": ("n_break", "A", "k"),
    "tabulated": ("n", "S_n"),
}


# --------------------------------------------------------------------------------------------
# Spectral laws (private): each gives S_Ω(Ω) without band and the exact integral of S_Ω over
# [lo, hi], vectorised. Integrals are written in forms free of catastrophic cancellation so that
# integrals over narrow bins (the synthesis needs ~10^5 of them) keep full precision.

def _atan_difference(a, b):
    """arctan(a) - arctan(b) for a >= b >= 0 (a may be +inf), without cancellation."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    finite = np.isfinite(a)
    a_safe = np.where(finite, a, 0.0)
    near = np.arctan2(a_safe - b, 1.0 + a_safe * b)
    return np.where(finite, near, 0.5 * math.pi - np.arctan(b))


class _GermanLaw:
    def __init__(self, A, omega_c, omega_r):
        self.A, self.c, self.r = float(A), float(omega_c), float(omega_r)

    def s_omega(self, omega):
        w2 = omega * omega
        return self.A * self.c**2 / ((w2 + self.r**2) * (w2 + self.c**2))

    def integral(self, lo, hi):
        # partial fractions: c²/((w²+r²)(w²+c²)) = c²/(c²-r²) [1/(w²+r²) - 1/(w²+c²)]
        c, r = self.c, self.r
        term_r = _atan_difference(hi / r, lo / r) / r
        term_c = _atan_difference(hi / c, lo / c) / c
        return self.A * c**2 / (c**2 - r**2) * (term_r - term_c)


class _FraLaw:
    def __init__(self, A_v, k, omega_c):
        self.kA, self.c = float(k) * float(A_v), float(omega_c)

    def s_omega(self, omega):
        w2 = omega * omega
        with np.errstate(divide="ignore"):
            return self.kA * self.c**2 / (w2 * (w2 + self.c**2))

    def integral(self, lo, hi):
        # c²/(w²(w²+c²)) = 1/w² - 1/(w²+c²)
        c = self.c
        with np.errstate(divide="ignore", invalid="ignore"):
            inverse_part = np.where(np.isinf(hi), 1.0 / lo, (hi - lo) / (lo * hi))
        return self.kA * (inverse_part - _atan_difference(hi / c, lo / c) / c)


class _PowerLawInN:
    """S_n(n) = A_j n^(-k_j) on segment j; segment j spans [breaks[j-1], breaks[j])."""

    def __init__(self, breaks, A, k):
        self.breaks = np.asarray(breaks, dtype=float)
        self.A = np.asarray(A, dtype=float)
        self.k = np.asarray(k, dtype=float)
        full = [self._segment_integral(np.array(j), self.breaks[j - 1], self.breaks[j])
                for j in range(1, len(self.breaks))]
        self.cumulative = np.concatenate([[0.0], np.cumsum(full)])  # over interior segments

    @classmethod
    def from_table(cls, n, S_n):
        n = np.asarray(n, dtype=float)
        S_n = np.asarray(S_n, dtype=float)
        k = -np.log(S_n[1:] / S_n[:-1]) / np.log(n[1:] / n[:-1])
        A = S_n[:-1] * n[:-1] ** k
        return cls(n[1:-1], A, k)

    def s_n(self, n):
        segment = np.searchsorted(self.breaks, n, side="right")
        with np.errstate(divide="ignore"):
            return self.A[segment] * n ** (-self.k[segment])

    def s_omega(self, omega):
        return self.s_n(omega / _TWO_PI) / _TWO_PI

    def _segment_integral(self, j, a, b):
        """∫_a^b A_j n^-k_j dn for 0 < a <= b < inf (arrays), accurate for b close to a."""
        A, k = self.A[j], self.k[j]
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        log_ratio = np.log1p((b - a) / a)
        one_minus_k = 1.0 - k
        unit = np.abs(one_minus_k) < 1e-12
        safe = np.where(unit, 1.0, one_minus_k)
        power = a**one_minus_k * np.expm1(one_minus_k * log_ratio) / safe
        return A * np.where(unit, log_ratio, power)

    def integral(self, lo, hi):
        """∫ S_Ω dΩ over [lo, hi] (rad/m) = ∫ S_n dn over [lo/2π, hi/2π]; 0 < lo <= hi < inf."""
        a = np.asarray(lo, dtype=float) / _TWO_PI
        b = np.asarray(hi, dtype=float) / _TWO_PI
        a, b = np.broadcast_arrays(a, b)
        s_lo = np.searchsorted(self.breaks, a, side="right")
        s_hi = np.searchsorted(self.breaks, b, side="left")
        same = s_lo == s_hi
        # one segment
        result = np.where(same, self._segment_integral(s_lo, a, np.maximum(a, b)), 0.0)
        if not np.all(same):
            m = len(self.breaks)
            top_of_lo = self.breaks[np.minimum(s_lo, m - 1)]
            bottom_of_hi = self.breaks[np.maximum(s_hi - 1, 0)]
            first = self._segment_integral(s_lo, a, np.maximum(a, np.minimum(top_of_lo, b)))
            last = self._segment_integral(s_hi, np.minimum(bottom_of_hi, b), b)
            middle = (self.cumulative[np.clip(s_hi - 1, 0, m - 1)]
                      - self.cumulative[np.clip(s_lo, 0, m - 1)])
            result = np.where(same, result, first + middle + last)
        return result


# --------------------------------------------------------------------------------------------

class Spectrum:
    """A one-sided spatial track irregularity spectrum with its wavelength band.

    Parameters
    ----------
    name : str
        Spectrum name (the file's ``[meta] name``).
    kind : {"german", "fra", "china", "tabulated"}
        Formula kind (see the module docstring).
    constants : dict
        SI constants of the kind: ``german``: ``A_v`` (m² rad/m, the constant for the chosen
        direction), ``omega_c``, ``omega_r``, ``omega_s`` (rad/m); ``fra``: ``A_v`` (m² rad/m),
        ``k`` (-), ``omega_c`` (rad/m); ``china``: ``n_break`` (1/m), ``A`` (m²/(1/m) at n = 1/m),
        ``k`` (-); ``tabulated``: ``n`` (1/m), ``S_n`` (m²/(1/m)). Treat as read-only.
    lambda_min_m, lambda_max_m : float
        Wavelength band, m; the spectrum is zero outside it.
    source, description, units : str
        Citation and text from the file's ``[meta]`` block.
    direction : {"vertical", "alignment"}
        Which irregularity the constants describe.
    path : pathlib.Path or None
        The file the spectrum was read from.

    Attributes
    ----------
    omega_min, omega_max : float
        Band limits in rad/m, 2π/λ_max and 2π/λ_min.
    """

    def __init__(self, name, kind, constants, lambda_min_m, lambda_max_m, source="",
                 description="", units="", direction="vertical", path=None):
        check_choice(f"spectrum '{name}': kind", kind, KINDS, SpectrumError)
        check_choice(f"spectrum '{name}': direction", direction, DIRECTIONS, SpectrumError)
        missing = [key for key in _CONSTANT_NAMES[kind] if key not in constants]
        extra = [key for key in constants if key not in _CONSTANT_NAMES[kind]]
        if missing or extra:
            raise SpectrumError(f"spectrum '{name}' (kind {kind}): constants must be exactly "
                                f"{', '.join(_CONSTANT_NAMES[kind])}; missing {missing}, unknown {extra}")
        self.name = str(name)
        self.kind = kind
        self.direction = direction
        self.constants = {key: (np.array(value, dtype=float) if np.ndim(value) else float(value))
                          for key, value in constants.items()}
        self.lambda_min_m, self.lambda_max_m = _checked_band(name, lambda_min_m, lambda_max_m)
        self.source = str(source)
        self.description = str(description)
        self.units = str(units)
        self.path = None if path is None else Path(path)
        self._law = self._build_law()
        if kind == "tabulated":
            n = self.constants["n"]
            if 1.0 / self.lambda_max_m < n[0] * (1 - 1e-12) or 1.0 / self.lambda_min_m > n[-1] * (1 + 1e-12):
                raise SpectrumError(
                    f"spectrum '{name}': band {self.lambda_min_m:g}-{self.lambda_max_m:g} m "
                    f"(n = {1 / self.lambda_max_m:g}-{1 / self.lambda_min_m:g} 1/m) is not inside the "
                    f"table (n = {n[0]:g}-{n[-1]:g} 1/m)")

    def _build_law(self):
        c = self.constants
        if self.kind == "german":
            return _GermanLaw(c["A_v"], c["omega_c"], c["omega_r"])
        if self.kind == "fra":
            return _FraLaw(c["A_v"], c["k"], c["omega_c"])
        if self.kind == "china":
            return _PowerLawInN(c["n_break"], c["A"], c["k"])
        return _PowerLawInN.from_table(c["n"], c["S_n"])

    # -- band ------------------------------------------------------------------------------
    @property
    def omega_min(self) -> float:
        """Lower band limit 2π/λ_max, rad/m."""
        return _TWO_PI / self.lambda_max_m

    @property
    def omega_max(self) -> float:
        """Upper band limit 2π/λ_min, rad/m."""
        return _TWO_PI / self.lambda_min_m

    def frequency_band_hz(self, speed_m_s: float) -> tuple[float, float]:
        """Temporal frequency band (V/λ_max, V/λ_min) in Hz at speed ``speed_m_s`` (m/s)."""
        speed = positive("speed_m_s", speed_m_s, "m/s")
        return speed / self.lambda_max_m, speed / self.lambda_min_m

    def with_band(self, lambda_min_m=None, lambda_max_m=None) -> "Spectrum":
        """A copy with another wavelength band (m); ``None`` keeps the current limit."""
        return Spectrum(self.name, self.kind, self.constants,
                        self.lambda_min_m if lambda_min_m is None else lambda_min_m,
                        self.lambda_max_m if lambda_max_m is None else lambda_max_m,
                        source=self.source, description=self.description, units=self.units,
                        direction=self.direction, path=self.path)

    # -- evaluation ------------------------------------------------------------------------
    def S_omega(self, omega, band: bool = True):
        """Spatial PSD S_Ω(Ω) in m²/(rad/m).

        Parameters
        ----------
        omega : float or array_like
            Angular spatial frequency Ω, rad/m.
        band : bool, default True
            If True the spectrum is zero outside [omega_min, omega_max]. With False the formula
            is evaluated everywhere Ω > 0 (FRA is infinite at Ω = 0). Negative Ω give 0 (the
            spectrum is one-sided).

        Returns
        -------
        float or ndarray
            Same shape as ``omega``.
        """
        omega_arr = np.asarray(omega, dtype=float)
        if band:
            inside = (omega_arr >= self.omega_min) & (omega_arr <= self.omega_max)
        else:
            inside = omega_arr >= 0.0
        out = np.zeros(omega_arr.shape)
        out[inside] = self._law.s_omega(omega_arr[inside])
        return float(out) if out.ndim == 0 else out

    def S_n(self, n, band: bool = True):
        """Spatial PSD over cycles per metre, S_n(n) = 2π S_Ω(2πn), in m²/(1/m).

        Parameters
        ----------
        n : float or array_like
            Spatial frequency, 1/m (cycles per metre).
        band : bool, default True
            Zero outside the wavelength band if True.
        """
        return _TWO_PI * self.S_omega(_TWO_PI * np.asarray(n, dtype=float), band=band)

    def temporal_psd(self, f_hz, speed_m_s: float, band: bool = True):
        """One-sided temporal PSD of the irregularity seen at speed V, in m²/Hz.

        S_z(f) = (2π/V) S_Ω(2πf/V), equivalently S_n(f/V)/V.

        Parameters
        ----------
        f_hz : float or array_like
            Frequency, Hz.
        speed_m_s : float
            Vehicle speed V, m/s (positive).
        band : bool, default True
            Zero outside V/λ_max ... V/λ_min if True.
        """
        speed = positive("speed_m_s", speed_m_s, "m/s")
        omega = _TWO_PI * np.asarray(f_hz, dtype=float) / speed
        return (_TWO_PI / speed) * self.S_omega(omega, band=band)

    def variance_between(self, omega_low, omega_high, band: bool = True):
        """Exact ∫ S_Ω dΩ over [omega_low, omega_high] (rad/m), in m²; vectorised.

        With ``band=True`` the interval is first clipped to the band. Limits may be arrays
        (broadcast); empty intervals give 0.
        """
        lo = np.asarray(omega_low, dtype=float)
        hi = np.asarray(omega_high, dtype=float)
        if band:
            lo = np.clip(lo, self.omega_min, self.omega_max)
            hi = np.clip(hi, self.omega_min, self.omega_max)
        lo, hi = np.broadcast_arrays(lo, hi)
        nonempty = hi > lo
        out = np.zeros(lo.shape)
        if np.any(nonempty):
            lo_used = lo[nonempty]
            if np.any(lo_used < 0.0):
                raise SpectrumError(f"spectrum '{self.name}': integration limits must be >= 0 rad/m")
            if self.kind != "german" and np.any(lo_used == 0.0):
                raise SpectrumError(f"spectrum '{self.name}': the integral from Ω = 0 diverges "
                                    f"for kind {self.kind}; keep band=True")
            out[nonempty] = self._law.integral(lo_used, hi[nonempty])
        return float(out) if out.ndim == 0 else out

    def band_variance(self) -> float:
        """σ² = ∫ S_Ω dΩ over the band, m² (closed form per kind, not quadrature)."""
        return float(self.variance_between(self.omega_min, self.omega_max))

    def band_rms(self) -> float:
        """σ = sqrt(band_variance()), m."""
        return math.sqrt(self.band_variance())

    # -- presentation ----------------------------------------------------------------------
    @property
    def label(self) -> str:
        """Name, with the direction appended when it is not the vertical profile."""
        return self.name if self.direction == "vertical" else f"{self.name} ({self.direction})"

    def to_dict(self) -> dict:
        """Plain description (JSON-serialisable): name, kind, band, source, constants."""
        return {
            "name": self.name,
            "kind": self.kind,
            "direction": self.direction,
            "description": self.description,
            "lambda_min_m": self.lambda_min_m,
            "lambda_max_m": self.lambda_max_m,
            "band_rms_m": self.band_rms(),
            "source": self.source,
            "constants_si": {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                             for k, v in self.constants.items()},
            "path": None if self.path is None else str(self.path),
        }

    def __repr__(self) -> str:
        return (f"Spectrum({self.name!r}, kind={self.kind!r}, direction={self.direction!r}, "
                f"band={self.lambda_min_m:g}-{self.lambda_max_m:g} m)")


# --------------------------------------------------------------------------------------------

def _checked_band(name, lambda_min_m, lambda_max_m) -> tuple[float, float]:
    try:
        lo, hi = float(lambda_min_m), float(lambda_max_m)
    except (TypeError, ValueError):
        raise SpectrumError(f"spectrum '{name}': band limits must be numbers (m), got "
                            f"{lambda_min_m!r}, {lambda_max_m!r}") from None
    if not (0.0 < lo < hi < math.inf):
        raise SpectrumError(f"spectrum '{name}': need 0 < lambda_min_m < lambda_max_m < inf, "
                            f"got {lo:g}, {hi:g} m")
    return lo, hi


def available_spectra() -> list[str]:
    """Names of the spectra shipped in ``irregularity/`` (file stems), sorted."""
    return sorted(p.stem for p in data_dir("irregularity").glob("*.toml"))


def load_spectrum(name_or_path, direction: str = "vertical") -> Spectrum:
    """Load a spectrum by name (a file in ``irregularity/``) or from a TOML path.

    Parameters
    ----------
    name_or_path : str, os.PathLike or Spectrum
        A name from :func:`available_spectra`, or a path to a TOML file (anything ending in
        ``.toml`` or containing a path separator). A :class:`Spectrum` is returned as is.
    direction : {"vertical", "alignment"}, default "vertical"
        Which constant of a ``german`` spectrum to use (A_v or A_a). The other kinds describe
        the vertical profile only and reject ``"alignment"``.

    Returns
    -------
    Spectrum

    Raises
    ------
    SpectrumError
        Unknown name (the message lists the available names and the closest match), a file
        that breaks a rule (the message names the file and the key), or an unknown direction.
    """
    if isinstance(name_or_path, Spectrum):
        return name_or_path
    text = os.fspath(name_or_path)
    if direction not in DIRECTIONS:
        raise SpectrumError(f"unknown direction '{direction}'{closest(str(direction), DIRECTIONS)}; "
                            f"valid: {', '.join(DIRECTIONS)}")
    looks_like_path = (text.endswith(".toml") or os.sep in text or "/" in text
                       or not isinstance(name_or_path, str))
    if looks_like_path:
        path = Path(text)
        if not path.is_file():
            raise SpectrumError(f"spectrum file {path} does not exist")
        return _spectrum_from_file(path, direction, expected_name=None)
    names = available_spectra()
    if text not in names:
        raise SpectrumError(f"unknown spectrum '{text}'{closest(text, names)}; "
                            f"available: {', '.join(names)}")
    return _spectrum_from_file(data_dir("irregularity") / f"{text}.toml", direction,
                               expected_name=text)


def _spectrum_from_file(path: Path, direction: str, expected_name) -> Spectrum:
    doc = load_toml(path, SpectrumError)
    errors: list[str] = []
    kind = doc.get("kind")
    if kind not in KINDS:
        if kind is None:
            errors.append("missing key 'kind'")
        else:
            errors.append(f"kind: '{kind}' is not one of {', '.join(KINDS)}{closest(str(kind), KINDS)}")
        raise SpectrumError(f"{path}: " + "; ".join(errors))
    file_keys = _FILE_KEYS[kind]
    allowed = set(_COMMON_KEYS) | set(file_keys)
    for key in doc:
        if key not in allowed:
            errors.append(f"unknown key '{key}' for kind {kind}{closest(key, allowed)}")

    meta = doc.get("meta")
    if not isinstance(meta, dict):
        errors.append("missing [meta] block (name, source, description, units)")
        meta = {}
    meta_allowed = _META_REQUIRED + _META_OPTIONAL
    for key in meta:
        if key not in meta_allowed:
            errors.append(f"unknown key 'meta.{key}'{closest(key, meta_allowed)}")
        elif not isinstance(meta[key], str):
            errors.append(f"meta.{key} must be a string")
    for key in _META_REQUIRED:
        if key not in meta:
            errors.append(f"missing key 'meta.{key}'")
    name = meta.get("name", path.stem)
    if expected_name is not None and "name" in meta and name != expected_name:
        errors.append(f"meta.name '{name}' differs from the file name '{expected_name}'")

    band = []
    for key in ("lambda_min_m", "lambda_max_m"):
        value = doc.get(key)
        if value is None:
            errors.append(f"missing key '{key}'")
        elif not _is_number(value) or not value > 0:
            errors.append(f"{key} must be a positive number (m), got {value!r}")
        else:
            band.append(float(value))

    si: dict = {}
    seen_for: dict = {}
    for key, (si_name, factor, required) in file_keys.items():
        if key not in doc:
            continue
        if si_name in seen_for:
            errors.append(f"give only one of '{seen_for[si_name]}' and '{key}'")
            continue
        seen_for[si_name] = key
        value = doc[key]
        array = kind in ("china", "tabulated")
        if array:
            if not (isinstance(value, list) and value and all(_is_number(v) for v in value)):
                errors.append(f"{key} must be a non-empty list of numbers, got {value!r}")
                continue
            si[si_name] = np.array(value, dtype=float) * factor
        else:
            if not _is_number(value):
                errors.append(f"{key} must be a number, got {value!r}")
                continue
            si[si_name] = float(value) * factor
    required_names = {}
    for key, (si_name, _factor, required) in file_keys.items():
        if required:
            required_names.setdefault(si_name, []).append(key)
    for si_name, keys in required_names.items():
        if si_name not in si and not any(k in seen_for.values() for k in keys):
            errors.append("missing key " + " or ".join(f"'{k}'" for k in keys))

    if not errors:
        errors.extend(_semantic_errors(kind, si, doc))
    if kind != "german" and direction != "vertical":
        errors.append(f"direction '{direction}' requested, but kind {kind} describes the vertical "
                      f"profile only")
    if kind == "german" and direction == "alignment" and "A_alignment" not in si and not errors:
        errors.append("direction 'alignment' requested, but the file has no 'A_a_m2_rad_per_m'")
    if errors:
        raise SpectrumError(f"{path}: " + "; ".join(errors))

    if kind == "german":
        constants = {"A_v": si["A_vertical"] if direction == "vertical" else si["A_alignment"],
                     "omega_c": si["omega_c"], "omega_r": si["omega_r"], "omega_s": si["omega_s"]}
    else:
        constants = si
    try:
        return Spectrum(name, kind, constants, band[0], band[1], source=meta.get("source", ""),
                        description=meta.get("description", ""), units=meta.get("units", ""),
                        direction=direction, path=path)
    except SpectrumError as exc:
        raise SpectrumError(f"{path}: {exc}") from None


def _semantic_errors(kind, si, doc) -> list[str]:
    errors = []
    keys = {v[0]: k for k, v in _FILE_KEYS[kind].items() if k in doc}
    if kind in ("german", "fra"):
        for si_name, value in si.items():
            if not value > 0:
                errors.append(f"{keys[si_name]} must be positive, got {value:g}")
        if kind == "german" and not errors and not si["omega_c"] > si["omega_r"]:
            errors.append("omega_c_rad_per_m must exceed omega_r_rad_per_m")
    elif kind == "china":
        breaks, A, k = si["n_break"], si["A"], si["k"]
        if len(A) != len(breaks) + 1 or len(k) != len(breaks) + 1:
            errors.append(f"{keys['A']} and k need len(n_break_per_m) + 1 = {len(breaks) + 1} "
                          f"entries, got {len(A)} and {len(k)}")
        if np.any(breaks <= 0) or np.any(np.diff(breaks) <= 0):
            errors.append("n_break_per_m must be positive and strictly increasing")
        if np.any(A <= 0):
            errors.append(f"{keys['A']} must be positive")
    else:
        n, S = si["n"], si["S_n"]
        if len(n) != len(S):
            errors.append(f"n_per_m and {keys['S_n']} must have equal lengths, got {len(n)} and {len(S)}")
        elif len(n) < 2:
            errors.append("a tabulated spectrum needs at least 2 pairs")
        if np.any(n <= 0) or np.any(np.diff(n) <= 0):
            errors.append("n_per_m must be positive and strictly increasing")
        if np.any(S <= 0):
            errors.append(f"{keys['S_n']} must be positive (log-log interpolation)")
    return errors


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
