"""Mode shapes of the vehicle: per DOF, normalised, and drawn as the deformed vehicle.

A damped mode's shape is complex; it is normalised by its dominant DOF (the largest
kinetic-energy share ``m_j |φ_j|²``), so that DOF reads 1 and the others give their amplitude
(m per m, rad per m, ... relative to it) and phase. Nearly real shapes (proportional damping)
read as signed numbers: ``shape_real``.
"""

from __future__ import annotations

import numpy as np

from ..plotting import new_figure
from ..vehicle.elements import bodies

__all__ = ["normalised_shape", "shape_to_json", "plot_mode_shapes"]


def normalised_shape(mode) -> tuple[dict, str]:
    """(dof -> complex amplitude relative to the dominant DOF, dominant DOF name)."""
    names = list(mode.energy_shares)
    ref = max(names, key=lambda n: mode.energy_shares[n])
    shape = np.asarray(mode.shape, dtype=complex)
    scaled = shape / shape[names.index(ref)]
    return dict(zip(names, scaled)), ref


def shape_to_json(mode) -> dict:
    """The ``shape`` entries of ``rail-mbs modes --shapes --json`` for one mode."""
    shape, ref = normalised_shape(mode)
    return {"reference_dof": ref,
            "shape_real": {k: float(v.real) for k, v in shape.items()},
            "shape_abs": {k: float(abs(v)) for k, v in shape.items()},
            "shape_phase_deg": {k: float(np.degrees(np.angle(v))) for k, v in shape.items()},
            "energy_shares": {k: float(v) for k, v in mode.energy_shares.items()}}


def plot_mode_shapes(vehicle, modes, title: str = ""):
    """One panel per mode: the vehicle in side view, at rest (grey) and deformed (colour).

    Each body is drawn as a line at its nominal height; a point at body-local x moves
    z − x θ (the real part of the normalised shape), scaled so the largest point motion is
    0.35 m on the drawing. Returns a matplotlib Figure.
    """

    body_list = bodies(vehicle)
    lb, lw = vehicle.car_body.bogie_half_spacing, vehicle.bogie.half_wheelbase
    half_length = {"car_body": lb + lw + 1.5, "bogie_1": lw + 0.4, "bogie_2": lw + 0.4,
                   "absorber": (vehicle.absorber.half_support_span + 0.5)
                   if vehicle.absorber is not None else 0.0}
    colours = {"car_body": "tab:blue", "bogie_1": "tab:orange", "bogie_2": "tab:orange",
               "absorber": "tab:green"}
    n = len(modes)
    ncols = 2
    nrows = (n + 1) // 2
    fig, axes = new_figure(nrows, ncols, width=12.0, height=2.3 * nrows + 0.6)
    axes = np.atleast_1d(axes).ravel()
    for ax, mode in zip(axes, modes):
        shape, _ = normalised_shape(mode)
        lines = []
        for i, body in enumerate(body_list):
            z = shape[list(mode.energy_shares)[2 * i]].real
            theta = shape[list(mode.energy_shares)[2 * i + 1]].real
            x_local = np.linspace(-half_length[body.name], half_length[body.name], 3)
            lines.append((body, x_local, z - x_local * theta))
        peak = max(float(np.max(np.abs(dz))) for _, _, dz in lines) or 1.0
        for body, x_local, dz in lines:
            x = body.x_m + x_local
            ax.plot(x, np.full_like(x, body.height_m), color="0.75", lw=3)
            ax.plot(x, body.height_m + 0.35 * dz / peak, color=colours[body.name], lw=2.5)
        for xw in vehicle.wheel_positions_m:
            ax.plot([xw], [0.0], "o", color="0.3", ms=5)
        ax.set_title(f"{mode.name}: {mode.frequency_hz:.3f} Hz, "
                     f"ζ = {100 * mode.damping_ratio:.1f} %", fontsize=9)
        ax.set_xlim(-(lb + lw + 2.0), lb + lw + 2.0)
        ax.set_ylim(-0.4, 2.6)
        ax.set_yticks([])
        ax.set_xlabel("x along the car, forward (m)", fontsize=8)
    for ax in axes[n:]:
        ax.axis("off")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
