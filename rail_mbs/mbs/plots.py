"""Figures of the Exudyn studies (computing lives in :mod:`rail_mbs.mbs.analysis`).

Each function takes a result object and returns a matplotlib Figure (Agg backend, headless);
save it with :func:`rail_mbs.io.save_figure`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..plotting import new_figure
from ..vehicle.outputs import OUTPUT_TITLES, OUTPUT_UNITS, OUTPUTS, POINTS
from .equipment import channel_of_support
from .signals import signal_unit
from .track_forces import LOWPASS_CUTOFF_HZ, lowpass

__all__ = ["plot_pem_comparison", "plot_time_history", "plot_simulation", "plot_runs", "plot_channels",
           "distinct_labels"]

_ISOLATOR_LABELS = {"hslds": "HSLDS isolators", "linear": "linear isolators",
                    "none": "no absorber"}


def _psd_axis(ax, output):
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"PSD (({OUTPUT_UNITS[output]})$^2$/Hz)")
    ax.set_title(OUTPUT_TITLES[output])
    ax.set_xlim(0.2, 40.0)


def plot_pem_comparison(comparison, f_min: float = 0.2, f_max: float = 40.0):
    """Fig. 15: Welch PSD of the Exudyn run over the PEM PSD, car body centre large.

    Parameters
    ----------
    comparison : rail_mbs.mbs.analysis.PemComparison
    f_min, f_max : float
        Frequency axis, Hz.
    """
    fig, axes = new_figure(2, 3, width=15.0, height=8.0)
    panels = ["centre", "bounce", "pitch", "leading", "trailing"]
    welch, pem = comparison.welch, comparison.pem
    for ax, output in zip(axes.flat, panels):
        keep = (welch.f_hz >= f_min) & (welch.f_hz <= f_max)
        ax.loglog(welch.f_hz[keep], welch[output][keep], lw=1.0, color="tab:blue",
                  label="Exudyn multibody, "
                        f"{_ISOLATOR_LABELS.get(comparison.summary.get('isolator'), '')} (Welch)")
        keep = (pem.f_hz >= f_min) & (pem.f_hz <= f_max)
        ax.loglog(pem.f_hz[keep], pem[output][keep], lw=1.4, color="tab:red", ls="--",
                  label="linear model (PEM)")
        for lo, hi in comparison.bands:
            ax.axvspan(lo, hi, color="0.9" if lo < 1 else "0.95", zorder=0)
        ratio = comparison.ratios[output]
        text = "\n".join(f"{band}: {value:.3f}" for band, value in ratio.items())
        ax.text(0.02, 0.03, f"Welch/PEM RMS\n{text}", transform=ax.transAxes, fontsize=8,
                va="bottom", bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
        _psd_axis(ax, output)
        ax.set_xlim(f_min, f_max)
        top = float(np.max(pem[output][keep]))
        ax.set_ylim(top * 1e-7, top * 5.0)
        ax.legend(fontsize=8, loc="upper right")
    ax = axes.flat[5]
    ax.grid(False)
    labels = [o for o in OUTPUTS]
    x = np.arange(len(labels))
    bands = list(next(iter(comparison.ratios.values())).keys())
    for j, band in enumerate(bands):
        values = [comparison.ratios[o][band] for o in labels]
        ax.bar(x + (j - 0.5) * 0.38, values, width=0.36, label=band)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(0.9, 1.1, color="tab:green", alpha=0.15, label="±10 %")
    every = [r for o in labels for r in comparison.ratios[o].values() if np.isfinite(r)]
    ax.set_ylim(min([0.8] + every) - 0.02, max([1.2] + every) + 0.02)
    ax.set_xticks(x, labels)
    ax.set_ylabel("band RMS ratio Welch / PEM")
    ax.set_title("band-RMS ratios")
    ax.legend(fontsize=8)
    s = comparison.summary
    fig.suptitle(f"Exudyn ({_ISOLATOR_LABELS.get(s.get('isolator'), '')}) vs PEM: "
                 f"{s.get('speed_kmh', float('nan')):g} km/h, {s.get('spectrum', '')}, "
                 f"{s.get('simulated_time_s', float('nan')):.0f} s simulated")
    fig.tight_layout()
    return fig


def plot_time_history(result, signals=("car_body_acc_centre", "isolator_front_deflection"),
                      t_max: float | None = None):
    """A few signals of a :class:`rail_mbs.mbs.simulation.SimulationResult` against time."""

    present = [s for s in signals if s in result.signals]
    fig, axes = new_figure(len(present), 1, width=10.0, height=2.4 * max(len(present), 1))
    axes = np.atleast_1d(axes).ravel()
    t = result.time_s
    keep = slice(None) if t_max is None else t <= t_max
    for ax, name in zip(axes, present):
        ax.plot(t[keep], result.signals[name][keep], lw=0.6)
        ax.set_ylabel(f"{name}\n({signal_unit(name)})", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


_POINT_COLOURS = {"centre": "tab:blue", "leading": "tab:orange", "trailing": "tab:green"}
_POINT_SIGNALS = {"centre": "car_body_acc_centre", "leading": "car_body_acc_leading",
                  "trailing": "car_body_acc_trailing"}


def _run_welch(result):
    """Welch PSD of a run as its summary uses it, or None for a record under a second."""
    discard = result.default_discard_s()
    segment = min(20.0, result.simulated_time_s - discard)
    return result.welch(discard, segment) if segment > 1.0 else None


def _psd_limits(ax, curves, f_lo=0.2, f_hi=40.0, decades=6.0):
    """Log y-range from the band that carries the energy: the highest value in f_lo–f_hi down
    ``decades`` decades (the wheelbase notches would otherwise pull the axis to 1e-14)."""
    tops = [float(np.nanmax(np.where((f >= f_lo) & (f <= f_hi) & (p > 0), p, np.nan)))
            for f, p in curves if np.any((f >= f_lo) & (f <= f_hi) & (p > 0))]
    if tops:
        top = max(tops)
        ax.set_ylim(top * 10.0 ** -decades, top * 3.0)
    ax.set_xlim(f_lo, f_hi)


def _no_data(ax, text):
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.4")
    ax.set_xticks([])
    ax.set_yticks([])


def plot_simulation(result, t_max: float | None = None):
    """One run at a glance (``simulation.png``): 3 x 2 panels (4 x 2 with wheelset bodies).

    Left, against time: car-body vertical acceleration at the centre and above the bogies
    (m/s²); the isolator travel about the static equilibrium (mm) with the working interval;
    bogie bounce (mm). Right: the Welch PSD of the three car-body points; the force of one
    isolator mount (kN); the car-body bounce and pitch PSD. With wheelset bodies, a fourth row:
    the force of one wheel of each wheelset on the rail (kN) and the wheelset heights (mm),
    shaded up to the start of the window of the wheel-rail metrics. With wheelset bodies and a
    track event, a fifth row: each wheel's force on the rail (left) and into the track (right,
    lumped track) against the chainage under that wheel around the first event, raw and
    low-passed (:func:`rail_mbs.mbs.track_forces.lowpass`). The run-in discarded from PSDs and
    ride indices is shaded.

    Parameters
    ----------
    result : rail_mbs.mbs.simulation.SimulationResult
    t_max : float, optional
        Last time shown in the time histories, s (default: the whole record).
    """
    sig = result.signals
    wheels = [i for i in range(1, 5) if f"wheel_rail_force_w{i}" in sig]
    event_row = bool(wheels and result.events and result.time_s.size > 1)
    rows = 3 + bool(wheels) + event_row
    fig, axes = new_figure(rows, 2, width=13.0, height=3.3 * rows)
    t = result.time_s
    keep = slice(None) if t_max is None else t <= t_max
    discard = result.default_discard_s()
    # car-body accelerations
    ax = axes[0, 0]
    for point, name in _POINT_SIGNALS.items():
        if name in sig:
            ax.plot(t[keep], sig[name][keep], lw=0.5, color=_POINT_COLOURS[point], label=point)
    ax.set_ylabel("car body vertical\nacceleration (m/s$^2$)")
    ax.set_title("car body: centre and above the bogies")
    ax.legend(fontsize=8, loc="upper right", ncol=3)
    # isolator travel
    ax = axes[1, 0]
    drawn = False
    several = len({s.get("unit", "") for s in result.supports}) > 1
    for support in result.supports:
        side = support["name"].split()[-1]
        name = f"{channel_of_support(support)}_deflection"
        if name not in sig:
            continue
        u0 = support["static_deflection_m"]
        ax.plot(t[keep], 1e3 * (sig[name][keep] - u0), lw=0.6,
                label=support["name"] if several else f"{side} support")
        interval = support.get("working_interval_m")
        if interval is not None and not drawn:
            for edge in interval:
                ax.axhline(1e3 * (edge - u0), color="tab:red", ls=":", lw=1.0)
            ax.plot([], [], color="tab:red", ls=":", label="working interval (±20 % tangent)")
        drawn = True
    if drawn:
        ax.set_ylabel("isolator travel about\nequilibrium (mm)")
        ax.set_title("equipment isolators: travel" if several else "absorber isolators: travel")
        ax.legend(fontsize=8, loc="upper right")
    else:
        _no_data(ax, "no absorber")
    # bogie bounce
    ax = axes[2, 0]
    for position in ("leading", "trailing"):
        name = f"bogie_{position}_z"
        if name in sig:
            ax.plot(t[keep], 1e3 * sig[name][keep], lw=0.6, label=f"{position} bogie")
    ax.set_ylabel("bogie bounce (mm)")
    ax.set_title("bogie frames: bounce from equilibrium")
    if any(f"bogie_{p}_z" in sig for p in ("leading", "trailing")):
        ax.legend(fontsize=8, loc="upper right")
    if wheels:   # wheelset bodies: one wheel's force on the rail, and the wheelset heights
        ax, ax_z = axes[3, 0], axes[3, 1]
        for i in wheels:
            ax.plot(t[keep], sig[f"wheel_rail_force_w{i}"][keep] / 1e3, lw=0.5, label=f"w{i}")
            if f"wheelset_z_w{i}" in sig:
                ax_z.plot(t[keep], 1e3 * sig[f"wheelset_z_w{i}"][keep], lw=0.5, label=f"w{i}")
        static = sorted({round(w["static_wheel_load_n"], 1) for w in result.wheelset_contacts})
        for j, load in enumerate(static):   # one line per distinct static load
            ax.axhline(load / 1e3, color="0.3", ls="--", lw=0.8,
                       label="static wheel load" if j == 0 else None)
        ax.set_ylabel("wheel-rail force,\none wheel (kN)")
        ax.set_title("wheel-rail contact (0: contact lost)")
        ax.legend(fontsize=8, loc="upper right", ncol=5)
        ax_z.set_xlabel("time (s)")
        ax_z.set_ylabel("wheelset height from\nequilibrium (mm)")
        ax_z.set_title("wheelsets")
        ax_z.legend(fontsize=8, loc="upper right", ncol=4)
        # the wheel-rail metrics count from the transient window's start (the first event)
        transient = result.transient_start_s()
        for a in (ax, ax_z):
            if transient > 0:
                a.axvspan(t[0], transient, color="0.92", zorder=0)
    for ax in axes[:3, 0]:
        ax.set_xlabel("time (s)")
        if discard > 0:
            ax.axvspan(t[0] if t.size else 0.0, discard, color="0.92", zorder=0)
    if wheels:
        axes[3, 0].set_xlabel("time (s)")
    # isolator force per mount
    ax = axes[1, 1]
    forces = [(support["name"] if several else support["name"].split()[-1],
               sig[f"{channel_of_support(support)}_mount_force"]) for support in result.supports
              if f"{channel_of_support(support)}_mount_force" in sig]
    for side, force in forces:
        ax.plot(t[keep], force[keep] / 1e3, lw=0.6, label=f"{side}, one mount")
    if forces:
        ax.set_xlabel("time (s)")
        ax.set_ylabel("isolator mount force (kN)")
        ax.set_title("equipment isolators: force of one mount" if several
                     else "absorber isolators: force of one mount")
        ax.legend(fontsize=8, loc="upper right")
        if discard > 0:
            ax.axvspan(t[0], discard, color="0.92", zorder=0)
    else:
        _no_data(ax, "no absorber")
    # PSDs
    psd = _run_welch(result)
    ax_points, ax_body = axes[0, 1], axes[2, 1]
    if psd is None:
        _no_data(ax_points, "record too short for a PSD")
        _no_data(ax_body, "record too short for a PSD")
    else:
        curves = []
        for point in _POINT_SIGNALS:
            values = np.where(psd[point] > 0, psd[point], np.nan)
            ax_points.loglog(psd.f_hz, values, lw=0.8, color=_POINT_COLOURS[point], label=point)
            curves.append((psd.f_hz, psd[point]))
        _psd_limits(ax_points, curves)
        ax_points.set_ylabel("PSD ((m/s$^2$)$^2$/Hz)")
        ax_points.set_title(f"car body acceleration PSD (Welch, "
                            f"{psd.meta['segment_s']:g} s segments)")
        ax_points.legend(fontsize=8, loc="upper right", ncol=3)
        ax_body.loglog(psd.f_hz, np.where(psd["bounce"] > 0, psd["bounce"], np.nan), lw=0.8,
                       label="bounce ((m/s$^2$)$^2$/Hz)")
        ax_body.loglog(psd.f_hz, np.where(psd["pitch"] > 0, psd["pitch"], np.nan), lw=0.8,
                       label="pitch ((rad/s$^2$)$^2$/Hz)")
        _psd_limits(ax_body, [(psd.f_hz, psd["bounce"]), (psd.f_hz, psd["pitch"])],
                    decades=8.0)
        ax_body.set_ylabel("PSD")
        ax_body.set_title("car body bounce and pitch acceleration PSD")
        ax_body.legend(fontsize=8, loc="upper right")
        for ax in (ax_points, ax_body):
            ax.set_xlabel("frequency (Hz)")
    if event_row:
        _plot_event_forces(axes[4, 0], axes[4, 1], result, wheels)
    state = "" if result.completed else f" - FAILED: {result.failure[:80]}"
    fig.suptitle(f"{result.label}; {result.simulated_time_s:g} s simulated, run-in "
                 f"{discard:g} s shaded{state}")
    fig.tight_layout()
    return fig


def _plot_event_forces(ax_contact, ax_track, result, wheels) -> None:
    """Wheel-rail and track forces of each wheel against the chainage under it, from 5 m
    before the first event to 10 m after its end: raw (thin) and low-passed (thick)."""
    sig, t = result.signals, result.time_s
    event = min(result.events, key=lambda e: e["t_leading_arrives_s"])
    speed = result.scenario.speed_kmh / 3.6
    positions = result.vehicle.wheel_positions_m if result.vehicle is not None else [0.0] * 4
    fs = result.fs_hz
    for ax, kind, title in ((ax_contact, "wheel_rail_force", "wheel on the rail"),
                            (ax_track, "track_force", "wheel into the track")):
        drawn = False
        for i in wheels:
            name = f"{kind}_w{i}"
            if name not in sig:
                continue
            # the chainage under wheel i: the leading wheel reaches the event's start at its
            # arrival time, wheel i its lag behind later
            lag = positions[0] - positions[i - 1]
            x = event["at"] + speed * (t - event["t_leading_arrives_s"]) - lag
            window = (x >= event["at"] - 5.0) & (x <= event["end"] + 10.0)
            if not np.any(window):
                continue
            line, = ax.plot(x[window], sig[name][window] / 1e3, lw=0.4, alpha=0.5)
            ax.plot(x[window], lowpass(sig[name], fs)[window] / 1e3, lw=1.4,
                    color=line.get_color(), label=f"w{i}")
            drawn = True
        if not drawn:
            _no_data(ax, "rigid track: no track force" if kind == "track_force"
                     else "no wheel force around the event")
            continue
        ax.axvspan(event["at"], event["end"], color="0.92", zorder=0)
        ax.set_xlabel("chainage under the wheel (m)")
        ax.set_ylabel(f"{title},\none wheel (kN)")
        ax.set_title(f"{event['kind']}: raw (thin), low-passed {LOWPASS_CUTOFF_HZ:g} Hz (thick)",
                     fontsize=10)
        ax.legend(fontsize=8, loc="upper right", ncol=4)


def plot_runs(results, labels=None, t_max: float | None = 10.0):
    """Several saved runs over each other: PSDs, time histories and ride indices.

    Parameters
    ----------
    results : list of rail_mbs.mbs.simulation.SimulationResult
    labels : list of str, optional
        Legend entries (default: each run's vehicle and scenario, :attr:`SimulationResult.label`).
    t_max : float, optional
        Time histories are drawn from the end of the run-in over this many seconds
        (None: the whole record).

    Returns
    -------
    dict of name -> Figure
        ``"psd"`` (grid of the five car-body outputs), ``"time_history"`` (car-body centre
        acceleration, isolator travel), ``"ride"`` (Sperling W_z and N_MV,z per point).
    """
    labels = list(labels) if labels is not None else distinct_labels(results)
    figures = {}
    # PSD grid
    fig, axes = new_figure(2, 3, width=15.0, height=8.5)
    outputs = ("centre", "leading", "trailing", "bounce", "pitch")
    psds = [_run_welch(r) for r in results]
    for ax, output in zip(axes.flat, outputs):
        curves = []
        for psd, label in zip(psds, labels):
            if psd is None:
                continue
            ax.loglog(psd.f_hz, np.where(psd[output] > 0, psd[output], np.nan), lw=0.9,
                      label=label)
            curves.append((psd.f_hz, psd[output]))
        _psd_axis(ax, output)
        _psd_limits(ax, curves)
    handles, names = axes.flat[0].get_legend_handles_labels()
    legend_ax = axes.flat[5]
    legend_ax.axis("off")
    legend_ax.legend(handles, names, loc="center", fontsize=9, title="runs")
    fig.suptitle("car-body acceleration PSDs (Welch)")
    fig.tight_layout()
    figures["psd"] = fig
    # time histories
    fig, axes = new_figure(2, 1, width=12.0, height=6.5)
    axes = axes.ravel()
    for result, label in zip(results, labels):
        start = result.default_discard_s()
        t = result.time_s
        keep = (t >= start) & ((t <= start + t_max) if t_max is not None else True)
        axes[0].plot(t[keep], result.signals["car_body_acc_centre"][keep], lw=0.6, label=label)
        front = f"{channel_of_support(result.supports[0])}_deflection" \
            if result.supports else ""   # the first unit's front support
        if front in result.signals:
            u0 = result.supports[0]["static_deflection_m"]
            axes[1].plot(t[keep], 1e3 * (result.signals[front][keep] - u0),
                         lw=0.6, label=label)
    axes[0].set_ylabel("car body centre\nacceleration (m/s$^2$)")
    axes[1].set_ylabel("front isolator travel\nabout equilibrium (mm)")
    for ax in axes:
        ax.set_xlabel("time (s)")
    axes[0].legend(fontsize=8, loc="upper right")
    if axes[1].lines:
        axes[1].legend(fontsize=8, loc="upper right")
    else:
        _no_data(axes[1], "no absorber in these runs")
    fig.suptitle("time histories after the run-in")
    fig.tight_layout()
    figures["time_history"] = fig
    # ride indices
    fig, axes = new_figure(1, 2, width=12.0, height=4.5)
    axes = axes.ravel()
    points = POINTS
    x = np.arange(len(points))
    width = 0.8 / max(len(results), 1)
    for j, (result, label) in enumerate(zip(results, labels)):
        try:   # an index the record is too short for is NaN: no bar
            ride = result.ride(missing_ok=True)
        except InputError:   # nothing after the run-in: no bars for this run
            continue
        offset = (j - (len(results) - 1) / 2) * width
        axes[0].bar(x + offset, [ride[p].sperling for p in points], width=width, label=label)
        axes[1].bar(x + offset, [ride[p].nmv_z for p in points], width=width, label=label)
    for ax, ylabel in zip(axes, ("Sperling W_z (RMS route)", "N_MV,z = 6 a_ZP95")):
        ax.set_xticks(x, points)
        ax.set_ylabel(ylabel)
    axes[0].set_ylim(bottom=1.0)
    axes[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.0, -0.12), ncol=1)
    fig.suptitle("ride indices")
    fig.tight_layout()
    figures["ride"] = fig
    return figures


def distinct_labels(results):
    """Each run's label; a repeated label gets its index so every curve can be told apart."""
    labels = [r.label for r in results]
    return [f"{label} (#{i + 1})" if labels.count(label) > 1 else label
            for i, label in enumerate(labels)]


def plot_channels(results, labels, channels, t_max: float | None = 10.0):
    """The runs' recorded ``channels`` over each other, one panel per channel, from the end
    of the run-in over ``t_max`` s (None: the whole record); a channel a run did not record
    is an :class:`InputError` naming it, the run and the channels it has."""
    for result, label in zip(results, labels):
        missing = [c for c in channels if c not in result.signals]
        if missing:
            raise InputError(f"channel '{missing[0]}' is not recorded in run {label}; it has: "
                             f"{', '.join(sorted(result.signals))}")
    fig, axes = new_figure(len(channels), 1, width=12.0, height=2.4 * len(channels) + 1.0,
                           sharex=True)
    axes = np.atleast_1d(axes).ravel()
    for ax, channel in zip(axes, channels):
        for result, label in zip(results, labels):
            t = result.time_s
            start = result.default_discard_s()
            keep = (t >= start) & ((t <= start + t_max) if t_max is not None else True)
            ax.plot(t[keep], result.signals[channel][keep], lw=0.6, label=label)
        unit = signal_unit(channel)
        ax.set_ylabel(channel.replace("_", " ") + (f"\n({unit})" if unit else ""), fontsize=8)
    axes[-1].set_xlabel("time (s)")
    # one legend below the panels: inside one it would cover that panel's curves
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, fontsize=8, loc="lower center", ncol=min(len(names), 2))
    fig.suptitle("recorded channels after the run-in")
    fig.tight_layout(rect=(0, 0.03 + 0.03 * -(-len(names) // 2), 1, 1))
    return fig
