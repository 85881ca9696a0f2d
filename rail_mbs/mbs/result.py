"""The result of one Exudyn run and its folder (docs/theory.md §7).

:class:`SimulationResult` holds the sensor histories of a run (:func:`rail_mbs.mbs.simulation.simulate`)
and how it was obtained, and derives what a run reports: Welch PSDs, ride indices, RMS and peak
accelerations, isolator travel, wheel-rail forces, settling after events, the ``summary.json``
document. :meth:`SimulationResult.save` writes a run folder and
:func:`rail_mbs.mbs.run_folder.load_simulation` reads it
back, array for array and field for field.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io import remove_files, save_npz, write_csv, write_json
from ..isolator.model import MountStops
from ..ride.indices import ride_indices, welch_psd
from ..ride.psd import CSV_HEADER, PSDResult, band_rms
from ..scenario import Scenario
from ..tables import markdown_table
from ..track.structure import TrackStructure
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import BANDS_HZ, OUTPUTS, POINTS
from .equipment import channel_of_support, equipment_motion
from .outcome import run_warnings, settling_note, track_label, track_spectrum
from .plots import plot_simulation
from .signals import OUTPUT_SIGNALS, SIGNAL_UNITS, signal_unit
from .sources import transmitted_force_amplitudes
from .track_forces import TRACK_FORCE_METRICS, track_force_metrics

__all__ = [
    "SimulationResult",
    "DEFAULT_DISCARD_S",
    "DEFAULT_SEGMENT_S",
    "SETTLING_FRACTION",
    "WHEEL_RAIL_METRICS",
    "PSD_CSV_MAX_HZ",
    "HISTORY_FORMAT",
    "STEP_PREFIX",
]

#: Run-in discarded before PSDs and ride indices, s (capped at a fifth of the record).
DEFAULT_DISCARD_S = 10.0
#: Welch segment, s (shortened to the record after the run-in where that is shorter).
DEFAULT_SEGMENT_S = 20.0
#: The car body has settled after the last event once its centre acceleration stays within
#: this fraction of its peak.
SETTLING_FRACTION = 0.05
#: The wheel-rail metrics of a run with wheelsets (:meth:`SimulationResult.wheel_rail`;
#: null in summary.json without them).
WHEEL_RAIL_METRICS = ("wheel_rail_force_max_n", "wheel_rail_force_min_n",
                      "dynamic_load_factor_max", "contact_loss_fraction", "contact_loss_time_s")
#: Highest frequency written to psd.csv, Hz.
PSD_CSV_MAX_HZ = 100.0
#: Prefix of the every-step channels in history.npz (:attr:`SimulationResult.step_signals`).
STEP_PREFIX = "step_rate:"
#: Version of the history.npz layout written by :meth:`SimulationResult.save`.
HISTORY_FORMAT = 1


@dataclass
class SimulationResult:
    """Sensor histories of one run and how it was obtained.

    Attributes
    ----------
    time_s : ndarray
        Sample times, s (from 0; every step, or every ``scenario.output_stride`` steps).
    signals : dict of name -> ndarray
        See :data:`SIGNAL_UNITS` for names and units.
    fs_hz : float
        Sampling frequency of ``signals``, Hz (1/dt, or the output rate).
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
        Equipment supports at equilibrium, unit by unit (:meth:`IsolatorSupport.to_json`).
    design : dict or None
        The HSLDS mount design of the absorber unit (:meth:`IsolatorDesign.to_json`).
    designs : dict
        Unit name -> HSLDS design of every designed unit (empty for the short form).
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
    track_structure : dict or None
        The track under the wheelsets (:meth:`rail_mbs.track.structure.TrackStructure.to_json`);
        None for a result that does not record it (the rigid track).
    step_signals : dict of name -> ndarray
        With an output rate below the step rate: the force metrics' channels at every step,
        from t = 0 (``wheel_rail_force_w<i>``, ``track_force_w<i>`` on a lumped track;
        ``<channel>_deflection`` and ``_stop_force`` of supports with stops), from which
        :meth:`wheel_rail`, :meth:`track_forces` and the stop metrics are computed; empty when
        ``signals`` hold every step.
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
    track_structure: dict | None = None
    step_signals: dict = field(default_factory=dict, repr=False)
    designs: dict = field(default_factory=dict)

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
    def real_time_factor(self) -> float:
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

    def _force_transient(self, name, discard_s):
        """(``name`` after :meth:`transient_start_s`, its sampling rate in Hz): from every
        step where :attr:`step_signals` hold it (an output rate below the step rate)."""
        if name not in self.step_signals:
            return self._transient(name, discard_s), self.fs_hz
        fs = 1.0 / self.scenario.dt_s
        start = int(round(self.transient_start_s(discard_s) * fs))
        return self.step_signals[name][start:], fs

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
                         spectrum=track_spectrum(self) or self.track_label,
                         label=f"Exudyn {self.isolator} (Welch)",
                         meta={"vehicle": self.vehicle_name,
                               "vehicle_digest": self.vehicle_digest, "discard_s": discard, "segment_s": float(segment_s),
                               "seed": self.scenario.seed, "scale": self.scenario.scale})

    def ride(self, discard_s: float | None = None, window_s: float = 5.0,
             missing_ok: bool = True) -> dict:
        """Ride indices at the car body centre, above the leading and the trailing bogie.

        Parameters
        ----------
        missing_ok : bool
            An index the record is too short for (the frequency-line Sperling and N_MV need
            one window after the run-in) is NaN with the reason in ``.missing``, not an
            error: the CLI's rule (default); False raises instead.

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

    def std(self, discard_s: float | None = None) -> dict:
        """Standard deviation of the five outputs after the run-in, m/s² (pitch rad/s²)."""
        out = {}
        for output, signal in OUTPUT_SIGNALS.items():
            x = self._after(signal, discard_s)
            out[output] = float(np.std(x)) if x.size else math.nan
        return out

    def isolator_motion(self, discard_s: float | None = None) -> list:
        """Per equipment support: deflection statistics after the run-in against its ranges.

        Returns
        -------
        list of dict
            ``name`` (``<unit> front``/``<unit> rear``), ``unit``, ``static_deflection_m`` (u
            at equilibrium), ``min_deflection_m``, ``max_deflection_m``, ``amplitude_m``
            (largest |u − u_static|), ``rms_m`` (of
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
            channel = channel_of_support(support)
            key = f"{channel}_deflection"
            if key not in self.signals:
                continue
            u = self._after(key, discard_s)
            u0 = support["static_deflection_m"]
            if u.size == 0:
                continue
            d = u - u0
            item = {"name": support["name"], "unit": support.get("unit", ""),
                    "kind": support["kind"],
                    "static_deflection_m": u0, "min_deflection_m": float(u.min()),
                    "max_deflection_m": float(u.max()),
                    "amplitude_m": float(np.max(np.abs(d))), "rms_m": float(np.std(d))}
            item.update(self._stop_metrics(channel, u0, discard_s, support.get("stops")))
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

    def _stop_metrics(self, channel: str, u0: float, discard_s, stops: dict | None = None) -> dict:
        """Transient travel and stop contact of one support after :meth:`transient_start_s`.

        ``travel_max_m``: largest |u − u_eq|, m. ``stop_contact_fraction``: time share with a
        non-zero stop force, or, for mounts with ``stops`` (:meth:`MountStops.to_json`, whose
        smooth contact law is never exactly zero), with u beyond either stop's clearance;
        ``stop_force_max_n``: the largest magnitude of the signal ``<channel>_stop_force``
        (the stops' share of the support force, N) where the model has stops, else 0 (a mount
        without stops never touches one); ``channel``: ``isolator_front``, ``<unit>_rear``...
        """
        u = self._transient(f"{channel}_deflection", discard_s)
        out = {"travel_max_m": float(np.max(np.abs(u - u0))) if u.size else math.nan,
               "stop_contact_fraction": 0.0, "stop_force_max_n": 0.0}
        name = f"{channel}_stop_force"
        if name in self.signals:
            f, _ = self._force_transient(name, discard_s)
            u, _ = self._force_transient(f"{channel}_deflection", discard_s)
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
        fs = self.fs_hz
        for ws in self.wheelset_contacts:
            f, fs = self._force_transient(f"wheel_rail_force_{ws['name']}", discard_s)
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
                        "contact_loss_time_s": float(np.count_nonzero(lost) / fs)})
        if not per:
            return {key: math.nan for key in WHEEL_RAIL_METRICS} | {"wheelsets": []}
        return {"wheel_rail_force_max_n": max(w["wheel_rail_force_max_n"] for w in per),
                "wheel_rail_force_min_n": min(w["wheel_rail_force_min_n"] for w in per),
                "dynamic_load_factor_max": max(w["dynamic_load_factor_max"] for w in per),
                "contact_loss_fraction": float(np.mean(lost_any)),
                "contact_loss_time_s": float(np.count_nonzero(lost_any) / fs),
                "wheelsets": per}

    def track_forces(self, discard_s: float | None = None) -> dict:
        """Low-passed wheel and track force peaks after :meth:`transient_start_s` and the P2
        formula (:func:`rail_mbs.mbs.track_forces.track_force_metrics`; all None without
        wheelsets)."""
        doc = self.track_structure or {}
        track = None if doc.get("kind", "rigid") == "rigid" else TrackStructure(
            name=doc["name"], kind=doc["kind"], mass=doc["mass_kg"],
            stiffness=doc["stiffness_n_per_m"], damping=doc["damping_n_s_per_m"])
        # from every step where the record keeps them (an output rate below the step rate)
        signals, fs = (self.step_signals, 1.0 / self.scenario.dt_s) if self.step_signals \
            else (self.signals, self.fs_hz)
        start = int(round(self.transient_start_s(discard_s) * fs))
        return track_force_metrics(signals, fs, start, self.wheelset_contacts,
                                   track, self.events, self.scenario.speed_kmh)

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
            "simulated_s_per_wall_s": self.real_time_factor,
            "real_time_factor": self.real_time_factor,
            "time_step_s": sc.dt_s,
            "output_rate_hz": self.fs_hz,
            "steps": self.steps,
            "newton_iterations": self.newton_iterations,
            "jacobian_updates": self.jacobian_updates,
            "speed_kmh": sc.speed_kmh,
            # a measured profile or level track has no spectrum or seed: null, not a default
            "spectrum": track_spectrum(self),
            "seed": None if track_spectrum(self) in (None, "none") else sc.seed,
            "track_label": self.track_label,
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
        rms = self.std(discard)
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
            out["sperling_lines"] = out["sperling_cubic"] = values("sperling_lines")  # (former)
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
        out["equipment"] = equipment_motion(self, discard)   # per unit
        # wheel-rail forces: null when each wheelset followed the rail (no contact modelled)
        out["wheelsets_modelled"] = bool(self.wheelset_contacts)
        wheel_rail = self.wheel_rail(discard)
        for key in WHEEL_RAIL_METRICS:
            out[key] = None if wheel_rail is None else _finite_or_none(wheel_rail[key])
        out["wheelset_contacts"] = [] if wheel_rail is None else wheel_rail["wheelsets"]
        out["track_structure"] = self.track_structure or {"name": "rigid", "kind": "rigid",
                                                          "sha256": ""}
        forces = self.track_forces(discard)
        for key in TRACK_FORCE_METRICS:
            out[key] = forces[key]
        out["force_lowpass"] = forces["lowpass"]
        out["warnings"] = run_warnings(self, discard)
        out["track"] = self.track_source
        if self.profile is not None:
            out["profile"] = self.profile
        out["events"] = self.events
        settling = self.settling()
        out["settling_time_s"] = None if settling is None else settling["time_s"]
        if settling is not None:
            out["settling"] = settling
        if out["settling_time_s"] is None:   # null says why
            out["settling_note"] = settling_note(settling)
        if self.design is not None:
            out["isolator_design"] = self.design
        sources = [u for u in self.vehicle.equipment if u.is_source] if self.vehicle else []
        if sources:   # units shaking the car body with their own harmonic force
            out["excitation"] = {u.name: {"amplitude_n": u.excitation_amplitude,
                                          "frequency_hz": u.excitation_frequency}
                                 for u in sources}
            out["transmitted_force_amplitude_n"] = transmitted_force_amplitudes(
                self.vehicle, self.time_s, self.signals, discard)
        out.update({"isolator_designs": self.designs} if self.designs else {})
        out["units"] = {**SIGNAL_UNITS, **{name: signal_unit(name) for name in self.signals}}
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
        ``result_json`` (everything else of the result, so :func:`~rail_mbs.mbs.run_folder.load_simulation` returns it
        exactly)."""
        names = ["time_s"] + list(self.signals)
        units = ["s"] + [signal_unit(name) for name in self.signals]
        out = {"time_s": self.time_s, **self.signals,
               "channels": np.array(names), "units": np.array(units),
               "result_json": np.array(json.dumps(self._metadata()))}
        if self.step_signals:   # the force metrics' channels at every step
            out["step_channels"] = np.array(list(self.step_signals))
            out.update({STEP_PREFIX + name: v for name, v in self.step_signals.items()})
        return out

    def _metadata(self) -> dict:
        out = {"format": HISTORY_FORMAT}
        for f in fields(self):
            if f.name in ("time_s", "signals", "step_signals"):
                continue
            value = getattr(self, f.name)
            out[f.name] = value.to_dict() if f.name == "scenario" else (
                value.to_dict() if f.name == "vehicle" and value is not None else value)
        return out

    @property
    def track_label(self) -> str:
        """What the wheels ran over, in words (:func:`rail_mbs.mbs.outcome.track_label`)."""
        return track_label(self)

    @property
    def label(self) -> str:
        """Vehicle and scenario in a few words, for legends: vehicle, isolator, km/h, track."""
        sc = self.scenario
        parts = [self.vehicle_name or "vehicle", _ISOLATOR_WORDS.get(self.isolator,
                                                                     self.isolator),
                 f"{sc.speed_kmh:g} km/h"]
        if sc.scale != 1.0:
            parts.append(f"x{sc.scale:g}")
        if sc.wheelsets:
            parts.append("wheelsets")
        parts.append(self.track_label)
        return ", ".join(p for p in parts if p)

    def plot(self, t_max: float | None = None):
        """Time histories and PSDs of the car-body points, isolator travel and force, bogies.

        Returns a matplotlib Figure (:func:`rail_mbs.mbs.plots.plot_simulation`).
        """

        return plot_simulation(self, t_max=t_max)

    def to_dict(self, discard_s: float | None = None, segment_s: float | None = None) -> dict:
        """The run's document (:meth:`summary`, as in ``summary.json``)."""
        return self.summary(discard_s, segment_s)

    to_json = to_dict   # its earlier name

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
        return markdown_table(["point", *keys], [[row["point"]] + [f"{row[k]:.4g}" for k in keys]
                                                 for row in rows]) + "\n"

    def band_rms(self, output: str, f_lo: float, f_hi: float, discard_s=None,
                 segment_s: float | None = None) -> float:
        """Band RMS of one output from its Welch PSD (units of the signal; the segment by
        default :meth:`default_segment_s`, so a record shorter than 20 s has one)."""
        psd = self.welch(discard_s, segment_s)
        return band_rms(psd.f_hz, psd.psd[output], f_lo, f_hi)


_ISOLATOR_WORDS = {"hslds": "HSLDS mounts", "linear": "linear mounts", "none": "no absorber"}


def _finite_or_none(value):
    """A float for JSON, None for NaN (an index the record is too short for)."""
    value = float(value)
    return value if math.isfinite(value) else None
