"""The linear frequency-domain study (source paper Sections 2–3): ride vs speed, absorber
re-tuning, and the figure functions for Fig. 5, 6, 7, 8 and the linear modal table.

Every function is a plain ``f(params) -> result`` so that scripts, the report and the sweep
machinery call the same code.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..absorber import theory as absorber_theory
from ..errors import InputError, closest
from ..linear.covariance import sperling_covariance
from ..linear.modal import modal_analysis
from ..linear.model import LinearModel
from ..linear.pem import default_frequency_grid, pem_psd, pem_psd_speeds
from ..units import kmh
from ..plotting import new_figure
from ..ride.indices import ride_indices
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import OUTPUTS

__all__ = ["POINTS", "RideTable", "ride_vs_speed", "ride_report", "linear_modes",
           "main_system_frequencies", "retune_absorber", "case_vehicle", "evaluate_case",
           "METRICS", "CASE_KEYS", "peak_reduction", "plot_fig5", "plot_fig6", "plot_fig7",
           "plot_fig8", "modal_table_markdown", "DEFAULT_SPEEDS_KMH"]

POINTS = ("centre", "leading", "trailing")
DEFAULT_SPEEDS_KMH = (200.0, 250.0, 300.0, 350.0, 400.0)
# Ride indices reported per point (fields of rail_mbs.ride.indices.RideIndices) and the band-RMS bands.
_RIDE_KINDS = ("sperling", "sperling_cubic", "sperling_gbt5599", "wb_rms", "nmv_z")
_BANDS_HZ = ((0.3, 3.0), (3.0, 20.0))


def _point_indices(result, window_s: float, points=POINTS) -> dict:
    """``{kind: {point: value}}`` of the ride indices of a PSD result at ``points``."""
    out = {kind: {} for kind in _RIDE_KINDS}
    for point in points:
        indices = ride_indices(f_hz=result.f_hz, psd=result[point], window_s=window_s)
        for kind in _RIDE_KINDS:
            out[kind][point] = float(getattr(indices, kind))
    return out


@dataclass
class RideTable:
    """Ride indices at the three car-body points over speed (PSD route)."""

    speeds_kmh: list
    sperling: dict = field(default_factory=dict)          # point -> [W_z], RMS route
    sperling_cubic: dict = field(default_factory=dict)    # point -> [W_z], lines, Garg-Dukkipati
    sperling_gbt5599: dict = field(default_factory=dict)  # point -> [W_z], GB/T 5599-2019 Annex E
    wb_rms: dict = field(default_factory=dict)            # point -> [m/s^2]
    nmv_z: dict = field(default_factory=dict)             # point -> [stationary 6 sigma_Wb]
    window_s: float = 5.0
    label: str = ""

    def to_json(self) -> dict:
        """The core of the ``rail-mbs ride --json`` document (see :func:`ride_report`)."""
        return {"speeds_kmh": list(map(float, self.speeds_kmh)),
                "sperling": self.sperling, "sperling_cubic": self.sperling_cubic,
                "sperling_cubic_window_s": self.window_s,
                "sperling_gbt5599": self.sperling_gbt5599,
                "sperling_gbt5599_window_s": self.window_s,
                "sperling_gbt5599_band_hz": [0.5, 40.0],
                "wb_rms_m_s2": self.wb_rms, "nmv_z_stationary": self.nmv_z}


def ride_vs_speed(vehicle: Vehicle, spectrum, speeds_kmh=DEFAULT_SPEEDS_KMH, f_hz=None,
                  window_s: float = 5.0, label: str = "", floor_points=()) -> RideTable:
    """Sperling (RMS, frequency-line Garg–Dukkipati and GB/T 5599-2019 Annex E), W_b RMS and
    stationary N_MV,z vs speed (km/h) at :data:`POINTS` and the extra car-body floor points
    ``floor_points`` (body-local x, m)."""
    model = LinearModel.from_vehicle(vehicle, points=floor_points)
    points = POINTS + model.outputs[len(OUTPUTS):]
    table = RideTable(list(speeds_kmh), window_s=window_s, label=label)
    for kind in _RIDE_KINDS:
        getattr(table, kind).update({p: [] for p in points})
    for result in pem_psd_speeds(model, spectrum, speeds_kmh, f_hz):
        for kind, values in _point_indices(result, window_s, points).items():
            for point, value in values.items():
                getattr(table, kind)[point].append(value)
    return table


def linear_modes(vehicle: Vehicle):
    """Damped modes of the linear model (named, sorted by frequency)."""
    model = LinearModel.from_vehicle(vehicle)
    return modal_analysis(model.M, model.C, model.K, model.dofs)


def main_system_frequencies(vehicle: Vehicle) -> tuple[float, float]:
    """Undamped car-body bounce and pitch natural frequencies (Hz) of the vehicle without
    absorber: the "main system" the absorber is tuned to (docs/theory.md §5)."""
    model = LinearModel.from_vehicle(vehicle.without_absorber())
    modes = modal_analysis(model.M, np.zeros_like(model.C), model.K, model.dofs)
    by_name = {m.name: m.natural_frequency_hz for m in modes}
    return by_name["car body bounce"], by_name["car body pitch"]


def retune_absorber(vehicle: Vehicle, mass_ratio: float | None = None,
                    inertia_ratio: float | None = None) -> Vehicle:
    """Re-size and re-tune the absorber for mass ratio mu_m = m_e/m_b and inertia ratio
    mu_J = J_e/J_b (docs/theory.md §5; defaults: the vehicle's own ratios).

    Bounce: the two supports together give k = m_e (beta_m w_b)^2 and c = 2 zeta_m m_e w_b with
    the fixed-point optimum (beta, zeta) for mu_m and w_b the car-body bounce frequency of the
    vehicle without absorber. Pitch: with k_e fixed by bounce, the support half-span l_e is
    chosen so that 2 k_e l_e^2 = J_e (beta_J w_p)^2 — the pitch absorber is tuned by its span;
    its damping then follows from c_e (one damper per support cannot tune both).
    """
    base = vehicle.absorber
    if base is None:
        raise InputError("retune_absorber: the vehicle has no absorber section")
    mass_ratio = base.mass / vehicle.car_body.mass if mass_ratio is None else float(mass_ratio)
    inertia_ratio = (base.pitch_inertia / vehicle.car_body.pitch_inertia if inertia_ratio is None
                     else float(inertia_ratio))
    f_bounce, f_pitch = main_system_frequencies(vehicle)
    mass = mass_ratio * vehicle.car_body.mass
    inertia = inertia_ratio * vehicle.car_body.pitch_inertia
    bounce = absorber_theory.absorber_suspension(vehicle.car_body.mass, f_bounce, mass_ratio,
                                                 mode="bounce")
    pitch = absorber_theory.absorber_suspension(vehicle.car_body.pitch_inertia, f_pitch,
                                                inertia_ratio, mode="pitch")
    k_side = bounce.stiffness_per_support
    span = absorber_theory.support_half_span_for_pitch(pitch.stiffness, k_side)
    return vehicle.with_overrides({
        "absorber.mass": mass, "absorber.pitch_inertia": inertia,
        "absorber.stiffness_per_side": k_side, "absorber.damping_per_side": bounce.damping_per_support,
        "absorber.half_support_span": span,
    })


# ------------------------------------------------------------------------------ sweep engine
METRICS = tuple(f"{kind}.{point}" for kind in _RIDE_KINDS for point in POINTS) + tuple(
    f"band_rms.{o}_{lo:g}_{hi:g}" for o in OUTPUTS for lo, hi in _BANDS_HZ)
CASE_KEYS = {"model", "absorber", "spectrum", "speed_kmh", "window_s", "mass_ratio",
              "inertia_ratio"}


def case_vehicle(params: dict, allowed_keys, engine: str) -> Vehicle:
    """The vehicle of one sweep case (both engines): ``model``, ``absorber`` (bool),
    ``mass_ratio``/``inertia_ratio`` (re-tuned absorber) and dotted vehicle keys, applied last.

    ``allowed_keys``: the engine's non-dotted case keys; anything else is an error with a
    suggestion. ``speed_kmh`` is required.
    """
    overrides = {k: v for k, v in params.items() if "." in k}
    unknown = set(params) - set(allowed_keys) - set(overrides)
    if unknown:
        key = sorted(unknown)[0]
        raise InputError(f"{engine} case: unknown parameter '{key}'{closest(key, allowed_keys)}")
    if "speed_kmh" not in params:
        raise InputError(f"{engine} case: 'speed_kmh' is required")
    vehicle = Vehicle.load(params.get("model"))
    if not params.get("absorber", True):
        vehicle = vehicle.without_absorber()
    elif "mass_ratio" in params or "inertia_ratio" in params:
        vehicle = retune_absorber(vehicle, params.get("mass_ratio"), params.get("inertia_ratio"))
    if overrides:
        vehicle = vehicle.with_overrides(overrides)
    return vehicle


def evaluate_case(params: dict) -> dict:
    """One linear case for the sweep machinery.

    ``params``: ``model`` (name or path), ``absorber`` (bool, default True), ``spectrum``
    (default german-high), ``speed_kmh`` (required), ``window_s`` (frequency-line Sperling,
    default 5), optional ``mass_ratio``/``inertia_ratio`` (re-tuned absorber, docs/theory.md §5), and any
    vehicle parameter by dotted key (``absorber.stiffness_per_side`` ...), applied last.
    Returns nested metrics ``{"sperling": {point: W}, ..., "band_rms": {...}}``.
    """
    vehicle = case_vehicle(params, CASE_KEYS, "linear")
    spectrum = load_spectrum(params.get("spectrum", "german-high"))
    model = LinearModel.from_vehicle(vehicle)
    result = pem_psd(model, spectrum, float(params["speed_kmh"]))
    out = _point_indices(result, float(params.get("window_s", 5.0)))
    out["band_rms"] = {f"{name}_{lo:g}_{hi:g}": result.band_rms(name, lo, hi)
                       for name in result.psd for lo, hi in _BANDS_HZ}
    return out


def peak_reduction(with_absorber, without_absorber, output: str, f_lo=0.3, f_hi=3.0) -> dict:
    """Peak PSD of ``output`` in [f_lo, f_hi] with and without absorber, and the reduction."""
    f0, p0 = without_absorber.peak(output, f_lo, f_hi)
    f1, p1 = with_absorber.peak(output, f_lo, f_hi)
    return {"output": output, "without_absorber_peak_hz": f0, "without_absorber_peak": p0,
            "with_absorber_peak_hz": f1, "with_absorber_peak": p1,
            "reduction_percent": 100.0 * (1 - p1 / p0)}


# ------------------------------------------------------------------------------ figures
def _with_without(vehicle, spectrum, speed_kmh):
    f_hz = default_frequency_grid()
    with_ = pem_psd(LinearModel.from_vehicle(vehicle), spectrum, speed_kmh, f_hz,
                    label="with absorber")
    without = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, speed_kmh,
                      f_hz, label="without absorber")
    return with_, without


def _psd_pair_figure(vehicle, spectrum, speed_kmh, outputs, title):

    with_, without = _with_without(vehicle, spectrum, speed_kmh)
    fig, axes = new_figure(1, 2, width=11, height=4.2)
    axes = axes.ravel()
    without.plot(outputs, axes=axes, color="tab:red", lw=1.2)
    with_.plot(outputs, axes=axes, color="tab:blue", lw=1.2)
    for ax in axes:
        ax.set_xlim(0.1, 40)
    fig.suptitle(f"{title} — {speed_kmh:g} km/h, {spectrum.name}")
    return fig, with_, without


def plot_fig5(vehicle=None, spectrum=None, speed_kmh: float = 350.0):
    """Fig. 5: car-body bounce and pitch acceleration PSD with / without absorber."""
    vehicle = vehicle or Vehicle.load()
    spectrum = spectrum or load_spectrum("german-high")
    fig, *_ = _psd_pair_figure(vehicle, spectrum, speed_kmh, ("bounce", "pitch"),
                               "Car body acceleration PSD")
    return fig


def plot_fig6(vehicle=None, spectrum=None, speed_kmh: float = 350.0):
    """Fig. 6: vertical acceleration PSD above the leading and the trailing bogie."""
    vehicle = vehicle or Vehicle.load()
    spectrum = spectrum or load_spectrum("german-high")
    fig, *_ = _psd_pair_figure(vehicle, spectrum, speed_kmh, ("leading", "trailing"),
                               "Acceleration above the bogies")
    return fig


def plot_fig7(with_table: RideTable, without_table: RideTable, key: str = "sperling"):
    """Fig. 7: Sperling index at the three points vs speed, with / without absorber."""

    fig, axes = new_figure(1, 3, width=13, height=4.0, sharey=True)
    for ax, point in zip(axes.ravel(), POINTS):
        ax.plot(without_table.speeds_kmh, getattr(without_table, key)[point], "o-",
                color="tab:red", label="without absorber")
        ax.plot(with_table.speeds_kmh, getattr(with_table, key)[point], "s-",
                color="tab:blue", label="with absorber")
        for level, text in ((2.5, "excellent"), (2.75, "good"), (3.0, "acceptable")):
            ax.axhline(level, color="grey", lw=0.6, ls="--")
            ax.text(with_table.speeds_kmh[0], level, f" {text} <", fontsize=7, va="bottom",
                    color="grey")
        ax.set_title({"centre": "car body centre", "leading": "above leading bogie",
                      "trailing": "above trailing bogie"}[point])
        ax.set_xlabel("speed (km/h)")
    axes.ravel()[0].set_ylabel("Sperling index W_z" + (" (frequency-line)" if key != "sperling"
                                                        else ""))
    axes.ravel()[0].legend(fontsize=8)
    return fig


def plot_fig8(vehicle=None, spectrum=None, speed_kmh: float = 350.0,
              mass_ratios=(0.05, 0.1, 0.154, 0.2), inertia_ratios=(0.01, 0.027, 0.05, 0.1)):
    """Fig. 8: bounce PSD for several mass ratios, pitch PSD for several inertia ratios; each
    absorber re-tuned (:func:`retune_absorber`)."""

    vehicle = vehicle or Vehicle.load()
    spectrum = spectrum or load_spectrum("german-high")
    f_hz = default_frequency_grid(f_max=5.0)
    fig, axes = new_figure(1, 2, width=11, height=4.2)
    ax_b, ax_p = axes.ravel()
    bare = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, speed_kmh, f_hz)
    ax_b.semilogy(f_hz, bare["bounce"], "k--", label="without absorber")
    ax_p.semilogy(f_hz, bare["pitch"], "k--", label="without absorber")
    for mu in mass_ratios:
        v = retune_absorber(vehicle, mass_ratio=mu)
        r = pem_psd(LinearModel.from_vehicle(v), spectrum, speed_kmh, f_hz)
        ax_b.semilogy(f_hz, r["bounce"], label=f"μ_m = {mu:g}")
    for mu in inertia_ratios:
        v = retune_absorber(vehicle, inertia_ratio=mu)
        r = pem_psd(LinearModel.from_vehicle(v), spectrum, speed_kmh, f_hz)
        ax_p.semilogy(f_hz, r["pitch"], label=f"μ_J = {mu:g}")
    ax_b.set_title("car body bounce (absorber re-tuned per μ_m)")
    ax_p.set_title("car body pitch (absorber span re-tuned per μ_J)")
    ax_b.set_ylabel("bounce PSD ((m/s²)²/Hz)")
    ax_p.set_ylabel("pitch PSD ((rad/s²)²/Hz)")
    for ax in (ax_b, ax_p):
        ax.set_xlabel("frequency (Hz)")
        ax.set_xlim(0.2, 5)
        ax.legend(fontsize=8)
    fig.suptitle(f"Mass and inertia ratio — {speed_kmh:g} km/h, {spectrum.name}")
    return fig


def modal_table_markdown(vehicle=None) -> str:
    """Table 2/3 (linear): modes with and without absorber, as Markdown."""
    vehicle = vehicle or Vehicle.load()
    lines = []
    for title, v in (("without absorber", vehicle.without_absorber()), ("with absorber", vehicle)):
        lines += [f"**Linear model, {title}**", "",
                  "| mode | f_d (Hz) | f_n (Hz) | ζ (%) |", "|---|---|---|---|"]
        lines += [f"| {m.name} | {m.frequency_hz:.3f} | {m.natural_frequency_hz:.3f} | "
                  f"{100 * m.damping_ratio:.2f} |" for m in linear_modes(v)]
        lines.append("")
    return "\n".join(lines)


def ride_report(vehicle: Vehicle, spectrum, speeds_kmh=DEFAULT_SPEEDS_KMH,
                window_s: float = 5.0, floor_points=()) -> dict:
    """The ``rail-mbs ride --json`` document: the spectral RMS route under ``sperling``, the
    frequency-line method with the Garg–Dukkipati weighting under ``sperling_cubic``, GB/T
    5599-2019 Annex E under ``sperling_gbt5599``, the covariance (Lyapunov) route under
    ``sperling_covariance`` (German spectra only), W_b RMS and stationary N_MV,z; each keyed by
    point (:data:`POINTS`, then the extra floor points ``floor_x+3.5`` ...)."""

    doc = ride_vs_speed(vehicle, spectrum, speeds_kmh, window_s=window_s,
                        floor_points=floor_points).to_json()
    if spectrum.kind == "german":
        model = LinearModel.from_vehicle(vehicle, points=floor_points)
        points = POINTS + model.outputs[len(OUTPUTS):]
        cov = [sperling_covariance(model, spectrum, kmh(v), outputs=points) for v in speeds_kmh]
        doc["sperling_covariance"] = {p: [c.sperling[p] for c in cov] for p in points}
        doc["covariance_pade"] = {"order": cov[0].pade_order,
                                  "section_delay_s": cov[0].pade_section_delay_s}
    doc["vehicle"] = vehicle.name
    doc["absorber"] = vehicle.has_absorber
    doc["spectrum"] = spectrum.name
    return doc
