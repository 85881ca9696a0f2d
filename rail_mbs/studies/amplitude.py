"""Beyond the paper: where the HSLDS nonlinearity starts to matter. The HSLDS vehicle at
irregularity ×0.5 … ×4 against the linear-isolator vehicle of the same tangent stiffness, the
same seed (Exudyn runs, Welch).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..mbs.simulation import simulate
from ..plotting import new_figure, pyplot
from ..scenario import Scenario
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import BANDS_HZ, OUTPUT_TITLES, OUTPUTS, band_label

__all__ = ["amplitude_case", "amplitude_study", "AmplitudeStudy", "plot_amplitude_study"]


def amplitude_case(scale: float, *, isolator: str = "hslds", model=None,
                   speed_kmh: float = 350.0, spectrum: str = "german-high", seed: int = 0,
                   duration_s: float = 120.0, dt_s: float = 1e-3, segment_s: float = 20.0,
                   quiet: bool = True) -> dict:
    """One run of the amplitude study: irregularity × ``scale``, HSLDS or linear isolators.

    Returns
    -------
    dict
        ``scale``, ``isolator``, ``band_rms`` {output: {band: value}}, ``rms`` (outputs),
        ``sperling`` {centre, leading, trailing}, ``isolators`` (deflection amplitude against
        the working range, :meth:`SimulationResult.isolator_motion`), ``f_hz`` and ``psd``
        {output: array} (Welch), ``wall_time_s``.
    """
    vehicle = model if isinstance(model, Vehicle) else Vehicle.load(model)
    if isolator == "hslds":   # with several units: HSLDS on the studied (largest) unit only
        vehicle, isolator = vehicle.hslds_case()
    scenario = Scenario(speed_kmh=speed_kmh, spectrum=spectrum, seed=seed,
                        duration_s=duration_s, dt_s=dt_s, scale=scale)
    result = simulate(vehicle, scenario, isolator=isolator, quiet=quiet)
    welch = result.welch(segment_s=segment_s)
    summary = result.summary(segment_s=segment_s)
    return {"scale": float(scale), "isolator": result.isolator,
            "band_rms": {o: {band_label(lo, hi): welch.band_rms(o, lo, hi)
                             for lo, hi in BANDS_HZ} for o in OUTPUTS},
            "rms": summary["rms_outputs"], "sperling": summary.get("sperling"),
            "isolators": summary["isolators"], "f_hz": welch.f_hz,
            "psd": dict(welch.psd), "wall_time_s": result.wall_time_s}


@dataclass
class AmplitudeStudy:
    """The HSLDS vehicle at several irregularity scales against the linear-isolator vehicle.

    Attributes
    ----------
    scales : list of float
    hslds, linear : list of dict
        :func:`amplitude_case` results, one per scale.
    """

    scales: list
    hslds: list
    linear: list
    speed_kmh: float = 350.0
    spectrum: str = "german-high"
    seed: int = 0
    duration_s: float = 120.0

    def ratio(self, output: str = "centre", band=(0.3, 3.0)) -> np.ndarray:
        """HSLDS/linear band-RMS ratio per scale (1 where the nonlinearity does not act)."""
        key = band_label(*band)
        return np.array([h["band_rms"][output][key] / l["band_rms"][output][key]
                         for h, l in zip(self.hslds, self.linear)])

    def psd_ratio(self, output: str = "centre") -> tuple[np.ndarray, list]:
        """(f, [HSLDS PSD / linear PSD per scale])."""
        f = self.hslds[0]["f_hz"]
        return f, [h["psd"][output] / np.where(l["psd"][output] > 0, l["psd"][output], np.nan)
                   for h, l in zip(self.hslds, self.linear)]

    def isolator_amplitude(self) -> np.ndarray:
        """Largest |u − u_eq| over both HSLDS supports per scale, m."""
        return np.array([max(s["amplitude_m"] for s in h["isolators"]) for h in self.hslds])

    def working_range_used(self) -> np.ndarray:
        """Largest amplitude over the working half-width per scale (> 1: beyond ±20 %)."""
        return np.array([max(s.get("working_range_used", math.nan) for s in h["isolators"])
                         for h in self.hslds])

    def left_loaded_branch(self) -> list:
        """Per scale: did a mount without stops pass below its installed state (u < 0), where
        its loaded-branch law is extrapolated? False throughout for mounts with stops (the
        designed ones), whose law holds over the whole travel: see :meth:`stop_contact_fraction`.
        """
        return [any(s.get("left_loaded_branch", False) for s in h["isolators"])
                for h in self.hslds]

    def stop_contact_fraction(self) -> np.ndarray:
        """Largest share of time any HSLDS support spends beyond a stop's clearance, per scale."""
        return np.array([max(s.get("stop_contact_fraction", math.nan) for s in h["isolators"])
                         for h in self.hslds])

    def stop_force_max_n(self) -> np.ndarray:
        """Largest stop force of any HSLDS support (N, all its mounts), per scale."""
        return np.array([max(s.get("stop_force_max_n", math.nan) for s in h["isolators"])
                         for h in self.hslds])

    def to_json(self) -> dict:
        out = {"speed_kmh": self.speed_kmh, "spectrum": self.spectrum, "seed": self.seed,
               "duration_s": self.duration_s, "scales": list(map(float, self.scales)),
               "isolator_amplitude_m": self.isolator_amplitude().tolist(),
               "left_loaded_branch": self.left_loaded_branch(),
               "stop_contact_fraction": self.stop_contact_fraction().tolist(),
               "stop_force_max_n": self.stop_force_max_n().tolist(),
               "working_range_used": self.working_range_used().tolist(),
               "working_range_m": [min(s.get("working_range_m", math.nan)
                                       for s in h["isolators"]) for h in self.hslds],
               "ratio_hslds_over_linear": {}}
        for o in OUTPUTS:
            out["ratio_hslds_over_linear"][o] = {
                band_label(lo, hi): self.ratio(o, (lo, hi)).tolist() for lo, hi in BANDS_HZ}
        out["sperling_hslds"] = [h["sperling"] for h in self.hslds]
        out["sperling_linear"] = [lin["sperling"] for lin in self.linear]
        return out

    def plot(self, output: str = "centre"):
        """Isolator deflection vs working range, and the HSLDS/linear PSD ratio per scale."""
        return plot_amplitude_study(self, output)


def amplitude_study(scales=(0.5, 1.0, 2.0, 4.0), *, model=None, speed_kmh: float = 350.0,
                    spectrum: str = "german-high", seed: int = 0, duration_s: float = 120.0,
                    dt_s: float = 1e-3, quiet: bool = True) -> AmplitudeStudy:
    """Where the HSLDS nonlinearity starts to matter (beyond the paper).

    The same vehicle with HSLDS and with linear isolators of the same (tangent) stiffness,
    the same seed, the irregularity scaled by each factor. A linear model scales its PSD
    by scale² exactly; the HSLDS/linear ratio leaves 1 where the isolators leave their
    working range (tangent within ±20 %) and where they reach their stops (the mounts' law
    holds over the whole travel, stops included, so every scale is inside it).

    Returns
    -------
    AmplitudeStudy
    """
    hslds, linear = [], []
    for s in scales:
        kwargs = dict(model=model, speed_kmh=speed_kmh, spectrum=spectrum, seed=seed,
                      duration_s=duration_s, dt_s=dt_s, quiet=quiet)
        hslds.append(amplitude_case(s, isolator="hslds", **kwargs))
        linear.append(amplitude_case(s, isolator="linear", **kwargs))
    return AmplitudeStudy(list(scales), hslds, linear, float(speed_kmh), spectrum, int(seed),
                          float(duration_s))


def plot_amplitude_study(study, output: str = "centre"):
    """Isolator deflection vs working range, and the HSLDS/linear PSD ratio per scale.

    Parameters
    ----------
    study : AmplitudeStudy
    output : str
        PSD output for the ratio panel.
    """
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
    cmap = pyplot().colormaps["plasma"]
    for n, (s, r) in enumerate(zip(scales, ratios)):
        band = study.ratio(output, (0.3, 3.0))[n]
        ax_ratio.loglog(f[keep], r[keep], color=cmap(n / max(len(scales), 1)), lw=1.0,
                          label=f"x{s:g} (0.3-3 Hz RMS ratio {band:.3f})")
    ax_ratio.axhline(1.0, color="k", lw=0.8)
    ax_ratio.set_xlabel("frequency (Hz)")
    ax_ratio.set_ylabel(f"PSD ratio HSLDS / linear isolators ({OUTPUT_TITLES[output]})")
    ax_ratio.set_title("where the nonlinearity acts (peaks: notches of the linear PSD filled)")
    ax_ratio.legend(fontsize=8)
    fig.tight_layout()
    return fig
