"""The paper's published numbers beside the reproduction (rail_mbs.paper, report, --model)."""

from __future__ import annotations

import json
import math
import shlex
from pathlib import Path

import pytest

from rail_mbs.report import paper
from rail_mbs.data import tomllib
from rail_mbs.report.build import reproduce
from rail_mbs.vehicle.definition import Vehicle

# Typed from the paper (Table 3 as printed, and the text's numbers) — not read from the file.
TABLE3_SPOTS = {  # mode: (linear f, linear zeta %, SIMPACK f, SIMPACK zeta %)
    "car body bounce": (0.6782, 10.51, 0.6831, 10.52),
    "car body pitch": (0.8992, 13.98, 0.9102, 14.02),
    "bogie bounce (anti-phase)": (6.9271, 30.74, 7.0681, 30.82),
    "trailing bogie pitch": (12.3947, 45.41, 12.5851, 45.85),
}
STATEMENT_SPOTS = {
    "sperling_reduction_400_centre": ("equals", 0.273),
    "sperling_reduction_400_leading": ("equals", 0.123),
    "sperling_reduction_400_trailing": ("equals", 0.136),
    "sperling_trailing_without_absorber_400": ("exceeds", 2.5),
    "bounce_peak_reduction_mass_ratio_0.1": ("equals", 96.7),
    "pitch_peak_reduction_inertia_ratio_0.1": ("equals", 58.5),
    "equipment_optimum_stiffness_per_mount": ("equals", 27e3),
    "bounce_peak_frequency": ("equals", 0.6782),
}


@pytest.fixture(scope="module")
def reference():
    return paper.load_reference()


def test_reference_file_holds_the_papers_numbers(reference):
    modes = {m["mode"]: m for m in reference["table3"]["mode"]}
    assert len(modes) == 6 and len(reference["table3"]["mode"]) == 6
    for name, (f_lin, z_lin, f_sim, z_sim) in TABLE3_SPOTS.items():
        m = modes[name]
        assert (m["linear_frequency_hz"], m["linear_damping_percent"],
                m["simpack_frequency_hz"], m["simpack_damping_percent"]) == \
            (f_lin, z_lin, f_sim, z_sim), name
    statements = {s["key"]: s for s in reference["statement"]}
    for key, (relation, value) in STATEMENT_SPOTS.items():
        assert statements[key]["relation"] == relation and statements[key]["value"] == value
        assert statements[key]["where"]                      # each says where it is printed
    # reductions are stored positive, with "reduction" in the quantity
    for s in reference["statement"]:
        if "reduction" in s["key"]:
            assert s["value"] > 0 and "reduction" in s["quantity"]


def test_reference_file_is_shipped_with_the_package():
    root = Path(__file__).resolve().parent.parent
    setup = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "rail_mbs.reference" in setup["packages"]
    assert (root / setup["package-dir"]["rail_mbs.reference"] / "paper.toml").is_file()
    assert setup["package-data"]["rail_mbs.reference"] == ["*.toml"]


def _modes(names_f_z):
    return [{"name": n, "frequency_hz": f, "damping_ratio": z} for n, f, z in names_f_z]


def test_statuses_follow_from_the_tolerances(reference):
    tol_f = paper.TOLERANCES["frequency"].value
    bounce = 0.6782
    inside, outside = bounce * (1 + 0.9 * tol_f), bounce * (1 + 1.1 * tol_f)
    for value, status in ((inside, paper.AGREES), (outside, paper.OPEN)):
        rows = paper.compare({"linear_modes_without_absorber":
                              _modes([("car body bounce", value, 0.1051)])}, reference)
        freq = [r for r in rows if "damped frequency" in r["quantity"]]
        assert len(freq) == 1 and freq[0]["status"] == status
        assert freq[0]["deviation"] == pytest.approx(value - bounce, abs=1e-15)
    # damping: absolute tolerance in percentage points
    tol_z = paper.TOLERANCES["damping"].value
    rows = paper.compare({"linear_modes_without_absorber": _modes(
        [("car body bounce", bounce, (10.51 + 0.9 * tol_z) / 100)])}, reference)
    assert [r["status"] for r in rows if "damping" in r["quantity"]] == [paper.AGREES]
    # an alternative route within tolerance explains the difference; outside, it stays open
    k = 27e3
    tol_k = paper.TOLERANCES["optimum_stiffness"].value
    for alt, status in ((k * (1 + 0.5 * tol_k), paper.EXPLAINED),
                        (k * (1 + 2 * tol_k), paper.OPEN)):
        rows = paper.compare({"equipment_optimum_n_per_m": 0.5 * k,
                              "equipment_optimum_alternatives": {"other criterion": alt}},
                             reference)
        assert [r["status"] for r in rows] == [status]
    # a bound: on its side agrees, else differs
    def routes(trailing_without):
        one = {"with": {"centre": 2.0, "leading": 2.3, "trailing": 2.4},
               "without": {"centre": 2.273, "leading": 2.423, "trailing": trailing_without}}
        return {"RMS": one}
    for w, status in ((2.51, paper.AGREES), (2.49, paper.OPEN)):
        rows = paper.compare({"sperling_routes_400": routes(w)}, reference)
        bound = [r for r in rows if r["relation"] == "exceeds"]
        assert len(bound) == 1 and bound[0]["status"] == status


def test_a_route_explains_the_sperling_reductions_only_at_every_point(reference):
    paper_red = {"centre": 0.273, "leading": 0.123, "trailing": 0.136}
    ours = {"with": {p: 2.0 for p in paper_red}, "without": {p: 2.05 for p in paper_red}}
    hits_trailing = {"with": {p: 2.0 for p in paper_red},
                     "without": {"centre": 2.05, "leading": 2.05, "trailing": 2.136}}
    hits_all = {"with": {p: 2.0 for p in paper_red},
                "without": {p: 2.0 + v for p, v in paper_red.items()}}
    rows = paper.compare({"sperling_routes_400": {"RMS": ours, "one point": hits_trailing}},
                         reference)
    red = [r for r in rows if "reduction" in r["quantity"]]
    assert [r["status"] for r in red] == [paper.OPEN] * 3
    rows = paper.compare({"sperling_routes_400": {"RMS": ours, "all points": hits_all}},
                         reference)
    red = [r for r in rows if "reduction" in r["quantity"]]
    assert [r["status"] for r in red] == [paper.EXPLAINED] * 3
    assert all("all points" in r["note"] for r in red)


def test_paper_vehicle_is_decided_by_content_not_name(tmp_path):
    base = Vehicle.load()
    assert paper.is_paper_vehicle(base)
    src = Path(base.path).read_text()
    renamed = tmp_path / "my-copy.toml"
    renamed.write_text(src.replace('name = "crh-trailer"', 'name = "my-copy"'))
    assert Vehicle.load(renamed).name == "my-copy" and paper.is_paper_vehicle(Vehicle.load(renamed))
    edited = tmp_path / "crh-trailer.toml"        # the paper's name, other content
    edited.write_text(src.replace("damping_per_axle_box = 13e3", "damping_per_axle_box = 14e3"))
    assert Vehicle.load(edited).name == "crh-trailer"
    assert not paper.is_paper_vehicle(Vehicle.load(edited))


def test_fitted_primary_damping_gives_the_papers_bogie_damping(vehicle, reference):
    fit = paper.fit_primary_damping(vehicle, reference)
    # the paper's Table 3 bogie modes are those of c_p close to 13.3 kN s/m, not Table 1's 13
    assert fit["damping_per_axle_box_n_s_per_m"] == pytest.approx(13.3e3, rel=5e-3)
    got = {m["name"]: m for m in fit["modes"]}
    for name, (f_lin, z_lin, _, _) in TABLE3_SPOTS.items():
        if name.startswith("car body"):
            continue
        assert 100 * got[name]["damping_ratio"] == pytest.approx(z_lin, abs=0.01)
        assert got[name]["frequency_hz"] == pytest.approx(f_lin, rel=2e-4)


def test_every_comparison_row_is_computed_in_the_run(tmp_path):
    rep = reproduce(tmp_path, quick=True, only="fig05,table3", progress=False)
    assert rep.status == 0
    results = json.loads((tmp_path / "results.json").read_text())
    rows = results["paper_comparison"]
    assert rows and {r["item"] for r in rows} == {"fig05", "table3"}
    assert set(paper.STATUSES) >= {r["status"] for r in rows}
    assert results["paper_comparison_summary"] == paper.status_counts(rows)
    keys = {"item", "quantity", "unit", "paper", "reproduced", "deviation", "status", "note"}
    items = results["items"]
    lin = {m["name"]: m for m in
           items["table3"]["numbers"]["without_absorber"]["linear_modes_without_absorber"]}
    exu = {m["name"]: m for m in
           items["table3"]["numbers"]["without_absorber"]["exudyn_modes_without_absorber"]}
    for r in rows:
        assert keys <= set(r) and math.isfinite(r["reproduced"])
        assert r["deviation"] == pytest.approx(r["reproduced"] - r["paper"], abs=1e-12)
        if r["item"] == "fig05":
            peak = items["fig05"]["numbers"]["peak_reduction"]["bounce"]
            assert r["reproduced"] == peak["without_absorber_peak_hz"]
            continue
        name = r["quantity"].split(",")[0]
        source = exu if "SIMPACK" in r["quantity"] else lin
        value = source[name]["frequency_hz" if r["unit"] == "Hz" else "damping_ratio"]
        assert r["reproduced"] == pytest.approx(value * (1 if r["unit"] == "Hz" else 100),
                                                rel=1e-12)
    # the Exudyn model (same planar model) agrees with the linear one; SIMPACK's gap explained
    assert all(abs(exu[n]["frequency_hz"] / lin[n]["frequency_hz"] - 1) < 1e-6 for n in lin)
    sim = [r for r in rows if "SIMPACK" in r["quantity"] and r["unit"] == "Hz"]
    assert len(sim) == 6
    # the car body's chain holds on routes alone; the bogies' rests on the fitted primary
    # damping of the linear link, so it is explained by a fitted parameter
    for r in sim:
        body = r["quantity"].startswith("car body")
        assert r["status"] == (paper.EXPLAINED if body else paper.EXPLAINED_BY_FIT), r
    md = (tmp_path / "report.md").read_text()
    assert "Fidelity summary" in md and "f_d paper SIMPACK (Hz)" in md
    assert md.index("Fidelity summary") < md.index("## Summary")


def test_reproduce_on_another_vehicle(tmp_path, run_cli):
    src = Path(Vehicle.load().path).read_text()
    model = tmp_path / "stiff-primary.toml"
    model.write_text(src.replace('name = "crh-trailer"', 'name = "stiff-primary"')
                     .replace("stiffness_per_axle_box = 1280e3", "stiffness_per_axle_box = 1600e3"))
    out = tmp_path / "report"
    status, _, err = run_cli("reproduce", "--quick", "--quiet", "--model", model, "--out", out,
                             "--only", "fig02,table3")
    assert status == 0, err
    results = json.loads((out / "results.json").read_text())
    assert results["paper_comparison"] == [] and not results["vehicle"]["is_paper_vehicle"]
    assert results["vehicle"]["name"] == "stiff-primary"
    words = shlex.split(results["provenance"]["command"])
    assert words[words.index("--model") + 1] == str(model)
    md = (out / "report.md").read_text()
    assert md.startswith("# rail_mbs — the study for vehicle stiff-primary")
    assert "Fidelity summary" not in md and "SIMPACK (Hz)" not in md
    # the items ran on this vehicle: its stiffer primary raises the bogie bounce frequency
    own = {m["name"]: m["frequency_hz"] for m in
           results["items"]["table3"]["numbers"]["without_absorber"]
           ["linear_modes_without_absorber"]}
    k_p, m_t = 2 * 2 * 1600e3, 2624.0        # two wheelsets of two axle boxes under a bogie
    assert own["bogie bounce (in-phase)"] > 6.95
    assert own["bogie bounce (in-phase)"] < math.sqrt(k_p / m_t) / (2 * math.pi) * 1.2
    # Fig. 2 at the vehicle's own mass ratio
    assert results["items"]["fig02"]["numbers"]["mass_ratio"] == pytest.approx(
        float(f"{6000 / 39000:.3g}"))


def test_reproduce_bad_model_is_an_input_error(tmp_path, run_cli):
    out = tmp_path / "report"
    status, _, err = run_cli("reproduce", "--model", tmp_path / "nope.toml", "--out", out)
    assert status == 2 and "nope.toml: vehicle file not found" in err
    assert len(err.strip().splitlines()) == 1 and not out.exists()


def test_reproduce_needs_a_vehicle_with_an_absorber(tmp_path, run_cli):
    src = Path(Vehicle.load().path).read_text()
    model = tmp_path / "bare.toml"
    model.write_text(src[:src.index("[absorber]")])
    out = tmp_path / "report"
    status, _, err = run_cli("reproduce", "--model", model, "--out", out)
    assert status == 2 and "bare.toml: the vehicle has no [absorber] section" in err
    assert not out.exists()


def test_sperling_routes_hold_every_route_on_the_same_psd(vehicle):
    from rail_mbs.linear.model import LinearModel
    from rail_mbs.linear.pem import default_frequency_grid, pem_psd
    from rail_mbs.ride.indices import sperling_from_psd, sperling_gbt5599_from_psd
    from rail_mbs.track.spectra import load_spectrum

    spectrum = load_spectrum("german-high")
    routes = paper.sperling_routes(vehicle, spectrum, 400.0)
    assert {"RMS", "covariance", "Garg–Dukkipati lines, 5 s",
            "GB/T 5599 Annex E lines, 5 s"} <= set(routes)
    f = default_frequency_grid()
    bare = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, 400.0, f)
    assert routes["GB/T 5599 Annex E lines, 5 s"]["without"]["trailing"] == \
        sperling_gbt5599_from_psd(f, bare["trailing"], window_s=5.0)
    # the covariance (Lyapunov) route is an independent computation of the RMS route
    for state in ("with", "without"):
        for p in paper.POINTS:
            assert routes["covariance"][state][p] == pytest.approx(routes["RMS"][state][p],
                                                                  abs=2e-3)
    assert routes["RMS"]["without"]["centre"] == sperling_from_psd(f, bare["centre"])
