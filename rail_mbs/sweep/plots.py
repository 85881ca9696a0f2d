"""The figure of a 1-D or 2-D sweep (``sweep.png``) and the axis labels with units."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

from ..errors import InputError
from ..plotting import new_figure
from .definition import canonical, format_value

__all__ = [
    "plot_sweep",
    "axis_label",
    "check_x_key",
]

# ------------------------------------------------------------------------------ plot
def _is_numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


#: Units of sweep keys and metrics, by name or suffix (shown on the axes).
_KEY_UNITS = {"speed_kmh": "km/h", "duration": "s", "dt": "s", "scale": "-", "seed": "-",
              "mass_ratio": "-", "inertia_ratio": "-", "window_s": "s", "fade_in": "m"}
_METRIC_UNITS = {"sperling": "-", "sperling_cubic": "-", "sperling_gbt5599": "-", "nmv_z": "-",
                 "wb_rms": "m/s$^2$", "rms_acceleration": "m/s$^2$"}
_SUFFIX_UNITS = (("_n_per_m", "N/m"), ("_n_s_per_m", "N s/m"), ("_kmh", "km/h"), ("_hz", "Hz"),
                 ("_kg", "kg"), ("_m", "m"), ("_s", "s"), ("_n", "N"))


def axis_label(name: str) -> str:
    """A sweep key or metric with its unit, e.g. ``speed_kmh (km/h)``,
    ``band_rms.pitch_0.3_3 (rad/s^2)``."""
    head, _, tail = name.partition(".")
    unit = _KEY_UNITS.get(name) or _METRIC_UNITS.get(head if tail else "")
    if unit is None and head == "band_rms":
        unit = "rad/s$^2$" if tail.startswith("pitch") else "m/s$^2$"
    if unit is None and name.startswith("isolator.") and name.endswith("_used"):
        unit = "-"
    if unit is None:
        for suffix, text in _SUFFIX_UNITS:
            if name.endswith(suffix):
                unit = text
                break
    return f"{name} ({unit})" if unit else name


def check_x_key(sweep, x_key: str) -> None:
    """``x_key`` must be a numeric key the sweep varies (the x axis of :func:`plot_sweep`)."""
    dims = sweep.shape()
    if not any(name == x_key and _is_numeric(values) for name, values in dims):
        numeric = [name for name, values in dims if _is_numeric(values)]
        raise InputError(f"--x {x_key}: not a numeric key varied by this sweep (numeric varied "
                         f"keys: {', '.join(numeric) or 'none'})")


def plot_sweep(result: SweepResult, x_key: str | None = None):
    """The sweep's figure, one panel per metric with its unit.

    1-D sweep: the metric against the varied key. 2-D sweep with a numeric dimension and a short
    other one (<= 6 values, e.g. with/without absorber, a few seeds): the metric against the
    numeric dimension — ``x_key`` if given, else the first numeric grid key — with a line per
    value of the other, each its own marker and dash so coinciding lines stay visible, and the
    legend beside the panels (it covers no curve). Any other 2-D sweep: a heat map per metric
    (minimum starred). ``None`` for other shapes. Failed cases are gaps.

    Raises
    ------
    InputError
        ``x_key`` is not a varied numeric dimension of the sweep.
    """
    import numpy as np


    dims = result.sweep.shape()
    metrics = list(result.sweep.metrics)
    names = [name for name, _ in dims]
    if x_key is not None:
        check_x_key(result.sweep, x_key)
    if len(dims) not in (1, 2):
        return None
    index = _dimension_index(result, dims)
    n = len(metrics)
    values_by_metric = {m: result.values(m) for m in metrics}
    lines = None
    if len(dims) == 1:
        lines = (0, None)
    elif x_key is not None:
        x_dim = names.index(x_key)
        lines = (x_dim, 1 - x_dim)
    else:
        for x_dim, c_dim in ((0, 1), (1, 0)):   # the first numeric key in the file's order
            if _is_numeric(dims[x_dim][1]) and len(dims[c_dim][1]) <= 6:
                lines = (x_dim, c_dim)
                break
    if lines is not None:
        x_dim, c_dim = lines
        name, values = dims[x_dim]
        numeric = _is_numeric(values)
        ncols = 1 if n < 3 else 2
        nrows = math.ceil(n / ncols)
        fig, axes = new_figure(nrows, ncols, width=6.0 * ncols + (2.2 if c_dim is not None
                                                                  else 0.0),
                               height=2.9 * nrows + 0.6)
        axes = np.atleast_1d(np.asarray(axes, dtype=object)).reshape(-1)
        groups = [None] if c_dim is None else list(range(len(dims[c_dim][1])))
        styles = [("o", "-"), ("s", "--"), ("^", ":"), ("D", "-."), ("v", (0, (5, 1))),
                  ("x", (0, (1, 1)))]
        for ax, metric in zip(axes, metrics):
            for g in groups:
                y = np.full(len(values), np.nan)
                for case_i, pos in index.items():
                    if g is None or pos[c_dim] == g:
                        y[pos[x_dim]] = values_by_metric[metric][case_i]
                x = values if numeric else np.arange(len(values))
                label = None if g is None else (
                    f"{format_value(dims[c_dim][1][g])}" if dims[c_dim][0] == "case"
                    else f"{dims[c_dim][0]} = {format_value(dims[c_dim][1][g])}")
                marker, dash = styles[(g or 0) % len(styles)]
                ax.plot(x, y, marker=marker, ls=dash, ms=5 if g is None else 7 - g % 3,
                        mfc="none" if g else None, label=label)
            ax.set_ylabel(axis_label(metric), fontsize=8)
            ax.set_title(metric, fontsize=9)
            ax.set_xlabel(axis_label(name))
            if not numeric:
                ax.set_xticks(np.arange(len(values)), [format_value(v) for v in values],
                              rotation=30, ha="right", fontsize=7)
        if c_dim is not None:   # one legend, outside the panels
            handles, labels = axes[0].get_legend_handles_labels()
            fig.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.0, 0.95),
                       fontsize=8, title=dims[c_dim][0], title_fontsize=8)
    else:
        (name0, values0), (name1, values1) = dims
        ncols = min(n, 2)
        nrows = math.ceil(n / ncols)
        fig, axes = new_figure(nrows, ncols, width=5.8 * ncols, height=4.4 * nrows)
        axes = np.atleast_1d(np.asarray(axes, dtype=object)).reshape(-1)
        for ax, metric in zip(axes, metrics):
            z = np.full((len(values0), len(values1)), np.nan)
            for case_i, (i, j) in index.items():
                z[i, j] = values_by_metric[metric][case_i]
            ax.grid(False)
            image = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(np.arange(len(values1)), [format_value(v) for v in values1],
                          rotation=30, ha="right", fontsize=7)
            ax.set_yticks(np.arange(len(values0)), [format_value(v) for v in values0],
                          fontsize=7)
            ax.set_xlabel(axis_label(name1))
            ax.set_ylabel(axis_label(name0))
            ax.set_title(metric, fontsize=9)
            fig.colorbar(image, ax=ax, label=axis_label(metric))
            if np.isfinite(z).any():
                i, j = np.unravel_index(np.nanargmin(z), z.shape)
                ax.plot(j, i, "w*", ms=10)
    for ax in axes[n:]:
        ax.set_visible(False)
    model = result.sweep.model
    fig.suptitle(f"{Path(result.sweep.origin).name}: engine {result.sweep.engine}, "
                 f"{Path(model).name if '/' in model else model}", fontsize=9)
    with warnings.catch_warnings(record=True) as said:   # a few cases: panels too small for
        warnings.simplefilter("always")                   # tight layout, so lay out another way
        fig.tight_layout()
    for w in said:
        if "Tight layout not applied" in str(w.message):
            fig.set_layout_engine("constrained")
        else:   # any other warning is passed on
            warnings.warn(w.message, w.category, stacklevel=2)
    return fig


def _dimension_index(result: SweepResult, dims) -> dict:
    """case index -> tuple of positions along the varied dimensions."""
    sweep = result.sweep
    n_grid = max(len(result.cases) // max(len(sweep.cases), 1), 1)
    positions = {}
    for case in result.cases:
        pos = []
        for name, values in dims:
            if name == "case":
                pos.append(case.index // n_grid)  # explicit cases are the outer loop
            else:
                pos.append([canonical(v) for v in values].index(canonical(case.params[name])))
        positions[case.index] = tuple(pos)
    return positions
