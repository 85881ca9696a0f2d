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


@pytest.mark.slow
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
    from rail_mbs.sweep.linear_engine import evaluate_case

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


@pytest.mark.slow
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


@pytest.mark.slow
def test_failing_case_is_recorded_and_others_finish(tmp_path, run_cli, gated):
    path = write(tmp_path, gated_sweep([1, 2, 3], fail_at=2))
    status, _, err = run_cli("sweep", path, "--out", tmp_path / "out", "--workers", "2")
    assert status == 1, err
    lines = _csv(tmp_path / "out").decode().splitlines()
    assert lines == ["x,value,status", "1,2,ok",
                     "2,,failed: ValueError: x = 2: this case is told to fail", "3,6,ok"]
    assert "3 cases" in err and "1 failed" in err


def test_bad_case_inputs_are_found_when_the_file_is_loaded(tmp_path, run_cli):
    """A value no case can run with is exit 2 at load naming the file and the key, not a
    sweep whose every case fails (exit 1)."""
    for change, named in (
            (("speed_kmh = [200, 300, 400]", "window_s = [5.0]"),
             "speed_kmh is required by engine 'linear'"),
            (('spectrum = "german-high"', 'spectrum = "german-hihg"'),
             "[base] spectrum = 'german-hihg': unknown spectrum"),
            (("[40000.0, 47000.0]", "[40000.0, -1.0]"), "absorber.stiffness_per_side = -1.0"),
            (("speed_kmh = [200, 300, 400]", "speed_kmh = [200, -300]"),
             "[grid] speed_kmh[1] = -300: scenario speed_kmh = -300: must be positive")):
        path = write(tmp_path, SMALL.replace(*change))
        status, _, err = run_cli("sweep", path, "--out", tmp_path / "out")
        assert status == 2, err
        assert err.count("\n") == 1 and f"{path}: " in err and named in err, err
        assert not (tmp_path / "out" / "cases").exists()


def test_run_case_raises_a_picklable_one_line_error():
    import pickle

    from rail_mbs.sweep.run import CaseFailed

    with pytest.raises(CaseFailed) as info:
        run_case("linear", {"model": "crh-trailer", "speed_kmh": 300, "spectrum": "nope"})
    assert str(info.value).startswith("SpectrumError: ")
    assert "\n" not in str(info.value)
    assert str(pickle.loads(pickle.dumps(info.value))) == str(info.value)


@pytest.mark.slow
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


TESTS = Path(__file__).resolve().parent
# ``rail-mbs`` with the gated test engine registered (tests/gated_engine.py)
DRIVER = ("import sys, rail_mbs.sweep.run as s; s.register_engine('gated', 'gated_engine'); "
          "from rail_mbs.cli import main; sys.exit(main(sys.argv[1:]))")


@pytest.fixture
def gated(monkeypatch):
    """The gated test engine, registered in this process (workers import it by name)."""
    import rail_mbs.sweep.engines as engines

    monkeypatch.syspath_prepend(str(TESTS))
    monkeypatch.setitem(engines.ENGINE_MODULES, "gated", "gated_engine")
    monkeypatch.setitem(engines._IGNORED, "gated", ())


def gated_sweep(xs, **base) -> str:
    lines = ['engine = "gated"', 'metrics = ["value"]', "[base]"]
    lines += [f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"'
              for k, v in base.items()]
    lines += ["[grid]", f"x = [{', '.join(map(str, xs))}]"]
    return "\n".join(lines) + "\n"


def _wait_until(condition, proc, what: str, timeout: float = 120.0) -> None:
    """Poll for a state the sweep reaches by itself (the gate holds it there); the timeout
    only turns a hang into a failure."""
    deadline = time.monotonic() + timeout
    while not condition():
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"sweep ended early: {proc.communicate()}")
        if time.monotonic() > deadline:
            pytest.fail(f"{what}: not reached")
        time.sleep(0.02)


def _alive(pid: int) -> bool:
    """A live process (a zombie waiting for its reaper is not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ("Z", "X")


def _children(pid: int) -> set:
    out = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == pid:
            out.add(int(stat.parent.name))
    return out


N_KILL, N_FAST = 40, 5


def _ignore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")
@pytest.mark.parametrize("how, workers", [("SIGINT", "2"), ("SIGTERM", "2"), ("SIGKILL", "2"),
                                          ("SIGINT", "1"), ("SIGKILL", "1")])
@pytest.mark.slow
def test_killed_sweep_resumes_without_duplicates(tmp_path, how, workers):
    """Cases 0-4 finish, the others wait on a gate file: the signal always finds exactly 5
    finished. Ctrl-C and SIGTERM write results.csv from them (exit 130 / 143); after any of
    the three no worker process nor the resource tracker outlives the sweep; a re-run with
    the gate open finishes the rest, every case once."""
    gate = tmp_path / "gate"
    path = write(tmp_path, gated_sweep(range(N_KILL), gate=str(gate), wait_from=N_FAST))
    out = tmp_path / "out"
    command = [sys.executable, "-c", DRIVER, "sweep", str(path), "--out", str(out),
               "--workers", workers]
    env = {**os.environ, "PYTHONWARNINGS": "error",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(TESTS),
                                                       os.environ.get("PYTHONPATH")]))}
    # started as a background job of a script starts it, with SIGINT ignored: the command
    # makes SIGINT Ctrl-C for its run all the same (and the test does not depend on how the
    # suite itself was started)
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, preexec_fn=_ignore_sigint)

    def case_files():
        return list((out / "cases").glob("[0-9a-f]*.json")) if (out / "cases").is_dir() else []

    def waiting():
        return list(tmp_path.glob("gate.waiting.*"))

    _wait_until(lambda: len(case_files()) == N_FAST and len(waiting()) == int(workers), proc,
                f"{N_FAST} cases finished and {workers} waiting")
    children = _children(proc.pid)
    proc.send_signal(getattr(signal, how))
    _, err = proc.communicate(timeout=120)
    assert len(case_files()) == N_FAST
    if how == "SIGKILL":
        assert proc.returncode == -signal.SIGKILL
    else:
        assert proc.returncode == (143 if how == "SIGTERM" else 130), err
        assert "interrupted: " in err, err
        assert f"{N_FAST} of {N_KILL} cases finished" in err and "Run the same command" in err
        assert len(_csv(out).decode().splitlines()) == 1 + N_FAST
    # workers (they wait on the gate forever) and the resource tracker end with the parent
    pids = children | {int(p.name.rsplit(".", 1)[1]) for p in waiting()}
    pids.discard(proc.pid)
    _wait_until(lambda: not any(_alive(p) for p in pids), None,
                f"processes {sorted(pids)} ended")
    gate.touch()
    done = subprocess.run(command + ["--quiet"], capture_output=True, text=True, env=env,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    rows = _csv(out).decode().splitlines()[1:]
    assert rows == [f"{x},{2 * x},ok" for x in range(N_KILL)]  # every case once, in order
    assert len(case_files()) == N_KILL


def test_keyboard_interrupt_in_process_keeps_finished(tmp_path, monkeypatch):
    import rail_mbs.sweep.run as sweep_module

    sweep = load_sweep(write(tmp_path, SMALL))
    calls = []
    real = sweep_module.run_case

    def flaky(engine, params, module=None):
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(engine, params, module)

    monkeypatch.setattr(sweep_module, "run_case", flaky)
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(sweep, tmp_path / "out", workers=1, progress=False)
    assert info.value.result.n_finished == 3
    assert len(_csv(tmp_path / "out").decode().splitlines()) == 4
    monkeypatch.setattr(sweep_module, "run_case", real)
    again = run_sweep(sweep, tmp_path / "out", workers=1, progress=False)
    assert (again.n_cached, again.n_run) == (3, 3)


def test_metric_missing_from_results_is_an_input_error(tmp_path, monkeypatch):
    import rail_mbs.sweep.definition as definition_module

    monkeypatch.setattr(definition_module, "engine_metrics", lambda engine: ())
    sweep = sweep_from_dict({"metrics": ["sperling.middle"], "grid": {"speed_kmh": [300]}})
    with pytest.raises(InputError, match="metric 'sperling.middle' is not returned by engine "
                                         "'linear'.*available: "):
        run_sweep(sweep, None, workers=1, progress=False)


@pytest.mark.slow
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
    from rail_mbs import studies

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
             "monte_carlo_exudyn": studies.monte_carlo_sweep(),
             "hslds_tolerance": studies.hslds_tolerance_sweep()}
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
    from rail_mbs import studies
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
    from rail_mbs.studies import optimise_absorber, worst_sperling
    from rail_mbs.vehicle.definition import Vehicle

    opt = optimise_absorber(speeds_kmh=(250.0, 350.0), max_evaluations=25)
    d = opt.designs
    assert d["optimised"]["worst_sperling"] <= d["vehicle file"]["worst_sperling"]
    assert d["optimised"]["worst_sperling"] <= d["fixed-point re-tune"]["worst_sperling"]
    assert d["without absorber"]["worst_sperling"] > d["vehicle file"]["worst_sperling"]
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


def testparabolic_minimum():
    import numpy as np

    from rail_mbs.studies.common import parabolic_minimum

    k = np.geomspace(1e4, 1e5, 9)
    y = (np.log(k) - np.log(3.3e4)) ** 2
    refined, grid = parabolic_minimum(k, y)
    assert refined == pytest.approx(3.3e4, rel=1e-9)
    assert grid in k
    assert parabolic_minimum(k, -y)[0] in (k[0], k[-1])  # minimum at an end: the grid value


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


# ------------------------------------------------------------------------------ reliability
@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.slow
def test_interrupt_inside_a_case_stops_the_sweep_and_is_no_failure(tmp_path, gated, run_cli,
                                                                   workers):
    """A KeyboardInterrupt subclass raised inside a case (an interrupted Exudyn run) stops
    the sweep, on one worker and on a pool: no case recorded as failed, exit 130."""
    path = write(tmp_path, gated_sweep(range(6), interrupt_at=3))
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(load_sweep(path), tmp_path / "lib", workers=workers, progress=False)
    status = info.value.result.status()
    assert status[3] == "not run" and not any(s.startswith("failed") for s in status)
    assert not any("failed" in line for line in _csv(tmp_path / "lib").decode().splitlines())
    code, _, err = run_cli("sweep", path, "--out", tmp_path / "cli", "--workers", str(workers))
    assert code == 130, err
    assert "interrupted: " in err


def test_an_interrupt_inside_a_dask_case_stops_the_sweep_and_spares_the_worker(tmp_path,
                                                                              gated):
    """On Dask too, and the worker lives on (a KeyboardInterrupt escaping a Dask task would
    end it): the same cluster then runs the whole sweep."""
    distributed = pytest.importorskip("distributed", reason="'distributed' is not installed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=":0") as cluster:
        with pytest.raises(SweepInterrupted) as info:
            run_sweep(load_sweep(write(tmp_path, gated_sweep(range(4), interrupt_at=1))),
                      tmp_path / "a", dask_address=cluster.scheduler_address, progress=False)
        assert info.value.result.status()[1] == "not run"
        assert not any(s.startswith("failed") for s in info.value.result.status())
        again = run_sweep(load_sweep(write(tmp_path, gated_sweep(range(4)), "b.toml")),
                          tmp_path / "b", dask_address=cluster.scheduler_address,
                          progress=False)
    assert again.values("value") == [0.0, 2.0, 4.0, 6.0]


def test_an_interrupt_between_writing_and_counting_a_case_loses_no_row(tmp_path, gated,
                                                                      monkeypatch):
    """results.csv is written from the case files: an interrupt just after a case file was
    written still gives that case its row (files and rows agree)."""
    import rail_mbs.sweep.run as sweep_module

    real = sweep_module._write_record
    written = []

    def write_then_interrupt(path, record):
        real(path, record)
        written.append(path)
        if len(written) == 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(sweep_module, "_write_record", write_then_interrupt)
    with pytest.raises(SweepInterrupted) as info:
        run_sweep(load_sweep(write(tmp_path, gated_sweep(range(6)))), tmp_path / "out",
                  workers=1, progress=False)
    assert info.value.result.n_finished == 3
    assert _csv(tmp_path / "out").decode().splitlines()[1:] == ["0,0,ok", "1,2,ok", "2,4,ok"]


# the shipped german-high spectrum with A_v to fill in
SPECTRUM = (Path(__file__).resolve().parents[1] / "irregularity" / "german-high.toml") \
    .read_text().replace("A_v_m2_rad_per_m = 1.080e-6", "A_v_m2_rad_per_m = {a_v}")


def test_an_edited_spectrum_file_is_not_answered_from_the_cache(tmp_path):
    """The case key holds the spectrum file's content: ten times A_v reruns every case, and the
    PEM acceleration RMS grows by sqrt(10) exactly (the linear model's PSD is proportional to
    A_v)."""
    sub = tmp_path / "study"
    sub.mkdir()
    spectrum = sub / "myspec.toml"
    spectrum.write_text(SPECTRUM.format(a_v=1.0e-7))
    path = write(sub, textwrap.dedent("""\
        engine = "linear"
        metrics = ["wb_rms.centre"]
        [base]
        spectrum = "myspec.toml"
        [grid]
        speed_kmh = [250, 350]
        """))
    out = tmp_path / "out"
    first = run_sweep(load_sweep(path), out, workers=1, progress=False)
    spectrum.write_text(SPECTRUM.format(a_v=1.0e-6))
    second = run_sweep(load_sweep(path), out, workers=1, progress=False)
    assert (second.n_cached, second.n_run) == (0, 2)
    for before, after in zip(first.values("wb_rms.centre"), second.values("wb_rms.centre")):
        assert after / before == pytest.approx(10 ** 0.5, rel=1e-9)
    # the shipped spectra are hashed by content too: the same name, another content, another key
    import rail_mbs.sweep.definition as definition_module

    definition = {"metrics": ["wb_rms.centre"], "grid": {"speed_kmh": [300]}}
    key = sweep_from_dict(definition).expand()[0].key
    shipped = tmp_path / "irregularity"
    shipped.mkdir()
    (shipped / "german-high.toml").write_text(SPECTRUM.format(a_v=1.0e-6))
    real = definition_module.data_dir
    try:
        definition_module.data_dir = lambda kind: shipped if kind == "irregularity" \
            else real(kind)
        assert sweep_from_dict(definition).expand()[0].key != key
    finally:
        definition_module.data_dir = real


def test_paths_in_a_sweep_file_are_relative_to_the_file(tmp_path, monkeypatch):
    """Run from another folder holding a different file of the same name: the sweep file's
    neighbour is read; a path that does not exist there is exit 2 at load."""
    sub = tmp_path / "study"
    sub.mkdir()
    (sub / "myspec.toml").write_text(SPECTRUM.format(a_v=1.0e-7))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "myspec.toml").write_text(SPECTRUM.format(a_v=9.0e-7))
    text = textwrap.dedent("""\
        engine = "linear"
        metrics = ["wb_rms.centre"]
        [base]
        spectrum = "myspec.toml"
        [grid]
        speed_kmh = [300]
        """)
    path = write(sub, text)
    monkeypatch.chdir(elsewhere)
    result = run_sweep(load_sweep(path), tmp_path / "out", workers=1, progress=False)
    direct = run_case("linear", {"model": "crh-trailer", "speed_kmh": 300,
                                 "spectrum": str(sub / "myspec.toml")})
    assert result.values("wb_rms.centre") == [direct["wb_rms.centre"]]
    assert _csv(tmp_path / "out").decode().splitlines()[1] .startswith("300,")
    (sub / "myspec.toml").unlink()
    with pytest.raises(InputError, match=r"\[base\] spectrum = 'myspec.toml': file .*study/"
                                         r"myspec.toml not found \(paths are relative to the "
                                         r"sweep file's folder\)"):
        load_sweep(path)


def test_nan_and_numerically_equal_grid_values(tmp_path):
    with pytest.raises(InputError, match=r"\[grid\] speed_kmh\[1\] = nan: must be finite"):
        load_sweep(write(tmp_path, SMALL.replace("[200, 300, 400]", "[200, nan]")))
    with pytest.raises(InputError, match=r"\[grid\] speed_kmh: lists a value twice "
                                         r"\(200.0 and 200\)"):
        load_sweep(write(tmp_path, SMALL.replace("[200, 300, 400]", "[200.0, 200]")))
    with pytest.raises(InputError, match="case 2 repeats case 1"):
        sweep_from_dict({"metrics": ["sperling.centre"], "grid": {"speed_kmh": [300]},
                         "cases": [{"window_s": 5}, {"window_s": 5.0}]})


@pytest.mark.slow
def test_a_record_with_a_non_number_metric_is_run_again(tmp_path, run_cli):
    import json

    path = write(tmp_path, SMALL)
    out = tmp_path / "out"
    assert run_cli("sweep", path, "--out", out, "--workers", "1")[0] == 0
    reference = _csv(out)
    victim = sorted((out / "cases").glob("[0-9a-f]*.json"))[2]
    record = json.loads(victim.read_text())
    record["metrics"]["sperling.centre"] = "2.1"
    victim.write_text(json.dumps(record))
    status, _, err = run_cli("sweep", path, "--out", out, "--workers", "1")
    assert status == 0, err
    assert "6 cases (5 already done, 1 run" in err
    assert _csv(out) == reference


def test_empty_out_is_refused_and_a_busy_folder_says_who_holds_it(tmp_path, run_cli,
                                                                  monkeypatch):
    from rail_mbs.sweep.run import _folder_lock

    path = write(tmp_path, SMALL)
    monkeypatch.chdir(tmp_path)
    status, _, err = run_cli("sweep", path, "--out", "")
    assert status == 2 and "--out '': give the name of the output folder" in err
    assert not (tmp_path / "cases").exists()
    out = tmp_path / "out"
    with _folder_lock(out):  # another sweep (here: this process, another open file) holds it
        status, _, err = run_cli("sweep", path, "--out", out, "--workers", "1")
    assert status == 1, err
    assert f"{out} is in use by another sweep (pid {os.getpid()} on " in err
    assert err.count("\n") == 1 and not (out / "results.csv").exists()
    status, _, err = run_cli("sweep", path, "--out", out, "--workers", "1")  # released
    assert status == 0, err


@pytest.mark.slow
def test_workers_are_capped_at_the_cpus(run_cli, tmp_path):
    from rail_mbs.sweep.run import available_cpus

    cpus = available_cpus()
    with open_executor(workers=cpus + 50) as info:
        assert info.slots == cpus
        assert info.description.endswith(f"(asked for {cpus + 50}; this machine has {cpus} "
                                          f"CPUs)")
    status, _, err = run_cli("sweep", write(tmp_path, SMALL), "--out", tmp_path / "out",
                             "--workers", str(cpus + 50))
    assert status == 0, err
    assert f"note: --workers {cpus + 50}: this machine has {cpus} CPUs" in err


def test_a_dask_address_that_is_no_scheduler_fails_cleanly(monkeypatch):
    """A listener that says nothing and one that answers with HTTP: one RunError each, after
    the probe's timeout at most (here 1 s), never a hang nor a 3 EiB allocation."""
    import socket
    import threading

    pytest.importorskip("distributed", reason="'distributed' is not installed")
    import rail_mbs.sweep.executors as executors
    from rail_mbs.errors import RunError

    monkeypatch.setattr(executors, "_DASK_TIMEOUT_S", 1)
    silent = socket.create_server(("127.0.0.1", 0))
    http = socket.create_server(("127.0.0.1", 0))

    def answer_http():
        conn, _ = http.accept()
        conn.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n")
        conn.close()

    thread = threading.Thread(target=answer_http, daemon=True)
    thread.start()
    try:
        for server, says in ((silent, "the server sent nothing in 1 s"),
                             (http, "are not a Dask handshake")):
            address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
            with pytest.raises(RunError, match=f"--dask {address}: no Dask scheduler there "
                                               f"\\(.*{says}"):
                with open_executor(dask_address=address):
                    pass
    finally:
        thread.join(timeout=10)
        silent.close()
        http.close()


def test_an_interrupt_inside_a_reproduce_sweep_case_is_an_interrupt(tmp_path, run_cli,
                                                                   monkeypatch):
    """reproduce: an interrupt raised inside a case of a sweep-based item stops the run with
    exit 130; the item is 'interrupted', not 'failed', and no case is recorded as failed."""
    import json

    import rail_mbs.sweep.linear_engine as linear

    class Interrupted(KeyboardInterrupt):
        pass

    real, calls = linear.evaluate_case, []

    def interrupted_third(params):
        calls.append(1)
        if len(calls) == 3:
            raise Interrupted("interrupted at t = 1.0 s")
        return real(params)

    monkeypatch.setattr(linear, "evaluate_case", interrupted_third)
    out = tmp_path / "report"
    status, _, err = run_cli("reproduce", "--out", out, "--quick", "--only", "fig07",
                             "--workers", "1", "--quiet")
    assert status == 130, err
    item = json.loads((out / "results.json").read_text())["items"]["fig07"]
    assert item["status"] == "interrupted" and not item["error"]
    records = [json.loads(p.read_text()) for p in (out / "sweeps").rglob("cases/*.json")]
    assert len(records) == 2 and all(r["status"] == "ok" for r in records)
