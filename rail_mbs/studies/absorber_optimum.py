"""Beyond the paper: k_e, c_e and the pitch support half-span l_e minimising the worst Sperling
index over 200–400 km/h (``scipy.optimize``, linear model), beside the paper's design and the
fixed-point re-tune.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..absorber.tuning import retune_absorber
from ..errors import InputError
from ..linear.model import LinearModel
from ..linear.pem import default_frequency_grid, pem_psd_speeds
from ..plotting import new_figure
from ..ride.indices import sperling_from_psd
from ..tables import markdown_table
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import POINT_TITLES, POINTS

__all__ = ["OPTIMISATION_SPEEDS_KMH", "worst_sperling", "AbsorberOptimum", "optimise_absorber"]

OPTIMISATION_SPEEDS_KMH = tuple(float(v) for v in range(200, 401, 25))


def worst_sperling(vehicle, spectrum, speeds_kmh=OPTIMISATION_SPEEDS_KMH, points=POINTS,
                   f_hz=None) -> tuple[float, dict]:
    """The largest Sperling index (RMS route) over ``points`` and ``speeds_kmh``, and the
    index per point and speed. One receptance solve serves every speed."""

    model = LinearModel.from_vehicle(vehicle)
    table = {p: [] for p in points}
    for r in pem_psd_speeds(model, spectrum, speeds_kmh, f_hz):
        for p in points:
            table[p].append(float(sperling_from_psd(r.f_hz, r[p])))
    return max(max(v) for v in table.values()), table


@dataclass
class AbsorberOptimum:
    """The optimised absorber suspension beside the reference designs.

    ``designs``: name -> ``{"stiffness_per_side", "damping_per_side", "half_support_span",
    "pitch_stiffness_n_m_per_rad", "worst_sperling", "sperling": {point: [per speed]}}``
    (SI; pitch stiffness 2 k_e l_e²). Names, in this order: "without absorber", the vehicle
    file's design (``file_label``), "fixed-point re-tune", "optimised".
    """

    speeds_kmh: list
    designs: dict
    bounds: dict
    nfev: int
    success: bool
    message: str
    wall_time_s: float
    method: str = "Nelder-Mead"

    @property
    def optimum(self) -> dict:
        return self.designs["optimised"]

    def plot(self):

        fig, axes = new_figure(1, 3, width=13, height=4.0, sharey=True)
        # by position: the vehicle file's design is named by the caller
        styles = (("k", "--"), ("tab:blue", "-"), ("tab:green", ":"), ("tab:red", "-"))
        for ax, p in zip(np.asarray(axes).ravel(), POINTS):
            for (name, d), (color, ls) in zip(self.designs.items(), styles):
                ax.plot(self.speeds_kmh, d["sperling"][p], ls, color=color, marker="o", ms=3,
                        label=f"{name} (worst {d['worst_sperling']:.3f})")
            ax.set_title(POINT_TITLES[p], fontsize=9)
            ax.set_xlabel("speed (km/h)")
        np.asarray(axes).ravel()[0].set_ylabel("Sperling index W_z")
        np.asarray(axes).ravel()[0].legend(fontsize=7)
        fig.suptitle("Absorber optimised for the worst Sperling index over "
                     f"{self.speeds_kmh[0]:g}–{self.speeds_kmh[-1]:g} km/h (linear model)",
                     fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"speeds_kmh": self.speeds_kmh, "designs": self.designs, "bounds": self.bounds,
                "nfev": self.nfev, "success": self.success, "message": self.message,
                "method": self.method, "wall_time_s": self.wall_time_s}

    def table_markdown(self) -> str:
        rows = []
        for name, d in self.designs.items():
            if d.get("stiffness_per_side") is None:
                rows.append([name, "–", "–", "–", "–", f"{d['worst_sperling']:.3f}"])
                continue
            rows.append([name, f"{d['stiffness_per_side'] / 1e3:.2f}",
                         f"{d['damping_per_side'] / 1e3:.2f}", f"{d['half_support_span']:.3f}",
                         f"{d['pitch_stiffness_n_m_per_rad'] / 1e3:.1f}",
                         f"{d['worst_sperling']:.4f}"])
        table = markdown_table(["design", "k_e per support (kN/m)", "c_e per support (kN s/m)",
                                "l_e (m)", "pitch stiffness 2k_e l_e² (kN m/rad)",
                                f"worst W_z {self.speeds_kmh[0]:g}–{self.speeds_kmh[-1]:g} km/h"],
                               rows)
        at_bound = self.optimum.get("at_bound")
        if at_bound:
            b = "; ".join(f"{n} in [{self.bounds[n][0]:.4g}, {self.bounds[n][1]:.4g}]"
                          for n in at_bound)
            table += (f"\n\nThe optimum sits on a bound ({b}): the index would fall further "
                      f"with more room, at the cost of that parameter.")
        return table


def optimise_absorber(model: str = "crh-trailer", spectrum: str = "german-high",
                      speeds_kmh=OPTIMISATION_SPEEDS_KMH, *, max_evaluations: int = 300,
                      span_bounds_m=(0.5, 4.0), stiffness_factor=(0.2, 5.0),
                      damping_factor=(0.05, 20.0), start: str = "both",
                      file_label: str = "vehicle file") -> AbsorberOptimum:
    """Minimise the worst Sperling index over ``speeds_kmh`` and the three car-body points by
    the absorber's support stiffness k_e, damping c_e and support half-span l_e (which sets
    the pitch stiffness 2 k_e l_e² with k_e).

    Nelder–Mead (bounded) in log k_e, log c_e, log l_e, from the vehicle file's design
    (``start="vehicle"``), the fixed-point re-tune (``"fixed-point"``) or both, keeping the
    better (``"both"``, default; ``max_evaluations`` per start). Bounds: k_e and c_e
    within ``stiffness_factor``/``damping_factor`` times the vehicle's values, l_e within
    ``span_bounds_m`` (the under-frame space; 4 m is about the equipment's length).
    The objective is a maximum, so not smooth: the result is a good design, not a certified
    global optimum; the report gives the evaluations used. ``file_label`` names the vehicle
    file's design in ``designs`` (the report says "vehicle file (paper)" for the paper's car).
    """
    from scipy.optimize import minimize


    started = time.perf_counter()
    vehicle = Vehicle.load(model)
    spec = load_spectrum(spectrum)
    speeds = [float(v) for v in speeds_kmh]
    f_hz = default_frequency_grid()
    a = vehicle.absorber
    lo = np.log([a.stiffness_per_side * stiffness_factor[0], a.damping_per_side * damping_factor[0],
                 span_bounds_m[0]])
    hi = np.log([a.stiffness_per_side * stiffness_factor[1], a.damping_per_side * damping_factor[1],
                 span_bounds_m[1]])

    def design(v):
        worst, table = worst_sperling(v, spec, speeds, f_hz=f_hz)
        b = v.absorber
        k, c, span = (None, None, None) if b is None else (
            b.stiffness_per_side, b.damping_per_side, b.half_support_span)
        return {"worst_sperling": worst, "sperling": table, "stiffness_per_side": k,
                "damping_per_side": c, "half_support_span": span,
                "pitch_stiffness_n_m_per_rad": None if b is None else 2 * k * span ** 2}

    def with_x(x):
        k, c, span = np.exp(np.clip(x, lo, hi))
        return vehicle.with_overrides({"absorber.stiffness_per_side": float(k),
                                       "absorber.damping_per_side": float(c),
                                       "absorber.half_support_span": float(span)})

    def objective(x):
        return worst_sperling(with_x(x), spec, speeds, f_hz=f_hz)[0]

    fixed = retune_absorber(vehicle)
    starts = {"vehicle": vehicle, "fixed-point": fixed}
    if start not in (*starts, "both"):

        raise InputError(f"start = {start!r}: must be 'vehicle', 'fixed-point' or 'both'")
    runs = []
    for name in (starts if start == "both" else (start,)):
        b = starts[name].absorber
        x0 = np.clip(np.log([b.stiffness_per_side, b.damping_per_side, b.half_support_span]),
                     lo, hi)
        runs.append(minimize(objective, x0, method="Nelder-Mead", bounds=list(zip(lo, hi)),
                             options={"maxfev": int(max_evaluations), "xatol": 1e-3,
                                      "fatol": 1e-5, "initial_simplex": _simplex(x0, lo, hi)}))
    res = min(runs, key=lambda r: r.fun)
    designs = {"without absorber": design(vehicle.without_absorber()),
               file_label: design(vehicle),
               "fixed-point re-tune": design(fixed),
               "optimised": design(with_x(res.x))}
    names = ("stiffness_per_side", "damping_per_side", "half_support_span")
    bounds = {n: [float(np.exp(lo[i])), float(np.exp(hi[i]))] for i, n in enumerate(names)}
    x = np.clip(res.x, lo, hi)
    at_bound = [n for i, n in enumerate(names)
                if min(x[i] - lo[i], hi[i] - x[i]) < 1e-3]
    designs["optimised"]["at_bound"] = at_bound
    message = "; ".join(str(r.message) for r in runs)
    return AbsorberOptimum(speeds, designs, bounds, int(sum(r.nfev for r in runs)),
                           bool(res.success), message, time.perf_counter() - started)


def _simplex(x0, lo, hi, step: float = 0.35):
    """Initial simplex: ±35 % in each log parameter (towards the inside of the bounds)."""
    pts = [x0]
    for i in range(len(x0)):
        p = x0.copy()
        p[i] = x0[i] + step if x0[i] + step <= hi[i] else x0[i] - step
        pts.append(p)
    return np.asarray(pts)
