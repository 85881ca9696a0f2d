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


# -- every run is labelled by the track it used ----------------------------------------------
def test_a_profile_run_is_labelled_by_its_file_not_a_spectrum(run_cli, profile_csv, tmp_path):
    import hashlib
    import json

    from rail_mbs.mbs.run_folder import load_simulation

    out = tmp_path / "o"
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 1.5, "--profile",
                             profile_csv, "--columns", "chainage_m,vert_mm", "--z-unit", "mm",
                             "--out", out, "--quiet")
    assert status == 0, err
    summary = json.loads((out / "summary.json").read_text())
    sha = hashlib.sha256(profile_csv.read_bytes()).hexdigest()
    assert summary["spectrum"] is None and summary["seed"] is None
    assert summary["track_label"] == f"profile prof.csv (sha256 {sha[:12]})"
    assert summary["profile"]["sha256"] == sha
    label = load_simulation(out).label
    assert "german-high" not in label and "seed" not in label and sha[:12] in label
    plotted = tmp_path / "p"
    assert run_cli("plot", out, "--out", plotted)[0] == 0
    ride_csv = (plotted / "ride.csv").read_text()
    assert "german-high" not in ride_csv and sha[:12] in ride_csv


def test_level_track_and_synthesised_runs_name_their_track(run_cli, tmp_path):
    from rail_mbs.mbs.simulation import simulate

    level = simulate(Vehicle.load(), Scenario(speed_kmh=300.0, duration_s=0.3, spectrum="none",
                                              events=("step:height=0.002,at=5",)))
    assert level.track_label == "level track, step:height=0.002,length=0.5,at=5"
    assert level.summary()["spectrum"] == "none" and level.summary()["seed"] is None
    synthesised = simulate(Vehicle.load(), Scenario(speed_kmh=300.0, duration_s=0.3, seed=7))
    assert synthesised.track_label == "german-high, seed 7"
    assert synthesised.summary()["seed"] == 7


# -- warnings say what the numbers do not -------------------------------------------------
def test_a_struck_stop_a_lifted_wheel_and_an_implausible_event_are_warned(run_cli, tmp_path):
    import json

    import numpy as np

    from rail_mbs.mbs.result import SimulationResult

    fs = 100.0
    t = np.arange(1000) / fs
    signals = {f"car_body_acc_{o}": np.zeros(t.size)
               for o in ("centre", "leading", "trailing", "bounce", "pitch")}
    signals["isolator_front_deflection"] = 0.1 + 0.01 * np.sin(t)
    signals["isolator_front_stop_force"] = np.where((t >= 5.0) & (t < 5.05), 31e3, 0.0)
    struck = SimulationResult(time_s=t, signals=signals, fs_hz=fs,
                              scenario=Scenario(duration_s=t[-1]),
                              supports=[{"name": "absorber front", "kind": "hslds",
                                         "static_deflection_m": 0.1, "static_load_n": 29e3}])
    (warning,) = struck.summary()["warnings"]
    assert warning == ("absorber front: a stop was struck 0.625 % of the time, largest stop "
                       "force 31 kN (the support carries 29 kN)")       # 5 of 800 samples
    out = tmp_path / "o"
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 3, "--spectrum", "none",
                             "--event", "cosine:depth=0.5,length=20,at=30", "--wheelsets",
                             "--out", out, "--quiet")
    assert status == 0, err
    warnings = json.loads((out / "summary.json").read_text())["warnings"]
    assert warnings[0].startswith("event cosine:depth=0.5,length=20,at=30: depth 0.5 m is "
                                  "beyond 0.05 m")
    assert warnings[1].startswith("a wheel lifted off the rail")
    assert err.splitlines() == [f"warning: {w}" for w in warnings]
    calm = tmp_path / "calm"
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 1, "--out", calm,
                             "--quiet")
    assert status == 0 and err == ""
    assert json.loads((calm / "summary.json").read_text())["warnings"] == []


# -- no traceback for a broken file or a misused function ----------------------------------
@pytest.mark.parametrize("content", [b"", b"PK\x03\x04truncated", bytes(range(256)) * 8])
def test_a_broken_history_file_is_one_line(run_cli, tmp_path, content):
    from rail_mbs.mbs.run_folder import load_simulation

    run = tmp_path / "run"
    run.mkdir()
    (run / "history.npz").write_bytes(content)
    with pytest.raises(InputError, match=r"history.npz: not a history file of rail-mbs "
                                         r"simulate \(\d+ bytes: empty, truncated"):
        load_simulation(run)
    status, _, err = run_cli("plot", run, "--out", tmp_path / "p")
    assert status == 2 and "not a history file" in _one_line(err)
    assert "allow_pickle" not in err


def test_library_misuse_names_the_argument():
    from rail_mbs.mbs.simulation import simulate

    with pytest.raises(TypeError, match=r"scenario must be a Scenario \(e.g. "
                                        r"Scenario\(speed_kmh=300.0\)\), got dict"):
        simulate(Vehicle.load(), {"speed_kmh": 300})
    with pytest.raises(TypeError, match=r"vehicle must be a Vehicle or a vehicle name, got int"):
        simulate(3, Scenario())
    with pytest.raises(TypeError, match=r"overrides must be a dict .* got list"):
        Vehicle.load().with_overrides(["absorber.mass"])
    # a name is unambiguous: the vehicle of that name
    run = simulate("crh-trailer", Scenario(speed_kmh=300.0, duration_s=0.2))
    assert run.vehicle_name == "crh-trailer"


def test_an_index_a_short_record_cannot_hold_is_null_with_its_reason(run_cli, tmp_path):
    import json
    import math

    from rail_mbs.mbs.simulation import simulate

    out = tmp_path / "o"
    assert run_cli("simulate", "--speed", 300, "--duration", 0.002, "--out", out,
                   "--quiet")[0] == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sperling"] == {"centre": None, "leading": None, "trailing": None}
    assert summary["ride_missing"]["sperling"].startswith("record too short for a weighted RMS")
    # the library follows the same rule by default: NaN and the reason, not an error
    run = simulate(Vehicle.load(), Scenario(speed_kmh=300.0, duration_s=0.5))
    ride = run.ride()
    assert math.isnan(ride["centre"].sperling) and "sperling" in run.ride_missing(ride)


def test_model_check_on_an_implausible_flexible_body_is_one_line(run_cli, tmp_path):
    from rail_mbs.data import data_dir

    text = (data_dir("models") / "crh-trailer-flexible.toml").read_text()
    for ei in ("1.0", "1e300"):
        path = tmp_path / "v.toml"
        path.write_text(text.replace("bending_stiffness = 4.8e9", f"bending_stiffness = {ei}"))
        status, _, err = run_cli("model", "check", "--model", path, "--no-exudyn")
        assert status == 2 and "car_body.bending_stiffness" in _one_line(err), err
        assert "v.toml" in err


# -- messages name the file, the key and the rule ----------------------------------------
def test_messages_name_the_file_key_and_rule(run_cli, tmp_path):
    from rail_mbs.data import data_dir

    text = (data_dir("models") / "crh-trailer.toml").read_text()
    soft = tmp_path / "soft.toml"
    soft.write_text(text.replace("stiffness_per_axle_box = ", "stiffness_per_axle_box = 0 #"))
    status, _, err = run_cli("model", "check", "--model", soft, "--no-exudyn")
    assert status == 2
    assert f"{soft}: primary.stiffness_per_axle_box = 0: no stiffness at the primary" in err
    floating = tmp_path / "floating.toml"
    floating.write_text(text.replace("stiffness_per_support = 47e3",
                                     "stiffness_per_support = 0 #"))
    status, _, err = run_cli("isolator", "curve", "--model", floating)
    assert status == 2 and f"{floating}: absorber.stiffness_per_support = 0" in _one_line(err)
    status, _, err = run_cli("psd", "--speed", 300, "--model", tmp_path, "--out", tmp_path / "o")
    assert status == 2 and "a folder, not a vehicle file" in _one_line(err)
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 4, "--scenario",
                             _scenario(tmp_path, "fade_in = 1e9"), "--out", tmp_path / "o")
    assert status == 2 and "fade_in = 1e+09 m is longer than the run's travel" in _one_line(err)
    assert "grid points" not in err


def _scenario(tmp_path, text):
    path = tmp_path / "run.toml"
    path.write_text(text + "\n")
    return path


def test_a_floor_point_off_a_rigid_body_is_refused(run_cli, tmp_path):
    status, _, err = run_cli("psd", "--speed", 300, "--points=1e6", "--out", tmp_path / "o")
    assert status == 2 and "floor point x = 1e+06 m: beyond any car body" in _one_line(err)
    assert run_cli("psd", "--speed", 300, "--points=-12,12", "--out", tmp_path / "o")[0] == 0


def test_level_track_without_events_is_said(run_cli, tmp_path):
    status, _, err = run_cli("simulate", "--speed", 300, "--duration", 1, "--spectrum", "none",
                             "--out", tmp_path / "o", "--quiet")
    assert status == 0
    assert _one_line(err).startswith("warning: level track (spectrum 'none') without events")
