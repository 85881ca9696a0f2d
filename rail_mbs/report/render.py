"""The report of a run: its numbers (results.json) and its pages (report.md, report.html), from
the items' outcomes.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..io import write_json, write_text
from ..tables import markdown_table
from ..vehicle.outputs import POINTS
from . import paper
from .labels import readable_pair
from .page import render_html
from .settings import Settings
from .context import ItemOutcome

__all__ = ["Report", "clean", "status_cell", "report_blocks", "render_markdown",
           "render_report_html", "headline_blocks", "key_number_rows", "provenance_blocks"]


@dataclass
class Report:
    out_dir: Path
    settings: Settings
    outcomes: list
    provenance: dict
    wall_time_s: float = 0.0
    interrupted: bool = False
    _shared: dict = field(default_factory=dict, repr=False)  # the items' key numbers

    @property
    def status(self) -> int:
        """0 when every item ran, 1 otherwise."""
        # a skipped item (it does not apply to the vehicle, the reason given) is no failure
        return 0 if all(o.status in ("ok", "skipped") for o in self.outcomes) else 1

    def results(self) -> dict:
        shared = self._shared
        vehicle = shared.get("vehicle", {})
        modes = {"linear": shared.get("modes_linear"), "exudyn": shared.get("modes_exudyn"),
                 "exudyn_hslds": shared.get("modes_exudyn_hslds"),
                 "vehicle": f"{vehicle.get('name', paper.PAPER_VEHICLE)} (with absorber; Exudyn "
                            f"isolators as in the vehicle file, and HSLDS)"}
        comparison = self.paper_comparison()
        return {
            "modes": modes,
            "sperling": shared.get("sperling"),
            "welch_pem_band_ratio": shared.get("welch_pem_band_ratio"),
            "welch_pem_band_ratio_monte_carlo": shared.get("welch_pem_band_ratio_monte_carlo"),
            "equipment_optimum_stiffness_per_mount_n_per_m": shared.get("equipment_optimum"),
            "vehicle": vehicle,
            # the paper's published numbers beside ours (paper's vehicle only, else [])
            "paper_comparison": comparison,
            "paper_comparison_summary": paper.status_counts(comparison),
            # the paper's main claim (its Sperling reductions at 400 km/h), the summary's top
            "paper_headline": paper.headline_rows(comparison),
            "items": {o.key: {"title": o.title, "spec_item": o.spec, "status": o.status,
                              "error": o.error, "wall_time_s": o.wall_time_s,
                              "figures": o.figures, "numbers": o.numbers,
                              "provenance": o.provenance} for o in self.outcomes},
            "provenance": self.provenance | {"wall_time_s": self.wall_time_s,
                                             "settings": dataclasses.asdict(self.settings)},
        }

    def paper_comparison(self) -> list:
        """Every quotation of the paper this run computed a number for, beside that number
        (:func:`rail_mbs.report.paper.compare`); empty unless the vehicle is the paper's."""
        reference = self._shared.get("paper_reference")
        if reference is None:
            return []
        return paper.compare(self._shared.get("paper_inputs", {}), reference)

    def markdown(self) -> str:
        return render_markdown(self)

    def html(self) -> str:
        return render_report_html(self)

    def write(self) -> None:

        write_json(self.out_dir / "results.json", clean(self.results()))
        write_text(self.out_dir / "report.md", self.markdown())
        write_text(self.out_dir / "report.html", self.html())


def clean(obj):
    """NaN/inf -> None so results.json is strict JSON; numpy -> Python."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean(v) for v in obj]
    if np is not None and isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if np is not None and isinstance(obj, np.generic):
        return clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)  # a Path, ...


def status_cell(o: ItemOutcome) -> str:
    return {"ok": "ok", "failed": "**FAILED**", "missing": "**missing**",
            "interrupted": "interrupted", "not run": "not run",
            "skipped": "skipped"}.get(o.status, o.status)


def report_blocks(report: Report) -> list:
    """The report as blocks (shared by the Markdown and the HTML rendering)."""
    st = report.settings
    vehicle = report._shared.get("vehicle", {})
    is_paper = vehicle.get("is_paper_vehicle", True)
    name = vehicle.get("name", paper.PAPER_VEHICLE)
    b = [("h1", "rail_mbs — reproduction report" if is_paper else
                f"rail_mbs — the study for vehicle {name}"),
         ("text", f"Source study: *Low frequency vibration control of railway vehicles based on "
                  f"a high static low dynamic stiffness dynamic vibration absorber* — linear "
                  f"8-DOF model (PEM, Sperling) and a nonlinear Exudyn multibody model in "
                  f"SIMPACK's role. Vehicle: **{name}** (`{vehicle.get('path', '')}`)"
                  + ("" if is_paper else ", not the paper's (its content differs from the "
                                         "paper's Table 1), so the paper's numbers are not "
                                         "shown beside it")
                  + (f". Equipment units: {', '.join(vehicle['units'])}; the items made for "
                     f"one unit (the absorber's) use **{vehicle['single_unit_items_use']}**, "
                     "the largest" if vehicle.get("single_unit_items_use") else "")
                  + f". Run: **{st.name}** "
                  f"({'short records, fewer cases' if st.name == 'quick' else 'full records'}), "
                  f"{report.wall_time_s:.1f} s wall time"
                  f"{', **interrupted**' if report.interrupted else ''}.")]
    comparison = report.paper_comparison()
    if comparison:
        counts = paper.status_counts(comparison)
        counts.pop(paper.EXPLAINED_ANY)
        b += [("h2", "Fidelity summary: the paper beside the reproduction")]
        b += headline_blocks(paper.headline_rows(comparison))
        b += [("text", "Every number the paper states that this run computed, with the status "
                       "its tolerance gives: " + ", ".join(f"**{n}** {s}"
                                                           for s, n in counts.items() if n)
                       + ". *Explained by a route the run shows*: another route computed here "
                         "(a Sperling route, a reading of the figure, the paper's two models "
                         "against ours) reproduces the paper's value; *explained by a fitted "
                         "parameter*: a parameter fitted to the paper's own numbers does, a "
                         "weaker reason; *open*: no reason tried reproduces it; a bound met by "
                         "our route while most routes tried miss it says so. No tolerance is "
                         "finer than the grid that computes the number. Details and the routes "
                         "tried: each item below; the same rows in `results.json` under "
                         "`paper_comparison`."),
              ("table", paper.comparison_table_markdown(comparison, with_item=True))]
    b += [("h2", "Summary"),
         ("table", markdown_table(["item", "paper item", "status", "wall time (s)", "figures"],
                                  [[o.title, o.spec or "beyond the paper", status_cell(o),
                                    f"{o.wall_time_s:.1f}", ", ".join(o.figures) or "–"]
                                   for o in report.outcomes]))]
    key_rows = key_number_rows(report.results())
    if key_rows:
        b += [("h2", "Key numbers"), ("table", markdown_table(["quantity", "value"], key_rows))]
    b.append(("h2", "Items"))
    for o in report.outcomes:
        b.append(("h3", o.title))
        b.append(("text", f"*{'docs/theory.md §8 item ' + o.spec if o.spec else 'Beyond the paper'}:* "
                          f"{o.shows}."))
        line = f"**Status:** {status_cell(o)} · {o.wall_time_s:.1f} s"
        if o.error:
            line += f" · `{o.error}`"
        b.append(("text", line))
        b += o.blocks
        if o.provenance:
            b.append(("text", "**Provenance:** " + "; ".join(
                readable_pair(k, clean(v)) for k, v in o.provenance.items())))
    return b + provenance_blocks(report)


def headline_blocks(rows) -> list:
    """The paper's main claim first: its Sperling reductions at 400 km/h beside ours."""
    if not rows:
        return []
    body = [[r["quantity"].rsplit(", ", 1)[-1], f"{r['paper']:.3f}", f"{r['reproduced']:.3f}",
             f"{r['deviation']:+.3f}", r["tolerance"], r["status"]] for r in rows]
    return [("text", "**The paper's main claim.** The absorber lowers the Sperling index at "
                     "400 km/h by " + "/".join(f"{r['paper']:.3f}" for r in rows) + " (paper) "
                     "at the centre and above the leading and trailing bogie; this run: "
                     + "/".join(f"{r['reproduced']:.3f}" for r in rows) + "."),
            ("table", markdown_table(["point", "paper", "reproduced", "deviation", "tolerance",
                                      "status"], body))]


def key_number_rows(results: dict) -> list:
    """The report's key numbers as table rows (quantity, value) from results.json."""
    key_rows = []
    eq = results["equipment_optimum_stiffness_per_mount_n_per_m"]
    if eq:
        key_rows.append(["equipment optimum stiffness per mount (Fig. 16)", f"{eq / 1e3:.2f} kN/m"])
    ratio = results["welch_pem_band_ratio"]
    if ratio:
        key_rows.append(["Welch/PEM band RMS ratio 0.3–3 Hz (Fig. 15)",
                         ", ".join(f"{o} {v:.3f}" if v is not None else f"{o} –"
                                   for o, v in ratio.items())])
    sp = results["sperling"]
    if sp:
        for p in POINTS:
            key_rows.append([f"worst W_z {p}, 200–400 km/h, without → with absorber",
                             f"{max(sp['without_absorber'][p]):.3f} → "
                             f"{max(sp['with_absorber'][p]):.3f}"])
    return key_rows


def provenance_blocks(report: Report) -> list:
    """The run's provenance section (command, host, versions, settings, seeds)."""
    st, prov = report.settings, report.provenance
    git = prov.get("git", {})
    commit = (git.get("commit") or "none (not a git checkout)") + (
        " (with uncommitted changes)" if git.get("modified_files") else "")
    return [("h2", "Provenance"),
            ("table", markdown_table(["what", "value"], [
                ["command", f"`{prov.get('command', '')}`"],
                ["started", prov.get("started", "")],
                ["host", prov.get("host", "")],
                ["platform", prov.get("platform", "")],
                ["git commit", commit],
                *[[name, v or "not installed"] for name, v in prov.get("versions", {}).items()],
                ["settings", f"`{json.dumps(dataclasses.asdict(st))}`"],
                ["wall time", f"{report.wall_time_s:.1f} s"]])),
            ("text", "Seeds: every synthesised track is seeded (numpy `default_rng(seed)`); the "
                     "seeds are listed per item. Same seeds, same code → bit-identical runs. "
                     "Machine-readable numbers: `results.json`.")]


def render_markdown(report: Report) -> str:
    out = []
    for block in report_blocks(report):
        kind = block[0]
        if kind == "h1":
            out.append(f"# {block[1]}")
        elif kind == "h2":
            out.append(f"## {block[1]}")
        elif kind == "h3":
            out.append(f"### {block[1]}")
        elif kind == "figure":
            out.append(f"![{block[2]}]({block[1]})" + (f"\n\n*{block[2]}*" if block[2] else ""))
        else:
            out.append(block[1])
    return "\n\n".join(out) + "\n"


def render_report_html(report: Report) -> str:
    """report.md as one self-contained page (markdown-it-py; contents, embedded figures)."""
    return render_html(render_markdown(report), report.out_dir)
