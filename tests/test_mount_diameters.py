"""A disc whose inner diameter is not below its outer one is refused where the vehicle file is
read: one line naming the file and both keys, for [hslds_mount] and [hslds_mounts.<name>]."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from rail_mbs import Vehicle
from rail_mbs.errors import VehicleFileError

ROOT = Path(__file__).resolve().parents[1]


def _with_inner_diameter(tmp_path, value: str) -> Path:
    text = (ROOT / "models" / "crh-trailer-hslds.toml").read_text()
    text, n = re.subn(r"^inner_diameter = .*$", f"inner_diameter = {value}", text, flags=re.M)
    assert n == 1
    path = tmp_path / "bad-disc.toml"
    path.write_text(text)
    return path


def test_inner_diameter_at_or_above_outer_is_named_by_its_keys(tmp_path):
    path = _with_inner_diameter(tmp_path, "0.2")
    with pytest.raises(VehicleFileError) as err:
        Vehicle.load(path)
    message = str(err.value)
    assert str(path) in message
    assert "hslds_mount.inner_diameter = 0.2 m" in message
    assert "hslds_mount.outer_diameter" in message


def test_the_cli_says_it_in_one_line_with_exit_2(tmp_path, run_cli):
    path = _with_inner_diameter(tmp_path, "0.18")   # equal to D: no annulus either
    status, _, err = run_cli("model", "check", "--model", path)
    assert status == 2 and len(err.strip().splitlines()) == 1
    assert "hslds_mount.inner_diameter = 0.18 m" in err and "Traceback" not in err


def test_a_valid_disc_still_loads():
    assert Vehicle.load("crh-trailer-hslds").hslds_mount is not None
