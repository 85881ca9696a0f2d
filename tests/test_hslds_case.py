"""HSLDS studies on a car with several units: the studied (largest) unit on HSLDS mounts, the
others as in the file (the converters' 8 Hz mounts admit no HSLDS design)."""
import pytest

from rail_mbs import Vehicle
from rail_mbs.errors import InputError
from rail_mbs.isolator.design import design_hslds_mounts
from rail_mbs.mbs.build import build_exudyn_vehicle


def test_one_unit_keeps_the_isolator_override():
    vehicle = Vehicle.load("crh-trailer")
    case, isolator = vehicle.hslds_case()
    assert case is vehicle and isolator == "hslds"


def test_several_units_put_only_the_largest_on_hslds():
    vehicle = Vehicle.load("crh-trailer-3-equipment")
    case, isolator = vehicle.hslds_case()
    assert isolator is None
    kinds = {u.name: u.isolator for u in case.equipment}
    assert kinds == {u.name: ("hslds" if u.name == vehicle.absorber.name else u.isolator)
                     for u in vehicle.equipment}
    assert case.absorber.mass == max(u.mass for u in vehicle.equipment)
    # every unit on HSLDS cannot be built: the stiff converter mounts have no design
    with pytest.raises(InputError, match="converter"):
        build_exudyn_vehicle(vehicle, "hslds").close()


def test_the_studied_unit_settles_at_its_own_hslds_design():
    vehicle = Vehicle.load("crh-trailer-3-equipment")
    case, isolator = vehicle.hslds_case()
    design = design_hslds_mounts(case, case.absorber.name)
    with build_exudyn_vehicle(case, isolator) as model:
        model.solve_static()
        for support in model.supports:
            if support.unit == case.absorber.name:
                assert support.kind == "hslds"
                assert support.static_deflection_m == pytest.approx(
                    design.static_deflection_m, rel=1e-3)
            else:
                assert support.kind == "linear"
                # a linear support carries its half of the unit's weight: m g / (2 k)
                unit = case.unit(support.unit)
                assert support.static_deflection_m == pytest.approx(
                    unit.mass * 9.81 / 2 / unit.stiffness_per_support, rel=1e-3)
