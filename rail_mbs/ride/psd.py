"""Acceleration PSDs of the car-body outputs, whichever engine produced them.

:class:`PSDResult` is what the PEM (linear model) and the Welch estimate of an Exudyn run both
return, so CSV files, plots and ride indices are written once for both.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io import write_csv, write_json, write_text
from ..tables import markdown_table
from ..plotting import new_figure
from ..vehicle.outputs import BANDS_HZ, OUTPUT_TITLES, OUTPUTS, band_label, output_unit
from .spectral import band_rms_from_psd

__all__ = ["PSDResult", "HarmonicLine", "CSV_HEADER", "LINES_CSV_HEADER", "PSD_FILE",
           "PSD_SIDECAR", "read_psd_csv",
           "band_rms", "energy_band_limits"]

CSV_HEADER = ("frequency_hz",) + OUTPUTS
#: Files of a saved PSD (:meth:`PSDResult.save`): the spectra, and what they are beside them.
PSD_FILE = "psd.csv"
PSD_SIDECAR = "psd.json"
#: Columns of the harmonic lines' file beside a PSD: then one amplitude column per output.
LINES_CSV_HEADER = ("source", "frequency_hz")


@dataclass(frozen=True)
class HarmonicLine:
    """A deterministic sinusoid in the outputs (an equipment unit's own force): its ``source``
    (the unit), ``frequency_hz`` and ``amplitude`` per output (m/s², pitch rad/s²). Its
    variance ``A²/2`` is beside the continuous PSD, not in it."""

    source: str
    frequency_hz: float
    amplitude: dict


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
    lines: tuple = ()      # HarmonicLine beside the continuous PSD

    def line_pairs(self, name: str) -> tuple:
        """(frequency in Hz, amplitude) of each harmonic line in output ``name``."""
        return tuple((line.frequency_hz, line.amplitude[name]) for line in self.lines)

    def lines_to_csv(self, path) -> None:
        """Write ``source,frequency_hz,<output amplitudes>`` (m/s², pitch rad/s²), atomic."""
        names = self.outputs
        rows = [",".join(LINES_CSV_HEADER + names)]
        for line in self.lines:
            rows.append(",".join([line.source, f"{line.frequency_hz:.10g}"] + [
                f"{line.amplitude[o]:.10g}" for o in names]))
        write_text(path, "\n".join(rows) + "\n")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.psd[name]

    # ---------------------------------------------------------------- the result protocol
    def to_dict(self) -> dict:
        """Every field, JSON-ready (arrays as lists)."""
        return {"f_hz": np.asarray(self.f_hz, dtype=float).tolist(),
                "psd": {o: np.asarray(self.psd[o], dtype=float).tolist() for o in self.outputs},
                **self._description()}

    def _description(self) -> dict:
        return {"speed_kmh": self.speed_kmh, "spectrum": self.spectrum, "label": self.label,
                "meta": dict(self.meta), "outputs": list(self.outputs),
                "lines": [asdict(line) for line in self.lines]}

    def summary(self) -> dict:
        """The short document: what the PSD is, its grid and the band RMS of each output in
        each band (m/s², pitch rad/s²; harmonic lines included)."""
        f = np.asarray(self.f_hz, dtype=float)
        return {"label": self.label, "speed_kmh": self.speed_kmh, "spectrum": self.spectrum,
                "meta": dict(self.meta), "f_range_hz": [float(f[0]), float(f[-1])],
                "frequencies": int(f.size),
                "band_rms": {o: {band_label(lo, hi): self.band_rms(o, lo, hi)
                                 for lo, hi in BANDS_HZ} for o in self.outputs},
                "lines": [asdict(line) for line in self.lines]}

    def table_markdown(self) -> str:
        """Band RMS of each output per band, as a Markdown table."""
        return markdown_table(
            ["output"] + [f"RMS {band_label(lo, hi)}" for lo, hi in BANDS_HZ],
            [[OUTPUT_TITLES.get(o, o)] + [f"{self.band_rms(o, lo, hi):.4g} {output_unit(o)}"
                                          for lo, hi in BANDS_HZ] for o in self.outputs])

    def save(self, directory) -> Path:
        """Write ``psd.csv`` (every digit), ``psd.json`` (speed, spectrum, label, meta, the
        harmonic lines) and, with lines, ``psd_lines.csv`` into ``directory`` (created);
        :meth:`load` reads them back field for field."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        names = self.outputs
        write_csv(directory / PSD_FILE, ("frequency_hz",) + names,
                  [self.f_hz] + [self.psd[o] for o in names], fmt="%.17g")
        if self.lines:
            self.lines_to_csv(directory / "psd_lines.csv")
        write_json(directory / PSD_SIDECAR, self._description())
        return directory

    @classmethod
    def load(cls, directory) -> "PSDResult":
        """The PSD of a folder written by :meth:`save` (or ``rail-mbs psd``): ``psd.csv``, and
        what it is from ``psd.json`` when the folder has one."""
        directory = Path(directory)
        path = directory / PSD_FILE
        if not path.is_file():
            raise InputError(f"{path}: missing (not a folder with a saved PSD)")
        result = read_psd_csv(path)
        sidecar = directory / PSD_SIDECAR
        if sidecar.is_file():
            try:
                doc = json.loads(sidecar.read_text())
                result.speed_kmh = doc["speed_kmh"]
                result.spectrum, result.label = doc["spectrum"], doc["label"]
                result.meta = dict(doc["meta"])
                result.lines = tuple(HarmonicLine(**line) for line in doc["lines"])
            except (ValueError, KeyError, TypeError) as exc:
                raise InputError(f"{sidecar}: not a PSD description ({exc})") from None
        return result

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
        """RMS of output ``name`` in [f_lo, f_hi] Hz (m/s^2, pitch rad/s^2), harmonic lines in
        the band included."""
        return band_rms_from_psd(self.f_hz, self.psd[name], f_lo, f_hi, self.line_pairs(name))

    def peak(self, name: str, f_lo: float = 0.0, f_hi: float = np.inf) -> tuple[float, float]:
        """(frequency, PSD value) of the largest PSD value in [f_lo, f_hi]."""
        mask = (self.f_hz >= f_lo) & (self.f_hz <= f_hi)
        i = int(np.argmax(np.where(mask, self.psd[name], -np.inf)))
        return float(self.f_hz[i]), float(self.psd[name][i])

    def plot(self, outputs=("bounce", "pitch"), axes=None, label=None, **line_kw):
        """Log-log PSD lines, one panel per output, in a grid of up to three columns.

        Parameters
        ----------
        outputs : sequence of str
            Outputs drawn (:data:`rail_mbs.linear.model.OUTPUTS`).
        axes : sequence of Axes, optional
            Draw into these (e.g. the axes of an earlier call, to overlay several results).
        label : str, optional
            Legend entry (default :attr:`label`).
        **line_kw
            Passed to ``Axes.loglog`` (colour, line style, ...).

        The y-range of each panel follows the band that carries the energy
        (:func:`energy_band_limits`), over every line drawn in it so far, so the wheelbase
        notches do not pull the axis down to 1e-14.

        Returns
        -------
        Figure
        """

        if axes is None:
            ncols = min(len(outputs), 3)
            nrows = -(-len(outputs) // ncols)
            fig, axes = new_figure(nrows, ncols, width=4.8 * ncols, height=3.7 * nrows)
            axes = np.atleast_1d(axes).ravel()
            for ax in axes[len(outputs):]:
                ax.axis("off")
        axes = list(np.atleast_1d(axes).ravel())
        fig = axes[0].figure
        label = self.label if label is None else label
        for ax, name in zip(axes, outputs):
            values = np.where(self.psd[name] > 0, self.psd[name], np.nan)  # outside the band
            drawn = ax.loglog(self.f_hz, values, label=label or None, **line_kw)
            for line in self.lines:   # a line beside the PSD: a marker of its variance A²/2
                ax.plot([line.frequency_hz], [0.5 * line.amplitude[name] ** 2], marker="v",
                        ls="none", color=drawn[0].get_color(), ms=6,
                        label=f"{line.source} {line.frequency_hz:g} Hz line (A²/2)")
            ax.set_xlabel("frequency (Hz)")
            ax.set_ylabel(f"PSD (({output_unit(name)})$^2$/Hz)")
            ax.set_title(OUTPUT_TITLES.get(name, name))
            curves = [(np.asarray(line.get_xdata(), dtype=float),
                       np.asarray(line.get_ydata(), dtype=float)) for line in ax.get_lines()]
            limits = [energy_band_limits(f, np.nan_to_num(p)) for f, p in curves]
            limits = [lim for lim in limits if lim is not None]
            if limits:
                ax.set_ylim(min(lo for lo, _ in limits), max(hi for _, hi in limits))
            if label:
                ax.legend(fontsize=8)
        return fig




def energy_band_limits(f_hz, psd, share: float = 0.99, decades: float = 5.0):
    """Log-axis y-limits for a PSD from the band that carries ``share`` of its variance.

    The band runs from the frequency below which (1 − share)/2 of the variance lies to the one
    above which as much lies; the top is 3× the band's largest value and the bottom
    ``decades`` decades below that largest value (deep notches show as dips, not as an axis
    down to 1e-14). None for a PSD without energy.
    """
    f = np.asarray(f_hz, dtype=float)
    p = np.where(np.isfinite(psd) & (np.asarray(psd) > 0), psd, 0.0)
    if f.size < 2 or not np.any(p > 0):
        return None
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(f))])
    total = cumulative[-1]
    if not total > 0:
        return None
    tail = 0.5 * (1.0 - share) * total
    lo = int(np.searchsorted(cumulative, tail))
    hi = int(np.searchsorted(cumulative, total - tail))
    band = p[max(lo - 1, 0):min(hi + 1, p.size)]
    band = band[band > 0]
    top = float(band.max())
    return top * 10.0 ** -decades, top * 3.0


def band_rms(f_hz, psd, f_lo: float, f_hi: float) -> float:
    """RMS in [f_lo, f_hi] Hz of a one-sided PSD
    (:func:`rail_mbs.ride.spectral.band_rms_from_psd`)."""

    return band_rms_from_psd(f_hz, psd, f_lo, f_hi)


def read_psd_csv(path) -> PSDResult:
    """Read a file written by :meth:`PSDResult.to_csv` (Hz, one-sided PSDs)."""
    with open(path) as handle:
        header = handle.readline().strip().split(",")[1:]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return PSDResult(data[:, 0], {o: data[:, i + 1] for i, o in enumerate(header)})
