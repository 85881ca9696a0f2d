"""Where to hang a unit: each row of the placement study equals its direct run; the bending
nodes are the free-free beam's (0.224 L from the ends); the short form is refused."""

import numpy as np
import pytest

from rail_mbs.errors import InputError
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.indices import point_ride_indices
from rail_mbs.studies.placement import bending_nodes_m, placement_positions, placement_study
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle

FLEX = "crh-trailer-flexible-3-equipment"


def test_each_row_is_its_direct_run():
    study = placement_study(FLEX, "converter_front", step_m=5.0, progress=False, workers=1)
    assert study.positions_m == [-10.0, -5.0, 0.0, 5.0, 10.0]
    spectrum = load_spectrum("german-high")
    base = Vehicle.load(FLEX)
    for i in (0, 3):
        x = study.positions_m[i]
        for body, extra in (("flexible", {}), ("rigid", {"car_body.bending_modes": 0})):
            v = base.with_overrides({"equipment.converter_front.position": x, **extra})
            direct = point_ride_indices(pem_psd(LinearModel.from_vehicle(v), spectrum, 350.0),
                                        5.0, ("centre", "leading", "trailing"))
            for p in ("centre", "leading", "trailing"):
                assert study.sperling[body][p][i] == pytest.approx(direct["sperling"][p],
                                                                   rel=1e-12)
    worst = study.worst("flexible")
    assert study.best("flexible") == (study.positions_m[int(np.argmin(worst))], min(worst))


def test_nodes_and_positions():
    v = Vehicle.load(FLEX)
    nodes = bending_nodes_m(v)
    assert nodes[1] == pytest.approx((0.5 - 0.2242) * 25.0, abs=2e-3) and nodes[0] == -nodes[1]
    assert bending_nodes_m(Vehicle.load("crh-trailer-3-equipment")) == []
    positions = placement_positions(v, "converter_front", 0.5)
    assert positions[-1] == 11.5 and positions[0] == -11.5   # 12.5 m - 0.9 m span
    with pytest.raises(InputError, match="short form has no position key"):
        placement_study("crh-trailer", "absorber", progress=False)
