"""The report items of the linear model: the absorber's fixed points (Fig. 2), the modes (Table
2/3), the track spectrum (Fig. 4), the PSDs (Fig. 5, 6), ride vs speed (Fig. 7), the mass and
inertia ratios (Fig. 8).
"""

from __future__ import annotations

import math

import numpy as np

from ...absorber import theory as absorber
from ...absorber.plots import plot_fig2
from ...linear.model import LinearModel
from ...linear.pem import pem_psd
from ...linear.modal import linear_modes, modes_to_json
from ...studies.linear import (DEFAULT_SPEEDS_KMH, modal_table_markdown, peak_reduction, plot_fig5,
                              plot_fig6, plot_fig8, ride_vs_speed)
from ...studies.ratio import ratio_study
from ...studies.speed import speed_study
from ...tables import markdown_table
from ...track.check import plot_fig4
from ...vehicle.outputs import POINTS
from .. import paper
from ..context import fmt, paper_rows

__all__ = ["fig02", "table2", "fig04", "peak_rows", "fig05", "fig06", "fig07", "fig08"]


# -- Fig. 2
def fig02(ctx, out):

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
                             [[mu, fmt(t.frequency_ratio, 6), fmt(t.zeta_main, 5),
                               fmt(zeta_cf, 5), fmt(t.peak_amplification, 5),
                               f"{lam_p:.4f}, {h_p:.4f}", f"{lam_q:.4f}, {h_q:.4f}"]]))
    out.numbers.update(t.to_json())
    out.numbers.update({"damping_ratio_closed_form": zeta_cf,
                        "fixed_points": {"P": [lam_p, h_p], "Q": [lam_q, h_q]}})
    out.how(f"`rail_mbs.absorber.plots.plot_fig2(mass_ratio={mu:g})` (as `scripts/"
            "fig02_absorber_amplification.py`); tuning from `rail_mbs.absorber.theory.tune` "
            "(β_opt = 1/√(1+μ), damping = numerical minimax of the peak) and "
            "`fixed_points` (λ, height) of P and Q.")


# -- Table 2/3 (linear)
def table2(ctx, out):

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
def fig04(ctx, out):

    s = ctx.spectrum
    out.figure(plot_fig4("german-high", speed_kmh=350.0), "fig04_track_spectrum.png",
               "German high-interference spectrum, spatial and at 350 km/h")
    f_lo, f_hi = s.frequency_band_hz(350 / 3.6)
    out.table(markdown_table(["spectrum", "wavelength band (m)", "RMS in band (mm)",
                              "frequency band at 350 km/h (Hz)"],
                             [[s.name, f"{s.lambda_min_m:g} – {s.lambda_max_m:g}",
                               fmt(1e3 * s.band_rms(), 4), f"{f_lo:.3g} – {f_hi:.3g}"]]))
    out.numbers.update({"spectrum": s.name, "band_rms_m": s.band_rms(),
                        "lambda_band_m": [s.lambda_min_m, s.lambda_max_m]})
    out.how("`rail_mbs.track.check.plot_fig4('german-high', speed_kmh=350)` (as `scripts/"
            "fig04_track_spectrum.py`); temporal PSD S_z(f) = (2π/V) S_Ω(2πf/V).")


def peak_rows(outputs, speed_kmh, ctx):

    v, s = ctx.vehicle, ctx.spectrum
    w = pem_psd(LinearModel.from_vehicle(v), s, speed_kmh)
    wo = pem_psd(LinearModel.from_vehicle(v.without_absorber()), s, speed_kmh)
    rows, numbers = [], {}
    for o in outputs:
        r = peak_reduction(w, wo, o)
        # the grid's step at the peak: a frequency read off the grid is known to that step
        i = int(np.argmin(np.abs(wo.f_hz - r["without_absorber_peak_hz"])))
        step = float(np.max(np.diff(wo.f_hz)[max(i - 1, 0):i + 1]))
        numbers[o] = r | {"band_rms_0.3_3_with": w.band_rms(o, 0.3, 3.0),
                          "band_rms_0.3_3_without": wo.band_rms(o, 0.3, 3.0),
                          "grid_step_at_peak_hz": step}
        red_rms = 100 * (1 - numbers[o]["band_rms_0.3_3_with"]
                         / numbers[o]["band_rms_0.3_3_without"])
        numbers[o]["band_rms_reduction_percent"] = red_rms
        rows.append([o, f"{r['without_absorber_peak_hz']:.3f}",
                     fmt(r["without_absorber_peak"]), f"{r['with_absorber_peak_hz']:.3f}",
                     fmt(r["with_absorber_peak"]), f"{r['reduction_percent']:.1f} %",
                     f"{red_rms:.1f} %"])
    table = markdown_table(["output", "peak without (Hz)", "PSD peak without", "peak with (Hz)",
                            "PSD peak with", "peak reduction", "RMS 0.3–3 Hz reduction"], rows)
    return table, numbers


# -- Fig. 5 / 6
def fig05(ctx, out):

    out.figure(plot_fig5(ctx.vehicle, speed_kmh=350.0), "fig05_body_psd.png",
               "Car body bounce and pitch acceleration PSD, 350 km/h")
    table, numbers = peak_rows(("bounce", "pitch"), 350.0, ctx)
    out.table(table, "PSD peak reductions in 0.3–3 Hz (units: (m/s²)²/Hz, pitch (rad/s²)²/Hz)")
    out.numbers["peak_reduction"] = numbers
    paper_rows(ctx, out, "fig05",
                bounce_peak_frequency_hz=numbers["bounce"]["without_absorber_peak_hz"],
                bounce_peak_grid_step_hz=numbers["bounce"]["grid_step_at_peak_hz"])
    out.how("`rail_mbs.studies.linear.plot_fig5(speed_kmh=350)` (as `scripts/fig05_body_psd.py`):"
            " PEM on the default grid (0.005 Hz below 5 Hz), german-high, vehicle with and "
            "without absorber; peaks by `rail_mbs.studies.linear.peak_reduction`.")


def fig06(ctx, out):

    out.figure(plot_fig6(ctx.vehicle, speed_kmh=350.0), "fig06_bogie_psd.png",
               "Vertical acceleration PSD above the leading and trailing bogie, 350 km/h")
    table, numbers = peak_rows(("leading", "trailing"), 350.0, ctx)
    out.table(table, "PSD peak reductions in 0.3–3 Hz ((m/s²)²/Hz)")
    out.numbers["peak_reduction"] = numbers
    out.how("`rail_mbs.studies.linear.plot_fig6(speed_kmh=350)` (as `scripts/fig06_bogie_psd.py`)"
            "; the points are the car-body floor at x = ±l_b.")


# -- Fig. 7
def fig07(ctx, out):

    step = ctx.settings.speed_step_kmh
    speeds = list(ctx.settings.speeds([200.0 + step * i for i in range(int(round(200 / step)) + 1)]))
    study = speed_study(ctx.model, speeds_kmh=speeds, **ctx.sweep_options())
    out.figure(study.plot(), "fig07_sperling_speed.png",
               "Sperling index vs speed, with and without absorber")
    every = max(1, int(round(50 / step))) if ctx.settings.speeds_kmh is None else 1
    out.table(study.table_markdown(every=every), "Sperling index W_z (RMS route)")
    # cross-check: the sweep against ride_vs_speed (what scripts/fig07_sperling_speed.py calls)
    check = ride_vs_speed(ctx.vehicle, ctx.spectrum, DEFAULT_SPEEDS_KMH)
    common = [(j, speeds.index(v)) for j, v in enumerate(DEFAULT_SPEEDS_KMH) if v in speeds]
    diffs = [abs(check.sperling[p][j] - study.with_absorber.sperling[p][i])
             for j, i in common for p in POINTS]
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
    paper_rows(ctx, out, "fig07", sperling_routes_400=routes)


# -- Fig. 8
def fig08(ctx, out):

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
        paper_rows(ctx, out, "fig08", peak_reduction_routes=routes)
