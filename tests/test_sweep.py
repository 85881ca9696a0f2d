"""Sweeps: validation, identical results on 1 worker / a pool / Dask, resuming, failures."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from rail_mbs.errors import InputError
from rail_mbs.sweep.run import (
    SweepInterrupted,
    load_sweep,
    open_executor,
    run_case,
    run_sweep,
    sweep_from_dict,
)

SMALL = textwrap.dedent("""\
    engine = "linear"
    model = "crh-trailer"
    metrics = ["sperling.centre", "sperling.leading", "sperling.trailing", "wb_rms.centre"]
    [base]
    spectrum = "german-high"
    absorber = true
    [grid]
    speed_kmh = [200, 300, 400]
    absorber.stiffness_per_side = [40000.0, 47000.0]
    """)


def write(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# ------------------------------------------------------------------------------ validation
def test_unknown_keys_named_with_suggestions(tmp_path):
    path = write(tmp_path, SMALL.replace("[grid]\nspeed_kmh", "[grid]\nspeed_kmhh")
                 .replace('metrics', 'metrix', 1))
    with pytest.raises(InputError) as info:
        load_sweep(path)
    text = str(info.value)
    assert str(path) in text
    assert "unknown key 'metrix' (did you mean 'metrics'?)" in text
    assert "[grid] speed_kmhh: unknown key (did you mean 'speed_kmh'?)" in text
    # the keys listed are those the engine takes, in a fixed order
    listed = text.split("case keys of engine 'linear': ")[1].split(", or a vehicle")[0]
    listed = listed.split(", ")
    assert listed == sorted(listed) and "speed_kmh" in listed and "isolator" not in listed


def test_bad_sweep_file_on_the_command_line_is_one_line_exit_2(tmp_path, run_cli):
    for bad, key in ((SMALL.replace("speed_kmh", "speed_khm"), "[grid] speed_khm"),
                     (SMALL.replace('"wb_rms.centre"', '"wb_rms.center"'),
                      "metrics[3] = 'wb_rms.center'")):
        path = write(tmp_path, bad)
        status, _, err = run_cli("sweep", path, "--out", tmp_path / "out")
        assert status == 2, err
        assert err.count("\n") == 1 and err.startswith("rail-mbs sweep: error: ")
        assert f"{path}: {key}" in err
        assert not (tmp_path / "out").exists()


def test_malformed_dask_address_is_one_line_exit_2(tmp_path):
    pytest.importorskip("distributed", reason="'distributed' is not installed")
    # a subprocess: a Client that failed to start must not linger in the test process
    done = subprocess.run([sys.executable, "-m", "rail_mbs", "sweep", str(write(tmp_path, SMALL)),
                           "--out", str(tmp_path / "out"), "--dask", "no-port-here"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1
    assert "--dask no-port-here: not a scheduler address" in done.stderr


def test_unknown_vehicle_key_and_metric(tmp_path):
    bad = SMALL.replace("absorber.stiffness_per_side", "absorber.stifness_per_side") \
        .replace('"sperling.centre"', '"sperling.center"')
    with pytest.raises(InputError) as info:
        load_sweep(write(tmp_path, bad))
    text = str(info.value)
    assert "did you mean 'absorber.stiffness_per_side'" in text
    assert "metrics[0] = 'sperling.center': unknown metric" in text
    assert "did you mean 'sperling.centre'" in text and "available: " in text


def test_engine_specific_keys_and_values(tmp_path):
    with pytest.raises(InputError, match="not available with engine 'linear'"):
        sweep_from_dict({"engine": "linear", "metrics": ["sperling.centre"],
                         "grid": {"isolator": ["linear", "hslds"]}})
    with pytest.raises(InputError, match="engine = 'simpack': must be one of linear, exudyn"):
        sweep_from_dict({"engine": "simpack", "metrics": ["x"], "grid": {"speed_kmh": [1]}})
    with pytest.raises(InputError, match="lists a value twice"):
        sweep_from_dict({"metrics": ["sperling.centre"], "grid": {"speed_kmh": [300, 300]}})
    with pytest.raises(InputError, match=r"<dict>: \[meta\] must be a table"):
        sweep_from_dict({"metrics": ["sperling.centre"], "grid": {"speed_kmh": [300]},
                         "meta": "x"})
    with pytest.raises(InputError, match="no cases"):
        sweep_from_dict({"metrics": ["sperling.centre"], "base": {"speed_kmh": 300}})
    with pytest.raises(InputError, match="unknown vehicle 'crh-trailr'"):
        sweep_from_dict({"model": "crh-trailr", "metrics": ["sperling.centre"],
                         "grid": {"speed_kmh": [300]}})


def test_case_order_and_columns():
    sweep = sweep_from_dict({
        "metrics": ["sperling.centre"], "base": {"spectrum": "german-high"},
        "grid": {"speed_kmh": [200, 300], "seed": [1, 2, 3]},
        "cases": [{"absorber": True}, {"absorber": False}]})
    cases = sweep.expand()
    assert sweep.columns == ["speed_kmh", "seed", "absorber"]
    assert [(c.params["absorber"], c.params["speed_kmh"], c.params["seed"]) for c in cases][:4] \
        == [(True, 200, 1), (True, 200, 2), (True, 200, 3), (True, 300, 1)]
    assert len(cases) == 12 and len({c.key for c in cases}) == 12
    # the hash is of content: the same parameters in another order give the same key
    again = sweep_from_dict({"metrics": ["sperling.centre"],
                             "grid": {"seed": [1, 2, 3], "speed_kmh": [200, 300]},
                             "base": {"spectrum": "german-high"},
                             "cases": [{"absorber": True}, {"absorber": False}]})
    assert {c.key for c in again.expand()} == {c.key for c in cases}


# ------------------------------------------------------------------------------ running
def _csv(out: Path) -> bytes:
    return (out / "results.csv").read_bytes()


def test_results_match_a_direct_library_call(tmp_path):
    from rail_mbs.studies.linear import evaluate_case

    sweep = load_sweep(write(tmp_path, SMALL))
    result = run_sweep(sweep, tmp_path / "out", workers=1, progress=False)
    lines = _csv(tmp_path / "out").decode().splitlines()
    header = lines[0].split(",")
    assert header == ["speed_kmh", "absorber.stiffness_per_side", "sperling.centre",
                      "sperling.leading", "sperling.trailing", "wb_rms.centre", "status"]
    assert len(lines) == 7
    row = dict(zip(header, lines[4].split(",")))  # case 3: 300 km/h, k = 47000
    assert row["speed_kmh"] == "300" and row["absorber.stiffness_per_side"] == "47000.0"
    direct = evaluate_case({"model": "crh-trailer", "spectrum": "german-high", "absorber": True,
                            "speed_kmh": 300, "absorber.stiffness_per_side": 47000.0})
    for point in ("centre", "leading", "trailing"):
        assert float(row[f"sperling.{point}"]) == pytest.approx(direct["sperling"][point],
                                                                rel=1e-9)
    assert float(row["wb_rms.centre"]) == pytest.approx(direct["wb_rms"]["centre"], rel=1e-9)
    assert row["status"] == "ok"
    # a different stiffness gives a different value (the mapping is not constant)
    other = dict(zip(header, lines[3].split(",")))
    assert other["sperling.centre"] != row["sperling.centre"]
    assert result.n_run == 6 and result.n_failed == 0
    assert (tmp_path / "out" / "sweep.png").stat().st_size > 1000
    assert len(list((tmp_path / "out" / "cases").glob("[0-9a-f]*.json"))) == 6


def test_identical_csv_on_one_two_workers_and_dask(tmp_path):
    sweep = load_sweep(write(tmp_path, SMALL))
    run_sweep(sweep, tmp_path / "w1", workers=1, progress=False)
    run_sweep(sweep, tmp_path / "w2", workers=2, progress=False)
    rows = _csv(tmp_path / "w1").decode().splitlines()[1:]
    assert len(rows) == 6 and all(row.endswith(",ok") for row in rows)
    assert _csv(tmp_path / "w1") == _csv(tmp_path / "w2")
    distributed = pytest.importorskip(
        "distributed", reason="Dask path not tested: 'distributed' is not installed "
                              "(pip install \"rail-mbs[cluster]\")")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0") as cluster:
        result = run_sweep(sweep, tmp_path / "dask", dask_address=cluster.scheduler_address,
                           progress=False)
    assert result.executor.startswith("Dask scheduler tcp://127.0.0.1")
    assert _csv(tmp_path / "w1") == _csv(tmp_path / "dask")


def test_failing_case_is_recorded_and_others_finish(tmp_path, run_cli):
    text = textwrap.dedent("""\
        engine = "linear"
        metrics = ["sperling.centre"]
        [base]
        speed_kmh = 300
        [[cases]]
        absorber.stiffness_per_side = 47000.0
        [[cases]]
        absorber.stiffness_per_side = -1.0
        [[cases]]
        absorber.stiffness_per_side = 60000.0
        """)
    path = write(tmp_path, text)
    status, _, err = run_cli("sweep", path, "--out", tmp_path / "out", "--workers", "2")
    assert status == 1, err
    lines = _csv(tmp_path / "out").decode().splitlines()
    assert len(lines) == 4
    assert lines[1].endswith(",ok") and lines[3].endswith(",ok")
    assert lines[2].startswith("-1.0,,failed: VehicleFileError: ")
    assert "must not be negative" in lines[2]
    assert "3 cases" in err and "1 failed" in err


def test_run_case_raises_a_picklable_one_line_error():
    import pickle

    from rail_mbs.sweep.run import CaseFailed

    with pytest.raises(CaseFailed) as info:
        run_case("linear", {"model": "crh-trailer", "speed_kmh": 300, "spectrum": "nope"})
    assert str(info.value).startswith("SpectrumError: ")
    assert "\n" not in str(info.value)
    assert str(pickle.loads(pickle.dumps(info.value))) == str(info.value)


def test_rerun_skips_finished_cases(tmp_path):
    sweep = load_sweep(write(tmp_path, SMALL))
    out = tmp_path / "out"
    first = run_sweep(sweep, out, workers=1, progress=False)
    reference = _csv(out)
    cases = out / "cases"
    files = sorted(cases.glob("[0-9a-f]*.json"))
    # as if killed: two results never written, a stray temporary file, no results.csv
    files[0].unlink()
    files[3].unlink()
    (cases / f".{files[1].name}.abc123.json").write_text("{ half a fi")
    (out / "results.csv").unlink()
    mtimes = {f: f.stat().st_mtime_ns for f in files if f.exists()}
    second = run_sweep(sweep, out, workers=2, progress=False)
    assert (first.n_run, second.n_cached, second.n_run) == (6, 4, 2)
    assert _csv(out) == reference
    assert all(f.stat().st_mtime_ns == t for f, t in mtimes.items())
    third = run_sweep(sweep, out, workers=1, progress=False)
    assert (third.n_cached, third.n_run) == (6, 0)


def _wait_for_cases(cases: Path, n: int, proc, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cases.is_dir() and len(list(cases.glob("[0-9a-f]*.json"))) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"sweep ended early: {proc.communicate()}")
        time.sleep(0.05)
    pytest.fail("no case finished in time")


LONG = textwrap.dedent("""\
    engine = "linear"
    metrics = ["sperling.centre"]
    [grid]
    speed_kmh = [{speeds}]
    """).format(speeds=", ".join(str(v) for v in range(200, 400, 2)))


@pytest.mark.parametrize("how, workers", [("SIGINT", "2"), ("SIGKILL", "1")])
def test_killed_sweep_resumes_without_duplicates(tmp_path, how, workers):
    path = write(tmp_path, LONG)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "rail_mbs", "sweep", str(path), "--out", str(out),
               "--workers", workers]
    env = {**os.environ, "PYTHONWARNINGS": "error"}
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env)
    _wait_for_cases(out / "cases", 5, proc)
    proc.send_signal(getattr(signal, how))
    _, err = proc.communicate(timeout=60)
    finished = len(list((out / "cases").glob("[0-9a-f]*.json")))
    assert 5 <= finished < 100
    if how == "SIGINT":
        assert proc.returncode == 130, err
        assert "interrupted" in err and "Run the same command again" in err
        rows = _csv(out).decode().splitlines()[1:]
        assert len(rows) == finished  # results.csv written from what finished
    else:
        assert proc.returncode == -signal.SIGKILL
    done = subprocess.run(command + ["--quiet"], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    rows = _csv(out).decode().splitlines()[1:]
    speeds = [row.split(",")[0] for row in rows]
    assert speeds == [str(v) for v in range(200, 400, 2)]  # every case once, in order
    assert all(row.endswith(",ok") for row in rows)
    assert len(list((out / "cases").glob("[0-9a-f]*.json"))) == 100


def test_keyboard_interrupt_in_process_keeps_finished(tmp_path, monkeypatch):
    import rail_mbs.sweep.run as sweep_module

    sweep = load_sweep(write(tmp_path, SMALL))
    calls = []
    real = sweep_module.run_case

    def flaky(engine, params):
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(engine, params)

    monkeypatch.setattr(sweep_module, "run_case", flaky)
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(sweep, tmp_path / "out", workers=1, progress=False)
    assert info.value.result.n_finished == 3
    assert len(_csv(tmp_path / "out").decode().splitlines()) == 4
    monkeypatch.setattr(sweep_module, "run_case", real)
    again = run_sweep(sweep, tmp_path / "out", workers=1, progress=False)
    assert (again.n_cached, again.n_run) == (3, 3)


def test_metric_missing_from_results_is_an_input_error(tmp_path, monkeypatch):
    import rail_mbs.sweep.run as sweep_module

    monkeypatch.setattr(sweep_module, "engine_metrics", lambda engine: ())
    sweep = sweep_from_dict({"metrics": ["sperling.middle"], "grid": {"speed_kmh": [300]}})
    with pytest.raises(InputError, match="metric 'sperling.middle' is not returned by engine "
                                         "'linear'.*available: "):
        run_sweep(sweep, None, workers=1, progress=False)


def test_shared_executor_and_cli_summary(tmp_path, run_cli):
    sweep = load_sweep(write(tmp_path, SMALL))
    with open_executor(workers=2) as info:
        a = run_sweep(sweep, tmp_path / "a", executor=info, progress=False)
        b = run_sweep(sweep, tmp_path / "b", executor=info, progress=False)
    assert a.executor == b.executor == "local process pool, 2 workers"
    assert _csv(tmp_path / "a") == _csv(tmp_path / "b")
    status, _, err = run_cli("sweep", write(tmp_path, SMALL), "--out", tmp_path / "a")
    assert status == 0 and "6 cases (6 already done, 0 run)" in err


def test_example_sweep_files_are_valid_and_match_the_studies():
    from rail_mbs.sweep import studies

    root = Path(__file__).resolve().parents[1] / "scripts" / "sweeps"
    files = {p.stem: load_sweep(p) for p in sorted(root.glob("*.toml"))}
    assert len(files) >= 6
    for sweep in files.values():
        assert sweep.expand()
    mass, inertia = studies.ratio_sweeps()
    pairs = {"fig07_speed": studies.speed_sweep(), "fig08_mass_ratio": mass,
             "fig08_inertia_ratio": inertia,
             "fig16_equipment_stiffness_linear": studies.equipment_stiffness_sweep("linear"),
             "fig16_equipment_stiffness_exudyn": studies.equipment_stiffness_sweep("exudyn-pem"),
             "monte_carlo_exudyn": studies.monte_carlo_sweep()}
    for name, sweep in pairs.items():
        assert files[name].engine == sweep.engine, name
        assert files[name].metrics == sweep.metrics, name
        assert [c.key for c in files[name].expand()] == [c.key for c in sweep.expand()], name


def test_worker_death_renews_the_pool_and_blames_only_its_case(tmp_path):
    """A case that kills its worker process (e.g. a crash inside Exudyn) breaks a local pool:
    the pool is renewed, the cases in flight are re-run alone, the culprit is recorded."""
    from concurrent.futures.process import BrokenProcessPool

    from rail_mbs.sweep.run import ExecutorInfo, SerialExecutor

    class Crashy(SerialExecutor):
        def submit(self, fn, /, *args, **kwargs):
            if args[1]["speed_kmh"] == 300:
                future = __import__("concurrent.futures").futures.Future()
                future.set_exception(BrokenProcessPool("a child process terminated abruptly"))
                return future
            return super().submit(fn, *args, **kwargs)

    made = []

    def factory():
        made.append(1)
        return Crashy()

    info = ExecutorInfo(factory(), "fake pool", 2, "pool", factory)
    sweep = load_sweep(write(tmp_path, SMALL))
    result = run_sweep(sweep, tmp_path / "out", executor=info, progress=False)
    status = result.status()
    assert [s == "ok" for s in status] == [True, True, False, False, True, True]
    assert status[2].startswith("failed: BrokenProcessPool: the worker process died")
    assert len(made) > 1


# ------------------------------------------------------------------------------ studies
def test_speed_study_equals_ride_vs_speed():
    from rail_mbs.sweep import studies
    from rail_mbs.studies.linear import ride_vs_speed
    from rail_mbs.track.spectra import load_spectrum
    from rail_mbs.vehicle.definition import Vehicle

    speeds = (200.0, 300.0, 400.0)
    study = studies.speed_study(speeds_kmh=speeds, workers=1, progress=False)
    vehicle, spectrum = Vehicle.load(), load_spectrum("german-high")
    for table, v in ((study.with_absorber, vehicle), (study.without_absorber,
                                                       vehicle.without_absorber())):
        direct = ride_vs_speed(v, spectrum, speeds)
        for p in ("centre", "leading", "trailing"):
            assert table.sperling[p] == pytest.approx(direct.sperling[p], rel=1e-12)
            assert table.wb_rms[p] == pytest.approx(direct.wb_rms[p], rel=1e-12)
    doc = study.to_json()
    assert doc["speeds_kmh"] == list(speeds) and set(doc["with_absorber"]) == {
        "centre", "leading", "trailing"}


def test_optimiser_does_not_do_worse_than_the_paper_design():
    from rail_mbs.track.spectra import load_spectrum
    from rail_mbs.sweep.studies import optimise_absorber, worst_sperling
    from rail_mbs.vehicle.definition import Vehicle

    opt = optimise_absorber(speeds_kmh=(250.0, 350.0), max_evaluations=25)
    d = opt.designs
    assert d["optimised"]["worst_sperling"] <= d["vehicle file (paper)"]["worst_sperling"]
    assert d["optimised"]["worst_sperling"] <= d["fixed-point re-tune"]["worst_sperling"]
    assert d["without absorber"]["worst_sperling"] > d["vehicle file (paper)"]["worst_sperling"]
    lo, hi = opt.bounds["half_support_span"]
    assert lo <= d["optimised"]["half_support_span"] <= hi
    # the optimiser moves (25 evaluations gain about 0.02 in W_z here), and the design it
    # reports is the one that gives its index
    assert d["optimised"]["worst_sperling"] < d["fixed-point re-tune"]["worst_sperling"] - 5e-3
    o = d["optimised"]
    vehicle = Vehicle.load().with_overrides({
        f"absorber.{k}": o[k] for k in ("stiffness_per_side", "damping_per_side",
                                         "half_support_span")})
    worst, _ = worst_sperling(vehicle, load_spectrum("german-high"), (250.0, 350.0))
    assert worst == pytest.approx(o["worst_sperling"], rel=1e-9)
    assert o["worst_sperling"] == max(max(v) for v in o["sperling"].values())
    assert o["pitch_stiffness_n_m_per_rad"] == pytest.approx(
        2 * o["stiffness_per_side"] * o["half_support_span"] ** 2, rel=1e-12)
    assert d["without absorber"]["stiffness_per_side"] is None
    assert "optimised" in opt.table_markdown()


def test_parabolic_minimum():
    import numpy as np

    from rail_mbs.sweep.studies import _parabolic_minimum

    k = np.geomspace(1e4, 1e5, 9)
    y = (np.log(k) - np.log(3.3e4)) ** 2
    refined, grid = _parabolic_minimum(k, y)
    assert refined == pytest.approx(3.3e4, rel=1e-9)
    assert grid in k
    assert _parabolic_minimum(k, -y)[0] in (k[0], k[-1])  # minimum at an end: the grid value


# ------------------------------------------------------------------------------ plots
def _fake_result(definition, value):
    """A finished sweep without running it: metric = value(params) for every case."""
    from rail_mbs.sweep.run import SweepResult

    sweep = sweep_from_dict(definition)
    cases = sweep.expand()
    records = [{"status": "ok", "metrics": {m: value(c.params) for m in sweep.metrics}}
               for c in cases]
    return SweepResult(sweep, cases, records)


def test_plot_lines_carry_each_case_at_its_place():
    def value(p):
        return p["speed_kmh"] / 100 + (0.5 if p["absorber"] else 0.0)

    result = _fake_result({"metrics": ["sperling.centre"], "grid": {"speed_kmh": [200, 300, 400]},
                           "cases": [{"absorber": True}, {"absorber": False}]}, value)
    ax = result.plot().axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    assert set(lines) == {"absorber=true", "absorber=false"}
    for label, offset in (("absorber=true", 0.5), ("absorber=false", 0.0)):
        assert list(lines[label].get_xdata()) == [200, 300, 400]
        assert list(lines[label].get_ydata()) == pytest.approx([2 + offset, 3 + offset,
                                                                4 + offset])


def test_plot_heat_map_of_a_large_2d_sweep_marks_the_minimum():
    import numpy as np

    speeds = [200 + 25 * i for i in range(7)]
    ratios = [0.02 * (i + 1) for i in range(7)]
    result = _fake_result({"metrics": ["sperling.centre"],
                           "grid": {"speed_kmh": speeds, "mass_ratio": ratios}},
                          lambda p: (p["speed_kmh"] - 250) ** 2 + 1e4 * (p["mass_ratio"] - 0.1) ** 2)
    ax = result.plot().axes[0]
    z = np.asarray(ax.get_images()[0].get_array())
    expected = [[(v - 250) ** 2 + 1e4 * (r - 0.1) ** 2 for r in ratios] for v in speeds]
    assert z == pytest.approx(np.asarray(expected))
    (star,) = ax.get_lines()
    assert (star.get_xdata()[0], star.get_ydata()[0]) == (ratios.index(0.1), speeds.index(250))
