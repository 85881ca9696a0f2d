"""The one scenario definition: the table, the Scenario dataclass, files, flags and engines
derived from it; results that know their vehicle."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from rail_mbs.cli import build_parser
from rail_mbs.errors import InputError
from rail_mbs.scenario import (SCENARIO_KEYS, Scenario, key_names, load_scenario,
                               scenario_from_mapping)


def test_scenario_fields_and_table_agree():
    fields = {k.field for k in SCENARIO_KEYS if k.field}
    assert fields == set(Scenario.__dataclass_fields__)
    for key in SCENARIO_KEYS:
        if key.field:
            assert Scenario.__dataclass_fields__[key.field].default == key.default, key.name
    # a default left to the model (None in the table) is resolved on construction
    assert Scenario().dt_s == 1e-3 and Scenario(wheelsets=True).dt_s == 2.5e-4


def test_simulate_and_compare_options_come_from_the_table():
    for command in ("simulate", "compare"):
        parser = build_parser(command)
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        options = {s for a in sub.choices[command]._actions for s in a.option_strings}
        for key in SCENARIO_KEYS:
            if key.flag:
                assert key.flag in options, (command, key.flag)


@pytest.mark.parametrize("data, message", [
    ({"speed": 300, "speed_kmh": 300}, "give 'speed' or 'speed_kmh', not both"),
    ({"durtion": 20}, "unknown key 'durtion' (did you mean 'duration'?)"),
    ({"seed": -3}, "seed = -3: must be >= 0"),
    ({"fade_in": -100.0}, "fade_in = -100.0: must be >= 0"),
    ({"isolator": "foo"}, "isolator = 'foo': must be one of linear, hslds"),
    ({"dt": 0.5, "duration": 10}, "dt = 0.5 s: at most 0.01 s"),
    ({"scale": -1.0}, "scale = -1.0: must be >= 0"),
    ({"absorber": "yes"}, "absorber = 'yes': must be true or false"),
])
def test_bad_keys_are_named_with_the_file(data, message):
    with pytest.raises(InputError) as info:
        scenario_from_mapping(data, "case.toml")
    assert "case.toml" in str(info.value) or "scenario" in str(info.value)
    assert message in str(info.value)


def test_every_problem_is_reported_at_once():
    with pytest.raises(InputError) as info:
        scenario_from_mapping({"seed": -1, "duration": -2, "spectrm": "x"}, "s.toml")
    text = str(info.value)
    assert "seed" in text and "duration" in text and "spectrm" in text


def test_paths_in_a_scenario_file_are_relative_to_it(tmp_path):
    folder = tmp_path / "project"
    folder.mkdir()
    (folder / "run.toml").write_text('speed = 300\nmodel = "variant.toml"\n'
                                     'spectrum = "spectra/mine.toml"\nduration = 20\n')
    scenario, choices, _ = load_scenario(folder / "run.toml")
    assert choices.model == str(folder / "variant.toml")
    assert scenario.spectrum == str(folder / "spectra/mine.toml")
    assert scenario.duration_s == 20.0 and scenario.speed_kmh == 300.0
    # names are not paths
    (folder / "named.toml").write_text('speed = 300\nmodel = "crh-trailer"\n')
    assert load_scenario(folder / "named.toml")[1].model == "crh-trailer"


def test_options_override_the_file_and_are_checked_by_the_same_rules(tmp_path):
    (tmp_path / "run.toml").write_text("speed = 300\nseed = 4\nduration = 30\n")
    scenario, _, _ = load_scenario(tmp_path / "run.toml", {"seed": 7})
    assert (scenario.seed, scenario.duration_s, scenario.speed_kmh) == (7, 30.0, 300.0)
    with pytest.raises(InputError, match="command line: seed = -1"):
        load_scenario(tmp_path / "run.toml", {"seed": -1})


def test_to_keys_round_trips_through_the_table():
    scenario = Scenario(speed_kmh=250.0, seed=3, duration_s=40.0, dt_s=5e-4, scale=2.0)
    again, _, _ = scenario_from_mapping(scenario.to_keys(), "round trip")
    assert again == scenario
    assert set(scenario.to_keys()) <= set(key_names())


# ------------------------------------------------------------------------------ engines
def test_exudyn_sweep_case_follows_the_simulate_rules_for_a_short_record(tmp_path):
    """A 20 s record: the sweep engine used to ask for 20 s Welch segments after a 4 s run-in
    and failed, where ``simulate`` shortened the segment. Both now use one rule."""
    from rail_mbs.sweep.exudyn_engine import evaluate_case
    from rail_mbs.mbs.simulation import simulate
    from rail_mbs.vehicle.definition import Vehicle

    params = {"speed_kmh": 300.0, "duration": 20.0, "seed": 2, "isolator": "linear"}
    metrics = evaluate_case(params)
    result = simulate(Vehicle.load(), Scenario(speed_kmh=300.0, duration_s=20.0, seed=2),
                      isolator="linear")
    summary = result.summary()
    assert summary["welch_segment_s"] == pytest.approx(16.0)
    welch = result.welch()
    assert metrics["band_rms"]["bounce_0.3_3"] == pytest.approx(
        welch.band_rms("bounce", 0.3, 3.0), rel=1e-12)
    assert metrics["sperling"]["centre"] == pytest.approx(summary["sperling"]["centre"],
                                                          rel=1e-12)


def test_comparison_uses_the_results_own_vehicle():
    """A result of a variant vehicle (8 t equipment) compared without naming the vehicle: the
    PEM side must be the variant's, not the default vehicle's."""
    from rail_mbs.linear.model import LinearModel
    from rail_mbs.linear.pem import pem_psd
    from rail_mbs.mbs.analysis import compare_with_pem
    from rail_mbs.mbs.simulation import simulate
    from rail_mbs.track.spectra import load_spectrum
    from rail_mbs.vehicle.definition import Vehicle

    variant = Vehicle.load().with_overrides({"absorber.mass": 8000.0})
    scenario = Scenario(speed_kmh=350.0, duration_s=12.0, seed=1)
    result = simulate(variant, scenario, isolator="linear")
    assert result.vehicle_digest == variant.with_isolator("linear").digest
    comparison = compare_with_pem(result=result)
    expected = pem_psd(LinearModel.from_vehicle(variant), load_spectrum("german-high"), 350.0)
    default = pem_psd(LinearModel.from_vehicle(Vehicle.load()), load_spectrum("german-high"),
                      350.0)
    np.testing.assert_array_equal(comparison.pem["bounce"], expected["bounce"])
    assert not np.allclose(comparison.pem["bounce"], default["bounce"], rtol=1e-3)
    with pytest.raises(InputError, match="not for the vehicle passed"):
        compare_with_pem(Vehicle.load(), result=result)
    assert json.loads(json.dumps(result.summary()))["vehicle_digest"] == result.vehicle_digest
