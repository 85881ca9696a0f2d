"""Figures of the Exudyn studies (computing lives in :mod:`rail_mbs.mbs.analysis`).

Each function takes a result object and returns a matplotlib Figure (Agg backend, headless);
save it with :func:`rail_mbs.io.save_figure`.
"""

from __future__ import annotations

import numpy as np

from ..linear.model import OUTPUT_UNITS, OUTPUTS
from ..plotting import new_figure

__all__ = ["plot_pem_comparison", "plot_equipment_stiffness", "plot_amplitude_study",
           "plot_time_history"]

_ISOLATOR_LABELS = {"hslds": "HSLDS isolators", "linear": "linear isolators",
                    "none": "no absorber"}
_TITLES = {"bounce": "car body bounce", "pitch": "car body pitch", "centre": "car body centre",
           "leading": "above leading bogie", "trailing": "above trailing bogie"}


def _psd_axis(ax, output):
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"PSD (({OUTPUT_UNITS[output]})$^2$/Hz)")
    ax.set_title(_TITLES[output])
    ax.set_xlim(0.2, 40.0)


def plot_pem_comparison(comparison, f_min: float = 0.2, f_max: float = 40.0):
    """Fig. 15: Welch PSD of the Exudyn run over the PEM PSD, car body centre large.

    Parameters
    ----------
    comparison : rail_mbs.mbs.analysis.PemComparison
    f_min, f_max : float
        Frequency axis, Hz.
    """
    fig, axes = new_figure(2, 3, width=15.0, height=8.0)
    panels = ["centre", "bounce", "pitch", "leading", "trailing"]
    welch, pem = comparison.welch, comparison.pem
    for ax, output in zip(axes.flat, panels):
        keep = (welch.f_hz >= f_min) & (welch.f_hz <= f_max)
        ax.loglog(welch.f_hz[keep], welch[output][keep], lw=1.0, color="tab:blue",
                  label="Exudyn multibody, "
                        f"{_ISOLATOR_LABELS.get(comparison.summary.get('isolator'), '')} (Welch)")
        keep = (pem.f_hz >= f_min) & (pem.f_hz <= f_max)
        ax.loglog(pem.f_hz[keep], pem[output][keep], lw=1.4, color="tab:red", ls="--",
                  label="linear model (PEM)")
        for lo, hi in comparison.bands:
            ax.axvspan(lo, hi, color="0.9" if lo < 1 else "0.95", zorder=0)
        ratio = comparison.ratios[output]
        text = "\n".join(f"{band}: {value:.3f}" for band, value in ratio.items())
        ax.text(0.02, 0.03, f"Welch/PEM RMS\n{text}", transform=ax.transAxes, fontsize=8,
                va="bottom", bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
        _psd_axis(ax, output)
        ax.set_xlim(f_min, f_max)
        top = float(np.max(pem[output][keep]))
        ax.set_ylim(top * 1e-7, top * 5.0)
        ax.legend(fontsize=8, loc="upper right")
    ax = axes.flat[5]
    ax.grid(False)
    labels = [o for o in OUTPUTS]
    x = np.arange(len(labels))
    bands = list(next(iter(comparison.ratios.values())).keys())
    for j, band in enumerate(bands):
        values = [comparison.ratios[o][band] for o in labels]
        ax.bar(x + (j - 0.5) * 0.38, values, width=0.36, label=band)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(0.9, 1.1, color="tab:green", alpha=0.15, label="±10 %")
    every = [r for o in labels for r in comparison.ratios[o].values() if np.isfinite(r)]
    ax.set_ylim(min([0.8] + every) - 0.02, max([1.2] + every) + 0.02)
    ax.set_xticks(x, labels)
    ax.set_ylabel("band RMS ratio Welch / PEM")
    ax.set_title("band-RMS ratios")
    ax.legend(fontsize=8)
    s = comparison.summary
    fig.suptitle(f"Exudyn ({_ISOLATOR_LABELS.get(s.get('isolator'), '')}) vs PEM: "
                 f"{s.get('speed_kmh', float('nan')):g} km/h, {s.get('spectrum', '')}, "
                 f"{s.get('simulated_time_s', float('nan')):.0f} s simulated")
    fig.tight_layout()
    return fig


def plot_equipment_stiffness(study, n_curves: int = 7):
    """Fig. 16: car body bounce PSD for several mount stiffnesses, and the criterion.

    Parameters
    ----------
    study : rail_mbs.mbs.analysis.EquipmentStiffnessStudy
    n_curves : int
        PSD curves drawn (evenly picked from the sweep).
    """
    import matplotlib

    fig, axes = new_figure(1, 2, width=13.0, height=4.8)
    ax_psd, ax_crit = np.ravel(axes)
    ks = study.mount_stiffness_n_per_m
    picks = np.unique(np.linspace(0, ks.size - 1, min(n_curves, ks.size)).round().astype(int))
    cmap = matplotlib.colormaps["viridis"]
    keep = (study.f_hz >= 0.2) & (study.f_hz <= 20.0)
    for n, i in enumerate(picks):
        ax_psd.loglog(study.f_hz[keep], study.bounce_psd[i][keep],
                      color=cmap(n / max(len(picks) - 1, 1)), lw=1.0,
                      label=f"{ks[i] / 1e3:.3g} kN/m")
    ax_psd.set_xlabel("frequency (Hz)")
    ax_psd.set_ylabel("car body bounce PSD ((m/s$^2$)$^2$/Hz)")
    ax_psd.set_title(f"bounce PSD vs mount stiffness ({study.mounts} mounts, "
                     f"{study.speed_kmh:g} km/h)")
    ax_psd.legend(fontsize=7, title="per mount", title_fontsize=7)
    ax_crit.semilogx(ks, study.criterion, "o-", ms=3, label=study.criterion_name)
    ax_crit.axvline(study.optimum_stiffness_n_per_m, color="tab:red", ls="--",
                    label=f"optimum {study.optimum_stiffness_n_per_m / 1e3:.3g} kN/m")
    ax_crit.axvline(study.file_stiffness_n_per_m, color="0.4", ls=":",
                    label=f"vehicle file {study.file_stiffness_n_per_m / 1e3:.3g} kN/m")
    ax_crit.axhline(study.no_absorber_criterion, color="k", lw=0.8, label="no absorber")
    ax_crit.set_xlabel("mount stiffness (N/m)")
    ylabel = ("bounce RMS 0.3-3 Hz (m/s$^2$)" if study.criterion_name == "bounce_rms"
              else "Sperling W_z at centre")
    ax_crit.set_ylabel(ylabel)
    check = study.exudyn_check
    if check and "bounce_ratio_0.3_3" in check:
        ax_crit.set_title(f"criterion; Exudyn HSLDS check at optimum: Welch/PEM "
                          f"{check['bounce_ratio_0.3_3']:.3f}")
    else:
        ax_crit.set_title("criterion (linear PEM)")
    ax_crit.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_amplitude_study(study, output: str = "centre"):
    """Isolator deflection vs working range, and the HSLDS/linear PSD ratio per scale.

    Parameters
    ----------
    study : rail_mbs.mbs.analysis.AmplitudeStudy
    output : str
        PSD output for the ratio panel.
    """
    import matplotlib

    fig, axes = new_figure(1, 2, width=13.0, height=4.8)
    ax_amp, ax_ratio = np.ravel(axes)
    scales = np.asarray(study.scales, dtype=float)
    amplitude = study.isolator_amplitude()
    working = np.array([min(s.get("working_range_m", np.nan) for s in h["isolators"])
                        for h in study.hslds])
    ax_amp.plot(scales, 1e3 * amplitude, "o-", label="largest |u - u_eq| (HSLDS)")
    rms = np.array([max(s["rms_m"] for s in h["isolators"]) for h in study.hslds])
    ax_amp.plot(scales, 3e3 * rms, "s--", label="3 x RMS of u - u_eq")
    ax_amp.axhline(1e3 * np.nanmin(working), color="tab:red", ls=":",
                   label="working range (tangent within ±20 %)")
    u_static = min(s["static_deflection_m"] for s in study.hslds[0]["isolators"])
    ax_amp.axhline(1e3 * u_static, color="0.3", ls="-.",
                   label="rebound stop (u = 0), u_eq below equilibrium")
    contact = np.nan_to_num(study.stop_contact_fraction()) > 0.0
    if contact.any():
        ax_amp.plot(scales[contact], 1e3 * amplitude[contact], "x", color="tab:red", ms=10,
                    label="a mount reached a stop")
    left = np.array([any(s.get("left_loaded_branch", False) for s in h["isolators"])
                     for h in study.hslds])
    if left.any():   # only mounts without stops
        ax_amp.plot(scales[left], 1e3 * amplitude[left], "+", color="k", ms=10,
                    label="u < 0 reached without a stop: law extrapolated")
    ax_amp.set_xlabel("irregularity scale")
    ax_amp.set_ylabel("isolator deflection about equilibrium (mm)")
    ax_amp.set_title("HSLDS isolator travel")
    ax_amp.legend(fontsize=8)
    f, ratios = study.psd_ratio(output)
    keep = (f >= 0.3) & (f <= 30.0)
    cmap = matplotlib.colormaps["plasma"]
    for n, (s, r) in enumerate(zip(scales, ratios)):
        band = study.ratio(output, (0.3, 3.0))[n]
        ax_ratio.loglog(f[keep], r[keep], color=cmap(n / max(len(scales), 1)), lw=1.0,
                          label=f"x{s:g} (0.3-3 Hz RMS ratio {band:.3f})")
    ax_ratio.axhline(1.0, color="k", lw=0.8)
    ax_ratio.set_xlabel("frequency (Hz)")
    ax_ratio.set_ylabel(f"PSD ratio HSLDS / linear isolators ({_TITLES[output]})")
    ax_ratio.set_title("where the nonlinearity acts (peaks: notches of the linear PSD filled)")
    ax_ratio.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_time_history(result, signals=("car_body_acc_centre", "isolator_front_deflection"),
                      t_max: float | None = None):
    """A few signals of a :class:`rail_mbs.mbs.simulation.SimulationResult` against time."""
    from .simulation import SIGNAL_UNITS

    present = [s for s in signals if s in result.signals]
    fig, axes = new_figure(len(present), 1, width=10.0, height=2.4 * max(len(present), 1))
    axes = np.atleast_1d(axes).ravel()
    t = result.time_s
    keep = slice(None) if t_max is None else t <= t_max
    for ax, name in zip(axes, present):
        ax.plot(t[keep], result.signals[name][keep], lw=0.6)
        ax.set_ylabel(f"{name}\n({SIGNAL_UNITS.get(name, '')})", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig
