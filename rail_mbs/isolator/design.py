"""Design of an HSLDS isolator for an under-frame absorber (docs/theory.md §6).

Given the absorber mass m, the number of mounts n and the suspension frequency f (or the
target stiffness directly), each mount must carry W = m g/n with tangent stiffness
k_a,opt = (2π f)² m/n at its static equilibrium. :func:`design_isolator` searches a
catalogue-like space and returns the chosen :class:`IsolatorDesign`.

Search space
------------
* Discs: DIN 2093-like outer/inner diameters (D 40–250 mm, D/d ≈ 1.96), sheet thicknesses
  1–14 mm with 16 ≤ D/t ≤ 50, free heights h₀ = α t rounded to 0.01 mm, with
  α ∈ {0.8, 1.0, 1.1, 1.2, 1.25, 1.3, 1.35, 1.4, ≈√2} (rounded down, so never above √2) for
  stacks of 1–40 discs in series and 1–4 nested in parallel, and
  α ∈ {1.5, 1.6, 1.7, 1.8, 2.0, 2.2, 2.5, 2.8} for single discs (no series) with 1–8 nested
  in parallel (the series-stack rule of docs/theory.md §6).
* Operating point: every disc flat at equilibrium, x_eq = h₀ (where its tangent is smallest,
  so the isolator tangent is smallest at equilibrium and rises symmetrically about it). The
  rubber then follows from the tangent, k_z = k_a,opt − (n_p/n_s) k_d(h₀), and the rubber's share
  of the sag from the force balance, δ_st = (W − n_p κ α)/k_z; the preload is
  X_pre = n_s h₀ − δ_st.

Requirements (each candidate)
-----------------------------
1. k_z > 0, and δ_st ≥ the working amplitude A: over ±A the mount stays off its rebound stop
   (rubber in compression, stack off its preload bolt), and X_pre ≥ 0.
2. Tangent within ±tolerance of k_a,opt over ±A, and each disc's stroke A/n_s ≤ h₀; the bump
   stop, at the clearance c (default A + :data:`STOP_MARGIN_M`) beyond equilibrium, lies within
   the construction's travel (every disc at most at its mirrored cone, 2h₀: n_s h₀ ≥ c).
3. |σ_OM| ≤ 1600 MPa at the largest disc deflection between the stops, h₀ + c/n_s (DIN 2092
   nominal stress).

Stops
-----
Every design carries :class:`~rail_mbs.isolator.MountStops`: the rebound stop at the
installed state (u = 0, the preload bolt) and the bump stop at u_eq + c, both elastic with
stiffness :data:`STOP_STIFFNESS_FACTOR` × k_a,opt unless given; with them the mount's force law
holds over the whole travel.

Selection
---------
Among the candidates that meet all three, keep those whose static deflection δ_st is within
50 % of the smallest one found; of these take the fewest discs (n_s n_p), then the least steel
(disc volume × count), then the smallest δ_st. The chosen design is rebuilt as an
:class:`~rail_mbs.isolator.model.HSLDSIsolator` and re-checked with its own methods (equilibrium,
stability, working range).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checks import positive
from ..errors import InputError, IsolatorDesignError, VehicleFileError
from ..io import write_text
from ..plotting import new_figure
from ..vehicle.definition import GRAVITY, Vehicle
from .disc_spring import (
    DiscSpring, DiscStack, QUASI_ZERO_ALPHA, SPRING_STEEL_POISSON_RATIO,
    SPRING_STEEL_SIGMA_OM_LIMIT_PA, SPRING_STEEL_YOUNGS_MODULUS_PA, diameter_ratio_factors,
)
from .model import HSLDSIsolator, MountStops

__all__ = ["IsolatorDesign", "design_isolator", "design_hslds_mounts", "target_stiffness", "GRAVITY",
           "DIAMETERS_M", "THICKNESSES_M", "SERIES_ALPHAS", "SINGLE_ALPHAS", "STOP_MARGIN_M",
           "STOP_STIFFNESS_FACTOR", "STACK_CONSTRUCTION", "mount_from_hardware",
           "with_seat_adjusted", "mount_tolerance_metrics", "write_frozen_mount"]

#: (outer, inner) diameters (m), DIN 2093-like.
DIAMETERS_M = tuple((D / 1000.0, d / 1000.0) for D, d in (
    (40, 20.4), (45, 22.4), (50, 25.4), (56, 28.5), (63, 31.0), (71, 36.0), (80, 41.0),
    (90, 46.0), (100, 51.0), (112, 57.0), (125, 64.0), (140, 72.0), (160, 82.0), (180, 92.0),
    (200, 102.0), (225, 112.0), (250, 127.0)))
#: Sheet thicknesses (m).
THICKNESSES_M = tuple(t / 1000.0 for t in (
    1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 4.0, 4.5, 5.0, 5.5, 6.0,
    7.0, 8.0, 10.0, 12.0, 14.0))
#: h₀/t for discs that may be stacked in series (all ≤ √2).
SERIES_ALPHAS = (0.8, 1.0, 1.1, 1.2, 1.25, 1.3, 1.35, 1.4, QUASI_ZERO_ALPHA)
#: h₀/t for discs used singly or nested in parallel only (negative stiffness near flat).
SINGLE_ALPHAS = (1.5, 1.6, 1.7, 1.8, 2.0, 2.2, 2.5, 2.8)
_SLENDERNESS_RANGE = (16.0, 50.0)  # D/t
_MAX_SERIES = 40
_MAX_PARALLEL_SERIES = 4
_MAX_PARALLEL_SINGLE = 8
_DEFLECTION_BAND = 0.5  # keep candidates with δ_st within 50 % of the best
_H0_STEPS_PER_M = 1e5   # free heights on a 0.01 mm grid
#: Default bump-stop clearance beyond the working range (m): the stop is reached at
#: u_eq + working range + this margin.
STOP_MARGIN_M = 0.005
#: Default contact stiffness of both stops as a multiple of the mount's tangent at equilibrium.
#: Stiff enough that at four times the source paper's track irregularity the mounts run at most
#: a few millimetres past a stop (10x would let them run tens of millimetres past).
STOP_STIFFNESS_FACTOR = 1000.0
#: How the stack lets its discs pass through flat (which the design's equilibrium is).
STACK_CONSTRUCTION = ("discs separated by spacer rings at alternating inner and outer rims "
                      "(a single disc: outer-rim seat, loaded at the inner rim), so each disc "
                      "may deflect through flat towards its mirrored cone; limit 2 h0 per disc")


def target_stiffness(mass_kg: float, mounts: int, frequency_hz: float) -> float:
    """k_a,opt = (2π f)² m/n (N/m per mount)."""
    return (2.0 * math.pi * frequency_hz) ** 2 * mass_kg / mounts


@dataclass(frozen=True)
class IsolatorDesign:
    """A designed HSLDS isolator and the numbers that justify it (SI units).

    Attributes
    ----------
    isolator : HSLDSIsolator
        The isolator (one mount).
    mass_kg, mounts, gravity : float, int, float
        The request: absorber mass (kg), number of mounts, g (m/s²).
    frequency_hz : float
        Suspension frequency √(n k_a,opt/m)/2π (Hz) (given or implied by the target).
    target_stiffness_n_per_m : float
        k_a,opt per mount (N/m).
    static_load_n : float
        W = m g/n (N).
    static_deflection_m : float
        u_eq, the mount's sag under W from its installed state: the rubber's share δ_st (m).
    working_range_m : float
        Achieved symmetric amplitude (m) about u_eq over which the tangent stays within
        ±tolerance of k_a,opt (clipped to the loaded branch).
    working_interval_m : (float, float)
        The same as an interval of compression u (m), possibly asymmetric.
    requested_working_range_m, tolerance : float
        The request (m, relative).
    max_sigma_om_pa : float
        |σ_OM| at the largest disc deflection between the stops, at the bump stop (Pa).
    candidates_checked, candidates_feasible : int
        Size of the search and of its feasible set.
    origin : str
        ``"design"`` (found by :func:`design_isolator`) or the vehicle file whose
        ``[hslds_mount]`` section gave the mount.
    """

    isolator: HSLDSIsolator
    mass_kg: float
    mounts: int
    gravity: float
    frequency_hz: float
    target_stiffness_n_per_m: float
    static_load_n: float
    static_deflection_m: float
    working_range_m: float
    working_interval_m: tuple
    requested_working_range_m: float
    tolerance: float
    max_sigma_om_pa: float
    candidates_checked: int = 0
    candidates_feasible: int = 0
    origin: str = "design"

    @property
    def stops(self):
        """The mount's :class:`~rail_mbs.isolator.MountStops`."""
        return self.isolator.stops

    @property
    def bump_stop_clearance_m(self) -> float:
        """Compression from equilibrium to the bump stop (m)."""
        return self.isolator.upper_limit_m - self.static_deflection_m

    @property
    def rebound_stop_clearance_m(self) -> float:
        """Extension from equilibrium to the rebound stop (m)."""
        return self.static_deflection_m - self.isolator.lower_limit_m

    @property
    def stack(self) -> DiscStack:
        """The disc stack of the mount."""
        return self.isolator.stack

    @property
    def disc(self) -> DiscSpring:
        """One disc of the stack."""
        return self.isolator.stack.disc

    @property
    def tangent_stiffness_n_per_m(self) -> float:
        """Tangent at the static equilibrium (N/m)."""
        return float(self.isolator.tangent_stiffness(self.static_deflection_m))

    @property
    def linear_static_deflection_m(self) -> float:
        """Sag of a linear isolator of the same stiffness, W/k_a,opt = g/(2π f)² (m)."""
        return self.static_load_n / self.target_stiffness_n_per_m

    @property
    def disc_deflection_at_equilibrium_m(self) -> float:
        """Each disc's deflection from free at equilibrium (m)."""
        return float(self.isolator.disc_deflection(self.static_deflection_m))

    def to_json(self) -> dict:
        """JSON-ready dict with the contract keys (SI) and a few more.

        ``working_range_m`` is the achieved symmetric amplitude (m); ``working_interval_m`` is
        [u_lo, u_hi] in compression from the installed state (m).
        """
        iso, stack, disc = self.isolator, self.stack, self.disc
        return {
            "disc": {
                "outer_diameter_m": disc.outer_diameter_m,
                "inner_diameter_m": disc.inner_diameter_m,
                "thickness_m": disc.thickness_m,
                "free_height_m": disc.free_height_m,
                "series": int(stack.series),
                "parallel": int(stack.parallel),
                "youngs_modulus_pa": disc.youngs_modulus_pa,
                "poisson_ratio": disc.poisson_ratio,
                "alpha": disc.alpha,
            },
            "rubber_stiffness_n_per_m": iso.rubber_stiffness_n_per_m,
            "disc_deflection_at_equilibrium_m": self.disc_deflection_at_equilibrium_m,
            "target_stiffness_n_per_m": self.target_stiffness_n_per_m,
            "tangent_stiffness_n_per_m": self.tangent_stiffness_n_per_m,
            "static_deflection_m": self.static_deflection_m,
            "linear_static_deflection_m": self.linear_static_deflection_m,
            "working_range_m": self.working_range_m,
            "working_interval_m": [float(self.working_interval_m[0]),
                                   float(self.working_interval_m[1])],
            "requested_working_range_m": self.requested_working_range_m,
            "tolerance": self.tolerance,
            "preload_deflection_m": iso.preload_deflection_m,
            "preload_force_n": iso.preload_force_n,
            "static_load_n": self.static_load_n,
            "disc_stack_force_at_equilibrium_n": float(iso.stack_force(self.static_deflection_m)),
            "stack_free_length_m": stack.free_length_m,
            "max_sigma_om_pa": self.max_sigma_om_pa,
            "stops": iso.stops.to_json() if iso.stops is not None else None,
            "rebound_stop_clearance_m": self.rebound_stop_clearance_m,
            "bump_stop_clearance_m": self.bump_stop_clearance_m,
            "stack_construction": STACK_CONSTRUCTION,
            "construction_travel_m": iso.travel_m,
            "sigma_om_limit_pa": SPRING_STEEL_SIGMA_OM_LIMIT_PA,
            "mass_kg": self.mass_kg,
            "mounts": int(self.mounts),
            "frequency_hz": self.frequency_hz,
            "gravity_m_per_s2": self.gravity,
            "origin": self.origin,
        }

    def hardware(self) -> dict:
        """The mount as a vehicle file's ``[hslds_mount]`` section (SI, file key names)."""
        iso, disc, stops = self.isolator, self.disc, self.isolator.stops
        out = {"outer_diameter": disc.outer_diameter_m, "inner_diameter": disc.inner_diameter_m,
               "thickness": disc.thickness_m, "free_height": disc.free_height_m,
               "series": int(self.stack.series), "parallel": int(self.stack.parallel),
               "youngs_modulus": disc.youngs_modulus_pa, "poisson_ratio": disc.poisson_ratio,
               "rubber_stiffness": iso.rubber_stiffness_n_per_m,
               "preload_deflection": iso.preload_deflection_m,
               "max_disc_deflection": iso.max_disc_deflection_m}
        if stops is not None:
            out.update({"bump_stop_deflection": stops.bump_deflection_m,
                        "bump_stop_stiffness": stops.bump_stiffness_n_per_m,
                        "bump_stop_damping": stops.bump_damping_n_s_per_m,
                        "rebound_stop_free_play": abs(stops.rebound_deflection_m),
                        "rebound_stop_stiffness": stops.rebound_stiffness_n_per_m,
                        "rebound_stop_damping": stops.rebound_damping_n_s_per_m,
                        "stop_smoothing": stops.smoothing_m})
        return out

    def to_toml(self, unit: str | None = None) -> str:
        """:meth:`hardware` as TOML text: a ``[hslds_mount]`` section (``[hslds_mounts.<unit>]``
        for a unit of a vehicle's equipment list) to paste into (or append to) a vehicle file,
        so the design can be frozen, edited and simulated."""
        section = "hslds_mount" if unit is None else f"hslds_mounts.{unit}"
        lines = [f"# HSLDS mount: {self.mass_kg:.6g} kg on {self.mounts} mounts, tangent "
                 f"{self.tangent_stiffness_n_per_m:.6g} N/m at u_eq = "
                 f"{self.static_deflection_m:.6g} m under {self.static_load_n:.6g} N",
                 f"# stack construction: {STACK_CONSTRUCTION}", f"[{section}]"]
        for key, value in self.hardware().items():
            lines.append(f"{key} = {value!r}" if isinstance(value, int) else
                         f"{key} = {float(value)!r}")
        return "\n".join(lines) + "\n"

    def format_table(self) -> str:
        """Human-readable summary (mm, kN/m, MPa for reading; the JSON stays SI)."""
        iso, stack, disc = self.isolator, self.stack, self.disc
        rows = [
            ("absorber mass / mounts", f"{self.mass_kg:.6g} kg on {self.mounts} mounts"),
            ("suspension frequency", f"{self.frequency_hz:.4g} Hz"),
            ("static load per mount", f"{self.static_load_n:.6g} N"),
            ("target stiffness k_a,opt", f"{self.target_stiffness_n_per_m / 1e3:.5g} kN/m"),
            ("tangent at equilibrium", f"{self.tangent_stiffness_n_per_m / 1e3:.5g} kN/m"),
            ("disc D / d / t / h0",
             f"{disc.outer_diameter_m * 1e3:.4g} / {disc.inner_diameter_m * 1e3:.4g} / "
             f"{disc.thickness_m * 1e3:.4g} / {disc.free_height_m * 1e3:.4g} mm "
             f"(h0/t = {disc.alpha:.4g})"),
            ("stack", f"{stack.series} in series x {stack.parallel} in parallel "
                      f"({stack.number_of_discs} discs, free length "
                      f"{stack.free_length_m * 1e3:.4g} mm)"),
            ("rubber stiffness k_z", f"{iso.rubber_stiffness_n_per_m / 1e3:.5g} kN/m"),
            ("installed stack compression", f"{iso.preload_deflection_m * 1e3:.4g} mm "
                                            f"(preload {iso.preload_force_n:.6g} N)"),
            ("disc deflection at equilibrium",
             f"{self.disc_deflection_at_equilibrium_m * 1e3:.4g} mm (flat at "
             f"{disc.free_height_m * 1e3:.4g} mm)"),
            ("static deflection (HSLDS)", f"{self.static_deflection_m * 1e3:.4g} mm"),
            ("static deflection (linear)", f"{self.linear_static_deflection_m * 1e3:.4g} mm"),
            ("working range (±{:.0%})".format(self.tolerance),
             f"±{self.working_range_m * 1e3:.4g} mm (requested "
             f"±{self.requested_working_range_m * 1e3:.4g} mm)"),
            ("max |sigma_OM| (at bump stop)", f"{self.max_sigma_om_pa / 1e6:.0f} MPa "
                               f"(limit {SPRING_STEEL_SIGMA_OM_LIMIT_PA / 1e6:.0f} MPa)"),
        ]
        stops = iso.stops
        if stops is not None:
            rows += [
                ("rebound stop", f"u = {stops.rebound_deflection_m * 1e3:.4g} mm "
                                 f"({self.rebound_stop_clearance_m * 1e3:.4g} mm below "
                                 f"equilibrium), {stops.rebound_stiffness_n_per_m / 1e6:.4g} MN/m"),
                ("bump stop", f"u = {stops.bump_deflection_m * 1e3:.4g} mm "
                              f"({self.bump_stop_clearance_m * 1e3:.4g} mm above equilibrium), "
                              f"{stops.bump_stiffness_n_per_m / 1e6:.4g} MN/m"),
                ("stack construction", STACK_CONSTRUCTION),
                ("construction travel", f"{iso.travel_m * 1e3:.4g} mm of compression"),
            ]
        width = max(len(name) for name, _ in rows)
        return "\n".join(f"{name:<{width}}  {value}" for name, value in rows)

    def plot(self, span_factor: float = 2.5, points: int = 601):
        """Fig. 12: force and tangent stiffness about equilibrium (a matplotlib Figure).

        Left: force of mount, rubber and disc stack (kN) with the static load; right: tangent
        stiffness (kN/m) with k_a,opt, its ±tolerance band and the working range shaded,
        over ±``span_factor`` × the requested working range (``points`` samples).
        Abscissa: v = u − u_eq (mm), positive in compression.
        """
        design = self
        iso = design.isolator
        u_eq = design.static_deflection_m
        span = span_factor * design.requested_working_range_m
        u = np.linspace(max(0.0, u_eq - span), min(iso.travel_m, u_eq + span), points)
        v_mm = (u - u_eq) * 1e3
        k_opt = design.target_stiffness_n_per_m
        lo, hi = design.working_interval_m
        fig, axes = new_figure(1, 2, width=11.0, height=4.2)
        ax_f, ax_k = axes.flat

        ax_f.plot(v_mm, iso.force(u) / 1e3, label="isolator")
        ax_f.plot(v_mm, iso.stack_force(u) / 1e3, ls="--", label="disc stack")
        ax_f.plot(v_mm, iso.rubber_force(u) / 1e3, ls="-.", label="rubber")
        ax_f.axhline(design.static_load_n / 1e3, color="0.3", lw=0.8, ls=":",
                     label=f"static load {design.static_load_n / 1e3:.4g} kN")
        if u[0] == 0.0:  # the plotted span reaches the installed state: mark the preload stop
            for ax in (ax_f, ax_k):
                ax.axvline(-u_eq * 1e3, color="0.2", lw=1.0, ls="-.")
            ax_f.annotate("installed state u = 0\n(preload stop)",
                          xy=(-u_eq * 1e3 + 1.0, 0.5 * design.static_load_n / 1e3), fontsize=7)
        ax_f.set_xlabel(r"displacement from equilibrium $u - u_{eq}$ (mm, + = compression)")
        ax_f.set_ylabel("force (kN)")
        ax_f.set_title("Isolator force")
        ax_f.legend(fontsize=8)

        ax_k.plot(v_mm, iso.tangent_stiffness(u) / 1e3, label=r"isolator $k_a$")
        ax_k.axhline(k_opt / 1e3, color="C3", lw=1.2,
                     label=rf"$k_{{a,opt}}$ = {k_opt / 1e3:.4g} kN/m")
        for factor in (1.0 - design.tolerance, 1.0 + design.tolerance):
            ax_k.axhline(factor * k_opt / 1e3, color="C3", lw=0.8, ls="--")
        ax_k.axvspan((lo - u_eq) * 1e3, (hi - u_eq) * 1e3, color="C2", alpha=0.15,
                     label=f"working range ±{design.working_range_m * 1e3:.3g} mm "
                           f"(±{design.tolerance:.0%})")
        ax_k.set_ylim(0.0, max(2.0 * k_opt, 1.1 * float(np.max(iso.tangent_stiffness(u)))) / 1e3)
        ax_k.set_xlabel(r"displacement from equilibrium $u - u_{eq}$ (mm, + = compression)")
        ax_k.set_ylabel("tangent stiffness (kN/m)")
        disc, stack = design.disc, design.stack
        ax_k.set_title(f"{stack.series}×{stack.parallel} discs {disc.outer_diameter_m * 1e3:.4g}/"
                       f"{disc.inner_diameter_m * 1e3:.4g}×{disc.thickness_m * 1e3:.4g} mm, "
                       f"h0/t = {disc.alpha:.3g}, k_z = {iso.rubber_stiffness_n_per_m / 1e3:.4g} kN/m",
                       fontsize=9)
        ax_k.legend(fontsize=8, loc="upper center")
        fig.suptitle(f"HSLDS isolator, {design.mass_kg:.4g} kg on {design.mounts} mounts: static "
                     f"deflection {design.static_deflection_m * 1e3:.3g} mm vs "
                     f"{design.linear_static_deflection_m * 1e3:.4g} mm linear", fontsize=10)
        fig.tight_layout()
        return fig


def _check_request(mass_kg, mounts, frequency_hz, target_stiffness_n_per_m, working_range_m,
                   gravity, tolerance):
    mass = positive("absorber mass", mass_kg, "kg", IsolatorDesignError)
    if isinstance(mounts, bool) or not isinstance(mounts, (int, np.integer)) or mounts < 1:
        raise IsolatorDesignError(f"number of mounts must be an integer >= 1, got {mounts!r}")
    if (frequency_hz is None) == (target_stiffness_n_per_m is None):
        raise IsolatorDesignError(
            "give exactly one of frequency_hz and target_stiffness_n_per_m")
    for name, value, unit in (("frequency", frequency_hz, "Hz"),
                              ("target stiffness", target_stiffness_n_per_m, "N/m"),
                              ("working range", working_range_m, "m"),
                              ("gravity", gravity, "m/s^2")):
        if value is not None:
            positive(name, value, unit, IsolatorDesignError)
    if not 0.0 < float(tolerance) < 1.0:
        raise IsolatorDesignError(f"tolerance must lie in (0, 1), got {tolerance!r}")
    return mass, int(mounts)


def _candidates():
    """Flat arrays of every (D, d, t, h₀, n_s, n_p) in the search space (cached)."""
    if _candidates.cache is not None:
        return _candidates.cache
    columns = {key: [] for key in ("D", "d", "t", "h0", "ns", "np", "K1")}

    def add(alphas, series_counts, parallel_counts, rounding):
        ns, n_p = (a.ravel() for a in np.meshgrid(series_counts, parallel_counts, indexing="ij"))
        for D, d in DIAMETERS_M:
            k1 = diameter_ratio_factors(D / d)[0]
            for t in THICKNESSES_M:
                if not _SLENDERNESS_RANGE[0] <= D / t <= _SLENDERNESS_RANGE[1]:
                    continue
                for alpha in alphas:
                    steps = rounding(alpha * t * _H0_STEPS_PER_M)
                    h0 = steps / _H0_STEPS_PER_M
                    if alpha <= QUASI_ZERO_ALPHA and h0 / t > QUASI_ZERO_ALPHA:
                        h0 = (steps - 1) / _H0_STEPS_PER_M
                    for key, value in (("D", D), ("d", d), ("t", t), ("h0", h0), ("K1", k1)):
                        columns[key].append(np.full(ns.size, value))
                    columns["ns"].append(ns)
                    columns["np"].append(n_p)

    add(SERIES_ALPHAS, np.arange(1, _MAX_SERIES + 1), np.arange(1, _MAX_PARALLEL_SERIES + 1),
        lambda v: math.floor(v + 1e-9))
    add(SINGLE_ALPHAS, np.array([1]), np.arange(1, _MAX_PARALLEL_SINGLE + 1), round)
    cache = {key: np.concatenate(value) for key, value in columns.items()}
    _candidates.cache = cache
    return cache


_candidates.cache = None


def design_isolator(mass_kg, mounts, frequency_hz=None, target_stiffness_n_per_m=None,
                    working_range_m=0.015, gravity=GRAVITY, tolerance=0.2,
                    sigma_om_limit_pa=SPRING_STEEL_SIGMA_OM_LIMIT_PA, bump_clearance_m=None,
                    stop_stiffness_n_per_m=None) -> IsolatorDesign:
    """Design an HSLDS isolator (one of ``mounts`` identical mounts) for an absorber.

    Parameters
    ----------
    mass_kg : float
        Absorber mass m (kg), > 0.
    mounts : int
        Number of isolators n sharing it, ≥ 1.
    frequency_hz : float, optional
        Suspension frequency f (Hz); the target is k_a,opt = (2π f)² m/n. Give this or
        ``target_stiffness_n_per_m``, not both.
    target_stiffness_n_per_m : float, optional
        k_a,opt per mount (N/m).
    working_range_m : float, optional
        Required amplitude A (m) about equilibrium over which the tangent must stay within
        ±``tolerance`` of k_a,opt; default 0.015.
    gravity : float, optional
        g (m/s²), default :data:`rail_mbs.vehicle.definition.GRAVITY` (9.81).
    tolerance : float, optional
        Relative stiffness band, default 0.2.
    sigma_om_limit_pa : float, optional
        Bound on |σ_OM| (Pa), default 1.6e9.
    bump_clearance_m : float, optional
        Compression from equilibrium to the bump stop (m), ≥ the working range; default
        working range + :data:`STOP_MARGIN_M`.
    stop_stiffness_n_per_m : float, optional
        Contact stiffness of both stops (N/m); default :data:`STOP_STIFFNESS_FACTOR` × k_a,opt.

    Returns
    -------
    IsolatorDesign

    Raises
    ------
    rail_mbs.errors.IsolatorDesignError
        For an impossible request (mass ≤ 0, mounts < 1, non-positive frequency or range), or
        when no candidate meets a requirement; the message names the first requirement that
        no candidate met and the best value reached.

    Notes
    -----
    Search space, requirements and selection rule: see the module docstring. Runs in a few
    tens of milliseconds (vectorised over ~2·10⁵ candidates).
    """
    mass, n = _check_request(mass_kg, mounts, frequency_hz, target_stiffness_n_per_m,
                             working_range_m, gravity, tolerance)
    g = float(gravity)
    amplitude = float(working_range_m)
    clearance = amplitude + STOP_MARGIN_M if bump_clearance_m is None else \
        positive("bump stop clearance", bump_clearance_m, "m", IsolatorDesignError)
    if clearance < amplitude:
        raise IsolatorDesignError(
            f"bump stop clearance {clearance * 1e3:.4g} mm is inside the working range "
            f"±{amplitude * 1e3:.4g} mm")
    tol = float(tolerance)
    if target_stiffness_n_per_m is None:
        k_t = target_stiffness(mass, n, float(frequency_hz))
        freq = float(frequency_hz)
    else:
        k_t = float(target_stiffness_n_per_m)
        freq = math.sqrt(k_t * n / mass) / (2.0 * math.pi)
    load = mass * g / n
    request = (f"isolator for {mass:.6g} kg on {n} mounts at {freq:.4g} Hz (target "
               f"{k_t:.6g} N/m, load {load:.6g} N per mount, working range "
               f"±{amplitude * 1e3:.3g} mm)")

    c = _candidates()
    E, nu = SPRING_STEEL_YOUNGS_MODULUS_PA, SPRING_STEEL_POISSON_RATIO
    plate = 4.0 * E / (1.0 - nu * nu)
    D, t, h0, ns, n_p, k1 = c["D"], c["t"], c["h0"], c["ns"], c["np"], c["K1"]
    alpha = h0 / t
    kappa = plate * t ** 4 / (k1 * D ** 2)
    stack_k_eq = n_p / ns * kappa / t * (1.0 - 0.5 * alpha ** 2)
    k_z = k_t - stack_k_eq
    stack_force_eq = n_p * kappa * alpha
    with np.errstate(divide="ignore", invalid="ignore"):
        deflection = np.where(k_z > 0.0, (load - stack_force_eq) / k_z, -np.inf)
    # tangent k_t + (n_p/n_s)(κ/t)(3/2)(v/(n_s t))² reaches (1 + tol) k_t at v = amplitude_k
    amplitude_k = np.sqrt(tol * k_t * (ns * t) ** 3 / (1.5 * n_p * kappa))
    stroke = amplitude / ns
    sigma_om = plate * t ** 2 / (k1 * D ** 2) * (h0 + clearance / ns) / t * 3.0 / math.pi

    ok_branch = (k_z > 0.0) & (deflection >= amplitude) & (ns * h0 - deflection >= 0.0)
    # stroke within one h0 per disc, and the bump stop before every disc's mirrored cone
    ok_range = (amplitude_k >= amplitude) & (stroke <= h0) & (ns * h0 >= clearance)
    ok_stress = sigma_om <= sigma_om_limit_pa
    linear = load / k_t
    if not ok_branch.any():
        if linear <= amplitude:
            why = (f"a linear mount of this stiffness sags only {linear * 1e3:.3g} mm, less than "
                   "the working range, so no HSLDS mount can keep its rubber in compression over "
                   "it; ask for a lower frequency or a smaller working range")
        else:
            why = ("no disc stack in the searched range leaves the rubber a static deflection "
                   "of at least the working range at a positive rubber stiffness (the discs "
                   "would have to carry the load to within about k_a,opt x working range = "
                   f"{k_t * amplitude:.3g} N)")
        raise IsolatorDesignError(f"{request}: {why}")
    feasible_2 = ok_branch & ok_range
    if not feasible_2.any():
        best = float(np.max(np.minimum(amplitude_k, ns * h0)[ok_branch]))
        raise IsolatorDesignError(
            f"{request}: no disc stack in the searched range (D 40-250 mm, up to {_MAX_SERIES} "
            f"in series) keeps the tangent within ±{tol:.0%} of the target over the working "
            f"range; the best reaches ±{best * 1e3:.3g} mm")
    feasible = feasible_2 & ok_stress
    if not feasible.any():
        best = float(np.min(sigma_om[feasible_2]))
        raise IsolatorDesignError(
            f"{request}: every disc stack that meets stiffness and working range exceeds the "
            f"spring-steel stress limit |sigma_OM| <= {sigma_om_limit_pa / 1e6:.0f} MPa "
            f"(best {best / 1e6:.0f} MPa)")

    index = np.flatnonzero(feasible)
    best_deflection = float(np.min(deflection[index]))
    keep = index[deflection[index] <= best_deflection * (1.0 + _DEFLECTION_BAND)]
    discs = ns[keep] * n_p[keep]
    steel = discs * (D[keep] ** 2 - c["d"][keep] ** 2) * t[keep]
    order = keep[np.lexsort((deflection[keep], steel, discs))]

    last_error = None
    for i in order[:20]:
        try:
            design = _build(c, int(i), k_z[i], load, amplitude, tol, k_t, mass, n, g, freq,
                            sigma_om_limit_pa, clearance, stop_stiffness_n_per_m)
        except InputError as exc:  # numerical edge case: try the next candidate
            last_error = exc
            continue
        return IsolatorDesign(**design, candidates_checked=int(D.size),
                              candidates_feasible=int(index.size))
    raise IsolatorDesignError(f"{request}: candidates failed verification ({last_error})")


def _build(c, i, rubber_stiffness, load, amplitude, tol, k_t, mass, n, g, freq, sigma_limit,
           clearance, stop_stiffness):
    disc = DiscSpring(float(c["D"][i]), float(c["d"][i]), float(c["t"][i]), float(c["h0"][i]))
    stack = DiscStack(disc, series=int(c["ns"][i]), parallel=int(c["np"][i]))
    isolator = HSLDSIsolator.from_operating_point(float(rubber_stiffness), stack, load,
                                                  disc.free_height_m)
    isolator = isolator.with_stops(default_stops(isolator, load, k_t, clearance, stop_stiffness))
    u_eq = isolator.check_stability(load, amplitude)
    k_eq = float(isolator.tangent_stiffness(u_eq))
    if abs(k_eq - k_t) > 1e-6 * k_t:
        raise IsolatorDesignError(f"tangent {k_eq:.6g} N/m misses the target {k_t:.6g} N/m")
    interval = isolator.working_range(load, tol, reference_stiffness_n_per_m=k_t)
    achieved = min(u_eq - interval[0], interval[1] - u_eq)
    if achieved < amplitude * (1.0 - 1e-9):
        raise IsolatorDesignError(f"working range ±{achieved * 1e3:.3g} mm below the request")
    x_max = float(isolator.disc_deflection(isolator.upper_limit_m))
    sigma = disc.check_static_stress(x_max, sigma_limit)
    return dict(isolator=isolator, mass_kg=mass, mounts=n, gravity=g, frequency_hz=freq,
                target_stiffness_n_per_m=k_t, static_load_n=load, static_deflection_m=u_eq,
                working_range_m=achieved, working_interval_m=tuple(interval),
                requested_working_range_m=amplitude, tolerance=tol, max_sigma_om_pa=sigma)


def default_stops(isolator: HSLDSIsolator, load_n, tangent_n_per_m, bump_clearance_m,
                  stop_stiffness_n_per_m=None) -> MountStops:
    """Stops for a mount under ``load_n`` (N): rebound at the installed state (u = 0), bump at
    ``bump_clearance_m`` (m) beyond the static equilibrium, both of stiffness
    ``stop_stiffness_n_per_m`` (N/m; default :data:`STOP_STIFFNESS_FACTOR` × ``tangent_n_per_m``),
    elastic."""
    u_eq = float(isolator.static_equilibrium(load_n))
    k = STOP_STIFFNESS_FACTOR * float(tangent_n_per_m) if stop_stiffness_n_per_m is None \
        else positive("stop stiffness", stop_stiffness_n_per_m, "N/m", IsolatorDesignError)
    return MountStops(bump_deflection_m=u_eq + float(bump_clearance_m),
                      rebound_stiffness_n_per_m=k, bump_stiffness_n_per_m=k)


@functools.lru_cache(maxsize=64)
def _cached_design(mass_kg: float, mounts: int, target_n_per_m: float, working_range_m: float):
    return design_isolator(mass_kg, mounts, target_stiffness_n_per_m=target_n_per_m,
                           working_range_m=working_range_m)


def design_hslds_mounts(vehicle: Vehicle, unit: str | None = None):
    """The HSLDS mount design of equipment unit ``unit`` (default: :attr:`Vehicle.absorber`),
    cached on its numbers. With hardware (:meth:`Vehicle.mount_hardware`: ``[hslds_mount]``,
    ``[hslds_mounts.<name>]``) the mount is that hardware (:func:`mount_from_hardware`);
    otherwise ``design_isolator(m, mounts, target_stiffness_n_per_m = k/(mounts/2),
    working_range_m = working_range)`` from the unit's own numbers: each of the ``mounts/2``
    mounts of a support gets an equal share of the support stiffness.

    Returns
    -------
    rail_mbs.isolator.design.IsolatorDesign

    Raises: InputError (no equipment, or no such unit); IsolatorDesignError (no disc stack
    meets the request), VehicleFileError (the hardware is no working mount): file and key named.
    """
    ab = vehicle.absorber if unit is None else vehicle.unit(unit)
    if ab is None:
        raise InputError("an HSLDS design needs a vehicle with an absorber")
    per_support = ab.mounts // 2
    hardware = vehicle.mount_hardware(ab.name)
    if hardware is not None:
        return _cached_hardware(hardware, float(ab.mass), int(ab.mounts),
                                float(ab.stiffness_per_support) / per_support,
                                float(ab.working_range), vehicle.path or vehicle.name)
    try:
        return _cached_design(float(ab.mass), int(ab.mounts),
                              float(ab.stiffness_per_support) / per_support, float(ab.working_range))
    except IsolatorDesignError as exc:   # the request came from a file's keys: name them
        key = "absorber" if unit is None or vehicle.is_short_form else f"equipment {ab.name}"
        raise IsolatorDesignError(f"{vehicle.path or vehicle.name}: {key}.working_range = "
                                  f"{ab.working_range:g} m with its mass, mounts and stiffness: "
                                  f"{exc}") from None


@functools.lru_cache(maxsize=64)
def _cached_hardware(hardware, mass_kg, mounts, target_n_per_m, working_range_m, origin):
    return mount_from_hardware(hardware, mass_kg, mounts, target_n_per_m, working_range_m,
                               origin=origin)


def mount_from_hardware(hardware, mass_kg: float, mounts: int, target_stiffness_n_per_m: float,
                        working_range_m: float, gravity: float = GRAVITY,
                        origin: str = "<hslds_mount>", tolerance: float = 0.2) -> IsolatorDesign:
    """The :class:`IsolatorDesign` of a mount given as hardware (a vehicle file's
    ``[hslds_mount]`` section, :class:`rail_mbs.vehicle.definition.MountHardware`).

    Builds the disc, stack, rubber and stops as given (preload from ``preload_deflection`` or
    from ``seat_height`` = stack free length − preload), finds the static equilibrium under
    W = m g/n and checks it: one equilibrium between the stops, positive tangent there, disc
    stress at the bump stop. The working range is measured about the mount's own tangent at
    equilibrium; ``target_stiffness_n_per_m`` (the vehicle's k_e per mount) is reported beside
    it, not imposed.

    Raises
    ------
    rail_mbs.errors.VehicleFileError
        One line naming ``origin``, the section and the rule the hardware breaks.
    """
    h = hardware
    where = f"{origin}: [hslds_mount]"
    try:
        disc = DiscSpring(h.outer_diameter, h.inner_diameter, h.thickness, h.free_height,
                          youngs_modulus_pa=h.youngs_modulus or SPRING_STEEL_YOUNGS_MODULUS_PA,
                          poisson_ratio=h.poisson_ratio or SPRING_STEEL_POISSON_RATIO)
        stack = DiscStack(disc, series=h.series, parallel=h.parallel)
        preload = h.preload_deflection if h.preload_deflection is not None \
            else stack.free_length_m - h.seat_height
        if preload < 0.0:
            raise InputError(f"seat_height = {h.seat_height!r} m exceeds the stack's free length "
                             f"{stack.free_length_m:.6g} m: the stack would not be preloaded")
        stops = MountStops(bump_deflection_m=h.bump_stop_deflection,
                           rebound_stiffness_n_per_m=h.rebound_stop_stiffness,
                           bump_stiffness_n_per_m=h.bump_stop_stiffness,
                           rebound_deflection_m=-h.rebound_stop_free_play,
                           rebound_damping_n_s_per_m=h.rebound_stop_damping,
                           bump_damping_n_s_per_m=h.bump_stop_damping,
                           **({} if h.stop_smoothing is None else
                              {"smoothing_m": h.stop_smoothing}))
        isolator = HSLDSIsolator(h.rubber_stiffness, stack, preload,
                                 max_disc_deflection_m=h.max_disc_deflection, stops=stops)
        load = mass_kg * gravity / mounts
        u_eq = isolator.check_stability(load, 0.0)
        k_eq = float(isolator.tangent_stiffness(u_eq))
        interval = isolator.working_range(load, tolerance)
        sigma = abs(float(disc.stresses(isolator.disc_deflection(stops.bump_deflection_m))
                          ["sigma_OM"]))
    except (InputError, IsolatorDesignError) as exc:   # SnapThroughError is an InputError too
        raise VehicleFileError(f"{where}: {exc}") from None
    if sigma > SPRING_STEEL_SIGMA_OM_LIMIT_PA:
        raise VehicleFileError(
            f"{where}: |sigma_OM| = {sigma / 1e6:.0f} MPa at the bump stop exceeds the "
            f"spring-steel limit {SPRING_STEEL_SIGMA_OM_LIMIT_PA / 1e6:.0f} MPa")
    return IsolatorDesign(
        isolator=isolator, mass_kg=float(mass_kg), mounts=int(mounts), gravity=float(gravity),
        frequency_hz=math.sqrt(k_eq * mounts / mass_kg) / (2.0 * math.pi),
        target_stiffness_n_per_m=float(target_stiffness_n_per_m), static_load_n=load,
        static_deflection_m=u_eq,
        working_range_m=min(u_eq - interval[0], interval[1] - u_eq),
        working_interval_m=tuple(interval), requested_working_range_m=float(working_range_m),
        tolerance=float(tolerance), max_sigma_om_pa=sigma, origin=origin)


def with_seat_adjusted(vehicle: Vehicle) -> Vehicle:
    """The vehicle with its ``[hslds_mount]`` seat re-set for the load it carries.

    A real mount has an adjustable seat: on installation the preload is set so that every disc
    sits flat (x = h₀, the smallest tangent) at the static equilibrium under the actual load,
    X_pre = n_s h₀ − u_eq with u_eq = (W − n_p κ α)/k_z (:meth:`HSLDSIsolator.from_operating_point`).
    The bump stop's pad sits on the seat and moves with it (its distance from the discs' flat
    position is kept); the rebound stop stays at the installed state.

    Raises
    ------
    InputError
        The vehicle has no ``[hslds_mount]`` section (or no absorber).
    rail_mbs.errors.IsolatorDesignError
        No preload puts the discs flat under this load (the stack alone carries it).
    """
    hardware, ab = vehicle.hslds_mount, vehicle.absorber
    if hardware is None or ab is None:
        raise InputError("the seat adjustment needs a vehicle with an [hslds_mount] section")
    disc = DiscSpring(hardware.outer_diameter, hardware.inner_diameter, hardware.thickness,
                      hardware.free_height,
                      youngs_modulus_pa=hardware.youngs_modulus or SPRING_STEEL_YOUNGS_MODULUS_PA,
                      poisson_ratio=hardware.poisson_ratio or SPRING_STEEL_POISSON_RATIO)
    stack = DiscStack(disc, series=hardware.series, parallel=hardware.parallel)
    mount = HSLDSIsolator.from_operating_point(hardware.rubber_stiffness, stack,
                                               ab.mass * GRAVITY / ab.mounts, disc.free_height_m)
    preload = hardware.preload_deflection if hardware.preload_deflection is not None \
        else stack.free_length_m - hardware.seat_height
    shift = preload - mount.preload_deflection_m       # the seat moves the flat point by this
    adjusted = dataclasses.replace(hardware, preload_deflection=mount.preload_deflection_m,
                                   seat_height=None,
                                   bump_stop_deflection=hardware.bump_stop_deflection + shift)
    return dataclasses.replace(vehicle, hslds_mount=adjusted)


def write_frozen_mount(vehicle: Vehicle, path) -> Path:
    """Write ``vehicle``'s file with its automatic HSLDS mount design appended as an
    ``[hslds_mount]`` section (:meth:`IsolatorDesign.to_toml`) to ``path`` (atomically): the
    design frozen as hardware, so tolerances of the mount can be varied. Returns the path.

    Raises
    ------
    InputError
        The vehicle has a ``[hslds_mount]`` section already, or no file of its own.
    """
    unit = None if vehicle.is_short_form or vehicle.absorber is None else vehicle.absorber.name
    if vehicle.mount_hardware(unit or "absorber") is not None:
        raise InputError(f"{vehicle.path or vehicle.name}: the mount is given as hardware "
                         "already ([hslds_mount])")
    source = Path(vehicle.path) if vehicle.path else None
    if source is None or not source.is_file():
        raise InputError(f"vehicle '{vehicle.name}': freezing its mount design needs the "
                         "vehicle's file")
    text = source.read_text(encoding="utf-8").rstrip("\n")
    return write_text(path, f"{text}\n\n{design_hslds_mounts(vehicle).to_toml(unit)}")


def mount_tolerance_metrics(design: IsolatorDesign) -> dict:
    """Static numbers of a mount for a tolerance study (SI).

    ``static_deflection_m`` (u_eq), ``equilibrium_offset_m`` (stack compression at
    equilibrium minus the design point with every disc flat, n_s (x_eq − h₀): 0 for a mount
    whose seat is set for its load), ``tangent_stiffness_n_per_m`` (at u_eq, one mount),
    ``tangent_error`` (relative to the vehicle's k_e per mount), ``working_range_margin_m``
    (the ±20 % working amplitude about the mount's own tangent minus the requested working
    range; negative: short of it) and ``bump_stop_clearance_m``, ``rebound_stop_clearance_m``.
    """
    iso = design.isolator
    x_eq = float(iso.disc_deflection(design.static_deflection_m))
    k_eq = design.tangent_stiffness_n_per_m
    return {
        "static_deflection_m": design.static_deflection_m,
        "equilibrium_offset_m": iso.stack.series * (x_eq - design.disc.free_height_m),
        "tangent_stiffness_n_per_m": k_eq,
        "tangent_error": k_eq / design.target_stiffness_n_per_m - 1.0,
        "working_range_margin_m": design.working_range_m - design.requested_working_range_m,
        "bump_stop_clearance_m": design.bump_stop_clearance_m,
        "rebound_stop_clearance_m": design.rebound_stop_clearance_m,
    }
