"""A working range no HSLDS mount can give is one line naming the vehicle file and its key, on
every path that designs the mount (simulate, model check), never a traceback."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def wide_range(tmp_path) -> Path:
    text = (ROOT / "models" / "crh-trailer.toml").read_text()
    text, n = re.subn(r"^working_range = 0\.03\b", "working_range = 0.5", text, flags=re.M)
    assert n == 1
    path = tmp_path / "wide-range.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("command", [
    ("simulate", "--isolator", "hslds", "--speed", "300", "--duration", "1"),
    ("model", "check", "--isolator", "hslds")])
def test_an_impossible_working_range_names_file_and_key(tmp_path, run_cli, wide_range,
                                                        command):
    argv = [*command, "--model", wide_range]
    if command[0] == "simulate":
        argv += ["--out", tmp_path / "run"]
    status, _, err = run_cli(*argv)
    assert status == 2, err
    assert "Traceback" not in err and "KeyError" not in err
    last = err.strip().splitlines()[-1]
    assert f"{wide_range}: absorber.working_range = 0.5 m" in last
