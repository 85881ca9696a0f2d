"""The linear frequency-domain study (source paper Sections 2–3): ride vs speed and the figure
functions for Fig. 5, 6, 7, 8 and the linear modal table.

Every function is a plain ``f(params) -> result`` so that scripts, the report and the sweep
machinery call the same code.
"""

from __future__ import annotations

from dataclasses import dataclass, field


from ..absorber.tuning import retune_absorber
from ..linear.covariance import sperling_covariance
from ..linear.equipment import unit_psd_speeds, unit_summary
from ..linear.modal import linear_modes
from ..linear.model import LinearModel
from ..linear.pem import default_frequency_grid, pem_psd, pem_psd_speeds
from ..plotting import new_figure
from ..ride.indices import RIDE_KINDS, point_ride_indices
from ..ride.sperling import SPERLING_GRADE_LIMITS
from ..tables import markdown_table
from ..track.spectra import load_spectrum
from ..units import kmh
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import OUTPUTS, POINT_TITLES, POINTS

__all__ = ["RideTable", "ride_vs_speed", "ride_report", "equipment_vs_speed", "peak_reduction",
           "plot_fig5",
           "plot_fig6", "plot_fig7", "plot_fig8", "modal_table_markdown", "DEFAULT_SPEEDS_KMH"]

DEFAULT_SPEEDS_KMH = (200.0, 250.0, 300.0, 350.0, 400.0)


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
                "sperling": self.sperling, "sperling_lines": self.sperling_cubic,
                "sperling_cubic": self.sperling_cubic,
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
    for kind in RIDE_KINDS:
        getattr(table, kind).update({p: [] for p in points})
    for result in pem_psd_speeds(model, spectrum, speeds_kmh, f_hz):
        for kind, values in point_ride_indices(result, window_s, points).items():
            for point, value in values.items():
                getattr(table, kind)[point].append(value)
    return table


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
        for level, text in SPERLING_GRADE_LIMITS:
            ax.axhline(level, color="grey", lw=0.6, ls="--")
            ax.text(with_table.speeds_kmh[0], level, f" {text} <", fontsize=7, va="bottom",
                    color="grey")
        ax.set_title(POINT_TITLES[point])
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
        lines += [f"**Linear model, {title}**", "", markdown_table(
            ["mode", "f_d (Hz)", "f_n (Hz)", "ζ (%)"],
            [[m.name, f"{m.frequency_hz:.3f}", f"{m.natural_frequency_hz:.3f}",
              f"{100 * m.damping_ratio:.2f}"] for m in linear_modes(v)]), ""]
    return "\n".join(lines)


def ride_report(vehicle: Vehicle, spectrum, speeds_kmh=DEFAULT_SPEEDS_KMH,
                window_s: float = 5.0, floor_points=()) -> dict:
    """The ``rail-mbs ride --json`` document: the spectral RMS route under ``sperling``, the
    frequency-line method with the Garg–Dukkipati weighting under ``sperling_cubic``, GB/T
    5599-2019 Annex E under ``sperling_gbt5599``, the covariance (Lyapunov) route under
    ``sperling_covariance`` (German spectra only), W_b RMS and stationary N_MV,z; each keyed by
    point (:data:`POINTS`, then the extra floor points ``floor_x+3.5`` ...). Units with their
    own harmonic force add their lines to every index, and ``excitation`` names them."""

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
    sources = [u for u in vehicle.equipment if u.is_source]
    if sources:   # the indices include these units' own harmonic lines
        doc["excitation"] = {u.name: {"amplitude_n": u.excitation_amplitude,
                                      "frequency_hz": u.excitation_frequency} for u in sources}
    if vehicle.equipment:
        doc["equipment"] = equipment_vs_speed(vehicle, spectrum, speeds_kmh)
    return doc


def equipment_vs_speed(vehicle: Vehicle, spectrum, speeds_kmh) -> dict:
    """Per unit and speed, the RMS of its linear responses (:func:`unit_summary`): unit name
    -> ``acceleration_rms_m_s2``, ``pitch_acceleration_rms_rad_s2``, ``body_force_rms_n`` (one
    value per speed), ``travel_rms_m`` and ``support_force_rms_n`` (``front``/``rear`` -> one
    value per speed)."""
    model = LinearModel.from_vehicle(vehicle)
    per_speed = [unit_summary(vehicle, psd) for psd in unit_psd_speeds(model, spectrum,
                                                                        speeds_kmh)]
    out = {}
    for unit in vehicle.equipment:
        rows = [s[unit.name] for s in per_speed]
        out[unit.name] = {key: ({side: [r[key][side] for r in rows] for side in rows[0][key]}
                                if isinstance(rows[0][key], dict) else [r[key] for r in rows])
                          for key in rows[0]}
    return out
