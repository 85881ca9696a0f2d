"""HSLDS isolator, its design routine, the shared force law and the CLI (docs/theory.md §6)."""

import json
import math

import numpy as np
import pytest

from rail_mbs.cli import main
from rail_mbs.isolator.disc_spring import QUASI_ZERO_ALPHA, DiscSpring, DiscStack
from rail_mbs.errors import InputError, IsolatorDesignError, SnapThroughError, VehicleFileError
from rail_mbs.isolator.design import STOP_MARGIN_M, IsolatorDesign, design_isolator
from rail_mbs.isolator.model import HSLDSIsolator, MountStops, logistic, softplus

MM = 1e-3
MASS_KG, MOUNTS, TARGET = 6000.0, 4, 23.5e3
LOAD_N = MASS_KG * 9.81 / MOUNTS          # 14715 N per mount


@pytest.fixture(scope="module")
def design():
    return design_isolator(MASS_KG, MOUNTS, target_stiffness_n_per_m=TARGET)


def test_design_meets_target_stiffness_and_force_balance(design):
    iso = design.isolator
    assert isinstance(design, IsolatorDesign)
    u_eq = iso.static_equilibrium(LOAD_N)
    assert u_eq == pytest.approx(design.static_deflection_m, rel=1e-9)
    assert abs(iso.tangent_stiffness(u_eq) - TARGET) <= 0.01 * TARGET
    assert abs(iso.force(u_eq) - LOAD_N) <= 1e-3 * LOAD_N
    assert iso.linearised_stiffness(LOAD_N) == pytest.approx(TARGET, rel=1e-6)
    # the same balance from the parts: rubber k_z u_eq + discs (flat at equilibrium)
    stack, disc = iso.stack, iso.stack.disc
    x_eq = (iso.preload_deflection_m + u_eq) / stack.series
    assert x_eq == pytest.approx(disc.free_height_m, rel=1e-9)
    parts = iso.rubber_stiffness_n_per_m * u_eq + stack.parallel * disc.kappa * disc.alpha
    assert parts == pytest.approx(LOAD_N, rel=1e-9)
    tangent_parts = iso.rubber_stiffness_n_per_m + stack.parallel / stack.series \
        * disc.kappa / disc.thickness_m * (1 - disc.alpha ** 2 / 2)
    assert tangent_parts == pytest.approx(TARGET, rel=1e-9)


def test_design_is_realisable(design):
    iso, disc, stack = design.isolator, design.disc, design.stack
    if stack.series > 1:
        assert disc.alpha <= QUASI_ZERO_ALPHA * (1 + 1e-9)
    assert 0.04 - 1e-12 <= disc.outer_diameter_m <= 0.25 + 1e-12
    assert 1.5 <= disc.diameter_ratio <= 4.0
    x_max = disc.free_height_m + design.requested_working_range_m / stack.series
    assert abs(disc.stresses(x_max)["sigma_OM"]) <= 1.6e9
    # one equilibrium, positive tangent and on the loaded branch over the working range
    assert iso.equilibria(LOAD_N).size == 1
    iso.check_stability(LOAD_N, 0.015)
    assert design.static_deflection_m >= 0.015
    # far below the linear isolator's sag g/(2 pi f)^2 = W/k = 0.626 m
    assert design.linear_static_deflection_m == pytest.approx(LOAD_N / TARGET, rel=1e-12)
    assert design.static_deflection_m < 0.1 * design.linear_static_deflection_m


def test_working_range_is_what_the_tangent_says(design):
    iso = design.isolator
    u_eq, amplitude = design.static_deflection_m, design.working_range_m
    assert amplitude >= 0.015
    u = np.linspace(u_eq - amplitude, u_eq + amplitude, 2001)
    k = iso.tangent_stiffness(u)
    assert np.all(np.abs(k - TARGET) <= 0.2 * TARGET * (1 + 1e-9))
    # just beyond the range the band is left on at least one side (or the stop is reached)
    lo, hi = iso.working_range(LOAD_N, 0.2, reference_stiffness_n_per_m=TARGET)
    beyond = np.array([lo - 1e-4, hi + 1e-4])
    outside = np.abs(iso.tangent_stiffness(beyond) - TARGET) > 0.2 * TARGET
    assert outside.any() or lo == 0.0
    assert min(u_eq - lo, hi - u_eq) == pytest.approx(amplitude, rel=1e-9)
    # closed form: discs flat at u_eq, so k(u_eq + v) = k_t + (n_p/n_s)(κ/t)(3/2)(v/(n_s t))²,
    # which reaches (1 + 0.2) k_t at |v| = sqrt(0.2 k_t (n_s t)³ / (1.5 n_p κ))
    stack, disc = iso.stack, iso.stack.disc
    v_max = math.sqrt(0.2 * TARGET * (stack.series * disc.thickness_m) ** 3
                      / (1.5 * stack.parallel * disc.kappa))
    plain = iso.with_stops(None).working_range(LOAD_N, 0.2, reference_stiffness_n_per_m=TARGET)
    assert plain == pytest.approx((max(u_eq - v_max, 0.0), min(u_eq + v_max, iso.travel_m)),
                                  rel=1e-9)
    # the stops' smooth onsets move the edges by less than 0.1 mm
    assert (lo, hi) == pytest.approx(plain, abs=1e-4)


def test_force_law_is_rubber_plus_stack(design):
    iso = design.isolator
    u = np.linspace(0.0, 0.05, 11)
    expected = iso.rubber_stiffness_n_per_m * u + iso.stack.force(iso.preload_deflection_m + u)
    np.testing.assert_allclose(iso.loaded_force(u), expected, rtol=1e-12)
    plain = iso.with_stops(None)     # the loaded-branch law alone
    np.testing.assert_allclose(plain.force(u), expected, rtol=1e-12)
    np.testing.assert_allclose([plain.force_law(float(v)) for v in u], expected, rtol=1e-12)
    iso = plain
    assert iso.preload_force_n == pytest.approx(float(iso.stack.force(iso.preload_deflection_m)))
    step = 1e-7
    numeric = (iso.force(u + step) - iso.force(u - step)) / (2 * step)
    np.testing.assert_allclose(iso.tangent_stiffness(u), numeric, rtol=1e-5)


def test_force_law_builds_an_exudyn_symbolic_expression(design):
    exu = pytest.importorskip("exudyn")
    from exudyn.advancedUtilities import CreateSymbolicUserFunction
    from exudyn.itemInterface import CoordinateSpringDamper, Mass1D, Node1D, NodePointGround

    esym = exu.symbolic
    iso = design.isolator
    u = esym.Real("u", 0.0123)               # a named symbol: the result is an expression tree
    expression = iso.force_law(u)
    assert isinstance(expression, esym.Real)
    assert expression.Evaluate() == pytest.approx(iso.force(0.0123), rel=1e-14)
    u.SetValue(0.0251)
    assert expression.Evaluate() == pytest.approx(iso.force(0.0251), rel=1e-14)

    # compiled into a user function of a spring element (compression = -displacement)
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    ground = mbs.AddNode(NodePointGround())
    node = mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
    mbs.AddObject(Mass1D(nodeNumber=node, mass=1.0))
    markers = [mbs.AddMarker(exu.itemInterface.MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
               for n in (ground, node)]
    spring = mbs.AddObject(CoordinateSpringDamper(markerNumbers=markers))

    def isolator_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        return -iso.force_law(-displacement)

    compiled = CreateSymbolicUserFunction(mbs, isolator_force, "springForceUserFunction", spring)
    for compression in (0.0, 0.0187, 0.03):
        value = compiled.Evaluate(mbs, 0.0, 0, -compression, 0.0, 0.0, 0.0, 0.0)
        assert value == pytest.approx(-iso.force(compression), rel=1e-13)
    system.Reset()


def test_numpy_law_equals_compiled_symbolic_law_over_the_whole_travel(design):
    """The full-travel law (stops included, a damped variant too) compiled by Exudyn gives the
    numpy law's numbers, beyond both stops and through their smooth onsets."""
    exu = pytest.importorskip("exudyn")
    from exudyn.advancedUtilities import CreateSymbolicUserFunction
    from exudyn.itemInterface import (CoordinateSpringDamper, Mass1D, MarkerNodeCoordinate,
                                      Node1D, NodePointGround)

    stops = design.isolator.stops
    damped = design.isolator.with_stops(MountStops(
        bump_deflection_m=stops.bump_deflection_m,
        rebound_stiffness_n_per_m=stops.rebound_stiffness_n_per_m,
        bump_stiffness_n_per_m=2.0 * stops.bump_stiffness_n_per_m,
        rebound_damping_n_s_per_m=3e4, bump_damping_n_s_per_m=5e4))
    u = np.concatenate([np.linspace(stops.rebound_deflection_m - 0.01,
                                    stops.bump_deflection_m + 0.01, 37),
                        stops.rebound_deflection_m + np.array([-4e-4, 0.0, 3e-4]),
                        stops.bump_deflection_m + np.array([-3e-4, 0.0, 4e-4])])
    rate = 0.3
    for iso in (design.isolator, damped):
        system = exu.SystemContainer()
        mbs = system.AddSystem()
        nodes = (mbs.AddNode(NodePointGround()), mbs.AddNode(Node1D(referenceCoordinates=[0.0])))
        mbs.AddObject(Mass1D(nodeNumber=nodes[1], mass=1.0))
        markers = [mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0)) for n in nodes]
        spring = mbs.AddObject(CoordinateSpringDamper(markerNumbers=markers))

        def mount_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
            return iso.force_law(displacement) + iso.stop_damping_force(displacement, velocity)

        compiled = CreateSymbolicUserFunction(mbs, mount_force, "springForceUserFunction",
                                              spring)
        symbolic = np.array([compiled.Evaluate(mbs, 0.0, 0, float(v), rate, 0.0, 0.0, 0.0)
                             for v in u])
        system.Reset()
        expected = iso.force(u) + iso.stop_force(u, rate) - iso.stops.elastic_force(u)
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(symbolic, expected, rtol=1e-12, atol=1e-12 * scale)
        assert np.ptp(iso.stop_force(u, rate) - iso.stop_force(u)) > 0 or not iso.stops.damped


def test_full_travel_law_is_monotone_and_the_stops_stiffen_it_at_both_ends(design):
    iso, stops = design.isolator, design.isolator.stops
    curve = iso.curve(LOAD_N)
    u, force, k = curve.deflection_m, curve.force_n, curve.tangent_stiffness_n_per_m
    assert u[0] <= stops.rebound_deflection_m - 0.010 and u[-1] >= stops.bump_deflection_m + 0.010
    assert np.all(np.diff(force) > 0.0) and np.all(k > 0.0)
    k_eq = float(iso.tangent_stiffness(design.static_deflection_m))
    assert k_eq == pytest.approx(TARGET, rel=1e-6)
    eps = stops.smoothing_m
    for inside, beyond in ((stops.rebound_deflection_m + 10 * eps,
                            stops.rebound_deflection_m - 10 * eps),
                           (stops.bump_deflection_m - 10 * eps, stops.bump_deflection_m + 10 * eps)):
        k_in, k_out = (float(iso.tangent_stiffness(v)) for v in (inside, beyond))
        assert k_out >= 10.0 * k_in and k_out >= 10.0 * k_eq
    # beyond a stop by x >> eps the stop is a linear spring: F = F_loaded + k_stop x (closed form)
    x = 10 * eps
    for position, stiffness, sign in ((stops.bump_deflection_m, stops.bump_stiffness_n_per_m, 1),
                                      (stops.rebound_deflection_m,
                                       stops.rebound_stiffness_n_per_m, -1)):
        v = position + sign * x
        assert float(iso.force(v)) - float(iso.loaded_force(v)) == pytest.approx(
            sign * stiffness * x, rel=1e-4)
    # between the stops, far from them, the law is the rubber + stack cubic to round-off
    middle = np.linspace(stops.rebound_deflection_m + 0.01, stops.bump_deflection_m - 0.01, 9)
    np.testing.assert_allclose(iso.force(middle), iso.loaded_force(middle), rtol=1e-12)
    # tangent analytic == numerical derivative, also across the stop onsets
    step = 1e-7
    numeric = (iso.force(u + step) - iso.force(u - step)) / (2 * step)
    np.testing.assert_allclose(k, numeric, rtol=1e-4, atol=1e-3 * k_eq)


def test_design_states_stops_and_construction(design):
    iso, doc = design.isolator, design.to_json()
    assert doc["bump_stop_clearance_m"] == pytest.approx(design.requested_working_range_m
                                                         + STOP_MARGIN_M)
    assert doc["rebound_stop_clearance_m"] == pytest.approx(design.static_deflection_m)
    assert doc["stops"]["rebound_deflection_m"] == 0.0
    # stops about 1000x the tangent at equilibrium; the bump stop before every disc's mirrored cone
    assert doc["stops"]["bump_stiffness_n_per_m"] >= 100 * TARGET
    assert iso.stops.bump_deflection_m < doc["construction_travel_m"] == pytest.approx(
        iso.stack.series * 2 * design.disc.free_height_m - iso.preload_deflection_m)
    assert "spacer rings" in doc["stack_construction"]
    with pytest.raises(InputError, match="beyond the stack's own travel"):
        iso.with_stops(MountStops(bump_deflection_m=iso.travel_m + 1e-3,
                                  rebound_stiffness_n_per_m=1e6, bump_stiffness_n_per_m=1e6))
    with pytest.raises(InputError, match="rebound_deflection_m"):
        MountStops(bump_deflection_m=0.05, rebound_stiffness_n_per_m=1e6,
                   bump_stiffness_n_per_m=1e6, rebound_deflection_m=0.01)


def test_softplus_is_overflow_safe_and_tends_to_the_ramp():
    eps = 2e-4
    x = np.array([-1.0, -10 * eps, 0.0, 10 * eps, 1.0])     # x/eps up to 5000: exp would overflow
    value = softplus(x, eps)
    np.testing.assert_allclose(value, eps * np.logaddexp(0.0, x / eps), rtol=1e-12, atol=1e-300)
    assert value[0] == 0.0 and value[-1] == 1.0 and value[2] == pytest.approx(eps * math.log(2))
    np.testing.assert_allclose(logistic(x, eps), 0.5 * (1 + np.tanh(x / (2 * eps))), atol=1e-15)


def test_cli_curve_json_spans_both_stops(capsys, tmp_path):
    png = tmp_path / "curve.png"
    assert main(["isolator", "curve", "--json", "--png", str(png)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"deflection_m", "force_n", "tangent_stiffness_n_per_m", "static_deflection_m",
            "stops"} <= set(doc)
    u = np.array(doc["deflection_m"])
    assert u[0] <= doc["stops"]["rebound"]["deflection_m"] - 0.010
    assert u[-1] >= doc["stops"]["bump"]["deflection_m"] + 0.010
    u_eq = doc["static_deflection_m"]
    assert np.interp(u_eq, u, doc["force_n"]) == pytest.approx(LOAD_N, rel=1e-3)
    assert png.stat().st_size > 10_000
    assert main(["isolator", "curve"]) == 0
    assert "bump stop" in capsys.readouterr().out


SNAPPING_DISC = dict(outer_diameter_m=100 * MM, inner_diameter_m=50 * MM, thickness_m=2 * MM,
                     free_height_m=5 * MM)                      # alpha = 2.5, kappa = 2087 N


def test_snap_through_detected_several_equilibria():
    # a single alpha = 2.5 disc held flat (own tangent -2.2e6 N/m) by a 1e6 N/m rubber: the
    # total tangent at equilibrium is negative and the load is met more than once
    disc = DiscSpring(**SNAPPING_DISC)
    rubber, sag = 1.0e6, 2 * MM
    load = rubber * sag + float(disc.force(disc.free_height_m))
    iso = HSLDSIsolator.from_operating_point(rubber, DiscStack(disc), load, disc.free_height_m)
    assert iso.static_equilibrium(load) == pytest.approx(sag, rel=1e-9)
    assert iso.tangent_stiffness(sag) < 0
    assert iso.equilibria(load).size >= 2
    with pytest.raises(SnapThroughError, match="several equilibria"):
        iso.check_stability(load, 0.5 * MM)


def test_snap_through_detected_negative_tangent_in_working_range():
    # rubber 2e6 N/m with the same disc: total tangent negative only for disc deflections
    # 4.25-5.75 mm. Equilibrium at 8 mm disc deflection (u = 7 mm, preload 1 mm) is the only
    # root (the local maximum of F is below the load), but +-3 mm reaches back into the dip.
    disc = DiscSpring(**SNAPPING_DISC)
    rubber, sag, preload = 2.0e6, 7 * MM, 1 * MM
    load = rubber * sag + float(disc.force(sag + preload))
    iso = HSLDSIsolator.from_operating_point(rubber, DiscStack(disc), load, sag + preload)
    assert iso.preload_deflection_m == pytest.approx(preload, rel=1e-9)
    assert iso.equilibria(load).size == 1
    assert iso.tangent_stiffness(sag) > 0
    assert iso.tangent_stiffness(4 * MM) < 0            # disc at 5 mm: flat
    assert iso.check_stability(load, 1 * MM) == pytest.approx(sag, rel=1e-9)
    with pytest.raises(SnapThroughError, match="negative tangent stiffness"):
        iso.check_stability(load, 3 * MM)


def test_equilibrium_outside_the_loaded_branch_is_refused(design):
    iso = design.isolator
    with pytest.raises(IsolatorDesignError, match="preload"):
        iso.static_equilibrium(0.5 * iso.preload_force_n)
    with pytest.raises(IsolatorDesignError, match="installed state"):
        iso.check_stability(LOAD_N, 1.5 * design.static_deflection_m)


@pytest.mark.parametrize("kwargs, match", [
    (dict(mass_kg=0.0, mounts=4, frequency_hz=0.63), "mass"),
    (dict(mass_kg=-1.0, mounts=4, frequency_hz=0.63), "mass"),
    (dict(mass_kg=6000.0, mounts=0, frequency_hz=0.63), "mounts"),
    (dict(mass_kg=6000.0, mounts=4), "exactly one"),
    (dict(mass_kg=6000.0, mounts=4, frequency_hz=0.63, target_stiffness_n_per_m=1e4),
     "exactly one"),
    (dict(mass_kg=6000.0, mounts=4, frequency_hz=10.0), "working range"),
    (dict(mass_kg=6000.0, mounts=4, frequency_hz=0.63, working_range_m=0.2), "working range"),
    (dict(mass_kg=6000.0, mounts=4, frequency_hz=0.63, working_range_m=0.0), "working range"),
])
def test_impossible_requests_name_the_requirement(kwargs, match):
    with pytest.raises(IsolatorDesignError, match=match):
        design_isolator(**kwargs)


def test_design_from_frequency():
    # its time (target under 1 s): scripts/benchmark_isolator.py, not a test
    result = design_isolator(MASS_KG, MOUNTS, frequency_hz=1.0)
    target = (2 * math.pi * 1.0) ** 2 * MASS_KG / MOUNTS
    assert result.target_stiffness_n_per_m == pytest.approx(target)
    assert result.tangent_stiffness_n_per_m == pytest.approx(target, rel=1e-6)


CONTRACT_KEYS = {"disc", "rubber_stiffness_n_per_m", "disc_deflection_at_equilibrium_m",
                 "target_stiffness_n_per_m", "tangent_stiffness_n_per_m", "static_deflection_m",
                 "linear_static_deflection_m", "working_range_m"}
DISC_KEYS = {"outer_diameter_m", "inner_diameter_m", "thickness_m", "free_height_m", "series",
             "parallel", "youngs_modulus_pa", "poisson_ratio"}


def test_cli_design_json_has_the_contract_keys(capsys):
    status = main(["isolator", "design", "--mass", "6000", "--mounts", "4", "--frequency",
                   "0.63", "--json"])
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    assert CONTRACT_KEYS <= data.keys()
    assert DISC_KEYS <= data["disc"].keys()
    assert isinstance(data["disc"]["series"], int) and isinstance(data["disc"]["parallel"], int)
    assert isinstance(data["working_range_m"], float) and data["working_range_m"] >= 0.015
    k = (2 * math.pi * 0.63) ** 2 * 6000 / 4
    assert data["target_stiffness_n_per_m"] == pytest.approx(k)
    assert data["tangent_stiffness_n_per_m"] == pytest.approx(k, rel=0.01)
    assert data["linear_static_deflection_m"] == pytest.approx(9.81 / (2 * math.pi * 0.63) ** 2)
    assert data["static_deflection_m"] < data["linear_static_deflection_m"]


def test_cli_table_and_zero_mass(capsys):
    assert main(["isolator", "design", "--mass", "6000", "--mounts", "4", "--frequency",
                 "0.63"]) == 0
    assert "static deflection (HSLDS)" in capsys.readouterr().out
    status = main(["isolator", "design", "--mass", "0", "--mounts", "4", "--frequency", "0.63"])
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "mass" in lines[0]
    assert captured.out == ""


def test_figures_build(design):
    from rail_mbs.isolator.plots import plot_fig9, plot_fig12, plot_fig13

    assert len(plot_fig9().axes) == 2
    fig12 = plot_fig12(design)
    assert len(fig12.axes) == 2
    fig13 = plot_fig13(frequencies_hz=[0.5, 1.5])
    line = fig13.axes[0].get_lines()[1]                 # HSLDS static deflection (mm)
    assert np.all(np.isfinite(line.get_ydata()))
    import matplotlib.pyplot as plt

    plt.close("all")


def test_bad_isolator_arguments():
    disc = DiscSpring(100 * MM, 50 * MM, 2 * MM, 2 * MM)
    with pytest.raises(InputError, match="rubber_stiffness"):
        HSLDSIsolator(0.0, DiscStack(disc), 0.001)
    with pytest.raises(InputError, match="preload_deflection_m"):
        HSLDSIsolator(1e4, DiscStack(disc), -0.001)
    with pytest.raises(IsolatorDesignError, match="preload stop"):
        # the disc alone carries more than the load when flat
        HSLDSIsolator.from_operating_point(1e4, DiscStack(disc), 10.0, 2 * MM)


def test_exudyn_static_solve_settles_at_the_design_point(design):
    """The compiled force law in a CartesianSpringDamper with markers [lower = absorber,
    upper = car body (here ground)]: the displacement y_upper - y_lower is the compression u,
    the returned f_y = F(u) acts +F on the absorber (up) and -F on the car body."""
    exu = pytest.importorskip("exudyn")
    from exudyn.advancedUtilities import CreateSymbolicUserFunction
    from exudyn.itemInterface import (CartesianSpringDamper, LoadMassProportional,
                                      MarkerBodyMass, MarkerBodyPosition, MassPoint2D,
                                      NodePoint2D, ObjectGround)

    iso, gravity = design.isolator, 9.81
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    node = mbs.AddNode(NodePoint2D(referenceCoordinates=[0.0, 0.0]))
    mass = mbs.AddObject(MassPoint2D(nodeNumber=node, mass=design.static_load_n / gravity))
    markers = [mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=[0.0, 0.0, 0.0]))
               for b in (mass, ground)]
    spring = mbs.AddObject(CartesianSpringDamper(markerNumbers=markers,
                                                 stiffness=[1e6, 0.0, 0.0]))

    def mount_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        return [1e6 * displacement[0], iso.force_law(displacement[1]), 0.0]

    compiled = CreateSymbolicUserFunction(mbs, mount_force, "springForceUserFunction", spring)
    mbs.SetObjectParameter(spring, "springForceUserFunction", compiled)
    mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=mass)),
                                     loadVector=[0.0, -gravity, 0.0]))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.staticSolver.verboseMode = 0
    settings.solution.file.write = False
    settings.staticSolver.newton.absoluteTolerance = 1e-6
    mbs.SolveStatic(settings, updateInitialValues=True)
    sag = -mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates)[1]
    system.Reset()
    assert sag == pytest.approx(design.static_deflection_m, rel=1e-6)


# -- mount hardware as data ---------------------------------------------------------------------
def _vehicle_with_mount(tmp_path, section: str, name="frozen.toml"):
    from rail_mbs.data import data_dir

    text = (data_dir("models") / "crh-trailer.toml").read_text()
    path = tmp_path / name
    path.write_text(text.replace('isolator = "linear"', 'isolator = "hslds"') + "\n" + section)
    return path


def test_frozen_design_reproduces_the_automatic_mount_and_run(tmp_path, capsys):
    """`isolator design --toml` for the vehicle's own request, appended to the vehicle file:
    the same force law to the last bit, the same equilibrium, the same run."""
    from rail_mbs.isolator.design import design_hslds_mounts
    from rail_mbs.mbs.simulation import Scenario, simulate
    from rail_mbs.vehicle.definition import Vehicle

    auto = Vehicle.load().with_isolator("hslds")
    want = design_hslds_mounts(auto)
    section = tmp_path / "mount.toml"
    assert main(["isolator", "design", "--mass", "6000", "--mounts", "4", "--stiffness",
                 repr(auto.absorber.stiffness_per_side / 2), "--working-range",
                 repr(auto.absorber.working_range), "--toml", str(section)]) == 0
    assert "wrote" in capsys.readouterr().out
    frozen = Vehicle.load(_vehicle_with_mount(tmp_path, section.read_text()))
    assert frozen.hslds_mount is not None and frozen.hslds_mount.series == want.stack.series
    got = design_hslds_mounts(frozen)
    assert got.origin.endswith("frozen.toml") and want.origin == "design"
    assert got.isolator.force_law_coefficients == want.isolator.force_law_coefficients
    assert got.isolator.stops == want.isolator.stops
    assert got.static_deflection_m == want.static_deflection_m
    scenario = Scenario(duration_s=1.5, seed=3, scale=2.0)
    a, b = simulate(auto, scenario), simulate(frozen, scenario)
    np.testing.assert_array_equal(a.signals["isolator_front_deflection"],
                                  b.signals["isolator_front_deflection"])
    # the section printed without FILE is the same text; a vehicle round-trips through to_dict
    assert main(["isolator", "design", "--mass", "6000", "--mounts", "4", "--stiffness",
                 repr(auto.absorber.stiffness_per_side / 2), "--working-range",
                 repr(auto.absorber.working_range), "--toml"]) == 0
    assert capsys.readouterr().out == section.read_text()
    assert Vehicle.from_dict(frozen.to_dict()).hslds_mount == frozen.hslds_mount


def test_edited_mount_hardware_moves_the_equilibrium_as_the_force_balance_says(tmp_path):
    from rail_mbs.isolator.design import design_hslds_mounts
    from rail_mbs.vehicle.definition import Vehicle

    base = design_hslds_mounts(Vehicle.load())
    hw = base.hardware()
    seat = base.stack.free_length_m - hw.pop("preload_deflection")
    hw["seat_height"] = seat                            # the same preload, given as seat height
    hw["rubber_stiffness"] *= 1.15
    body = "[hslds_mount]\n" + "".join(f"{k} = {v!r}\n" for k, v in hw.items())
    vehicle = Vehicle.load(_vehicle_with_mount(tmp_path, body))
    design = design_hslds_mounts(vehicle)
    iso, disc = design.isolator, design.disc
    u = design.static_deflection_m
    # k_z' u + n_p F_d((X_pre + u)/n_s) = W, with X_pre = free length - seat height
    x_pre = base.stack.free_length_m - seat
    assert iso.preload_deflection_m == pytest.approx(base.isolator.preload_deflection_m, rel=1e-12)
    balance = hw["rubber_stiffness"] * u + base.stack.parallel * float(
        disc.force((x_pre + u) / base.stack.series))
    assert balance == pytest.approx(LOAD_N, rel=1e-9)
    assert u < base.static_deflection_m                 # stiffer rubber: less sag
    # a sweep can vary the hardware by its dotted key
    softer = vehicle.with_overrides({"hslds_mount.rubber_stiffness": 0.85 * 17239.0})
    assert design_hslds_mounts(softer).static_deflection_m > u
    with pytest.raises(VehicleFileError, match="no \\[hslds_mount\\] section"):
        Vehicle.load().with_overrides({"hslds_mount.rubber_stiffness": 1e4})


@pytest.mark.parametrize("edit, match", [
    (lambda hw: hw.pop("rubber_stiffness"), r"hslds_mount\.rubber_stiffness is missing"),
    (lambda hw: hw.update(rubber_stifness=1.0), r"unknown key hslds_mount\.rubber_stifness.*"
                                                r"rubber_stiffness"),
    (lambda hw: hw.update(series=2.5), r"hslds_mount\.series = 2\.5: must be an integer >= 1"),
    (lambda hw: hw.update(seat_height=0.2), "exactly one of preload_deflection and seat_height"),
    (lambda hw: hw.update(bump_stop_deflection=1.0), "beyond the stack's own travel"),
    (lambda hw: hw.update(preload_deflection=0.0), r"\[hslds_mount\]: load .* exceeds"),
])
def test_bad_mount_hardware_is_one_line_naming_file_and_key(tmp_path, edit, match, capsys):
    from rail_mbs.isolator.design import design_hslds_mounts
    from rail_mbs.vehicle.definition import Vehicle

    hw = design_hslds_mounts(Vehicle.load()).hardware()
    edit(hw)
    body = "[hslds_mount]\n" + "".join(f"{k} = {v!r}\n" for k, v in hw.items())
    path = _vehicle_with_mount(tmp_path, body, "bad.toml")
    with pytest.raises(VehicleFileError, match=match):
        design_hslds_mounts(Vehicle.load(path))
    assert main(["isolator", "curve", "--model", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.toml" in err


# -- tolerance study on the sweep machinery --------------------------------------------------------
def test_tolerance_sweep_cases_and_seat_adjustment_follow_the_force_balance():
    from pathlib import Path

    from rail_mbs.isolator.design import design_hslds_mounts, mount_tolerance_metrics
    from rail_mbs.sweep.exudyn_engine import evaluate_case
    from rail_mbs.sweep.run import load_sweep
    from rail_mbs.vehicle.definition import Vehicle

    sweep = load_sweep(Path(__file__).parents[1] / "scripts" / "sweeps" / "hslds_tolerance.toml")
    cases = sweep.expand()
    assert len(cases) == 14 and {c.params.get("seat_adjust") for c in cases} == {False, True}
    frozen = Vehicle.load("crh-trailer-hslds")
    nominal = mount_tolerance_metrics(design_hslds_mounts(frozen))
    assert abs(nominal["equilibrium_offset_m"]) < 1e-12 and abs(nominal["tangent_error"]) < 1e-9
    hw, base = frozen.hslds_mount, design_hslds_mounts(frozen)
    # equipment mass +10 % on the hardware as built: 1.1 W more than the mount's soft tangent
    # can take within the bump clearance (W/10 / k = 63 mm > 35 mm), so it settles on the bump
    # stop's onset, where k_z u + n_p F_d((X_pre + u)/n_s) + F_stop(u) = 1.1 W (disc law direct)
    heavy = evaluate_case({"model": "crh-trailer-hslds", "speed_kmh": 350.0, "duration": 26.0,
                           "absorber.mass": 6600.0})["isolator"]
    u = heavy["static_deflection_m"]
    assert heavy["equilibrium_offset_m"] == pytest.approx(
        u + hw.preload_deflection - hw.series * hw.free_height, abs=1e-12)
    balance = hw.rubber_stiffness * u + hw.parallel * float(
        base.disc.force((hw.preload_deflection + u) / hw.series))
    stop = float(base.isolator.stops.elastic_force(u))
    assert balance + stop == pytest.approx(1.1 * LOAD_N, rel=1e-9)
    assert 0.0 < stop < 0.1 * LOAD_N and u > hw.bump_stop_deflection - 10 * base.stops.smoothing_m
    assert heavy["equilibrium_offset_m"] > 0.0 and heavy["working_range_margin_m"] < \
        nominal["working_range_margin_m"]
    # ... and with the seat re-set on installation the discs are flat again: the tangent is the
    # closed form k_z + (n_p/n_s)(kappa/t)(1 - alpha^2/2), whatever the load
    adjusted = evaluate_case({"model": "crh-trailer-hslds", "speed_kmh": 350.0, "duration": 26.0,
                              "absorber.mass": 6600.0, "seat_adjust": True,
                              "hslds_mount.youngs_modulus": 1.05 * 206e9})["isolator"]
    disc = base.disc
    kappa = 1.05 * disc.kappa
    flat = hw.rubber_stiffness + hw.parallel / hw.series * kappa / disc.thickness_m * (
        1.0 - 0.5 * disc.alpha ** 2)
    assert abs(adjusted["equilibrium_offset_m"]) < 1e-9 and adjusted["stop_contact_fraction"] == 0
    assert adjusted["working_range_margin_m"] > 0.0
    assert adjusted["tangent_stiffness_n_per_m"] == pytest.approx(flat, rel=1e-9)
    assert adjusted["tangent_error"] == pytest.approx(flat / TARGET - 1.0, rel=1e-6)
