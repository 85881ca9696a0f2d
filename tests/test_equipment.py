"""The equipment list: schema, and the linear model of several units anywhere on the car body.

Independent routes: the short form against the list, a negligible unit against none, two units
against one of twice the size, hand-assembled matrices, the covariance against the spectral route.
"""

import math

import numpy as np
import pytest

from rail_mbs.errors import VehicleFileError
from rail_mbs.linear.covariance import sperling_covariance
from rail_mbs.linear.modal import modal_analysis
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.indices import sperling_from_psd
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle
from rail_mbs.vehicle.elements import force_elements, free_free_beta_l

POINTS = ("centre", "leading", "trailing")
# a fine grid far beyond the vehicle's range, so the spectral route is an accurate integral
F_FINE = np.concatenate([np.arange(0.002, 5, 0.002), np.arange(5, 120, 0.02)])


def unit(name, position, mass=2400.0, inertia=1000.0, span=0.9, k=None, c=None, **extra):
    """A unit table; stiffness for an 8 Hz bounce and 10 % damping unless given."""
    omega = 2 * math.pi * 8.0
    k = mass * omega ** 2 / 2 if k is None else k
    c = 2 * 0.1 * mass * omega / 2 if c is None else c
    return {"name": name, "mass": mass, "pitch_inertia": inertia, "position": position,
            "half_support_span": span, "stiffness_per_support": k, "damping_per_support": c,
            **extra}


def with_units(base: Vehicle, *units, **sections) -> Vehicle:
    data = base.to_dict()
    data.pop("absorber", None)
    data.pop("hslds_mount", None)
    data["equipment"] = list(units)
    data.update(sections)
    return Vehicle.from_dict(data, origin="test.toml")


def centre_unit(absorber, name="absorber"):
    return unit(name, 0.0, absorber.mass, absorber.pitch_inertia,
                absorber.half_support_span, absorber.stiffness_per_support,
                absorber.damping_per_support)


@pytest.fixture(scope="module")
def spectrum():
    return load_spectrum("german-high")


@pytest.fixture(scope="module")
def flexible():
    return Vehicle.load("crh-trailer-flexible")


def sperling(vehicle, spectrum, speed_kmh=350.0, f=None):
    psd = pem_psd(LinearModel.from_vehicle(vehicle), spectrum, speed_kmh, f)
    return {p: sperling_from_psd(psd.f_hz, psd[p]) for p in POINTS}


# ----------------------------------------------------------------------------- schema
def test_every_problem_of_the_list_is_named_with_file_key_and_rule(vehicle):
    data = vehicle.to_dict()
    data.pop("absorber")
    bad = unit("Trafo", 0.0)                       # upper case: not a name
    dup = [unit("tank", 2.0), unit("tank", -2.0)]
    missing = unit("box", 1.0)
    del missing["pitch_inertia"]
    tonnes = unit("pump", 3.0, mass=2.4e6, k=1e6, c=1e4)   # a typing mistake
    data["equipment"] = [bad, *dup, missing, tonnes, {**unit("fan", 1.0), "colour": "red"}]
    with pytest.raises(VehicleFileError) as info:
        Vehicle.from_dict(data, origin="v.toml")
    text = str(info.value)
    assert text.startswith("5 problems: ")
    for needle in ("v.toml: equipment[0].name = 'Trafo': must be a name",
                   "v.toml: equipment.tank.name = 'tank': must be unique",
                   "v.toml: equipment.box.pitch_inertia is missing",
                   "v.toml: equipment.pump.mass = 2400000.0: outside the plausible range",
                   "v.toml: unknown key equipment.fan.colour"):
        assert needle in text, text


def test_supports_must_lie_on_the_car_body(vehicle, flexible):
    # rigid body without a length: within the bogie centres (8.9 m) + 5 m
    with_units(vehicle, unit("tank", 13.0, span=0.9))
    with pytest.raises(VehicleFileError, match=r"equipment\.tank\.position: the front support at "
                                               r"x = \+14\.4 m.*bogie_half_spacing \+ 5 m = 13\.9 m"):
        with_units(vehicle, unit("tank", 13.5, span=0.9))
    # the flexible body: its length, 25 m
    with pytest.raises(VehicleFileError, match=r"car_body\.length / 2 = 12\.5 m"):
        with_units(flexible, unit("tank", -12.0, span=0.9))


def test_overlapping_units_are_a_warning_not_an_error(vehicle):
    v = with_units(vehicle, unit("fan", 1.0), unit("tank", 2.5), unit("box", 6.0))
    assert len(v.warnings) == 1 and "'fan'" in v.warnings[0] and "'tank'" in v.warnings[0]
    assert with_units(vehicle, unit("fan", 1.0)).warnings == []


def test_short_form_and_list_and_the_two_spellings(vehicle):
    data = vehicle.to_dict()
    data["equipment"] = [unit("tank", 3.0)]
    with pytest.raises(VehicleFileError, match="either \\[absorber\\].*or \\[\\[equipment\\]\\]"):
        Vehicle.from_dict(data, origin="v.toml")
    data = vehicle.to_dict()
    data["absorber"]["stiffness_per_support"] = 1e5   # and stiffness_per_side is still there
    with pytest.raises(VehicleFileError, match="absorber.stiffness_per_support and its old name "
                                               "absorber.stiffness_per_side are both given"):
        Vehicle.from_dict(data, origin="v.toml")
    old = vehicle.to_dict()   # the old spelling, as files of earlier versions
    assert "stiffness_per_side" in old["absorber"]
    new = vehicle.to_dict()
    new["absorber"]["stiffness_per_support"] = new["absorber"].pop("stiffness_per_side")
    new["absorber"]["damping_per_support"] = new["absorber"].pop("damping_per_side")
    assert Vehicle.from_dict(new).digest == Vehicle.from_dict(old).digest == vehicle.digest


def test_unit_hardware_tables_name_units(vehicle):
    mount = Vehicle.load("crh-trailer-hslds").hslds_mount.to_dict()
    v = with_units(vehicle, unit("tank", 3.0, isolator="hslds"), unit("box", -3.0),
                   hslds_mounts={"tank": mount})
    assert v.mount_hardware("tank").to_dict() == mount and v.mount_hardware("box") is None
    assert Vehicle.from_dict(v.to_dict()).digest == v.digest
    with pytest.raises(VehicleFileError, match=r"\[hslds_mounts.tnak\]: no equipment unit "
                                               r"'tnak' \(did you mean 'tank'\?"):
        with_units(vehicle, unit("tank", 3.0), hslds_mounts={"tnak": mount})
    with pytest.raises(VehicleFileError, match="hslds_mounts.tank.thickness is missing"):
        with_units(vehicle, unit("tank", 3.0),
                   hslds_mounts={"tank": {k: v for k, v in mount.items() if k != "thickness"}})


def test_overrides_of_units_and_of_both_spellings(vehicle):
    v = with_units(vehicle, unit("converter_front", 5.5), unit("converter_rear", -5.5))
    moved = v.with_overrides({"equipment.converter_front.position": 3.0})
    assert moved.unit("converter_front").position == 3.0
    assert moved.unit("converter_rear") == v.unit("converter_rear")
    assert "equipment.converter_front.position = 3" in moved.name
    with pytest.raises(VehicleFileError, match="no equipment unit 'converter_middle'"):
        v.with_overrides({"equipment.converter_middle.mass": 1.0})
    with pytest.raises(VehicleFileError, match="not a key of an equipment unit"):
        v.with_overrides({"equipment.converter_rear.possition": 1.0})
    for key in ("absorber.stiffness_per_support", "absorber.stiffness_per_side"):
        assert vehicle.with_overrides({key: 5e4}).absorber.stiffness_per_support == 5e4


# ----------------------------------------------------------------------------- linear model
def test_one_unit_at_the_centre_is_the_short_form(vehicle, flexible, spectrum):
    for base in (vehicle, flexible):
        listed = with_units(base, centre_unit(base.absorber))
        a, b = LinearModel.from_vehicle(base), LinearModel.from_vehicle(listed)
        for name in ("M", "C", "K", "K_w", "C_w"):
            np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-12, atol=0)
        assert a.dofs[6:8] == ["z_e", "theta_e"] and b.dofs[6:8] == ["z_absorber",
                                                                     "theta_absorber"]
        modes_a = modal_analysis(a.M, a.C, a.K, a.dofs)
        modes_b = modal_analysis(b.M, b.C, b.K, b.dofs)
        assert [m.name for m in modes_a] == [m.name for m in modes_b]
        assert "absorber bounce" in [m.name for m in modes_b]
        for ma, mb in zip(modes_a, modes_b):
            assert mb.frequency_hz == pytest.approx(ma.frequency_hz, rel=1e-12)
            assert mb.damping_ratio == pytest.approx(ma.damping_ratio, rel=1e-10)
        wa, wb = sperling(base, spectrum), sperling(listed, spectrum)
        for p in POINTS:
            assert wb[p] == pytest.approx(wa[p], rel=1e-12)
        assert [e.name for e in force_elements(base)][-2:] == ["absorber front", "absorber rear"]


def test_a_one_kilogram_unit_leaves_the_car_body_alone(vehicle, flexible, spectrum):
    for base in (vehicle.without_absorber(), flexible.without_absorber()):
        bare = sperling(base, spectrum)
        light = sperling(with_units(base, unit("box", 4.0, mass=1.0, inertia=0.3, span=0.4)),
                         spectrum)
        for p in POINTS:
            assert abs(light[p] - bare[p]) < 1e-4


def test_two_identical_units_at_one_place_are_one_of_twice_the_size(vehicle, flexible,
                                                                     spectrum):
    for base in (vehicle, flexible):
        one = unit("double", 4.0, mass=4800.0, inertia=2000.0, k=2 * 6e6, c=2 * 1.2e4)
        pair = [unit(n, 4.0, mass=2400.0, inertia=1000.0, k=6e6, c=1.2e4)
                for n in ("left", "right")]
        w_one = sperling(with_units(base, one), spectrum)
        w_two = sperling(with_units(base, *pair), spectrum)
        for p in POINTS:
            assert w_two[p] == pytest.approx(w_one[p], rel=1e-9)


def unit_matrix_entries(x0, span, k, shapes):
    """The support stiffness (or damping) k of a unit at x0 on supports x0 +/- span, by hand:
    rows/columns (z_b, theta_b, z_u, theta_u, q_1 ... q_n); shapes(x) the bending shapes."""
    n = 4 + len(shapes(x0))
    K = np.zeros((n, n))
    xs = {+1: x0 + span, -1: x0 - span}
    K[0, 0] = 2 * k
    K[0, 1] = K[1, 0] = -2 * k * x0
    K[1, 1] = 2 * k * (x0 ** 2 + span ** 2)
    K[0, 2] = K[2, 0] = -2 * k
    K[1, 2] = K[2, 1] = 2 * k * x0
    K[1, 3] = K[3, 1] = -2 * k * span ** 2
    K[2, 2] = 2 * k
    K[3, 3] = 2 * k * span ** 2
    for s, x in xs.items():
        phi = shapes(x)
        q = slice(4, n)
        K[q, q] += k * np.outer(phi, phi)
        for row, factor in ((0, 1.0), (1, -x), (2, -1.0), (3, s * span)):
            K[row, q] += k * factor * phi
            K[q, row] += k * factor * phi
    return K


def beam_shapes(length, n_modes):
    """phi_k(x) of the free-free beam, the textbook form (each modal mass the body mass)."""
    def shapes(x):
        xi = x + 0.5 * length
        out = []
        for k in range(1, n_modes + 1):
            b = free_free_beta_l(k) / length
            bl = b * length
            sigma = (math.cosh(bl) - math.cos(bl)) / (math.sinh(bl) - math.sin(bl))
            out.append(math.cosh(b * xi) + math.cos(b * xi)
                       - sigma * (math.sinh(b * xi) + math.sin(b * xi)))
        return np.array(out)
    return shapes


@pytest.mark.parametrize("flexible_body", [False, True])
def test_matrices_of_an_off_centre_unit_by_hand(vehicle, flexible, flexible_body):
    base = (flexible if flexible_body else vehicle).without_absorber()
    x0, span, k, c, m, J = 3.7, 0.8, 2.2e6, 1.3e4, 2400.0, 900.0
    v = with_units(base, unit("tank", x0, mass=m, inertia=J, span=span, k=k, c=c))
    bare, model = LinearModel.from_vehicle(base), LinearModel.from_vehicle(v)
    n_q = base.car_body.bending_modes
    assert model.dofs[6:8] == ["z_tank", "theta_tank"] and model.n_dof == 8 + n_q
    shapes = beam_shapes(base.car_body.length, n_q) if flexible_body else (lambda x: np.zeros(0))
    # the bare car's matrices, padded with the unit's two DOFs after the bogies
    order = [0, 1, 2, 3, 4, 5] + [8 + i for i in range(n_q)]   # bare DOF -> DOF of v
    rows = [0, 1, 6, 7] + [8 + i for i in range(n_q)]          # hand rows -> DOF of v
    for name, value in (("K", k), ("C", c)):
        expected = np.zeros((model.n_dof, model.n_dof))
        expected[np.ix_(order, order)] = getattr(bare, name)
        expected[np.ix_(rows, rows)] += unit_matrix_entries(x0, span, value, shapes)
        np.testing.assert_allclose(getattr(model, name), expected, rtol=1e-9,
                                   atol=1e-9 * np.abs(expected).max())
    M = np.zeros((model.n_dof, model.n_dof))
    M[np.ix_(order, order)] = bare.M
    M[6, 6], M[7, 7] = m, J
    np.testing.assert_array_equal(model.M, M)
    # the wheel inputs do not see the unit
    np.testing.assert_array_equal(model.K_w[order], bare.K_w)
    assert not model.K_w[6:8].any()


def three_units(base):
    ab = base.absorber
    return with_units(base.without_absorber(), centre_unit(ab, "transformer"),
                      unit("converter_front", 5.5), unit("converter_rear", -5.5))


def test_units_name_their_modes(vehicle):
    model = LinearModel.from_vehicle(three_units(vehicle))
    names = [m.name for m in modal_analysis(model.M, model.C, model.K, model.dofs)]
    for expected in ("transformer bounce", "transformer pitch", "converter_front bounce",
                     "converter_rear bounce", "converter_front pitch"):
        assert any(expected in n for n in names), names


@pytest.mark.parametrize("speed_kmh", [250.0, 350.0])
def test_covariance_route_agrees_for_three_units(vehicle, flexible, spectrum, speed_kmh):
    for base in (vehicle, flexible):
        model = LinearModel.from_vehicle(three_units(base))
        cov = sperling_covariance(model, spectrum, speed_kmh / 3.6)
        psd = pem_psd(model, spectrum.with_band(1e-3, 1e6), speed_kmh, F_FINE)
        for p in POINTS:
            assert cov.sperling[p] == pytest.approx(sperling_from_psd(F_FINE, psd[p]), abs=1e-3)


def test_absorber_keys_on_a_list_set_its_largest_unit(vehicle):
    """Items made for one unit (re-tunes, Fig. 16, the optimisation) override absorber.<key>:
    on an equipment list that is the largest unit, fixed before the overrides apply (a lighter
    mass does not move the target to another unit)."""
    v = with_units(vehicle, unit("converter_front", 5.5), centre_unit(vehicle.absorber, "big"),
                   unit("converter_rear", -5.5))
    assert v.absorber.name == "big"
    w = v.with_overrides({"absorber.mass": 500.0, "absorber.pitch_inertia": 900.0,
                          "absorber.stiffness_per_side": 1e4})
    assert (w.unit("big").mass, w.unit("big").pitch_inertia,
            w.unit("big").stiffness_per_support) == (500.0, 900.0, 1e4)
    assert w.unit("converter_front") == v.unit("converter_front")
    with pytest.raises(VehicleFileError, match="has no absorber"):
        vehicle.without_absorber().with_overrides({"absorber.mass": 1.0})
