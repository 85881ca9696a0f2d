"""The fidelity summary leads with the paper's main claim, tells a reason shown by a route from
one fitted to the paper, never holds a number tighter than its grid, and says when a bound is
met by our route alone."""

from __future__ import annotations

import json

import pytest

from rail_mbs.report import paper
from rail_mbs.report.run import reproduce

POINTS = ("centre", "leading", "trailing")


@pytest.fixture(scope="module")
def reference():
    return paper.load_reference()


def _routes(without_trailing=2.6, **others):
    rms = {"with": {p: 2.0 for p in POINTS},
           "without": {"centre": 2.135, "leading": 2.035, "trailing": without_trailing}}
    return {"RMS": rms, **others}


def test_the_summary_opens_with_the_400_kmh_sperling_reductions(tmp_path):
    report = reproduce(tmp_path / "r", quick=True, only="fig05,fig07", progress=False,
                       workers=1)
    assert report.status == 0
    doc = json.loads((tmp_path / "r" / "results.json").read_text())
    head = doc["paper_headline"]
    assert [r["key"] for r in head] == [f"sperling_reduction_400_{p}" for p in POINTS]
    assert [r["paper"] for r in head] == [0.273, 0.123, 0.136]
    routes = doc["items"]["fig07"]["numbers"]["sperling_routes_400_kmh"]["RMS"]
    for r, p in zip(head, POINTS):
        assert r["reproduced"] == pytest.approx(routes["without"][p] - routes["with"][p])
    md = (tmp_path / "r" / "report.md").read_text()
    summary = md[md.index("Fidelity summary"):]
    claim = summary.index("The paper's main claim")
    assert claim < summary.index("| item |")          # before the full table
    assert "0.273/0.123/0.136" in summary[claim:claim + 400]
    ours = "/".join(f"{r['reproduced']:.3f}" for r in head)
    assert ours in summary[claim:claim + 400]


def test_a_fitted_parameter_is_told_from_a_route(reference):
    fit = {"damping_per_axle_box_n_s_per_m": 9e3, "file_damping_per_axle_box_n_s_per_m": 8e3,
           "modes": [{"name": "bogie bounce (in-phase)", "frequency_hz": 6.9343,
                      "damping_ratio": 0.3061}]}
    lin = [{"name": "bogie bounce (in-phase)", "frequency_hz": 6.99, "damping_ratio": 0.29}]
    rows = paper.compare({"linear_modes_without_absorber": lin, "primary_damping_fit": fit},
                         reference)
    assert {r["status"] for r in rows} == {paper.EXPLAINED_BY_FIT}
    # a route computed in the run (here another criterion of the optimum) is the other kind
    rows = paper.compare({"equipment_optimum_n_per_m": 20e3,
                          "equipment_optimum_alternatives": {"other criterion": 27.1e3}},
                         reference)
    assert [r["status"] for r in rows] == [paper.EXPLAINED]
    counts = paper.status_counts(rows)
    assert counts[paper.EXPLAINED_ANY] == counts[paper.EXPLAINED] + counts[paper.EXPLAINED_BY_FIT]


def test_no_tolerance_is_finer_than_its_grid(reference):
    # the bounce peak read off the 0.005 Hz grid: the tolerance is at least two steps
    rows = paper.compare({"bounce_peak_frequency_hz": 0.68, "bounce_peak_grid_step_hz": 0.005},
                         reference)
    assert rows[0]["tolerance_value"] >= 2 * 0.005
    # a coarser grid widens it, with the reason
    rows = paper.compare({"bounce_peak_frequency_hz": 0.70, "bounce_peak_grid_step_hz": 0.02},
                         reference)
    assert rows[0]["tolerance_value"] == pytest.approx(0.04)
    assert "grid" in rows[0]["tolerance_reason"]
    assert rows[0]["status"] == paper.AGREES        # 0.70 is within two 0.02 Hz steps


def test_a_bound_most_routes_miss_says_so(reference):
    below = {f"route {i}": {"with": {p: 2.0 for p in POINTS},
                            "without": {p: 2.4 for p in POINTS}} for i in range(3)}
    above = {"route a": {"with": {p: 2.0 for p in POINTS}, "without": {p: 2.6 for p in POINTS}}}
    for others, status in ((below | above, paper.AGREES_ONE_ROUTE),
                           (above | dict(list(below.items())[:1]), paper.AGREES)):
        rows = paper.compare({"sperling_routes_400": _routes(**others)}, reference)
        bound = [r for r in rows if r["relation"] == "exceeds"]
        assert len(bound) == 1 and bound[0]["status"] == status, bound[0]
