"""Discrete track events, measured-profile options and the transient metrics of a run.

Closed forms for the event geometry and slopes, the loader's column/unit/gap rules, and two
independent routes through the Exudyn model: a cosine dip on level track against
``solve_ivp`` of the linear model, and a harmonic measured profile against the linear model's
frequency response at f = V/lambda.
"""

import hashlib
import json
import math

import numpy as np
import pytest

from rail_mbs.errors import InputError, ProfileError
from rail_mbs.linear.model import LinearModel
from rail_mbs.vehicle.outputs import OUTPUTS
from rail_mbs.mbs.ode_reference import solve_ivp_reference
from rail_mbs.linear.pem import output_acceleration_response
from rail_mbs.mbs.simulation import SimulationResult, simulate, track_inputs
from rail_mbs.scenario import Scenario, load_scenario
from rail_mbs.track.profile import (TrackProfile, WheelInputs, level_profile, load_profile_csv,
                                    synthesize_profile)
from rail_mbs.track.events import TrackEvent, event_from_dict, evaluate_events, parse_event
from rail_mbs.vehicle.definition import Vehicle

L_B, L_W = 8.9, 1.25
WHEELS = [L_B + L_W, L_B - L_W, -L_B + L_W, -L_B - L_W]


# -- event geometry: closed forms ----------------------------------------------------------------

def test_event_shapes_at_their_characteristic_points():
    d, h, L, a = 0.012, 0.004, 8.0, 100.0
    cosine = parse_event(f"cosine:depth={d},length={L},at={a}")
    assert cosine.evaluate(a + L / 2)[0] == pytest.approx(-d)                 # bottom
    assert cosine.evaluate(a + L / 4) == pytest.approx((-d / 2, -math.pi * d / L))
    assert cosine.evaluate(a - 1) == (0.0, 0.0) and cosine.evaluate(a + L + 1) == (0.0, 0.0)
    joint = parse_event(f"dipped-joint:depth={d},half_length={L},at={a}")
    assert joint.evaluate(a + L)[0] == pytest.approx(-d)                      # the joint
    assert joint.evaluate(a + L / 2) == pytest.approx((-d / 2, -d / L))
    assert joint.evaluate(a + 1.5 * L) == pytest.approx((-d / 2, d / L))
    assert joint.end_m == a + 2 * L and joint.evaluate(a + 2 * L + 0.1) == (0.0, 0.0)
    step = parse_event(f"step:height={h},at={a}")                             # default 0.5 m
    assert step.length_m == 0.5
    assert step.evaluate(a + 0.25) == pytest.approx((h / 2, h * math.pi / (2 * 0.5)))
    assert step.evaluate(a + 3.0) == (h, 0.0)                                 # stays up
    ramp = parse_event(f"ramp:height={-h},length={L},at={a}")                 # a ramp down
    assert ramp.evaluate(a + L / 4) == pytest.approx((-h / 4, -h / L))
    assert ramp.evaluate(a + 2 * L) == (-h, 0.0)


@pytest.mark.parametrize("text", ["cosine:depth=0.01,length=20,at=5",
                                  "dipped-joint:depth=0.004,half_length=3,at=5",
                                  "step:height=0.003,length=0.5,at=5",
                                  "ramp:height=0.02,length=15,at=5"])
def test_event_slope_is_the_derivative_of_its_height(text):
    event = parse_event(text)
    x = np.linspace(0.0, 50.0, 400_001)                 # 0.125 mm
    z, slope = event.evaluate(x)
    # the slope integrates to the height (trapezoid; a kink costs at most a slope jump times
    # a grid step) and matches the central difference away from the kinks
    dx = x[1] - x[0]
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (slope[1:] + slope[:-1]) * dx)])
    np.testing.assert_allclose(integral, z, atol=2 * np.max(np.abs(slope)) * dx)
    central = np.gradient(z, x)
    smooth = np.abs(x - event.at_m) > 1e-3
    for kink in (event.end_m, event.at_m + event.length_m):
        smooth &= np.abs(x - kink) > 1e-3
    np.testing.assert_allclose(central[smooth], slope[smooth], atol=1e-6 * abs(event.size_m) * 1e3)
    # the scalar path gives the same numbers
    for xi in np.linspace(0.0, 50.0, 97):
        assert event.evaluate_scalar(float(xi)) == pytest.approx(event.evaluate(float(xi)),
                                                                 abs=1e-15)


def test_events_superpose_and_round_trip_as_dicts():
    events = (parse_event("cosine:depth=0.01,length=20,at=0"),
              parse_event("step:height=0.002,length=1,at=5"))
    z, slope = evaluate_events(events, [5.5, 10.0])
    assert z[1] == pytest.approx(-0.01 + 0.002)
    assert slope[0] == pytest.approx(-math.pi * 0.01 / 20 * math.sin(math.pi * 5.5 / 10)
                                     + 0.002 * math.pi / 2 * math.sin(math.pi / 2))
    for event in events:
        assert event_from_dict(event.to_dict()) == event
        assert parse_event(str(event)) == event


@pytest.mark.parametrize("text, match", [
    ("cosin:depth=0.01,length=20,at=1", r"kind 'cosin'.*did you mean 'cosine'"),
    ("cosine:depth=0.01,at=1", r"needs 'length'"),
    ("cosine:depth=0.01,length=0,at=1", r"length = 0 m: must be positive"),
    ("cosine:depth=abc,length=2,at=1", r"depth = 'abc' is not a number"),
    ("dipped-joint:depth=0.01,length=2,at=1", r"unknown key 'length'.*did you mean 'half_length'"),
    ("ramp:height=0.01,length=2", r"needs 'at'"),
    ("step:height=0.01,height=0.02,at=1", r"given twice"),
    ("step", r"expected kind:key=value"),
    ("step:height=inf,at=1", r"must be a finite number"),
])
def test_bad_events_name_the_option_and_the_rule(text, match):
    with pytest.raises(InputError, match=match) as info:
        parse_event(text)
    assert f"--event '{text}'" in str(info.value)


# -- wheel inputs with events ----------------------------------------------------------------------

def test_each_wheel_meets_an_event_at_its_own_time_with_velocity_v_times_slope():
    speed = 50.0
    event = parse_event("cosine:depth=0.01,length=20,at=30")
    inputs = WheelInputs(level_profile(500.0), WHEELS, speed, events=[event])
    lags = WHEELS[0] - np.asarray(WHEELS)
    t_bottom = (30.0 + 10.0 + lags) / speed                # each wheel at the bottom
    for i, t in enumerate(t_bottom):
        z, zdot = inputs.evaluate([t])
        assert z[0, i] == pytest.approx(-0.01)
        assert zdot[0, i] == pytest.approx(0.0, abs=1e-12)
    t = (30.0 + 5.0) / speed                                # wheel 1 a quarter in
    z, zdot = inputs.evaluate_scalar(t)
    assert zdot[0] == pytest.approx(-speed * math.pi * 0.01 / 20)
    assert z[2:] == (0.0, 0.0)                              # the trailing bogie: not yet
    schedule = inputs.event_schedule()[0]
    assert schedule["t_leading_arrives_s"] == pytest.approx(30.0 / speed)
    assert schedule["t_trailing_leaves_s"] == pytest.approx((50.0 + 2 * (L_B + L_W)) / speed)
    # scale multiplies the irregularity, not the events
    scaled = WheelInputs(level_profile(500.0), WHEELS, speed, scale=3.0, events=[event])
    assert scaled.evaluate([t_bottom[0]])[0][0, 0] == pytest.approx(-0.01)


def test_step_slope_is_set_by_its_length_in_metres_not_by_the_grid():
    # Events are evaluated in closed form at the wheel, whatever grid the base profile has:
    # the largest velocity is V h pi / (2 L) and the velocity integrates to h.
    h, L, speed = 0.005, 0.5, 80.0
    n = 801
    fine = TrackProfile(x_m=np.arange(n) * 0.125, z_m=np.zeros(n), dzdx=np.zeros(n), dx_m=0.125)
    t_peak = (10.0 + L / 2) / speed
    t = np.linspace(0.0, 0.4, 400_001)
    for base in (level_profile(100.0), fine):                  # dx = 100 m and 0.125 m
        inputs = WheelInputs(base, WHEELS, speed, events=[f"step:height={h},length={L},at=10"])
        assert inputs.evaluate_scalar(t_peak)[1][0] == pytest.approx(speed * h * math.pi / (2 * L))
        zdot = inputs.velocity(t)[:, 0]
        assert np.max(zdot) == pytest.approx(speed * h * math.pi / (2 * L), rel=1e-6)
        assert np.sum(0.5 * (zdot[1:] + zdot[:-1])) * (t[1] - t[0]) == pytest.approx(h, rel=1e-6)


def test_events_superpose_on_a_synthesised_track():
    profile = synthesize_profile("german-high", 600.0, seed=4)
    event = "ramp:height=0.02,length=40,at=100"
    plain = WheelInputs(profile, WHEELS, 70.0, scale=0.5)
    with_event = WheelInputs(profile, WHEELS, 70.0, scale=0.5, events=[event])
    alone = WheelInputs(level_profile(600.0), WHEELS, 70.0, events=[event])
    t = np.linspace(0.0, 8.0, 2001)
    for a, b, c in zip(with_event.evaluate(t), plain.evaluate(t), alone.evaluate(t)):
        np.testing.assert_allclose(a, b + c, rtol=0, atol=1e-15)
    assert alone.evaluate([5.0])[0][0, 0] == pytest.approx(0.02)        # wheel 1 past the ramp


def test_events_on_a_measured_profile_use_the_files_chainage(tmp_path):
    path = tmp_path / "flat.csv"
    path.write_text("x_m,z_m\n" + "".join(f"{2000 + i},0\n" for i in range(301)))
    profile = load_profile_csv(path)
    assert profile.chainage_start_m == 2000.0
    inputs = WheelInputs(profile, WHEELS, 40.0, events=["cosine:depth=0.01,length=10,at=2100"])
    z, _ = inputs.evaluate([(100.0 + 5.0) / 40.0])
    assert z[0, 0] == pytest.approx(-0.01)


# -- measured profiles: columns, units, rules --------------------------------------------------------

def test_profile_columns_units_extra_columns_and_left_right_mean(tmp_path):
    rng = np.random.default_rng(2)
    x_km = 12.0 + np.cumsum(rng.uniform(0.2, 0.3, 2000)) / 1e3      # irregular, in km
    z = 3e-3 * np.sin(2 * math.pi * x_km * 1e3 / 30.0)
    path = tmp_path / "survey.csv"
    with open(path, "w") as fh:
        fh.write("# a survey\nstation,chainage_km,left_mm,right_mm,note\n")
        for i, (xi, zi) in enumerate(zip(x_km, z)):
            fh.write(f"S{i},{xi:.9f},{(zi + 1e-3) * 1e3:.9f},{(zi - 1e-3) * 1e3:.9f},ok\n")
    p = load_profile_csv(path, columns="chainage_km,left_mm,right_mm", z_unit="mm", x_unit="km")
    assert p.chainage_start_m == pytest.approx(x_km[0] * 1e3)
    assert p.length_m == pytest.approx((x_km[-1] - x_km[0]) * 1e3)
    truth = 3e-3 * np.sin(2 * math.pi * (p.x_m + p.chainage_start_m) / 30.0)
    np.testing.assert_allclose(p.z_m, truth, atol=3e-5)              # the mean, in m
    slope = 3e-3 * 2 * math.pi / 30 * np.cos(2 * math.pi * (p.x_m + p.chainage_start_m) / 30.0)
    np.testing.assert_allclose(p.dzdx[1:-1], slope[1:-1], atol=2e-5)
    assert p.info["columns"] == ["chainage_km", "left_mm", "right_mm"]
    assert p.info["units"] == {"x": "km", "z": "mm"}
    assert p.info["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("body, match", [
    ("c,h\n0,1\n1,\n2,3\n3,4\n", r"line 3: h is empty \(a gap in the data\)"),
    ("c,h\n0,1\n1,2\n50,3\n51,4\n52,4\n", r"line 4: a gap in the data: c jumps by 49"),
    ("c,h\n0,1\n1,2\n1,3\n3,4\n", r"line 4: positions must increase strictly; c = 1 follows"),
    ("c,h\n0,1\n1,2\n2,x\n3,4\n", r"line 4: 'x' is not a number \(h\)"),
    ("c,hh\n0,1\n1,2\n2,3\n3,4\n", r"line 1: no column 'h' \(did you mean 'hh'\?\)"),
])
def test_bad_measured_profiles_name_file_line_and_rule(tmp_path, body, match):
    path = tmp_path / "m.csv"
    path.write_text(body)
    with pytest.raises(ProfileError, match=match) as info:
        load_profile_csv(path, columns=("c", "h"))
    assert "m.csv" in str(info.value)


def test_spreadsheet_export_with_byte_order_mark_and_crlf(tmp_path):
    path = tmp_path / "export.csv"
    path.write_bytes(b"\xef\xbb\xbfchainage,z,note\r\n" + b"".join(
        f"{i * 0.5},{i * 1e-4},a\r\n".encode() for i in range(10)))
    p = load_profile_csv(path, columns="chainage,z")
    assert p.n_points == 10 and p.z_m[-1] == pytest.approx(9e-4)


def test_bad_profile_options():
    with pytest.raises(ProfileError, match="give X,Z"):
        load_profile_csv("any.csv", columns="a")
    with pytest.raises(ProfileError, match="z unit 'cm'"):
        load_profile_csv("any.csv", z_unit="cm")
    with pytest.raises(InputError, match="profile_x_unit = 'mi': must be one of m, km"):
        Scenario(profile="any.csv", profile_x_unit="mi")


def test_the_run_must_fit_inside_the_profile(tmp_path):
    path = tmp_path / "short.csv"
    path.write_text("x_m,z_m\n" + "".join(f"{i},0\n" for i in range(501)))
    vehicle = Vehicle.load()
    scenario = Scenario(speed_kmh=360.0, duration_s=6.0, profile=str(path))
    with pytest.raises(ProfileError, match=r"needs 600 m of track .* the file has 500 m .* "
                                           r"at most 5 s"):
        track_inputs(vehicle, scenario)
    inputs = track_inputs(vehicle, Scenario(speed_kmh=360.0, duration_s=5.0, profile=str(path)))
    assert inputs.profile.fade_in_m == 50.0 and inputs.duration_s == pytest.approx(5.0)


def test_scenario_file_profile_and_track_events(tmp_path):
    (tmp_path / "data").mkdir()
    scenario_file = tmp_path / "run.toml"
    scenario_file.write_text(
        'speed = 200\nspectrum = "none"\nprofile = "data/p.csv"\nprofile_columns = "c,h"\n'
        'profile_z_unit = "mm"\n\n[[track.events]]\nkind = "cosine"\ndepth = 0.01\n'
        'length = 20\nat = 600\n\n[[track.events]]\nkind = "step"\nheight = 0.002\nat = 900\n')
    scenario, _, _ = load_scenario(scenario_file)
    assert scenario.profile == str(tmp_path / "data" / "p.csv")
    assert scenario.profile_columns == ("c", "h") and scenario.profile_z_unit == "mm"
    assert scenario.events == (TrackEvent("cosine", 600.0, 0.01, 20.0),
                               TrackEvent("step", 900.0, 0.002, 0.5))
    bad = tmp_path / "bad.toml"
    bad.write_text('speed = 200\n[[track.events]]\nkind = "cosine"\ndepth = 0.01\nat = 3\n'
                   '[track.extra]\nx = 1\n')
    with pytest.raises(InputError, match=r"bad.toml: unknown key 'track.extra'.*"
                                         r"bad.toml: track.events\[0\]: a cosine event needs "
                                         r"'length'"):
        load_scenario(bad)


# -- transient metrics on a constructed record (the definitions) ------------------------------------

def _record(signal_centre, fs=100.0, events=(), extra=None):
    n = signal_centre.size
    t = np.arange(n) / fs
    signals = {name: np.zeros(n) for name in ("car_body_acc_leading", "car_body_acc_trailing",
                                              "car_body_acc_bounce", "car_body_acc_pitch")}
    signals["car_body_acc_centre"] = signal_centre
    signals["isolator_front_deflection"] = 0.1 + 0.01 * np.sin(t)
    signals.update(extra or {})
    return SimulationResult(time_s=t, signals=signals, fs_hz=fs,
                            scenario=Scenario(duration_s=t[-1]), events=list(events),
                            supports=[{"name": "absorber front", "kind": "hslds",
                                       "static_deflection_m": 0.1}])


def test_settling_peak_and_stop_metrics_follow_their_definitions():
    fs = 100.0
    t = np.arange(1000) / fs                                            # 10 s
    a = np.where(t < 2.0, 0.0, np.where(t < 3.0, -1.0, np.where(t < 4.0, 0.2, 0.01)))
    events = [{"t_leading_arrives_s": 1.0, "t_trailing_leaves_s": 2.5}]
    stop = np.where((t >= 2.0) & (t < 2.5), -800.0, 0.0)               # 5 % of the time
    result = _record(a, fs, events, {"isolator_front_stop_force": stop})
    settling = result.settling()
    assert settling["threshold_m_s2"] == pytest.approx(0.05)            # 5 % of the 1 m/s^2 peak
    assert settling["time_s"] == pytest.approx(4.0 - 2.5)               # below 0.05 from t = 4 s
    # the default run-in (a fifth of 10 s = 2 s) ends at the first event (1 s) instead
    assert result.transient_start_s() == pytest.approx(1.0)
    assert result.peak_acceleration()["centre"] == pytest.approx(1.0)
    (motion,) = result.isolator_motion()
    assert motion["stop_force_max_n"] == 800.0
    assert motion["stop_contact_fraction"] == pytest.approx(50 / 900)   # after t = 1 s
    assert motion["travel_max_m"] == pytest.approx(0.01, rel=1e-3)
    # a record that ends while the body still moves has not settled
    unsettled = _record(np.where(t < 2.0, 0.0, 1.0), fs, events).settling()
    assert unsettled["settled"] is False and unsettled["time_s"] is None
    # without events: no settling, run-in as before, and no stops: zero contact
    plain = _record(a, fs)
    assert plain.settling() is None and plain.transient_start_s() == pytest.approx(0.2 * 9.99)
    assert plain.isolator_motion()[0]["stop_contact_fraction"] == 0.0


# -- through the Exudyn model: independent routes --------------------------------------------------

@pytest.fixture(scope="module")
def linear_vehicle():
    return Vehicle.load().with_isolator("linear")


def test_cosine_dip_peaks_equal_solve_ivp_of_the_linear_model(linear_vehicle):
    scenario = Scenario(speed_kmh=200.0, spectrum="none", duration_s=4.0,
                        events=("cosine:depth=0.01,length=20,at=20",))
    result = simulate(linear_vehicle, scenario, isolator="linear")
    reference = solve_ivp_reference(linear_vehicle, scenario, isolator="linear", rtol=1e-8,
                                    atol=1e-11)
    peaks, expected = result.peak_acceleration(), reference.peak_acceleration()
    for point in ("centre", "leading", "trailing"):
        assert peaks[point] == pytest.approx(expected[point], rel=5e-4), point
    assert peaks["trailing"] > 0.1                                     # a real response
    assert result.settling()["time_s"] == pytest.approx(reference.settling()["time_s"], abs=0.01)
    travel = [m["travel_max_m"] for m in result.isolator_motion()]
    u_ref = [reference.signals[f"isolator_{s}_deflection"] for s in ("front", "rear")]
    for got, u in zip(travel, u_ref):
        assert got == pytest.approx(np.max(np.abs(u - u[0])), rel=2e-3)


def test_harmonic_measured_profile_gives_the_linear_frequency_response(linear_vehicle, tmp_path):
    wavelength, amplitude, speed_kmh = 40.0, 2.0e-3, 200.0
    x = 1000.0 + np.arange(0.0, 1000.0, 0.25)                          # chainage offset
    path = tmp_path / "sine.csv"
    with open(path, "w") as fh:
        fh.write("chainage_m,track,vert_mm\n")
        fh.writelines(f"{xi:.4f},up,{1e3 * amplitude * math.sin(2 * math.pi * xi / wavelength):.9f}\n"
                      for xi in x)
    scenario = Scenario(speed_kmh=speed_kmh, duration_s=16.0, profile=str(path),
                        profile_columns=("chainage_m", "vert_mm"), profile_z_unit="mm")
    result = simulate(linear_vehicle, scenario, isolator="linear")
    f = speed_kmh / 3.6 / wavelength
    omega = 2 * math.pi * f
    response = output_acceleration_response(LinearModel.from_vehicle(linear_vehicle), [f],
                                            speed_kmh / 3.6)[0]
    keep = result.time_s >= 8.0                                        # transient gone
    t = result.time_s[keep]
    basis = np.column_stack([np.cos(omega * t), np.sin(omega * t)])
    for point in ("centre", "leading", "trailing"):
        coeffs, *_ = np.linalg.lstsq(basis, result.signals[f"car_body_acc_{point}"][keep],
                                     rcond=None)
        expected = abs(response[OUTPUTS.index(point)]) * amplitude
        assert math.hypot(*coeffs) == pytest.approx(expected, rel=2e-3), point
    assert result.profile["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.slow
def test_cli_simulate_with_profile_and_events_writes_the_metrics(run_cli, tmp_path):
    path = tmp_path / "flat.csv"
    path.write_text("chainage_m,left_mm,right_mm\n"
                    + "".join(f"{5000 + i},1.0,-1.0\n" for i in range(401)))
    out = tmp_path / "run"
    status, _, stderr = run_cli("simulate", "--speed", "180", "--duration", "3", "--isolator",
                                "linear", "--profile", path, "--columns",
                                "chainage_m,left_mm,right_mm", "--z-unit", "mm", "--event",
                                "dipped-joint:depth=0.003,half_length=2,at=5060",
                                "--out", out, "--quiet")
    assert status == 0, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["profile"]["path"] == str(path)
    assert summary["profile"]["columns"] == ["chainage_m", "left_mm", "right_mm"]
    assert summary["profile"]["units"] == {"x": "m", "z": "mm"}
    assert summary["profile"]["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    event = summary["events"][0]
    assert event["t_leading_arrives_s"] == pytest.approx(60.0 / 50.0)
    assert set(summary["peak_acceleration"]) == {"centre", "leading", "trailing"}
    assert summary["peak_acceleration"]["leading"] > 0.01
    for support in summary["isolators"]:
        assert support["stop_contact_fraction"] == 0.0 and support["stop_force_max_n"] == 0.0
        assert support["travel_max_m"] > 0.0
    assert "settling_time_s" in summary
    # the run must fit inside the file: one line, exit 2, nothing written
    status, _, stderr = run_cli("simulate", "--speed", "180", "--duration", "9", "--profile",
                                path, "--columns", "chainage_m,left_mm,right_mm",
                                "--out", tmp_path / "never")
    assert status == 2 and len(stderr.strip().splitlines()) == 1
    assert "flat.csv: the run needs 450 m" in stderr
    assert not (tmp_path / "never").exists()


def test_cli_track_check_reads_named_columns_in_mm(run_cli, tmp_path):
    path = tmp_path / "survey.csv"
    x = np.arange(0.0, 4000.0, 0.25)
    z_mm = 2.0 * np.sin(2 * math.pi * x / 20.0)
    path.write_text("km,mm\n" + "".join(f"{xi / 1e3:.7f},{zi:.6f}\n" for xi, zi in zip(x, z_mm)))
    status, stdout, stderr = run_cli("track", "check", path, "--spectrum", "german-high",
                                     "--columns", "km,mm", "--z-unit", "mm", "--x-unit", "km")
    assert status == 0, stderr
    rms_mm = float(stdout.split("RMS: profile ")[1].split(" mm")[0])
    assert rms_mm == pytest.approx(2.0 / math.sqrt(2), rel=1e-3)
    status, _, stderr = run_cli("track", "check", path, "--spectrum", "german-high")
    assert status == 2 and "--columns X,Z" in stderr


def test_cli_compare_refuses_level_track_before_running(run_cli, tmp_path):
    status, _, stderr = run_cli("compare", "--speed", "200", "--spectrum", "none",
                                "--out", tmp_path / "cmp")
    assert status == 2 and "compare needs a spectrum" in stderr
    assert not (tmp_path / "cmp").exists()


def test_shipped_event_scenario_loads():
    from pathlib import Path

    path = Path(__file__).parent.parent / "scripts" / "scenarios" / "events_on_level_track.toml"
    scenario, choices, _ = load_scenario(path)
    assert [e.kind for e in scenario.events] == ["cosine", "dipped-joint", "ramp", "step"]
    assert scenario.spectrum == "none" and choices.isolator == "hslds"
    assert scenario.events[3].length_m == 0.5                    # the default smoothing
    # the vehicle meets every event inside the record
    inputs = track_inputs(Vehicle.load(), scenario)
    assert max(e["t_trailing_leaves_s"] for e in inputs.event_schedule()) < scenario.duration_s


def test_exudyn_sweep_case_takes_events_and_reports_the_transient_metrics(linear_vehicle):
    from rail_mbs.sweep.exudyn_engine import METRICS, evaluate_case

    params = {"speed_kmh": 200.0, "spectrum": "none", "duration": 8.0, "isolator": "linear",
              "events": ["cosine:depth=0.01,length=20,at=20"]}
    out = evaluate_case(params)
    direct = simulate(linear_vehicle, Scenario(speed_kmh=200.0, spectrum="none", duration_s=8.0,
                                               events=params["events"]), isolator="linear")
    assert out["peak_acceleration"] == direct.peak_acceleration()
    assert out["peak_acceleration"]["trailing"] > 0.1                 # the dip reached the run
    assert out["isolator"]["travel_max_m"] == max(m["travel_max_m"]
                                                  for m in direct.isolator_motion())
    assert {"peak_acceleration.centre", "isolator.travel_max_m"} <= set(METRICS)
