"""The HSLDS tolerance study: the mount's static numbers against an independent force law, the
seat re-set's closed forms, and the study on the sweep machinery (two tolerances, short runs)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.optimize import brentq

from rail_mbs.errors import InputError, IsolatorDesignError
from rail_mbs.isolator.design import (
    design_hslds_mounts, mount_tolerance_metrics, with_seat_adjusted, write_frozen_mount,
)
from rail_mbs.studies import HSLDS_TOLERANCES, hslds_tolerance_sweep, hslds_tolerance_study
from rail_mbs.vehicle.definition import GRAVITY, Vehicle

MODEL = "crh-trailer-hslds"


@pytest.fixture(scope="module")
def frozen():
    return Vehicle.load(MODEL)


def _disc_force(hw, x, youngs_modulus):
    """Almen–László disc force (N) at deflection x (m), written out from the hardware numbers
    (not through the library's DiscSpring)."""
    d_ratio = hw.outer_diameter / hw.inner_diameter
    k1 = (1 / math.pi) * ((d_ratio - 1) / d_ratio) ** 2 / (
        (d_ratio + 1) / (d_ratio - 1) - 2 / math.log(d_ratio))
    kappa = 4 * youngs_modulus / (1 - hw.poisson_ratio ** 2) * hw.thickness ** 4 / (
        k1 * hw.outer_diameter ** 2)
    xs, a = x / hw.thickness, hw.free_height / hw.thickness
    return kappa * xs * (0.5 * xs * xs - 1.5 * a * xs + a * a + 1)


def _mount_force(hw, u, youngs_modulus, rubber_stiffness):
    """Rubber + stack + the two stops' smooth contact springs (the stops ε ln(1 + e^{p/ε}) of
    the penetration p), compression u (m) from the installed state."""
    eps = hw.stop_smoothing

    def ramp(p):
        return max(p, 0.0) + eps * math.log1p(math.exp(-abs(p) / eps))

    stack = hw.parallel * _disc_force(hw, (hw.preload_deflection + u) / hw.series, youngs_modulus)
    stops = (hw.bump_stop_stiffness * ramp(u - hw.bump_stop_deflection)
             - hw.rebound_stop_stiffness * ramp(-hw.rebound_stop_free_play - u))
    return rubber_stiffness * u + stack + stops


@pytest.mark.parametrize("key, factor", [
    ("absorber.mass", 0.9), ("absorber.mass", 1.1),
    ("hslds_mount.youngs_modulus", 0.95), ("hslds_mount.youngs_modulus", 1.05),
    ("hslds_mount.rubber_stiffness", 0.85), ("hslds_mount.rubber_stiffness", 1.15),
])
def test_as_built_offset_and_tangent_follow_an_independent_root_find(frozen, key, factor):
    hw, ab = frozen.hslds_mount, frozen.absorber
    nominal = {"absorber.mass": ab.mass, "hslds_mount.youngs_modulus": hw.youngs_modulus,
               "hslds_mount.rubber_stiffness": hw.rubber_stiffness}
    value = nominal[key] * factor
    metrics = mount_tolerance_metrics(design_hslds_mounts(frozen.with_overrides({key: value})))
    E = value if key == "hslds_mount.youngs_modulus" else hw.youngs_modulus
    k_z = value if key == "hslds_mount.rubber_stiffness" else hw.rubber_stiffness
    load = (value if key == "absorber.mass" else ab.mass) * GRAVITY / ab.mounts
    # F(u) = W between 5 mm beyond the rebound stop and 5 mm beyond the bump stop: one root
    u_eq = brentq(lambda u: _mount_force(hw, u, E, k_z) - load, -0.005,
                  hw.bump_stop_deflection + 0.005, xtol=1e-14)
    assert metrics["static_deflection_m"] == pytest.approx(u_eq, abs=1e-9)
    offset = hw.preload_deflection + u_eq - hw.series * hw.free_height
    assert metrics["equilibrium_offset_m"] == pytest.approx(offset, abs=1e-9)
    h = 1e-7   # the law is C-infinity; a central difference of the force is its tangent
    tangent = (_mount_force(hw, u_eq + h, E, k_z) - _mount_force(hw, u_eq - h, E, k_z)) / (2 * h)
    assert metrics["tangent_stiffness_n_per_m"] == pytest.approx(tangent, rel=1e-5)
    assert metrics["tangent_error"] == pytest.approx(tangent / 23.5e3 - 1.0, rel=1e-5)


def test_mass_tolerance_as_built_lands_on_the_stops(frozen):
    """±10 % of the equipment mass is ±1471 N per mount; the soft design tangent (23.5 kN/m)
    would need 63 mm for it, more than either stop's 35 mm clearance: each ends on its stop."""
    hw = frozen.hslds_mount
    for mass, stop in ((6600.0, "bump_stop_clearance_m"), (5400.0, "rebound_stop_clearance_m")):
        m = mount_tolerance_metrics(design_hslds_mounts(frozen.with_overrides(
            {"absorber.mass": mass})))
        assert abs(m[stop]) < 5 * hw.stop_smoothing
        assert m["tangent_stiffness_n_per_m"] > 50 * 23.5e3
        assert m["working_range_margin_m"] < -0.02


def test_seat_reset_puts_the_discs_flat_and_restores_the_design_tangent(frozen):
    hw = frozen.hslds_mount
    nominal = mount_tolerance_metrics(design_hslds_mounts(frozen))
    heavy = with_seat_adjusted(frozen.with_overrides({"absorber.mass": 6600.0}))
    m = mount_tolerance_metrics(design_hslds_mounts(heavy))
    assert abs(m["equilibrium_offset_m"]) < 1e-9
    # the tangent at flat does not depend on the load: the nominal design's
    assert m["tangent_stiffness_n_per_m"] == pytest.approx(
        nominal["tangent_stiffness_n_per_m"], rel=1e-9)
    assert m["working_range_margin_m"] == pytest.approx(nominal["working_range_margin_m"],
                                                       abs=1e-6)
    # closed form of the seat: the rubber carries W - n_p F_d(h0) at u_eq = that / k_z
    flat = hw.parallel * _disc_force(hw, hw.free_height, hw.youngs_modulus)
    assert m["static_deflection_m"] == pytest.approx(
        (6600.0 * GRAVITY / 4 - flat) / hw.rubber_stiffness, rel=1e-9)
    assert heavy.hslds_mount.preload_deflection == pytest.approx(
        hw.series * hw.free_height - m["static_deflection_m"], rel=1e-12)


def test_seat_reset_is_possible_only_while_the_rubber_carries_a_share(frozen):
    """The re-set needs W > n_p F_d(h0): with the discs flat the stack must carry less than
    the load. The limit mass, from the closed form, splits possible from impossible."""
    hw, ab = frozen.hslds_mount, frozen.absorber
    flat = hw.parallel * _disc_force(hw, hw.free_height, hw.youngs_modulus)
    limit_mass = flat * ab.mounts / GRAVITY
    assert 0.9 * ab.mass < limit_mass < ab.mass     # the rubber's share is a few per cent
    # just above the limit the rubber sags 8 mm: clear of the rebound stop's smooth onset
    ok = with_seat_adjusted(frozen.with_overrides({"absorber.mass": limit_mass * 1.01}))
    assert abs(mount_tolerance_metrics(design_hslds_mounts(ok))["equilibrium_offset_m"]) < 1e-9
    with pytest.raises(IsolatorDesignError, match="alone carries"):
        with_seat_adjusted(frozen.with_overrides({"absorber.mass": limit_mass * 0.999}))
    # the same bound on the disc force: discs stronger by W/(n_p F_d(h0)) - 1 cannot be re-set
    strong = ab.mass * GRAVITY / ab.mounts / flat
    with pytest.raises(IsolatorDesignError):
        with_seat_adjusted(frozen.with_overrides(
            {"hslds_mount.youngs_modulus": hw.youngs_modulus * strong * 1.001}))
    with_seat_adjusted(frozen.with_overrides(
        {"hslds_mount.youngs_modulus": hw.youngs_modulus * strong * 0.999}))


def test_tolerance_cases_are_the_table_applied_to_the_nominal_mount(frozen):
    sweep = hslds_tolerance_sweep(MODEL)
    cases = sweep.expand(keys=False)
    assert len(cases) == 2 * len(HSLDS_TOLERANCES)
    hw = frozen.hslds_mount
    nominal = {"absorber.mass": frozen.absorber.mass,
               "hslds_mount.youngs_modulus": hw.youngs_modulus,
               "hslds_mount.rubber_stiffness": hw.rubber_stiffness}
    for n, (name, key, change) in enumerate(HSLDS_TOLERANCES):
        pair = cases[2 * n:2 * n + 2]
        assert [c.params["seat_adjust"] for c in pair] == [False, True]
        for c in pair:
            varied = {k: v for k, v in c.params.items() if "." in k}
            assert varied == ({} if key is None else
                              {key: pytest.approx(nominal[key] * (1 + change), rel=1e-6)}), name
    with pytest.raises(InputError, match=r"\[hslds_mount\]"):
        hslds_tolerance_sweep("crh-trailer")


def test_a_vehicle_without_mount_hardware_is_frozen_to_the_shipped_copy(tmp_path):
    """Freezing crh-trailer's automatic design gives the mount of crh-trailer-hslds."""
    path = write_frozen_mount(Vehicle.load("crh-trailer"), tmp_path / "frozen.toml")
    mine, shipped = Vehicle.load(path).hslds_mount, Vehicle.load(MODEL).hslds_mount
    assert mine.to_dict().keys() == shipped.to_dict().keys()
    for key, value in shipped.to_dict().items():
        assert getattr(mine, key) == pytest.approx(value, rel=1e-9), key
    with pytest.raises(InputError, match="already"):
        write_frozen_mount(Vehicle.load(MODEL), tmp_path / "again.toml")


def _table_cells(markdown: str) -> list:
    return [[c.strip() for c in line.strip("|").split("|")]
            for line in markdown.splitlines()[2:]]


def test_study_on_the_sweep_machinery_matches_the_static_numbers_and_its_table(frozen, tmp_path):
    """Two tolerances, 8 s runs: the study's numbers are the mount's (computed here without
    Exudyn), a mount on its stop travels less than one between the stops, and the Markdown
    table shows the JSON's numbers."""
    tolerances = (HSLDS_TOLERANCES[0], HSLDS_TOLERANCES[4])   # nominal, equipment mass +10 %
    assert tolerances[1][1:] == ("absorber.mass", 0.10)
    study = hslds_tolerance_study(MODEL, duration_s=8.0, tolerances=tolerances,
                                  out_dir=tmp_path, workers=1, progress=False)
    doc = study.to_json()
    assert doc["status"] == {"as_built": ["ok", "ok"], "seat_reset": ["ok", "ok"]}
    heavy = frozen.with_overrides({"absorber.mass": 6600.0})
    for variant, vehicles in (("as_built", (frozen, heavy)),
                              ("seat_reset", (with_seat_adjusted(frozen),
                                              with_seat_adjusted(heavy)))):
        for i, vehicle in enumerate(vehicles):
            static = mount_tolerance_metrics(design_hslds_mounts(vehicle))
            for key in ("equilibrium_offset_m", "tangent_stiffness_n_per_m",
                        "working_range_margin_m", "bump_stop_clearance_m"):
                assert doc[variant][key][i] == pytest.approx(static[key], rel=1e-9, abs=1e-12)
    # on its bump stop the mount is locked: it moves less, and the car body rides worse
    assert doc["as_built"]["travel_max_m"][1] < 0.5 * doc["seat_reset"]["travel_max_m"][1]
    assert doc["as_built"]["sperling_centre"][1] > doc["seat_reset"]["sperling_centre"][1]
    assert doc["rubber_load_share"] == pytest.approx(
        frozen.hslds_mount.rubber_stiffness * doc["as_built"]["static_deflection_m"][0]
        / (6000.0 * GRAVITY / 4), rel=1e-9)
    rows = _table_cells(study.table_markdown())
    assert [r[:2] for r in rows] == [["nominal", "as built"], ["nominal", "seat re-set"],
                                     ["equipment mass +10 %", "as built"],
                                     ["equipment mass +10 %", "seat re-set"]]
    for row, (i, variant) in zip(rows, [(0, "as_built"), (0, "seat_reset"), (1, "as_built"),
                                        (1, "seat_reset")]):
        m = doc[variant]
        assert float(row[2]) == pytest.approx(1e3 * m["equilibrium_offset_m"][i], abs=0.006)
        assert float(row[3]) == pytest.approx(1e-3 * m["tangent_stiffness_n_per_m"][i],
                                              abs=0.006)
        assert float(row[6]) == pytest.approx(m["sperling_centre"][i], abs=6e-4)
        assert float(row[7]) == pytest.approx(1e3 * m["travel_max_m"][i], abs=0.06)
    # resumed from its folder: the same numbers, nothing run again
    again = hslds_tolerance_study(MODEL, duration_s=8.0, tolerances=tolerances,
                                  out_dir=tmp_path, workers=1, progress=False)
    assert again.result.n_run == 0 and again.to_json() == doc
    assert re.search(r"\| equipment mass \+10 % \| as built \| \+3\d\.\d\d \|",
                     study.table_markdown())
    assert np.isfinite(doc["bump_stop_clearance_m"])


def test_report_item_picks_or_freezes_the_mount_of_its_vehicle(tmp_path, frozen):
    """The report's vehicle: with mount hardware itself; the paper's: the shipped frozen copy;
    any other: its own automatic design frozen into a file the sweep varies."""
    from types import SimpleNamespace

    from rail_mbs.report.items.beyond import tolerance_model
    from rail_mbs.vehicle.definition import resolve_model_path

    text = resolve_model_path("crh-trailer").read_text()
    assert text.count("mass = 6000.0") == 1
    path = tmp_path / "heavier.toml"
    path.write_text(text.replace("mass = 6000.0", "mass = 6300.0"))
    heavier = Vehicle.load(path)

    def ctx(vehicle, model, is_paper):
        return SimpleNamespace(vehicle=vehicle, model=model, is_paper=is_paper,
                               out_dir=tmp_path / "out")

    assert tolerance_model(ctx(frozen, MODEL, False)) == MODEL
    assert tolerance_model(ctx(Vehicle.load("crh-trailer"), "crh-trailer", True)) == MODEL
    model = tolerance_model(ctx(heavier, str(path), False))
    mine = Vehicle.load(model)
    assert mine.absorber.mass == 6300.0 and mine.hslds_mount is not None
    design = design_hslds_mounts(heavier)
    for key, value in design.hardware().items():
        assert getattr(mine.hslds_mount, key) == pytest.approx(value, rel=1e-12), key
    # the frozen mount is the design: on it the nominal case sits at the design point
    nominal = mount_tolerance_metrics(design_hslds_mounts(mine))
    assert abs(nominal["equilibrium_offset_m"]) < 1e-9
    assert nominal["tangent_stiffness_n_per_m"] == pytest.approx(
        design.tangent_stiffness_n_per_m, rel=1e-9)
    masses = [c.params.get("absorber.mass") for c in hslds_tolerance_sweep(model).expand()]
    assert {m for m in masses if m} == {5670.0, 6930.0}
