"""The paper's isolator figures: Fig. 9 (disc spring curves), Fig. 12 (isolator stiffness about
equilibrium), Fig. 13 (static deflection, HSLDS vs linear, over the suspension frequency).

Each function returns a matplotlib Figure (Agg backend); saving is the caller's job
(:func:`rail_mbs.io.save_figure`).
"""

from __future__ import annotations

import math

import numpy as np

from .disc_spring import QUASI_ZERO_ALPHA, DiscSpring
from ..errors import IsolatorDesignError
from .design import design_hslds_mounts, design_isolator
from ..plotting import new_figure
from ..vehicle.definition import GRAVITY

__all__ = ["plot_fig9", "plot_fig12", "plot_fig13", "plot_mount_curve", "DEFAULT_ALPHAS",
           "ABSORBER_MASS_KG", "ABSORBER_MOUNTS"]

#: h₀/t values of Fig. 9.
DEFAULT_ALPHAS = (0.5, 1.0, QUASI_ZERO_ALPHA, 2.0, 2.5)
#: The paper's absorber: 6 t on 4 mounts (2 per support) — the Fig. 13 frequency sweep.
ABSORBER_MASS_KG = 6000.0
ABSORBER_MOUNTS = 4


def _alpha_label(alpha: float) -> str:
    return r"$\sqrt{2}$" if math.isclose(alpha, QUASI_ZERO_ALPHA) else f"{alpha:g}"


def plot_fig9(alphas=DEFAULT_ALPHAS, points: int = 401):
    """Fig. 9: normalised disc-spring force and tangent stiffness vs deflection for several α.

    Parameters
    ----------
    alphas : sequence of float, optional
        h₀/t values.
    points : int, optional
        Samples of x/h₀ over 0…2.

    Returns
    -------
    matplotlib.figure.Figure
        Left: F_d/F_d(h₀) vs x/h₀; right: k_d t/κ vs x/h₀ (both dimensionless, the same for
        every D, d, t and material).
    """
    fig, axes = new_figure(1, 2, width=11.0, height=4.2)
    ax_force, ax_stiff = axes.flat
    ratio = np.linspace(0.0, 2.0, points)          # x/h₀
    for alpha in alphas:
        # any D, d, t give the same normalised curves; 100/50 mm x 1 mm is a reference disc
        disc = DiscSpring(0.1, 0.05, 1e-3, alpha * 1e-3)
        x = ratio * disc.free_height_m
        force = disc.force(x) / disc.flat_force
        stiffness = disc.stiffness(x) * disc.thickness_m / disc.kappa
        label = rf"$h_0/t$ = {_alpha_label(alpha)}"
        ax_force.plot(ratio, force, label=label)
        ax_stiff.plot(ratio, stiffness, label=label)
    for ax in (ax_force, ax_stiff):
        ax.axvline(1.0, color="0.4", lw=0.8, ls=":")
        ax.axhline(0.0, color="0.2", lw=0.8)
        ax.set_xlabel(r"deflection $x/h_0$ (flat at 1)")
        ax.set_xlim(0.0, 2.0)
    ax_force.set_ylabel(r"force $F_d / F_d(h_0)$")
    ax_force.set_title("Disc spring force (Almen–László)")
    ax_stiff.set_ylabel(r"tangent stiffness $k_d\,t/\kappa$")
    ax_stiff.set_title(r"Tangent stiffness: negative near flat for $h_0/t > \sqrt{2}$")
    ax_force.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig


def plot_fig12(design=None, span_factor: float = 2.5, points: int = 601):
    """Fig. 12: isolator force and tangent stiffness vs displacement about equilibrium.

    Parameters
    ----------
    design : IsolatorDesign, optional
        Default: the mount of the default vehicle's absorber, as the Exudyn model uses it
        (:func:`rail_mbs.isolator.design.design_hslds_mounts`: 6000 kg on 4 mounts, 23.5 kN/m
        per mount, the vehicle file's working range).
    span_factor : float, optional
        Plot ±``span_factor`` × the requested working range (clipped to the loaded branch).
    points : int, optional
        Samples.

    Returns
    -------
    matplotlib.figure.Figure
        Left: force of mount, rubber and disc stack (kN) with the static load; right: tangent
        stiffness (kN/m) with k_a,opt, its ±tolerance band and the working range shaded.
        Abscissa: v = u − u_eq (mm), positive in compression.
    """
    if design is None:
        from ..vehicle.definition import Vehicle

        design = design_hslds_mounts(Vehicle.load())
    iso = design.isolator
    u_eq = design.static_deflection_m
    span = span_factor * design.requested_working_range_m
    u = np.linspace(max(0.0, u_eq - span), min(iso.travel_m, u_eq + span), points)
    v_mm = (u - u_eq) * 1e3
    k_opt = design.target_stiffness_n_per_m
    lo, hi = design.working_interval_m
    fig, axes = new_figure(1, 2, width=11.0, height=4.2)
    ax_f, ax_k = axes.flat

    ax_f.plot(v_mm, iso.force(u) / 1e3, label="isolator")
    ax_f.plot(v_mm, iso.stack_force(u) / 1e3, ls="--", label="disc stack")
    ax_f.plot(v_mm, iso.rubber_force(u) / 1e3, ls="-.", label="rubber")
    ax_f.axhline(design.static_load_n / 1e3, color="0.3", lw=0.8, ls=":",
                 label=f"static load {design.static_load_n / 1e3:.4g} kN")
    if u[0] == 0.0:  # the plotted span reaches the installed state: mark the preload stop
        for ax in (ax_f, ax_k):
            ax.axvline(-u_eq * 1e3, color="0.2", lw=1.0, ls="-.")
        ax_f.annotate("installed state u = 0\n(preload stop)",
                      xy=(-u_eq * 1e3 + 1.0, 0.5 * design.static_load_n / 1e3), fontsize=7)
    ax_f.set_xlabel(r"displacement from equilibrium $u - u_{eq}$ (mm, + = compression)")
    ax_f.set_ylabel("force (kN)")
    ax_f.set_title("Isolator force")
    ax_f.legend(fontsize=8)

    ax_k.plot(v_mm, iso.tangent_stiffness(u) / 1e3, label=r"isolator $k_a$")
    ax_k.axhline(k_opt / 1e3, color="C3", lw=1.2,
                 label=rf"$k_{{a,opt}}$ = {k_opt / 1e3:.4g} kN/m")
    for factor in (1.0 - design.tolerance, 1.0 + design.tolerance):
        ax_k.axhline(factor * k_opt / 1e3, color="C3", lw=0.8, ls="--")
    ax_k.axvspan((lo - u_eq) * 1e3, (hi - u_eq) * 1e3, color="C2", alpha=0.15,
                 label=f"working range ±{design.working_range_m * 1e3:.3g} mm "
                       f"(±{design.tolerance:.0%})")
    ax_k.set_ylim(0.0, max(2.0 * k_opt, 1.1 * float(np.max(iso.tangent_stiffness(u)))) / 1e3)
    ax_k.set_xlabel(r"displacement from equilibrium $u - u_{eq}$ (mm, + = compression)")
    ax_k.set_ylabel("tangent stiffness (kN/m)")
    disc, stack = design.disc, design.stack
    ax_k.set_title(f"{stack.series}×{stack.parallel} discs {disc.outer_diameter_m * 1e3:.4g}/"
                   f"{disc.inner_diameter_m * 1e3:.4g}×{disc.thickness_m * 1e3:.4g} mm, "
                   f"h0/t = {disc.alpha:.3g}, k_z = {iso.rubber_stiffness_n_per_m / 1e3:.4g} kN/m",
                   fontsize=9)
    ax_k.legend(fontsize=8, loc="upper center")
    fig.suptitle(f"HSLDS isolator, {design.mass_kg:.4g} kg on {design.mounts} mounts: static "
                 f"deflection {design.static_deflection_m * 1e3:.3g} mm vs "
                 f"{design.linear_static_deflection_m * 1e3:.4g} mm linear", fontsize=10)
    fig.tight_layout()
    return fig


def plot_fig13(mass_kg: float = ABSORBER_MASS_KG, mounts: int = ABSORBER_MOUNTS,
               frequencies_hz=None, working_range_m: float = 0.015):
    """Fig. 13: static deflection of the HSLDS and of the linear isolator vs frequency.

    Parameters
    ----------
    mass_kg, mounts : float, int, optional
        The absorber (default 6000 kg on 4 mounts).
    frequencies_hz : array_like, optional
        Suspension frequencies (Hz); default 0.4–2 Hz in 0.05 Hz steps.
    working_range_m : float, optional
        Working range every design must reach (m).

    Returns
    -------
    matplotlib.figure.Figure
        Top: static deflection (mm, log scale) of the designed HSLDS mount and of a linear mount
        of the same stiffness, g/(2π f)²; bottom: number of discs in each design. Frequencies
        where no design exists are marked.
    """
    if frequencies_hz is None:
        frequencies_hz = np.arange(0.4, 2.0 + 1e-9, 0.05)
    freqs = np.asarray(frequencies_hz, dtype=float)
    hslds = np.full(freqs.shape, np.nan)
    discs = np.full(freqs.shape, np.nan)
    for i, f in enumerate(freqs):
        try:
            design = design_isolator(mass_kg, mounts, frequency_hz=float(f),
                                     working_range_m=working_range_m)
        except IsolatorDesignError:
            continue
        hslds[i] = design.static_deflection_m
        discs[i] = design.stack.number_of_discs
    fine = np.linspace(freqs.min(), freqs.max(), 200)
    linear = GRAVITY / (2.0 * math.pi * fine) ** 2

    fig, axes = new_figure(2, 1, width=7.0, height=6.5, sharex=True,
                           gridspec_kw={"height_ratios": [3, 1.3]})
    ax_d, ax_n = axes.flat
    ax_d.semilogy(fine, linear * 1e3, label=r"linear isolator $g/(2\pi f)^2$")
    ax_d.semilogy(freqs, hslds * 1e3, "o-", ms=3.5, label="HSLDS isolator (designed)")
    ax_d.axhline(working_range_m * 1e3, color="0.4", lw=0.8, ls=":",
                 label=f"working range {working_range_m * 1e3:.3g} mm (lower bound of the "
                       "HSLDS sag)")
    missing = np.isnan(hslds)
    if missing.any():
        ax_d.plot(freqs[missing], np.full(missing.sum(), working_range_m * 1e3), "x",
                  color="C3", label="no design found")
    ax_d.set_ylim(bottom=0.3 * working_range_m * 1e3)
    ax_d.set_ylabel("static deflection (mm)")
    ax_d.set_title(f"Static deflection under {mass_kg / 1000:.3g} t on {mounts} mounts")
    ax_d.legend(fontsize=8)
    ax_n.plot(freqs, discs, "s-", ms=3, color="C1")
    ax_n.set_ylabel("discs per mount")
    ax_n.set_xlabel("suspension frequency f (Hz)")
    ax_n.set_ylim(bottom=0)
    fig.tight_layout()
    return fig


def plot_mount_curve(curve):
    """One mount's force and tangent stiffness over its whole travel, stops marked.

    Parameters
    ----------
    curve : rail_mbs.isolator.MountCurve

    Returns
    -------
    matplotlib.figure.Figure
        Left: force (kN) vs compression (mm); right: tangent stiffness (kN/m, log scale).
    """
    fig, axes = new_figure(1, 2, width=12.0, height=4.4)
    ax_force, ax_stiff = axes.flat
    u_mm = 1e3 * curve.deflection_m
    ax_force.plot(u_mm, curve.force_n / 1e3, label="mount force (rubber + stack + stops)")
    ax_force.plot(u_mm, (curve.force_n - curve.stop_force_n) / 1e3, "--", lw=0.9,
                  label="rubber + stack alone")
    ax_force.axhline(curve.static_load_n / 1e3, color="0.5", lw=0.8, ls=":",
                     label=f"static load {curve.static_load_n / 1e3:.4g} kN")
    ax_stiff.semilogy(u_mm, curve.tangent_stiffness_n_per_m / 1e3, label="tangent stiffness")
    for ax in (ax_force, ax_stiff):
        ax.axvline(1e3 * curve.static_deflection_m, color="k", lw=0.8,
                   label=f"equilibrium u_eq = {1e3 * curve.static_deflection_m:.4g} mm")
        if curve.stops is not None:
            ax.axvline(1e3 * curve.stops.rebound_deflection_m, color="tab:red", ls="--", lw=0.8,
                       label="rebound stop")
            ax.axvline(1e3 * curve.stops.bump_deflection_m, color="tab:purple", ls="--", lw=0.8,
                       label="bump stop")
        ax.set_xlabel("compression from the installed state u (mm)")
    ax_force.set_ylabel("force (kN)")
    span = np.percentile(curve.force_n - curve.stop_force_n, [0, 100]) / 1e3
    ax_force.set_ylim(min(span[0], 0.0) - 0.5 * (span[1] - span[0]),
                      span[1] + 0.5 * (span[1] - span[0]))
    ax_force.set_title("HSLDS mount over its whole travel")
    ax_stiff.set_ylabel("tangent stiffness (kN/m)")
    ax_stiff.set_title("stops stiffen the mount at both ends")
    ax_force.legend(fontsize=7)
    ax_stiff.legend(fontsize=7)
    fig.tight_layout()
    return fig
