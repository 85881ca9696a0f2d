"""The documents a user reads: the README's tour, the command reference, the performance record."""

import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from rail_mbs.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "scripts"


def script_module(name):
    """A module of scripts/ (they import each other as scripts run from that folder)."""
    if str(SCRIPTS) not in sys.path:
        sys.path.insert(0, str(SCRIPTS))
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def readme():
    return (ROOT / "README.md").read_text(encoding="utf-8")


def test_readme_is_short_and_types_no_dated_measurements():
    text = readme()
    assert len(text.splitlines()) <= 170
    assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text), "dates belong to docs/performance.md"
    assert "docs/performance.md" in text
    for doc in ("tutorial", "cli", "performance", "validation", "paper"):
        assert f"](docs/{doc}.md)" in text and (ROOT / "docs" / f"{doc}.md").is_file()


@pytest.mark.slow
def test_the_tour_tunes_the_vehicle_it_made(tmp_path):
    """Steps 1-2 of the README's tour, run as written: the file they make is the 8 t car with
    the absorber tune's own values in it (the tune of the finished file answers itself)."""
    tour = readme().split("## A short tour", 1)[1]
    block = re.search(r"```bash\n(.+?)\n```", tour, flags=re.S).group(1)
    steps = block.split("\n# 3.", 1)[0]
    (tmp_path / "models").symlink_to(ROOT / "models")
    env = {**os.environ, "PATH": os.pathsep.join([str(Path(sys.executable).parent),
                                                  os.environ.get("PATH", "")])}
    done = subprocess.run(["bash", "-euc", steps], cwd=tmp_path, env=env, capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    printed = re.search(r"k_e per support\s+(\S+)", done.stdout).group(1)
    assert printed in steps.replace(",", "")          # the values quoted are the ones printed
    tune = subprocess.run([sys.executable, "-m", "rail_mbs", "absorber", "tune", "--model",
                           "crh-8t.toml", "--json"], cwd=tmp_path, capture_output=True,
                          text=True)
    assert tune.returncode == 0, tune.stderr
    answer = json.loads(tune.stdout)
    assert answer["vehicle"] == "crh-8t"
    assert answer["bounce"]["mass_ratio"] == pytest.approx(8000.0 / 39000.0, rel=1e-12)
    in_file = answer["vehicle_file"]
    assert in_file["stiffness_per_side_n_per_m"] == pytest.approx(
        answer["stiffness_per_side_n_per_m"], abs=1.0)
    assert in_file["damping_per_side_n_s_per_m"] == pytest.approx(
        answer["damping_per_side_n_s_per_m"], abs=1.0)
    assert 'isolator = "hslds"' in (tmp_path / "crh-8t.toml").read_text()


def test_cli_reference_names_every_command_and_option():
    """docs/cli.md holds every command and option of the parser (scripts/cli_reference.py
    writes its reference part)."""
    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    reference = script_module("cli_reference")
    missing = []
    for name, parser in reference.commands(build_parser()):
        if f"### `{name}`" not in text:
            missing.append(name)
        for action in parser._actions:
            missing += [f"{name} {o}" for o in action.option_strings
                        if o.startswith("--") and o != "--help" and o not in text]
    assert not missing, ("not in docs/cli.md (run python scripts/cli_reference.py): "
                         + ", ".join(missing))


def test_every_benchmark_has_its_section_in_the_performance_record():
    text = (ROOT / "docs" / "performance.md").read_text(encoding="utf-8")
    for script in sorted(SCRIPTS.glob("benchmark_*.py")):
        source = script.read_text(encoding="utf-8")
        assert "performance_section(__file__" in source, script.name
        assert f"<!-- begin {script.stem} -->" in text and f"<!-- end {script.stem} -->" in text


def test_a_section_replaces_only_its_own_part():
    perfdoc = script_module("perfdoc")
    text = ("# P\n\nprose\n\n<!-- begin a -->\nold a\n<!-- end a -->\n\nbetween\n\n"
            "<!-- begin b -->\nold b\n<!-- end b -->\n\nafter\n")
    new = perfdoc.replace_section(text, "a", "new a\n")
    assert new == text.replace("old a", "new a")
    appended = perfdoc.replace_section(new, "c", "c's")
    assert appended == new + "\n<!-- begin c -->\nc's\n<!-- end c -->\n"
    assert perfdoc.replace_section(appended, "c", "c again").count("<!-- begin c -->") == 1


def test_a_benchmark_records_what_it_printed_with_machine_and_load(tmp_path, monkeypatch,
                                                                   capsys):
    perfdoc = script_module("perfdoc")
    target = tmp_path / "performance.md"
    monkeypatch.setenv("RAIL_MBS_PERFORMANCE_MD", str(target))
    with perfdoc.performance_section("scripts/benchmark_x.py", "X", notes="target: fast"):
        print("| route | s |\n|---|---|\n| a | 1 |")
    assert "| a | 1 |" in capsys.readouterr().out          # still printed
    text = target.read_text()
    assert "<!-- begin benchmark_x -->\n## X\n" in text and "target: fast" in text
    header = text.split("```text", 1)[0]
    assert f"{os.cpu_count()} cores (" in header and "load average " in header
    for name in ("Python ", "NumPy ", "SciPy ", "commit "):
        assert name in header
    assert re.search(r"on \d{4}-\d\d-\d\d \d\d:\d\d UTC", header)
    with pytest.raises(RuntimeError):      # a benchmark that fails records nothing
        with perfdoc.performance_section("scripts/benchmark_x.py", "X"):
            print("half a table")
            raise RuntimeError("solver failed")
    assert "half a table" not in target.read_text() and sys.stdout is not None
    monkeypatch.setenv("RAIL_MBS_PERFORMANCE_MD", "-")
    with perfdoc.performance_section("scripts/benchmark_y.py", "Y"):
        print("nothing kept")
    assert "benchmark_y" not in target.read_text()


def test_ci_prints_the_slowest_tests():
    ci = (ROOT / ".ci" / "run").read_text()
    assert re.search(r'^export PYTEST_ADDOPTS=.*--durations=15', ci, flags=re.M)
