"""Acceleration PSDs of the car-body outputs, whichever engine produced them.

:class:`PSDResult` is what the PEM (linear model) and the Welch estimate of an Exudyn run both
return, so CSV files, plots and ride indices are written once for both.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..io import write_csv
from ..linear.model import OUTPUTS, output_unit

__all__ = ["PSDResult", "CSV_HEADER", "read_psd_csv", "band_rms"]

CSV_HEADER = ("frequency_hz",) + OUTPUTS


@dataclass
class PSDResult:
    """One-sided PSDs on a frequency grid.

    ``psd[name]`` for name in :data:`rail_mbs.linear.model.OUTPUTS` (then any extra floor points,
    ``floor_x+3.5`` ...): (m/s^2)^2/Hz, pitch (rad/s^2)^2/Hz.
    """

    f_hz: np.ndarray
    psd: dict
    speed_kmh: float | None = None
    spectrum: str = ""
    label: str = ""
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.psd[name]

    def to_csv(self, path) -> None:
        """Write ``frequency_hz,bounce,pitch,centre,leading,trailing`` (then any extra floor
        points' columns), atomic."""
        names = self.outputs
        write_csv(path, ("frequency_hz",) + names, [self.f_hz] + [self.psd[o] for o in names])

    @property
    def outputs(self) -> tuple:
        """Output names: :data:`rail_mbs.linear.OUTPUTS` first, then the others in order."""
        return tuple(o for o in OUTPUTS if o in self.psd) + tuple(
            o for o in self.psd if o not in OUTPUTS)

    def band_rms(self, name: str, f_lo: float, f_hi: float) -> float:
        """RMS of output ``name`` in [f_lo, f_hi] Hz (m/s^2, pitch rad/s^2)."""
        return band_rms(self.f_hz, self.psd[name], f_lo, f_hi)

    def peak(self, name: str, f_lo: float = 0.0, f_hi: float = np.inf) -> tuple[float, float]:
        """(frequency, PSD value) of the largest PSD value in [f_lo, f_hi]."""
        mask = (self.f_hz >= f_lo) & (self.f_hz <= f_hi)
        i = int(np.argmax(np.where(mask, self.psd[name], -np.inf)))
        return float(self.f_hz[i]), float(self.psd[name][i])

    def plot(self, outputs=("bounce", "pitch"), axes=None, **line_kw):
        """Log-log PSD lines, one axis per output; returns the figure."""
        from ..plotting import new_figure

        if axes is None:
            fig, axes = new_figure(1, len(outputs), width=5.0 * len(outputs), height=3.8)
            axes = np.atleast_1d(axes).ravel()
        fig = axes[0].figure
        for ax, name in zip(axes, outputs):
            values = np.where(self.psd[name] > 0, self.psd[name], np.nan)  # outside the band
            ax.loglog(self.f_hz, values, label=self.label or None, **line_kw)
            ax.set_xlabel("frequency (Hz)")
            unit = output_unit(name)
            ax.set_ylabel(f"{name} PSD (({unit})$^2$/Hz)")
            ax.set_title(name)
            if self.label:
                ax.legend(fontsize=8)
        return fig


def band_rms(f_hz, psd, f_lo: float, f_hi: float) -> float:
    """RMS in [f_lo, f_hi] Hz of a one-sided PSD: :func:`rail_mbs.ride.indices.band_rms_from_psd`."""
    from .indices import band_rms_from_psd

    return band_rms_from_psd(f_hz, psd, f_lo, f_hi)


def read_psd_csv(path) -> PSDResult:
    """Read a file written by :meth:`PSDResult.to_csv` (Hz, one-sided PSDs)."""
    with open(path) as handle:
        header = handle.readline().strip().split(",")[1:]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return PSDResult(data[:, 0], {o: data[:, i + 1] for i, o in enumerate(header)})
