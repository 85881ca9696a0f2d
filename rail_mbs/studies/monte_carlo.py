"""Beyond the paper: the Exudyn run repeated over track seeds; mean and spread of the Welch PSD
against the PEM PSD, and the band-RMS ratios (engine ``exudyn-pem``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..linear.model import LinearModel
from ..linear.pem import pem_psd
from ..plotting import new_figure
from ..ride.indices import sperling_from_psd
from ..sweep.definition import sweep_from_dict
from ..sweep.run import SweepResult
from ..tables import markdown_table
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import POINT_TITLES, POINTS
from .common import run_study_sweep

__all__ = ["MONTE_CARLO_OUTPUTS", "monte_carlo_sweep", "MonteCarloStudy", "monte_carlo_study"]

MONTE_CARLO_OUTPUTS = ("bounce", "pitch", "centre", "leading", "trailing")


def monte_carlo_sweep(seeds=tuple(range(1, 17)), model: str = "crh-trailer",
                      speed_kmh: float = 350.0, spectrum: str = "german-high",
                      isolator: str = "hslds", duration_s: float = 120.0):
    """The Exudyn run repeated over track seeds (one ``exudyn-pem`` case per seed)."""
    return sweep_from_dict({
        "engine": "exudyn-pem", "model": model,
        "metrics": [f"ratio.{o}_0.3_3" for o in MONTE_CARLO_OUTPUTS]
        + [f"sperling.{p}" for p in POINTS],
        "base": {"spectrum": spectrum, "speed_kmh": float(speed_kmh), "absorber": True,
                 "isolator": isolator, "duration": float(duration_s)},
        "grid": {"seed": [int(s) for s in seeds]}}, origin="monte_carlo_exudyn.toml")


@dataclass
class MonteCarloStudy:
    seeds: list
    f_hz: np.ndarray = field(repr=False)
    welch: dict = field(repr=False)          # output -> (n_ok, n_f) array
    pem_f_hz: np.ndarray = field(repr=False)
    pem: dict = field(repr=False)            # output -> PEM PSD on pem_f_hz
    band_ratio: dict = field(default_factory=dict)     # output -> per-seed Welch/PEM RMS ratio
    sperling: dict = field(default_factory=dict)       # point -> per-seed W_z
    sperling_pem: dict = field(default_factory=dict)   # point -> W_z of the PEM PSD
    isolator: str = ""
    duration_s: float = 0.0
    speed_kmh: float = 350.0
    result: SweepResult = field(repr=False, default=None)

    def summary(self) -> dict:
        out = {}
        for o, values in self.band_ratio.items():
            v = np.asarray([x for x in values if math.isfinite(x)])
            out[o] = {"mean": float(v.mean()) if v.size else math.nan,
                      "std": float(v.std(ddof=1)) if v.size > 1 else math.nan,
                      "min": float(v.min()) if v.size else math.nan,
                      "max": float(v.max()) if v.size else math.nan, "n": int(v.size)}
        return out

    def plot(self, outputs=("bounce", "pitch", "centre", "trailing")):

        fig, axes = new_figure(2, 2, width=11.5, height=7.5)
        for ax, o in zip(np.asarray(axes).ravel(), outputs):
            w = self.welch[o]
            if w.size:
                mean, std = w.mean(axis=0), w.std(axis=0, ddof=1) if len(w) > 1 else 0 * w[0]
                keep = self.f_hz > 0
                ax.fill_between(self.f_hz[keep], w.min(axis=0)[keep], w.max(axis=0)[keep],
                                color="tab:blue", alpha=0.15, lw=0, label="Welch min–max")
                ax.fill_between(self.f_hz[keep], np.maximum(mean - std, 1e-30)[keep],
                                (mean + std)[keep], color="tab:blue", alpha=0.3, lw=0,
                                label="Welch mean ± σ")
                ax.loglog(self.f_hz[keep], mean[keep], color="tab:blue", lw=1.0,
                          label=f"Welch mean ({len(w)} seeds)")
            ax.loglog(self.pem_f_hz, self.pem[o], color="k", lw=1.0, label="PEM (linear)")
            ax.set_xlim(0.2, 30)
            top = float(np.max(self.pem[o][(self.pem_f_hz >= 0.2) & (self.pem_f_hz <= 30)]))
            ax.set_ylim(top * 1e-5, top * 10)
            ax.set_title(o, fontsize=9)
            ax.set_xlabel("frequency (Hz)")
            ax.set_ylabel("PSD ((rad/s²)²/Hz)" if o == "pitch" else "PSD ((m/s²)²/Hz)")
            s = self.summary().get(o)
            if s and s["n"]:
                ax.text(0.02, 0.03, f"band RMS ratio 0.3–3 Hz: {s['mean']:.3f} ± {s['std']:.3f}",
                        transform=ax.transAxes, fontsize=7)
        np.asarray(axes).ravel()[0].legend(fontsize=7)
        fig.suptitle(f"Monte Carlo over track seeds — Exudyn ({self.isolator} isolators, "
                     f"{self.duration_s:g} s records) vs PEM, {self.speed_kmh:g} km/h",
                     fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"seeds": self.seeds, "isolator": self.isolator, "duration_s": self.duration_s,
                "speed_kmh": self.speed_kmh, "band_ratio_0.3_3": self.band_ratio,
                "band_ratio_summary": self.summary(), "sperling": self.sperling,
                "sperling_pem": self.sperling_pem,
                "status": self.result.status() if self.result is not None else []}

    def table_markdown(self) -> str:
        rows = [[o, f"{s['mean']:.3f}", f"{s['std']:.3f}", f"{s['min']:.3f}", f"{s['max']:.3f}",
                 s["n"]] for o, s in self.summary().items()]
        table = markdown_table(["output", "Welch/PEM band RMS 0.3–3 Hz: mean", "std", "min",
                                "max", "seeds"], rows)
        rows = []
        for p in POINTS:
            v = np.asarray([x for x in self.sperling.get(p, []) if math.isfinite(x)])
            spread = v.std(ddof=1) if v.size > 1 else 0.0
            rows.append([POINT_TITLES[p], f"{v.mean():.3f} ± {spread:.3f}" if v.size else "–",
                         f"{self.sperling_pem.get(p, math.nan):.3f}"])
        return table + "\n\n" + markdown_table(["point", "W_z Exudyn (mean ± σ over seeds)",
                                           "W_z PEM"], rows)


def monte_carlo_study(seeds=tuple(range(1, 17)), model: str = "crh-trailer",
                      speed_kmh: float = 350.0, spectrum: str = "german-high",
                      isolator: str = "hslds", duration_s: float = 120.0, *, out_dir=None,
                      executor=None, progress: bool = True, workers=None,
                      fresh: bool = False) -> MonteCarloStudy:
    """Mean and spread over track seeds of the Exudyn Welch PSD against the PEM PSD."""

    sweep = monte_carlo_sweep(seeds, model, speed_kmh, spectrum, isolator, duration_s)
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh)
    f_hz, welch = None, {o: [] for o in MONTE_CARLO_OUTPUTS}
    for record in result.records:
        if record and record["status"] == "ok" and "welch.f_hz" in record["metrics"]:
            f_hz = np.asarray(record["metrics"]["welch.f_hz"])
            for o in MONTE_CARLO_OUTPUTS:
                welch[o].append(record["metrics"][f"welch.{o}"])
    welch = {o: np.asarray(v, dtype=float) for o, v in welch.items()}
    pem = pem_psd(LinearModel.from_vehicle(Vehicle.load(model)), load_spectrum(spectrum),
                  speed_kmh)
    return MonteCarloStudy(
        [int(s) for s in seeds], f_hz if f_hz is not None else np.zeros(0), welch, pem.f_hz,
        {o: pem[o] for o in MONTE_CARLO_OUTPUTS},
        {o: result.values(f"ratio.{o}_0.3_3") for o in MONTE_CARLO_OUTPUTS},
        {p: result.values(f"sperling.{p}") for p in POINTS},
        {p: float(sperling_from_psd(pem.f_hz, pem[p])) for p in POINTS},
        isolator, float(duration_s), float(speed_kmh), result)
