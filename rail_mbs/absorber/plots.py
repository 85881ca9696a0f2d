"""Figures of the absorber theory (docs/theory.md §8, Fig. 2). Computing lives in :mod:`rail_mbs.absorber.theory`."""

from __future__ import annotations

import numpy as np

from ..plotting import new_figure
from . import theory as absorber

__all__ = ["plot_fig2"]


def plot_fig2(mass_ratio=0.1, lam_max=2.0, y_max=None):
    """Fig. 2: acceleration amplification of the main mass vs frequency ratio.

    Curves of ``|A/θ_st|`` (not squared) over λ = ω/ω_main for ζ = 0, ζ = ∞ and the
    optimum (β_opt = 1/√(1+μ), minimax ζ), with the fixed points P and Q marked.

    Parameters
    ----------
    mass_ratio : float, optional
        μ (default 0.1, as in the paper).
    lam_max : float, optional
        Upper end of the λ axis.
    y_max : float, optional
        Upper end of the amplification axis (default 2.5 × the optimum peak; the ζ = 0 and
        ζ = ∞ curves are unbounded at their resonances).

    Returns
    -------
    matplotlib.figure.Figure
    """
    tuning = absorber.tune(mass_ratio)
    mu, beta = tuning.mass_ratio, tuning.frequency_ratio
    lam = np.linspace(0.0, lam_max, 4001)
    fig, ax = new_figure(width=7.0, height=4.5)
    curves = [(0.0, "ζ = 0", "C0", "--"), (np.inf, "ζ = ∞", "C1", "-."),
              (tuning.zeta_main, f"ζ_opt = {tuning.zeta_main:.4f}", "C3", "-")]
    for zeta, label, colour, style in curves:
        ax.plot(lam, absorber.amplification(lam, mu, beta, zeta), style, color=colour,
                label=label, lw=1.6)
    lam_p, lam_q, (h_p, h_q) = absorber.fixed_points(mu, beta)
    ax.plot([lam_p, lam_q], [h_p, h_q], "ko", ms=6, zorder=5)
    for name, x, h in (("P", lam_p, h_p), ("Q", lam_q, h_q)):
        ax.annotate(name, (x, h), xytext=(-14 if name == "P" else 6, 6),
                    textcoords="offset points", fontsize=11, fontweight="bold")
    ax.set_xlim(0.0, lam_max)
    ax.set_ylim(0.0, y_max if y_max is not None else 2.5 * tuning.peak_amplification)
    ax.set_xlabel("frequency ratio λ = ω/ω_main (–)")
    ax.set_ylabel("acceleration amplification |A/θ_st| (–)")
    ax.set_title(f"Absorber on the main system: μ = {mu:g}, β_opt = 1/√(1+μ) = {beta:.4f}, "
                 f"peak {tuning.peak_amplification:.3f}", fontsize=10)
    ax.legend(loc="upper right")
    return fig
