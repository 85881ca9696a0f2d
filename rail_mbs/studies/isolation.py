"""Isolation of a vibration source: the force an equipment unit puts into the car body against
frequency, for three mounts carrying the same static load, and the ride cost of each.

The mounts of the unit (default ``converter_front`` of the three-unit car, its own 150 N at
25 Hz):

* **spring-damper**: the vehicle file's k and c (8 Hz, 10 % of critical on a fixed base);
* **HSLDS (linearised)**: a disc-spring + rubber mount designed for half that frequency at the
  same load (:func:`rail_mbs.isolator.design.design_isolator`), in the linear model its tangent
  at the static equilibrium and the same damping ratio; it carries the load with a small sag;
* **three-element**: the file's k (same sag) in parallel with k2 = 2 k in series with a damper
  c2 chosen for the least peak transmissibility of the unit on a fixed base.

Transmissibility from :meth:`rail_mbs.linear.model.LinearModel.frf` (the whole vehicle); W_z
by the RMS route with the unit's harmonic line included (linear model, PEM).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..isolator.design import design_isolator
from ..linear.model import LinearModel
from ..linear.pem import default_frequency_grid, pem_psd
from ..plotting import new_figure
from ..ride.indices import ride_indices
from ..tables import markdown_table
from ..track.spectra import load_spectrum
from ..vehicle.definition import GRAVITY, Vehicle
from ..vehicle.outputs import POINTS

__all__ = ["IsolationStudy", "isolation_study", "isolation_designs", "three_element_damping",
           "ISOLATION_MODEL", "ISOLATION_UNIT", "SERIES_STIFFNESS_RATIO"]

ISOLATION_MODEL = "crh-trailer-3-equipment"
ISOLATION_UNIT = "converter_front"
#: k2 / k of the three-element mount.
SERIES_STIFFNESS_RATIO = 2.0
#: The HSLDS mount's design frequency as a fraction of the spring-damper's, and its range, m.
HSLDS_FREQUENCY_RATIO = 0.5
HSLDS_WORKING_RANGE_M = 0.004


def three_element_damping(mass: float, k: float, k2: float) -> float:
    """c2 per support (N s/m) minimising the peak force transmissibility of a unit of
    ``mass`` on two supports of k + (k2 in series with c2) on a fixed base (a 1-D scan)."""
    f = np.geomspace(0.5, 80.0, 3000)
    w = 2 * np.pi * f
    best = None
    for c2 in np.geomspace(1e2, 1e6, 400):
        jwc = 1j * w * c2
        dynamic = 2 * (k + k2 * jwc / (k2 + jwc))
        peak = np.abs(dynamic / (dynamic - w ** 2 * mass)).max()
        if best is None or peak < best[0]:
            best = (peak, c2)
    return float(best[1])


def isolation_designs(vehicle: Vehicle, unit: str = ISOLATION_UNIT) -> dict:
    """Design name -> (vehicle with that mount, {"static_sag_m", "mount"}) at the same load."""
    u = vehicle.unit(unit)
    key = f"equipment.{unit}"
    k, c, m = u.stiffness_per_support, u.damping_per_support, u.mass
    zeta = c / math.sqrt(2 * k * m)
    f_file = math.sqrt(2 * k / m) / (2 * math.pi)
    hslds = design_isolator(m, u.mounts, frequency_hz=HSLDS_FREQUENCY_RATIO * f_file,
                            working_range_m=HSLDS_WORKING_RANGE_M)
    k_tangent = hslds.tangent_stiffness_n_per_m * (u.mounts // 2)
    k2 = SERIES_STIFFNESS_RATIO * k
    c2 = three_element_damping(m, k, k2)
    sag = m * GRAVITY / (2 * k)
    return {
        "spring-damper": (vehicle, {"static_sag_m": sag, "mount":
                                    f"k {k / 1e3:.4g} kN/m, c {c / 1e3:.4g} kN s/m per support "
                                    f"({f_file:.3g} Hz, zeta {zeta:.2f})"}),
        "HSLDS (linearised)": (vehicle.with_overrides({
            f"{key}.stiffness_per_support": k_tangent,
            f"{key}.damping_per_support": zeta * math.sqrt(2 * k_tangent * m)}),
            {"static_sag_m": hslds.static_deflection_m, "mount":
             f"tangent {k_tangent / 1e3:.4g} kN/m per support ({HSLDS_FREQUENCY_RATIO * f_file:.3g}"
             f" Hz, zeta {zeta:.2f}); a linear spring of that stiffness would sag "
             f"{m * GRAVITY / (2 * k_tangent) * 1e3:.3g} mm"}),
        "three-element": (vehicle.with_overrides({
            f"{key}.isolator": "three-element", f"{key}.damping_per_support": 0.0,
            f"{key}.series_stiffness_per_support": k2,
            f"{key}.series_damping_per_support": c2}),
            {"static_sag_m": sag, "mount": f"k {k / 1e3:.4g} kN/m, k2 {k2 / 1e3:.4g} kN/m, "
                                           f"c2 {c2 / 1e3:.4g} kN s/m per support"}),
    }


@dataclass
class IsolationStudy:
    """Force transmissibility per design on ``f_hz``, and per design the numbers (SI)."""

    unit: str
    speed_kmh: float
    excitation: dict
    f_hz: np.ndarray
    transmissibility: dict
    designs: dict

    def to_json(self) -> dict:
        return {"unit": self.unit, "speed_kmh": self.speed_kmh, "excitation": self.excitation,
                "designs": self.designs}

    def table_markdown(self) -> str:
        base = self.designs["spring-damper"]["worst_sperling"]
        rows = [[name, d["mount"], f"{d['static_sag_m'] * 1e3:.3g}",
                 f"{d['force_transmissibility_at_excitation']:.3g}",
                 f"{d['transmitted_force_amplitude_n']:.3g}",
                 f"{d['acceleration_amplitude_m_s2']['leading'] * 1e3:.3g}",
                 f"{d['worst_sperling']:.4f}", f"{d['worst_sperling'] - base:+.4f}"]
                for name, d in self.designs.items()]
        f = self.excitation["frequency_hz"]
        return markdown_table(["mount", "values", "static sag (mm)", f"|F_body/F| at {f:g} Hz",
                               "force into the body (N)", "line at the leading point (mm/s²)",
                               f"worst W_z {self.speed_kmh:g} km/h", "vs spring-damper"], rows)

    def plot(self):
        fig, axes = new_figure(1, 1, width=7.5, height=4.6)
        ax = np.atleast_1d(axes).ravel()[0]
        for name, t in self.transmissibility.items():
            ax.loglog(self.f_hz, t, label=name)
        f = self.excitation["frequency_hz"]
        ax.axvline(f, color="grey", lw=0.7, ls=":")
        ax.axhline(1.0, color="grey", lw=0.6, ls="--")
        ax.text(f, ax.get_ylim()[0] * 1.5, f" {self.excitation['amplitude_n']:g} N at {f:g} Hz",
                fontsize=8, color="grey")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"|force into the car body / {self.unit}'s force|")
        ax.set_title(f"{self.unit}: three mounts at the same static load", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        return fig


def isolation_study(model: str = ISOLATION_MODEL, unit: str = ISOLATION_UNIT,
                    speed_kmh: float = 350.0, spectrum: str = "german-high") -> IsolationStudy:
    """The three mounts of ``unit``: transmissibility 0.3-40 Hz and W_z at ``speed_kmh``."""
    vehicle = Vehicle.load(model)
    u = vehicle.unit(unit)
    spec = load_spectrum(spectrum)
    f_plot = np.unique(np.concatenate([np.geomspace(0.3, 40.0, 600),
                                       [u.excitation_frequency] if u.is_source else []]))
    f_grid = default_frequency_grid()
    transmissibility, designs = {}, {}
    for name, (v, info) in isolation_designs(vehicle, unit).items():
        model_ = LinearModel.from_vehicle(v)
        t = model_.frf(f_plot).force_transmissibility[unit]
        transmissibility[name] = np.abs(t)
        psd = pem_psd(model_, spec, speed_kmh, f_grid)
        sperling = {p: float(ride_indices(psd=psd[p], f_hz=f_grid, lines=psd.line_pairs(p))
                             .sperling) for p in POINTS}
        entry = dict(info)
        entry.update(sperling=sperling, worst_sperling=max(sperling.values()))
        if u.is_source:
            j = int(np.argmin(np.abs(f_plot - u.excitation_frequency)))
            line = next(line for line in psd.lines if line.source == unit)
            entry.update(force_transmissibility_at_excitation=float(abs(t[j])),
                         transmitted_force_amplitude_n=float(abs(t[j]) * u.excitation_amplitude),
                         acceleration_amplitude_m_s2={p: line.amplitude[p] for p in POINTS})
        designs[name] = entry
    excitation = {"amplitude_n": u.excitation_amplitude, "frequency_hz": u.excitation_frequency}
    return IsolationStudy(unit, float(speed_kmh), excitation, f_plot, transmissibility, designs)
