"""The paper's isolator figures: Fig. 9 (disc spring curves), Fig. 12 (isolator stiffness about
equilibrium), Fig. 13 (static deflection, HSLDS vs linear, over the suspension frequency).

Each function returns a matplotlib Figure (Agg backend); saving is the caller's job
(:func:`rail_mbs.io.save_figure`).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import IsolatorDesignError
from ..plotting import new_figure
from ..vehicle.definition import GRAVITY, Vehicle
from .design import design_hslds_mounts, design_isolator
from .disc_spring import DiscSpring, QUASI_ZERO_ALPHA

__all__ = ["plot_fig9", "plot_fig12", "plot_fig13", "DEFAULT_ALPHAS",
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
        design = design_hslds_mounts(Vehicle.load())
    return design.plot(span_factor=span_factor, points=points)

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
