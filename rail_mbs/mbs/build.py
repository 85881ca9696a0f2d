"""Build the planar Exudyn multibody model of a vehicle from the element list (docs/theory.md §7).

One :class:`ExudynVehicle` wraps one ``exudyn.SystemContainer`` holding the vehicle:

* **Bodies**: every :class:`rail_mbs.vehicle.elements.Body` becomes a ``NodeRigidBody2D`` +
  ``ObjectRigidBody2D`` with reference coordinates ``[x_m, height_m, 0]``; its longitudinal
  coordinate is held at 0 by a stiff ``CoordinateSpringDamper`` to ground (tuned to
  :data:`~rail_mbs.mbs.model.LONGITUDINAL_FREQUENCY_HZ`). No force of the model acts along x
  (every element, load and gravity is vertical), so x stays 0 exactly and the vertical motion
  is that of a constrained x, bit for bit; a ``CoordinateConstraint`` cost ~10 % of a step
  (its Lagrange multiplier and reaction forces). Exudyn's planar rotation φ is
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
  of :mod:`rail_mbs.mbs.integrate` sets the four variables once per step (measured ~3x cheaper
  than four ``SetLoadParameter`` calls). The variables are global to the process: they are
  zeroed when a model is built, before its static solve and when it is closed, and only the
  running model's pre-step function writes them (runs in one process are sequential).
* **Equipment units**: one rigid body per unit of ``vehicle.equipment`` (named as the unit,
  centred at its ``position``) on its own two supports at ``position ± half_support_span``
  on the rigid or the flexible car body (the supports attach to the body point or its floor
  node like every element). Which isolator each unit carries and its mount come from
  :mod:`rail_mbs.mbs.equipment` (the unit's own ``isolator``, or ``isolator`` for every
  unit).
* **HSLDS isolators** (a unit with ``isolator="hslds"``): each of the unit's supports (an
  element of stage ``"absorber"``) is replaced by ``mounts/2`` identical HSLDS mounts in
  parallel, designed per unit by :func:`rail_mbs.isolator.design.design_hslds_mounts` from
  the unit's own static load ``m_i g/2`` per support with the target tangent
  ``stiffness_per_support / (mounts/2)`` per mount, so the tangent of the support at its
  static equilibrium equals the vehicle file's k_i (or built from the unit's
  ``[hslds_mounts.<name>]`` hardware). The mounts of one support sit at the same
  point of the planar model and see the same compression, so they are one
  ``CartesianSpringDamper`` whose spring force is ``(mounts/2) F(u) + c_i u̇``: F is
  :meth:`HSLDSIsolator.force_law` compiled into an Exudyn *symbolic* user function (C++ speed)
  or, with ``user_function="python"``, called as a Python user function (fallback, slower),
  and c_i the unit's damping per support (c_i/(mounts/2) per mount, linear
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
* **Lumped track** (``track_structure``, wheelsets only; docs/theory.md §11): under each
  wheelset a track mass 2 M_t (``Node1D`` + ``ObjectMass1D``, its coordinate the rail's height)
  on a built-in ``CartesianSpringDamper`` 2 K_t, 2 C_t to ground, with gravity; the wheelset's
  contact then acts between the track mass and the wheelset, δ = z_r + y_t − y_w, with z_r the
  irregularity and events (the rail's top relative to the track mass).
* **Gravity**: ``LoadMassProportional`` on every body (and wheelset).

Static equilibrium (:meth:`ExudynVehicle.solve_static`): the initial state is set to the
exact equilibrium of the small-angle equations (linear model with each HSLDS support replaced
by its secant stiffness ``(m_i g/2)/u_eq``, which carries the same force there), then
``SolveStatic(updateInitialValues=True)`` runs with the track input off. Every HSLDS support
must then sit at the isolator's own ``static_equilibrium`` and have a positive tangent there,
else :class:`rail_mbs.errors.SnapThroughError`.
"""


from __future__ import annotations

import contextlib
import math

import numpy as np

from ..checks import check_choice
from ..errors import InputError
from ..isolator.design import design_hslds_mounts
from ..track.structure import RIGID, load_track_structure
from ..vehicle.definition import GRAVITY, Vehicle
from ..vehicle.elements import bodies, dof_slices, force_elements, point_gradient
from .model import (NEWTON_ABSOLUTE_TOLERANCE, longitudinal_stiffness, RAIL_HEIGHT_VARIABLES,
                    STATIC_POSITION_TOLERANCE_M, USER_FUNCTION_KINDS,
                    WHEEL_FORCE_VARIABLES, WHEELSET_NEWTON_ABSOLUTE_TOLERANCE, ExudynVehicle,
                    IsolatorSupport, WheelsetContact, exudyn_module, quiet_console,
                    solver_settings, zero_wheel_forces)
from .equipment import model_isolator_kind, support_channel, unit_isolator_kinds, unit_mounts
from .sensors import add_sensors
from .sources import add_series_branch, add_source_sensors, add_unit_sources
from .statics import (small_angle_equilibrium, static_contact_deflections, static_track_deflections,
                      static_wheel_loads)
from .user_functions import attach_contact_law, attach_force_law, attach_wheel_force

# The model's data classes, settings and statics live in rail_mbs.mbs.model and
# rail_mbs.mbs.statics; they are re-exported here, where callers have always found them.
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


def build_exudyn_vehicle(vehicle: Vehicle, isolator: str | None = None, *,
                         user_function: str = "symbolic", isolator_model=None,
                         with_sensors: bool = True, wheelsets: bool = False,
                         track_structure=None) -> ExudynVehicle:
    """Assemble the Exudyn model of ``vehicle`` (not yet in static equilibrium).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle definition; its element list drives the model.
    isolator : {"linear", "hslds"}, optional
        The isolators of every equipment unit's supports (``--isolator``); default each
        unit's own ``isolator``. Ignored without equipment.
    user_function : {"symbolic", "python"}
        How the HSLDS force law runs: compiled symbolic user function (default) or a Python
        callback (fallback; ~1.5x slower).
    isolator_model : object, optional
        Use this mount instead of designing one: anything with ``force_law(u)`` (plain
        arithmetic), ``tangent_stiffness(u)`` and ``static_equilibrium(load_n)`` like
        :class:`rail_mbs.isolator.model.HSLDSIsolator`, for every unit (implies
        ``isolator="hslds"``); or a mapping unit name -> mount (those units HSLDS).
    with_sensors : bool
        Add the output sensors (car body, absorber, supports); off for modal analysis.
    wheelsets : bool
        Wheelsets as bodies (``vehicle.wheelset``: unsprung mass, Hertz coefficient) on
        nonlinear wheel-rail contacts; default False: each wheelset follows the rail.
    track_structure : str, TrackStructure or None
        The track under the wheelsets (:func:`rail_mbs.track.structure.load_track_structure`:
        ``"rigid"``, a shipped name or a path); None or ``"rigid"``: the rail fixed to ground.
        A lumped track needs ``wheelsets``.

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
    if isolator_model is not None and not isinstance(isolator_model, dict):
        isolator = "hslds"
    kinds = unit_isolator_kinds(vehicle, isolator)
    if isinstance(isolator_model, dict):
        kinds.update({name: "hslds" for name in isolator_model if name in kinds})
    check_choice("user_function", user_function, USER_FUNCTION_KINDS)
    track = load_track_structure(track_structure if track_structure is not None else RIGID)
    if not track.is_rigid and not wheelsets:
        raise InputError(f"track_structure = {track.name!r}: a track structure carries wheelset "
                         "bodies; build with wheelsets=True or the rigid track")
    mounts, designs = unit_mounts(vehicle, kinds, isolator_model)
    # the design single-unit code reads: the absorber's (the only unit, or the heaviest)
    design = designs.get(vehicle.absorber.name) if vehicle.absorber is not None else None
    model = _build(bodies(vehicle), force_elements(vehicle), vehicle=vehicle,
                   isolator=model_isolator_kind(kinds), user_function=user_function,
                   mounts=mounts, design=design, with_sensors=with_sensors,
                   wheelsets=bool(wheelsets), track=None if track.is_rigid else track)
    model.designs = designs
    return model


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
                  user_function="symbolic", mounts={}, design=None, with_sensors=with_sensors)


def _build(body_list, element_list, *, vehicle, isolator, user_function, mounts, design,
           with_sensors, wheelsets=False, track=None) -> ExudynVehicle:
    exu = exudyn_module()
    from exudyn import itemInterface as ii

    zero_wheel_forces()   # also creates the variables the wheel loads read
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    model = ExudynVehicle(vehicle=vehicle, body_list=body_list, element_list=element_list,
                          isolator=isolator, user_function=user_function,
                          system_container=sc, mbs=mbs, nodes={}, objects={}, supports=[],
                          wheel_loads=[], design=design, track=track)
    try:
        _assemble(model, ii, exu, mounts, with_sensors, wheelsets)
    except BaseException:
        model.close()
        raise
    return model


def _assemble(model: ExudynVehicle, ii, exu, mounts: dict, with_sensors: bool,
              wheelsets: bool = False) -> None:
    """Add ground, bodies, force elements (wheelsets, supports) and sensors, in that order
    (the item order fixes the coordinate order), then ``Assemble``."""
    mbs = model.mbs
    ground = mbs.AddObject(ii.ObjectGround())
    ground_node = mbs.AddNode(ii.NodePointGround())
    ground_x = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))
    initial, wheel_heights = _initial_state(model, mounts, wheelsets)
    reference = _add_bodies(model, ii, ground_x, initial)
    add_unit_sources(model, ii)
    wheel_loads = _add_force_elements(model, ii, ground, mounts, reference, initial,
                                      wheel_heights)
    _order_wheels(model, wheel_loads)
    if with_sensors:
        add_sensors(model, ii, exu)
        add_source_sensors(model, ii, exu)
    mbs.Assemble()


def _initial_state(model: ExudynVehicle, mounts: dict, wheelsets: bool):
    """The small-angle equilibrium the model starts from (project DOFs) and, with wheelsets,
    their heights on the compressed contacts (m, wheel order; None without)."""
    vehicle = model.vehicle
    initial = small_angle_equilibrium(model.body_list, model.element_list, vehicle, mounts)
    if not wheelsets:
        return initial, None
    if vehicle is None:
        raise InputError("wheelsets need a vehicle (its wheelset data)")
    wheel_heights = -static_contact_deflections(model.body_list, model.element_list,
                                                initial, vehicle.wheelset)
    if model.track is not None:   # on the track mass, sunk under the wheel load
        model.track_heights = -static_track_deflections(
            model.body_list, model.element_list, initial, vehicle.wheelset, model.track)
        wheel_heights = wheel_heights + model.track_heights
    initial = small_angle_equilibrium(model.body_list, model.element_list, vehicle, mounts,
                                      wheel_z=wheel_heights)
    return initial, wheel_heights


def _add_bodies(model: ExudynVehicle, ii, ground_x: int, initial) -> dict:
    """Every body at its equilibrium (rigid: x fixed to ground, gravity; flexible: modal);
    returns each body's reference point (x, height), m."""
    mbs = model.mbs
    reference = {}
    slices = dof_slices(model.body_list)
    for i, body in enumerate(model.body_list):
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
        mbs.AddObject(ii.CoordinateSpringDamper(markerNumbers=[ground_x, body_x],
                                                stiffness=longitudinal_stiffness(body.mass)))
        mass_marker = mbs.AddMarker(ii.MarkerBodyMass(bodyNumber=obj))
        mbs.AddLoad(ii.LoadMassProportional(markerNumber=mass_marker,
                                            loadVector=[0.0, -GRAVITY, 0.0]))
        model.nodes[body.name] = node
        model.objects[body.name] = obj
        reference[body.name] = (body.x_m, body.height_m)
    return reference


def _add_force_elements(model: ExudynVehicle, ii, ground: int, mounts: dict, reference,
                        initial, wheel_heights) -> dict:
    """One ``CartesianSpringDamper`` per element (a wheel end: on a wheelset body when
    ``wheel_heights`` is given, else on the ground with a wheel-input load; an equipment
    support with its unit's HSLDS mount from ``mounts``, unit name -> mount, when it has
    one); returns the wheel loads, wheel -> (load index, k, c)."""
    mbs = model.mbs
    wheel_loads = {}
    for element in model.element_list:
        up, lo = element.upper, element.lower
        if up.is_wheel:
            raise InputError(f"element '{element.name}': a wheel end must be the lower end")
        upper_marker = _point_marker(model, ii, up.body, up.x_m, reference, initial)
        upper_ref = (reference[up.body][0] + up.x_m, reference[up.body][1])
        if lo.is_wheel:   # the rail under the axle (a wheelset's reference: touching it)
            lower_ref = (upper_ref[0], 0.0)
        if lo.is_wheel and wheel_heights is not None:
            lower_marker = _add_wheelset(model, ii, ground, element, lower_ref[0],
                                         wheel_heights[lo.wheel])
        elif lo.is_wheel:
            lower_marker = mbs.AddMarker(ii.MarkerBodyPosition(
                bodyNumber=ground, localPosition=[lower_ref[0], 0.0, 0.0]))
            load = mbs.AddLoad(ii.LoadForceVector(markerNumber=upper_marker,
                                                  loadVector=[0.0, 0.0, 0.0]))
            attach_wheel_force(model, load, WHEEL_FORCE_VARIABLES[lo.wheel])
            wheel_loads[lo.wheel] = (load, element.stiffness, element.damping)
        else:
            lower_marker = _point_marker(model, ii, lo.body, lo.x_m, reference, initial)
            lower_ref = (reference[lo.body][0] + lo.x_m, reference[lo.body][1])
        offset = [upper_ref[0] - lower_ref[0], upper_ref[1] - lower_ref[1], 0.0]
        hslds = element.stage == "absorber" and element.unit in mounts
        connector = mbs.AddObject(ii.CartesianSpringDamper(
            markerNumbers=[lower_marker, upper_marker],
            stiffness=[0.0, 0.0 if hslds else element.stiffness, 0.0],
            damping=[0.0, element.damping, 0.0], offset=offset))
        model.connectors[element.name] = connector
        if element.has_series_branch:
            start = point_gradient(model.body_list, up.body, up.x_m) @ initial
            add_series_branch(model, ii, element, lower_marker, upper_marker, upper_ref,
                              lower_ref, float(start))
        if element.stage == "absorber" and model.vehicle is not None \
                and model.vehicle.absorber is not None:
            _add_support(model, element, connector, mounts[element.unit] if hslds else None)
    return wheel_loads


def _add_support(model: ExudynVehicle, element, connector: int, mount) -> None:
    """The support ``element`` of an equipment unit (its connector ``connector``): the unit's
    HSLDS mounts with their force law when ``mount`` is given, else the linear element. Each
    support carries m_i g/2 (the unit's centre of mass is midway between its supports)."""
    ab = model.vehicle.unit(element.unit)
    load_n = ab.mass * GRAVITY / 2.0
    hslds = mount is not None
    support = IsolatorSupport(name=element.name, x_m=element.upper.x_m, connector=connector,
                              kind="hslds" if hslds else "linear",
                              mounts=ab.mounts // 2 if hslds else 1,
                              static_load_n=load_n,
                              damping_n_s_per_m=element.damping, unit=ab.name,
                              channel=support_channel(ab, element.name.split()[-1]),
                              unit_mounts=ab.mounts)
    if hslds:
        per_mount = load_n / support.mounts
        support.isolator = mount
        support.design_deflection_m = float(mount.static_equilibrium(per_mount))
        with contextlib.suppress(Exception):
            support.working_interval_m = tuple(mount.working_range(per_mount))
        attach_force_law(model, connector, mount, support.mounts, element.damping)
    else:
        support.tangent_stiffness_n_per_m = element.stiffness
        support.design_deflection_m = load_n / element.stiffness \
            if element.stiffness > 0 else math.nan
    model.supports.append(support)


def _order_wheels(model: ExudynVehicle, wheel_loads: dict) -> None:
    """Wheel loads and wheelsets front to back; wheels must be 0 … 3 without gaps."""
    if sorted(wheel_loads) != list(range(len(wheel_loads))) or len(wheel_loads) > 4:
        raise InputError(f"wheel ends must be wheels 0 ... 3 without gaps, got "
                         f"{sorted(wheel_loads)}")
    model.wheel_loads = [wheel_loads[i] for i in sorted(wheel_loads)]
    model.wheelsets.sort(key=lambda ws: ws.wheel)
    if [ws.wheel for ws in model.wheelsets] != list(range(len(model.wheelsets))):
        raise InputError(f"wheel ends must be wheels 0 ... 3 without gaps, got "
                         f"{[ws.wheel for ws in model.wheelsets]}")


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
    ground_point = rail
    if model.track is not None:   # the contact stands on the track mass under the wheelset
        track_node, track_mass = _track_body(model, ii, x_ref, model.track_heights[wheel])
        rail = mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=track_mass,
                                                   localPosition=[0.0, 0.0, 0.0]))
    connector = mbs.AddObject(ii.CartesianSpringDamper(
        markerNumbers=[rail, marker], stiffness=[0.0, 0.0, 0.0], damping=[0.0, 0.0, 0.0]))
    contact = WheelsetContact(name=f"w{wheel + 1}", wheel=wheel, x_m=float(x_ref),
                              mass_kg=ws.mass, contact_coefficient=ws.hertz_coefficient,
                              node=node, connector=connector)
    if model.track is not None:   # the track spring-damper 2 K_t, 2 C_t (two rails) to ground
        contact.track, contact.track_node = model.track, track_node
        contact.track_connector = mbs.AddObject(ii.CartesianSpringDamper(
            markerNumbers=[ground_point, rail], stiffness=[0.0, 2.0 * model.track.stiffness, 0.0],
            damping=[0.0, 2.0 * model.track.damping, 0.0]))
        model.nodes[f"track_{wheel + 1}"] = track_node
    attach_contact_law(model, connector, 2.0 * contact.contact_coefficient,
                        RAIL_HEIGHT_VARIABLES[wheel])
    model.wheelsets.append(contact)
    model.nodes[f"wheelset_{wheel + 1}"] = node
    return marker


def _track_body(model: ExudynVehicle, ii, x_ref: float, y0: float):
    """The track mass 2 M_t under a wheelset at x_ref (a 1D mass, its coordinate the rail's
    height, starting at y0) with gravity; returns (node, mass object)."""
    mbs = model.mbs
    node = mbs.AddNode(ii.Node1D(referenceCoordinates=[0.0], initialCoordinates=[float(y0)]))
    mass = mbs.AddObject(ii.ObjectMass1D(nodeNumber=node, mass=2.0 * model.track.mass,
                                         referencePosition=[x_ref, 0.0, 0.0],
                                         referenceRotation=_VERTICAL_AXIS))
    mbs.AddLoad(ii.LoadMassProportional(markerNumber=mbs.AddMarker(ii.MarkerBodyMass(
        bodyNumber=mass)), loadVector=[0.0, -GRAVITY, 0.0]))
    return node, mass
