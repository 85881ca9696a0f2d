"""Beyond the paper: the HSLDS mount as built under manufacturing and load tolerances (disc
force, equipment mass, rubber stiffness), with and without the seat re-set on installation;
static numbers of the mount and the Exudyn run's W_z, peak travel and stop contact (engine
``exudyn``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import check_choice
from ..errors import InputError
from ..isolator.design import design_hslds_mounts
from ..plotting import new_figure
from ..sweep.definition import sweep_from_dict
from ..sweep.run import SweepResult
from ..tables import markdown_table
from ..vehicle.definition import Vehicle
from .common import run_study_sweep, sweep_model_file

__all__ = ["HSLDS_TOLERANCES", "SEAT_VARIANTS", "hslds_tolerance_sweep", "HSLDSToleranceStudy",
           "hslds_tolerance_study"]

#: The tolerance study's cases, one tolerance at a time about the nominal mount: (name, vehicle
#: key, relative change). The disc force of the Almen–László law is proportional to Young's
#: modulus, so ±5 % disc force is ±5 % E. ``scripts/sweeps/hslds_tolerance.toml`` holds the
#: same cases (a test compares them).
HSLDS_TOLERANCES = (
    ("nominal", None, 0.0),
    ("disc force −5 %", "hslds_mount.youngs_modulus", -0.05),
    ("disc force +5 %", "hslds_mount.youngs_modulus", +0.05),
    ("equipment mass −10 %", "absorber.mass", -0.10),
    ("equipment mass +10 %", "absorber.mass", +0.10),
    ("rubber stiffness −15 %", "hslds_mount.rubber_stiffness", -0.15),
    ("rubber stiffness +15 %", "hslds_mount.rubber_stiffness", +0.15),
)
#: The two installations of each tolerance: the hardware as built, and the seat re-set on
#: installation so that the discs sit flat under the actual load (case key ``seat_adjust``).
SEAT_VARIANTS = (("as_built", False), ("seat_reset", True))
_TOLERANCE_METRICS = ("static_deflection_m", "equilibrium_offset_m", "tangent_stiffness_n_per_m",
                      "tangent_error", "working_range_margin_m", "bump_stop_clearance_m",
                      "rebound_stop_clearance_m", "travel_max_m", "stop_contact_fraction")


def _tolerance_values(vehicle: Vehicle, tolerances) -> list:
    """Per tolerance its case: ``{}`` (nominal) or ``{key: value}``, the nominal value of the
    mount (or the absorber mass) changed by the relative amount, to 7 significant digits as a
    sweep file writes it."""
    if vehicle.absorber is None or vehicle.mount_hardware(vehicle.absorber.name) is None:
        raise InputError(f"vehicle '{vehicle.name}': the tolerance study needs the mount as "
                         "hardware (an [hslds_mount] section, e.g. crh-trailer-hslds; write one "
                         "with `rail-mbs isolator design ... --toml`)")
    design = design_hslds_mounts(vehicle)
    nominal = {"hslds_mount.youngs_modulus": design.disc.youngs_modulus_pa,
               "hslds_mount.rubber_stiffness": design.isolator.rubber_stiffness_n_per_m,
               "absorber.mass": vehicle.absorber.mass}
    cases = []
    for name, key, change in tolerances:
        if key is None:
            cases.append({})
            continue
        check_choice(f"tolerance '{name}'", key, nominal)
        cases.append({key: float(f"{nominal[key] * (1.0 + float(change)):.7g}")})
    return cases


#: How a case whose mount cannot be built is recorded (e.g. no seat setting puts the discs flat
#: under a lighter load): a result of the study, not a failed run.
_NO_MOUNT = "failed: IsolatorDesignError: "


def _tolerance_status(status: str) -> str:
    """A case's status for the table ("not possible: ..." for a mount that cannot be built)."""
    return "not possible: " + status[len(_NO_MOUNT):] if status.startswith(_NO_MOUNT) else status


def hslds_tolerance_sweep(model: str = "crh-trailer-hslds", speed_kmh: float = 350.0,
                          spectrum: str = "german-high", seed: int = 1,
                          duration_s: float = 60.0, tolerances=HSLDS_TOLERANCES):
    """The HSLDS tolerance study as a sweep (engine ``exudyn``): one case per tolerance of
    ``tolerances`` (:data:`HSLDS_TOLERANCES`) × :data:`SEAT_VARIANTS` (the seat inner), HSLDS
    isolators; the vehicle must give its mount as hardware (``[hslds_mount]``)."""
    model = sweep_model_file(model)
    return sweep_from_dict({
        "engine": "exudyn", "model": model,
        "metrics": [f"isolator.{m}" for m in _TOLERANCE_METRICS] + ["sperling.centre"],
        "base": {"speed_kmh": float(speed_kmh), "spectrum": spectrum, "seed": int(seed),
                 "duration": float(duration_s), "isolator": "hslds"},
        "grid": {"seat_adjust": [adjust for _, adjust in SEAT_VARIANTS]},
        "cases": _tolerance_values(Vehicle.load(model), tolerances),
    }, origin="hslds_tolerance.toml")


@dataclass
class HSLDSToleranceStudy:
    """The HSLDS mount under tolerances, as built and with the seat re-set (SI).

    ``as_built`` / ``seat_reset``: metric -> value per tolerance, the metrics
    ``static_deflection_m``, ``equilibrium_offset_m`` (stack compression at equilibrium minus
    the design point with every disc flat), ``tangent_stiffness_n_per_m`` (one mount, at
    equilibrium), ``tangent_error`` (relative to the design target), ``working_range_margin_m``
    (achieved ±20 % working amplitude minus the requested one), ``bump_stop_clearance_m`` and
    ``rebound_stop_clearance_m`` (from equilibrium; about 0 on a stop), ``travel_max_m`` (largest
    |u − u_eq| of any support in the run), ``stop_contact_fraction`` (largest time share on a
    stop) and ``sperling_centre`` (W_z at the car body centre).
    """

    tolerances: list                  # names
    changes: list                     # per tolerance {"key", "relative_change", "value"}
    as_built: dict
    seat_reset: dict
    target_stiffness_n_per_m: float
    requested_working_range_m: float
    bump_stop_clearance_m: float      # nominal mount, from equilibrium
    rubber_load_share: float = math.nan   # nominal mount: k_z u_eq / W
    model: str = ""
    speed_kmh: float = 350.0
    spectrum: str = "german-high"
    seed: int = 1
    duration_s: float = 60.0
    status: dict = field(default_factory=dict)
    result: SweepResult = field(repr=False, default=None)

    def not_possible(self, variant: str) -> list:
        """Indices of the tolerances whose mount cannot be built in ``variant`` ("as_built",
        "seat_reset"): for a seat re-set, where the stack with its discs flat carries more
        than the load."""
        return [i for i, s in enumerate(self.status.get(variant, [])) if s.startswith(_NO_MOUNT)]

    def variants(self):
        """(name, label, metrics) of the two installations."""
        return (("as_built", "as built", self.as_built),
                ("seat_reset", "seat re-set", self.seat_reset))

    def to_json(self) -> dict:
        return {"model": self.model, "speed_kmh": self.speed_kmh, "spectrum": self.spectrum,
                "seed": self.seed, "duration_s": self.duration_s,
                "target_stiffness_n_per_m": self.target_stiffness_n_per_m,
                "requested_working_range_m": self.requested_working_range_m,
                "bump_stop_clearance_m": self.bump_stop_clearance_m,
                "rubber_load_share": self.rubber_load_share,
                "tolerances": [{"name": n} | c for n, c in zip(self.tolerances, self.changes)],
                "as_built": self.as_built, "seat_reset": self.seat_reset,
                "status": self.status}

    def table_markdown(self) -> str:
        """One row per tolerance and installation: offset (mm), tangent (kN/m) and its error,
        working-range margin (mm), W_z at the centre, peak travel (mm), time on a stop (%)."""
        def num(x, fmt, scale=1.0):
            if x is None or not math.isfinite(x):
                return "–"
            text = format(scale * x, fmt)
            return format(0.0, fmt) if float(text) == 0.0 else text   # no "-0.00"

        rows = []
        for i, name in enumerate(self.tolerances):
            for variant, label, m in self.variants():
                rows.append([name, label, num(m["equilibrium_offset_m"][i], "+.2f", 1e3),
                             num(m["tangent_stiffness_n_per_m"][i], ".2f", 1e-3),
                             num(m["tangent_error"][i], "+.1f", 100.0),
                             num(m["working_range_margin_m"][i], "+.2f", 1e3),
                             num(m["sperling_centre"][i], ".3f"),
                             num(m["travel_max_m"][i], ".1f", 1e3),
                             num(m["stop_contact_fraction"][i], ".2f", 100.0),
                             _tolerance_status(self.status.get(variant, ["ok"] * len(
                                 self.tolerances))[i])])
        return markdown_table(["tolerance", "seat", "equilibrium offset (mm)", "tangent (kN/m)",
                               f"tangent vs target {self.target_stiffness_n_per_m / 1e3:.4g} kN/m "
                               "(%)", "working-range margin (mm)", "W_z centre", "peak travel (mm)",
                               "time on a stop (%)", "status"], rows)

    def plot(self):
        """Equilibrium offset, tangent stiffness, W_z at the centre and peak travel per
        tolerance, as built against seat re-set."""
        fig, axes = new_figure(2, 2, width=12.0, height=7.0, sharex=True)
        x = np.arange(len(self.tolerances))
        panels = (("equilibrium_offset_m", 1e3, "equilibrium offset from flat discs (mm)"),
                  ("tangent_stiffness_n_per_m", 1e-3, "tangent stiffness per mount (kN/m)"),
                  ("sperling_centre", 1.0, "W_z at the car body centre"),
                  ("travel_max_m", 1e3, "peak travel |u − u_eq| (mm)"))
        for ax, (metric, scale, ylabel) in zip(np.asarray(axes).ravel(), panels):
            for k, (_, label, m) in enumerate(self.variants()):
                ax.plot(x + (k - 0.5) * 0.2, scale * np.asarray(m[metric], dtype=float),
                        "os"[k], ms=6, ls="none", label=label)
            ax.set_ylabel(ylabel)
        ax_off, ax_k, _, ax_t = np.asarray(axes).ravel()
        ax_off.axhline(0.0, color="k", lw=0.8)
        impossible = self.not_possible("seat_reset")
        if impossible:
            ax_off.plot(x[impossible] + 0.1, np.zeros(len(impossible)), "x", color="tab:red",
                        ms=8, ls="none", label="no seat setting puts the discs flat")
        ax_k.set_yscale("log")    # a mount on a stop is ~100x stiffer than the design
        target = self.target_stiffness_n_per_m / 1e3
        ax_k.axhline(target, color="k", lw=0.8, label=f"design target {target:.4g} kN/m")
        ax_k.axhspan(0.8 * target, 1.2 * target, color="0.85", zorder=0, label="±20 %")
        ax_t.axhline(1e3 * self.bump_stop_clearance_m, color="tab:red", ls="--", lw=0.8,
                     label="nominal bump-stop clearance")
        ax_t.axhline(1e3 * self.requested_working_range_m, color="0.4", ls=":", lw=0.8,
                     label="requested working range")
        for ax in np.asarray(axes).ravel():
            ax.legend(fontsize=7)
        for ax in np.asarray(axes)[-1]:
            ax.set_xticks(x)
            ax.set_xticklabels(self.tolerances, rotation=30, ha="right", fontsize=8)
        fig.suptitle(f"HSLDS mount tolerances, {self.speed_kmh:g} km/h, {self.spectrum}, "
                     f"{self.duration_s:g} s Exudyn runs", fontsize=10)
        fig.tight_layout()
        return fig


def hslds_tolerance_study(model: str = "crh-trailer-hslds", speed_kmh: float = 350.0,
                          spectrum: str = "german-high", seed: int = 1,
                          duration_s: float = 60.0, tolerances=HSLDS_TOLERANCES, *,
                          out_dir=None, executor=None, progress: bool = True, workers=None,
                          fresh: bool = False) -> HSLDSToleranceStudy:
    """The HSLDS mount under disc-force, mass and rubber tolerances, as built and with the
    seat re-set, on the Exudyn model; see :func:`hslds_tolerance_sweep`."""
    model = sweep_model_file(model)
    sweep = hslds_tolerance_sweep(model, speed_kmh, spectrum, seed, duration_s, tolerances)
    result = run_study_sweep(sweep, out_dir, executor, progress, workers, fresh, plot=False)
    n = len(SEAT_VARIANTS)
    metrics = {m: f"isolator.{m}" for m in _TOLERANCE_METRICS} | {"sperling_centre":
                                                                  "sperling.centre"}
    status = result.status()
    per_variant = {}
    for j, (variant, _) in enumerate(SEAT_VARIANTS):
        per_variant[variant] = {m: [float(v) for v in result.values(column)[j::n]]
                                for m, column in metrics.items()}
    changes = [{"key": key, "relative_change": float(change),
                "value": case.get(key) if key else None}
               for (_, key, change), case in zip(tolerances, sweep.cases)]
    design = design_hslds_mounts(Vehicle.load(model))
    return HSLDSToleranceStudy(
        [name for name, _, _ in tolerances], changes, per_variant["as_built"],
        per_variant["seat_reset"], design.target_stiffness_n_per_m,
        design.requested_working_range_m, design.bump_stop_clearance_m,
        float(design.isolator.rubber_force(design.static_deflection_m)) / design.static_load_n,
        str(model), float(speed_kmh), spectrum, int(seed), float(duration_s),
        {variant: status[j::n] for j, (variant, _) in enumerate(SEAT_VARIANTS)}, result)
