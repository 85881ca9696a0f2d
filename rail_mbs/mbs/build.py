"""Build the planar Exudyn multibody model of a vehicle from the element list (docs/theory.md §7).

One :class:`ExudynVehicle` wraps one ``exudyn.SystemContainer`` holding the vehicle:

* **Bodies**: every :class:`rail_mbs.vehicle.elements.Body` becomes a ``NodeRigidBody2D`` +
  ``ObjectRigidBody2D`` with reference coordinates ``[x_m, height_m, 0]``; its longitudinal
  coordinate is fixed to ground by a ``CoordinateConstraint``. Exudyn's planar rotation φ is
  counter-clockwise (x forward, y up), so the project's nose-down pitch is θ = −φ; a point at
  body-local x moves vertically by y + x sin φ ≈ z − x θ.
* **Flexible car body** (a :class:`rail_mbs.vehicle.elements.Body` with ``bending``): modal
  coordinates, as the linear model. One ``NodeGenericODE2`` holds ``[z, θ, q_1 … q_n]`` (m,
  rad nose-down, m) and one ``ObjectGenericODE2`` on it carries the constant diagonal mass
  ``diag(m_b, J_b, m_b …)``, stiffness ``diag(0, 0, m_b ω_k²)`` and damping
  ``diag(0, 0, 2 ζ_k m_b ω_k)``; gravity is a ``LoadCoordinate`` −m_b g on z. Every element
  end on the body gets a massless *floor node* (``NodePoint2D``) tied to the modal
  coordinates by one ``ObjectConnectorCoordinateVector`` with constant matrices:
  ``y_floor = z − x θ + Σ φ_k(x) q_k`` and x fixed (Exudyn's equation is
  ``A_1 q_1 − A_0 q_0 = offset`` with reference values included). The spring-dampers and
  HSLDS mounts attach to the floor node exactly as to a rigid body point, so forces act on
  the modes through the shapes. The kinematics are the small-angle ones of the linear model
  (the rigid car body uses the exact planar rotation; at the car body's pitch angles of
  ~1e-3 rad the two differ by ~1e-7 of the motion).
* **Force elements**: every :class:`rail_mbs.vehicle.elements.SpringDamper` becomes one built-in
  ``CartesianSpringDamper`` (stiffness and damping in y only) between body-point markers,
  ``markerNumbers = [lower, upper]`` and ``offset`` = the reference distance, so its
  displacement output is the element's elongation ``e = z_upper − z_lower`` from the
  assembled (reference) configuration and the force on the upper point is ``−(k e + c ė)``.
* **Wheel ends** (primary suspension): the lower marker is a ground point under the axle, and
  the track input enters as a load ``k_p z_w + c_p ż_w`` on the bogie's axle point. The
  spring-damper is linear, so this is exact:
  ``−k (z − z_w) − c (ż − ż_w) = −k z − c ż + (k z_w + c ż_w)``. It needs no extra
  coordinates. Each load's vector is a compiled symbolic user function ``[0, f_i, 0]`` that
  reads the Exudyn symbolic variable :data:`WHEEL_FORCE_VARIABLES` [i]; the pre-step function
  of :mod:`rail_mbs.mbs.simulation` sets the four variables once per step (measured ~3x cheaper
  than four ``SetLoadParameter`` calls). The variables are global to the process: they are
  zeroed when a model is built, before its static solve and when it is closed, and only the
  running model's pre-step function writes them (runs in one process are sequential).
* **HSLDS isolators** (``isolator="hslds"``): each absorber support (an element of stage
  ``"absorber"``) is replaced by ``mounts/2`` identical HSLDS mounts in parallel, designed by
  :func:`rail_mbs.isolator.model.design_isolator` with the target tangent
  ``absorber.stiffness_per_side / (mounts/2)`` per mount, so the tangent of the support at its
  static equilibrium equals the vehicle file's k_e. The mounts of one support sit at the same
  point of the planar model and see the same compression, so they are one
  ``CartesianSpringDamper`` whose spring force is ``(mounts/2) F(u) + c_e u̇``: F is
  :meth:`HSLDSIsolator.force_law` compiled into an Exudyn *symbolic* user function (C++ speed)
  or, with ``user_function="python"``, called as a Python user function (fallback, slower),
  and c_e the vehicle's absorber damping per support (c_e/(mounts/2) per mount, linear
  viscous). u is the elongation defined above: the mount's compression from its installed
  state, the configuration in which the model is assembled.
* **Wheelsets** (``wheelsets=True``): each wheel end becomes a wheelset body, a ``Node1D`` +
  ``ObjectMass1D`` of the unsprung mass m_w at the axle whose one coordinate is its height (the
  mass's local axis turned to the vertical: no longitudinal coordinate), on which the primary
  element ends. The wheelset stands on the rail through one ``CartesianSpringDamper``
  whose compiled symbolic spring force is the two wheels' Hertz contact
  ``2 C_H max(δ, 0)^{3/2}``, δ = z_r − z_w the contact compression (the rail height z_r under
  the wheelset from the symbolic variable :data:`RAIL_HEIGHT_VARIABLES` [i], set once per step
  by the pre-step function; z_w the wheelset's height from the reference, where the contact
  just touches). The force is zero once the wheel lifts off (contact lost) and C¹ at touch-down
  (dF/dδ ∝ δ^{1/2} → 0), so Newton converges through it. The primary element is then a plain
  built-in spring-damper between bogie and wheelset, and no wheel-input load is applied.
* **Gravity**: ``LoadMassProportional`` on every body (and wheelset).

Static equilibrium (:meth:`ExudynVehicle.solve_static`): the initial state is set to the
exact equilibrium of the small-angle equations (linear model with each HSLDS support replaced
by its secant stiffness ``(m_e g/2)/u_eq``, which carries the same force there), then
``SolveStatic(updateInitialValues=True)`` runs with the track input off. Every HSLDS support
must then sit at the isolator's own ``static_equilibrium`` and have a positive tangent there,
else :class:`rail_mbs.errors.SnapThroughError`.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field

import numpy as np

from ..checks import check_choice
from ..errors import InputError, SimulationDivergedError, SnapThroughError
from ..isolator.design import design_hslds_mounts
from ..vehicle.definition import GRAVITY, ISOLATOR_KINDS, Vehicle
from ..vehicle.elements import bodies, dof_slices, force_elements, point_gradient
from ..vehicle.outputs import POINT_SIDES

__all__ = [
    "ExudynVehicle",
    "IsolatorSupport",
    "build_exudyn_vehicle",
    "build_exudyn_system",
    "small_angle_equilibrium",
    "static_wheel_loads",
    "static_contact_deflections",
    "zero_wheel_forces",
    "quiet_console",
    "design_hslds_mounts",
    "solver_settings",
    "USER_FUNCTION_KINDS",
    "NEWTON_ABSOLUTE_TOLERANCE",
    "WHEELSET_NEWTON_ABSOLUTE_TOLERANCE",
    "STATIC_POSITION_TOLERANCE_M",
    "WHEEL_FORCE_VARIABLES",
    "RAIL_HEIGHT_VARIABLES",
    "WheelsetContact",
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
#: Newton absolute tolerance of the static solve, N: tight, so the settled isolator
#: deflections can be checked to :data:`STATIC_POSITION_TOLERANCE_M`.
STATIC_NEWTON_ABSOLUTE_TOLERANCE = 1e-6
#: How far (m) a settled HSLDS support may be from the isolator module's static equilibrium.
STATIC_POSITION_TOLERANCE_M = 1e-6
#: Exudyn symbolic variables holding the wheel-input force k_p z_w + c_p ż_w (N), front to back.
WHEEL_FORCE_VARIABLES = tuple(f"rail_mbs_wheel_force_{i + 1}" for i in range(4))
#: Exudyn symbolic variables holding the rail height under each wheelset (m), front to back,
#: read by the wheel-rail contacts of a model with wheelsets.
RAIL_HEIGHT_VARIABLES = tuple(f"rail_mbs_rail_height_{i + 1}" for i in range(4))

# Output sensors (name -> what); units: m/s^2, rad/s^2, m, rad, N.


def _exudyn():
    import exudyn

    return exudyn


@contextlib.contextmanager
def quiet_console():
    """Silence Exudyn's console output (solver failure reports) inside the block."""
    config = _exudyn().config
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
    exu = _exudyn()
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


@dataclass
class IsolatorSupport:
    """One absorber support of the Exudyn model (linear element or a set of HSLDS mounts).

    Attributes
    ----------
    name : str
        Element name, e.g. ``"absorber front"``.
    x_m : float
        Support position in the car-body and absorber frames, m.
    connector : int
        Exudyn object index of its ``CartesianSpringDamper``.
    kind : str
        ``"linear"`` or ``"hslds"``.
    mounts : int
        Mounts at this support (HSLDS), 1 for a linear element (which lumps them).
    static_load_n : float
        Static load of the support, N (m_e g / 2 for the symmetric absorber).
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

    def to_json(self) -> dict:
        out = {"name": self.name, "x_m": self.x_m, "kind": self.kind, "mounts": self.mounts,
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

    def wheel_force(self, compression_m):
        """Hertz force of one wheel, N, for contact compression δ (m; ≤ 0: no contact)."""
        d = np.maximum(np.asarray(compression_m, dtype=float), 0.0)
        return self.contact_coefficient * d * np.sqrt(d)

    @property
    def contact_stiffness_n_per_m(self) -> float:
        """Tangent stiffness of one wheel's contact at the static equilibrium,
        dF/dδ = 3/2 C_H δ₀^{1/2}, N/m."""
        return 1.5 * self.contact_coefficient * math.sqrt(max(self.static_deflection_m, 0.0))

    def to_json(self) -> dict:
        return {"name": self.name, "x_m": self.x_m, "mass_kg": self.mass_kg,
                "contact_coefficient_n_per_m1_5": self.contact_coefficient,
                "static_wheel_load_n": self.static_wheel_load_n,
                "static_deflection_m": self.static_deflection_m,
                "contact_stiffness_n_per_m": self.contact_stiffness_n_per_m}


@dataclass
class _Sensor:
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
        ``"linear"`` or ``"hslds"`` (``"none"`` without absorber).
    user_function : str
        ``"symbolic"`` or ``"python"`` (HSLDS force law).
    supports : list of IsolatorSupport
        Absorber supports, front first (empty without absorber).
    design : IsolatorDesign or None
        The HSLDS design used (None if an isolator was passed in or for linear isolators).
    wheel_loads : list of (int, float, float)
        (load index, k, c) of the primary element of each wheelset, front to back (empty
        with wheelsets).
    wheelsets : list of WheelsetContact
        The wheelset bodies, front to back (empty: each wheelset follows the rail).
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
    wheelsets: list = field(default_factory=list)
    _symbolic: list = field(default_factory=list, repr=False)
    _python_functions: list = field(default_factory=list, repr=False)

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
                self._symbolic.clear()
                self._python_functions.clear()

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
        return WHEELSET_NEWTON_ABSOLUTE_TOLERANCE if self.wheelsets \
            else NEWTON_ABSOLUTE_TOLERANCE

    def wheel_input_channels(self) -> tuple[tuple, np.ndarray, np.ndarray]:
        """How the track drives the model: ``(variables, k, c)``, one entry per wheel, front
        to back. Each step variable i is set to ``k_i z_i + c_i ż_i`` with z_i the rail height
        under wheel i: the primary force input (k_p, c_p of the element) when each wheelset
        follows the rail, the rail height itself (1, 0) for the contacts of wheelset bodies."""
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
        exu = _exudyn()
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

    def dof_transform(self) -> np.ndarray:
        """T with ``q_exudyn = T Z`` to first order: Exudyn ODE2 coordinates from the project's
        DOFs Z (public order, bending coordinates last).

        Rigid bodies: y = z, φ = −θ, x fixed (0). A flexible body's modal node is
        ``[z, θ, q…]`` itself; its floor nodes have x fixed and
        ``y = z − x θ + Σ φ_k(x) q_k``.
        """
        self._check_open()
        n_dof = sum(2 + b.n_bending for b in self.body_list)
        T = np.zeros((self.mbs.systemData.ODE2Size(), n_dof))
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

        Uses ``ComputeLinearizedSystem`` (unprojected: the constrained longitudinal coordinates
        carry mass only and are dropped) and maps φ to θ = −φ; with a flexible body, the
        massless floor nodes are eliminated by ``Tᵀ A T`` (:meth:`dof_transform`). Call after
        :meth:`solve_static` for the equilibrium. Units: kg, kg m², N s/m, N/m, ...

        Returns
        -------
        M, C, K : ndarray, each (n_dof, n_dof)
        """
        self._check_open()
        M, K, D = self.mbs.ComputeLinearizedSystem(solver_settings(),
                                                   projectIntoConstraintNullspace=False)
        if self.floor_nodes:   # massless floor nodes: eliminate them through their constraints
            T = self.dof_transform()
            return tuple(T.T @ np.asarray(A) @ T for A in (M, D, K))
        idx = self.coordinate_indices()
        sign = np.array([1.0, -1.0] * (len(idx) // 2))
        T = np.diag(sign)

        def pick(A):
            A = np.asarray(A)[np.ix_(idx, idx)]
            return T @ A @ T

        return pick(M), pick(D), pick(K)

    def complex_eigenvalues(self) -> np.ndarray:
        """Complex eigenvalues (1/s) of the constrained, damped system at the initial state.

        ``ComputeODE2Eigenvalues(computeComplexEigenvalues=True, useAbsoluteValues=False)``:
        projected onto the constraint null space, unsorted conjugate pairs (sorted here by
        imaginary part). Includes the pairs of the longitudinal coordinates only if they were
        free (they are not).
        """
        self._check_open()
        values, _ = self.mbs.ComputeODE2Eigenvalues(solver_settings(),
                                                    computeComplexEigenvalues=True,
                                                    useAbsoluteValues=False)
        values = np.asarray(values, dtype=complex)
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


def build_exudyn_vehicle(vehicle: Vehicle, isolator: str | None = None, *,
                         user_function: str = "symbolic", isolator_model=None,
                         with_sensors: bool = True, wheelsets: bool = False) -> ExudynVehicle:
    """Assemble the Exudyn model of ``vehicle`` (not yet in static equilibrium).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle definition; its element list drives the model.
    isolator : {"linear", "hslds"}, optional
        Absorber isolators; default the vehicle file's ``absorber.isolator``. Ignored without
        an absorber.
    user_function : {"symbolic", "python"}
        How the HSLDS force law runs: compiled symbolic user function (default) or a Python
        callback (fallback; ~1.5x slower).
    isolator_model : object, optional
        Use this mount instead of designing one: anything with ``force_law(u)`` (plain
        arithmetic), ``tangent_stiffness(u)`` and ``static_equilibrium(load_n)`` like
        :class:`rail_mbs.isolator.model.HSLDSIsolator`. Implies ``isolator="hslds"``.
    with_sensors : bool
        Add the output sensors (car body, absorber, supports); off for modal analysis.
    wheelsets : bool
        Wheelsets as bodies (``vehicle.wheelset``: unsprung mass, Hertz coefficient) on
        nonlinear wheel-rail contacts; default False: each wheelset follows the rail.

    Returns
    -------
    ExudynVehicle
        Call :meth:`ExudynVehicle.solve_static` next; close it (or use ``with``) when done.

    Raises
    ------
    InputError
        Unknown isolator or user-function kind.
    rail_mbs.errors.IsolatorDesignError
        No HSLDS mount meets the vehicle's absorber stiffness.
    """
    if isolator_model is not None:
        isolator = "hslds"
    kind = isolator or (vehicle.absorber.isolator if vehicle.absorber is not None else "linear")
    check_choice("isolator", kind, ISOLATOR_KINDS)
    check_choice("user_function", user_function, USER_FUNCTION_KINDS)
    if vehicle.absorber is None:
        kind = "none"

    design = None
    mount = None
    if kind == "hslds":
        if isolator_model is None:
            design = design_hslds_mounts(vehicle)
            mount = design.isolator
        else:
            mount = isolator_model

    return _build(bodies(vehicle), force_elements(vehicle), vehicle=vehicle, isolator=kind,
                  user_function=user_function, mount=mount, design=design,
                  with_sensors=with_sensors, wheelsets=bool(wheelsets))


def build_exudyn_system(body_list, element_list, *, with_sensors: bool = True) -> ExudynVehicle:
    """Assemble an Exudyn model from a plain body and element list (no vehicle, no HSLDS).

    The same construction as :func:`build_exudyn_vehicle` — planar rigid bodies with x fixed,
    a built-in ``CartesianSpringDamper`` per element, wheel ends driven by loads
    ``k z_w + c ż_w`` — for test rigs such as a single body on springs to driven wheel
    points. Wheel indices must be 0 … 3. With sensors, a body named ``"car_body"`` gets the
    centre acceleration and its coordinate accelerations.

    Parameters
    ----------
    body_list : list of rail_mbs.vehicle.elements.Body
    element_list : list of rail_mbs.vehicle.elements.SpringDamper
        No element of stage ``"absorber"`` is treated specially here.
    with_sensors : bool

    Returns
    -------
    ExudynVehicle
    """
    return _build(list(body_list), list(element_list), vehicle=None, isolator="none",
                  user_function="symbolic", mount=None, design=None, with_sensors=with_sensors)


def _build(body_list, element_list, *, vehicle, isolator, user_function, mount, design,
           with_sensors, wheelsets=False) -> ExudynVehicle:
    exu = _exudyn()
    from exudyn import itemInterface as ii

    zero_wheel_forces()   # also creates the variables the wheel loads read
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    model = ExudynVehicle(vehicle=vehicle, body_list=body_list, element_list=element_list,
                          isolator=isolator, user_function=user_function,
                          system_container=sc, mbs=mbs, nodes={}, objects={}, supports=[],
                          wheel_loads=[], design=design)
    try:
        _assemble(model, ii, exu, mount, with_sensors, wheelsets)
    except BaseException:
        model.close()
        raise
    return model


def _assemble(model: ExudynVehicle, ii, exu, mount, with_sensors: bool,
              wheelsets: bool = False) -> None:
    vehicle, mbs = model.vehicle, model.mbs
    ground = mbs.AddObject(ii.ObjectGround())
    ground_node = mbs.AddNode(ii.NodePointGround())
    ground_x = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))
    body_list = model.body_list
    reference = {}
    initial = small_angle_equilibrium(model.body_list, model.element_list, vehicle, mount)
    wheel_heights = None
    if wheelsets:   # start from the equilibrium on the compressed contacts
        if vehicle is None:
            raise InputError("wheelsets need a vehicle (its wheelset data)")
        wheel_heights = -static_contact_deflections(model.body_list, model.element_list,
                                                    initial, vehicle.wheelset)
        initial = small_angle_equilibrium(model.body_list, model.element_list, vehicle, mount,
                                          wheel_z=wheel_heights)
    slices = dof_slices(body_list)
    for i, body in enumerate(body_list):
        z0, theta0 = initial[2 * i], initial[2 * i + 1]
        if body.bending is not None:
            _add_modal_body(model, ii, body, initial[[2 * i, 2 * i + 1] + slices[body.name][2]])
            reference[body.name] = (body.x_m, body.height_m)
            continue
        node = mbs.AddNode(ii.NodeRigidBody2D(
            referenceCoordinates=[body.x_m, body.height_m, 0.0],
            initialCoordinates=[0.0, z0, -theta0]))
        obj = mbs.AddObject(ii.ObjectRigidBody2D(nodeNumber=node, mass=body.mass,
                                                 inertia=body.pitch_inertia))
        body_x = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        mbs.AddObject(ii.CoordinateConstraint(markerNumbers=[ground_x, body_x]))
        mass_marker = mbs.AddMarker(ii.MarkerBodyMass(bodyNumber=obj))
        mbs.AddLoad(ii.LoadMassProportional(markerNumber=mass_marker,
                                            loadVector=[0.0, -GRAVITY, 0.0]))
        model.nodes[body.name] = node
        model.objects[body.name] = obj
        reference[body.name] = (body.x_m, body.height_m)

    ab = vehicle.absorber if vehicle is not None else None
    wheel_loads = {}
    for element in model.element_list:
        up, lo = element.upper, element.lower
        if up.is_wheel:
            raise InputError(f"element '{element.name}': a wheel end must be the lower end")
        upper_marker = _point_marker(model, ii, up.body, up.x_m, reference, initial)
        upper_ref = (reference[up.body][0] + up.x_m, reference[up.body][1])
        if lo.is_wheel:   # the rail under the axle (a wheelset's reference: touching it)
            lower_ref = (upper_ref[0], 0.0)
        if lo.is_wheel and wheelsets:
            lower_marker = _add_wheelset(model, ii, ground, element, lower_ref[0],
                                         wheel_heights[lo.wheel])
        elif lo.is_wheel:
            lower_marker = mbs.AddMarker(ii.MarkerBodyPosition(
                bodyNumber=ground, localPosition=[lower_ref[0], 0.0, 0.0]))
            load = mbs.AddLoad(ii.LoadForceVector(markerNumber=upper_marker,
                                                  loadVector=[0.0, 0.0, 0.0]))
            _attach_wheel_force(model, load, WHEEL_FORCE_VARIABLES[lo.wheel])
            wheel_loads[lo.wheel] = (load, element.stiffness, element.damping)
        else:
            lower_marker = _point_marker(model, ii, lo.body, lo.x_m, reference, initial)
            lower_ref = (reference[lo.body][0] + lo.x_m, reference[lo.body][1])
        offset = [upper_ref[0] - lower_ref[0], upper_ref[1] - lower_ref[1], 0.0]
        hslds = element.stage == "absorber" and mount is not None
        connector = mbs.AddObject(ii.CartesianSpringDamper(
            markerNumbers=[lower_marker, upper_marker],
            stiffness=[0.0, 0.0 if hslds else element.stiffness, 0.0],
            damping=[0.0, element.damping, 0.0], offset=offset))
        model.connectors[element.name] = connector
        if element.stage == "absorber" and ab is not None:
            load_n = ab.mass * GRAVITY / 2.0
            support = IsolatorSupport(name=element.name, x_m=up.x_m, connector=connector,
                                      kind="hslds" if hslds else "linear",
                                      mounts=ab.mounts // 2 if hslds else 1,
                                      static_load_n=load_n,
                                      damping_n_s_per_m=element.damping)
            if hslds:
                per_mount = load_n / support.mounts
                support.isolator = mount
                support.design_deflection_m = float(mount.static_equilibrium(per_mount))
                with contextlib.suppress(Exception):
                    support.working_interval_m = tuple(mount.working_range(per_mount))
                _attach_force_law(model, connector, mount, support.mounts, element.damping)
            else:
                support.tangent_stiffness_n_per_m = element.stiffness
                support.design_deflection_m = load_n / element.stiffness \
                    if element.stiffness > 0 else math.nan
            model.supports.append(support)
    if sorted(wheel_loads) != list(range(len(wheel_loads))) or len(wheel_loads) > 4:
        raise InputError(f"wheel ends must be wheels 0 ... 3 without gaps, got "
                         f"{sorted(wheel_loads)}")
    model.wheel_loads = [wheel_loads[i] for i in sorted(wheel_loads)]
    model.wheelsets.sort(key=lambda ws: ws.wheel)
    if [ws.wheel for ws in model.wheelsets] != list(range(len(model.wheelsets))):
        raise InputError(f"wheel ends must be wheels 0 ... 3 without gaps, got "
                         f"{[ws.wheel for ws in model.wheelsets]}")
    if with_sensors:
        _add_sensors(model, ii, exu)
    mbs.Assemble()


def _add_modal_body(model: ExudynVehicle, ii, body, initial) -> None:
    """A flexible body as modal coordinates ``[z, θ, q_1 … q_n]`` with constant matrices."""
    mbs, beam = model.mbs, body.bending
    n = 2 + beam.n_modes
    node = mbs.AddNode(ii.NodeGenericODE2(
        referenceCoordinates=[0.0] * n, initialCoordinates=[float(v) for v in initial],
        initialCoordinates_t=[0.0] * n, numberOfODE2Coordinates=n))
    obj = mbs.AddObject(ii.ObjectGenericODE2(
        nodeNumbers=[node],
        massMatrix=np.diag(np.r_[body.mass, body.pitch_inertia, beam.modal_mass()]),
        stiffnessMatrix=np.diag(np.r_[0.0, 0.0, beam.modal_stiffness()]),
        dampingMatrix=np.diag(np.r_[0.0, 0.0, beam.modal_damping()])))
    bounce = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    mbs.AddLoad(ii.LoadCoordinate(markerNumber=bounce, load=-body.mass * GRAVITY))
    model.nodes[body.name] = node
    model.objects[body.name] = obj


def _point_marker(model: ExudynVehicle, ii, body_name: str, x_m: float, reference,
                  initial) -> int:
    """Position marker of the point at body-local x: a body point of a rigid body, the floor
    node of a flexible one (created once per point, tied to the modal coordinates)."""
    mbs = model.mbs
    body = next(b for b in model.body_list if b.name == body_name)
    if body.bending is None:
        return mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=model.objects[body_name],
                                                   localPosition=[x_m, 0.0, 0.0]))
    key = (body_name, float(x_m))
    if key not in model.floor_nodes:
        row = point_gradient(model.body_list, body_name, x_m)
        iz, ith, iq = dof_slices(model.body_list)[body_name]
        modal_row = row[[iz, ith] + iq]
        x_ref, y_ref = reference[body_name][0] + x_m, reference[body_name][1]
        node = mbs.AddNode(ii.NodePoint2D(referenceCoordinates=[x_ref, y_ref],
                                          initialCoordinates=[0.0, float(row @ initial)]))
        modal = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=model.nodes[body_name]))
        floor = mbs.AddMarker(ii.MarkerNodeCoordinates(nodeNumber=node))
        # A_1 q_floor - A_0 q_modal = offset (reference values included): x = x_ref and
        # y - (z - x θ + Σ φ_k q_k) = y_ref
        scaling_modal = np.zeros((2, modal_row.size))
        scaling_modal[1] = modal_row
        mbs.AddObject(ii.ObjectConnectorCoordinateVector(
            markerNumbers=[modal, floor], scalingMarker0=scaling_modal,
            scalingMarker1=np.eye(2), offset=[x_ref, y_ref]))
        model.floor_nodes[key] = node
    return mbs.AddMarker(ii.MarkerNodePosition(nodeNumber=model.floor_nodes[key]))


def static_contact_deflections(body_list, element_list, equilibrium, wheelset) -> np.ndarray:
    """Closed-form contact compression δ₀ = (W/C_H)^{2/3} of each wheel (m), wheel order.

    W, one wheel's load, is :func:`static_wheel_loads` at ``equilibrium`` (small-angle DOFs,
    the wheels on the rail); ``wheelset``: the vehicle's (mass, C_H). The vehicle is
    statically determinate on its four wheelsets, so the loads do not depend on the wheels'
    heights."""
    loads = static_wheel_loads(body_list, element_list, equilibrium, wheelset.mass)
    return (np.maximum(loads, 0.0) / wheelset.hertz_coefficient) ** (2 / 3)


def static_wheel_loads(body_list, element_list, equilibrium, wheelset_mass_kg: float):
    """Static load of one wheel of each wheelset (N, wheel order, 0 for a wheel without a
    primary element): half of the primary element's compression force at ``equilibrium``
    (small-angle DOFs, the wheels on the rail) plus half the wheelset's weight."""
    loads = np.zeros(4)
    for element in element_list:
        if element.lower.is_wheel:
            row = point_gradient(body_list, element.upper.body, element.upper.x_m)
            primary = -element.stiffness * float(row @ equilibrium[:row.size])   # compression
            loads[element.lower.wheel] = 0.5 * (primary + wheelset_mass_kg * GRAVITY)
    return loads


#: Rotation of a wheelset's 1D mass: its local axis (the node's coordinate) is global y, up.
_VERTICAL_AXIS = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]


def _add_wheelset(model: ExudynVehicle, ii, ground: int, element, x_ref: float,
                  z0: float) -> int:
    """A wheelset body at x_ref (its reference on the rail, starting at height z0) on its two
    Hertzian contacts; returns its position marker (the primary element's lower end)."""
    mbs, ws = model.mbs, model.vehicle.wheelset
    wheel = element.lower.wheel
    # one coordinate, the height: a 1D mass whose local axis is the global vertical (no
    # longitudinal coordinate to constrain)
    node = mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[float(z0)]))
    mass = mbs.AddObject(ii.ObjectMass1D(nodeNumber=node, mass=ws.mass,
                                         referencePosition=[x_ref, 0.0, 0.0],
                                         referenceRotation=_VERTICAL_AXIS))
    mbs.AddLoad(ii.LoadMassProportional(markerNumber=mbs.AddMarker(ii.MarkerBodyMass(
        bodyNumber=mass)), loadVector=[0.0, -GRAVITY, 0.0]))
    marker = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=mass, localPosition=[0.0, 0.0, 0.0]))
    rail = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=ground,
                                               localPosition=[x_ref, 0.0, 0.0]))
    connector = mbs.AddObject(ii.CartesianSpringDamper(
        markerNumbers=[rail, marker], stiffness=[0.0, 0.0, 0.0], damping=[0.0, 0.0, 0.0]))
    contact = WheelsetContact(name=f"w{wheel + 1}", wheel=wheel, x_m=float(x_ref),
                              mass_kg=ws.mass, contact_coefficient=ws.hertz_coefficient,
                              node=node, connector=connector)
    _attach_contact_law(model, connector, 2.0 * contact.contact_coefficient,
                        RAIL_HEIGHT_VARIABLES[wheel])
    model.wheelsets.append(contact)
    model.nodes[f"wheelset_{wheel + 1}"] = node
    return marker


def _compiled(model: ExudynVehicle, function, parameter: str, item: int):
    """``function`` compiled into an Exudyn symbolic user function for ``parameter`` of item
    ``item``; the model keeps it (the expression tree must outlive the run)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    compiled = CreateSymbolicUserFunction(model.mbs, function, parameter, item)
    model._symbolic.append(compiled)
    return compiled


def _attach_contact_law(model: ExudynVehicle, connector: int, coefficient: float,
                        variable: str) -> None:
    """Spring force ``−C max(z_r − u, 0)^{3/2}`` in y (compiled): the Hertz contact of a
    wheelset (C = both wheels' coefficient) on the rail at height z_r (the symbolic variable
    ``variable``), u = the wheelset's height from where the contact just touches. The
    connector's force on its upper marker (the wheelset) is minus the returned value: up."""
    esym = _exudyn().symbolic
    coefficient = float(coefficient)

    def wheel_rail_contact_force(mbs, t, itemNumber, displacement, velocity, stiffness,
                                 damping, offset):
        compression = esym.max(esym.variables.Get(variable) - displacement[1], esym.Real(0.0))
        return [0.0, -coefficient * compression * esym.sqrt(compression), 0.0]

    model.mbs.SetObjectParameter(connector, "springForceUserFunction", _compiled(
        model, wheel_rail_contact_force, "springForceUserFunction", connector))


def zero_wheel_forces() -> None:
    """Set the wheel-input variables (:data:`WHEEL_FORCE_VARIABLES`, N, and
    :data:`RAIL_HEIGHT_VARIABLES`, m) to 0."""
    set_variable = _exudyn().symbolic.variables.Set
    for name in WHEEL_FORCE_VARIABLES + RAIL_HEIGHT_VARIABLES:
        set_variable(name, 0.0)


def _attach_wheel_force(model: ExudynVehicle, load: int, variable: str) -> None:
    """Load vector ``[0, f, 0]`` with f the symbolic variable ``variable`` (N), compiled."""
    esym = _exudyn().symbolic

    def wheel_input_force(mbs, t, loadVector):
        return [0.0, esym.variables.Get(variable), 0.0]

    model.mbs.SetLoadParameter(load, "loadVectorUserFunction", _compiled(
        model, wheel_input_force, "loadVectorUserFunction", load))


def _attach_force_law(model: ExudynVehicle, connector: int, mount, count: int,
                      damping: float) -> None:
    """Spring force ``count (F(u) + F_stop,damping(u, u̇)) + c u̇`` in y on a
    CartesianSpringDamper (u = displacement[1]): the mount's full-travel law (rubber, stack,
    stops) and the support's damper c in parallel."""
    count = float(count)
    damping = float(damping)
    stop_damping = getattr(mount, "stop_damping_force", None)
    stops = getattr(mount, "stops", None)
    if stops is None or not stops.damped:
        stop_damping = None

    def hslds_support_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping_,
                            offset):
        u, v = displacement[1], velocity[1]
        force = count * mount.force_law(u) + damping * v
        if stop_damping is not None:
            force = force + count * stop_damping(u, v)
        return [0.0, force, 0.0]

    if model.user_function == "symbolic":
        function = _compiled(model, hslds_support_force, "springForceUserFunction",
                             connector)
    else:
        function = hslds_support_force
        model._python_functions.append(function)
    model.mbs.SetObjectParameter(connector, "springForceUserFunction", function)


def small_angle_equilibrium(body_list, element_list, vehicle=None, mount=None,
                            wheel_z=None) -> np.ndarray:
    """Static equilibrium of the small-angle equations in the project's DOFs (m, rad).

    Displacements from the assembled (reference) configuration under gravity, DOF order of
    ``body_list`` ([z, θ] per body, then the bending coordinates of a flexible body).

    ``K Z = F_g`` assembled from the element list (z − xθ kinematics, as the linear model).
    With HSLDS mounts each absorber support enters with its secant stiffness
    ``(m_e g/2)/u_eq``, which carries the exact support force at u_eq (the absorber sits
    symmetrically on its two supports, so each carries m_e g/2 whatever the stiffness). This
    is only the starting point of ``SolveStatic``. ``wheel_z`` (m, one per wheel): the
    wheel ends displaced by that much (default 0, on the rail).
    """
    n = sum(2 + b.n_bending for b in body_list)
    K = np.zeros((n, n))
    gravity = np.zeros(n)
    for body, (iz, _, iq) in zip(body_list, dof_slices(body_list).values()):
        gravity[iz] = -body.mass * GRAVITY   # uniform: no modal force on the bending modes
        if iq:
            K[iq, iq] = body.bending.modal_stiffness()
    secant = None
    ab = vehicle.absorber if vehicle is not None else None
    if mount is not None and ab is not None:
        u_eq = float(mount.static_equilibrium(ab.mass * GRAVITY / ab.mounts))
        secant = ab.mass * GRAVITY / 2.0 / u_eq if u_eq > 0.0 else None
    force = gravity.copy()
    for element in element_list:
        v = np.zeros(n)
        for attachment, sign in ((element.upper, 1.0), (element.lower, -1.0)):
            if not attachment.is_wheel:
                v += sign * point_gradient(body_list, attachment.body, attachment.x_m)
        k = element.stiffness
        if element.stage == "absorber" and mount is not None:
            k = secant if secant is not None else element.stiffness
        K += k * np.outer(v, v)
        if wheel_z is not None and element.lower.is_wheel:   # elongation v q − z_w
            force += k * float(wheel_z[element.lower.wheel]) * v
    try:
        return np.linalg.solve(K, force)
    except np.linalg.LinAlgError:
        return np.zeros(n)


def _add_sensors(model: ExudynVehicle, ii, exu) -> None:
    mbs = model.mbs
    acc = exu.OutputVariableType.Acceleration
    car_body = next((b for b in model.body_list if b.name == "car_body"), None)
    if car_body is not None and car_body.bending is not None:
        _add_modal_body_sensors(model, ii, exu, car_body)
    elif "car_body" in model.objects:
        lb = model.vehicle.car_body.bogie_half_spacing if model.vehicle is not None else None
        car = model.objects["car_body"]
        for name, side in POINT_SIDES.items():
            if lb is None and side != 0.0:
                continue
            s = mbs.AddSensor(ii.SensorBody(bodyNumber=car,
                                            localPosition=[side * (lb or 0.0), 0.0, 0.0],
                                            storeInternal=True, outputVariableType=acc))
            model.sensors[f"car_body_acc_{name}"] = _Sensor(s, 2)
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=model.nodes["car_body"], storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates_tt))
        model.sensors["car_body_acc_bounce"] = _Sensor(s, 2)
        model.sensors["car_body_acc_pitch"] = _Sensor(s, 3, sign=-1.0)
    if "absorber" in model.nodes:
        node = model.nodes["absorber"]
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=node, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates))
        model.sensors["absorber_z"] = _Sensor(s, 2, static_of=("absorber", 1))
        model.sensors["absorber_theta"] = _Sensor(s, 3, sign=-1.0, static_of=("absorber", 2))
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=node, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates_tt))
        model.sensors["absorber_acc_z"] = _Sensor(s, 2)
        model.sensors["absorber_acc_theta"] = _Sensor(s, 3, sign=-1.0)
    # bogie bounce and pitch (from the equilibrium), for the history and the plots
    for body, position in (("bogie_1", "leading"), ("bogie_2", "trailing")):
        if body in model.nodes:
            s = mbs.AddSensor(ii.SensorNode(nodeNumber=model.nodes[body], storeInternal=True,
                                            outputVariableType=exu.OutputVariableType.Coordinates))
            model.sensors[f"bogie_{position}_z"] = _Sensor(s, 2, static_of=(body, 1))
            model.sensors[f"bogie_{position}_theta"] = _Sensor(s, 3, sign=-1.0,
                                                               static_of=(body, 2))
    # the force of every primary and secondary element (absorber supports: below)
    for element in model.element_list:
        if element.stage != "absorber":
            s = mbs.AddSensor(ii.SensorObject(objectNumber=model.connectors[element.name],
                                              storeInternal=True,
                                              outputVariableType=exu.OutputVariableType.Force))
            model.element_force_sensors[element.name] = s
    # wheelset heights from equilibrium (the wheel-rail forces follow from them and the rail:
    # rail_mbs.mbs.simulation, no sensor re-evaluating the contact law every step)
    for ws in model.wheelsets:
        s = mbs.AddSensor(ii.SensorNode(nodeNumber=ws.node, storeInternal=True,
                                        outputVariableType=exu.OutputVariableType.Coordinates))
        model.sensors[f"wheelset_{ws.wheel + 1}_z"] = _Sensor(
            s, 1, static_of=(f"wheelset_{ws.wheel + 1}", 0))
    for support in model.supports:
        side = support.name.split()[-1]   # "front" / "rear"
        for what, var in (("deflection", exu.OutputVariableType.Displacement),
                          ("force", exu.OutputVariableType.Force)):
            s = mbs.AddSensor(ii.SensorObject(objectNumber=support.connector, storeInternal=True,
                                              outputVariableType=var))
            model.sensors[f"isolator_{side}_{what}"] = _Sensor(s, 2)


def _add_modal_body_sensors(model: ExudynVehicle, ii, exu, body) -> None:
    """Car-body outputs of a flexible body from its modal accelerations: bounce z'', pitch
    θ'' (rigid coordinates) and the floor points z'' − x θ'' + Σ φ_k(x) q_k''."""
    mbs = model.mbs
    s = mbs.AddSensor(ii.SensorNode(nodeNumber=model.nodes[body.name], storeInternal=True,
                                    outputVariableType=exu.OutputVariableType.Coordinates_tt))
    lb = model.vehicle.car_body.bogie_half_spacing if model.vehicle is not None else None
    iz, ith, iq = dof_slices(model.body_list)[body.name]
    for name, side in POINT_SIDES.items():   # same signals, same order as for the rigid body
        if lb is None and side != 0.0:
            continue
        row = point_gradient(model.body_list, body.name, side * (lb or 0.0))
        model.sensors[f"car_body_acc_{name}"] = _Sensor(s, 1, weights=tuple(
            float(w) for w in row[[iz, ith] + iq]))
    model.sensors["car_body_acc_bounce"] = _Sensor(s, 1)
    model.sensors["car_body_acc_pitch"] = _Sensor(s, 2)
