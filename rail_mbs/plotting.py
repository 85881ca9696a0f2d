"""Headless plotting helpers.

matplotlib is imported (with the Agg backend selected) only when a figure is made, so the
commands and library calls that draw nothing never pay for its import.
"""

from __future__ import annotations

__all__ = ["pyplot", "new_figure"]


def pyplot():
    """``matplotlib.pyplot`` with the headless Agg backend selected."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def new_figure(nrows: int = 1, ncols: int = 1, width: float = 7.0, height: float = 4.0, **kw):
    """A figure and axes with the project's defaults (grid on)."""
    fig, axes = pyplot().subplots(nrows, ncols, figsize=(width, height), squeeze=False, **kw)
    for ax in axes.flat:
        ax.grid(True, which="both", alpha=0.3)
    if nrows * ncols == 1:
        return fig, axes[0, 0]
    return fig, axes
