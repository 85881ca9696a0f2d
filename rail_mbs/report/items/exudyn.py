"""The report items of the Exudyn model: Welch against PEM (Fig. 15), the modes of both models
(Table 3), the equipment stiffness (Fig. 16, linear and as an Exudyn sweep) and the amplitude
study.
"""

from __future__ import annotations


from ...linear.modal import linear_modes, modes_to_json
from ...mbs.analysis import compare_modes, compare_with_pem, exudyn_modes
from ...scenario import Scenario
from ...studies.amplitude import amplitude_study
from ...studies.equipment_stiffness import equipment_stiffness_study
from ...tables import markdown_table
from .. import paper
from ..labels import readable_label, readable_value
from ..context import fmt, paper_rows

__all__ = ["fig15", "table3", "fig16", "amplitude", "sweep16"]


# -- Fig. 15
def fig15(ctx, out):

    st = ctx.settings
    scenario = Scenario(speed_kmh=350.0, spectrum="german-high", seed=st.fig15_seed,
                        duration_s=st.fig15_duration_s)
    hslds_vehicle, isolator = ctx.vehicle.hslds_case()
    comparison = compare_with_pem(hslds_vehicle, scenario, isolator=isolator)
    out.figure(comparison.plot(), "fig15_exudyn_vs_pem.png",
               "Car body acceleration PSD: Exudyn nonlinear (Welch) vs linear PEM, 350 km/h")
    rows = []
    for o, bands in comparison.ratios.items():
        rows.append([o] + [f"{r:.3f}" for r in bands.values()])
    bands = list(next(iter(comparison.ratios.values())).keys())
    out.table(markdown_table(["output"] + [f"Welch/PEM band RMS {b}" for b in bands], rows))
    ctx.shared["welch_pem_band_ratio"] = {o: r.get("0.3-3 Hz") for o, r in
                                          comparison.ratios.items()}
    doc = comparison.to_json()
    out.numbers.update(doc)
    out.provenance.update({"seed": st.fig15_seed, "duration_s": st.fig15_duration_s,
                           "isolator": "hslds", "dt_s": scenario.dt_s})
    out.how(f"`rail_mbs.mbs.analysis.compare_with_pem` (the `rail-mbs compare` function): the "
            f"Exudyn model with HSLDS isolators on a synthesised german-high track (seed "
            f"{st.fig15_seed}, {st.fig15_duration_s:g} s at 1 ms, generalized-α), Welch PSD "
            f"after the run-in (Hann, 20 s segments, 50 % overlap) against the PEM PSD of the "
            f"linear model; band RMS ratios.")


# -- Table 3
def table3(ctx, out):

    v = ctx.vehicle
    kind = v.absorber.isolator if v.absorber else "linear"
    # The paper's Table 3: six modes WITHOUT the absorber, its linear and SIMPACK models; ours:
    # the linear model and the Exudyn model (SIMPACK's role) of the same vehicle.
    computed = {"linear_modes_without_absorber": paper.modes_json(
                    linear_modes(v.without_absorber())),
                "exudyn_modes_without_absorber": paper.modes_json(
                    exudyn_modes(v.without_absorber()))}
    if ctx.is_paper:
        computed["primary_damping_fit"] = paper.fit_primary_damping(v, ctx.reference)
        out.table(paper.table3_markdown(computed, ctx.reference),
                  "Table 3 as the paper prints it (vehicle without absorber, six modes): the "
                  "paper's linear and SIMPACK columns beside our linear and Exudyn columns")
        fit = computed["primary_damping_fit"]
        out.text(f"The paper's bogie damping ratios (and bogie frequencies) follow from the "
                 f"linear model with a primary damping of "
                 f"{fit['damping_per_axle_box_n_s_per_m'] / 1e3:.2f} kN s/m per axle box "
                 f"(least squares on the four bogie damping ratios), not the "
                 f"{fit['file_damping_per_axle_box_n_s_per_m'] / 1e3:g} kN s/m its Table 1 "
                 f"prints: " + ", ".join(f"{m['name']} {m['frequency_hz']:.4f} Hz, "
                                        f"{100 * m['damping_ratio']:.2f} %"
                                        for m in fit["modes"]
                                        if not m["name"].startswith("car body")) + ".")
    else:
        out.table(markdown_table(["mode", "f_d linear (Hz)", "f_d Exudyn (Hz)", "ζ linear (%)",
                                  "ζ Exudyn (%)"],
                                 [[a["name"], f"{a['frequency_hz']:.4f}", f"{b['frequency_hz']:.4f}",
                                   f"{100 * a['damping_ratio']:.2f}", f"{100 * b['damping_ratio']:.2f}"]
                                  for a, b in zip(computed["linear_modes_without_absorber"],
                                                  computed["exudyn_modes_without_absorber"])]),
                  "Vehicle without absorber: linear model vs Exudyn model")
    out.numbers["without_absorber"] = computed
    paper_rows(ctx, out, "table3", **computed)
    out.text("Our own addition: the 8-mode vehicle with the absorber, both engines.")
    for isolator in ("linear", "hslds"):
        case, kind_arg = (v, "linear") if isolator == "linear" else v.hslds_case()
        rows = compare_modes(case, kind_arg)
        out.table(markdown_table(
            ["mode", "f_d linear (Hz)", "f_d Exudyn (Hz)", "Δf (%)", "ζ linear (%)",
             "ζ Exudyn (%)", "Δζ (%)"],
            [[r["name"], f"{r['linear_frequency_hz']:.4f}", f"{r['exudyn_frequency_hz']:.4f}",
              f"{r['frequency_difference_percent']:+.3f}", f"{100 * r['linear_damping_ratio']:.3f}",
              f"{100 * r['exudyn_damping_ratio']:.3f}", f"{r['damping_difference_percent']:+.3f}"]
             for r in rows]), f"Linear model vs Exudyn model ({isolator} isolators, linearised "
                                   f"at the static equilibrium)")
        out.numbers[f"comparison_{isolator}"] = rows
    ctx.shared["modes_exudyn"] = modes_to_json(exudyn_modes(v, isolator=kind))["modes"]
    ctx.shared["modes_exudyn_hslds"] = modes_to_json(exudyn_modes(*v.hslds_case()))["modes"]
    if "modes_linear" not in ctx.shared:
        ctx.shared["modes_linear"] = modes_to_json(linear_modes(v))["modes"]
    out.how("`rail_mbs.mbs.analysis.compare_modes` (`rail-mbs modes --engine exudyn`): the "
            "Exudyn model solved for its static equilibrium (gravity on, track input off), "
            "`ComputeODE2Eigenvalues` (complex, damped) there; modes named from the linearised "
            "matrices and paired with the linear model's by name.")


# -- Fig. 16
def fig16(ctx, out):

    st = ctx.settings
    study = equipment_stiffness_study("linear", model=ctx.vehicle,
                                      mounts=ctx.vehicle.absorber.mounts, exudyn_check=True,
                                      check_duration_s=st.fig16_check_duration_s, seed=1,
                                      progress=False)
    doc = study.to_json()
    k = study.optimum_stiffness_n_per_m
    rows = [["optimum (minimum of the criterion)", f"{k / 1e3:.2f}",
             fmt(study.optimum_criterion)],
            ["vehicle file (paper design)" if ctx.is_paper else "vehicle file",
             f"{study.file_stiffness_n_per_m / 1e3:.2f}",
             fmt(study.file_criterion)],
            ["without absorber", "–", fmt(study.no_absorber_criterion)]]
    out.table(markdown_table(["design", "stiffness per mount (kN/m)",
                              f"criterion: {doc.get('criterion_meaning', doc.get('criterion'))}"],
                             rows))
    check = study.exudyn_check or {}
    if check and "error" not in check:
        out.table(markdown_table(["Exudyn check at the optimum", "value"],
                                 [[readable_label(k2)[0], readable_value(k2, v2)]
                                  for k2, v2 in check.items()]))
    ctx.shared["equipment_optimum"] = k
    if ctx.is_paper:
        # the paper does not say what its optimum minimises: the other criterion at hand
        alt = equipment_stiffness_study(model=ctx.vehicle, criterion="sperling_centre",
                                        exudyn_check=False)
        paper_rows(ctx, out, "fig16", equipment_optimum_n_per_m=k,
                    equipment_optimum_alternatives={
                        "minimum of the Sperling index at the centre":
                            alt.optimum_stiffness_n_per_m})
    out.numbers.update(doc)
    out.provenance.update({"check_seed": 1, "check_duration_s": st.fig16_check_duration_s})
    out.figure(study.plot(), "fig16_equipment_stiffness.png",
               "Car body bounce PSD vs equipment suspension stiffness (4 mounts), and the optimum")
    out.how("`rail_mbs.studies.equipment_stiffness_study('linear')` (as the Fig. 16 script): "
            "linear-model sweep of the mount stiffness (4 mounts, 2 per support), optimum by a bounded scalar "
            "search in log k, then HSLDS mounts designed for the optimum and checked in the "
            f"Exudyn model ({st.fig16_check_duration_s:g} s, seed 1).")


# -- beyond the paper
def amplitude(ctx, out):

    st = ctx.settings
    study = amplitude_study(st.amplitude_scales, model=ctx.vehicle,
                            duration_s=st.amplitude_duration_s, seed=1)
    doc = study.to_json()
    ratio = doc["ratio_hslds_over_linear"]["centre"]
    band = next(iter(ratio))
    rows = [[f"{s:g}", f"{r:.4f}", f"{1e3 * a:.2f}", fmt(u, 3), fmt(100 * c, 3),
             fmt(f / 1e3, 4)]
            for s, r, a, u, c, f in zip(doc["scales"], ratio[band], doc["isolator_amplitude_m"],
                                        doc["working_range_used"], doc["stop_contact_fraction"],
                                        doc["stop_force_max_n"])]
    out.table(markdown_table(["irregularity scale", f"centre RMS HSLDS/linear ({band})",
                              "isolator amplitude (mm)", "share of working range",
                              "time on a stop (%)", "largest stop force per support (kN)"], rows))
    out.numbers.update(doc)
    out.provenance.update({"seed": 1, "duration_s": st.amplitude_duration_s})
    out.figure(study.plot(), "amplitude_study.png",
               "HSLDS vs linear isolators at several irregularity amplitudes")
    out.how("`rail_mbs.studies.amplitude_study`: the same track (seed 1) scaled ×"
            f"{', '.join(f'{s:g}' for s in st.amplitude_scales)}, HSLDS and linear isolators of "
            "the same tangent stiffness; where the ratio leaves 1 the nonlinearity acts. "
            "The mounts' force law holds over the whole travel: the rebound stop at the "
            "installed state (the preload bolt) and the bump stop beyond the working range are "
            "stiff, smooth contact springs, so the rows with stop contact are the hardware on "
            "its stops, not an extrapolation.")


def sweep16(ctx, out):

    st = ctx.settings
    # the grid is drawn around the paper's 23.5 kN/m per mount; another vehicle: around its own
    a = ctx.vehicle.absorber
    scale = 1.0 if ctx.is_paper else a.stiffness_per_side / (a.mounts // 2) / 23.5e3
    grid = tuple(float(f"{k * scale:.4g}") for k in st.sweep16_per_mount)
    study = equipment_stiffness_study("exudyn-pem", ctx.model, stiffness_per_mount=grid,
                                      mounts=a.mounts,
                                      duration_s=st.sweep16_duration_s, seed=1,
                                      **ctx.sweep_options())
    out.figure(study.plot(), "fig16_sweep_exudyn.png",
               "Equipment stiffness on the nonlinear model (sweep of Exudyn runs)")
    out.table(study.table_markdown())
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"seed": 1, "duration_s": st.sweep16_duration_s,
                           "cases": len(r.cases), "executor": r.executor})
    out.how(f"`rail_mbs.studies.equipment_stiffness_study('exudyn-pem')`: {len(r.cases)} Exudyn "
            f"runs ({st.sweep16_duration_s:g} s, seed 1, linear isolators) through the sweep "
            f"machinery on {r.executor or 'cached results'}; optimum by a parabola in log k "
            f"through the grid minimum. One seed: the Welch estimate scatters by a few per cent "
            f"(see the Monte Carlo item), so the optimum is indicative.")
