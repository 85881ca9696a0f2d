"""A report on a vehicle of one's own: every item computes with it, no label says "paper",
an item that does not apply is skipped with the reason, and a search stopped by its budget
fails its item."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import pytest

from rail_mbs.report.context import ItemOutcome, ReportContext
from rail_mbs.report.registry import ITEMS
from rail_mbs.report.run import reproduce, run_item
from rail_mbs.report.settings import QUICK
from rail_mbs.studies.linear import ride_vs_speed
from rail_mbs.track.spectra import load_spectrum
from rail_mbs.vehicle.definition import Vehicle

ROOT = Path(__file__).resolve().parents[1]


def _own_vehicle(tmp_path, shipped: str, absorber_mass: float = 5000.0) -> Path:
    """A copy of a shipped vehicle with another name and equipment mass (not the paper's)."""
    text = (ROOT / "models" / f"{shipped}.toml").read_text()
    text = re.sub(r'^name = ".*"$', 'name = "own-car"', text, count=1, flags=re.M)
    head, _, tail = text.partition("[absorber]")
    tail = re.sub(r"^mass = [0-9.]+", f"mass = {absorber_mass}", tail, count=1, flags=re.M)
    path = tmp_path / f"own-{shipped}.toml"
    path.write_text(head + "[absorber]" + tail)
    return path


def _context(tmp_path, model, settings=QUICK):
    return ReportContext(tmp_path / "report", settings, 1, None, False, False, model)


def _run(ctx, key) -> ItemOutcome:
    item = next(i for i in ITEMS if i.key == key)
    outcome = ItemOutcome(item.key, item.title, item.spec, item.shows)
    (ctx.out_dir / "logs").mkdir(parents=True, exist_ok=True)
    try:
        run_item(item, outcome, ctx)
    finally:
        ctx.close()
    return outcome


def test_flexible_items_on_a_rigid_own_vehicle_are_skipped_with_the_reason(tmp_path):
    path = _own_vehicle(tmp_path, "crh-trailer")
    report = reproduce(tmp_path / "r", quick=True, only="bending,equipment_frequency",
                       progress=False, model=str(path), workers=1)
    assert report.status == 0
    for o in report.outcomes:
        assert o.status == "skipped", (o.key, o.status, o.error)
        assert "rigid" in o.error and "own-car" in o.error
        assert not o.figures
    doc = json.loads((tmp_path / "r" / "results.json").read_text())
    assert doc["items"]["bending"]["status"] == "skipped"


def test_equipment_frequency_on_a_flexible_own_vehicle_uses_its_own_body(tmp_path):
    path = _own_vehicle(tmp_path, "crh-trailer-flexible", absorber_mass=5000.0)
    outcome = _run(_context(tmp_path, str(path)), "equipment_frequency")
    assert outcome.status == "ok", outcome.error
    own = Vehicle.load(str(path))
    spec = load_spectrum("german-high")
    # the rigid row: the same body with its bending modes off (not the shipped crh-trailer)
    rigid = own.with_overrides({"car_body.bending_modes": 0})
    for body, v in (("rigid", rigid), ("flexible", own)):
        direct = ride_vs_speed(v, spec, [350.0])
        for p, w in outcome.numbers["design"][body]["sperling"].items():
            assert w == pytest.approx(float(direct.sperling[p][0]), rel=1e-9)
        a = v.absorber
        f_own = (2 * a.stiffness_per_side / a.mass) ** 0.5 / (2 * 3.141592653589793)
        assert outcome.numbers["design"][body]["frequency_hz"] == pytest.approx(f_own)
    paper = ride_vs_speed(Vehicle.load("crh-trailer"), spec, [350.0])
    assert outcome.numbers["design"]["rigid"]["sperling"]["centre"] != pytest.approx(
        float(paper.sperling["centre"][0]), rel=1e-6)
    assert "paper" not in json.dumps(outcome.blocks)


def test_an_optimiser_stopped_by_its_budget_fails_its_item_and_no_label_says_paper(tmp_path):
    path = _own_vehicle(tmp_path, "crh-trailer")
    settings = dataclasses.replace(QUICK, optimise_evaluations=6)
    outcome = _run(_context(tmp_path, str(path), settings), "optimisation")
    assert outcome.status == "failed"
    assert "did not converge" in outcome.error and "6 evaluations" in outcome.error
    assert "vehicle file" in outcome.numbers["designs"]
    assert "paper" not in json.dumps(outcome.numbers["designs"] | {"b": outcome.blocks})


def test_quick_optimisation_budget_converges_on_the_paper_vehicle(tmp_path):
    outcome = _run(_context(tmp_path, None), "optimisation")
    assert outcome.status == "ok", outcome.error
    assert outcome.numbers["success"] is True
    assert "vehicle file (paper)" in outcome.numbers["designs"]


def test_fig02_text_and_table_state_one_mass_ratio(tmp_path):
    path = _own_vehicle(tmp_path, "crh-trailer", absorber_mass=5000.0)
    outcome = _run(_context(tmp_path, str(path)), "fig02")
    assert outcome.status == "ok", outcome.error
    mu = outcome.numbers["mass_ratio"]
    assert mu == pytest.approx(5000.0 / 39000.0, rel=1e-2)
    text = outcome.shows + json.dumps(outcome.blocks, ensure_ascii=False)
    stated = {float(m) for m in re.findall(r"μ = ([0-9.]+)", text)}
    assert stated == {float(f"{mu:g}")}


def test_speeds_set_the_speed_range_of_the_speed_sweeps(tmp_path, run_cli):
    status, _, err = run_cli("reproduce", "--quick", "--quiet", "--only", "fig07,layout",
                             "--speeds", "300,250", "--workers", "1", "--out", tmp_path / "r")
    assert status == 0, err
    doc = json.loads((tmp_path / "r" / "results.json").read_text())
    assert doc["items"]["fig07"]["numbers"]["speeds_kmh"] == [250.0, 300.0]
    assert list(doc["items"]["layout"]["numbers"]["speeds_kmh"]) == [250.0, 300.0]
    assert doc["provenance"]["settings"]["speeds_kmh"] == [250.0, 300.0]
    # the same W_z as the linear engine at those speeds
    direct = ride_vs_speed(Vehicle.load("crh-trailer"), load_spectrum("german-high"),
                           [250.0, 300.0])
    got = doc["items"]["fig07"]["numbers"]["with_absorber"]
    for p in ("centre",):
        assert got[p] == pytest.approx([float(x) for x in direct.sperling[p]], rel=1e-9)
    assert "--speeds 300,250" in doc["provenance"]["command"]


@pytest.mark.parametrize("speeds", ["0,300", "300,1e6", ","])
def test_speeds_outside_the_rule_are_refused(tmp_path, run_cli, speeds):
    status, _, err = run_cli("reproduce", "--quick", "--only", "fig07", "--speeds", speeds,
                             "--out", tmp_path / "r")
    assert status == 2
    assert "--speeds" in err and "Traceback" not in err
    assert not (tmp_path / "r").exists()


def test_ride_names_variants_the_linear_model_cannot_tell_apart(tmp_path, run_cli):
    # HSLDS mounts act in the multibody model only: crh-trailer-hslds rides as crh-trailer
    status, _, err = run_cli("ride", "--model", "crh-trailer", "--model", "crh-trailer-hslds",
                             "--model", "crh-trailer-flexible", "--variant", "no-absorber",
                             "--speeds", "300,350", "--out", tmp_path / "o")
    assert status == 0, err
    named = [line for line in err.splitlines() if "same Sperling indices" in line]
    assert len(named) == 2
    assert "crh-trailer-hslds gives the same Sperling indices as crh-trailer " in named[0]
    assert "crh-trailer-hslds, no absorber" in named[1] and "flexible" not in err
    assert (tmp_path / "o" / "ride.png").is_file()


def test_plot_channels_overlays_the_chosen_channels(tmp_path, run_cli):
    from rail_mbs.mbs.plots import plot_channels
    from rail_mbs.mbs.simulation import load_simulation

    runs = []
    for speed in ("250", "300"):
        folder = tmp_path / f"run{speed}"
        status, _, err = run_cli("simulate", "--speed", speed, "--duration", "3", "--out",
                                 folder)
        assert status == 0, err
        runs.append(folder)
    channels = ["car_body_acc_centre", "bogie_leading_z"]
    status, _, err = run_cli("plot", *runs, "--channels", ",".join(channels), "--out",
                             tmp_path / "p")
    assert status == 0, err
    assert (tmp_path / "p" / "time_history.png").is_file()
    results = [load_simulation(r) for r in runs]
    fig = plot_channels(results, ["a", "b"], channels, t_max=None)
    panels = [ax for ax in fig.axes if ax.lines]
    assert len(panels) == 2
    for ax, channel in zip(panels, channels):
        for line, result in zip(ax.lines, results):
            keep = result.time_s >= result.default_discard_s()
            assert list(line.get_ydata()) == list(result.signals[channel][keep])
    status, _, err = run_cli("plot", *runs, "--channels", "no_such_channel", "--out",
                             tmp_path / "q")
    assert status == 2 and "no_such_channel" in err and "Traceback" not in err
    assert not (tmp_path / "q").exists()
