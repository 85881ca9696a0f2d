"""Fig. 8 in numbers: car-body bounce / pitch acceleration RMS in 0.3–3 Hz vs the mass ratio
μ_m and the inertia ratio μ_J, every absorber re-tuned by
:func:`rail_mbs.absorber.tuning.retune_absorber` (linear engine).
"""

from __future__ import annotations

from dataclasses import dataclass, field


from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..sweep.engines import flatten_metrics
from ..sweep.linear_engine import evaluate_case
from ..tables import markdown_table
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import POINTS
from .common import BOUNCE_BAND, PITCH_BAND, run_study_sweep

__all__ = ["FIG8_MASS_RATIOS", "FIG8_INERTIA_RATIOS", "ratio_sweeps", "RatioStudy", "ratio_study"]

FIG8_MASS_RATIOS = (0.025, 0.05, 0.075, 0.1, 0.125, 0.154, 0.175, 0.2, 0.25, 0.3)
FIG8_INERTIA_RATIOS = (0.005, 0.01, 0.015, 0.02, 0.027, 0.035, 0.05, 0.075, 0.1)


def ratio_sweeps(model: str = "crh-trailer", spectrum: str = "german-high",
                 speed_kmh: float = 350.0, mass_ratios=FIG8_MASS_RATIOS,
                 inertia_ratios=FIG8_INERTIA_RATIOS):
    """Fig. 8 as two sweeps (mass ratio, inertia ratio); the absorber is re-tuned per case."""
    metrics = [BOUNCE_BAND, PITCH_BAND] + [f"sperling.{p}" for p in POINTS]
    base = {"spectrum": spectrum, "speed_kmh": float(speed_kmh), "absorber": True}

    def one(key, ratios):
        return sweep_from_dict({"engine": "linear", "model": model, "metrics": metrics,
                                "base": base, "grid": {key: [float(r) for r in ratios]}},
                               origin=f"fig08_{key}.toml")

    return one("mass_ratio", mass_ratios), one("inertia_ratio", inertia_ratios)


@dataclass
class RatioStudy:
    mass_ratios: list
    inertia_ratios: list
    bounce_rms: list          # m/s², 0.3–3 Hz, per mass ratio
    pitch_rms: list           # rad/s², 0.3–3 Hz, per inertia ratio
    baseline: dict            # without absorber: metric -> value
    own: dict                 # the vehicle's own ratios and its as-designed values
    speed_kmh: float
    results: tuple = field(repr=False, default=())

    def reduction_percent(self, kind: str) -> list:
        values, ref = ((self.bounce_rms, self.baseline[BOUNCE_BAND]) if kind == "bounce"
                       else (self.pitch_rms, self.baseline[PITCH_BAND]))
        return [100.0 * (1 - v / ref) for v in values]

    def plot(self):

        fig, axes = new_figure(1, 2, width=11, height=4.0)
        ax_b, ax_p = axes.ravel()
        ax_b.plot(self.mass_ratios, self.bounce_rms, "o-", label="absorber re-tuned per μ_m")
        ax_b.axhline(self.baseline[BOUNCE_BAND], color="k", ls="--", label="without absorber")
        ax_b.axvline(self.own["mass_ratio"], color="grey", lw=0.8, ls=":")
        ax_b.set_xlabel("mass ratio μ_m = m_e/m_b")
        ax_b.set_ylabel("car body bounce acc. RMS 0.3–3 Hz (m/s²)")
        ax_p.plot(self.inertia_ratios, self.pitch_rms, "o-", color="tab:green",
                  label="pitch support re-tuned per μ_J")
        ax_p.axhline(self.baseline[PITCH_BAND], color="k", ls="--", label="without absorber")
        ax_p.axvline(self.own["inertia_ratio"], color="grey", lw=0.8, ls=":")
        ax_p.set_xlabel("inertia ratio μ_J = J_e/J_b")
        ax_p.set_ylabel("car body pitch acc. RMS 0.3–3 Hz (rad/s²)")
        for ax in (ax_b, ax_p):
            ax.legend(fontsize=8)
        fig.suptitle(f"Mass and inertia ratio (sweeps), {self.speed_kmh:g} km/h; dotted: the "
                     f"vehicle's own ratios", fontsize=10)
        fig.tight_layout()
        return fig

    def to_json(self) -> dict:
        return {"speed_kmh": self.speed_kmh, "mass_ratios": self.mass_ratios,
                "bounce_rms_0.3_3_m_s2": self.bounce_rms,
                "bounce_reduction_percent": self.reduction_percent("bounce"),
                "inertia_ratios": self.inertia_ratios, "pitch_rms_0.3_3_rad_s2": self.pitch_rms,
                "pitch_reduction_percent": self.reduction_percent("pitch"),
                "without_absorber": self.baseline, "own_ratios": self.own}

    def table_markdown(self) -> str:
        rb = self.reduction_percent("bounce")
        rp = self.reduction_percent("pitch")
        a = markdown_table(["μ_m", "bounce RMS 0.3–3 Hz (m/s²)", "reduction vs no absorber"],
                           [[f"{m:g}", f"{v:.4g}", f"{r:.1f} %"]
                            for m, v, r in zip(self.mass_ratios, self.bounce_rms, rb)])
        b = markdown_table(["μ_J", "pitch RMS 0.3–3 Hz (rad/s²)", "reduction vs no absorber"],
                           [[f"{m:g}", f"{v:.4g}", f"{r:.1f} %"]
                            for m, v, r in zip(self.inertia_ratios, self.pitch_rms, rp)])
        return a + "\n\n" + b


def ratio_study(model: str = "crh-trailer", spectrum: str = "german-high",
                speed_kmh: float = 350.0, mass_ratios=FIG8_MASS_RATIOS,
                inertia_ratios=FIG8_INERTIA_RATIOS, *, out_dir=None, executor=None,
                progress: bool = True, workers=None, fresh: bool = False) -> RatioStudy:
    """Fig. 8 on the sweep machinery; see :func:`ratio_sweeps`."""

    mass, inertia = ratio_sweeps(model, spectrum, speed_kmh, mass_ratios, inertia_ratios)
    r_mass = run_study_sweep(mass, out_dir, executor, progress, workers, fresh)
    r_inertia = run_study_sweep(inertia, out_dir, executor, progress, workers, fresh)
    base = flatten_metrics(evaluate_case({"model": model, "spectrum": spectrum,
                                           "speed_kmh": float(speed_kmh), "absorber": False}))
    vehicle = Vehicle.load(model)
    own = {"mass_ratio": vehicle.absorber.mass / vehicle.car_body.mass,
           "inertia_ratio": vehicle.absorber.pitch_inertia / vehicle.car_body.pitch_inertia}
    return RatioStudy(list(map(float, mass_ratios)), list(map(float, inertia_ratios)),
                      r_mass.values(BOUNCE_BAND), r_inertia.values(PITCH_BAND),
                      {k: base[k] for k in (BOUNCE_BAND, PITCH_BAND)} |
                      {f"sperling.{p}": base[f"sperling.{p}"] for p in POINTS},
                      own, float(speed_kmh), (r_mass, r_inertia))
