"""The assembled Exudyn vehicle and what describes it (docs/theory.md §7).

:class:`ExudynVehicle` wraps one ``exudyn.SystemContainer`` with the item indices of a model
built by :func:`rail_mbs.mbs.build.build_exudyn_vehicle`: its static solve, linearisation and
sensor read-out. Here too: the absorber supports (:class:`IsolatorSupport`) and wheelset
bodies (:class:`WheelsetContact`) it reports, the solver settings and Newton tolerances, and
the process-wide Exudyn symbolic vector through which the pre-step function drives the wheel
inputs (:func:`wheel_input_vector`).
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, SimulationDivergedError, SnapThroughError
from ..vehicle.definition import GRAVITY, Vehicle
from ..vehicle.elements import dof_slices, point_gradient

__all__ = [
    "ExudynVehicle",
    "IsolatorSupport",
    "WheelsetContact",
    "Sensor",
    "exudyn_module",
    "quiet_console",
    "solver_settings",
    "zero_wheel_forces",
    "longitudinal_stiffness",
    "LONGITUDINAL_FREQUENCY_HZ",
    "wheel_input_vector",
    "wheel_input_index",
    "WHEEL_INPUT_VECTOR",
    "USER_FUNCTION_KINDS",
    "NEWTON_ABSOLUTE_TOLERANCE",
    "WHEELSET_NEWTON_ABSOLUTE_TOLERANCE",
    "TRACK_NEWTON_ABSOLUTE_TOLERANCE",
    "STATIC_NEWTON_ABSOLUTE_TOLERANCE",
    "STATIC_POSITION_TOLERANCE_M",
    "WHEEL_FORCE_VARIABLES",
    "RAIL_HEIGHT_VARIABLES",
]

#: How the HSLDS force law is given to Exudyn: compiled symbolic expression or Python callback.
USER_FUNCTION_KINDS = ("symbolic", "python")
#: Newton absolute tolerance of the time integration (residual in N or N m). Forces here are up
#: to ~4e5 N, so Exudyn's default 1e-10 is below round-off; 1e-2 N (2.5e-8 of the largest
#: force, an acceleration error below 4e-6 m/s² on the lightest body) gives one Newton
#: iteration per step and changed the car-body accelerations by < 2e-8 m/s² against 1e-6 N.
NEWTON_ABSOLUTE_TOLERANCE = 1e-2
#: Newton absolute tolerance of the time integration with wheelset bodies, N. The Hertz
#: contacts make each step nonlinear (the modified Newton iteration contracts by ~1 % per
#: iteration on the wheelsets' coordinates), and 1e-2 N costs a third iteration per step for
#: nothing: 1 N is 1.4e-5 of a static wheel load and changed the car-body accelerations by
#: ~1e-8 m/s² and the wheel-rail forces by ~2 N (german-high, 300 km/h, against 1e-5 N).
WHEELSET_NEWTON_ABSOLUTE_TOLERANCE = 1.0
#: Newton absolute tolerance with wheelsets on a lumped track, N. The track masses add a stiff
#: mode (P1, ~410 Hz) the modified Newton iteration contracts slowly on: 1 N costs 2.7
#: iterations per step against 2.0 on the rigid track; 20 N (2.8e-4 of a static wheel load)
#: gives 2.1 and changed the car-body accelerations by 3e-6, the track forces by 5e-4 and the
#: raw wheel-rail forces (P1 ringing included) by 2e-3 of their RMS (german-high, 300 km/h,
#: 10 s, p2-reference, against 1e-3 N).
TRACK_NEWTON_ABSOLUTE_TOLERANCE = 20.0
#: Newton absolute tolerance of the static solve, N: tight, so the settled isolator
#: deflections can be checked to :data:`STATIC_POSITION_TOLERANCE_M`.
STATIC_NEWTON_ABSOLUTE_TOLERANCE = 1e-6
#: How far (m) a settled HSLDS support may be from the isolator module's static equilibrium.
STATIC_POSITION_TOLERANCE_M = 1e-6
#: Name of the Exudyn symbolic 4-vector holding the wheel inputs, front to back
#: (:func:`wheel_input_vector`): one ``SetVector`` call per step sets all four (measured 2-3x
#: cheaper than four ``symbolic.variables.Set`` calls, the largest Python cost of a step).
WHEEL_INPUT_VECTOR = "rail_mbs_wheel_inputs"
#: What entry i of the wheel-input vector holds in a model without wheelset bodies: the
#: wheel-input force k_p z_w + c_p ż_w (N), front to back (:func:`wheel_input_index`).
WHEEL_FORCE_VARIABLES = tuple(f"rail_mbs_wheel_force_{i + 1}" for i in range(4))
#: What entry i holds with wheelset bodies: the rail height under wheelset i (m), read by its
#: wheel-rail contact.
RAIL_HEIGHT_VARIABLES = tuple(f"rail_mbs_rail_height_{i + 1}" for i in range(4))
#: Frequency of each rigid body on the spring that holds its longitudinal coordinate, Hz
#: (:func:`longitudinal_stiffness`): far above every mode of the vertical model, so its
#: eigenvalue pairs are told apart exactly; low enough that it does not spoil the conditioning
#: of the eigenvalue problem (stiffness ratios ~1e4).
LONGITUDINAL_FREQUENCY_HZ = 2000.0
_WHEEL_INPUTS = []   # the one symbolic vector, made on first use (exudyn is imported lazily)


def exudyn_module():
    """The ``exudyn`` module, imported on first use (heavy; not every command needs it)."""
    import exudyn

    return exudyn


@contextlib.contextmanager
def quiet_console():
    """Silence Exudyn's console output (solver failure reports) inside the block."""
    config = exudyn_module().config
    before = config.printToConsole
    config.printToConsole = False
    try:
        yield
    finally:
        config.printToConsole = before


def solver_settings(dt_s: float = 1e-3, end_time_s: float = 1.0, spectral_radius: float = 0.9,
                    sensor_period_s: float | None = None,
                    newton_tolerance_n: float = NEWTON_ABSOLUTE_TOLERANCE):
    """``exudyn.SimulationSettings`` for this model: generalized-α, fixed step, silent.

    Parameters
    ----------
    dt_s : float
        Time step, s (default 1 ms: PSD error ~0.6 % up to 30 Hz, measured against a 0.1 ms reference).
    end_time_s : float
        End time of the dynamic run, s.
    spectral_radius : float
        Generalized-α spectral radius at infinite frequency (default 0.9).
    sensor_period_s : float, optional
        Sensor storage period, s; default every step.
    newton_tolerance_n : float
        Newton absolute tolerance of the time integration, N (default
        :data:`NEWTON_ABSOLUTE_TOLERANCE`; :data:`WHEELSET_NEWTON_ABSOLUTE_TOLERANCE` with
        wheelset bodies).

    Notes
    -----
    No solution file, verbose modes 0, Newton absolute tolerance
    :data:`NEWTON_ABSOLUTE_TOLERANCE` (dynamic) and :data:`STATIC_NEWTON_ABSOLUTE_TOLERANCE`
    (static), modified Newton (the Jacobian is
    refreshed only when convergence slows: one Jacobian per run for this model).
    """
    exu = exudyn_module()
    s = exu.SimulationSettings()
    s.timeIntegration.numberOfSteps = max(1, int(round(end_time_s / dt_s)))
    s.timeIntegration.endTime = s.timeIntegration.numberOfSteps * dt_s
    s.timeIntegration.generalizedAlpha.spectralRadius = float(spectral_radius)
    s.timeIntegration.verboseMode = 0
    s.timeIntegration.newton.useModifiedNewton = True
    s.timeIntegration.newton.absoluteTolerance = float(newton_tolerance_n)
    s.staticSolver.verboseMode = 0
    s.staticSolver.newton.absoluteTolerance = STATIC_NEWTON_ABSOLUTE_TOLERANCE
    s.solution.file.write = False
    s.solution.sensors.writePeriod = float(sensor_period_s or dt_s)
    return s


def longitudinal_stiffness(mass_kg: float) -> float:
    """Stiffness (N/m) of the spring holding a rigid body's longitudinal coordinate at 0:
    m (2π f_x)², f_x = :data:`LONGITUDINAL_FREQUENCY_HZ`."""
    return float(mass_kg) * (2.0 * math.pi * LONGITUDINAL_FREQUENCY_HZ) ** 2


def wheel_input_vector():
    """The process-wide Exudyn symbolic vector of the four wheel inputs (N or m, front to
    back; unused entries 0). Compiled user functions read entry i
    (:func:`wheel_input_index`; index it inside the recorded function, where the entry is
    recorded as a symbol, not read as a number); the pre-step function sets all four with one ``SetVector``
    call per step. A 4-vector: symbolic vectors of 8 or more floats crash Exudyn 1.13."""
    if not _WHEEL_INPUTS:
        _WHEEL_INPUTS.append(exudyn_module().symbolic.Vector(WHEEL_INPUT_VECTOR, [0.0] * 4))
    return _WHEEL_INPUTS[0]


def wheel_input_index(name: str) -> int:
    """The entry of :func:`wheel_input_vector` holding the wheel input ``name`` (one of
    :data:`WHEEL_FORCE_VARIABLES` or :data:`RAIL_HEIGHT_VARIABLES`)."""
    names = WHEEL_FORCE_VARIABLES if name in WHEEL_FORCE_VARIABLES else RAIL_HEIGHT_VARIABLES
    return names.index(name)


def zero_wheel_forces() -> None:
    """Set the wheel inputs (:func:`wheel_input_vector`: forces, N, or rail heights, m) to 0."""
    wheel_input_vector().SetVector([0.0] * 4)


@dataclass
class IsolatorSupport:
    """One equipment support of the Exudyn model (linear element or a set of HSLDS mounts).

    Attributes
    ----------
    name : str
        Element name, ``"<unit> front"`` or ``"<unit> rear"``, e.g. ``"absorber front"``.
    x_m : float
        Support position in the car-body and absorber frames, m.
    connector : int
        Exudyn object index of its ``CartesianSpringDamper``.
    kind : str
        ``"linear"`` or ``"hslds"``.
    mounts : int
        Mounts at this support (HSLDS), 1 for a linear element (which lumps them).
    static_load_n : float
        Static load of the support, N (m_i g / 2: a unit sits midway between its supports).
    isolator : object or None
        The :class:`rail_mbs.isolator.model.HSLDSIsolator` of one mount (HSLDS only).
    design_deflection_m : float
        u_eq, compression at the static equilibrium from the installed state, m.
    damping_n_s_per_m : float
        Viscous damping of the whole support, N s/m.
    static_deflection_m : float
        Compression found by the static solve, m (NaN before it).
    tangent_stiffness_n_per_m : float
        Support tangent stiffness at the solved equilibrium, N/m (NaN before it).
    working_interval_m : (float, float) or None
        Compression interval (m) over which one mount's tangent stays within ±20 % of its
        value at equilibrium (HSLDS only).
    unit : str
        Name of the equipment unit it carries.
    channel : str
        Prefix of its history channels (``<unit>_front``, the short form's
        ``isolator_front``: :func:`rail_mbs.mbs.equipment.support_channel`).
    unit_mounts : int
        Isolators of the whole unit (both supports), as in the vehicle file.
    """

    name: str
    x_m: float
    connector: int
    kind: str
    mounts: int
    static_load_n: float
    isolator: object = None
    design_deflection_m: float = math.nan
    damping_n_s_per_m: float = 0.0
    static_deflection_m: float = math.nan
    tangent_stiffness_n_per_m: float = math.nan
    working_interval_m: tuple | None = None
    unit: str = ""
    channel: str = ""
    unit_mounts: int = 0

    def to_json(self) -> dict:
        out = {"name": self.name, "unit": self.unit, "channel": self.channel,
               "x_m": self.x_m, "kind": self.kind, "mounts": self.mounts,
               "static_load_n": self.static_load_n,
               "design_deflection_m": self.design_deflection_m,
               "static_deflection_m": self.static_deflection_m,
               "tangent_stiffness_n_per_m": self.tangent_stiffness_n_per_m,
               "damping_n_s_per_m": self.damping_n_s_per_m}
        if self.working_interval_m is not None:
            out["working_interval_m"] = [float(v) for v in self.working_interval_m]
        stops = getattr(self.isolator, "stops", None)
        if stops is not None:
            out["stops"] = stops.to_json()   # per mount; the support has ``mounts`` of them
        return out


@dataclass
class WheelsetContact:
    """One wheelset of a model with wheelsets: a body on its two Hertzian wheel-rail contacts.

    Attributes
    ----------
    name : str
        ``"w1"`` … ``"w4"``, front to back.
    wheel : int
        Wheel index 0 … 3.
    x_m : float
        Axle position in the car-body frame, m.
    mass_kg : float
        Unsprung mass m_w, kg.
    contact_coefficient : float
        C_H of one wheel, N/m^1.5 (F = C_H δ^{3/2} per wheel, two wheels per wheelset).
    node, connector : int
        Exudyn node (its one coordinate is the height) and contact connector indices.
    static_wheel_load_n : float
        Load of one wheel on the rail at the static equilibrium, N (NaN before it).
    static_deflection_m : float
        Contact compression δ₀ at the static equilibrium, m (NaN before it).
    track_node, track_connector : int or None
        On a lumped track: the Exudyn node of the track mass under the wheelset (its one
        coordinate is the rail's height) and its spring-damper to ground; None on the rigid
        track.
    track : TrackStructure or None
        The lumped track under it (values per wheel; the wheelset stands on twice them).
    static_track_deflection_m : float
        How far the track mass sank under the static wheel load and its own weight, m.
    """

    name: str
    wheel: int
    x_m: float
    mass_kg: float
    contact_coefficient: float
    node: int
    connector: int
    static_wheel_load_n: float = math.nan
    static_deflection_m: float = math.nan
    track_node: int | None = None
    track_connector: int | None = None
    track: object = None
    static_track_deflection_m: float = 0.0

    def wheel_force(self, compression_m):
        """Hertz force of one wheel, N, for contact compression δ (m; ≤ 0: no contact)."""
        d = np.maximum(np.asarray(compression_m, dtype=float), 0.0)
        return self.contact_coefficient * d * np.sqrt(d)

    @property
    def contact_stiffness_n_per_m(self) -> float:
        """Tangent stiffness of one wheel's contact at the static equilibrium,
        dF/dδ = 3/2 C_H δ₀^{1/2}, N/m."""
        return 1.5 * self.contact_coefficient * math.sqrt(max(self.static_deflection_m, 0.0))

    def track_force(self, rail_height_m, rail_velocity_m_s):
        """The force one wheel puts into the lumped track beyond the track mass's own weight,
        N: ``−K_t y − C_t ẏ − M_t g``, y (m) and ẏ (m/s) the track mass's height from the
        unloaded track and its velocity (at rest: the static wheel load)."""
        t = self.track
        return -t.stiffness * np.asarray(rail_height_m) \
            - t.damping * np.asarray(rail_velocity_m_s) - t.mass * GRAVITY

    def to_json(self) -> dict:
        out = {"name": self.name, "x_m": self.x_m, "mass_kg": self.mass_kg,
               "contact_coefficient_n_per_m1_5": self.contact_coefficient,
               "static_wheel_load_n": self.static_wheel_load_n,
               "static_deflection_m": self.static_deflection_m,
               "contact_stiffness_n_per_m": self.contact_stiffness_n_per_m}
        if self.track is not None:
            out["static_track_deflection_m"] = self.static_track_deflection_m
        return out


@dataclass
class Sensor:
    index: int
    column: int        # column of GetSensorStoredData (0 = time)
    sign: float = 1.0
    subtract: float = 0.0   # static value removed (displacements from equilibrium)
    static_of: tuple | None = None   # (body, 1 | 2): node coordinate removed at equilibrium
    weights: tuple = ()     # if given: sum_j weights[j] * column (column + j)


@dataclass(eq=False)
class ExudynVehicle:
    """An assembled Exudyn model of a vehicle; use as a context manager (closes on exit).

    Build with :func:`build_exudyn_vehicle`. Holds the ``SystemContainer`` and the item
    indices; :meth:`close` calls ``SystemContainer.Reset()`` and drops every reference, so
    thousands of models in one process do not leak (symbolic user functions are not freed
    otherwise).

    Attributes
    ----------
    vehicle : Vehicle or None
        None for a model built from a plain body/element list (:func:`build_exudyn_system`).
    body_list, element_list : list
        The :class:`rail_mbs.vehicle.elements.Body` and :class:`rail_mbs.vehicle.elements.SpringDamper` items
        the model was built from (DOF order = body order).
    isolator : str
        ``"linear"`` or ``"hslds"`` when every unit carries that kind, ``"mixed"`` when they
        differ, ``"none"`` without equipment.
    user_function : str
        ``"symbolic"`` or ``"python"`` (HSLDS force law).
    supports : list of IsolatorSupport
        Equipment supports, unit after unit in file order, front first (empty without
        equipment).
    design : IsolatorDesign or None
        The HSLDS design of the absorber unit (:attr:`Vehicle.absorber`; None if a mount was
        passed in or for linear isolators).
    designs : dict
        Unit name -> HSLDS design of every unit whose mount was designed here.
    wheel_loads : list of (int, float, float)
        (load index, k, c) of the primary element of each wheelset, front to back (empty
        with wheelsets).
    wheelsets : list of WheelsetContact
        The wheelset bodies, front to back (empty: each wheelset follows the rail).
    track : TrackStructure or None
        The lumped track under the wheelsets (None: the rigid rail).
    """

    vehicle: Vehicle | None
    body_list: list
    element_list: list
    isolator: str
    user_function: str
    system_container: object
    mbs: object
    nodes: dict
    objects: dict
    supports: list
    wheel_loads: list
    design: object = None
    sensors: dict = field(default_factory=dict)
    connectors: dict = field(default_factory=dict)
    element_force_sensors: dict = field(default_factory=dict)
    static_coordinates: np.ndarray | None = None
    floor_nodes: dict = field(default_factory=dict)   # (body, x) -> floor node (flexible body)
    series_nodes: list = field(default_factory=list)  # three-element supports' massless nodes
    wheelsets: list = field(default_factory=list)
    track: object = None
    track_heights: np.ndarray | None = None   # the track masses' start heights, m (lumped)
    designs: dict = field(default_factory=dict)
    symbolic_functions: list = field(default_factory=list, repr=False)
    python_functions: list = field(default_factory=list, repr=False)

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """``SystemContainer.Reset()`` and drop the Exudyn references (idempotent)."""
        sc = self.system_container
        if sc is not None:
            try:
                zero_wheel_forces()
                sc.Reset()
            finally:
                self.system_container = None
                self.mbs = None
                self.symbolic_functions.clear()
                self.python_functions.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    @property
    def closed(self) -> bool:
        return self.system_container is None

    def _check_open(self):
        if self.closed:
            raise RuntimeError("this ExudynVehicle was closed (SystemContainer reset)")

    @property
    def newton_tolerance_n(self) -> float:
        """Newton absolute tolerance of this model's time integration, N."""
        if self.track is not None:
            return TRACK_NEWTON_ABSOLUTE_TOLERANCE
        return WHEELSET_NEWTON_ABSOLUTE_TOLERANCE if self.wheelsets \
            else NEWTON_ABSOLUTE_TOLERANCE

    def wheel_input_channels(self) -> tuple[tuple, np.ndarray, np.ndarray]:
        """How the track drives the model: ``(names, k, c)``, one entry per wheel, front to
        back. Each step entry i of :func:`wheel_input_vector` is set to ``k_i z_i + c_i ż_i``
        with z_i the rail height under wheel i: the primary force input (k_p, c_p of the
        element) when each wheelset follows the rail, the rail height itself (1, 0) for the
        contacts of wheelset bodies; ``names`` says which (:data:`WHEEL_FORCE_VARIABLES` or
        :data:`RAIL_HEIGHT_VARIABLES`)."""
        if self.wheelsets:
            n = len(self.wheelsets)
            return RAIL_HEIGHT_VARIABLES[:n], np.ones(n), np.zeros(n)
        k = np.array([kw for _, kw, _ in self.wheel_loads], dtype=float)
        c = np.array([cw for _, _, cw in self.wheel_loads], dtype=float)
        return WHEEL_FORCE_VARIABLES[:len(self.wheel_loads)], k, c

    # ------------------------------------------------------------------ statics
    def solve_static(self) -> np.ndarray:
        """Static equilibrium under gravity, track input off; verify the HSLDS supports.

        Returns
        -------
        ndarray
            ODE2 coordinates at equilibrium (displacements from the reference configuration,
            Exudyn order and units: m, rad with φ counter-clockwise).

        Raises
        ------
        SnapThroughError
            An HSLDS support settled away from the isolator's static equilibrium, or with a
            non-positive tangent stiffness there.
        rail_mbs.errors.SimulationDivergedError
            The static solver failed.
        """

        self._check_open()
        exu = exudyn_module()
        mbs = self.mbs
        zero_wheel_forces()   # no pre-step function drives them outside integrate_model
        settings = solver_settings()
        try:
            with quiet_console():
                mbs.SolveStatic(settings, updateInitialValues=True)
        except exu.SolverError as exc:
            raise SimulationDivergedError(
                f"static equilibrium not found ({exc}); check the suspension for a support "
                "without stiffness or an isolator that cannot carry its load", 0.0) from None
        q = np.array(mbs.systemData.GetODE2Coordinates())
        if not np.all(np.isfinite(q)):
            raise SimulationDivergedError("static equilibrium is not finite", 0.0)
        self.static_coordinates = q
        for ws in self.wheelsets:   # contact compression and wheel load at equilibrium
            y = float(np.ravel(mbs.GetNodeOutput(ws.node, exu.OutputVariableType.Coordinates))[0])
            if ws.track_node is not None:   # the rail sank with the track mass
                rail = float(np.ravel(mbs.GetNodeOutput(
                    ws.track_node, exu.OutputVariableType.Coordinates))[0])
                ws.static_track_deflection_m = -rail
                y -= rail
            ws.static_deflection_m = -y
            ws.static_wheel_load_n = float(ws.wheel_force(-y))
        for support in self.supports:
            u = float(mbs.GetObjectOutput(support.connector, exu.OutputVariableType.Displacement)[1])
            support.static_deflection_m = u
            if support.kind == "hslds":
                iso = support.isolator
                k = support.mounts * float(iso.tangent_stiffness(u))
                support.tangent_stiffness_n_per_m = k
                if abs(u - support.design_deflection_m) > STATIC_POSITION_TOLERANCE_M:
                    raise SnapThroughError(
                        f"{support.name}: the HSLDS mounts settled at u = {u * 1e3:.6g} mm, not "
                        f"at their static equilibrium u_eq = {support.design_deflection_m * 1e3:.6g}"
                        f" mm under {support.static_load_n / support.mounts:.6g} N per mount: the "
                        "force law has another equilibrium (snap-through)")
                if not k > 0.0:
                    raise SnapThroughError(
                        f"{support.name}: tangent stiffness {k:.6g} N/m at the static "
                        f"equilibrium u = {u * 1e3:.6g} mm is not positive: the absorber would "
                        "snap through")
        self._set_static_offsets()   # displacement sensors report from the equilibrium
        return q

    def _set_static_offsets(self):
        q = self.static_coordinates
        for sensor in self.sensors.values():
            if sensor.static_of is not None:
                body, coordinate = sensor.static_of
                i = self.mbs.GetNodeODE2Index(self.nodes[body]) + coordinate
                sensor.subtract = float(q[i]) * sensor.sign

    # ------------------------------------------------------------------ linearisation
    def coordinate_indices(self) -> list[int]:
        """Exudyn ODE2 indices of the project's rigid DOFs [z_b, θ_b, z_t1, ...] (y and φ per
        rigid body; z and θ of a flexible body's modal node)."""
        self._check_open()
        out = []
        for body in self.body_list:
            first = self.mbs.GetNodeODE2Index(self.nodes[body.name])
            out += [first, first + 1] if body.bending is not None else [first + 1, first + 2]
        return out

    def wheel_coordinate_indices(self) -> list[int]:
        """Exudyn ODE2 indices of the wheelset heights, then of the track masses' heights
        (lumped track), front to back: the DOFs ``z_w1 …`` and ``z_r1 …`` after the bodies'."""
        self._check_open()
        nodes = [ws.node for ws in self.wheelsets] + [ws.track_node for ws in self.wheelsets
                                                       if ws.track_node is not None]
        return [self.mbs.GetNodeODE2Index(node) for node in nodes]

    def wheel_dof_names(self) -> list[str]:
        """Names of :meth:`wheel_coordinate_indices`' DOFs: ``z_w{i}`` (wheelset bodies), then
        ``z_r{i}`` (the rail on a lumped track under wheelset i)."""
        names = [f"z_w{ws.wheel + 1}" for ws in self.wheelsets]
        names += [f"z_r{ws.wheel + 1}" for ws in self.wheelsets if ws.track_node is not None]
        return names

    def dof_transform(self) -> np.ndarray:
        """T with ``q_exudyn = T Z`` to first order: Exudyn ODE2 coordinates from the project's
        DOFs Z (public order, bending coordinates last).

        Rigid bodies: y = z, φ = −θ, x fixed (0). A flexible body's modal node is
        ``[z, θ, q…]`` itself; its floor nodes have x fixed and
        ``y = z − x θ + Σ φ_k(x) q_k``.
        """
        self._check_open()
        n_dof = sum(2 + b.n_bending for b in self.body_list)
        extra = self.wheel_coordinate_indices()
        T = np.zeros((self.mbs.systemData.ODE2Size(), n_dof + len(extra)))
        for j, index in enumerate(extra):   # wheelset and track heights: themselves
            T[index, n_dof + j] = 1.0
        for body, (iz, ith, iq) in zip(self.body_list, dof_slices(self.body_list).values()):
            first = self.mbs.GetNodeODE2Index(self.nodes[body.name])
            if body.bending is None:
                T[first + 1, iz], T[first + 2, ith] = 1.0, -1.0
            else:
                for j, dof in enumerate([iz, ith] + iq):
                    T[first + j, dof] = 1.0
        for (body, x), node in self.floor_nodes.items():
            T[self.mbs.GetNodeODE2Index(node) + 1] = point_gradient(self.body_list, body, x)
        return T

    def linearized_matrices(self):
        """M, C, K of the model linearised at its current initial state, in the project's DOFs.

        Uses ``ComputeLinearizedSystem`` (unprojected: the longitudinal coordinates, on their
        own springs and coupled to nothing, are dropped) and maps φ to θ = −φ; with a flexible
        body, the massless floor nodes are eliminated by ``Tᵀ A T`` (:meth:`dof_transform`). Call after
        :meth:`solve_static` for the equilibrium. Units: kg, kg m², N s/m, N/m, ...

        Returns
        -------
        M, C, K : ndarray, each (n_dof, n_dof)
        """
        self._check_open()
        if self.series_nodes:
            raise InputError("a three-element mount's series node is a first-order state: "
                             "take the modes from the linear engine (rail-mbs modes)")
        M, K, D = self.mbs.ComputeLinearizedSystem(solver_settings(),
                                                   projectIntoConstraintNullspace=False)
        if self.floor_nodes:   # massless floor nodes: eliminate them through their constraints
            T = self.dof_transform()
            return tuple(T.T @ np.asarray(A) @ T for A in (M, D, K))
        idx = self.coordinate_indices()
        extra = self.wheel_coordinate_indices()
        T = np.diag(np.r_[[1.0, -1.0] * (len(idx) // 2), np.ones(len(extra))])
        idx = idx + extra

        def pick(A):
            A = np.asarray(A)[np.ix_(idx, idx)]
            return T @ A @ T

        return pick(M), pick(D), pick(K)

    def complex_eigenvalues(self) -> np.ndarray:
        """Complex eigenvalues (1/s) of the constrained, damped system at the initial state.

        ``ComputeODE2Eigenvalues(computeComplexEigenvalues=True, useAbsoluteValues=False)``:
        projected onto the constraint null space, unsorted conjugate pairs (sorted here by
        imaginary part). The undamped pairs ±i 2π :data:`LONGITUDINAL_FREQUENCY_HZ` of the
        rigid bodies' longitudinal springs are dropped: the vertical model's eigenvalues.
        """
        self._check_open()
        values, _ = self.mbs.ComputeODE2Eigenvalues(solver_settings(),
                                                    computeComplexEigenvalues=True,
                                                    useAbsoluteValues=False)
        values = np.asarray(values, dtype=complex)
        omega_x = 2.0 * math.pi * LONGITUDINAL_FREQUENCY_HZ
        longitudinal = np.abs(np.abs(values) - omega_x) < 1e-6 * omega_x
        rigid = sum(1 for b in self.body_list if b.bending is None)
        if np.count_nonzero(longitudinal) != 2 * rigid:
            raise RuntimeError(
                f"eigenvalues: {np.count_nonzero(longitudinal)} at the longitudinal springs' "
                f"{LONGITUDINAL_FREQUENCY_HZ:g} Hz, expected {2 * rigid} (a mode of the model "
                "near that frequency)")
        values = values[~longitudinal]
        return values[np.argsort(values.imag, kind="stable")]

    # ------------------------------------------------------------------ output
    def read_sensor(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(time s, values) of a stored sensor, sign-mapped and relative to equilibrium."""
        sensor = self.sensors[name]
        data = np.asarray(self.mbs.GetSensorStoredData(sensor.index))
        if data.size == 0:
            return np.zeros(0), np.zeros(0)
        data = np.atleast_2d(data)
        if sensor.weights:   # a floor point of a flexible body: z - x theta + sum phi_k q_k
            columns = data[:, sensor.column:sensor.column + len(sensor.weights)]
            return data[:, 0].copy(), columns @ np.asarray(sensor.weights) - sensor.subtract
        return data[:, 0].copy(), sensor.sign * data[:, sensor.column] - sensor.subtract

    def read_element_force(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(time s, k e + c ė in N) of force element ``name``'s Exudyn spring-damper.

        e is the connector's elongation from the assembled configuration (upper minus lower
        point); for a wheel end the lower point is the ground under the axle, so the track
        input (applied as a separate load) is not in it.
        """
        data = np.asarray(self.mbs.GetSensorStoredData(self.element_force_sensors[name]))
        if data.size == 0:
            return np.zeros(0), np.zeros(0)
        data = np.atleast_2d(data)
        return data[:, 0].copy(), data[:, 2].copy()
