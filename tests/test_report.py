"""``rail-mbs reproduce``: every docs/theory.md §8 item, figures, report.md/html, results.json."""

from __future__ import annotations

import base64
import json
import re
import shlex
import shutil
import subprocess
from html.parser import HTMLParser

import pytest

from rail_mbs.report import run as report_run
from rail_mbs.report.build import ITEMS, PAPER_ITEMS, Item, reproduce
from rail_mbs.report.page import markdown_to_html
from rail_mbs.vehicle.definition import Vehicle
from rail_mbs.tables import markdown_table
from rail_mbs.report.labels import readable_label, readable_pair, readable_range, readable_value

# The figure each docs/theory.md §8 item must produce (named as the scripts name them).
EXPECTED_FIGURES = {
    "Fig. 2": "fig02_absorber_amplification.png", "Fig. 4": "fig04_track_spectrum.png",
    "Fig. 5": "fig05_body_psd.png", "Fig. 6": "fig06_bogie_psd.png",
    "Fig. 7": "fig07_sperling_speed.png", "Fig. 8": "fig08_mass_ratio.png",
    "Fig. 9": "fig09_disc_spring.png", "Fig. 12": "fig12_isolator_stiffness.png",
    "Fig. 13": "fig13_static_deflection.png", "Fig. 15": "fig15_exudyn_vs_pem.png",
    "Fig. 16": "fig16_equipment_stiffness.png",
}
MODE_KEYS = {"name", "frequency_hz", "natural_frequency_hz", "damping_ratio"}


def test_every_spec_item_has_a_report_item():
    assert [i.spec for i in ITEMS if i.spec] == list(PAPER_ITEMS)
    assert len({i.key for i in ITEMS}) == len(ITEMS)


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    from rail_mbs.cli import main

    out = tmp_path_factory.mktemp("report")
    status = main(["reproduce", "--quick", "--out", str(out), "--quiet"])
    return out, status


@pytest.mark.slow
def test_reproduce_quick_produces_every_item(quick_report):
    out, status = quick_report
    results = json.loads((out / "results.json").read_text())
    failed = {k: (v["status"], v["error"]) for k, v in results["items"].items()
              if v["status"] != "ok"}
    assert status == 0 and not failed, f"items not ok: {failed}"
    md = (out / "report.md").read_text()
    for spec in PAPER_ITEMS:
        assert f"docs/theory.md §8 item {spec}:" in md, spec
    for spec, name in EXPECTED_FIGURES.items():
        assert (out / name).stat().st_size > 5000, name
        assert f"]({name})" in md, name
    for item in results["items"].values():
        for name in item["figures"]:
            assert (out / name).is_file()
    assert "Provenance" in md and "exudyn" in md and "git commit" in md


@pytest.mark.slow
def test_report_html_is_self_contained(quick_report):
    out, _ = quick_report
    text = (out / "report.html").read_text()
    assert text.startswith("<!DOCTYPE html>")
    sources = re.findall(r'src="([^"]*)"', text)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    assert len(sources) >= len(EXPECTED_FIGURES)
    # every figure of every item is embedded, and is the PNG written beside the report
    results = json.loads((out / "results.json").read_text())
    figures = [name for item in results["items"].values() for name in item["figures"]]
    assert len(sources) == len(figures) and "missing</em>" not in text
    embedded = {base64.b64decode(s.split(",", 1)[1]) for s in sources}
    assert all((out / name).read_bytes() in embedded for name in figures)
    assert "<table>" in text and "<code>" in text


@pytest.mark.slow
def test_results_json_contract(quick_report, run_cli):
    out, _ = quick_report
    results = json.loads((out / "results.json").read_text())
    # modes: entries exactly as `rail-mbs modes --json`
    status, linear, _ = run_cli("modes", "--json")
    assert status == 0
    status, exudyn, _ = run_cli("modes", "--engine", "exudyn", "--json")
    assert status == 0
    assert results["modes"]["linear"] == json.loads(linear)["modes"]
    expected = json.loads(exudyn)["modes"]
    assert [set(m) for m in results["modes"]["exudyn"]] == [MODE_KEYS] * len(expected)
    for a, b in zip(results["modes"]["exudyn"], expected, strict=True):
        assert a["name"] == b["name"]
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=1e-9)
        assert a["damping_ratio"] == pytest.approx(b["damping_ratio"], rel=1e-9)
    # sperling vs speed, with and without absorber, checked against a direct library call
    sp = results["sperling"]
    assert sp["speeds_kmh"][0] == 200 and sp["speeds_kmh"][-1] == 400
    from rail_mbs.sweep.linear_engine import evaluate_case

    i = sp["speeds_kmh"].index(300.0)
    for absorber, key in ((True, "with_absorber"), (False, "without_absorber")):
        direct = evaluate_case({"model": "crh-trailer", "speed_kmh": 300.0,
                                "spectrum": "german-high", "absorber": absorber})
        for p in ("centre", "leading", "trailing"):
            assert len(sp[key][p]) == len(sp["speeds_kmh"])
            assert sp[key][p][i] == pytest.approx(direct["sperling"][p], rel=1e-12)
    assert max(sp["with_absorber"]["centre"]) < max(sp["without_absorber"]["centre"])
    ratio = results["welch_pem_band_ratio"]
    assert set(ratio) == {"bounce", "pitch", "centre", "leading", "trailing"}
    assert all(0.7 < v < 1.3 for v in ratio.values())
    k = results["equipment_optimum_stiffness_per_mount_n_per_m"]
    assert isinstance(k, float) and 5e3 < k < 2e5
    prov = results["provenance"]
    assert prov["versions"]["exudyn"] and prov["settings"]["name"] == "quick"
    assert prov["command"] == shlex.join(["rail-mbs", "reproduce", "--out", str(out),
                                          "--quick"])
    assert "commit" in prov["git"] and prov["wall_time_s"] > 0
    items = results["items"]
    assert items["fig15"]["provenance"]["seed"] == prov["settings"]["fig15_seed"]
    assert items["monte_carlo"]["provenance"]["seeds"] == prov["settings"]["monte_carlo_seeds"]
    assert all(item["wall_time_s"] > 0 for item in items.values())


@pytest.mark.slow
def test_tolerance_item_table_is_its_json_and_states_the_findings(quick_report):
    """The report's HSLDS tolerance table shows the numbers results.json holds, and the
    findings it states (+10 % mass as built on the bump stop, re-set to the design) hold."""
    out, _ = quick_report
    item = json.loads((out / "results.json").read_text())["items"]["hslds_tolerance"]
    assert item["status"] == "ok" and item["figures"] == ["hslds_tolerance.png"]
    doc = item["numbers"]
    md = (out / "report.md").read_text()
    section = re.split(r"\n##+ ", md.split("### Beyond: HSLDS mount tolerances", 1)[1])[0]
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in section.splitlines()
            if line.startswith("| ") and not line.startswith("| tolerance")]
    names = [t["name"] for t in doc["tolerances"]]
    assert [r[:2] for r in rows] == [[n, s] for n in names for s in ("as built", "seat re-set")]
    for k, row in enumerate(rows):
        m = doc["as_built" if k % 2 == 0 else "seat_reset"]
        i = k // 2
        if row[-1] != "ok":
            assert row[-1].startswith("not possible") and m["equilibrium_offset_m"][i] is None
            continue
        assert float(row[2]) == pytest.approx(1e3 * m["equilibrium_offset_m"][i], abs=0.006)
        assert float(row[3]) == pytest.approx(1e-3 * m["tangent_stiffness_n_per_m"][i],
                                              abs=0.006)
        assert float(row[4]) == pytest.approx(100 * m["tangent_error"][i], abs=0.06)
        assert float(row[5]) == pytest.approx(1e3 * m["working_range_margin_m"][i], abs=0.006)
        assert float(row[6]) == pytest.approx(m["sperling_centre"][i], abs=6e-4)
        assert float(row[7]) == pytest.approx(1e3 * m["travel_max_m"][i], abs=0.06)
        assert float(row[8]) == pytest.approx(100 * m["stop_contact_fraction"][i], abs=0.006)
    heavy = names.index("equipment mass +10 %")
    assert doc["as_built"]["bump_stop_clearance_m"][heavy] < 1e-3
    assert abs(doc["seat_reset"]["equilibrium_offset_m"][heavy]) < 1e-9
    assert "Equipment mass +10 % as built puts the mount on its bump stop" in section
    assert "the seat re-set restores the design point" in section


def _items_with(monkeypatch, key, run):
    items = tuple(Item(i.key, i.title, i.spec, i.shows, run) if i.key == key else i
                  for i in ITEMS)
    monkeypatch.setattr(report_run, "ITEMS", items)


def test_a_failing_item_is_recorded_and_the_rest_is_kept(tmp_path, monkeypatch):
    def broken(ctx, out):
        out.text("partial")
        raise RuntimeError("solver exploded\nsecond line")

    _items_with(monkeypatch, "fig04", broken)
    rep = reproduce(tmp_path, quick=True, only="fig02,fig04,table2", progress=False)
    assert rep.status == 1
    status = {o.key: o.status for o in rep.outcomes}
    assert status == {"fig02": "ok", "fig04": "failed", "table2": "ok"}
    md = (tmp_path / "report.md").read_text()
    assert "**FAILED**" in md and "`RuntimeError: solver exploded second line`" in md
    assert "Traceback" in (tmp_path / "logs" / "fig04.txt").read_text()
    assert (tmp_path / "fig02_absorber_amplification.png").is_file()
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["items"]["fig04"]["status"] == "failed"
    assert results["modes"]["linear"] and results["sperling"] is None


def test_a_missing_module_is_reported_as_missing(tmp_path, monkeypatch, run_cli):
    def needs_module(ctx, out):
        import rail_mbs.not_written_yet  # noqa: F401

    _items_with(monkeypatch, "fig02", needs_module)
    status, _, err = run_cli("reproduce", "--quick", "--out", tmp_path, "--only", "fig02")
    assert status == 1
    assert "fig02: missing: module rail_mbs.not_written_yet is not available" in err
    assert "**missing**" in (tmp_path / "report.md").read_text()


def test_unknown_item_is_an_input_error(tmp_path, run_cli):
    status, _, err = run_cli("reproduce", "--out", tmp_path, "--only", "monte-carlo")
    assert status == 2 and "unknown report item 'monte-carlo' (did you mean 'monte_carlo'?)" in err


class _Tables(HTMLParser):
    """Every <table> of a page as {"head": [[cells]], "body": [[cells]]}; ids and links."""

    def __init__(self):
        super().__init__()
        self.tables, self.ids, self.links = [], [], []
        self._section = self._row = self._cell = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.append(attrs["id"])
        if tag == "a" and attrs.get("href", "").startswith("#"):
            self.links.append(attrs["href"][1:])
        if tag == "table":
            self.tables.append({"head": [], "body": []})
        elif tag in ("thead", "tbody"):
            self._section = tag[1:]
        elif tag == "tr":
            self._row = []
            self.tables[-1][self._section or "body"].append(self._row)
        elif tag in ("th", "td"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("th", "td") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag in ("thead", "tbody"):
            self._section = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def parse_tables(text: str) -> _Tables:
    parser = _Tables()
    parser.feed(text)
    return parser


def assert_tables_well_formed(text: str) -> list:
    """Each table: one header row, body rows of its width, no Markdown rule or header rows."""
    parsed = parse_tables(text)
    for n, table in enumerate(parsed.tables):
        assert len(table["head"]) == 1, (n, table["head"])
        head = table["head"][0]
        assert head and table["body"], (n, table)
        for row in table["body"]:
            assert len(row) == len(head), (n, head, row)
            assert not all(re.fullmatch(r":?-{3,}:?", c) for c in row), (n, row)
            assert row != head, (n, row)
    return parsed.tables


def test_markdown_tables_render_to_html():
    html = markdown_to_html("| a | `b` |\n|---|---|\n| 1 < 2 | **x** |")
    assert "<th>a</th>\n<th><code>b</code></th>" in html
    assert "<td>1 &lt; 2</td>\n<td><strong>x</strong></td>" in html
    # two tables one after the other stay two tables (the old renderer merged them)
    two = markdown_to_html("| a | b |\n|---|---|\n| 1 | 2 |\n\n"
                                    "| c | d | e |\n|---|---|---|\n| 3 | 4 | 5 |")
    tables = assert_tables_well_formed(two)
    assert [t["head"][0] for t in tables] == [["a", "b"], ["c", "d", "e"]]
    assert [t["body"] for t in tables] == [[["1", "2"]], [["3", "4", "5"]]]
    # a '|' inside a cell (|A/θ_st|) stays inside it
    piped = assert_tables_well_formed(markdown_to_html(
        markdown_table(["peak |A/θ_st|", "λ"], [["4.32", "|x|"]])))
    assert piped[0]["head"] == [["peak |A/θ_st|", "λ"]]
    assert piped[0]["body"] == [["4.32", "|x|"]]


def test_report_html_tables_contents_and_labels(tmp_path, monkeypatch):
    def labelled(ctx, out):
        out.table(markdown_table(
            ["Exudyn check", "value"],
            [[readable_label(k)[0], readable_value(k, v)]
             for k, v in {"mount_stiffness_n_per_m": 2.638e4, "sperling": {"centre": 2.1},
                          "hslds_static_deflection_m": 0.0123}.items()]))
        out.provenance.update({"duration_s": 40.0, "seeds": [1, 2]})

    _items_with(monkeypatch, "fig04", labelled)
    # Table 2/3 puts two tables (with and without absorber) in one block
    reproduce(tmp_path, quick=True, only="table2,fig04", progress=False)
    text = (tmp_path / "report.html").read_text()
    tables = assert_tables_well_formed(text)
    heads = [t["head"][0] for t in tables]
    assert heads.count(["mode", "f_d (Hz)", "f_n (Hz)", "ζ (%)"]) == 2
    modal = [t for t in tables if t["head"][0][0] == "mode"]
    assert [len(t["body"]) for t in modal] == [6, 8]  # 6-DOF without, 8-DOF with absorber
    check = next(t for t in tables if t["head"][0] == ["Exudyn check", "value"])
    assert check["body"] == [["mount stiffness", "26.38 kN/m"],
                             ["Sperling index W_z", "centre 2.1"],
                             ["hslds static deflection", "12.3 mm"]]
    assert "duration 40 s; seeds 1, 2" in text
    # a contents list whose every link lands on a heading of the page
    parsed = parse_tables(text)
    assert '<nav class="contents">' in text
    assert {"summary", "items", "provenance"} <= set(parsed.links)
    assert set(parsed.links) <= set(parsed.ids) and len(parsed.ids) == len(set(parsed.ids))
    assert len(parsed.links) == text.count("<h2 id=") + text.count("<h3 id=")


def test_readable_labels():
    assert readable_pair("mount_stiffness_n_per_m", 2.638e4) == \
        "mount stiffness 26.38 kN/m"
    assert readable_label("bounce_ratio_0.3_3") == ("bounce ratio 0.3–3 Hz", "", 1.0)
    assert readable_pair("speed_kmh", 350.0) == "speed 350 km/h"
    assert readable_pair("damping_n_s_per_m", 1500.0) == "damping 1.5 kN s/m"
    assert readable_pair("isolator", "hslds") == "isolator hslds"
    assert readable_range("stiffness_per_side", 9400.0, 2.35e5) == "k_e per side 9.4–235 kN/m"
    assert readable_range("half_support_span", 0.5, 4.0) == "l_e 0.5–4 m"


@pytest.mark.slow
def test_report_html_every_table_parses(quick_report):
    out, _ = quick_report
    text = (out / "report.html").read_text()
    tables = assert_tables_well_formed(text)
    md = (out / "report.md").read_text()
    # one HTML table per Markdown table (a header line followed by a rule line)
    rules = re.findall(r"^\|.*\|\n\|(?:\s*:?-{3,}:?\s*\|)+$", md, flags=re.MULTILINE)
    assert len(tables) == len(rules)
    assert "_n_per_m" not in re.sub(r"<code>.*?</code>", "", text)


def _browser():
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.mark.slow
@pytest.mark.skipif(_browser() is None, reason="no headless browser installed")
def test_report_html_renders_in_a_headless_browser(quick_report, tmp_path):
    out, _ = quick_report
    dom = subprocess.run([_browser(), "--headless", "--disable-gpu", "--no-sandbox",
                          "--dump-dom", (out / "report.html").as_uri()],
                         capture_output=True, text=True, timeout=300, check=True).stdout
    # the browser's DOM keeps every table and figure of the page
    page = (out / "report.html").read_text()
    assert dom.count("<table>") == page.count("<table>") > 0
    assert dom.count("<img ") == page.count("<img ") > 0
    assert_tables_well_formed(dom)


@pytest.mark.slow
def test_paper_comparison_covers_every_quotation(quick_report):
    from rail_mbs.report import paper

    out, _ = quick_report
    results = json.loads((out / "results.json").read_text())
    rows = results["paper_comparison"]
    ref = paper.load_reference()
    # every Table 3 cell (6 modes x linear/SIMPACK x f/zeta) and every statement has a row
    assert len(rows) == 4 * len(ref["table3"]["mode"]) + len(ref["statement"])
    assert all(r["status"] in paper.STATUSES for r in rows)
    # the reproduced Sperling reductions are the run's: the sweep's W_z at 400 km/h
    # (evaluate_case per case) minus each other, the route table computed separately
    sp = results["sperling"]
    i = sp["speeds_kmh"].index(400.0)
    where = {"centre": "car body centre", "leading": "above the leading bogie",
             "trailing": "above the trailing bogie"}
    for p, text in where.items():
        row = next(r for r in rows if r["quantity"].endswith(f"400 km/h, {text}"))
        assert row["reproduced"] == pytest.approx(
            sp["without_absorber"][p][i] - sp["with_absorber"][p][i], rel=1e-9)
    k = next(r for r in rows if r["item"] == "fig16")
    assert k["reproduced"] == results["equipment_optimum_stiffness_per_mount_n_per_m"]
    md = (out / "report.md").read_text()
    assert md.index("Fidelity summary") < md.index("## Summary")


@pytest.mark.slow
def test_wheel_rail_item_shows_its_study(quick_report):
    """The wheel-rail item's numbers are its study's, and its figure is written."""
    out, _ = quick_report
    item = json.loads((out / "results.json").read_text())["items"]["wheel_rail"]
    assert item["status"] == "ok"
    assert item["figures"] == ["p2_forces.png", "wheel_rail_forces.png"]
    assert (out / "wheel_rail_forces.png").is_file() and (out / "p2_forces.png").is_file()
    doc = item["numbers"]
    # on the lumped track: the P2 formula for the run's own M_u, M_t, K_t, C_t, V, 2α and P0,
    # and the low-passed track force's dynamic part near it; the rigid rows have no formula
    from rail_mbs.track.structure import load_track_structure, p2_formula

    ref = load_track_structure("p2-reference")
    m_u = 0.5 * Vehicle.load().wheelset.mass
    lumped = [r for r in doc["p2_rows"] if r["track"] == "p2-reference"]
    assert lumped and all(r["p2_formula_n"] is None for r in doc["p2_rows"]
                          if r["track"] == "rigid")
    for r in lumped:
        formula = p2_formula(r["dip_angle_rad"], r["speed_kmh"] / 3.6, m_u, ref,
                             r["static_wheel_load_n"])
        assert r["p2_formula_n"] == pytest.approx(formula, rel=1e-9)
        assert r["track_force_max_n"] - r["static_wheel_load_n"] == pytest.approx(
            formula - r["static_wheel_load_n"], rel=0.15)
    loads = [q / f for q, f in zip(doc["wheel_rail_force_max_n"], doc["dynamic_load_factor_max"])]
    assert loads == pytest.approx([doc["static_wheel_load_n"]] * len(loads), rel=1e-9)
    assert doc["wheel_rail_force_max_n"] == sorted(doc["wheel_rail_force_max_n"])  # deeper, harder
    md = (out / "report.md").read_text()
    assert "### Beyond: wheel-rail forces over a dipped joint" in md
    assert f"{doc['static_wheel_load_n'] / 1e3:.1f} kN" in md
