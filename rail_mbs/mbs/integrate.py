"""Time integration of an assembled Exudyn vehicle driven by wheel inputs (docs/theory.md §7).

:func:`integrate_model` tabulates the wheel inputs once on the time grid ``t_n = n dt``
(one vectorised :meth:`WheelInputs.evaluate`), installs the pre-step user function
(:func:`wheel_input_pre_step_function`), which Exudyn calls with t = the END of the step —
exact for the implicit integrator — and which writes the four values into the symbolic
wheel-input vector read by the wheel loads or contacts with one call
(:func:`rail_mbs.mbs.model.wheel_input_vector`); a step that falls off the
grid (the solver reduced it) falls back to :meth:`WheelInputs.evaluate_scalar`. The same
pre-step function, every 0.5 s of simulated time, updates the progress bar and checks that
the state is finite and not absurd (:class:`RunMonitor`); Ctrl-C stops the solver at the next
step (:class:`InterruptWatch`). After the run the sensors are read and the derived channels
(element forces, mount forces, wheel inputs, wheel-rail forces) computed; the record is cut at
the first bad sample (:class:`RunRecord`).

Output rate: the sensors may store every n-th step only (``output_stride``; Exudyn's sensor
write period), which saves their cost on the other steps. The force metrics still need every
step: the pre-step function then also records what they are computed from — the wheelsets'
heights (and the track masses'), the force into a lumped track and the deflection of each
support with stops — at the start of each step (:class:`StepRecorder`), and those channels come
out at both rates (``RunRecord.step_signals`` at every step).
"""

from __future__ import annotations

import signal
import threading
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, RunInterrupted
from ..progress import Progress, nested_progress_wanted
from ..scenario import MAX_STEPS
from .model import exudyn_module, quiet_console, solver_settings, wheel_input_vector

__all__ = [
    "integrate_model",
    "tabulate_wheel_inputs",
    "RunRecord",
    "RunMonitor",
    "StepRecorder",
    "InterruptWatch",
    "wheel_input_pre_step_function",
    "INPUT_ROWS_PER_CHUNK",
    "read_sensors",
    "derived_channels",
    "first_bad_sample",
    "held_rows",
    "wheel_rail_force",
    "stop_force_signals",
    "ABSURD_ACCELERATION_M_S2",
    "ABSURD_WHEELSET_ACCELERATION_M_S2",
    "ABSURD_DISPLACEMENT_M",
    "MAX_STORED_SAMPLES",
    "CHECK_INTERVAL_S",
    "PROGRESS_MIN_STEPS",
]

#: A body acceleration above this (m/s², ~100 g) means the integration has diverged.
ABSURD_ACCELERATION_M_S2 = 1.0e3
#: Wheelset bodies on a rigid rail take impacts (a wheel landing after a jump, a dipped
#: joint): their accelerations may reach hundreds of g; beyond this (m/s², ~2000 g) the
#: integration has diverged.
ABSURD_WHEELSET_ACCELERATION_M_S2 = 2.0e4
#: A body moving this far (m) from its static equilibrium means the integration has diverged.
ABSURD_DISPLACEMENT_M = 1.0
#: Most stored samples in one run, channels x (steps + 1), checked before the integration
#: against the model's own sensor channels; admits a 1200 s record at 1 ms of every sensor the
#: largest model has (wheelset bodies on a lumped track, HSLDS mounts; the long Welch and Monte
#: Carlo records): ~0.5 GB at most.
MAX_STORED_SAMPLES = 60_000_000
CHECK_INTERVAL_S = 0.5
PROGRESS_MIN_STEPS = 100_000   # a bar for runs of more than ~2 s wall time


def stop_force_signals(model, signals: dict, dt_s: float) -> dict:
    """``<unit>_<side>_stop_force`` (N; the short form's ``isolator_<side>_stop_force``): the
    stops' share of each HSLDS support's force, from its deflection history and the mounts'
    full-travel law (the stop damping from the deflection rate by central differences).
    Empty for supports without stops."""
    out = {}
    for support in model.supports:
        stops = getattr(support.isolator, "stops", None)
        u = signals.get(f"{support.channel}_deflection")
        if stops is None or u is None:
            continue
        rate = np.gradient(u, dt_s) if stops.damped and u.size > 1 else np.zeros_like(u)
        out[f"{support.channel}_stop_force"] = support.mounts * (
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
    output_stride : int
        Steps per stored sample (1: every step).
    step_signals : dict of name -> ndarray
        With ``output_stride`` > 1: the channels the force metrics need at every step
        (``wheel_rail_force_w<i>``, ``track_force_w<i>`` on a lumped track,
        ``<unit>_<side>_deflection``, the short form's ``isolator_<side>_deflection``, of
        supports with stops), from t = 0; empty otherwise (``signals`` hold every step).
    """

    time_s: np.ndarray
    signals: dict
    steps: int
    wall_time_s: float
    newton_iterations: int = 0
    jacobian_updates: int = 0
    failure: str = ""
    failure_time_s: float | None = None
    output_stride: int = 1
    step_signals: dict = field(default_factory=dict)


def integrate_model(model, inputs, duration_s: float, dt_s: float = 1e-3, *,
                    quiet: bool = True, label: str = "", output_stride: int = 1) -> RunRecord:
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
    output_stride : int
        Store the sensor channels every ``output_stride`` steps (1: every step); the force
        metrics' channels are kept at every step as well (``RunRecord.step_signals``).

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
    stride = max(1, int(output_stride))
    n_steps = _checked_steps(model, duration_s, dt_s, stride)
    dt = float(dt_s)
    _, k, c = model.wheel_input_channels()
    z, forces = tabulate_wheel_inputs(model, inputs, n_steps, dt)
    monitor = RunMonitor(model, model.static_coordinates, dt, n_steps, quiet, label)
    interrupt = InterruptWatch()
    recorder = StepRecorder(model, n_steps) if stride > 1 else None
    model.mbs.SetPreStepUserFunction(wheel_input_pre_step_function(
        inputs, forces, dt, n_steps, k, c, monitor, interrupt, recorder=recorder))
    settings = solver_settings(dt, n_steps * dt, newton_tolerance_n=model.newton_tolerance_n,
                               sensor_period_s=stride * dt)
    if model.series_nodes:   # massless series nodes: no initial accelerations to solve for
        settings.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
    solve_start = time.perf_counter()
    failure = _solve(model, settings, monitor, interrupt)
    wall = time.perf_counter() - solve_start
    failure, failure_time, it = _solver_outcome(model, failure, monitor)
    if recorder is not None and it is not None:   # the state after the last step done
        recorder.record(min(int(round(float(it.currentTime) / dt)), n_steps))
    time_s, signals = read_sensors(model)
    rows = np.rint(time_s / dt).astype(int) if stride > 1 else None   # the samples' steps
    signals.update(derived_channels(model, time_s.size, z, forces, rows))
    statistics = {"wall_time_s": wall,
                  "newton_iterations": int(it.newtonStepsCount) if it is not None else 0,
                  "jacobian_updates": int(it.newtonJacobiCount) if it is not None else 0,
                  "output_stride": stride,
                  "step_signals": {} if recorder is None else recorder.signals(model, z)}
    if interrupt.requested:   # an interrupt, not a divergence: keep the steps done
        raise _interrupted(time_s, signals, statistics, dt)
    return _cut_record(time_s, signals, n_steps, failure, failure_time, statistics, dt)


def _checked_steps(model, duration_s: float, dt_s: float, stride: int = 1) -> int:
    """The run's step count, after checking the model is in equilibrium and the run within
    :data:`MAX_STEPS` and :data:`MAX_STORED_SAMPLES` (``InputError`` otherwise)."""
    if model.static_coordinates is None:
        raise InputError("integrate_model: solve the static equilibrium first (solve_static)")
    dt = float(dt_s)
    n_steps = max(1, int(round(float(duration_s) / dt)))
    if n_steps > MAX_STEPS:
        raise InputError(f"integrate_model: {n_steps} steps; at most {MAX_STEPS} are allowed")
    # (a stride stores fewer sensor samples, and what the force metrics need at every step)
    stored = (n_steps // stride + 1) * len(model.sensors) + (
        StepRecorder.stored_values(model, n_steps) if stride > 1 else 0)
    if stored > MAX_STORED_SAMPLES:
        what = (f"{len(model.sensors)} channels x {n_steps + 1} samples" if stride == 1 else
                f"{stored} samples (channels every {stride} steps, the force metrics' state "
                "every step)")
        raise InputError(f"integrate_model: duration {float(duration_s):g} s at a step of "
                         f"{dt:g} s stores {what}; at most {MAX_STORED_SAMPLES} stored "
                         "samples are allowed")
    return n_steps


def tabulate_wheel_inputs(model, inputs, n_steps: int, dt: float):
    """The wheel inputs on the step grid ``t_n = n dt``, n = 0 … n_steps.

    Returns
    -------
    z : ndarray (n_steps + 1, n_wheels)
        Rail height under each wheel, m.
    forces : ndarray (n_steps + 1, 4)
        The values of the model's wheel-input variables, ``k z + c ż`` per wheel
        (:meth:`~rail_mbs.mbs.model.ExudynVehicle.wheel_input_channels`; unused wheels 0).
    """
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
    return z, forces


def _solve(model, settings, monitor, interrupt) -> str:
    """``SolveDynamic`` with the interrupt watch and progress bar on; "" or why it failed.
    The pre-step function is removed afterwards: the input stops with the run."""
    exu = exudyn_module()
    failure = ""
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
            if failure or interrupt.requested:   # a log says "stopped after", not "done"
                monitor.bar.close(complete=False)
    finally:   # the input stops with the run: no pre-step function outside it
        model.mbs.SetPreStepUserFunction(0)
    return failure


def _solver_outcome(model, failure: str, monitor):
    """(failure, failure time or None, the solver's iteration statistics or None): a solver
    failure with the solver's own account, a failed monitor check over it."""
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
    return failure, failure_time, it


def _steps_of(time_s, dt: float, stride: int) -> int:
    """Steps covered by a record of samples ``time_s`` stored every ``stride`` steps."""
    if stride == 1 or time_s.size == 0:
        return max(time_s.size - 1, 0)
    return int(round(float(time_s[-1]) / dt))


def _cut_step_signals(statistics: dict, time_s, dt: float) -> dict:
    """``statistics`` with its step signals cut to the steps the (cut) record covers."""
    n = _steps_of(time_s, dt, statistics["output_stride"]) + 1 if time_s.size else 0
    return statistics | {"step_signals": {name: values[:n] for name, values
                                          in statistics["step_signals"].items()}}


def _interrupted(time_s, signals: dict, statistics: dict, dt: float) -> RunInterrupted:
    """The ``RunInterrupted`` of a run stopped by Ctrl-C, the record of the good steps done
    attached as ``exc.record``."""
    bad_index, _ = first_bad_sample(signals)
    n_good = bad_index if bad_index is not None else time_s.size
    time_s = time_s[:n_good]
    signals = {name: values[:n_good] for name, values in signals.items()}
    reached = round(float(time_s[-1]), 9) if time_s.size else 0.0
    exc = RunInterrupted(reached)
    steps = _steps_of(time_s, dt, statistics["output_stride"])
    exc.record = RunRecord(time_s=time_s, signals=signals, steps=steps,
                           failure=str(exc), failure_time_s=reached,
                           **_cut_step_signals(statistics, time_s, dt))
    return exc


def _cut_record(time_s, signals: dict, n_steps: int, failure: str, failure_time,
                statistics: dict, dt: float) -> RunRecord:
    """The run's record; a failed run (solver, check, bad sample, missing steps) cut before
    its first bad sample, with the failure and its time."""
    bad_index, bad_reason = first_bad_sample(signals)
    if bad_index is not None and not failure:
        failure = bad_reason
    steps = _steps_of(time_s, dt, statistics["output_stride"])
    if not failure and steps < n_steps:
        failure = f"the run stopped after {steps} of {n_steps} steps"
    if failure:
        n_good = bad_index if bad_index is not None else time_s.size
        if failure_time is None:
            failure_time = float(time_s[min(n_good, time_s.size - 1)]) if time_s.size else 0.0
        time_s = time_s[:n_good]
        signals = {name: values[:n_good] for name, values in signals.items()}
        steps = _steps_of(time_s, dt, statistics["output_stride"])
    return RunRecord(time_s=time_s, signals=signals, steps=steps, failure=failure,
                     failure_time_s=failure_time, **_cut_step_signals(statistics, time_s, dt))


class InterruptWatch:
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


class RunMonitor:
    """Progress bar and divergence watch, run from the pre-step function every 0.5 s."""

    def __init__(self, model, q_static, dt, n_steps, quiet, label):
        self.model = model
        self.q_static = np.asarray(q_static)
        self.every = max(1, int(round(CHECK_INTERVAL_S / dt)))
        self.failure = ""
        self.failure_time = None
        # a quiet run inside a sweep that asks for nested progress shows it all the same
        show = (not quiet or nested_progress_wanted()) and n_steps >= PROGRESS_MIN_STEPS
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


#: Rows of the wheel-input table turned into Python lists at a time by the pre-step function
#: (one list per step is what ``SetVector`` takes fastest; lists of the whole table would
#: cost ~190 B per step).
INPUT_ROWS_PER_CHUNK = 4096


def wheel_input_pre_step_function(inputs, forces, dt, n_steps, k, c, monitor, interrupt, *,
                                  recorder=None):
    """The per-step input: look the wheel inputs up (t = end of step), set the vector.

    ``forces`` (n_steps + 1 rows of 4) holds ``k z + c ż`` of each wheel per step (unused
    wheels 0; :meth:`~rail_mbs.mbs.model.ExudynVehicle.wheel_input_channels`: the primary
    force input, or the rail height under a wheelset body); ``k``, ``c`` are the gains of each
    wheel the model has, for the off-grid fallback. One ``SetVector`` call per step writes the
    row into :func:`~rail_mbs.mbs.model.wheel_input_vector`; the rows are turned into lists
    :data:`INPUT_ROWS_PER_CHUNK` at a time. Installed only for the time integration
    (:func:`integrate_model`), so the static solve never sees it. Returns False (the solver
    stops) on a failed check or once ``interrupt.requested``. A ``recorder``
    (:class:`StepRecorder`) records the state the step starts from (that of step n − 1).
    """

    set_inputs = wheel_input_vector().SetVector
    forces = np.asarray(forces, dtype=float)
    inv_dt = 1.0 / dt
    tolerance = 1e-6
    every = monitor.every
    gains = [(float(kw), float(cw)) for kw, cw in zip(k, c)]
    unused = [0.0] * (4 - len(gains))
    next_check = every
    first, rows = 0, forces[:INPUT_ROWS_PER_CHUNK].tolist()
    record = recorder.record if recorder is not None else None

    def wheel_input_pre_step(mbs, t):
        nonlocal next_check, first, rows
        if interrupt.requested:
            return False
        try:
            u = t * inv_dt
            n = int(u + 0.5)
            i = n - first
            if abs(u - n) >= tolerance or n > n_steps:   # a reduced step: evaluate the track
                z, zd = inputs.evaluate_scalar(t)
                set_inputs([kw * zi + cw * zdi for (kw, cw), zi, zdi in zip(gains, z, zd)]
                           + unused)
            elif 0 <= i < len(rows):
                set_inputs(rows[i])
            else:   # the next chunk of the table
                first, rows = n, forces[n:n + INPUT_ROWS_PER_CHUNK].tolist()
                set_inputs(rows[0])
            if record is not None and abs(u - n) < tolerance and 0 < n <= n_steps:
                record(n - 1)
            if n >= next_check:
                next_check = n + every
                return monitor.check(t) and not interrupt.requested
            return True
        except KeyboardInterrupt:   # a handler that raises (not ours): stop, do not fail
            interrupt.requested = True
            return False

    return wheel_input_pre_step


class StepRecorder:
    """What the force metrics need at every step while the sensors store every n-th step:
    the wheelsets' and track masses' heights (ODE2 coordinates; on a lumped track their
    velocities too, from which the force into the track follows: one call per step instead of
    a connector output per wheelset) and the deflection of each absorber support with stops
    (its connector's output, as its sensor reads it).

    :meth:`record` (row) stores the current state as step ``row``; the pre-step function calls
    it at the start of each step (the state of the step before), :func:`integrate_model` once
    more after the last step. Steps never recorded (a reduced step) stay NaN.
    """

    def __init__(self, model, n_steps: int):
        exu = exudyn_module()
        mbs = model.mbs
        self.wheelsets = list(model.wheelsets)
        out = exu.OutputVariableType
        # the lumped tracks under the wheelsets: the force from the track mass's state
        self.tracks = [ws for ws in self.wheelsets if ws.track_node is not None
                       and f"track_force_w{ws.wheel + 1}" in model.sensors]
        # connector outputs: (channel, connector, output) with the channel's own sensor
        self.outputs = [(f"{s.channel}_deflection", s.connector,
                         out.Displacement) for s in model.supports
                        if getattr(s.isolator, "stops", None) is not None]
        # whole coordinate rows: one copy per step is cheaper than picking entries
        width = mbs.systemData.ODE2Size() if self.wheelsets else 0
        coordinates = np.full((n_steps + 1, width), np.nan)
        velocities = np.full((n_steps + 1, width if self.tracks else 0), np.nan)
        values = np.full((n_steps + 1, len(self.outputs)), np.nan)
        self.coordinates, self.velocities, self.values = coordinates, velocities, values
        get_coordinates = mbs.systemData.GetODE2Coordinates
        get_velocities = mbs.systemData.GetODE2Coordinates_t
        get_output = mbs.GetObjectOutput
        outputs = [(connector, kind) for _, connector, kind in self.outputs]
        wheelsets, tracks = bool(width), bool(self.tracks)

        def record(row: int) -> None:
            if wheelsets:
                coordinates[row] = get_coordinates()
            if tracks:
                velocities[row] = get_velocities()
            for j, (connector, kind) in enumerate(outputs):
                values[row, j] = get_output(connector, kind)[1]

        self.record = record

    @staticmethod
    def stored_values(model, n_steps: int) -> int:
        """Values a recorder of ``model`` holds over ``n_steps`` steps."""
        outputs = sum(1 for s in model.supports if getattr(s.isolator, "stops", None) is not None)
        tracks = any(ws.track_node is not None for ws in model.wheelsets)
        width = (model.mbs.systemData.ODE2Size() * (2 if tracks else 1) if model.wheelsets
                 else 0) + outputs
        return (n_steps + 1) * width

    def _node_channel(self, model, name: str, node):
        """Sensor ``name`` of a node coordinate at every step (its sign and static offset)."""
        sensor = model.sensors[name]
        column = model.mbs.GetNodeODE2Index(node) + sensor.column - 1
        return sensor.sign * self.coordinates[:, column] - sensor.subtract

    def signals(self, model, wheel_z) -> dict:
        """The channels at every step: ``wheel_rail_force_w<i>`` (N), ``track_force_w<i>``
        (N) on a lumped track and ``<unit>_<side>_deflection`` (m; the short form's
        ``isolator_<side>_deflection``) of supports with stops."""
        out = {}
        for j, (name, _, _) in enumerate(self.outputs):
            sensor = model.sensors[name]
            out[name] = sensor.sign * self.values[:, j] - sensor.subtract
        for ws in self.tracks:
            index = model.mbs.GetNodeODE2Index(ws.track_node)
            out[f"track_force_w{ws.wheel + 1}"] = ws.track_force(self.coordinates[:, index],
                                                                 self.velocities[:, index])
        for ws in self.wheelsets:
            name = f"wheelset_z_w{ws.wheel + 1}"
            if name not in model.sensors:
                continue
            rise = self._node_channel(model, name, ws.node)   # from the equilibrium
            if ws.track_node is not None:   # relative to the track mass under it
                rise = rise - self._node_channel(model, f"rail_z_w{ws.wheel + 1}",
                                                 ws.track_node)
            out[f"wheel_rail_force_w{ws.wheel + 1}"] = wheel_rail_force(
                ws, held_rows(np.asarray(wheel_z), rise.size)[:, ws.wheel], rise)
        return out


def wheel_rail_force(wheelset, rail_z, rise):
    """One wheel's Hertz force (N) from the rail height under it and the wheelset's rise from
    the equilibrium (m), where the rail is at 0 and the wheelset at −δ₀."""
    return wheelset.wheel_force(rail_z - (rise - wheelset.static_deflection_m))


def read_sensors(model):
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


def held_rows(table: np.ndarray, n: int) -> np.ndarray:
    """``table`` (rows = time samples) cut or extended to ``n`` rows, the last row held."""
    if table.shape[0] >= n or table.shape[0] == 0:
        return table[:n]
    return np.concatenate([table, np.repeat(table[-1:], n - table.shape[0], axis=0)])


def derived_channels(model, n: int, wheel_z, wheel_forces, rows=None) -> dict:
    """Force-element, per-mount and wheel-input channels of :data:`HISTORY_CHANNEL_UNITS`.

    A primary element's Exudyn spring-damper runs from the ground under its axle, and the
    track enters as the load ``k_p z_w + c_p ż_w`` (the tabulated ``wheel_forces``), so the
    element's own force ``k_p (z − z_w) + c_p (ż − ż_w)`` is the connector's minus that load
    (with wheelset bodies the connector ends on the wheelset and is the element's force).
    The planar elements lump both sides of the vehicle: one side (secondary) or one axle box
    (primary) carries half; a support's mounts share its force equally (same compression).
    ``rows``: the step of each sample when the sensors store every n-th step (None: every).
    Each equipment unit's ``<unit>_car_body_force`` is the sum of its two support forces: what
    it puts into the car body (N, downward on the body, m_i g at rest).
    """
    out = {}
    wheel_z, wheel_forces = np.asarray(wheel_z), np.asarray(wheel_forces)
    if rows is not None:   # the tables' rows of the stored samples
        rows = np.minimum(rows, wheel_z.shape[0] - 1)
        wheel_z, wheel_forces = wheel_z[rows], wheel_forces[rows]
    # The tables hold one row per step of the nominal grid; the sensors may hold one sample
    # more (Exudyn's time accumulates round-off over long runs): hold the last row there.
    wheel_z, wheel_forces = (held_rows(a, n) for a in (wheel_z, wheel_forces))
    for i in range(min(wheel_z.shape[1], 4)):
        out[f"track_input_z_w{i + 1}"] = np.ascontiguousarray(wheel_z[:n, i])
    for ws in model.wheelsets:   # one wheel's Hertz force from the rail and wheelset heights
        name = f"wheelset_z_w{ws.wheel + 1}"
        if name in model.sensors:
            _, rise = model.read_sensor(name)   # from the equilibrium, where z_w = -δ₀
            if ws.track_node is not None:   # relative to the track mass under it
                _, rail = model.read_sensor(f"rail_z_w{ws.wheel + 1}")
                rise = rise - rail if rail.size >= n else rise[:0]
            if rise.size >= n:
                out[f"wheel_rail_force_w{ws.wheel + 1}"] = wheel_rail_force(
                    ws, wheel_z[:n, ws.wheel], rise[:n])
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
    unit_force = {}
    for support in model.supports:
        whole = model.sensors.get(f"{support.channel}_force")
        if whole is None:
            continue
        # a linear element lumps the unit's mounts of one support; HSLDS counts its own
        mounts = support.mounts if support.kind == "hslds" else support.unit_mounts // 2
        _, force = model.read_sensor(f"{support.channel}_force")
        if force.size >= n:
            out[f"{support.channel}_mount_force"] = force[:n] / max(mounts, 1)
            unit_force[support.unit] = unit_force.get(support.unit, 0.0) + force[:n]
    for unit, force in unit_force.items():
        out[f"{unit}_car_body_force"] = force
    return out


def first_bad_sample(signals: dict):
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
