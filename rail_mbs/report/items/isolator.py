"""The report items of the HSLDS isolator: disc-spring curves (Fig. 9), the isolator's stiffness
(Fig. 12) and static deflection (Fig. 13).
"""

from __future__ import annotations

import math

from ...isolator.design import design_hslds_mounts, design_isolator
from ...isolator.disc_spring import QUASI_ZERO_ALPHA
from ...isolator.plots import DEFAULT_ALPHAS, plot_fig12, plot_fig13, plot_fig9
from ...tables import markdown_table

__all__ = ["fig09", "fig12", "fig13"]


# -- Fig. 9, 12, 13
def fig09(ctx, out):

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


def fig12(ctx, out):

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


def fig13(ctx, out):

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
