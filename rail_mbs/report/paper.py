"""The source paper's published numbers beside the reproduction.

The paper's numbers are quotations (``reference/paper.toml``, shipped with the package): Table 3
(six modes without the absorber, its linear model and its SIMPACK model), the Sperling
statements at 400 km/h, the Fig. 8 percentages, the Fig. 16 optimum and the bounce peak. They
are never used to compute a result; :func:`compare` sets them beside numbers computed in the
same run and says, per quantity, whether they agree within a stated tolerance
(:data:`TOLERANCES`), differ for a reason the run demonstrates, or differ for a reason not
found.

Three kinds of function:

* :func:`load_reference`, :func:`vehicle_digest`, :func:`is_paper_vehicle` — the quotations and
  whether a vehicle is the paper's (by content, not by name);
* demonstrations computed from the vehicle, which the comparison uses as candidate reasons:
  :func:`sperling_routes` (the Sperling reduction by every route: RMS, covariance,
  Garg–Dukkipati and GB/T 5599 Annex E frequency lines at several window lengths, a rigidly
  mounted equipment as the baseline), :func:`peak_reduction_routes` (Fig. 8 read as peak-to-peak, at the bare peak, as
  band RMS, as amplitude) and :func:`fit_primary_damping` (the primary damping for which the
  linear model gives the paper's bogie damping ratios — the one place a quotation enters a
  computation, to test a reason, never a reproduced value);
* :func:`compare` — a plain function of the computed numbers and the reference returning the
  rows ``{"item", "quantity", "unit", "paper", "reproduced", "deviation", "status", "note",
  ...}``.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from ..absorber.tuning import retune_absorber
from ..data import data_dir, load_toml
from ..errors import InputError
from ..linear.covariance import sperling_covariance
from ..linear.modal import linear_modes
from ..linear.model import LinearModel
from ..linear.pem import default_frequency_grid, pem_psd
from ..tables import markdown_table
from ..units import kmh
from ..ride.indices import sperling_cubic_from_psd, sperling_from_psd, sperling_gbt5599_from_psd
from ..studies.linear import peak_reduction
from ..vehicle.definition import Vehicle
from ..vehicle.outputs import POINTS

__all__ = ["AGREES", "AGREES_ONE_ROUTE", "EXPLAINED", "EXPLAINED_BY_FIT", "EXPLAINED_ANY",
           "OPEN", "STATUSES", "HEADLINE_KEYS", "headline_rows", "grid_tolerance", "Tolerance", "TOLERANCES",
           "load_reference", "vehicle_digest", "is_paper_vehicle", "sperling_routes",
           "peak_reduction_routes", "fit_primary_damping", "compare", "status_counts",
           "comparison_table_markdown", "table3_markdown", "modes_json", "PAPER_VEHICLE"]

AGREES = "agrees within tolerance"
#: On the bound's side by the reproduced route, while most other routes tried are not.
AGREES_ONE_ROUTE = "agrees by this route only: most routes tried miss the bound"
#: Another route computed in the run (a Sperling route, a reading of a figure, the chain of
#: the paper's two models against ours) reproduces the paper's value.
EXPLAINED = "differs, explained by a route the run shows"
#: A parameter fitted to the paper's own numbers reproduces them: a reason, weaker than a route.
EXPLAINED_BY_FIT = "differs, explained by a fitted parameter"
OPEN = "differs, open"
STATUSES = (AGREES, AGREES_ONE_ROUTE, EXPLAINED, EXPLAINED_BY_FIT, OPEN)
#: The summary's count of both kinds of explained (the key earlier reports had).
EXPLAINED_ANY = "differs, explained"
#: The shipped vehicle file that is the paper's Table 1.
PAPER_VEHICLE = "crh-trailer"
#: Window lengths (s) of the frequency-line Sperling route tried against the paper's numbers.
LINE_WINDOWS_S = (1.0, 2.0, 5.0, 10.0, 20.0)


@dataclass(frozen=True)
class Tolerance:
    """How close counts as agreement: ``kind`` "relative" (fraction of the paper's value) or
    "absolute" (in the quantity's unit); ``why`` says where the size comes from."""

    kind: str
    value: float
    why: str

    def holds(self, paper: float, reproduced: float, relation: str = "equals") -> bool:
        if relation == "exceeds":
            return reproduced > paper
        bound = self.value * abs(paper) if self.kind == "relative" else self.value
        return abs(reproduced - paper) <= bound * (1 + 1e-12)

    def text(self, unit: str) -> str:
        if self.kind == "bound":
            return "bound"
        if self.kind == "relative":
            return f"±{100 * self.value:g} %"
        if unit == "%":
            return f"±{self.value:g} points"
        return f"±{self.value:g}" + (f" {unit}" if unit not in ("-", "") else "")


TOLERANCES = {
    "frequency": Tolerance("relative", 1e-3, "the paper prints 4 decimals (≤ 0.015 % at "
                           "0.68 Hz); two eigen-solvers of one model agree to 1e-9"),
    "damping": Tolerance("absolute", 0.1, "percentage points; the paper prints 0.01 %"),
    "peak_frequency": Tolerance("absolute", 0.01, "two steps of the PEM grid that finds the "
                                "peak (0.005 Hz below 5 Hz): a grid peak lies up to half a "
                                "step from the curve's, and the paper's own grid is not "
                                "stated"),
    "sperling_reduction": Tolerance("absolute", 0.02, "W_z printed to 3 decimals; route "
                                    "details (band edges, grid) move a reduction by < 0.01"),
    "bound": Tolerance("bound", 0.0, "the paper states a bound, not a value: agreement is "
                       "being on its side"),
    "peak_reduction": Tolerance("absolute", 3.0, "percentage points; a PSD peak on a 0.005 Hz "
                                "grid and a re-tuned absorber move it by about 1"),
    "optimum_stiffness": Tolerance("relative", 0.05, "the criterion is flat at its minimum: "
                                   "±5 % in k changes it by < 0.5 %"),
}


# ------------------------------------------------------------------------------ reference
def load_reference(path=None) -> dict:
    """The paper's numbers (``reference/paper.toml`` by default), checked for completeness."""
    path = Path(path) if path is not None else data_dir("reference") / "paper.toml"
    ref = load_toml(path, InputError)
    problems = []
    modes = ref.get("table3", {}).get("mode", [])
    if not modes:
        problems.append("table3: no [[table3.mode]] entries")
    for i, m in enumerate(modes):
        for key in ("mode", "linear_frequency_hz", "linear_damping_percent",
                    "simpack_frequency_hz", "simpack_damping_percent"):
            if key not in m:
                problems.append(f"table3.mode[{i}]: '{key}' missing")
    for i, s in enumerate(ref.get("statement", [])):
        for key in ("key", "item", "where", "quantity", "unit", "relation", "value"):
            if key not in s:
                problems.append(f"statement[{i}]: '{key}' missing")
        if s.get("relation") not in ("equals", "exceeds"):
            problems.append(f"statement[{i}]: relation must be 'equals' or 'exceeds'")
    if problems:
        raise InputError(f"{path}: " + "; ".join(problems))
    return ref


def vehicle_digest(vehicle: Vehicle) -> str:
    """SHA-256 of a vehicle's physical content (every number and choice, not its name, source
    text or path), so a renamed copy of a file has the same digest and an edited one does not."""
    content = vehicle.to_dict()
    content.pop("meta", None)
    text = json.dumps(content, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def is_paper_vehicle(vehicle: Vehicle) -> bool:
    """True when ``vehicle`` has the content of the shipped paper vehicle (its Table 1)."""
    return vehicle_digest(vehicle) == vehicle_digest(Vehicle.load(PAPER_VEHICLE))


# ------------------------------------------------------------------------------ demonstrations
def sperling_routes(vehicle: Vehicle, spectrum, speed_kmh: float = 400.0) -> dict:
    """W_z with and without the absorber at ``speed_kmh`` by every route at hand.

    Returns ``{route: {"with": {point: W}, "without": {point: W}}}``: "RMS" (B(f)-weighted RMS,
    the default), "covariance" (Lyapunov, the paper's route), "Garg–Dukkipati lines, T s"
    (frequency-line route with the B(f) weighting, window T), "GB/T 5599 Annex E lines, T s"
    (the standard's own frequency-line form, window T; the standard takes 5 s), and "RMS, equipment rigidly on the car body" (the
    without-absorber baseline carrying the equipment's mass and inertia rigidly instead of
    leaving it out).
    """
    f_hz = default_frequency_grid()
    with_model = LinearModel.from_vehicle(vehicle)
    without_model = LinearModel.from_vehicle(vehicle.without_absorber())
    w = pem_psd(with_model, spectrum, speed_kmh, f_hz)
    wo = pem_psd(without_model, spectrum, speed_kmh, f_hz)
    routes = {"RMS": {"with": {p: sperling_from_psd(f_hz, w[p]) for p in POINTS},
                      "without": {p: sperling_from_psd(f_hz, wo[p]) for p in POINTS}}}
    cov_w = sperling_covariance(with_model, spectrum, kmh(speed_kmh)).sperling
    cov_wo = sperling_covariance(without_model, spectrum, kmh(speed_kmh)).sperling
    routes["covariance"] = {"with": {p: cov_w[p] for p in POINTS},
                            "without": {p: cov_wo[p] for p in POINTS}}
    for label, lines in (("Garg–Dukkipati lines", sperling_cubic_from_psd),
                         ("GB/T 5599 Annex E lines", sperling_gbt5599_from_psd)):
        for t in LINE_WINDOWS_S:
            routes[f"{label}, {t:g} s"] = {
                "with": {p: lines(f_hz, w[p], window_s=t) for p in POINTS},
                "without": {p: lines(f_hz, wo[p], window_s=t) for p in POINTS}}
    a = vehicle.absorber
    if a is not None:
        cb = vehicle.car_body
        rigid = vehicle.without_absorber().with_overrides({
            "car_body.mass": cb.mass + a.mass,
            "car_body.pitch_inertia": cb.pitch_inertia + a.pitch_inertia})
        r = pem_psd(LinearModel.from_vehicle(rigid), spectrum, speed_kmh, f_hz)
        routes["RMS, equipment rigidly on the car body"] = {
            "with": routes["RMS"]["with"],
            "without": {p: sperling_from_psd(f_hz, r[p]) for p in POINTS}}
    return routes


def peak_reduction_routes(vehicle: Vehicle, spectrum, speed_kmh: float = 350.0,
                          mass_ratio: float = 0.1, inertia_ratio: float = 0.1) -> dict:
    """Fig. 8's reductions (per cent) for a re-tuned absorber, read four ways.

    ``{"bounce": {...}, "pitch": {...}}`` with "peak to peak" (largest PSD value in 0.3–3 Hz
    with over without, the default), "at the bare peak frequency", "band RMS 0.3–3 Hz" and
    "peak amplitude (√PSD)"; bounce for ``mass_ratio``, pitch for ``inertia_ratio``.
    """
    f_hz = default_frequency_grid(f_max=5.0)
    bare = pem_psd(LinearModel.from_vehicle(vehicle.without_absorber()), spectrum, speed_kmh,
                   f_hz)
    out = {}
    for output, kw in (("bounce", {"mass_ratio": mass_ratio}),
                       ("pitch", {"inertia_ratio": inertia_ratio})):
        tuned = pem_psd(LinearModel.from_vehicle(retune_absorber(vehicle, **kw)), spectrum,
                        speed_kmh, f_hz)
        r = peak_reduction(tuned, bare, output)
        i_bare = int(np.argmin(np.abs(f_hz - r["without_absorber_peak_hz"])))
        out[output] = {
            "peak to peak": r["reduction_percent"],
            "at the bare peak frequency": 100 * (1 - tuned[output][i_bare]
                                                 / r["without_absorber_peak"]),
            "band RMS 0.3–3 Hz": 100 * (1 - tuned.band_rms(output, 0.3, 3.0)
                                        / bare.band_rms(output, 0.3, 3.0)),
            "peak amplitude (√PSD)": 100 * (1 - math.sqrt(r["with_absorber_peak"]
                                                          / r["without_absorber_peak"])),
        } | kw
    return out


def modes_json(modes) -> list:
    """Modes as the comparison takes them (name, damped frequency, damping ratio)."""
    return [{"name": m.name, "frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio}
            for m in modes]


def fit_primary_damping(vehicle: Vehicle, reference: dict) -> dict:
    """The primary damping per axle box (N s/m) for which the linear model without absorber
    gives the paper's bogie damping ratios (least squares over the four bogie modes of Table 3),
    and the modes at that damping.

    A test of a reason (the paper's c_p differs from its printed Table 1), not a reproduced
    value: the comparison shows it beside the row, the reproduced value stays the vehicle
    file's.
    """
    target = {m["mode"]: m["linear_damping_percent"] / 100 for m in reference["table3"]["mode"]
              if m["mode"].startswith(("bogie", "leading bogie", "trailing bogie"))}
    bare = vehicle.without_absorber()

    def modes_at(c):
        return linear_modes(bare.with_overrides({"primary.damping_per_axle_box": c}))

    def misfit(log_c):
        got = {m.name: m.damping_ratio for m in modes_at(10 ** log_c)}
        return sum((got.get(k, 0.0) - v) ** 2 for k, v in target.items())

    c0 = vehicle.primary.damping
    res = minimize_scalar(misfit, bounds=(math.log10(c0 / 3), math.log10(3 * c0)),
                          method="bounded", options={"xatol": 1e-6})
    c_fit = float(10 ** res.x)
    return {"damping_per_axle_box_n_s_per_m": c_fit,
            "file_damping_per_axle_box_n_s_per_m": c0,
            "modes": modes_json(modes_at(c_fit))}


# ------------------------------------------------------------------------------ comparison
def _row(item, quantity, unit, paper, reproduced, tolerance: Tolerance, where, *,
         relation="equals", alternatives=None, explains=None, explained=None,
         note="", fitted=(), kind_of_explained=EXPLAINED) -> dict:
    """One comparison row; the status follows from the tolerance, then from the reasons.

    ``alternatives``: ``{label: value}`` computed in the run by other routes, shown in the note.
    One of them within the tolerance of the paper's value explains the difference, if its
    label is in ``explains`` (default: any). ``explained``: ``(bool, text)``, a reason
    demonstrated otherwise (e.g. a chain of comparisons that each hold), of the kind
    ``kind_of_explained``. ``fitted``: the labels of ``alternatives`` that are parameters
    fitted to the paper's numbers (they explain as :data:`EXPLAINED_BY_FIT`).
    """
    reproduced = float(reproduced)
    ok = tolerance.holds(paper, reproduced, relation)
    notes = [note] if note else []
    alternatives = alternatives or {}
    if ok:
        status = AGREES
    else:
        hits = {k: v for k, v in alternatives.items()
                if tolerance.holds(paper, v, relation) and (explains is None or k in explains)}
        if hits:
            status = EXPLAINED if set(hits) - set(fitted) else EXPLAINED_BY_FIT
            notes.insert(0, "reproduced by " + "; ".join(f"{k}: {v:.4g}"
                                                         for k, v in hits.items()))
        elif explained is not None and explained[0]:
            status = kind_of_explained
            notes.insert(0, explained[1])
        else:
            status = OPEN
            if explained is not None:
                notes.insert(0, explained[1])
            if alternatives:
                notes.insert(0, "no route tried explains it: " + _alternatives_text(
                    alternatives, paper))
    deviation = reproduced - paper
    return {"alternatives": dict(alternatives), "item": item, "quantity": quantity, "unit": unit, "paper": paper,
            "reproduced": reproduced, "deviation": deviation,
            "deviation_percent": 100 * deviation / paper if paper else None,
            "status": status, "note": " ".join(n.rstrip(".") + "." for n in notes),
            "relation": relation, "tolerance": tolerance.text(unit),
            "tolerance_kind": tolerance.kind, "tolerance_value": tolerance.value,
            "tolerance_reason": tolerance.why, "where": where}


def _alternatives_text(alternatives: dict, paper: float) -> str:
    """The routes tried, in a few words: all of them when few, else their range and the
    closest to the paper's value (the item's table lists every route)."""
    if len(alternatives) <= 4:
        return "; ".join(f"{k} {v:.4g}" for k, v in alternatives.items())
    closest = min(alternatives, key=lambda k: abs(alternatives[k] - paper))
    return (f"{len(alternatives)} other routes give {min(alternatives.values()):.3g} … "
            f"{max(alternatives.values()):.3g}, the closest {closest} "
            f"{alternatives[closest]:.4g} (the item's route table lists them)")


def _by_name(modes) -> dict:
    return {m["name"]: m for m in modes or []}


def _table3_rows(computed: dict, ref: dict) -> list:
    t3 = ref["table3"]
    where = t3["where"]
    lin = _by_name(computed.get("linear_modes_without_absorber"))
    exu = _by_name(computed.get("exudyn_modes_without_absorber"))
    fit = computed.get("primary_damping_fit")
    fitted = _by_name(fit["modes"]) if fit else {}
    fit_label = (f"linear model with c_p = {fit['damping_per_axle_box_n_s_per_m'] / 1e3:.2f} "
                 f"kN s/m (fitted to the paper's bogie damping ratios; the file's "
                 f"{fit['file_damping_per_axle_box_n_s_per_m'] / 1e3:g})") if fit else ""
    f_tol, z_tol = TOLERANCES["frequency"], TOLERANCES["damping"]
    rows = []
    for m in t3["mode"]:
        name = m["mode"]
        linear_rows = {}
        if name in lin:
            for what, paper, ours, tol, scale, unit in (
                    ("damped frequency", m["linear_frequency_hz"], lin[name]["frequency_hz"],
                     f_tol, 1.0, "Hz"),
                    ("damping ratio", m["linear_damping_percent"], lin[name]["damping_ratio"],
                     z_tol, 100.0, "%")):
                key = "frequency_hz" if unit == "Hz" else "damping_ratio"
                alt = ({fit_label: scale * fitted[name][key]} if name in fitted
                       and not name.startswith("car body") else {})
                linear_rows[unit] = _row("table3", f"{name}, {what} (linear model)", unit, paper,
                                         scale * ours, tol, f"{where}, linear column",
                                         alternatives=alt, fitted=alt)
                rows.append(linear_rows[unit])
        if name in exu and name in lin:
            for what, paper, paper_lin, ours, ours_lin, tol, scale, unit in (
                    ("damped frequency", m["simpack_frequency_hz"], m["linear_frequency_hz"],
                     exu[name]["frequency_hz"], lin[name]["frequency_hz"], f_tol, 1.0, "Hz"),
                    ("damping ratio", m["simpack_damping_percent"], m["linear_damping_percent"],
                     exu[name]["damping_ratio"], lin[name]["damping_ratio"], z_tol, 100.0, "%")):
                ours, ours_lin = scale * ours, scale * ours_lin
                # The chain SIMPACK -> paper's linear -> our linear -> our Exudyn: each link
                # either holds within the tolerance or is explained by its own row.
                lin_status = linear_rows[unit]["status"]
                gap = (f"{100 * (paper / paper_lin - 1):+.2f} %" if unit == "Hz"
                       else f"{paper - paper_lin:+.2f} points")
                our_gap = (f"{100 * (ours / ours_lin - 1):+.1e} %" if unit == "Hz"
                           else f"{ours - ours_lin:+.1e} points")
                text = (f"the paper's SIMPACK model is {gap} from its own linear model "
                        f"(what SIMPACK's model adds to the planar one); our Exudyn model, the "
                        f"same planar model, is {our_gap} from our linear model; the paper's "
                        f"linear column against ours: {lin_status}")
                explained = (tol.holds(ours_lin, ours) and lin_status != OPEN, text)
                # the chain is as strong as its linear link: a fit there makes it a fit
                kind = EXPLAINED_BY_FIT if lin_status == EXPLAINED_BY_FIT else EXPLAINED
                rows.append(_row("table3", f"{name}, {what} (SIMPACK vs Exudyn model)", unit,
                                 paper, ours, tol, f"{where}, SIMPACK column",
                                 explained=explained, kind_of_explained=kind))
    return rows


def _statement_rows(computed: dict, ref: dict) -> list:
    rows = []
    for s in ref.get("statement", []):
        key, item, where, rel = s["key"], s["item"], s["where"], s["relation"]
        q, unit, paper = s["quantity"], s["unit"], float(s["value"])
        if key == "bounce_peak_frequency" and "bounce_peak_frequency_hz" in computed:
            tol = grid_tolerance(TOLERANCES["peak_frequency"],
                                 computed.get("bounce_peak_grid_step_hz"))
            rows.append(_row(item, q, unit, paper, computed["bounce_peak_frequency_hz"],
                             tol, where) | {"grid_step": computed.get("bounce_peak_grid_step_hz")})
        elif key.startswith("sperling_reduction_400_") and "sperling_routes_400" in computed:
            point = key.rsplit("_", 1)[1]
            routes = computed["sperling_routes_400"]
            red = {r: v["without"][point] - v["with"][point] for r, v in routes.items()}
            ours = red.pop("RMS")
            tol = TOLERANCES["sperling_reduction"]
            # A route explains the paper's reductions only if it gives all three points.
            paper_all = {p: float(x["value"]) for x in ref["statement"]
                         for p in POINTS if x["key"] == f"sperling_reduction_400_{p}"}
            consistent = {r for r, v in routes.items() if all(
                tol.holds(paper_all[p], v["without"][p] - v["with"][p]) for p in paper_all)}
            rows.append(_row(item, q, unit, paper, ours, tol, where, alternatives=red,
                             explains=consistent,
                             note="reproduced: RMS route (B(f)-weighted RMS, resolution-free); "
                                  "a route explains the paper only if it gives all three "
                                  "points"))
        elif key == "sperling_trailing_without_absorber_400" and \
                "sperling_routes_400" in computed:
            routes = computed["sperling_routes_400"]
            vals = {r: v["without"]["trailing"] for r, v in routes.items()
                    if "rigidly" not in r}
            ours = vals.pop("RMS")
            below = {r: v for r, v in vals.items() if not v > paper}
            note = ("reproduced: RMS route" + (
                f"; {len(below)} of {len(vals)} other routes fall below the bound "
                f"({min(below.values()):.3f} … {max(below.values()):.3f}; Fig. 7's route "
                f"table lists them)" if below else
                "; every route tried exceeds it"))
            row = _row(item, q, unit, paper, ours, TOLERANCES["bound"], where,
                       relation=rel, alternatives=vals if not ours > paper else None, note=note)
            if row["status"] == AGREES and 2 * len(below) > len(vals):
                row["status"] = AGREES_ONE_ROUTE
            rows.append(row)
        elif key.startswith(("bounce_peak_reduction", "pitch_peak_reduction")) and \
                "peak_reduction_routes" in computed:
            output = "bounce" if key.startswith("bounce") else "pitch"
            routes = dict(computed["peak_reduction_routes"][output])
            ratio_key = "mass_ratio" if output == "bounce" else "inertia_ratio"
            if not math.isclose(routes.pop(ratio_key, math.nan), s[ratio_key]):
                continue
            ours = routes.pop("peak to peak")
            rows.append(_row(item, q, unit, paper, ours, TOLERANCES["peak_reduction"], where,
                             alternatives=routes,
                             note="reproduced: largest PSD value in 0.3–3 Hz, with over "
                                  "without, absorber re-tuned for the ratio"))
        elif key == "equipment_optimum_stiffness_per_mount" and \
                "equipment_optimum_n_per_m" in computed:
            alts = computed.get("equipment_optimum_alternatives", {})
            rows.append(_row(item, q, unit, paper, computed["equipment_optimum_n_per_m"],
                             TOLERANCES["optimum_stiffness"], where, alternatives=alts,
                             note="reproduced: minimum of the car body bounce RMS in 0.3–3 Hz"))
    # each row names its quotation (the headline finds the paper's main claim by it)
    keys = {(x["item"], x["quantity"]): x["key"] for x in ref.get("statement", [])}
    for r in rows:
        r["key"] = keys.get((r["item"], r["quantity"]))
    return rows


def compare(computed: dict, reference: dict, items=None) -> list:
    """Rows of paper | reproduced | deviation | status for every quotation ``computed`` covers.

    Parameters
    ----------
    computed : dict
        Numbers computed in the run (any subset): ``linear_modes_without_absorber`` and
        ``exudyn_modes_without_absorber`` (lists of ``{"name", "frequency_hz",
        "damping_ratio"}``), ``primary_damping_fit`` (:func:`fit_primary_damping`),
        ``bounce_peak_frequency_hz``, ``sperling_routes_400`` (:func:`sperling_routes`),
        ``peak_reduction_routes`` (:func:`peak_reduction_routes`),
        ``equipment_optimum_n_per_m`` and ``equipment_optimum_alternatives`` ({label: N/m}).
    reference : dict
        :func:`load_reference`.
    items : iterable of str, optional
        Report item keys to keep (default all).

    Returns
    -------
    list of dict
        ``item, quantity, unit, paper, reproduced, deviation`` (reproduced − paper, in the
        unit), ``deviation_percent``, ``status`` (one of :data:`STATUSES`), ``note``,
        ``relation``, ``tolerance`` and ``tolerance_reason``, ``where`` (table/figure).
        A quotation whose numbers the run did not compute has no row.
    """
    rows = [r | {"key": None} for r in _table3_rows(computed, reference)]
    rows += _statement_rows(computed, reference)
    if items is not None:
        keep = set(items)
        rows = [r for r in rows if r["item"] in keep]
    return rows


def status_counts(rows) -> dict:
    """``{status: count}`` over :data:`STATUSES`, and :data:`EXPLAINED_ANY` (both kinds of
    explained together)."""
    counts = {s: sum(r["status"] == s for r in rows) for s in STATUSES}
    return counts | {EXPLAINED_ANY: counts[EXPLAINED] + counts[EXPLAINED_BY_FIT]}


def grid_tolerance(tolerance: Tolerance, step) -> Tolerance:
    """``tolerance``, widened to two steps of the grid that computes the number when it is
    finer (a number read off a grid is known to no better than its step)."""
    if step is None or tolerance.kind != "absolute" or tolerance.value >= 2 * float(step):
        return tolerance
    return Tolerance("absolute", 2 * float(step), f"two steps of the {float(step):g} grid that "
                     f"computes it (the stated {tolerance.value:g} is finer than the grid)")


#: The paper's main claim, the fidelity summary's first lines: the Sperling reductions by the
#: absorber at 400 km/h at the three car-body points.
HEADLINE_KEYS = tuple(f"sperling_reduction_400_{p}" for p in POINTS)


def headline_rows(rows) -> list:
    """The rows of the paper's main claim (:data:`HEADLINE_KEYS`), in the points' order."""
    return [r for r in rows if r.get("key") in HEADLINE_KEYS]


def _num(x, unit) -> str:
    if unit == "N/m":
        return f"{x / 1e3:.2f} k"
    return f"{x:.5g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.2e}"


def comparison_table_markdown(rows, with_item: bool = False) -> str:
    """The rows as a Markdown table."""
    header = (["item"] if with_item else []) + ["quantity", "unit", "paper", "reproduced",
                                                "deviation", "tolerance", "status", "note"]
    body = []
    for r in rows:
        paper = ("> " if r["relation"] == "exceeds" else "") + _num(r["paper"], r["unit"])
        dev = _num(r["deviation"], r["unit"])
        if r["deviation_percent"] is not None and r["tolerance_kind"] == "relative":
            dev += f" ({r['deviation_percent']:+.2f} %)"
        body.append(([r["item"]] if with_item else []) + [
            r["quantity"], r["unit"], paper, _num(r["reproduced"], r["unit"]), dev,
            r["tolerance"], r["status"], r["note"] or "–"])
    return markdown_table(header, body)


def table3_markdown(computed: dict, reference: dict) -> str:
    """The paper's Table 3 as printed (six modes without absorber) with our linear and Exudyn
    columns beside its linear and SIMPACK columns."""
    lin = _by_name(computed.get("linear_modes_without_absorber"))
    exu = _by_name(computed.get("exudyn_modes_without_absorber"))

    def cell(modes, name, key, scale, fmt):
        return format(scale * modes[name][key], fmt) if name in modes else "–"

    body = [[m["mode"], f"{m['linear_frequency_hz']:.4f}", cell(lin, m["mode"], "frequency_hz",
                                                               1, ".4f"),
             f"{m['simpack_frequency_hz']:.4f}", cell(exu, m["mode"], "frequency_hz", 1, ".4f"),
             f"{m['linear_damping_percent']:.2f}", cell(lin, m["mode"], "damping_ratio", 100,
                                                        ".2f"),
             f"{m['simpack_damping_percent']:.2f}", cell(exu, m["mode"], "damping_ratio", 100,
                                                         ".2f")]
            for m in reference["table3"]["mode"]]
    return markdown_table(["mode", "f_d paper linear (Hz)", "f_d our linear (Hz)",
                           "f_d paper SIMPACK (Hz)", "f_d our Exudyn (Hz)", "ζ paper linear (%)",
                           "ζ our linear (%)", "ζ paper SIMPACK (%)", "ζ our Exudyn (%)"], body)
