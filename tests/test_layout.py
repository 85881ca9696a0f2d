"""The layout study: each layout's row is its direct run; the sags are m g / (2 k) for the
linear mounts and the HSLDS design's own, and the HSLDS tangent is the tuned stiffness."""

import pytest

from rail_mbs.absorber.tuning import tune_unit
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.indices import point_ride_indices
from rail_mbs.studies.layout import layout_overrides, layout_study
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle

MODEL = "crh-trailer-3-equipment"


def test_layout_rows_are_their_direct_runs():
    study = layout_study(MODEL, (350.0,), progress=False, workers=1)
    v = Vehicle.load(MODEL)
    overrides, sag, _ = layout_overrides(v)
    spectrum = load_spectrum("german-high")
    for name in ("vehicle file", "passive", "hslds"):
        variant = v.with_overrides(overrides[name]) if overrides[name] else v
        direct = point_ride_indices(pem_psd(LinearModel.from_vehicle(variant), spectrum, 350.0),
                                    5.0, ("centre", "leading", "trailing"))
        for p in ("centre", "leading", "trailing"):
            assert study.sperling[name][p][0] == pytest.approx(direct["sperling"][p], rel=1e-12)
    for unit in v.equipment:
        k = overrides["passive"][f"equipment.{unit.name}.stiffness_per_support"]
        assert sag["passive"][unit.name] == pytest.approx(unit.mass * 9.81 / (2 * k))
        tuned = tune_unit(v, unit.name).stiffness_per_support_n_per_m
        assert overrides["tuned"][f"equipment.{unit.name}.stiffness_per_support"] == tuned
        # the HSLDS tangent meets the tuned stiffness (the design's +-20 % band, far closer)
        assert overrides["hslds"][f"equipment.{unit.name}.stiffness_per_support"] == \
            pytest.approx(tuned, rel=0.05)
        assert sag["hslds"][unit.name] < 0.2 * sag["tuned"][unit.name]
