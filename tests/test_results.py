"""The result protocol: a PSD saved and loaded keeps every field; a folder loads back as the
class that was saved."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rail_mbs.errors import InputError
from rail_mbs.folders import load_folder
from rail_mbs.linear.model import LinearModel
from rail_mbs.linear.pem import pem_psd
from rail_mbs.ride.psd import PSDResult
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle


def _same_psd(a: PSDResult, b: PSDResult) -> None:
    np.testing.assert_array_equal(a.f_hz, b.f_hz)
    assert a.outputs == b.outputs
    for o in a.outputs:
        np.testing.assert_array_equal(a[o], b[o])
    assert (a.speed_kmh, a.spectrum, a.label, a.meta, a.lines) == (
        b.speed_kmh, b.spectrum, b.label, b.meta, b.lines)


@pytest.mark.parametrize("model", ["crh-trailer", "crh-trailer-3-equipment"])
def test_a_psd_round_trips_field_for_field(model, tmp_path):
    """Every digit of the spectra, and speed, spectrum, label, meta and the harmonic lines
    (the three-unit car carries one) come back from the folder."""
    vehicle = Vehicle.load(model)
    psd = pem_psd(LinearModel.from_vehicle(vehicle, points=(3.5,)),
                  load_spectrum("german-high"), 300.0, label="a label")
    assert bool(psd.lines) == (model != "crh-trailer")
    back = PSDResult.load(psd.save(tmp_path / "psd"))
    _same_psd(psd, back)
    assert back.to_dict() == psd.to_dict() and back.summary() == psd.summary()
    assert json.loads(json.dumps(psd.to_dict()))["speed_kmh"] == 300.0
    summary = psd.summary()
    assert summary["band_rms"]["centre"]["0.3-3 Hz"] == psd.band_rms("centre", 0.3, 3.0)
    table = psd.table_markdown()
    assert table.splitlines()[0] == "| output | RMS 0.3-3 Hz | RMS 3-20 Hz |"
    assert f"{psd.band_rms('bounce', 3.0, 20.0):.4g}" in table.splitlines()[2]


def test_a_psd_folder_without_its_description_still_loads(tmp_path):
    psd = pem_psd(LinearModel.from_vehicle(Vehicle.load()), load_spectrum("german-high"), 250.0)
    psd.to_csv(tmp_path / "psd.csv")            # an old folder: no psd.json
    back = PSDResult.load(tmp_path)
    assert back.outputs == psd.outputs and back.speed_kmh is None
    np.testing.assert_allclose(back["centre"], psd["centre"], rtol=1e-9)
    with pytest.raises(InputError, match="psd.csv: missing"):
        PSDResult.load(tmp_path / "nothing")
    (tmp_path / "psd.json").write_text("{}")
    with pytest.raises(InputError, match="psd.json: not a PSD description"):
        PSDResult.load(tmp_path)


def test_the_psd_command_folder_loads_as_its_psd(run_cli, tmp_path):
    status, _, err = run_cli("psd", "--speed", "300", "--out", tmp_path)
    assert status == 0, err
    psd = load_folder(tmp_path)
    assert isinstance(psd, PSDResult)
    assert psd.speed_kmh == 300.0 and psd.spectrum and psd.meta["vehicle"] == "crh-trailer"
    direct = pem_psd(LinearModel.from_vehicle(Vehicle.load()), load_spectrum(psd.spectrum),
                     300.0)
    _same_psd(psd, direct)


def test_a_sweep_loads_back_from_its_folder(tmp_path):
    """The folder a sweep ran into gives back the same cases and records; saving that result
    elsewhere and loading it again keeps them too."""
    from rail_mbs.sweep.definition import sweep_from_dict
    from rail_mbs.sweep.run import SweepResult, run_sweep

    sweep = sweep_from_dict({"engine": "linear", "model": "crh-trailer",
                             "metrics": ["sperling.centre", "band_rms.bounce_0.3_3"],
                             "grid": {"speed_kmh": [250.0, 300.0]},
                             "cases": [{"absorber": True}, {"absorber": False}]})
    ran = run_sweep(sweep, tmp_path / "run", workers=1, progress=False, plot=False)
    loaded = load_folder(tmp_path / "run")
    assert isinstance(loaded, SweepResult)
    assert [c.key for c in loaded.cases] == [c.key for c in ran.cases]
    assert loaded.records == ran.records and loaded.values("sperling.centre") == ran.values(
        "sperling.centre")
    assert loaded.to_dict() == ran.to_dict() and loaded.summary() == ran.summary()
    again = SweepResult.load(loaded.save(tmp_path / "copy"))
    assert again.records == ran.records and again.csv_text() == ran.csv_text()
    table = ran.table_markdown().splitlines()
    assert table[0] == ("| speed_kmh | absorber | sperling.centre | band_rms.bounce_0.3_3 "
                        "| status |")
    assert len(table) == 2 + 4 and table[2].startswith("| 250.0 | true | ")
