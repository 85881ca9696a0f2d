"""Time-domain runs of the Exudyn vehicle model on a synthesised track (docs/theory.md §7).

:func:`simulate` builds the model (:mod:`rail_mbs.mbs.build`), finds the static
equilibrium with the track input off, synthesises the track (:mod:`rail_mbs.track.profile`: seeded,
faded in, the vehicle starts at rest on level track), integrates with generalized-α at a
fixed step and returns a :class:`SimulationResult` with every sensor history.

Wheel input: the force ``k_p z_w + c_p ż_w`` of each primary element is tabulated once on the
time grid ``t_n = n dt`` before the run (one vectorised :meth:`WheelInputs.evaluate`) and
looked up in a pre-step user function, which Exudyn calls with t = the END of the step — exact
for the implicit integrator — and which writes the four values into the symbolic variables
read by the wheel loads (:mod:`rail_mbs.mbs.build`); a step that falls off the grid (the
solver reduced it) falls back to :meth:`WheelInputs.evaluate_scalar`. The same pre-step function, every 0.5 s of simulated
time, updates the progress bar and checks that the state is finite and not absurd; a failed
check stops the run, which then raises :class:`SimulationDivergedError` naming the time and
cause, with the history computed so far attached as ``exc.partial_result``.

Every run resets its ``SystemContainer`` (try/finally), so thousands of runs in one process do
not leak.
"""

from __future__ import annotations

import array
import json
import math
import signal
import threading
import time
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from ..errors import InputError, ProfileError, RunInterrupted, SimulationDivergedError
from ..io import remove_files, save_npz, write_csv, write_json
from ..isolator.model import MountStops
from ..units import kmh
from ..progress import Progress, nested_progress_wanted
from ..ride.indices import ride_indices, welch_psd
from ..ride.psd import CSV_HEADER, PSDResult, band_rms
from ..scenario import MAX_STEPS, Scenario
from ..track.profile import WheelInputs, level_profile, load_profile_csv, synthesize_profile
from ..track.spectra import load_spectrum
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, POINTS
from .build import build_exudyn_vehicle, quiet_console, solver_settings
from .plots import plot_simulation
from .signals import HISTORY_CHANNEL_UNITS, OUTPUT_SIGNALS, SIGNAL_UNITS

__all__ = [
    "Scenario",
    "SimulationResult",
    "simulate",
    "load_simulation",
    "HISTORY_CHANNEL_UNITS",
    "track_inputs",
    "integrate_model",
    "RunRecord",
    "OUTPUT_SIGNALS",
    "SIGNAL_UNITS",
    "stop_force_signals",
    "DEFAULT_DISCARD_S",
    "ABSURD_ACCELERATION_M_S2",
    "ABSURD_DISPLACEMENT_M",
    "BANDS_HZ",
    "NO_SPECTRUM",
    "SETTLING_FRACTION",
    "WHEEL_RAIL_METRICS",
]

#: Run-in discarded before PSDs and ride indices, s (capped at a fifth of the record).
DEFAULT_DISCARD_S = 10.0
#: Welch segment, s (shortened to the record after the run-in where that is shorter).
DEFAULT_SEGMENT_S = 20.0
#: A body acceleration above this (m/s², ~100 g) means the integration has diverged.
ABSURD_ACCELERATION_M_S2 = 1.0e3
#: Wheelset bodies on a rigid rail take impacts (a wheel landing after a jump, a dipped
#: joint): their accelerations may reach hundreds of g; beyond this (m/s², ~2000 g) the
#: integration has diverged.
ABSURD_WHEELSET_ACCELERATION_M_S2 = 2.0e4
#: A body moving this far (m) from its static equilibrium means the integration has diverged.
ABSURD_DISPLACEMENT_M = 1.0
#: Spectrum name for level track (no synthesised irregularity; events alone).
NO_SPECTRUM = "none"
#: The car body has settled after the last event once its centre acceleration stays within
#: this fraction of its peak.
SETTLING_FRACTION = 0.05
#: Largest time step accepted, s.
MAX_TIME_STEP_S = 0.01
#: The wheel-rail metrics of a run with wheelsets (:meth:`SimulationResult.wheel_rail`;
#: null in summary.json without them).
WHEEL_RAIL_METRICS = ("wheel_rail_force_max_n", "wheel_rail_force_min_n",
                      "dynamic_load_factor_max", "contact_loss_fraction", "contact_loss_time_s")
#: Highest frequency written to psd.csv, Hz.
PSD_CSV_MAX_HZ = 100.0
#: Most stored samples in one run, channels x (steps + 1), checked before the integration
#: against the model's own channels; admits a 1200 s record at 1 ms of every channel a model
#: can have (:data:`SIGNAL_UNITS`; the long Welch and Monte Carlo records).
MAX_STORED_SAMPLES = 50_000_000
_CHECK_INTERVAL_S = 0.5
_PROGRESS_MIN_STEPS = 100_000   # a bar for runs of more than ~2 s wall time

#: Version of the history.npz layout written by :meth:`SimulationResult.save`.
HISTORY_FORMAT = 1



# ------------------------------------------------------------------------------ result
@dataclass
class SimulationResult:
    """Sensor histories of one run and how it was obtained.

    Attributes
    ----------
    time_s : ndarray
        Sample times, s (every step, from 0).
    signals : dict of name -> ndarray
        See :data:`SIGNAL_UNITS` for names and units.
    fs_hz : float
        Sampling frequency, Hz (1/dt).
    scenario : Scenario
    vehicle_name : str
    isolator : str
        "linear", "hslds" or "none" (no absorber).
    user_function : str
        "symbolic" or "python" (HSLDS force law).
    wall_time_s : float
        Wall time of the whole run (build, static solve, track, integration), s.
    integration_wall_time_s : float
        Wall time of the time integration alone, s.
    steps : int
        Integration steps done.
    newton_iterations, jacobian_updates : int
        Solver statistics.
    supports : list of dict
        Absorber supports at the static equilibrium (:meth:`IsolatorSupport.to_json`).
    design : dict or None
        The HSLDS mount design (:meth:`IsolatorDesign.to_json`).
    completed : bool
        False for the partial history of a run that failed or was interrupted.
    failure : str
        Why it failed or stopped ("" if it did not).
    interrupted : bool
        True if Ctrl-C stopped the run (``failure`` then says "interrupted at t = ... s"; the
        run did not diverge).
    track_source : str
        What the wheels ran over (:attr:`rail_mbs.track.profile.TrackProfile.source`).
    profile : dict or None
        The measured profile's ``path``, ``sha256``, ``columns`` and ``units``
        (:attr:`rail_mbs.track.profile.TrackProfile.info`), None on a synthesised or level track.
    events : list of dict
        The discrete events with the times the vehicle meets them
        (:meth:`rail_mbs.track.profile.WheelInputs.event_schedule`).
    vehicle : Vehicle
        The vehicle that was run (its absorber's isolator kind as run).
    wheelset_contacts : list of dict
        The wheelset bodies on their contacts at the static equilibrium
        (:meth:`rail_mbs.mbs.build.WheelsetContact.to_json`); empty when each wheelset
        followed the rail.
    warnings : list of str
        What the run's set-up would have an engineer check (e.g. a time step too coarse for
        the wheelsets).
    """

    time_s: np.ndarray
    signals: dict
    fs_hz: float
    scenario: Scenario
    vehicle_name: str = ""
    isolator: str = ""
    user_function: str = ""
    wall_time_s: float = 0.0
    integration_wall_time_s: float = 0.0
    steps: int = 0
    newton_iterations: int = 0
    jacobian_updates: int = 0
    supports: list = field(default_factory=list)
    design: dict | None = None
    completed: bool = True
    failure: str = ""
    track_source: str = ""
    profile: dict | None = None
    events: list = field(default_factory=list)
    interrupted: bool = False
    vehicle: Vehicle | None = field(default=None, repr=False)
    wheelset_contacts: list = field(default_factory=list)
    warnings: list = field(default_factory=list)

    @property
    def vehicle_digest(self) -> str:
        """:attr:`Vehicle.digest` of the vehicle run ("" if the result does not carry it)."""
        return self.vehicle.digest if self.vehicle is not None else ""

    # ---------------------------------------------------------------- basics
    @property
    def simulated_time_s(self) -> float:
        """Length of the record, s (rounded to 1 ns: Exudyn's time accumulates round-off)."""
        return round(float(self.time_s[-1] - self.time_s[0]), 9) if self.time_s.size else 0.0

    @property
    def speed_ratio(self) -> float:
        """Simulated seconds per wall-clock second of the integration."""
        return self.simulated_time_s / self.integration_wall_time_s \
            if self.integration_wall_time_s > 0 else math.inf

    def default_discard_s(self) -> float:
        """Run-in discarded by default: :data:`DEFAULT_DISCARD_S`, at most a fifth of the record."""
        return min(DEFAULT_DISCARD_S, 0.2 * self.simulated_time_s)

    def _discard(self, discard_s):
        return self.default_discard_s() if discard_s is None else float(discard_s)

    def _after(self, name, discard_s):
        start = int(round(self._discard(discard_s) * self.fs_hz))
        return self.signals[name][start:]

    def transient_start_s(self, discard_s: float | None = None) -> float:
        """Start of the window of the transient metrics (peaks, travel, stop contact), s.

        The run-in (``discard_s``, default :meth:`default_discard_s`), but never later than
        the moment the leading wheelset reaches the first event: a run-in does not hide an
        event.
        """
        start = self._discard(discard_s)
        if self.events:
            first = min(e["t_leading_arrives_s"] for e in self.events)
            start = min(start, max(first, 0.0))
        return start

    def _transient(self, name, discard_s):
        start = int(round(self.transient_start_s(discard_s) * self.fs_hz))
        return self.signals[name][start:]

    def peak_acceleration(self, discard_s: float | None = None) -> dict:
        """Largest |vertical acceleration| at the car body centre, above the leading and above
        the trailing bogie after :meth:`transient_start_s`, m/s² (``{centre, leading,
        trailing}``; NaN for an empty window)."""
        out = {}
        for point in POINTS:
            a = self._transient(OUTPUT_SIGNALS[point], discard_s)
            out[point] = float(np.max(np.abs(a))) if a.size else math.nan
        return out

    def settling(self, fraction: float = SETTLING_FRACTION) -> dict | None:
        """How long the car body centre takes to settle after the last event.

        The reference time is when the last wheelset leaves the last event's end
        (``after_t_s``); the body has settled once |acceleration at the centre| stays at or
        below ``fraction`` of its peak since the leading wheelset met the first event.

        Returns
        -------
        dict or None
            None without events. Else ``time_s`` (settled this long after ``after_t_s``, s;
            None if it had not settled by the end of the record), ``settled`` (bool),
            ``after_t_s``, ``threshold_m_s2`` and ``fraction``.
        """
        if not self.events:
            return None
        t_last = max(e["t_trailing_leaves_s"] for e in self.events)
        t_first = max(min(e["t_leading_arrives_s"] for e in self.events), 0.0)
        a = np.abs(self.signals["car_body_acc_centre"])
        t = self.time_s
        out = {"time_s": None, "settled": False, "after_t_s": float(t_last),
               "threshold_m_s2": None, "fraction": float(fraction)}
        if t.size == 0 or t_last > t[-1] or t_first > t[-1]:
            return out
        threshold = fraction * float(np.max(a[t >= t_first]))
        out["threshold_m_s2"] = threshold
        above = np.flatnonzero(a > threshold)
        if above.size and above[-1] == t.size - 1:
            return out       # still moving at the end of the record
        settled_at = float(t[above[-1] + 1]) if above.size else float(t[0])
        out["time_s"] = max(0.0, settled_at - t_last)
        out["settled"] = True
        return out

    # ---------------------------------------------------------------- analyses
    def default_segment_s(self, discard_s: float | None = None) -> float:
        """Welch segment by default: :data:`DEFAULT_SEGMENT_S`, shortened to the record after
        the run-in (the one rule every path uses: ``simulate``, ``compare``, the sweep
        engines and the studies)."""
        return min(DEFAULT_SEGMENT_S, self.simulated_time_s - self._discard(discard_s))

    def welch(self, discard_s: float | None = None,
              segment_s: float | None = None) -> PSDResult:
        """Welch PSDs of the five car-body outputs (:data:`rail_mbs.linear.model.OUTPUTS`).

        Parameters
        ----------
        discard_s : float, optional
            Run-in discarded, s (default :meth:`default_discard_s`).
        segment_s : float, optional
            Welch segment length, s (Hann, 50 % overlap; resolution 1/segment_s Hz); default
            :meth:`default_segment_s`.

        Returns
        -------
        PSDResult
            (m/s²)²/Hz, pitch (rad/s²)²/Hz, on 0 … fs/2 Hz.
        """

        discard = self._discard(discard_s)
        if segment_s is None:
            segment_s = self.default_segment_s(discard)
        psd = {}
        f = None
        for output, signal in OUTPUT_SIGNALS.items():
            f, psd[output] = welch_psd(self.signals[signal], self.fs_hz, segment_s=segment_s,
                                       discard_s=discard)
        return PSDResult(f, psd, speed_kmh=self.scenario.speed_kmh,
                         spectrum=self.scenario.spectrum,
                         label=f"Exudyn {self.isolator} (Welch)",
                         meta={"vehicle": self.vehicle_name,
                               "vehicle_digest": self.vehicle_digest, "discard_s": discard, "segment_s": float(segment_s),
                               "seed": self.scenario.seed, "scale": self.scenario.scale})

    def ride(self, discard_s: float | None = None, window_s: float = 5.0,
             missing_ok: bool = False) -> dict:
        """Ride indices at the car body centre, above the leading and the trailing bogie.

        Parameters
        ----------
        missing_ok : bool
            An index the record is too short for (the frequency-line Sperling and N_MV need
            one window after the run-in) is NaN with the reason in ``.missing``, not an error.

        Returns
        -------
        dict of point -> rail_mbs.ride.indices.RideIndices
            From the time histories after the run-in (Sperling RMS and frequency-line with
            ``window_s`` windows, W_b RMS, N_MV,z = 6 a_ZP95).
        """

        discard = self._discard(discard_s)
        return {point: ride_indices(acceleration=self.signals[OUTPUT_SIGNALS[point]],
                                    fs_hz=self.fs_hz, window_s=window_s, discard_s=discard,
                                    missing_ok=missing_ok)
                for point in POINTS}

    def ride_missing(self, ride: dict) -> dict:
        """Index name -> why it is missing, over the points of :meth:`ride` (``missing_ok``)."""
        missing = {}
        for point in POINTS:
            for name, reason in ride[point].missing.items():
                missing.setdefault(name, reason)
        return missing

    def rms(self, discard_s: float | None = None) -> dict:
        """RMS (about the mean) of the five outputs after the run-in, m/s² (pitch rad/s²)."""
        out = {}
        for output, signal in OUTPUT_SIGNALS.items():
            x = self._after(signal, discard_s)
            out[output] = float(np.std(x)) if x.size else math.nan
        return out

    def isolator_motion(self, discard_s: float | None = None) -> list:
        """Per absorber support: deflection statistics after the run-in against its ranges.

        Returns
        -------
        list of dict
            ``name``, ``static_deflection_m`` (u at equilibrium), ``min_deflection_m``,
            ``max_deflection_m``, ``amplitude_m`` (largest |u − u_static|), ``rms_m`` (of
            u − u_static), and for HSLDS ``working_interval_m``, ``working_range_used``
            (amplitude over the smaller half-width of the working interval),
            ``fraction_outside_working_range`` and ``left_loaded_branch`` (u < 0 reached
            by a mount without stops, whose force law is outside its validity there; false
            for mounts with stops, whose law holds over the whole travel); for every support
            the transient ``travel_max_m``, ``stop_contact_fraction`` and ``stop_force_max_n``
            (:meth:`_stop_metrics`, from :meth:`transient_start_s`).
        """
        out = []
        for support in self.supports:
            side = support["name"].split()[-1]
            key = f"isolator_{side}_deflection"
            if key not in self.signals:
                continue
            u = self._after(key, discard_s)
            u0 = support["static_deflection_m"]
            if u.size == 0:
                continue
            d = u - u0
            item = {"name": support["name"], "kind": support["kind"],
                    "static_deflection_m": u0, "min_deflection_m": float(u.min()),
                    "max_deflection_m": float(u.max()),
                    "amplitude_m": float(np.max(np.abs(d))), "rms_m": float(np.std(d))}
            item.update(self._stop_metrics(side, u0, discard_s, support.get("stops")))
            interval = support.get("working_interval_m")
            if interval is not None:
                lo, hi = interval
                half = min(u0 - lo, hi - u0)
                item["working_interval_m"] = [float(lo), float(hi)]
                item["working_range_m"] = float(half)
                item["working_range_used"] = float(item["amplitude_m"] / half) if half > 0 \
                    else math.inf
                item["fraction_outside_working_range"] = float(np.mean((u < lo) | (u > hi)))
                item["left_loaded_branch"] = bool(u.min() < 0.0) \
                    if "stops" not in support else False
            out.append(item)
        return out

    def _stop_metrics(self, side: str, u0: float, discard_s, stops: dict | None = None) -> dict:
        """Transient travel and stop contact of one support after :meth:`transient_start_s`.

        ``travel_max_m``: largest |u − u_eq|, m. ``stop_contact_fraction``: time share with a
        non-zero stop force, or, for mounts with ``stops`` (:meth:`MountStops.to_json`, whose
        smooth contact law is never exactly zero), with u beyond either stop's clearance;
        ``stop_force_max_n``: the largest magnitude of the signal ``isolator_<side>_stop_force``
        (the stops' share of the support force, N) where the model has stops, else 0 (a mount
        without stops never touches one).
        """
        u = self._transient(f"isolator_{side}_deflection", discard_s)
        out = {"travel_max_m": float(np.max(np.abs(u - u0))) if u.size else math.nan,
               "stop_contact_fraction": 0.0, "stop_force_max_n": 0.0}
        name = f"isolator_{side}_stop_force"
        if name in self.signals:
            f = self._transient(name, discard_s)
            if f.size:
                contact = MountStops.from_json(stops).in_contact(u) if stops is not None \
                    else f != 0.0
                out["stop_contact_fraction"] = float(np.mean(contact))
                out["stop_force_max_n"] = float(np.max(np.abs(f)))
        return out

    def wheel_rail(self, discard_s: float | None = None) -> dict | None:
        """Wheel-rail forces of a run with wheelsets, after :meth:`transient_start_s`.

        Returns
        -------
        dict or None
            None when each wheelset followed the rail. Else ``wheel_rail_force_max_n`` (the
            largest force of one wheel on the rail, N), ``wheel_rail_force_min_n`` (the
            smallest, 0 when a wheel lifted off), ``dynamic_load_factor_max`` (largest force
            over that wheel's static load), ``contact_loss_fraction`` (share of the window with
            at least one wheel off the rail), ``contact_loss_time_s`` (how long that was, s:
            unlike the share, independent of the record's length) and ``wheelsets``: per
            wheelset its ``name``, ``static_wheel_load_n``, ``static_deflection_m``,
            ``contact_stiffness_n_per_m``, ``wheel_rail_force_max_n``,
            ``wheel_rail_force_min_n``, ``dynamic_load_factor_max``, ``contact_loss_fraction``
            and ``contact_loss_time_s``.
        """
        if not self.wheelset_contacts:
            return None
        per, lost_any = [], None
        for ws in self.wheelset_contacts:
            f = self._transient(f"wheel_rail_{ws['name']}_force", discard_s)
            if f.size == 0:
                continue
            lost = f <= 0.0
            lost_any = lost if lost_any is None else (lost_any | lost)
            static = ws["static_wheel_load_n"]
            per.append({**{k: ws[k] for k in ("name", "static_wheel_load_n",
                                              "static_deflection_m",
                                              "contact_stiffness_n_per_m")},
                        "wheel_rail_force_max_n": float(f.max()),
                        "wheel_rail_force_min_n": float(f.min()),
                        "dynamic_load_factor_max": float(f.max() / static) if static > 0
                        else math.nan,
                        "contact_loss_fraction": float(np.mean(lost)),
                        "contact_loss_time_s": float(np.count_nonzero(lost) / self.fs_hz)})
        if not per:
            return {key: math.nan for key in WHEEL_RAIL_METRICS} | {"wheelsets": []}
        return {"wheel_rail_force_max_n": max(w["wheel_rail_force_max_n"] for w in per),
                "wheel_rail_force_min_n": min(w["wheel_rail_force_min_n"] for w in per),
                "dynamic_load_factor_max": max(w["dynamic_load_factor_max"] for w in per),
                "contact_loss_fraction": float(np.mean(lost_any)),
                "contact_loss_time_s": float(np.count_nonzero(lost_any) / self.fs_hz),
                "wheelsets": per}

    def _output_welch(self, discard: float, segment_s: float | None) -> PSDResult | None:
        """Welch PSD of summary.json and psd.csv: ``segment_s`` segments, shortened to the
        record after the run-in when that is shorter; None below a second (partial runs)."""
        segment = self.default_segment_s(discard) if segment_s is None else min(
            segment_s, self.simulated_time_s - discard)
        return self.welch(discard, segment) if segment > 1.0 else None

    def summary(self, discard_s: float | None = None, segment_s: float | None = None) -> dict:
        """The ``summary.json`` document (SI; speeds in km/h).

        Contract keys: ``simulated_time_s``, ``wall_time_s``, ``time_step_s``, ``steps``,
        ``speed_kmh``, ``isolator``, ``rms_acceleration`` and ``sperling`` (each
        ``{centre, leading, trailing}``); plus the ride indices, band RMS of the Welch PSD,
        isolator motion against its working range, the solver statistics and the scenario.
        """
        discard = self._discard(discard_s)
        sc = self.scenario
        out = {
            "simulated_time_s": self.simulated_time_s,
            "wall_time_s": self.wall_time_s,
            "integration_wall_time_s": self.integration_wall_time_s,
            "simulated_s_per_wall_s": self.speed_ratio,
            "time_step_s": sc.dt_s,
            "steps": self.steps,
            "newton_iterations": self.newton_iterations,
            "jacobian_updates": self.jacobian_updates,
            "speed_kmh": sc.speed_kmh,
            "spectrum": sc.spectrum,
            "seed": sc.seed,
            "scale": sc.scale,
            "fade_in_m": sc.fade_in_m,
            "vehicle": self.vehicle_name,
            "vehicle_digest": self.vehicle_digest,
            "isolator": self.isolator,
            "user_function": self.user_function,
            "completed": self.completed,
            "failure": self.failure,
            "interrupted": self.interrupted,
            "discard_s": discard,
        }
        rms = self.rms(discard)
        out["rms_acceleration"] = {p: rms[p] for p in POINTS}
        out["rms_outputs"] = rms
        try:
            ride = self.ride(discard, missing_ok=True)
        except InputError as exc:   # no samples at all after the run-in (partial results)
            out["ride_error"] = str(exc)
        else:   # an index the record is too short for: null, with the reason in ride_missing
            def values(name):
                return {p: _finite_or_none(getattr(ride[p], name)) for p in POINTS}

            out["sperling"] = values("sperling")
            out["sperling_cubic"] = values("sperling_cubic")
            out["sperling_cubic_window_s"] = ride["centre"].window_s
            out["sperling_gbt5599"] = values("sperling_gbt5599")
            out["sperling_gbt5599_window_s"] = ride["centre"].window_s
            out["wb_rms_m_s2"] = values("wb_rms")
            out["nmv_z"] = values("nmv_z")
            out["nmv_z_note"] = ride["centre"].nmv_note
            missing = self.ride_missing(ride)
            if missing:
                out["ride_missing"] = missing
                out["ride_error"] = next(iter(missing.values()))
        psd = self._output_welch(discard, segment_s)
        if psd is not None:
            out["welch_segment_s"] = psd.meta["segment_s"]
            out["band_rms"] = {o: {f"{lo:g}-{hi:g} Hz": psd.band_rms(o, lo, hi)
                                   for lo, hi in BANDS_HZ} for o in OUTPUTS}
        out["peak_acceleration"] = self.peak_acceleration(discard)
        out["transient_start_s"] = self.transient_start_s(discard)
        out["isolators"] = self.isolator_motion(discard)
        out["supports"] = self.supports
        # wheel-rail forces: null when each wheelset followed the rail (no contact modelled)
        out["wheelsets_modelled"] = bool(self.wheelset_contacts)
        wheel_rail = self.wheel_rail(discard)
        for key in WHEEL_RAIL_METRICS:
            out[key] = None if wheel_rail is None else _finite_or_none(wheel_rail[key])
        out["wheelset_contacts"] = [] if wheel_rail is None else wheel_rail["wheelsets"]
        out["warnings"] = list(self.warnings)
        out["track"] = self.track_source
        if self.profile is not None:
            out["profile"] = self.profile
        out["events"] = self.events
        settling = self.settling()
        out["settling_time_s"] = None if settling is None else settling["time_s"]
        if settling is not None:
            out["settling"] = settling
        if self.design is not None:
            out["isolator_design"] = self.design
        out["units"] = dict(SIGNAL_UNITS)
        return out

    def save(self, directory, discard_s: float | None = None,
             segment_s: float | None = None) -> Path:
        """Write ``summary.json``, ``psd.csv`` (Welch, ≤ 100 Hz) and ``history.npz`` (atomic).

        A partial (failed) run writes what its record allows: always ``history.npz`` and
        ``summary.json``; ``psd.csv`` when at least a second remains after the run-in. The
        folder then holds this run only: an earlier run's ``psd.csv`` is removed when this one
        writes none, and ``summary.json`` (written last) is removed first, so a folder never
        shows an earlier summary beside this run's files.

        Returns
        -------
        Path
            The directory.
        """

        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        remove_files(directory, ["summary.json"])
        save_npz(directory / "history.npz", compressed=True, **self.history_arrays())
        discard = self._discard(discard_s)
        psd = self._output_welch(discard, segment_s)
        if psd is not None:
            keep = psd.f_hz <= min(PSD_CSV_MAX_HZ, 0.5 * self.fs_hz)
            write_csv(directory / "psd.csv", CSV_HEADER,
                      [psd.f_hz[keep]] + [psd.psd[o][keep] for o in OUTPUTS])
        else:
            remove_files(directory, ["psd.csv"])
        write_json(directory / "summary.json", self.summary(discard, segment_s))
        return directory

    def history_arrays(self) -> dict:
        """The arrays of ``history.npz``: ``time_s`` and every signal, plus the file's own
        description — ``channels`` (names, ``time_s`` first), ``units`` (one per channel) and
        ``result_json`` (everything else of the result, so :func:`load_simulation` returns it
        exactly)."""
        names = ["time_s"] + list(self.signals)
        units = ["s"] + [SIGNAL_UNITS.get(name, "") for name in self.signals]
        return {"time_s": self.time_s, **self.signals,
                "channels": np.array(names), "units": np.array(units),
                "result_json": np.array(json.dumps(self._metadata()))}

    def _metadata(self) -> dict:
        out = {"format": HISTORY_FORMAT}
        for f in fields(self):
            if f.name in ("time_s", "signals"):
                continue
            value = getattr(self, f.name)
            out[f.name] = value.to_dict() if f.name == "scenario" else (
                value.to_dict() if f.name == "vehicle" and value is not None else value)
        return out

    @property
    def label(self) -> str:
        """Vehicle and scenario in a few words, for legends: vehicle, isolator, km/h, track."""
        sc = self.scenario
        parts = [self.vehicle_name or "vehicle", _ISOLATOR_WORDS.get(self.isolator,
                                                                     self.isolator),
                 f"{sc.speed_kmh:g} km/h", sc.spectrum]
        if sc.scale != 1.0:
            parts.append(f"x{sc.scale:g}")
        if sc.wheelsets:
            parts.append("wheelsets")
        parts.append(f"seed {sc.seed}")
        return ", ".join(p for p in parts if p)

    def plot(self, t_max: float | None = None):
        """Time histories and PSDs of the car-body points, isolator travel and force, bogies.

        Returns a matplotlib Figure (:func:`rail_mbs.mbs.plots.plot_simulation`).
        """

        return plot_simulation(self, t_max=t_max)

    def to_json(self, discard_s: float | None = None, segment_s: float = 20.0) -> dict:
        """The summary document (:meth:`summary`, as in ``summary.json``)."""
        return self.summary(discard_s, segment_s)

    def ride_table(self, discard_s: float | None = None) -> list[dict]:
        """Ride indices per car-body point, one row each (what ``.to_csv`` writes)."""
        ride = self.ride(discard_s)
        return [{"point": p, **{k: v for k, v in ride[p].to_dict().items()
                               if isinstance(v, (int, float)) and not isinstance(v, bool)}}
                for p in POINTS]

    def to_csv(self, path, discard_s: float | None = None) -> Path:
        """Write the history as CSV: ``time_s`` and every signal, one column each (atomic)."""

        return write_csv(path, ["time_s"] + list(self.signals),
                         [self.time_s] + list(self.signals.values()), fmt="%.17g")

    def table_markdown(self, discard_s: float | None = None) -> str:
        """The ride indices per point as a Markdown table."""
        rows = self.ride_table(discard_s)
        keys = [k for k in rows[0] if k != "point"]
        lines = ["| point | " + " | ".join(keys) + " |",
                 "|---|" + "---|" * len(keys)]
        for row in rows:
            lines.append(f"| {row['point']} | " + " | ".join(f"{row[k]:.4g}" for k in keys)
                         + " |")
        return "\n".join(lines) + "\n"

    def band_rms(self, output: str, f_lo: float, f_hi: float, discard_s=None,
                 segment_s: float = 20.0) -> float:
        """Band RMS of one output from its Welch PSD (units of the signal)."""
        psd = self.welch(discard_s, segment_s)
        return band_rms(psd.f_hz, psd.psd[output], f_lo, f_hi)


_ISOLATOR_WORDS = {"hslds": "HSLDS mounts", "linear": "linear mounts", "none": "no absorber"}


def load_simulation(directory) -> SimulationResult:
    """The :class:`SimulationResult` of a run folder written by ``rail-mbs simulate``.

    Reads ``DIR/history.npz`` (channels, units and the result's description in the file)
    and returns the result :func:`simulate` returned, array for array and field for field.

    Raises
    ------
    InputError
        No such folder, no ``history.npz`` in it, or a file not written by
        :meth:`SimulationResult.save` (one line naming the file and what is missing).
    """
    directory = Path(directory)
    path = directory / "history.npz"
    if not directory.is_dir():
        raise InputError(f"{directory}: no such run folder (give a folder written by "
                         "rail-mbs simulate)")
    if not path.is_file():
        raise InputError(f"{path}: missing; a run folder of rail-mbs simulate holds "
                         "history.npz, summary.json and psd.csv")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: not a readable .npz file ({exc})") from None
    for key in ("channels", "result_json", "time_s"):
        if key not in arrays:
            raise InputError(f"{path}: no '{key}' entry; written by an older rail-mbs "
                             "(re-run rail-mbs simulate to get a loadable folder)")
    try:
        meta = json.loads(str(arrays["result_json"]))
    except ValueError as exc:
        raise InputError(f"{path}: result_json is not JSON ({exc})") from None
    if meta.pop("format", None) != HISTORY_FORMAT:
        raise InputError(f"{path}: history format is not {HISTORY_FORMAT} (written by another "
                         "rail-mbs version)")
    names = [str(n) for n in arrays["channels"]]
    missing = [n for n in names if n not in arrays]
    if missing:
        raise InputError(f"{path}: channels listed but absent: {', '.join(missing)}")
    scenario = _scenario_from_json(meta.pop("scenario"), path)
    if meta.get("vehicle") is not None:
        meta["vehicle"] = Vehicle.from_dict(meta["vehicle"], origin=f"{path} (vehicle)")
    known = {f.name for f in fields(SimulationResult)}
    unknown = sorted(set(meta) - known)
    if unknown:
        raise InputError(f"{path}: result fields this version does not know: "
                         f"{', '.join(unknown)}")
    return SimulationResult(time_s=arrays["time_s"],
                            signals={n: arrays[n] for n in names if n != "time_s"},
                            scenario=scenario, **meta)


def _scenario_from_json(data: dict, origin) -> Scenario:
    defaults = Scenario()
    values = {}
    for key, value in data.items():
        if isinstance(getattr(defaults, key, None), tuple) and isinstance(value, list):
            value = tuple(tuple(v) if isinstance(v, list) else v for v in value)
        values[key] = value
    try:
        return Scenario(**values)
    except TypeError as exc:
        raise InputError(f"{origin}: scenario does not match this version ({exc})") from None


def _finite_or_none(value):
    """A float for JSON, None for NaN (an index the record is too short for)."""
    value = float(value)
    return value if math.isfinite(value) else None


# ------------------------------------------------------------------------------ the run
def track_inputs(vehicle: Vehicle, scenario: Scenario):
    """The wheel inputs of a scenario: the track under the vehicle for the whole run.

    The track is a measured profile (``scenario.profile``, faded in over ``fade_in_m``), level
    track (``spectrum = "none"``) or a synthesised, faded-in profile long enough for the run,
    with the scenario's events superposed.

    Returns
    -------
    rail_mbs.track.profile.WheelInputs
        Wheel 1 starts at grid position x = 0 (the file's first chainage, or chainage 0 on a
        synthesised or level track; trailing wheels on level track before it), irregularity
        scaled by ``scenario.scale`` (events are not scaled).

    Raises
    ------
    ProfileError
        The profile file is unusable, or the run does not fit inside it.
    """
    speed = kmh(scenario.speed_kmh)
    # wheel 1 runs from x = 0 to V T; one extra metre covers the last step and round-off
    travel = speed * scenario.duration_s
    length = travel + 1.0 + 2 * speed * scenario.dt_s
    length = max(length, scenario.fade_in_m + 1.0)
    if scenario.profile is not None:
        profile = load_profile_csv(scenario.profile, columns=scenario.profile_columns,
                                   z_unit=scenario.profile_z_unit,
                                   x_unit=scenario.profile_x_unit)
        if travel > profile.length_m * (1 + 1e-12):
            start = profile.chainage_start_m
            raise ProfileError(
                f"{scenario.profile}: the run needs {travel:.6g} m of track ({scenario.duration_s:g}"
                f" s at {scenario.speed_kmh:g} km/h from the first chainage {start:.6g} m); the "
                f"file has {profile.length_m:.6g} m (to {start + profile.length_m:.6g} m): use "
                f"a duration of at most {profile.length_m / speed:.6g} s")
        if scenario.fade_in_m > 0:
            profile = profile.with_fade_in(scenario.fade_in_m)
    elif scenario.spectrum == NO_SPECTRUM:
        profile = level_profile(length)
    else:
        profile = synthesize_profile(load_spectrum(scenario.spectrum), length,
                                     seed=scenario.seed, fade_in_m=scenario.fade_in_m)
    return WheelInputs(profile, vehicle.wheel_positions_m, speed, scale=scenario.scale,
                       events=scenario.events)


def simulate(vehicle: Vehicle | None = None, scenario: Scenario | None = None, *,
             isolator: str | None = None, user_function: str = "symbolic",
             isolator_model=None, quiet: bool = True, label: str = "") -> SimulationResult:
    """Run the Exudyn vehicle over a synthesised track.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default :meth:`Vehicle.load` (the paper's vehicle).
    scenario : Scenario, optional
        Speed, spectrum, seed, duration, step, scale (default :class:`Scenario`()).
    isolator : {"linear", "hslds"}, optional
        Absorber isolators (default: the vehicle file's).
    user_function : {"symbolic", "python"}
        HSLDS force law as compiled symbolic (default) or Python user function.
    isolator_model : object, optional
        A mount to use instead of the designed one (see :func:`build_exudyn_vehicle`).
    quiet : bool
        No progress (shown on stderr for runs of at least 1e5 steps: a bar on a terminal or
        in a notebook, a line every few seconds in a log).
    label : str
        Progress-bar label.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SnapThroughError
        An HSLDS support did not settle at its design point with a positive tangent.
    SimulationDivergedError
        The solver failed or the state became non-finite or absurd; ``exc.time_s`` is the
        simulated time, ``exc.partial_result`` the history up to there.
    RunInterrupted
        Ctrl-C during the integration (a ``KeyboardInterrupt``); ``exc.time_s`` and
        ``exc.partial_result`` as above, the partial result's ``failure`` says "interrupted".
    """
    vehicle = Vehicle.load() if vehicle is None else vehicle
    scenario = Scenario() if scenario is None else scenario
    started = time.perf_counter()
    inputs = track_inputs(vehicle, scenario)
    model = build_exudyn_vehicle(vehicle, isolator, user_function=user_function,
                                 isolator_model=isolator_model, wheelsets=scenario.wheelsets)
    interrupted = None
    try:
        model.solve_static()
        run = integrate_model(model, inputs, scenario.duration_s, scenario.dt_s, quiet=quiet,
                              label=label or f"simulate {scenario.duration_s:g} s")
    except RunInterrupted as exc:
        if getattr(exc, "record", None) is None:
            raise
        interrupted, run = exc, exc.record
    finally:
        model.close()
    result = SimulationResult(
        time_s=run.time_s, signals={**run.signals, **stop_force_signals(model, run.signals,
                                                                        scenario.dt_s)},
        fs_hz=1.0 / scenario.dt_s, scenario=scenario,
        vehicle_name=vehicle.name, isolator=model.isolator,
        vehicle=vehicle if isolator is None else vehicle.with_isolator(isolator),
        user_function=user_function if model.isolator == "hslds" else "built-in",
        wall_time_s=time.perf_counter() - started,
        integration_wall_time_s=run.wall_time_s, steps=run.steps,
        newton_iterations=run.newton_iterations, jacobian_updates=run.jacobian_updates,
        supports=[s.to_json() for s in model.supports],
        design=model.design.to_json() if model.design is not None else None,
        completed=not run.failure, failure=run.failure, interrupted=interrupted is not None,
        track_source=inputs.profile.source, profile=inputs.profile.info,
        events=inputs.event_schedule(),
        wheelset_contacts=[w.to_json() for w in model.wheelsets],
        warnings=[w for w in (scenario.time_step_warning,) if w])
    if interrupted is not None:
        interrupted.partial_result = result
        raise interrupted
    if run.failure:
        exc = SimulationDivergedError(f"diverged at t = {run.failure_time_s:.4g} s: "
                                      f"{run.failure}", run.failure_time_s)
        exc.partial_result = result
        raise exc
    return result


def stop_force_signals(model, signals: dict, dt_s: float) -> dict:
    """``isolator_<side>_stop_force`` (N): the stops' share of each HSLDS support's force,
    from its deflection history and the mounts' full-travel law (the stop damping from the
    deflection rate by central differences). Empty for supports without stops."""
    out = {}
    for support in model.supports:
        stops = getattr(support.isolator, "stops", None)
        side = support.name.split()[-1]
        u = signals.get(f"isolator_{side}_deflection")
        if stops is None or u is None:
            continue
        rate = np.gradient(u, dt_s) if stops.damped and u.size > 1 else np.zeros_like(u)
        out[f"isolator_{side}_stop_force"] = support.mounts * (
            stops.elastic_force(u) + stops.damping_force(u, rate))
    return out


@dataclass
class RunRecord:
    """What :func:`integrate_model` returns: the sensor histories and how the run went.

    Attributes
    ----------
    time_s : ndarray
        Sample times, s (every step from 0; cut before the first bad sample on failure).
    signals : dict of name -> ndarray
        Every sensor of the model (:data:`SIGNAL_UNITS`).
    steps : int
        Steps in the record.
    wall_time_s : float
        Wall time of the integration, s.
    newton_iterations, jacobian_updates : int
    failure : str
        "" or why the run failed (solver failure, non-finite or absurd state).
    failure_time_s : float or None
        Simulated time of the failure, s.
    """

    time_s: np.ndarray
    signals: dict
    steps: int
    wall_time_s: float
    newton_iterations: int = 0
    jacobian_updates: int = 0
    failure: str = ""
    failure_time_s: float | None = None


def integrate_model(model, inputs, duration_s: float, dt_s: float = 1e-3, *,
                    quiet: bool = True, label: str = "") -> RunRecord:
    """Integrate an assembled model in static equilibrium, driven by wheel inputs.

    Parameters
    ----------
    model : rail_mbs.mbs.build.ExudynVehicle
        After :meth:`~rail_mbs.mbs.build.ExudynVehicle.solve_static`. Not closed here.
    inputs : object
        The wheel inputs: ``evaluate(t) -> (z, zdot)`` with shapes (len(t), n_wheels) in m
        and m/s, and ``evaluate_scalar(t)`` for one time (like
        :class:`rail_mbs.track.profile.WheelInputs`); one column per wheel of the model.
    duration_s, dt_s : float
        Simulated time and fixed step, s.
    quiet : bool
        No progress bar.
    label : str
        Progress-bar label.

    Returns
    -------
    RunRecord
        Failures do not raise here: they are reported in ``failure`` with the record cut at
        the first bad sample.

    Raises
    ------
    RunInterrupted
        Ctrl-C during the integration: the solver is stopped at the next step and the record
        so far is attached as ``exc.record`` (its ``failure`` says "interrupted at t = ...").
    """
    exu = __import__("exudyn")
    if model.static_coordinates is None:
        raise InputError("integrate_model: solve the static equilibrium first (solve_static)")
    dt = float(dt_s)
    n_steps = max(1, int(round(float(duration_s) / dt)))
    if n_steps > MAX_STEPS:
        raise InputError(f"integrate_model: {n_steps} steps; at most {MAX_STEPS} are allowed")
    if (n_steps + 1) * len(model.sensors) > MAX_STORED_SAMPLES:
        raise InputError(f"integrate_model: duration {float(duration_s):g} s at a step of "
                         f"{dt:g} s stores {len(model.sensors)} channels x {n_steps + 1} "
                         f"samples; at most {MAX_STORED_SAMPLES} stored samples are allowed")
    variables, k, c = model.wheel_input_channels()
    n_wheels = len(variables)
    t_grid = np.arange(n_steps + 1) * dt
    z, zdot = inputs.evaluate(t_grid)
    z = np.asarray(z, dtype=float).reshape(n_steps + 1, -1)
    zdot = np.asarray(zdot, dtype=float).reshape(n_steps + 1, -1)
    if z.shape[1] != n_wheels:
        raise InputError(f"integrate_model: the inputs have {z.shape[1]} wheels, the model "
                         f"{n_wheels}")
    forces = np.zeros((n_steps + 1, 4))   # the variables' values per step (unused: 0)
    forces[:, :n_wheels] = z * k + zdot * c
    table = array.array("d", np.ascontiguousarray(forces).ravel().tobytes())
    monitor = _Monitor(model, model.static_coordinates, dt, n_steps, quiet, label)
    interrupt = _InterruptWatch()
    model.mbs.SetPreStepUserFunction(_pre_step_function(inputs, table, dt, n_steps, variables,
                                                        k, c, monitor, interrupt))
    settings = solver_settings(dt, n_steps * dt, newton_tolerance_n=model.newton_tolerance_n)
    failure = ""
    solve_start = time.perf_counter()
    try:
        with interrupt, monitor.bar:
            try:
                with quiet_console():
                    model.mbs.SolveDynamic(settings)
            except exu.SolverError as exc:
                failure = f"solver failed: {' '.join(str(exc).split())}"
            except Exception as exc:   # an error raised inside the pre-step function
                failure = f"{type(exc).__name__}: {exc}"
                if "KeyboardInterrupt" in failure:   # raised in a user function, e.g. by a
                    interrupt.requested = True       # signal handler other than ours
    finally:   # the input stops with the run: no pre-step function outside it
        model.mbs.SetPreStepUserFunction(0)
    wall = time.perf_counter() - solve_start
    solver = model.mbs.sys.get("dynamicSolver")
    it = solver.it if solver is not None else None
    failure_time = None
    if failure.startswith("solver failed") and solver is not None:
        detail = " ".join(str(solver.GetErrorString()).split())
        failure = (f"solver failed: {detail or 'no convergence'} (Newton residual "
                   f"{float(solver.conv.residual):.3g}); the state ran away or the step is "
                   "too large")
        failure_time = float(it.currentTime)
    if monitor.failure:
        failure, failure_time = monitor.failure, monitor.failure_time
    time_s, signals = _read_sensors(model)
    signals.update(_derived_channels(model, time_s.size, z, forces))
    if interrupt.requested:   # an interrupt, not a divergence: keep the steps done
        bad_index, _ = _first_bad_sample(signals)
        n_good = bad_index if bad_index is not None else time_s.size
        time_s = time_s[:n_good]
        signals = {name: values[:n_good] for name, values in signals.items()}
        reached = round(float(time_s[-1]), 9) if time_s.size else 0.0
        exc = RunInterrupted(reached)
        exc.record = RunRecord(
            time_s=time_s, signals=signals, steps=max(time_s.size - 1, 0), wall_time_s=wall,
            newton_iterations=int(it.newtonStepsCount) if it is not None else 0,
            jacobian_updates=int(it.newtonJacobiCount) if it is not None else 0,
            failure=str(exc), failure_time_s=reached)
        raise exc
    bad_index, bad_reason = _first_bad_sample(signals)
    if bad_index is not None and not failure:
        failure = bad_reason
    if not failure and time_s.size - 1 < n_steps:
        failure = f"the run stopped after {time_s.size - 1} of {n_steps} steps"
    if failure:
        n_good = bad_index if bad_index is not None else time_s.size
        if failure_time is None:
            failure_time = float(time_s[min(n_good, time_s.size - 1)]) if time_s.size else 0.0
        time_s = time_s[:n_good]
        signals = {name: values[:n_good] for name, values in signals.items()}
    return RunRecord(time_s=time_s, signals=signals, steps=max(time_s.size - 1, 0),
                     wall_time_s=wall,
                     newton_iterations=int(it.newtonStepsCount) if it is not None else 0,
                     jacobian_updates=int(it.newtonJacobiCount) if it is not None else 0,
                     failure=failure, failure_time_s=failure_time)


class _InterruptWatch:
    """Ctrl-C during ``SolveDynamic``: Exudyn swallows a KeyboardInterrupt raised inside a user
    function, so SIGINT only sets ``requested`` here and the pre-step function stops the
    solver at the next step. Installed in the main thread over Python's default handler only
    (a process that ignores SIGINT or handles it itself keeps its handler)."""

    def __init__(self):
        self.requested = False
        self._previous = None

    def _handler(self, signum, frame):
        self.requested = True

    def __enter__(self):
        if threading.current_thread() is threading.main_thread() \
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self._previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None
        return False


class _Monitor:
    """Progress bar and divergence watch, run from the pre-step function every 0.5 s."""

    def __init__(self, model, q_static, dt, n_steps, quiet, label):
        self.model = model
        self.q_static = np.asarray(q_static)
        self.every = max(1, int(round(_CHECK_INTERVAL_S / dt)))
        self.failure = ""
        self.failure_time = None
        # a quiet run inside a sweep that asks for nested progress shows it all the same
        show = (not quiet or nested_progress_wanted()) and n_steps >= _PROGRESS_MIN_STEPS
        # acceleration limit per ODE2 coordinate: the wheelsets' own, higher one
        self.acceleration_limit = np.full(self.q_static.size, ABSURD_ACCELERATION_M_S2)
        for ws in getattr(model, "wheelsets", ()):   # (a bare monitor has no model)
            self.acceleration_limit[model.mbs.GetNodeODE2Index(ws.node)] = \
                ABSURD_WHEELSET_ACCELERATION_M_S2
        self.bar = Progress(n_steps * dt, label or f"simulate {n_steps * dt:g} s",
                            quiet=not show)

    def check(self, t) -> bool:
        self.bar.update(t)
        data = self.model.mbs.systemData
        q = np.asarray(data.GetODE2Coordinates())
        a = np.asarray(data.GetODE2Coordinates_tt())
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(a))):
            self.failure = "the state is not finite (NaN or inf)"
        elif np.max(np.abs(q - self.q_static)) > ABSURD_DISPLACEMENT_M:
            self.failure = (f"a body moved {np.max(np.abs(q - self.q_static)):.3g} m from its "
                            f"static equilibrium (limit {ABSURD_DISPLACEMENT_M:g} m)")
        elif np.any(np.abs(a) > self.acceleration_limit):
            worst = int(np.argmax(np.abs(a) / self.acceleration_limit))
            self.failure = (f"an acceleration of {abs(a[worst]):.3g} m/s^2 (limit "
                            f"{self.acceleration_limit[worst]:g})")
        if self.failure:
            self.failure_time = float(t)
            return False
        return True


def _pre_step_function(inputs, table, dt, n_steps, variables, k, c, monitor, interrupt):
    """The per-step input: look the wheel inputs up (t = end of step), set the variables.

    ``table`` holds four values per step (unused wheels zero): ``k z + c ż`` of each wheel
    (:meth:`~rail_mbs.mbs.build.ExudynVehicle.wheel_input_channels`: the primary force input,
    or the rail height under a wheelset body); ``variables``, ``k``, ``c`` are the symbolic
    variables and gains of each wheel the model has, also for the off-grid fallback. Installed
    only for the time integration (:func:`integrate_model`), so the static solve never sees it.
    Returns False (the solver stops) on a failed check or once ``interrupt.requested``.
    """

    set_variable = __import__("exudyn").symbolic.variables.Set
    used = list(variables) + ["rail_mbs_unused_wheel_input"] * (4 - len(variables))
    v0, v1, v2, v3 = used
    inv_dt = 1.0 / dt
    tolerance = 1e-6
    every = monitor.every
    gains = list(zip(variables, (float(x) for x in k), (float(x) for x in c)))
    next_check = every

    def wheel_input_pre_step(mbs, t):
        nonlocal next_check
        if interrupt.requested:
            return False
        try:
            u = t * inv_dt
            n = int(u + 0.5)
            if abs(u - n) < tolerance and n <= n_steps:
                j = 4 * n
                set_variable(v0, table[j])
                set_variable(v1, table[j + 1])
                set_variable(v2, table[j + 2])
                set_variable(v3, table[j + 3])
            else:   # a reduced step: evaluate the track directly
                z, zd = inputs.evaluate_scalar(t)
                for (name, kw, cw), zi, zdi in zip(gains, z, zd):
                    set_variable(name, kw * zi + cw * zdi)
            if n >= next_check:
                next_check = n + every
                return monitor.check(t) and not interrupt.requested
            return True
        except KeyboardInterrupt:   # a handler that raises (not ours): stop, do not fail
            interrupt.requested = True
            return False

    return wheel_input_pre_step


def _read_sensors(model):
    time_s = None
    signals = {}
    for name in model.sensors:
        t, values = model.read_sensor(name)
        if time_s is None or t.size < time_s.size:
            time_s = t
        signals[name] = values
    if time_s is None:
        return np.zeros(0), {}
    n = time_s.size
    return (np.ascontiguousarray(time_s),
            {k: np.ascontiguousarray(v[:n]) for k, v in signals.items()})


def _rows(table: np.ndarray, n: int) -> np.ndarray:
    """``table`` (rows = time samples) cut or extended to ``n`` rows, the last row held."""
    if table.shape[0] >= n or table.shape[0] == 0:
        return table[:n]
    return np.concatenate([table, np.repeat(table[-1:], n - table.shape[0], axis=0)])


def _derived_channels(model, n: int, wheel_z, wheel_forces) -> dict:
    """Force-element, per-mount and wheel-input channels of :data:`HISTORY_CHANNEL_UNITS`.

    A primary element's Exudyn spring-damper runs from the ground under its axle, and the
    track enters as the load ``k_p z_w + c_p ż_w`` (the tabulated ``wheel_forces``), so the
    element's own force ``k_p (z − z_w) + c_p (ż − ż_w)`` is the connector's minus that load
    (with wheelset bodies the connector ends on the wheelset and is the element's force).
    The planar elements lump both sides of the vehicle: one side (secondary) or one axle box
    (primary) carries half; a support's mounts share its force equally (same compression).
    """
    out = {}
    # The tables hold one row per step of the nominal grid; the sensors may hold one sample
    # more (Exudyn's time accumulates round-off over long runs): hold the last row there.
    wheel_z, wheel_forces = (_rows(np.asarray(a), n) for a in (wheel_z, wheel_forces))
    for i in range(min(wheel_z.shape[1], 4)):
        out[f"wheel_{i + 1}_z"] = np.ascontiguousarray(wheel_z[:n, i])
    for ws in model.wheelsets:   # one wheel's Hertz force from the rail and wheelset heights
        name = f"wheelset_{ws.wheel + 1}_z"
        if name in model.sensors:
            _, rise = model.read_sensor(name)   # from the equilibrium, where z_w = -δ₀
            if rise.size >= n:
                compression = wheel_z[:n, ws.wheel] - (rise[:n] - ws.static_deflection_m)
                out[f"wheel_rail_w{ws.wheel + 1}_force"] = ws.wheel_force(compression)
    for element in model.element_list:
        if element.name not in model.element_force_sensors:
            continue
        t, connector_force = model.read_element_force(element.name)
        if t.size < n:
            continue
        connector_force = connector_force[:n]
        if element.stage == "primary":
            wheel = element.lower.wheel
            # upward on the bogie; a wheelset body carries the whole element force itself
            load = -connector_force if model.wheelsets else \
                wheel_forces[:n, wheel] - connector_force
            out[f"primary_w{wheel + 1}_axle_box_force"] = 0.5 * load
        elif element.stage == "secondary":
            side = element.name.split()[-1]
            out[f"secondary_{side}_side_force"] = -0.5 * connector_force   # upward on the car
    ab = model.vehicle.absorber if model.vehicle is not None else None
    for support in model.supports:
        side = support.name.split()[-1]
        whole = model.sensors.get(f"isolator_{side}_force")
        if whole is None:
            continue
        # a linear element lumps the vehicle's mounts of one support; HSLDS counts its own
        mounts = support.mounts if support.kind == "hslds" or ab is None else ab.mounts // 2
        _, force = model.read_sensor(f"isolator_{side}_force")
        if force.size >= n:
            out[f"isolator_{side}_mount_force"] = force[:n] / max(mounts, 1)
    return out


def _first_bad_sample(signals: dict):
    """Index and reason of the first non-finite or absurd sample, or (None, "")."""
    first, reason = None, ""
    for name, values in signals.items():
        bad = ~np.isfinite(values)
        why = "is not finite"
        if "acc" in name and not name.endswith("theta") and not name.endswith("pitch"):
            absurd = np.abs(values) > ABSURD_ACCELERATION_M_S2
            bad |= absurd
            why = f"is not finite or above {ABSURD_ACCELERATION_M_S2:g} m/s^2"
        idx = np.flatnonzero(bad)
        if idx.size and (first is None or idx[0] < first):
            first, reason = int(idx[0]), f"{name} {why}"
    return first, reason

