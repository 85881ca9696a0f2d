"""Time-domain runs of the Exudyn vehicle model on a synthesised track (docs/theory.md §7).

:func:`simulate` builds the model (:mod:`rail_mbs.mbs.build`), finds the static
equilibrium with the track input off, synthesises the track (:func:`track_inputs`,
:mod:`rail_mbs.track.profile`: seeded, faded in, the vehicle starts at rest on level track),
integrates with generalized-α at a fixed step (:func:`rail_mbs.mbs.integrate.integrate_model`)
and returns a :class:`rail_mbs.mbs.result.SimulationResult` with every sensor history. A run
that fails raises :class:`SimulationDivergedError` naming the time and cause, with the history
computed so far attached as ``exc.partial_result``.

Every run resets its ``SystemContainer`` (try/finally), so thousands of runs in one process do
not leak.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import ProfileError, RunInterrupted, SimulationDivergedError
from ..scenario import MAX_TIME_STEP_S, Scenario
from ..track.events import check_events_met
from ..track.profile import WheelInputs, level_profile, load_profile_csv, synthesize_profile
from ..track.spectra import load_spectrum
from ..units import kmh
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import BANDS_HZ
from .build import build_exudyn_vehicle
from .integrate import (ABSURD_ACCELERATION_M_S2, ABSURD_DISPLACEMENT_M, RunRecord,
                        integrate_model, stop_force_signals)
from .result import (DEFAULT_DISCARD_S, SETTLING_FRACTION, WHEEL_RAIL_METRICS,
                     SimulationResult)
from .run_folder import load_simulation
from .signals import HISTORY_CHANNEL_UNITS, OUTPUT_SIGNALS, SIGNAL_UNITS
from .track_forces import lowpassed_force_signals

# The result, its loader and the integrator live in rail_mbs.mbs.result and
# rail_mbs.mbs.integrate; their public names are re-exported here, where callers have always
# found them.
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
    "MAX_TIME_STEP_S",
]

#: Spectrum name for level track (no synthesised irregularity; events alone).
NO_SPECTRUM = "none"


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
        start = profile.chainage_start_m   # the leading wheelset's start, on the file's chainage
        check_events_met(scenario.events, start, start + travel, f"{scenario.profile}: events")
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
        The isolators of every equipment unit (default: each unit's own).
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
    vehicle = Vehicle.load(vehicle) if vehicle is None or isinstance(vehicle, str) else vehicle
    scenario = Scenario() if scenario is None else scenario
    if not isinstance(vehicle, Vehicle):
        raise TypeError(f"vehicle must be a Vehicle or a vehicle name, got "
                        f"{type(vehicle).__name__}")
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a Scenario (e.g. Scenario(speed_kmh=300.0)), got "
                        f"{type(scenario).__name__}")
    started = time.perf_counter()
    inputs = track_inputs(vehicle, scenario)
    model = build_exudyn_vehicle(vehicle, isolator, user_function=user_function,
                                 isolator_model=isolator_model, wheelsets=scenario.wheelsets,
                                 track_structure=scenario.track_structure)
    interrupted = None
    try:
        model.solve_static()
        run = integrate_model(model, inputs, scenario.duration_s, scenario.dt_s, quiet=quiet,
                              label=label or f"simulate {scenario.duration_s:g} s",
                              output_stride=scenario.output_stride)
    except RunInterrupted as exc:
        if getattr(exc, "record", None) is None:
            raise
        interrupted, run = exc, exc.record
    finally:
        model.close()
    stop_forces, step_signals = _stop_forces(model, run, scenario.dt_s)
    result = SimulationResult(
        time_s=run.time_s, signals={**run.signals, **stop_forces,
                                    **_lowpassed_forces(run, step_signals, scenario.dt_s)},
        step_signals=step_signals,
        fs_hz=1.0 / (run.output_stride * scenario.dt_s), scenario=scenario,
        vehicle_name=vehicle.name, isolator=model.isolator,
        vehicle=vehicle if isolator is None else vehicle.with_isolator(isolator),
        user_function=user_function if model.isolator == "hslds" else "built-in",
        wall_time_s=time.perf_counter() - started,
        integration_wall_time_s=run.wall_time_s, steps=run.steps,
        newton_iterations=run.newton_iterations, jacobian_updates=run.jacobian_updates,
        supports=[s.to_json() for s in model.supports],
        design=model.design.to_json() if model.design is not None else None,
        designs={} if vehicle.is_short_form else {name: design.to_json() for name, design
                                                  in model.designs.items()},
        completed=not run.failure, failure=run.failure, interrupted=interrupted is not None,
        track_source=inputs.profile.source, profile=inputs.profile.info,
        events=inputs.event_schedule(),
        wheelset_contacts=[w.to_json() for w in model.wheelsets],
        warnings=[w for w in (scenario.time_step_warning,) if w],
        track_structure=model.track.to_json() if model.track is not None else None)
    if interrupted is not None:
        interrupted.partial_result = result
        raise interrupted
    if run.failure:
        exc = SimulationDivergedError(f"diverged at t = {run.failure_time_s:.4g} s: "
                                      f"{run.failure}", run.failure_time_s)
        exc.partial_result = result
        raise exc
    return result


def _lowpassed_forces(run, step_signals: dict, dt_s: float) -> dict:
    """The low-passed wheel-rail and track forces (:func:`lowpassed_force_signals`), filtered
    at every step and taken at the record's samples (an output rate below the step rate)."""
    if not step_signals:
        return lowpassed_force_signals(run.signals, 1.0 / dt_s)
    full = lowpassed_force_signals(step_signals, 1.0 / dt_s)
    if not full:
        return {}
    n = next(iter(full.values())).size
    rows = np.minimum(np.rint(run.time_s / dt_s).astype(int), max(n - 1, 0))
    return {name: values[rows] for name, values in full.items()}


def _stop_forces(model, run, dt_s: float):
    """(the stop-force channels at the record's rate, the record's every-step channels with
    theirs): with an output rate below the step rate the stop forces come from the every-step
    deflections and the stored samples are theirs at the samples' steps."""
    if not run.step_signals:
        return stop_force_signals(model, run.signals, dt_s), {}
    step_signals = {**run.step_signals, **stop_force_signals(model, run.step_signals, dt_s)}
    n = next(iter(step_signals.values())).size
    rows = np.minimum(np.rint(run.time_s / dt_s).astype(int), max(n - 1, 0))
    return ({name: values[rows] for name, values in step_signals.items()
             if name.endswith("_stop_force")}, step_signals)
