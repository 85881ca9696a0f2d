"""The reproduction report: every study of docs/theory.md §8, and those beyond the paper, in one run.

:func:`reproduce` runs each item of :data:`ITEMS` in turn — the same library functions the
``scripts/figNN_*.py`` call — and writes into ``out_dir``:

* one PNG per figure (named as the scripts name them);
* ``report.md`` and a self-contained ``report.html`` (images embedded as base64): per item the
  figure, the key numbers in tables, what was computed and how, and its provenance (functions,
  seeds, record lengths, wall time); a provenance section for the run (package versions, git
  commit, host, settings);
* ``results.json``: every key number, machine-readable — ``modes`` (``{"linear": [...],
  "exudyn": [...]}`` with the entries of ``rail-mbs modes --json``), ``sperling`` (speeds,
  with / without absorber at the three points), ``welch_pem_band_ratio`` (per output, 0.3–3 Hz),
  ``equipment_optimum_stiffness_per_mount_n_per_m``, then ``items`` (each item's numbers and
  status) and ``provenance``;
* ``sweeps/`` — the cases of the sweep-based studies (resumable with ``resume=True``);
  ``logs/`` — the traceback of any item that failed.

An item that fails (or whose module is not installed) is recorded as such and the run goes on;
:attr:`Report.status` is then 1. Every file is written atomically, and ``report.md``,
``report.html`` and ``results.json`` are rewritten after each item, so an interrupted run leaves
a consistent report of what finished.

``quick=True`` uses short records and fewer cases (about a minute on 2 cores); the full run
(:data:`FULL`) takes a few minutes.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import platform
import socket
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from ..absorber import theory as absorber
from ..absorber.plots import plot_fig2
from ..errors import InputError, closest
from ..io import save_figure, write_json, write_text
from ..isolator.design import design_hslds_mounts, design_isolator, write_frozen_mount
from ..isolator.disc_spring import QUASI_ZERO_ALPHA
from ..isolator.plots import DEFAULT_ALPHAS, plot_fig12, plot_fig13, plot_fig9
from ..linear.model import LinearModel
from ..linear.pem import pem_psd
from ..linear.modal import linear_modes, modes_to_json
from ..mbs.analysis import compare_modes, compare_with_pem, exudyn_modes
from ..scenario import WHEELSET_TIME_STEP_S, Scenario
from ..studies.absorber_optimum import optimise_absorber
from ..studies.amplitude import amplitude_study
from ..studies.bending_frequency import BENDING_FREQUENCIES_HZ, bending_frequency_study
from ..studies.equipment_frequency import EQUIPMENT_FREQUENCIES_HZ, equipment_frequency_study
from ..studies.equipment_stiffness import equipment_stiffness_study
from ..studies.hslds_tolerance import hslds_tolerance_study
from ..studies.linear import (DEFAULT_SPEEDS_KMH, modal_table_markdown, peak_reduction, plot_fig5,
                              plot_fig6, plot_fig8, ride_vs_speed)
from ..studies.monte_carlo import monte_carlo_study
from ..studies.ratio import ratio_study
from ..studies.speed import speed_study
from ..studies.wheel_rail import wheel_rail_study
from ..sweep.run import open_executor
from ..tables import markdown_table
from ..track.check import plot_fig4
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from . import paper
from .labels import readable_label, readable_pair, readable_range, readable_value
from .page import render_html

__all__ = ["Settings", "QUICK", "FULL", "Item", "ITEMS", "ItemOutcome", "Report", "reproduce",
           "PAPER_ITEMS"]

#: The docs/theory.md §8 items, in the paper's order; the report names each.
PAPER_ITEMS = ("Fig. 2", "Table 2/3 (linear)", "Fig. 4", "Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8",
              "Fig. 9", "Fig. 12", "Fig. 13", "Fig. 15", "Table 3", "Fig. 16")


@dataclass(frozen=True)
class Settings:
    """Record lengths and case counts of a run (SI: s, km/h)."""

    name: str
    fig15_duration_s: float
    fig15_seed: int
    fig16_check_duration_s: float
    amplitude_duration_s: float
    amplitude_scales: tuple
    sweep16_per_mount: tuple
    sweep16_duration_s: float
    monte_carlo_seeds: tuple
    monte_carlo_duration_s: float
    optimise_speeds_kmh: tuple
    optimise_evaluations: int
    speed_step_kmh: float
    hslds_tolerance_duration_s: float
    wheel_rail_duration_s: float


FULL = Settings("full", fig15_duration_s=600.0, fig15_seed=1, fig16_check_duration_s=120.0,
                amplitude_duration_s=120.0, amplitude_scales=(0.5, 1.0, 2.0, 4.0),
                sweep16_per_mount=(8e3, 12e3, 16e3, 20e3, 23.5e3, 27e3, 32e3, 40e3, 50e3, 65e3),
                sweep16_duration_s=120.0, monte_carlo_seeds=tuple(range(1, 33)),
                monte_carlo_duration_s=120.0,
                optimise_speeds_kmh=tuple(float(v) for v in range(200, 401, 25)),
                optimise_evaluations=300, speed_step_kmh=10.0, hslds_tolerance_duration_s=60.0,
                wheel_rail_duration_s=3.0)
QUICK = Settings("quick", fig15_duration_s=60.0, fig15_seed=1, fig16_check_duration_s=40.0,
                 amplitude_duration_s=40.0, amplitude_scales=(0.5, 1.0, 2.0, 4.0),
                 sweep16_per_mount=(12e3, 18e3, 23.5e3, 32e3, 45e3), sweep16_duration_s=40.0,
                 monte_carlo_seeds=(1, 2, 3, 4), monte_carlo_duration_s=40.0,
                 optimise_speeds_kmh=(200.0, 300.0, 400.0), optimise_evaluations=60,
                 speed_step_kmh=25.0, hslds_tolerance_duration_s=20.0,
                 wheel_rail_duration_s=2.0)


#: Resolution of the report's figures (PNG, dots per inch).
REPORT_DPI = 100


# ------------------------------------------------------------------------------ items
@dataclass
class _Out:
    """What an item writes: blocks of the report, numbers for results.json, provenance."""

    ctx: "_Context"
    blocks: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    numbers: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def figure(self, fig, name: str, caption: str = "") -> None:

        # 100 dpi and a 256-colour palette: sharp on screen, and the page embedding all the
        # figures stays small (about 0.6 MB instead of 2.7 MB)
        save_figure(fig, self.ctx.out_dir / name, dpi=REPORT_DPI, palette=True)
        self.figures.append(name)
        self.blocks.append(("figure", name, caption))

    def table(self, markdown: str, caption: str = "") -> None:
        if caption:
            self.blocks.append(("text", f"*{caption}*"))
        self.blocks.append(("table", markdown.strip()))

    def text(self, markdown: str) -> None:
        self.blocks.append(("text", markdown.strip()))

    def how(self, markdown: str) -> None:
        self.blocks.append(("text", "**How.** " + " ".join(markdown.split())))


@dataclass(frozen=True)
class Item:
    key: str
    title: str
    spec: str | None          # the docs/theory.md §8 item it reproduces (None: beyond the paper)
    shows: str                # what it shows
    run: object               # f(ctx, out) -> None


@dataclass
class ItemOutcome:
    key: str
    title: str
    spec: str | None
    shows: str
    status: str = "not run"   # "ok", "failed", "missing", "interrupted", "not run"
    error: str = ""
    wall_time_s: float = 0.0
    figures: list = field(default_factory=list)
    blocks: list = field(default_factory=list)
    numbers: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)


class _Context:
    def __init__(self, out_dir: Path, settings: Settings, workers, dask_address, resume,
                 progress, model=None):
        # ``model`` as the sweeps take it (a shipped name or a path); the vehicle loaded once.
        self.model = str(model) if model is not None else paper.PAPER_VEHICLE
        self.vehicle = Vehicle.load(self.model)
        if self.vehicle.absorber is None:
            raise InputError(f"{self.vehicle.path}: the vehicle has no [absorber] section; the "
                             f"study (absorber tuning, HSLDS mounts, Fig. 8, 12, 13, 16) needs one")
        # The paper's numbers stand beside ours only for the paper's vehicle (by content).
        self.is_paper = paper.is_paper_vehicle(self.vehicle)
        self.reference = paper.load_reference() if self.is_paper else None
        self.out_dir = out_dir
        self.settings = settings
        self.workers = workers
        self.dask_address = dask_address
        self.resume = resume
        self.progress = progress
        self.shared: dict = {"paper_inputs": {}}
        self._stack = contextlib.ExitStack()
        self._executor = None

    @property
    def executor(self):
        """One process pool (or Dask client) for every sweep-based item, opened on first use."""
        if self._executor is None:

            self._executor = self._stack.enter_context(
                open_executor(self.workers, self.dask_address))
        return self._executor

    def sweep_options(self) -> dict:
        return {"out_dir": self.out_dir / "sweeps", "executor": self.executor,
                "progress": self.progress, "fresh": not self.resume}

    def close(self):
        self._stack.close()

    @property
    def spectrum(self):

        return load_spectrum("german-high")


def _paper_rows(ctx, out, item: str, **computed) -> None:
    """Record numbers the paper comparison needs; for the paper's vehicle, show this item's
    rows (paper | reproduced | deviation | status) and keep them with its numbers."""
    ctx.shared["paper_inputs"].update(computed)
    if ctx.reference is None:
        return
    rows = paper.compare(ctx.shared["paper_inputs"], ctx.reference, items=[item])
    if rows:
        out.table(paper.comparison_table_markdown(rows, markdown_table),
                  "The paper beside the reproduction (deviation = reproduced − paper; status "
                  "from the stated tolerance)")
        out.numbers["paper_comparison"] = rows


def _fmt(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


# -- Fig. 2
def _fig02(ctx, out):

    # The paper draws mu = 0.1; another vehicle is shown at its own mass ratio m_e/m_b.
    v = ctx.vehicle
    mu = 0.1 if ctx.is_paper or v.absorber is None else \
        float(f"{v.absorber.mass / v.car_body.mass:.3g}")
    out.figure(plot_fig2(mass_ratio=mu), "fig02_absorber_amplification.png",
               f"Acceleration amplification of the main mass, μ = {mu:g}")
    t = absorber.tune(mu)
    lam_p, lam_q, (h_p, h_q) = absorber.fixed_points(mu, t.frequency_ratio)
    zeta_cf = float(absorber.optimal_damping_ratio_closed_form(mu))
    out.table(markdown_table(["μ", "β_opt = 1/√(1+μ)", "ζ_opt (minimax)", "ζ closed form",
                              "peak |A/θ_st|", "P: λ, height", "Q: λ, height"],
                             [[mu, _fmt(t.frequency_ratio, 6), _fmt(t.damping_ratio, 5),
                               _fmt(zeta_cf, 5), _fmt(t.peak_amplification, 5),
                               f"{lam_p:.4f}, {h_p:.4f}", f"{lam_q:.4f}, {h_q:.4f}"]]))
    out.numbers.update(t.to_json())
    out.numbers.update({"damping_ratio_closed_form": zeta_cf,
                        "fixed_points": {"P": [lam_p, h_p], "Q": [lam_q, h_q]}})
    out.how(f"`rail_mbs.absorber.plots.plot_fig2(mass_ratio={mu:g})` (as `scripts/"
            "fig02_absorber_amplification.py`); tuning from `rail_mbs.absorber.theory.tune` "
            "(β_opt = 1/√(1+μ), damping = numerical minimax of the peak) and "
            "`fixed_points` (λ, height) of P and Q.")


# -- Table 2/3 (linear)
def _table2(ctx, out):

    v = ctx.vehicle
    out.table(modal_table_markdown(v))
    out.numbers["without_absorber"] = modes_to_json(linear_modes(v.without_absorber()))["modes"]
    out.numbers["with_absorber"] = modes_to_json(linear_modes(v))["modes"]
    ctx.shared["modes_linear"] = out.numbers["with_absorber"]
    out.how("`rail_mbs.studies.linear.modal_table_markdown()` (as `scripts/"
            "table2_linear_modes.py`): eigenvalues λ of the 8-DOF (6-DOF without absorber) "
            "state matrix; f_d = Im λ/2π, f_n = |λ|/2π, ζ = −Re λ/|λ|; modes named by their "
            "kinetic-energy shares.")


# -- Fig. 4
def _fig04(ctx, out):

    s = ctx.spectrum
    out.figure(plot_fig4("german-high", speed_kmh=350.0), "fig04_track_spectrum.png",
               "German high-interference spectrum, spatial and at 350 km/h")
    f_lo, f_hi = s.frequency_band_hz(350 / 3.6)
    out.table(markdown_table(["spectrum", "wavelength band (m)", "RMS in band (mm)",
                              "frequency band at 350 km/h (Hz)"],
                             [[s.name, f"{s.lambda_min_m:g} – {s.lambda_max_m:g}",
                               _fmt(1e3 * s.band_rms(), 4), f"{f_lo:.3g} – {f_hi:.3g}"]]))
    out.numbers.update({"spectrum": s.name, "band_rms_m": s.band_rms(),
                        "lambda_band_m": [s.lambda_min_m, s.lambda_max_m]})
    out.how("`rail_mbs.track.check.plot_fig4('german-high', speed_kmh=350)` (as `scripts/"
            "fig04_track_spectrum.py`); temporal PSD S_z(f) = (2π/V) S_Ω(2πf/V).")


def _peak_rows(outputs, speed_kmh, ctx):

    v, s = ctx.vehicle, ctx.spectrum
    w = pem_psd(LinearModel.from_vehicle(v), s, speed_kmh)
    wo = pem_psd(LinearModel.from_vehicle(v.without_absorber()), s, speed_kmh)
    rows, numbers = [], {}
    for o in outputs:
        r = peak_reduction(w, wo, o)
        numbers[o] = r | {"band_rms_0.3_3_with": w.band_rms(o, 0.3, 3.0),
                          "band_rms_0.3_3_without": wo.band_rms(o, 0.3, 3.0)}
        red_rms = 100 * (1 - numbers[o]["band_rms_0.3_3_with"]
                         / numbers[o]["band_rms_0.3_3_without"])
        numbers[o]["band_rms_reduction_percent"] = red_rms
        rows.append([o, f"{r['without_absorber_peak_hz']:.3f}",
                     _fmt(r["without_absorber_peak"]), f"{r['with_absorber_peak_hz']:.3f}",
                     _fmt(r["with_absorber_peak"]), f"{r['reduction_percent']:.1f} %",
                     f"{red_rms:.1f} %"])
    table = markdown_table(["output", "peak without (Hz)", "PSD peak without", "peak with (Hz)",
                            "PSD peak with", "peak reduction", "RMS 0.3–3 Hz reduction"], rows)
    return table, numbers


# -- Fig. 5 / 6
def _fig05(ctx, out):

    out.figure(plot_fig5(ctx.vehicle, speed_kmh=350.0), "fig05_body_psd.png",
               "Car body bounce and pitch acceleration PSD, 350 km/h")
    table, numbers = _peak_rows(("bounce", "pitch"), 350.0, ctx)
    out.table(table, "PSD peak reductions in 0.3–3 Hz (units: (m/s²)²/Hz, pitch (rad/s²)²/Hz)")
    out.numbers["peak_reduction"] = numbers
    _paper_rows(ctx, out, "fig05",
                bounce_peak_frequency_hz=numbers["bounce"]["without_absorber_peak_hz"])
    out.how("`rail_mbs.studies.linear.plot_fig5(speed_kmh=350)` (as `scripts/fig05_body_psd.py`):"
            " PEM on the default grid (0.005 Hz below 5 Hz), german-high, vehicle with and "
            "without absorber; peaks by `rail_mbs.studies.linear.peak_reduction`.")


def _fig06(ctx, out):

    out.figure(plot_fig6(ctx.vehicle, speed_kmh=350.0), "fig06_bogie_psd.png",
               "Vertical acceleration PSD above the leading and trailing bogie, 350 km/h")
    table, numbers = _peak_rows(("leading", "trailing"), 350.0, ctx)
    out.table(table, "PSD peak reductions in 0.3–3 Hz ((m/s²)²/Hz)")
    out.numbers["peak_reduction"] = numbers
    out.how("`rail_mbs.studies.linear.plot_fig6(speed_kmh=350)` (as `scripts/fig06_bogie_psd.py`)"
            "; the points are the car-body floor at x = ±l_b.")


# -- Fig. 7
def _fig07(ctx, out):

    step = ctx.settings.speed_step_kmh
    speeds = [200.0 + step * i for i in range(int(round(200 / step)) + 1)]
    study = speed_study(ctx.model, speeds_kmh=speeds, **ctx.sweep_options())
    out.figure(study.plot(), "fig07_sperling_speed.png",
               "Sperling index vs speed, with and without absorber")
    every = max(1, int(round(50 / step)))
    out.table(study.table_markdown(every=every), "Sperling index W_z (RMS route)")
    # cross-check: the sweep against ride_vs_speed (what scripts/fig07_sperling_speed.py calls)
    check = ride_vs_speed(ctx.vehicle, ctx.spectrum, DEFAULT_SPEEDS_KMH)
    common = [(j, speeds.index(v)) for j, v in enumerate(DEFAULT_SPEEDS_KMH) if v in speeds]
    diffs = [abs(check.sperling[p][j] - study.with_absorber.sperling[p][i])
             for j, i in common for p in ("centre", "leading", "trailing")]
    max_diff = max(diffs) if diffs else None
    doc = study.to_json()
    ctx.shared["sperling"] = {"speeds_kmh": doc["speeds_kmh"],
                              "with_absorber": doc["with_absorber"],
                              "without_absorber": doc["without_absorber"],
                              "method": "linear model, PEM, RMS route (docs/theory.md §4), german-high"}
    out.numbers.update(doc)
    out.numbers["max_difference_vs_ride_vs_speed"] = max_diff
    r = study.result
    out.how(f"Sweep (`rail_mbs.studies.speed_study`, the definition of `scripts/sweeps/"
            f"fig07_speed.toml`): {len(r.cases)} linear cases (speed × with/without absorber) "
            f"on {r.executor or 'cached results'}; each case "
            f"`rail_mbs.sweep.linear_engine.evaluate_case`; figure by "
            f"`rail_mbs.studies.linear.plot_fig7` (as `scripts/fig07_sperling_speed.py`). "
            f"Cross-check against `ride_vs_speed` at {len(common)} speeds: largest "
            f"difference {max_diff if diffs else math.nan:.2e}.")
    out.provenance["sweep"] = {"cases": len(r.cases), "cached": r.n_cached, "run": r.n_run,
                               "executor": r.executor}
    # How far the route choice moves W_z and the absorber's reduction (the paper states the
    # reductions at 400 km/h); every route on the same PEM PSDs.
    routes = paper.sperling_routes(ctx.vehicle, ctx.spectrum, 400.0)
    rows = [[name] + [f"{v['without'][p]:.3f} → {v['with'][p]:.3f} "
                      f"({v['without'][p] - v['with'][p]:.3f})" for p in paper.POINTS]
            for name, v in routes.items()]
    out.table(markdown_table(["route", *(f"W_z {p}: without → with (reduction)" for p in paper.POINTS)],
                             rows), "Sperling index at 400 km/h by route")
    out.numbers["sperling_routes_400_kmh"] = routes
    _paper_rows(ctx, out, "fig07", sperling_routes_400=routes)


# -- Fig. 8
def _fig08(ctx, out):

    v = ctx.vehicle
    if ctx.is_paper:
        curves, sweep = {}, {}
    else:  # ratios around the vehicle's own mu_m = m_e/m_b and mu_J = J_e/J_b
        own_m = v.absorber.mass / v.car_body.mass
        own_j = v.absorber.pitch_inertia / v.car_body.pitch_inertia
        around = lambda own, factors: tuple(float(f"{own * f:.3g}") for f in factors)  # noqa: E731
        curves = {"mass_ratios": around(own_m, (1 / 3, 2 / 3, 1, 4 / 3)),
                  "inertia_ratios": around(own_j, (1 / 3, 2 / 3, 1, 4 / 3))}
        grid = (1 / 6, 1 / 3, 1 / 2, 2 / 3, 5 / 6, 1, 7 / 6, 4 / 3, 5 / 3, 2)
        sweep = {"mass_ratios": around(own_m, grid), "inertia_ratios": around(own_j, grid)}
    out.figure(plot_fig8(v, speed_kmh=350.0, **curves), "fig08_mass_ratio.png",
               "Bounce PSD per mass ratio, pitch PSD per inertia ratio (each re-tuned)")
    study = ratio_study(ctx.model, **sweep, **ctx.sweep_options())
    out.figure(study.plot(), "fig08_ratio_sweep.png",
               "The same as sweeps: acceleration RMS in 0.3–3 Hz vs μ_m and μ_J")
    out.table(study.table_markdown())
    out.numbers.update(study.to_json())
    out.how("`rail_mbs.studies.linear.plot_fig8(speed_kmh=350)` (as `scripts/fig08_mass_ratio.py`"
            "): PEM at 350 km/h for μ_m ∈ {0.05, 0.1, 0.154, 0.2} and μ_J ∈ {0.01, 0.027, 0.05, "
            "0.1}, each absorber re-tuned by `retune_absorber` (fixed-point β, minimax ζ; pitch "
            "by the support span). The numbers: `rail_mbs.studies.ratio_study`, two "
            "linear sweeps (`scripts/sweeps/fig08_*.toml`)." + (
                "" if ctx.is_paper else " Ratios for this vehicle: around its own μ_m and μ_J "
                f"(curves {curves['mass_ratios']} and {curves['inertia_ratios']})."))
    if ctx.is_paper:
        routes = paper.peak_reduction_routes(v, ctx.spectrum, 350.0, mass_ratio=0.1,
                                             inertia_ratio=0.1)
        out.numbers["peak_reduction_routes_ratio_0.1"] = routes
        _paper_rows(ctx, out, "fig08", peak_reduction_routes=routes)


# -- Fig. 9, 12, 13
def _fig09(ctx, out):

    out.figure(plot_fig9(), "fig09_disc_spring.png",
               "Disc spring force and stiffness vs deflection for several h₀/t")
    rows = []
    for a in DEFAULT_ALPHAS:
        k_flat = 1 - a * a / 2          # k_d(h0) / (kappa/t)
        rows.append([f"{a:.4g}", f"{k_flat:+.3f}",
                     "negative stiffness range" if a > QUASI_ZERO_ALPHA + 1e-12 else
                     ("quasi-zero at x = h₀" if math.isclose(a, QUASI_ZERO_ALPHA) else
                      "positive everywhere")])
    out.table(markdown_table(["α = h₀/t", "k_d(h₀) / (κ/t) = 1 − α²/2", "character"], rows))
    out.numbers["alphas"] = list(DEFAULT_ALPHAS)
    out.how("`rail_mbs.isolator.plots.plot_fig9()` (as `scripts/fig09_disc_spring.py`): "
            "Almen–László law (docs/theory.md §6), E = 206 GPa, ν = 0.3.")


def _fig12(ctx, out):

    design = design_hslds_mounts(ctx.vehicle)
    a = ctx.vehicle.absorber
    out.figure(plot_fig12(design), "fig12_isolator_stiffness.png",
               "HSLDS isolator force and tangent stiffness about equilibrium, k_a,opt marked")
    out.text("```\n" + design.format_table() + "\n```")
    out.numbers.update(design.to_json())
    out.how("`rail_mbs.isolator.plots.plot_fig12()` (as `scripts/fig12_isolator_stiffness.py`)"
            "; the mount the Exudyn model uses: `rail_mbs.isolator.design.design_hslds_mounts"
            f"(vehicle)` = `design_isolator({a.mass:g} kg, {a.mounts} mounts, k_a,opt = "
            f"k_e/{a.mounts // 2} = {a.stiffness_per_side / (a.mounts // 2) / 1e3:.4g} kN/m per "
            f"mount, working range = the vehicle file's absorber.working_range "
            f"({1e3 * a.working_range:g} mm))`.")


def _fig13(ctx, out):

    a = ctx.vehicle.absorber
    out.figure(plot_fig13(a.mass, a.mounts), "fig13_static_deflection.png",
               "Static deflection, HSLDS vs linear isolator, over the suspension frequency")
    rows, numbers = [], []
    for f in (0.5, 0.63, 1.0, 1.5, 2.0):
        try:
            d = design_isolator(a.mass, a.mounts, frequency_hz=f)
        except Exception as exc:  # noqa: BLE001 - a frequency with no design is a result
            rows.append([f"{f:g}", "–", "–", "–", f"no design: {type(exc).__name__}"])
            continue
        ratio = d.static_deflection_m / d.linear_static_deflection_m
        rows.append([f"{f:g}", f"{1e3 * d.static_deflection_m:.2f}",
                     f"{1e3 * d.linear_static_deflection_m:.1f}", f"{ratio:.3f}",
                     f"{d.stack.number_of_discs} discs"])
        numbers.append({"frequency_hz": f, "hslds_static_deflection_m": d.static_deflection_m,
                        "linear_static_deflection_m": d.linear_static_deflection_m})
    out.table(markdown_table(["f_opt (Hz)", "δ_st HSLDS (mm)", "δ linear = g/(2πf)² (mm)", "ratio",
                              "design"], rows))
    out.numbers["static_deflection"] = numbers
    out.how(f"`rail_mbs.isolator.plots.plot_fig13()` (as `scripts/fig13_static_deflection.py`),"
            f" {a.mass:g} kg on {a.mounts} mounts, working range ±15 mm; rows by "
            "`design_isolator` at the "
            "listed frequencies.")


# -- Fig. 15
def _fig15(ctx, out):

    st = ctx.settings
    scenario = Scenario(speed_kmh=350.0, spectrum="german-high", seed=st.fig15_seed,
                        duration_s=st.fig15_duration_s)
    comparison = compare_with_pem(ctx.vehicle, scenario, isolator="hslds")
    out.figure(comparison.plot(), "fig15_exudyn_vs_pem.png",
               "Car body acceleration PSD: Exudyn nonlinear (Welch) vs linear PEM, 350 km/h")
    rows = []
    for o, bands in comparison.ratios.items():
        rows.append([o] + [f"{r:.3f}" for r in bands.values()])
    bands = list(next(iter(comparison.ratios.values())).keys())
    out.table(markdown_table(["output"] + [f"Welch/PEM band RMS {b}" for b in bands], rows))
    ctx.shared["welch_pem_band_ratio"] = {o: r.get("0.3-3 Hz") for o, r in
                                          comparison.ratios.items()}
    doc = comparison.to_json()
    out.numbers.update(doc)
    out.provenance.update({"seed": st.fig15_seed, "duration_s": st.fig15_duration_s,
                           "isolator": "hslds", "dt_s": scenario.dt_s})
    out.how(f"`rail_mbs.mbs.analysis.compare_with_pem` (the `rail-mbs compare` function): the "
            f"Exudyn model with HSLDS isolators on a synthesised german-high track (seed "
            f"{st.fig15_seed}, {st.fig15_duration_s:g} s at 1 ms, generalized-α), Welch PSD "
            f"after the run-in (Hann, 20 s segments, 50 % overlap) against the PEM PSD of the "
            f"linear model; band RMS ratios.")


# -- Table 3
def _table3(ctx, out):

    v = ctx.vehicle
    kind = v.absorber.isolator if v.absorber else "linear"
    # The paper's Table 3: six modes WITHOUT the absorber, its linear and SIMPACK models; ours:
    # the linear model and the Exudyn model (SIMPACK's role) of the same vehicle.
    computed = {"linear_modes_without_absorber": paper.modes_json(
                    linear_modes(v.without_absorber())),
                "exudyn_modes_without_absorber": paper.modes_json(
                    exudyn_modes(v.without_absorber()))}
    if ctx.is_paper:
        computed["primary_damping_fit"] = paper.fit_primary_damping(v, ctx.reference)
        out.table(paper.table3_markdown(computed, ctx.reference, markdown_table),
                  "Table 3 as the paper prints it (vehicle without absorber, six modes): the "
                  "paper's linear and SIMPACK columns beside our linear and Exudyn columns")
        fit = computed["primary_damping_fit"]
        out.text(f"The paper's bogie damping ratios (and bogie frequencies) follow from the "
                 f"linear model with a primary damping of "
                 f"{fit['damping_per_axle_box_n_s_per_m'] / 1e3:.2f} kN s/m per axle box "
                 f"(least squares on the four bogie damping ratios), not the "
                 f"{fit['file_damping_per_axle_box_n_s_per_m'] / 1e3:g} kN s/m its Table 1 "
                 f"prints: " + ", ".join(f"{m['name']} {m['frequency_hz']:.4f} Hz, "
                                        f"{100 * m['damping_ratio']:.2f} %"
                                        for m in fit["modes"]
                                        if not m["name"].startswith("car body")) + ".")
    else:
        out.table(markdown_table(["mode", "f_d linear (Hz)", "f_d Exudyn (Hz)", "ζ linear (%)",
                                  "ζ Exudyn (%)"],
                                 [[a["name"], f"{a['frequency_hz']:.4f}", f"{b['frequency_hz']:.4f}",
                                   f"{100 * a['damping_ratio']:.2f}", f"{100 * b['damping_ratio']:.2f}"]
                                  for a, b in zip(computed["linear_modes_without_absorber"],
                                                  computed["exudyn_modes_without_absorber"])]),
                  "Vehicle without absorber: linear model vs Exudyn model")
    out.numbers["without_absorber"] = computed
    _paper_rows(ctx, out, "table3", **computed)
    out.text("Our own addition: the 8-mode vehicle with the absorber, both engines.")
    for isolator in ("linear", "hslds"):
        rows = compare_modes(v, isolator)
        out.table(markdown_table(
            ["mode", "f_d linear (Hz)", "f_d Exudyn (Hz)", "Δf (%)", "ζ linear (%)",
             "ζ Exudyn (%)", "Δζ (%)"],
            [[r["name"], f"{r['linear_frequency_hz']:.4f}", f"{r['exudyn_frequency_hz']:.4f}",
              f"{r['frequency_difference_percent']:+.3f}", f"{100 * r['linear_damping_ratio']:.3f}",
              f"{100 * r['exudyn_damping_ratio']:.3f}", f"{r['damping_difference_percent']:+.3f}"]
             for r in rows]), f"Linear model vs Exudyn model ({isolator} isolators, linearised "
                                   f"at the static equilibrium)")
        out.numbers[f"comparison_{isolator}"] = rows
    ctx.shared["modes_exudyn"] = modes_to_json(exudyn_modes(v, isolator=kind))["modes"]
    ctx.shared["modes_exudyn_hslds"] = modes_to_json(exudyn_modes(v, isolator="hslds"))["modes"]
    if "modes_linear" not in ctx.shared:
        ctx.shared["modes_linear"] = modes_to_json(linear_modes(v))["modes"]
    out.how("`rail_mbs.mbs.analysis.compare_modes` (`rail-mbs modes --engine exudyn`): the "
            "Exudyn model solved for its static equilibrium (gravity on, track input off), "
            "`ComputeODE2Eigenvalues` (complex, damped) there; modes named from the linearised "
            "matrices and paired with the linear model's by name.")


# -- Fig. 16
def _fig16(ctx, out):

    st = ctx.settings
    study = equipment_stiffness_study("linear", model=ctx.vehicle,
                                      mounts=ctx.vehicle.absorber.mounts, exudyn_check=True,
                                      check_duration_s=st.fig16_check_duration_s, seed=1,
                                      progress=False)
    doc = study.to_json()
    k = study.optimum_stiffness_n_per_m
    rows = [["optimum (minimum of the criterion)", f"{k / 1e3:.2f}",
             _fmt(study.optimum_criterion)],
            ["vehicle file (paper design)", f"{study.file_stiffness_n_per_m / 1e3:.2f}",
             _fmt(study.file_criterion)],
            ["without absorber", "–", _fmt(study.no_absorber_criterion)]]
    out.table(markdown_table(["design", "stiffness per mount (kN/m)",
                              f"criterion: {doc.get('criterion_meaning', doc.get('criterion'))}"],
                             rows))
    check = study.exudyn_check or {}
    if check and "error" not in check:
        out.table(markdown_table(["Exudyn check at the optimum", "value"],
                                 [[readable_label(k2)[0], readable_value(k2, v2)]
                                  for k2, v2 in check.items()]))
    ctx.shared["equipment_optimum"] = k
    if ctx.is_paper:
        # the paper does not say what its optimum minimises: the other criterion at hand
        alt = equipment_stiffness_study(model=ctx.vehicle, criterion="sperling_centre",
                                        exudyn_check=False)
        _paper_rows(ctx, out, "fig16", equipment_optimum_n_per_m=k,
                    equipment_optimum_alternatives={
                        "minimum of the Sperling index at the centre":
                            alt.optimum_stiffness_n_per_m})
    out.numbers.update(doc)
    out.provenance.update({"check_seed": 1, "check_duration_s": st.fig16_check_duration_s})
    out.figure(study.plot(), "fig16_equipment_stiffness.png",
               "Car body bounce PSD vs equipment suspension stiffness (4 mounts), and the optimum")
    out.how("`rail_mbs.studies.equipment_stiffness_study('linear')` (as the Fig. 16 script): "
            "linear-model sweep of the mount stiffness (4 mounts, 2 per support), optimum by a bounded scalar "
            "search in log k, then HSLDS mounts designed for the optimum and checked in the "
            f"Exudyn model ({st.fig16_check_duration_s:g} s, seed 1).")


# -- beyond the paper
def _amplitude(ctx, out):

    st = ctx.settings
    study = amplitude_study(st.amplitude_scales, model=ctx.vehicle,
                            duration_s=st.amplitude_duration_s, seed=1)
    doc = study.to_json()
    ratio = doc["ratio_hslds_over_linear"]["centre"]
    band = next(iter(ratio))
    rows = [[f"{s:g}", f"{r:.4f}", f"{1e3 * a:.2f}", _fmt(u, 3), _fmt(100 * c, 3),
             _fmt(f / 1e3, 4)]
            for s, r, a, u, c, f in zip(doc["scales"], ratio[band], doc["isolator_amplitude_m"],
                                        doc["working_range_used"], doc["stop_contact_fraction"],
                                        doc["stop_force_max_n"])]
    out.table(markdown_table(["irregularity scale", f"centre RMS HSLDS/linear ({band})",
                              "isolator amplitude (mm)", "share of working range",
                              "time on a stop (%)", "largest stop force per support (kN)"], rows))
    out.numbers.update(doc)
    out.provenance.update({"seed": 1, "duration_s": st.amplitude_duration_s})
    out.figure(study.plot(), "amplitude_study.png",
               "HSLDS vs linear isolators at several irregularity amplitudes")
    out.how("`rail_mbs.studies.amplitude_study`: the same track (seed 1) scaled ×"
            f"{', '.join(f'{s:g}' for s in st.amplitude_scales)}, HSLDS and linear isolators of "
            "the same tangent stiffness; where the ratio leaves 1 the nonlinearity acts. "
            "The mounts' force law holds over the whole travel: the rebound stop at the "
            "installed state (the preload bolt) and the bump stop beyond the working range are "
            "stiff, smooth contact springs, so the rows with stop contact are the hardware on "
            "its stops, not an extrapolation.")


def _sweep16(ctx, out):

    st = ctx.settings
    # the grid is drawn around the paper's 23.5 kN/m per mount; another vehicle: around its own
    a = ctx.vehicle.absorber
    scale = 1.0 if ctx.is_paper else a.stiffness_per_side / (a.mounts // 2) / 23.5e3
    grid = tuple(float(f"{k * scale:.4g}") for k in st.sweep16_per_mount)
    study = equipment_stiffness_study("exudyn-pem", ctx.model, stiffness_per_mount=grid,
                                      mounts=a.mounts,
                                      duration_s=st.sweep16_duration_s, seed=1,
                                      **ctx.sweep_options())
    out.figure(study.plot(), "fig16_sweep_exudyn.png",
               "Equipment stiffness on the nonlinear model (sweep of Exudyn runs)")
    out.table(study.table_markdown())
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"seed": 1, "duration_s": st.sweep16_duration_s,
                           "cases": len(r.cases), "executor": r.executor})
    out.how(f"`rail_mbs.studies.equipment_stiffness_study('exudyn-pem')`: {len(r.cases)} Exudyn "
            f"runs ({st.sweep16_duration_s:g} s, seed 1, linear isolators) through the sweep "
            f"machinery on {r.executor or 'cached results'}; optimum by a parabola in log k "
            f"through the grid minimum. One seed: the Welch estimate scatters by a few per cent "
            f"(see the Monte Carlo item), so the optimum is indicative.")


def _optimise(ctx, out):

    st = ctx.settings
    opt = optimise_absorber(ctx.model, speeds_kmh=st.optimise_speeds_kmh,
                            max_evaluations=st.optimise_evaluations)
    out.figure(opt.plot(), "absorber_optimisation.png",
               "Sperling index vs speed: optimised absorber beside the paper's design")
    out.table(opt.table_markdown())
    out.numbers.update(opt.to_json())
    out.how(f"`rail_mbs.studies.optimise_absorber`: bounded Nelder–Mead (scipy.optimize) in "
            f"log k_e, log c_e, log l_e minimising the largest Sperling index (RMS route, PEM) "
            f"over the three car-body points and {len(opt.speeds_kmh)} speeds in "
            f"{opt.speeds_kmh[0]:g}–{opt.speeds_kmh[-1]:g} km/h; {opt.nfev} evaluations "
            f"from the vehicle file's design and from the fixed-point re-tune ({opt.message}). "
            f"Bounds: " + ", ".join(readable_range(n, a, b) for n, (a, b) in opt.bounds.items())
            + ".")


def _flexible_models(ctx) -> tuple[str, str]:
    """(rigid, flexible) vehicles of the flexible-body items: the report's vehicle beside the
    shipped crh-trailer-flexible, or crh-trailer beside the report's if that is flexible."""

    if Vehicle.load(ctx.model).car_body.is_flexible:
        return "crh-trailer", ctx.model
    return ctx.model, "crh-trailer-flexible"


def _bending(ctx, out):

    _, flexible = _flexible_models(ctx)
    freqs = (BENDING_FREQUENCIES_HZ if ctx.settings.name != "quick"
             else BENDING_FREQUENCIES_HZ[::4])
    study = bending_frequency_study(flexible, frequencies_hz=freqs, **ctx.sweep_options())
    out.figure(study.plot(), "flexible_bending_frequency.png",
               "Sperling index at the three car-body points vs the first bending frequency")
    out.table(study.table_markdown(every=1 if len(freqs) < 10 else 2))
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"model": flexible, "cases": len(r.cases), "executor": r.executor})
    out.how(f"`rail_mbs.studies.bending_frequency_study`: {len(r.cases)} linear cases "
            f"(PEM, 350 km/h, german-high, RMS-route Sperling) through the sweep machinery; "
            f"the car body of `{flexible}` (uniform free-free beam, 3 bending modes, ζ = 2 %) "
            f"with EI scaled so that its free-free first bending frequency runs "
            f"{freqs[0]:g}–{freqs[-1]:g} Hz, with and without the equipment absorber; the "
            f"rigid body (bending_modes = 0) is the limit EI → ∞.")


def _equipment_frequency(ctx, out):

    rigid, flexible = _flexible_models(ctx)
    freqs = (EQUIPMENT_FREQUENCIES_HZ if ctx.settings.name != "quick"
             else EQUIPMENT_FREQUENCIES_HZ[::3])
    study = equipment_frequency_study(rigid, flexible, frequencies_hz=freqs,
                                      **ctx.sweep_options())
    out.figure(study.plot(), "flexible_equipment_frequency.png",
               "Sperling index vs equipment suspension frequency, rigid and flexible car body")
    out.table(study.table_markdown())
    out.numbers.update(study.to_json())
    out.provenance.update({"models": [rigid, flexible], "frequencies": len(freqs)})
    out.how(f"`rail_mbs.studies.equipment_frequency_study`: {2 * len(freqs)} linear cases "
            f"(PEM, 350 km/h), the equipment's bounce frequency √(2k_e/m_e)/2π from "
            f"{freqs[0]:g} to {freqs[-1]:g} Hz at the vehicle file's damping ratio "
            f"{study.damping_ratio:.3f}, on `{rigid}` and `{flexible}`; best = smallest "
            f"worst-point W_z. The vehicle file's 0.63 Hz is the paper's soft (HSLDS) design "
            f"for the rigid modes; on the flexible body a suspension near the bending "
            f"frequency acts as the classic bending absorber.")


def _monte_carlo(ctx, out):

    st = ctx.settings
    study = monte_carlo_study(seeds=st.monte_carlo_seeds, model=ctx.model,
                              duration_s=st.monte_carlo_duration_s,
                              **ctx.sweep_options())
    out.figure(study.plot(), "monte_carlo_exudyn.png",
               "Welch PSD over track seeds (mean, ±σ, min–max) against PEM")
    out.table(study.table_markdown())
    doc = study.to_json()
    out.numbers.update(doc)
    ctx.shared["welch_pem_band_ratio_monte_carlo"] = {
        o: s["mean"] for o, s in doc["band_ratio_summary"].items()}
    r = study.result
    out.provenance.update({"seeds": list(st.monte_carlo_seeds),
                           "duration_s": st.monte_carlo_duration_s, "executor": r.executor})
    out.how(f"`rail_mbs.studies.monte_carlo_study`: {len(r.cases)} Exudyn runs (HSLDS, 350 km/h,"
            f" seeds {st.monte_carlo_seeds[0]}–{st.monte_carlo_seeds[-1]}, "
            f"{st.monte_carlo_duration_s:g} s) through the sweep machinery (engine "
            f"`exudyn-pem`: `compare_with_pem` per case), on {r.executor or 'cached results'}.")


#: The paper's vehicle with its automatic HSLDS mount design frozen as hardware (shipped).
PAPER_VEHICLE_FROZEN_MOUNT = "crh-trailer-hslds"


def _tolerance_model(ctx) -> str:
    """The vehicle of the tolerance study: the report's own if it gives its mount as hardware;
    for the paper's vehicle the shipped copy with its design frozen; otherwise the report's
    vehicle with its design frozen into a file under ``sweeps/``."""
    if ctx.vehicle.hslds_mount is not None:
        return ctx.model
    if ctx.is_paper:
        return PAPER_VEHICLE_FROZEN_MOUNT
    return str(write_frozen_mount(ctx.vehicle, ctx.out_dir / "sweeps" /
                                  f"{Path(ctx.vehicle.path).stem}-frozen-mount.toml"))


def _wheel_rail(ctx, out):

    st = ctx.settings
    study = wheel_rail_study(ctx.model, duration_s=st.wheel_rail_duration_s,
                             **ctx.sweep_options())
    out.table(study.table_markdown(), "One wheel's force on the rail over a dipped joint "
              f"(two straight ramps of {study.half_length_m:g} m) on level track at "
              f"{study.speed_kmh:g} km/h, the wheelsets as bodies on their Hertzian contacts")
    out.figure(study.plot(), "wheel_rail_forces.png",
               "Wheel-rail forces and time off the rail against the dipped-joint depth")
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"speed_kmh": study.speed_kmh, "duration_s": st.wheel_rail_duration_s,
                           "cases": len(r.cases), "executor": r.executor})
    first = study.first_loss_depth_m
    i = study.depths_m.index(0.5e-3) if 0.5e-3 in study.depths_m else 0
    findings = (f"The static wheel load is {study.static_wheel_load_n / 1e3:.1f} kN. "
                f"A {1e3 * study.depths_m[i]:g} mm joint raises the largest wheel force to "
                f"{study.load_factor_max[i]:.2f} times that"
                + (f"; from {1e3 * first:g} mm on a wheel lifts off the rail"
                   if first is not None else "; no depth here lifts a wheel off the rail")
                + ". ")
    out.how(f"`rail_mbs.studies.wheel_rail_study`: {len(r.cases)} Exudyn runs "
            f"({st.wheel_rail_duration_s:g} s, level track, one dipped joint each) with "
            "`wheelsets = true`: each wheelset a body of its unsprung mass on its two wheels' "
            "Hertz contacts F = C_H δ^{3/2} (Zhai's coefficient; docs/theory.md §9), at the "
            f"{1e3 * r.cases[0].params.get('dt', WHEELSET_TIME_STEP_S):g} ms step their "
            f"~180 Hz mode needs, through the sweep machinery on "
            f"{r.executor or 'cached results'}. " + findings +
            "The rail is rigid (no pad, sleeper or ballast): past lift-off the wheelset lands "
            "and rings on its contacts with little damping, so the larger depths give a "
            "rigid-track upper bound of the forces, not a prediction of track loading.")


def _hslds_tolerance(ctx, out):

    st = ctx.settings
    model = _tolerance_model(ctx)
    study = hslds_tolerance_study(model, duration_s=st.hslds_tolerance_duration_s, seed=1,
                                  **ctx.sweep_options())
    out.table(study.table_markdown(), "The mount per tolerance, as built and with the seat "
              "re-set (offset: stack compression at equilibrium minus the design point with "
              "every disc flat; margin: achieved ±20 % working amplitude minus the requested "
              f"{1e3 * study.requested_working_range_m:g} mm; W_z, peak travel and time on a "
              "stop from the Exudyn run)")
    out.figure(study.plot(), "hslds_tolerance.png",
               "HSLDS mount tolerances: equilibrium offset, tangent, W_z and peak travel, as "
               "built and with the seat re-set")
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"model": model, "seed": 1, "duration_s": st.hslds_tolerance_duration_s,
                           "cases": len(r.cases), "executor": r.executor})
    out.how(f"`rail_mbs.studies.hslds_tolerance_study` (the definition of `scripts/sweeps/"
            f"hslds_tolerance.toml`): {len(r.cases)} Exudyn runs (HSLDS isolators, 350 km/h, "
            f"german-high, seed 1, {st.hslds_tolerance_duration_s:g} s) through the sweep "
            f"machinery on {r.executor or 'cached results'}, on `{model}` (the mount as "
            f"hardware), one tolerance at a time: disc force ±5 % (Young's modulus), "
            f"equipment mass ±10 %, rubber stiffness ±15 %; each with the hardware as built and "
            f"with the seat re-set on installation so that the discs sit flat under the actual "
            f"load (docs/theory.md §9). " + _tolerance_findings(study))


def _tolerance_findings(study) -> str:
    """The study's findings in words, each number taken from the study."""
    names, built, reset = study.tolerances, study.as_built, study.seat_reset
    target = study.target_stiffness_n_per_m
    ok = [i for i, s in enumerate(study.status["as_built"]) if s == "ok"]
    if not ok:
        return "No case ran."
    worst = max(ok, key=lambda i: abs(built["equilibrium_offset_m"][i]))
    text = [f"As built, the largest equilibrium offset is "
            f"{1e3 * built['equilibrium_offset_m'][worst]:+.1f} mm ({names[worst]}) and W_z at "
            f"the centre spans {min(built['sperling_centre'][i] for i in ok):.3f}–"
            f"{max(built['sperling_centre'][i] for i in ok):.3f} (nominal "
            f"{built['sperling_centre'][0]:.3f})."]
    # a mount whose equilibrium lies on a stop: its tangent there is the stop's, far above
    # the design's (the stops are 1000x stiffer)
    on_stop = [i for i in ok if built["tangent_stiffness_n_per_m"][i] > 10.0 * target]
    short = [i for i in ok if i not in on_stop and built["working_range_margin_m"][i] < 0.0]
    if short:
        text.append("Between the stops but short of the requested working range as built: "
                    + ", ".join(f"{names[i]} (offset "
                                f"{1e3 * built['equilibrium_offset_m'][i]:+.1f} mm, tangent "
                                f"{100 * built['tangent_error'][i]:+.1f} %, margin "
                                f"{1e3 * built['working_range_margin_m'][i]:+.1f} mm)"
                                for i in short) + ".")
    for i in on_stop:
        clear = {"bump": built["bump_stop_clearance_m"][i],
                 "rebound": built["rebound_stop_clearance_m"][i]}
        stop = min(clear, key=clear.get)
        text.append(f"{names[i][0].upper() + names[i][1:]} as built puts the mount on its "
                    f"{stop} stop (clearance {1e3 * clear[stop]:.2f} mm, tangent "
                    f"{built['tangent_stiffness_n_per_m'][i] / 1e3:.0f} kN/m = "
                    f"{built['tangent_stiffness_n_per_m'][i] / target:.0f}× the design's, "
                    f"peak travel {1e3 * built['travel_max_m'][i]:.1f} mm, W_z "
                    f"{built['sperling_centre'][i]:.3f})" + (
                        f"; the seat re-set restores the design point (offset "
                        f"{abs(1e3 * reset['equilibrium_offset_m'][i]):.2f} mm, tangent "
                        f"{reset['tangent_stiffness_n_per_m'][i] / 1e3:.2f} kN/m, W_z "
                        f"{reset['sperling_centre'][i]:.3f})."
                        if study.status["seat_reset"][i] == "ok" else
                        "; no seat setting puts its discs flat: the stack alone carries "
                        "more than the load there." if i in study.not_possible("seat_reset")
                        else "."))
    done = [i for i, s in enumerate(study.status["seat_reset"]) if s == "ok"]
    failed = [names[i] for i in study.not_possible("seat_reset")]
    if done:
        err = max(done, key=lambda i: abs(reset["tangent_error"][i]))
        text.append(f"With the seat re-set every offset is within "
                    f"{1e3 * max(abs(reset['equilibrium_offset_m'][i]) for i in done):.2f} mm "
                    f"and W_z within {min(reset['sperling_centre'][i] for i in done):.3f}–"
                    f"{max(reset['sperling_centre'][i] for i in done):.3f}; what it cannot "
                    f"undo is a stiffness error: the tangent stays "
                    f"{100 * reset['tangent_error'][err]:+.1f} % off the target with "
                    f"{names[err]}.")
    if failed:
        share = study.rubber_load_share
        text.append(f"A seat re-set is not possible with {', '.join(failed)}: the disc stack "
                    f"with its discs flat carries more than the load, so the rubber would have "
                    f"to pull. At the design point the rubber carries only {100 * share:.1f} % "
                    f"of the load (high static, low dynamic stiffness), so the seat can set "
                    f"the discs flat only for a load at most {100 * share:.1f} % lighter and "
                    f"discs at most {100 * share / (1 - share):.1f} % stronger than designed.")
    return " ".join(text)


ITEMS = (
    Item("fig02", "Fig. 2 — absorber amplification and fixed points", "Fig. 2",
         "acceleration amplification of the main system vs λ for ζ = 0, ∞ and the optimum, "
         "μ = 0.1, with P and Q marked", _fig02),
    Item("table2", "Table 2/3 (linear) — modes of the linear model", "Table 2/3 (linear)",
         "modal frequencies and damping ratios without (and with) absorber", _table2),
    Item("fig04", "Fig. 4 — track spectrum", "Fig. 4",
         "the track spectrum (spatial and at 350 km/h)", _fig04),
    Item("fig05", "Fig. 5 — car body bounce and pitch PSD", "Fig. 5",
         "car body bounce and pitch acceleration PSD at 350 km/h, with/without absorber", _fig05),
    Item("fig06", "Fig. 6 — PSD above the bogies", "Fig. 6",
         "acceleration PSD above the leading and trailing bogie at 350 km/h, with/without "
         "absorber", _fig06),
    Item("fig07", "Fig. 7 — Sperling index vs speed", "Fig. 7",
         "Sperling index at centre, above leading bogie, above trailing bogie vs speed "
         "(200–400 km/h), with/without absorber", _fig07),
    Item("fig08", "Fig. 8 — mass and inertia ratio", "Fig. 8",
         "bounce PSD for several mass ratios μ_m; pitch PSD for several inertia ratios μ_J "
         "(each absorber re-tuned)", _fig08),
    Item("fig09", "Fig. 9 — disc spring curves", "Fig. 9",
         "disc spring force–deflection curves for several α", _fig09),
    Item("fig12", "Fig. 12 — HSLDS isolator stiffness", "Fig. 12",
         "HSLDS isolator stiffness–displacement curve with k_a,opt", _fig12),
    Item("fig13", "Fig. 13 — static deflection", "Fig. 13",
         "static deflection: HSLDS vs linear isolator over the suspension frequency", _fig13),
    Item("fig15", "Fig. 15 — Exudyn (Welch) vs PEM", "Fig. 15",
         "car body centre acceleration PSD: Exudyn nonlinear (Welch) vs linear PEM, 350 km/h",
         _fig15),
    Item("table3", "Table 3 — linear model vs Exudyn model", "Table 3",
         "modal frequencies/damping: linear model vs Exudyn model", _table3),
    Item("fig16", "Fig. 16 — equipment suspension stiffness", "Fig. 16",
         "car body bounce PSD vs equipment suspension stiffness (4 mounts), and the optimum",
         _fig16),
    Item("amplitude", "Beyond: amplitude study (HSLDS nonlinearity)", None,
         "where the HSLDS isolators leave their working range as the irregularity grows",
         _amplitude),
    Item("sweep16", "Beyond: Fig. 16 on the nonlinear model (sweep)", None,
         "the equipment-stiffness study with every point an Exudyn run", _sweep16),
    Item("optimisation", "Beyond: absorber optimisation", None,
         "k_e, c_e and l_e minimising the worst Sperling index over 200–400 km/h, beside the "
         "paper's fixed-point design", _optimise),
    Item("monte_carlo", "Beyond: Monte Carlo over track seeds", None,
         "mean and spread of the Exudyn Welch PSD against PEM over track seeds", _monte_carlo),
    Item("bending", "Beyond: flexible car body — first bending frequency", None,
         "W_z at the centre and above the bogies vs the car body's first bending frequency "
         "6–14 Hz, with and without the equipment absorber, the rigid body as the limit",
         _bending),
    Item("equipment_frequency", "Beyond: equipment suspension on the rigid and flexible body",
         None, "W_z vs equipment suspension frequency 0.5–15 Hz: the soft HSLDS design for the "
         "rigid modes against a bending absorber, with each body's best frequency",
         _equipment_frequency),
    Item("wheel_rail", "Beyond: wheel-rail forces over a dipped joint", None,
         "the wheelsets as bodies on Hertzian contacts: largest and smallest wheel force and "
         "contact loss against the joint depth", _wheel_rail),
    Item("hslds_tolerance", "Beyond: HSLDS mount tolerances", None,
         "the HSLDS mount under disc-force (±5 %), equipment-mass (±10 %) and rubber (±15 %) "
         "tolerances, as built and with the seat re-set: equilibrium offset, tangent "
         "stiffness, working-range margin, and on the Exudyn model W_z and peak travel",
         _hslds_tolerance),
)


# ------------------------------------------------------------------------------ provenance
def _versions() -> dict:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in ("rail-mbs", "numpy", "scipy", "matplotlib", "exudyn", "distributed"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def _git() -> dict:
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                                capture_output=True, text=True, timeout=10)
        if commit.returncode != 0:
            return {"commit": None}
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                                "--untracked-files=no"], capture_output=True, text=True,
                               timeout=10)
        return {"commit": commit.stdout.strip(), "modified_files": bool(dirty.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None}


# ------------------------------------------------------------------------------ the report
@dataclass
class Report:
    out_dir: Path
    settings: Settings
    outcomes: list
    provenance: dict
    wall_time_s: float = 0.0
    interrupted: bool = False
    _shared: dict = field(default_factory=dict, repr=False)  # the items' key numbers

    @property
    def status(self) -> int:
        """0 when every item ran, 1 otherwise."""
        return 0 if all(o.status == "ok" for o in self.outcomes) else 1

    def results(self) -> dict:
        shared = self._shared
        vehicle = shared.get("vehicle", {})
        modes = {"linear": shared.get("modes_linear"), "exudyn": shared.get("modes_exudyn"),
                 "exudyn_hslds": shared.get("modes_exudyn_hslds"),
                 "vehicle": f"{vehicle.get('name', paper.PAPER_VEHICLE)} (with absorber; Exudyn "
                            f"isolators as in the vehicle file, and HSLDS)"}
        comparison = self.paper_comparison()
        return {
            "modes": modes,
            "sperling": shared.get("sperling"),
            "welch_pem_band_ratio": shared.get("welch_pem_band_ratio"),
            "welch_pem_band_ratio_monte_carlo": shared.get("welch_pem_band_ratio_monte_carlo"),
            "equipment_optimum_stiffness_per_mount_n_per_m": shared.get("equipment_optimum"),
            "vehicle": vehicle,
            # the paper's published numbers beside ours (paper's vehicle only, else [])
            "paper_comparison": comparison,
            "paper_comparison_summary": paper.status_counts(comparison),
            "items": {o.key: {"title": o.title, "spec_item": o.spec, "status": o.status,
                              "error": o.error, "wall_time_s": o.wall_time_s,
                              "figures": o.figures, "numbers": o.numbers,
                              "provenance": o.provenance} for o in self.outcomes},
            "provenance": self.provenance | {"wall_time_s": self.wall_time_s,
                                             "settings": dataclasses.asdict(self.settings)},
        }

    def paper_comparison(self) -> list:
        """Every quotation of the paper this run computed a number for, beside that number
        (:func:`rail_mbs.report.paper.compare`); empty unless the vehicle is the paper's."""
        reference = self._shared.get("paper_reference")
        if reference is None:
            return []
        return paper.compare(self._shared.get("paper_inputs", {}), reference)

    def markdown(self) -> str:
        return _render_markdown(self)

    def html(self) -> str:
        return _render_html(self)

    def write(self) -> None:

        write_json(self.out_dir / "results.json", _clean(self.results()))
        write_text(self.out_dir / "report.md", self.markdown())
        write_text(self.out_dir / "report.html", self.html())


def _clean(obj):
    """NaN/inf -> None so results.json is strict JSON; numpy -> Python."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if np is not None and isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if np is not None and isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)  # a Path, ...


def _status_cell(o: ItemOutcome) -> str:
    return {"ok": "ok", "failed": "**FAILED**", "missing": "**missing**",
            "interrupted": "interrupted", "not run": "not run"}.get(o.status, o.status)


def _blocks(report: Report) -> list:
    """The report as blocks (shared by the Markdown and the HTML rendering)."""
    st, prov = report.settings, report.provenance
    vehicle = report._shared.get("vehicle", {})
    is_paper = vehicle.get("is_paper_vehicle", True)
    name = vehicle.get("name", paper.PAPER_VEHICLE)
    b = [("h1", "rail_mbs — reproduction report" if is_paper else
                f"rail_mbs — the study for vehicle {name}"),
         ("text", f"Source study: *Low frequency vibration control of railway vehicles based on "
                  f"a high static low dynamic stiffness dynamic vibration absorber* — linear "
                  f"8-DOF model (PEM, Sperling) and a nonlinear Exudyn multibody model in "
                  f"SIMPACK's role. Vehicle: **{name}** (`{vehicle.get('path', '')}`)"
                  + ("" if is_paper else ", not the paper's (its content differs from the "
                                         "paper's Table 1), so the paper's numbers are not "
                                         "shown beside it")
                  + f". Run: **{st.name}** "
                  f"({'short records, fewer cases' if st.name == 'quick' else 'full records'}), "
                  f"{report.wall_time_s:.1f} s wall time"
                  f"{', **interrupted**' if report.interrupted else ''}.")]
    comparison = report.paper_comparison()
    if comparison:
        counts = paper.status_counts(comparison)
        b += [("h2", "Fidelity summary: the paper beside the reproduction"),
              ("text", "Every number the paper states that this run computed, with the status "
                       "its tolerance gives: " + ", ".join(f"**{n}** {s}"
                                                           for s, n in counts.items())
                       + ". *Explained* means the run itself shows the reason (another route or "
                         "a fitted parameter reproduces the paper's value, or the difference "
                         "lies between the paper's own two models); *open* means no reason "
                         "tried reproduces it. Details and the routes tried: each item below; "
                         "the same rows in `results.json` under `paper_comparison`."),
              ("table", paper.comparison_table_markdown(comparison, markdown_table,
                                                        with_item=True))]
    b += [("h2", "Summary"),
         ("table", markdown_table(["item", "paper item", "status", "wall time (s)", "figures"],
                                  [[o.title, o.spec or "beyond the paper", _status_cell(o),
                                    f"{o.wall_time_s:.1f}", ", ".join(o.figures) or "–"]
                                   for o in report.outcomes]))]
    results = report.results()
    key_rows = []
    eq = results["equipment_optimum_stiffness_per_mount_n_per_m"]
    if eq:
        key_rows.append(["equipment optimum stiffness per mount (Fig. 16)", f"{eq / 1e3:.2f} kN/m"])
    ratio = results["welch_pem_band_ratio"]
    if ratio:
        key_rows.append(["Welch/PEM band RMS ratio 0.3–3 Hz (Fig. 15)",
                         ", ".join(f"{o} {v:.3f}" if v is not None else f"{o} –"
                                   for o, v in ratio.items())])
    sp = results["sperling"]
    if sp:
        for p in ("centre", "leading", "trailing"):
            key_rows.append([f"worst W_z {p}, 200–400 km/h, without → with absorber",
                             f"{max(sp['without_absorber'][p]):.3f} → "
                             f"{max(sp['with_absorber'][p]):.3f}"])
    if key_rows:
        b += [("h2", "Key numbers"), ("table", markdown_table(["quantity", "value"], key_rows))]
    b.append(("h2", "Items"))
    for o in report.outcomes:
        b.append(("h3", o.title))
        b.append(("text", f"*{'docs/theory.md §8 item ' + o.spec if o.spec else 'Beyond the paper'}:* "
                          f"{o.shows}."))
        line = f"**Status:** {_status_cell(o)} · {o.wall_time_s:.1f} s"
        if o.error:
            line += f" · `{o.error}`"
        b.append(("text", line))
        b += o.blocks
        if o.provenance:
            b.append(("text", "**Provenance:** " + "; ".join(
                readable_pair(k, _clean(v)) for k, v in o.provenance.items())))
    b += [("h2", "Provenance"),
          ("table", markdown_table(["", ""], [
              ["command", f"`{prov.get('command', '')}`"],
              ["started", prov.get("started", "")],
              ["host", prov.get("host", "")],
              ["platform", prov.get("platform", "")],
              ["git commit", f"{prov.get('git', {}).get('commit') or 'none (not a git checkout)'}"
                                  + (" (with uncommitted changes)"
                                     if prov.get("git", {}).get("modified_files") else "")],
              *[[name, v or "not installed"] for name, v in prov.get("versions", {}).items()],
              ["settings", f"`{json.dumps(dataclasses.asdict(st))}`"],
              ["wall time", f"{report.wall_time_s:.1f} s"]])),
          ("text", "Seeds: every synthesised track is seeded (numpy `default_rng(seed)`); the "
                   "seeds are listed per item. Same seeds, same code → bit-identical runs. "
                   "Machine-readable numbers: `results.json`.")]
    return b


def _render_markdown(report: Report) -> str:
    out = []
    for block in _blocks(report):
        kind = block[0]
        if kind == "h1":
            out.append(f"# {block[1]}")
        elif kind == "h2":
            out.append(f"## {block[1]}")
        elif kind == "h3":
            out.append(f"### {block[1]}")
        elif kind == "figure":
            out.append(f"![{block[2]}]({block[1]})" + (f"\n\n*{block[2]}*" if block[2] else ""))
        else:
            out.append(block[1])
    return "\n\n".join(out) + "\n"


def _render_html(report: Report) -> str:
    """report.md as one self-contained page (markdown-it-py; contents, embedded figures)."""
    return render_html(_render_markdown(report), report.out_dir)


# ------------------------------------------------------------------------------ run
def _missing_module(exc: BaseException) -> str | None:
    """A rail_mbs module (or a name in it) that is not there yet: report it as missing."""
    if isinstance(exc, ModuleNotFoundError) and (exc.name or "").startswith("rail_mbs"):
        return f"module {exc.name} is not available"
    if isinstance(exc, ImportError) and not isinstance(exc, ModuleNotFoundError) \
            and (getattr(exc, "name", "") or "").startswith("rail_mbs"):
        return f"{exc}"
    return None


def reproduce(out_dir="out/report", quick: bool = False, *, workers: int | None = None,
              dask_address: str | None = None, resume: bool = False, only=None,
              progress: bool = True, stream=None, command: str = "", model=None) -> Report:
    """Run every item of :data:`ITEMS` (or those named in ``only``) into ``out_dir``.

    Parameters
    ----------
    out_dir : output folder (created).
    quick : short records and fewer cases (:data:`QUICK`) instead of :data:`FULL`.
    workers, dask_address : where the sweep-based items run (see
        :func:`rail_mbs.sweep.run.open_executor`); one pool serves them all.
    resume : reuse finished sweep cases under ``out_dir/sweeps`` (an interrupted run); default
        recomputes everything.
    only : item keys to run (default all).
    progress : a line per item on ``stream`` (default stderr) and progress bars on a terminal.
    model : vehicle name or path (default the paper's ``crh-trailer``): every item runs on it
        (its HSLDS mounts designed for it, sweeps around its own values) and the report is
        titled with its name; the paper's published numbers stand beside ours only when the
        vehicle has the paper's content (:func:`rail_mbs.report.paper.is_paper_vehicle`).

    Returns
    -------
    Report (already written). ``report.status`` is 1 if an item failed or is missing.
    Ctrl-C: the report of what finished is written, then KeyboardInterrupt propagates.
    """
    stream = sys.stderr if stream is None else stream
    settings = QUICK if quick else FULL
    out_dir = Path(out_dir)
    items = list(ITEMS)
    if only:
        known = {i.key for i in ITEMS}
        wanted = [k.strip() for k in (only.split(",") if isinstance(only, str) else only)]
        bad = [k for k in wanted if k not in known]
        if bad:

            raise InputError(f"unknown report item '{bad[0]}'{closest(bad[0], known)}; items: "
                             f"{', '.join(i.key for i in ITEMS)}")
        items = [i for i in ITEMS if i.key in wanted]
    # the vehicle first: a bad --model is an input error before anything is written
    ctx = _Context(out_dir, settings, workers, dask_address, resume, progress, model)
    out_dir.mkdir(parents=True, exist_ok=True)
    provenance = {"command": command or "rail_mbs.report.build.reproduce()",
                  "started": time.strftime("%Y-%m-%d %H:%M:%S %z"),
                  "host": socket.gethostname(),
                  "platform": f"{platform.system()} {platform.release()} {platform.machine()}, "
                              f"{os.cpu_count()} CPUs",
                  "versions": _versions(), "git": _git(),
                  "executor": {"workers": workers, "dask": dask_address}}
    ctx.shared["vehicle"] = {"name": ctx.vehicle.name, "model": ctx.model,
                             "path": ctx.vehicle.path,
                             "digest": paper.vehicle_digest(ctx.vehicle),
                             "is_paper_vehicle": ctx.is_paper}
    ctx.shared["paper_reference"] = ctx.reference
    provenance["vehicle"] = ctx.shared["vehicle"]
    report = Report(out_dir, settings, [ItemOutcome(i.key, i.title, i.spec, i.shows)
                                        for i in items], provenance, _shared=ctx.shared)
    start = time.perf_counter()
    (out_dir / "logs").mkdir(exist_ok=True)
    try:
        for n, (item, outcome) in enumerate(zip(items, report.outcomes), 1):
            if progress:
                stream.write(f"[{n:2d}/{len(items)}] {item.title} ...\n")
                stream.flush()
            out = _Out(ctx)
            t0 = time.perf_counter()
            try:
                item.run(ctx, out)
                outcome.status = "ok"
            except KeyboardInterrupt:
                outcome.status = "interrupted"
                raise
            except Exception as exc:  # noqa: BLE001 - one item must not end the report
                missing = _missing_module(exc)
                outcome.status = "missing" if missing else "failed"
                outcome.error = missing or f"{type(exc).__name__}: {' '.join(str(exc).split())}"

                write_text(out_dir / "logs" / f"{item.key}.txt", traceback.format_exc())
            finally:
                outcome.wall_time_s = time.perf_counter() - t0
                outcome.figures, outcome.blocks = out.figures, out.blocks
                outcome.numbers, outcome.provenance = out.numbers, out.provenance
                report.wall_time_s = time.perf_counter() - start
                if progress:
                    tail = f": {outcome.error}" if outcome.error else ""
                    stream.write(f"        {outcome.status} ({outcome.wall_time_s:.1f} s){tail}\n")
                    stream.flush()
                report.write()
    except KeyboardInterrupt:
        report.interrupted = True
        report.wall_time_s = time.perf_counter() - start
        report.write()
        raise
    finally:
        ctx.close()
    report.wall_time_s = time.perf_counter() - start
    report.write()
    return report
