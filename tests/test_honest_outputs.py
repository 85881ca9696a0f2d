"""Every output says what happened: a wrong option, an impossible value or a record too short
for its number is refused with one line naming the option, key or file and the rule, before
any work (exit 2), instead of a result that looks right and is not."""

from __future__ import annotations

import re

import pytest

from rail_mbs.errors import InputError
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.mbs.analysis import shortest_comparison_duration_s
from rail_mbs.scenario import MAX_SPEED_KMH, Scenario, scenario_from_mapping
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle


def _one_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture
def profile_csv(tmp_path):
    path = tmp_path / "prof.csv"
    path.write_text("chainage_m,vert_mm\n" + "".join(f"{i},{(i % 7) * 0.3}\n"
                                                     for i in range(0, 2001, 5)))
    return path


# -- a measured profile has no spectrum ------------------------------------------------------
def test_compare_over_a_measured_profile_is_refused(run_cli, profile_csv, tmp_path):
    out = tmp_path / "o"
    status, _, err = run_cli("compare", "--speed", 300, "--duration", 6, "--profile", profile_csv,
                             "--columns", "chainage_m,vert_mm", "--z-unit", "mm", "--out", out)
    assert status == 2
    assert "measured profile" in _one_line(err) and "PEM" in err
    assert not out.exists()


@pytest.mark.parametrize("option", [("--spectrum", "german-low"), ("--seed", "3")])
def test_a_synthesis_option_beside_a_profile_is_refused(run_cli, profile_csv, tmp_path, option):
    out = tmp_path / "o"
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 2, "--profile",
                             profile_csv, "--columns", "chainage_m,vert_mm", *option,
                             "--out", out)
    name = option[0][2:]
    assert status == 2 and f"'{name}' with 'profile'" in _one_line(err)
    assert not out.exists()


def test_a_scenario_file_with_profile_and_spectrum_is_refused(tmp_path, profile_csv):
    with pytest.raises(InputError, match=r"run.toml: 'spectrum' with 'profile'"):
        scenario_from_mapping({"speed": 300, "profile": str(profile_csv),
                               "spectrum": "german-high"}, "run.toml")
    # level track beside a profile says the same thing twice: accepted
    scenario, _, _ = scenario_from_mapping({"speed": 300, "profile": str(profile_csv),
                                            "spectrum": "none"}, "run.toml")
    assert "spectrum" not in scenario.to_keys() and "seed" not in scenario.to_keys()


# -- one speed rule on every path ------------------------------------------------------------
@pytest.mark.parametrize("speed", [1e6, 1001.0])
def test_the_speed_rule_holds_on_every_path(run_cli, tmp_path, speed):
    model = LinearModel.from_vehicle(Vehicle.load())
    spectrum = load_spectrum("german-high")
    with pytest.raises(InputError, match=rf"speed_kmh = {speed!r}: is above 1000 km/h"):
        Scenario(speed_kmh=speed)
    with pytest.raises(InputError, match=r"speed_kmh = .*: is above 1000 km/h"):
        pem_psd(model, spectrum, speed)
    for command in (("simulate", "--duration", 1), ("psd",), ("ride", "--speeds")):
        argv = [*command, speed] if command[-1] == "--speeds" else [*command, "--speed", speed]
        status, _, err = run_cli(*argv, "--out", tmp_path / "o")
        assert status == 2 and "above 1000 km/h" in _one_line(err), command
    sweep = tmp_path / "s.toml"
    sweep.write_text('engine = "linear"\nmodel = "crh-trailer"\nmetrics = ["sperling.centre"]\n'
                     f"[grid]\nspeed_kmh = [300, {speed!r}]\n")
    status, _, err = run_cli("sweep", sweep, "--out", tmp_path / "sw")
    assert status == 2 and "s.toml: [grid] speed_kmh[1]" in _one_line(err)
    assert "above 1000 km/h" in err and not (tmp_path / "sw" / "results.csv").exists()
    assert Scenario(speed_kmh=MAX_SPEED_KMH).speed_kmh == MAX_SPEED_KMH


def test_pem_psd_names_the_argument_it_cannot_take(vehicle):
    model = LinearModel.from_vehicle(vehicle)
    spectrum = load_spectrum("german-high")
    # what is unambiguous is taken: a vehicle for its linear model, a spectrum by name
    want = pem_psd(model, spectrum, 300.0).psd["centre"]
    assert (pem_psd(vehicle, "german-high", 300.0).psd["centre"] == want).all()
    with pytest.raises(InputError, match=r"speed_kmh = '350': must be a number in km/h"):
        pem_psd(model, spectrum, "350")
    with pytest.raises(TypeError, match=r"model must be a LinearModel \(or a Vehicle\), got str"):
        pem_psd("crh-trailer-model", spectrum, 300.0)
    with pytest.raises(TypeError, match=r"spectrum must be a Spectrum or a spectrum name"):
        pem_psd(model, 3.0, 300.0)
    with pytest.raises(InputError, match=r"f_hz must be .* finite frequencies >= 0 Hz"):
        pem_psd(model, spectrum, 300.0, f_hz=[-1.0, 1.0])


# -- a flexible body bends where a car body can -------------------------------------------
@pytest.mark.parametrize("ei, f1", [(1e300, "1.442e\\+146"), (4.8e15, "9994"), (1.0, "0.0001442")])
def test_an_implausible_bending_stiffness_is_refused(ei, f1):
    with pytest.raises(InputError, match=rf"car_body.bending_stiffness = {re.escape(repr(ei))}: "
                                         rf"gives a first bending frequency of {f1} Hz .* "
                                         r"2-60 Hz"):
        Vehicle.load("crh-trailer-flexible").with_overrides({"car_body.bending_stiffness": ei})
    # the file's own EI (first bending 10 Hz) is inside
    Vehicle.load("crh-trailer-flexible")


def test_an_implausible_body_length_is_refused():
    with pytest.raises(InputError, match=r"car_body.length = 2500.0: outside the plausible "
                                         r"range 3-60 m"):
        Vehicle.load("crh-trailer-flexible").with_overrides({"car_body.length": 2500.0})


# -- events the vehicle meets ----------------------------------------------------------------
@pytest.mark.parametrize("at, rule", [(5000, "beyond the chainage the run reaches \\(0-333.333 m"),
                                      (-10, "behind the leading wheelset's start at 0 m")])
def test_an_event_the_run_never_meets_or_starts_inside_is_refused(run_cli, tmp_path, at, rule):
    out = tmp_path / "o"
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 4, "--spectrum", "none",
                             "--event", f"cosine:depth=0.01,length=20,at={at}", "--out", out)
    assert status == 2 and f"cosine:depth=0.01,length=20,at={at}" in _one_line(err)
    assert rule.replace("\\", "") in err and not out.exists()
    Scenario(speed_kmh=300.0, duration_s=4.0, events=("cosine:depth=0.01,length=20,at=0",))


# -- a record long enough for its band -----------------------------------------------------
def test_compare_refuses_a_record_too_short_for_its_lowest_band(run_cli, tmp_path):
    shortest = shortest_comparison_duration_s(0.3)
    # 10 periods of 0.3 Hz after a run-in of a fifth of the record
    assert shortest - min(10.0, 0.2 * shortest) == pytest.approx(10 / 0.3, rel=1e-12)
    out = tmp_path / "o"
    status, _, err = run_cli("compare", "--speed", 300, "--duration", 2, "--out", out)
    assert status == 2 and "duration = 2 s is too short" in _one_line(err)
    assert "--duration 42 or more" in err and not out.exists()


# -- isolator design: a file is added to, never replaced -------------------------------------
def test_isolator_design_toml_never_replaces_a_vehicle_file(run_cli, tmp_path):
    from rail_mbs.data import data_dir

    vehicle = tmp_path / "v.toml"
    text = (data_dir("models") / "crh-trailer.toml").read_text()
    vehicle.write_text(text)
    own = Vehicle.load().with_isolator("hslds").absorber   # the vehicle's own request
    design = ("isolator", "design", "--mass", 6000, "--mounts", 4, "--stiffness",
              repr(own.stiffness_per_side / 2), "--working-range", repr(own.working_range))
    status, _, err = run_cli(*design, "--toml", vehicle)
    assert status == 2 and "the file exists" in _one_line(err) and f"--append {vehicle}" in err
    assert vehicle.read_text() == text
    status, out, err = run_cli(*design, "--append", vehicle)
    assert status == 0, err
    grown = vehicle.read_text()
    assert grown.startswith(text) and grown.count("[hslds_mount]") == 1
    assert Vehicle.load(vehicle).hslds_mount is not None
    status, _, err = run_cli(*design, "--append", vehicle)
    assert status == 2 and "already has an [hslds_mount] section" in _one_line(err)
    assert vehicle.read_text() == grown
    status, _, err = run_cli(*design, "--append", tmp_path / "missing.toml")
    assert status == 2 and "no such vehicle file" in _one_line(err)
