"""Beyond the paper: the P2 force over a dipped joint on a track structure against the P2
formula, per speed and dip angle 2α (engine ``exudyn``, wheelset bodies; docs/theory.md §11).

Each run: level track, one dipped joint of total angle 2α whose ramps last at least 5 periods
of the slowest shipped track's P2 mode (the formula assumes a lasting ramp), on each track
structure; the rigid track (K_t → ∞) is kept as the limit. Per run: the low-passed contact
force's peak (``p2_force_max_n``), the low-passed track force's peak (``track_force_max_n``,
lumped tracks), the P2 formula for the same M_u, M_t, K_t, C_t, V, 2α (``p2_formula_n``), the
raw wheel-rail peak and the time off the rail.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..tables import markdown_table
from ..track.structure import RIGID
from ..vehicle.definition import Vehicle
from .common import run_study_sweep, sweep_model_file

__all__ = ["P2_TRACKS", "P2_SPEEDS_KMH", "P2_DIP_ANGLES_RAD", "P2_JOINT_AT_M",
           "P2_RAMP_TIME_S", "p2_half_length_m", "p2_sweep", "P2Study", "p2_study"]

#: Track structures of the study; the rigid track last, as the limit K_t → ∞.
P2_TRACKS = ("p2-reference", "ballasted-high-speed", RIGID)
#: Speeds of the study, km/h.
P2_SPEEDS_KMH = (100.0, 200.0, 300.0)
#: Total dip angles 2α of the joint, rad.
P2_DIP_ANGLES_RAD = (0.002, 0.004)
#: Where the joint starts, m of chainage (0: the leading wheelset at t = 0).
P2_JOINT_AT_M = 20.0
#: Shortest ramp time, s: 5 periods of the slowest shipped track's P2 mode (40 Hz on the
#: ballasted track, 54 Hz on p2-reference).
P2_RAMP_TIME_S = 0.125
_METRICS = ("p2_force_max_n", "track_force_max_n", "p2_formula_n", "wheel_rail_force_max_n",
            "dynamic_load_factor_max", "contact_loss_time_s")


def p2_half_length_m(speed_kmh: float) -> float:
    """Ramp half-length at ``speed_kmh``: :data:`P2_RAMP_TIME_S` of travel, up to 0.5 m."""
    return math.ceil(2.0 * speed_kmh / 3.6 * P2_RAMP_TIME_S) / 2.0


def p2_sweep(model: str = "crh-trailer", speed_kmh: float = 200.0, tracks=P2_TRACKS,
             dip_angles_rad=P2_DIP_ANGLES_RAD):
    """Track structure × dip angle at one speed (the ramps' half-length follows the speed);
    long enough for every wheelset to pass the joint."""
    half = p2_half_length_m(speed_kmh)
    positions = Vehicle.load(model).wheel_positions_m
    travel = P2_JOINT_AT_M + 2.0 * half + (max(positions) - min(positions))
    events = [[f"dipped-joint:depth={0.5 * a * half:g},half_length={half:g},"
               f"at={P2_JOINT_AT_M:g}"] for a in dip_angles_rad]
    return sweep_from_dict({
        "engine": "exudyn", "model": sweep_model_file(model), "metrics": list(_METRICS),
        "base": {"speed_kmh": float(speed_kmh), "spectrum": "none", "wheelsets": True,
                 "duration": round(travel / (speed_kmh / 3.6) + 0.2, 3), "fade_in": 0.0,
                 "isolator": "linear"},
        "grid": {"track_structure": list(tracks), "events": events},
    }, origin=f"p2_force_{speed_kmh:g}kmh.toml")


@dataclass
class P2Study:
    """P2 forces per track structure, speed and dip angle (forces of one wheel, N).

    ``rows``: one dict per run with ``track``, ``speed_kmh``, ``dip_angle_rad``,
    ``half_length_m`` and the metrics ``p2_force_max_n``, ``track_force_max_n``,
    ``p2_formula_n`` (None on the rigid track), ``wheel_rail_force_max_n``,
    ``static_wheel_load_n``, ``contact_loss_time_s``.
    """

    model: str
    rows: list
    results: list = field(repr=False, default_factory=list)

    def to_json(self) -> dict:
        return {"model": self.model, "p2_rows": self.rows,
                "lowpass": "Butterworth order 4, zero-phase, 150 Hz"}

    def rows_of(self, track: str) -> list:
        return [r for r in self.rows if r["track"] == track]

    def table_markdown(self) -> str:
        def kn(value):
            return "—" if value is None or not math.isfinite(value) else f"{value / 1e3:.1f}"

        rows = []
        for r in self.rows:
            label = r["track"] if r["track"] != RIGID else "rigid (limit K_t → ∞)"
            rows.append([label, f"{r['speed_kmh']:g}", f"{1e3 * r['dip_angle_rad']:g}",
                         kn(r["static_wheel_load_n"]), kn(r["p2_formula_n"]),
                         kn(r["track_force_max_n"]), kn(r["p2_force_max_n"]),
                         kn(r["wheel_rail_force_max_n"]), f"{1e3 * r['contact_loss_time_s']:.1f}"])
        return markdown_table(["track", "speed (km/h)", "2α (mrad)", "P0 (kN)",
                               "P2 formula (kN)", "track force, low-passed (kN)",
                               "contact force, low-passed (kN)", "contact force, raw (kN)",
                               "off the rail (ms)"], rows)

    def plot(self):
        """Low-passed track force (lumped tracks) and contact force against speed per dip
        angle and track, with the P2 formula; the rigid track's contact force as the limit."""
        angles = sorted({r["dip_angle_rad"] for r in self.rows})
        fig, axes = new_figure(1, len(angles), width=6.0 * len(angles), height=4.5)
        axes = list(axes.ravel()) if hasattr(axes, "ravel") else [axes]
        for ax, angle in zip(axes, angles):
            for track in dict.fromkeys(r["track"] for r in self.rows):
                rows = [r for r in self.rows if r["track"] == track
                        and r["dip_angle_rad"] == angle]
                v = [r["speed_kmh"] for r in rows]
                if track == RIGID:
                    ax.plot(v, [r["p2_force_max_n"] / 1e3 for r in rows], "k:", marker="x",
                            label="rigid (limit): contact force")
                    continue
                line, = ax.plot(v, [r["track_force_max_n"] / 1e3 for r in rows], "o-",
                                label=f"{track}: track force")
                ax.plot(v, [r["p2_force_max_n"] / 1e3 for r in rows], "s--",
                        color=line.get_color(), label=f"{track}: contact force")
                ax.plot(v, [r["p2_formula_n"] / 1e3 for r in rows], "^:",
                        color=line.get_color(), label=f"{track}: P2 formula")
            ax.set_xlabel("speed (km/h)")
            ax.set_ylabel("force of one wheel, low-passed 150 Hz (kN)")
            ax.set_title(f"dipped joint, 2α = {1e3 * angle:g} mrad")
            ax.legend(fontsize=7, loc="upper left")
        fig.tight_layout()
        return fig


def p2_study(model: str = "crh-trailer", speeds_kmh=P2_SPEEDS_KMH, tracks=P2_TRACKS,
             dip_angles_rad=P2_DIP_ANGLES_RAD, *, out_dir=None, executor=None,
             progress: bool = True, workers=None, fresh: bool = False) -> P2Study:
    """P2 forces per speed (one sweep each: :func:`p2_sweep`), track and dip angle."""
    rows, results = [], []
    for speed in speeds_kmh:
        result = run_study_sweep(p2_sweep(model, speed, tracks, dip_angles_rad), out_dir,
                                 executor, progress, workers, fresh, plot=False)
        results.append(result)
        half = p2_half_length_m(speed)
        values = {k: result.values(k) for k in _METRICS}   # NaN: a case that failed
        for j, case in enumerate(result.cases):
            m = {k: values[k][j] for k in _METRICS}
            factor = m["dynamic_load_factor_max"]
            rows.append({
                "track": case.params["track_structure"], "speed_kmh": float(speed),
                # the grid is track x angle, angles innermost
                "dip_angle_rad": float(dip_angles_rad[j % len(dip_angles_rad)]),
                "half_length_m": half,
                **{k: _finite(m[k]) for k in ("p2_force_max_n", "track_force_max_n",
                                              "p2_formula_n", "wheel_rail_force_max_n")},
                "static_wheel_load_n": _finite(m["wheel_rail_force_max_n"] / factor)
                if factor and math.isfinite(factor) else None,
                "contact_loss_time_s": float(m["contact_loss_time_s"])})
    return P2Study(str(model), rows, results)


def _finite(value):
    return None if value is None or not math.isfinite(float(value)) else float(value)
