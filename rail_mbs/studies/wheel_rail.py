"""Beyond the paper: the wheelsets on their Hertzian contacts over a dipped joint of each depth:
largest and smallest wheel-rail force, load factor and time off the rail (engine ``exudyn``).
"""

from __future__ import annotations

from dataclasses import dataclass, field


from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..sweep.run import SweepResult
from ..tables import markdown_table
from .common import run_study_sweep

__all__ = ["WHEEL_RAIL_JOINT_DEPTHS_M", "WHEEL_RAIL_JOINT_AT_M", "wheel_rail_sweep",
           "WheelRailStudy", "wheel_rail_study"]

#: Dipped-joint depths of the wheel-rail study, m (each side a straight ramp of this depth over
#: the half-length: 0.25-2 mrad at 1 m).
WHEEL_RAIL_JOINT_DEPTHS_M = (0.25e-3, 0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3)
#: Where the joint starts, m of the track's chainage (0: the leading wheelset at t = 0).
WHEEL_RAIL_JOINT_AT_M = 50.0
_WHEEL_RAIL_METRICS = ("wheel_rail_force_max_n", "wheel_rail_force_min_n",
                       "dynamic_load_factor_max", "contact_loss_time_s",
                       "peak_acceleration.centre")


def _joint(depth_m: float, half_length_m: float) -> str:
    return f"dipped-joint:depth={depth_m:g},half_length={half_length_m:g},at={WHEEL_RAIL_JOINT_AT_M:g}"


def wheel_rail_sweep(model: str = "crh-trailer", speed_kmh: float = 300.0,
                     depths_m=WHEEL_RAIL_JOINT_DEPTHS_M, half_length_m: float = 1.0,
                     duration_s: float = 3.0):
    """The wheelsets on their Hertzian contacts over a dipped joint of each depth (m; two
    straight ramps of ``half_length_m``) on level track at ``speed_kmh``; Exudyn engine."""
    return sweep_from_dict({
        "engine": "exudyn", "model": model, "metrics": list(_WHEEL_RAIL_METRICS),
        "base": {"speed_kmh": float(speed_kmh), "spectrum": "none", "wheelsets": True,
                 "duration": float(duration_s), "fade_in": 0.0},
        "grid": {"events": [[_joint(d, half_length_m)] for d in depths_m]},
    }, origin="wheel_rail.toml")


@dataclass
class WheelRailStudy:
    """Wheel-rail forces over a dipped joint against its depth (SI; forces of one wheel).

    Per depth: ``force_max_n`` / ``force_min_n`` (largest and smallest force of any wheel on
    the rail, N; 0: a wheel lifted off), ``load_factor_max`` (largest force over the static
    wheel load), ``contact_loss_time_s`` (how long any wheel was off the rail, s) and
    ``peak_acceleration_centre_m_s2`` (car body centre).
    """

    depths_m: list
    half_length_m: float
    speed_kmh: float
    model: str
    duration_s: float
    force_max_n: list
    force_min_n: list
    load_factor_max: list
    contact_loss_time_s: list
    peak_acceleration_centre_m_s2: list
    result: SweepResult = field(repr=False, default=None)

    @property
    def static_wheel_load_n(self) -> float:
        """One wheel's static load, N (the largest force over its load factor)."""
        return float(self.force_max_n[0] / self.load_factor_max[0])

    @property
    def first_loss_depth_m(self) -> float | None:
        """The smallest depth at which a wheel lifted off, m (None: none did)."""
        return next((d for d, t in zip(self.depths_m, self.contact_loss_time_s) if t > 0), None)

    def to_json(self) -> dict:
        return {"depths_m": self.depths_m, "half_length_m": self.half_length_m,
                "speed_kmh": self.speed_kmh, "model": self.model,
                "duration_s": self.duration_s, "static_wheel_load_n": self.static_wheel_load_n,
                "wheel_rail_force_max_n": self.force_max_n,
                "wheel_rail_force_min_n": self.force_min_n,
                "dynamic_load_factor_max": self.load_factor_max,
                "contact_loss_time_s": self.contact_loss_time_s,
                "peak_acceleration_centre_m_s2": self.peak_acceleration_centre_m_s2,
                "first_contact_loss_depth_m": self.first_loss_depth_m}

    def table_markdown(self) -> str:
        rows = [[f"{1e3 * d:g}", f"{1e3 * d / self.half_length_m:g}", f"{q / 1e3:.1f}",
                 f"{f:.2f}", f"{qmin / 1e3:.1f}", f"{1e3 * t:.1f}", f"{a:.4f}"]
                for d, q, f, qmin, t, a in zip(self.depths_m, self.force_max_n,
                                               self.load_factor_max, self.force_min_n,
                                               self.contact_loss_time_s,
                                               self.peak_acceleration_centre_m_s2)]
        return markdown_table(["joint depth (mm)", "ramp angle (mrad)", "largest wheel force (kN)",
                               "over static load", "smallest wheel force (kN)",
                               "wheels off the rail (ms)", "car body centre peak (m/s²)"], rows)

    def plot(self):
        """Largest and smallest wheel force against the joint depth, with the static load,
        and the time off the rail on a second axis."""
        fig, ax = new_figure(1, 1, width=8.0, height=4.5)
        depth_mm = [1e3 * d for d in self.depths_m]
        ax.plot(depth_mm, [q / 1e3 for q in self.force_max_n], "o-", label="largest wheel force")
        ax.plot(depth_mm, [q / 1e3 for q in self.force_min_n], "s-", label="smallest wheel force")
        ax.axhline(self.static_wheel_load_n / 1e3, color="0.3", ls="--", lw=0.8,
                   label="static wheel load")
        ax.set_xlabel("dipped-joint depth (mm)")
        ax.set_ylabel("force of one wheel on the rail (kN)")
        loss = ax.twinx()
        loss.bar(depth_mm, [1e3 * t for t in self.contact_loss_time_s],
                 width=0.12 * (max(depth_mm) - min(depth_mm) or 1.0), color="tab:red",
                 alpha=0.3, label="time with a wheel off the rail")
        loss.set_ylabel("time with a wheel off the rail (ms)")
        ax.set_zorder(loss.get_zorder() + 1)   # the force curves over the bars
        ax.patch.set_visible(False)
        handles = ax.get_legend_handles_labels()[0] + loss.get_legend_handles_labels()[0]
        ax.legend(handles, [h.get_label() for h in handles], fontsize=8, loc="upper left")
        ax.set_title(f"wheelsets on Hertzian contacts: dipped joint (half-length "
                     f"{self.half_length_m:g} m) at {self.speed_kmh:g} km/h, rigid track")
        fig.tight_layout()
        return fig


def wheel_rail_study(model: str = "crh-trailer", speed_kmh: float = 300.0,
                     depths_m=WHEEL_RAIL_JOINT_DEPTHS_M, half_length_m: float = 1.0,
                     duration_s: float = 3.0, *, out_dir=None, executor=None,
                     progress: bool = True, workers=None, fresh: bool = False) -> WheelRailStudy:
    """Wheel-rail forces against dipped-joint depth; see :func:`wheel_rail_sweep`."""
    sweep = wheel_rail_sweep(model, speed_kmh, depths_m, half_length_m, duration_s)
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh, plot=False)

    def values(metric):
        return [float(v) for v in result.values(metric)]

    return WheelRailStudy(
        [float(d) for d in depths_m], float(half_length_m), float(speed_kmh), str(model),
        float(duration_s), values("wheel_rail_force_max_n"), values("wheel_rail_force_min_n"),
        values("dynamic_load_factor_max"), values("contact_loss_time_s"),
        values("peak_acceleration.centre"), result)
