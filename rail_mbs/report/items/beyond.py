"""The report items beyond the paper: the absorber optimisation, the flexible car body (bending
frequency, equipment frequency), the Monte Carlo over track seeds, the wheel-rail forces and the
HSLDS mount tolerances.
"""

from __future__ import annotations

from pathlib import Path

from ...isolator.design import write_frozen_mount
from ...scenario import WHEELSET_TIME_STEP_S
from ...studies.absorber_optimum import optimise_absorber
from ...studies.bending_frequency import BENDING_FREQUENCIES_HZ, bending_frequency_study
from ...studies.equipment_frequency import EQUIPMENT_FREQUENCIES_HZ, equipment_frequency_study
from ...studies.hslds_tolerance import hslds_tolerance_study
from ...studies.monte_carlo import monte_carlo_study
from ...studies.p2_force import p2_study
from ...studies.wheel_rail import wheel_rail_study
from ..context import ItemSkipped
from ..labels import readable_range

__all__ = ["optimisation", "PAPER_VEHICLE_FLEXIBLE", "flexible_models", "bending", "equipment_frequency", "monte_carlo",
           "PAPER_VEHICLE_FROZEN_MOUNT", "tolerance_model", "wheel_rail", "hslds_tolerance",
           "tolerance_findings", "p2_forces"]


def optimisation(ctx, out):

    st = ctx.settings
    opt = optimise_absorber(ctx.model, speeds_kmh=st.speeds(st.optimise_speeds_kmh),
                            max_evaluations=st.optimise_evaluations,
                            file_label="vehicle file (paper)" if ctx.is_paper else "vehicle file")
    design = "the paper's design" if ctx.is_paper else "the vehicle file's design"
    out.figure(opt.plot(), "absorber_optimisation.png",
               f"Sperling index vs speed: optimised absorber beside {design}")
    out.table(opt.table_markdown())
    out.numbers.update(opt.to_json())
    out.how(f"`rail_mbs.studies.optimise_absorber`: bounded Nelder–Mead (scipy.optimize) in "
            f"log k_e, log c_e, log l_e minimising the largest Sperling index (RMS route, PEM) "
            f"over the three car-body points and {len(opt.speeds_kmh)} speeds in "
            f"{opt.speeds_kmh[0]:g}–{opt.speeds_kmh[-1]:g} km/h; {opt.nfev} evaluations "
            f"from the vehicle file's design and from the fixed-point re-tune ({opt.message}). "
            f"Bounds: " + ", ".join(readable_range(n, a, b) for n, (a, b) in opt.bounds.items())
            + ".")
    if not opt.success:
        # a search stopped by its budget found no optimum: the item says so by failing
        raise RuntimeError(f"the absorber optimisation did not converge in "
                           f"{st.optimise_evaluations} evaluations per start ({opt.message})")


#: The paper's vehicle with a flexible car body (shipped): the flexible-body items of its report.
PAPER_VEHICLE_FLEXIBLE = "crh-trailer-flexible"


def flexible_models(ctx) -> tuple[str | None, str]:
    """(rigid, flexible) vehicles of the flexible-body items. A flexible report vehicle: its
    own body, rigid = None (the same body with ``car_body.bending_modes = 0``); the paper's
    (rigid) vehicle: itself beside its shipped flexible-body copy; another rigid vehicle has
    no body to bend: the item is skipped with the reason."""

    if ctx.vehicle.car_body.is_flexible:
        return None, ctx.model
    if ctx.is_paper:
        return ctx.model, PAPER_VEHICLE_FLEXIBLE
    raise ItemSkipped(f"the car body of {ctx.vehicle.name} is rigid (car_body.bending_modes = "
                      f"0 or no bending_stiffness): a flexible-body item needs the vehicle's "
                      f"own beam (car_body.length, bending_stiffness, bending_modes)")


def bending(ctx, out):

    _, flexible = flexible_models(ctx)
    freqs = (BENDING_FREQUENCIES_HZ if ctx.settings.name != "quick"
             else BENDING_FREQUENCIES_HZ[::4])
    study = bending_frequency_study(flexible, frequencies_hz=freqs, **ctx.sweep_options())
    out.figure(study.plot(), "flexible_bending_frequency.png",
               "Sperling index at the three car-body points vs the first bending frequency")
    out.table(study.table_markdown(every=1 if len(freqs) < 10 else 2))
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"model": flexible, "cases": len(r.cases), "executor": r.executor})
    out.how(f"`rail_mbs.studies.bending_frequency_study`: {len(r.cases)} linear cases "
            f"(PEM, 350 km/h, german-high, RMS-route Sperling) through the sweep machinery; "
            f"the car body of `{flexible}` (uniform free-free beam, 3 bending modes, ζ = 2 %) "
            f"with EI scaled so that its free-free first bending frequency runs "
            f"{freqs[0]:g}–{freqs[-1]:g} Hz, with and without the equipment absorber; the "
            f"rigid body (bending_modes = 0) is the limit EI → ∞.")


def equipment_frequency(ctx, out):

    rigid, flexible = flexible_models(ctx)
    freqs = (EQUIPMENT_FREQUENCIES_HZ if ctx.settings.name != "quick"
             else EQUIPMENT_FREQUENCIES_HZ[::3])
    study = equipment_frequency_study(rigid, flexible, frequencies_hz=freqs,
                                      **ctx.sweep_options())
    out.figure(study.plot(), "flexible_equipment_frequency.png",
               "Sperling index vs equipment suspension frequency, rigid and flexible car body")
    out.table(study.table_markdown())
    out.numbers.update(study.to_json())
    rigid_name = rigid or f"{flexible} with car_body.bending_modes = 0"
    out.provenance.update({"models": [rigid_name, flexible], "frequencies": len(freqs)})
    out.how(f"`rail_mbs.studies.equipment_frequency_study`: {2 * len(freqs)} linear cases "
            f"(PEM, 350 km/h), the equipment's bounce frequency √(2k_e/m_e)/2π from "
            f"{freqs[0]:g} to {freqs[-1]:g} Hz at the vehicle file's damping ratio "
            f"{study.zeta_own:.3f}, on `{rigid_name}` and `{flexible}`; best = smallest "
            f"worst-point W_z. The vehicle file's "
            f"{study.design['rigid']['frequency_hz']:.2f} Hz is "
            + ("the paper's soft (HSLDS) design" if ctx.is_paper else "its own design")
            + " for the rigid modes; on the flexible body a suspension near the bending "
              "frequency acts as the classic bending absorber.")


def monte_carlo(ctx, out):

    st = ctx.settings
    study = monte_carlo_study(seeds=st.monte_carlo_seeds, model=ctx.model,
                              duration_s=st.monte_carlo_duration_s,
                              **ctx.sweep_options())
    out.figure(study.plot(), "monte_carlo_exudyn.png",
               "Welch PSD over track seeds (mean, ±σ, min–max) against PEM")
    out.table(study.table_markdown())
    doc = study.to_json()
    out.numbers.update(doc)
    ctx.shared["welch_pem_band_ratio_monte_carlo"] = {
        o: s["mean"] for o, s in doc["band_ratio_summary"].items()}
    r = study.result
    out.provenance.update({"seeds": list(st.monte_carlo_seeds),
                           "duration_s": st.monte_carlo_duration_s, "executor": r.executor})
    out.how(f"`rail_mbs.studies.monte_carlo_study`: {len(r.cases)} Exudyn runs (HSLDS, 350 km/h,"
            f" seeds {st.monte_carlo_seeds[0]}–{st.monte_carlo_seeds[-1]}, "
            f"{st.monte_carlo_duration_s:g} s) through the sweep machinery (engine "
            f"`exudyn-pem`: `compare_with_pem` per case), on {r.executor or 'cached results'}.")

#: The paper's vehicle with its automatic HSLDS mount design frozen as hardware (shipped).
PAPER_VEHICLE_FROZEN_MOUNT = "crh-trailer-hslds"


def tolerance_model(ctx) -> str:
    """The vehicle of the tolerance study: the report's own if it gives its mount as hardware;
    for the paper's vehicle the shipped copy with its design frozen; otherwise the report's
    vehicle with its design frozen into a file under ``sweeps/``."""
    if ctx.vehicle.hslds_mount is not None:
        return ctx.model
    if ctx.is_paper:
        return PAPER_VEHICLE_FROZEN_MOUNT
    return str(write_frozen_mount(ctx.vehicle, ctx.out_dir / "sweeps" /
                                  f"{Path(ctx.vehicle.path).stem}-frozen-mount.toml"))


def wheel_rail(ctx, out):

    st = ctx.settings
    study = wheel_rail_study(ctx.model, duration_s=st.wheel_rail_duration_s,
                             **ctx.sweep_options())
    p2_forces(ctx, out)
    out.table(study.table_markdown(), "The limit of a rigid track (K_t → ∞): one wheel's force "
              f"on the rail over a dipped joint (two straight ramps of {study.half_length_m:g} m)"
              f" on level track at {study.speed_kmh:g} km/h, the wheelsets as bodies on their "
              "Hertzian contacts on a rail fixed to ground")
    out.figure(study.plot(), "wheel_rail_forces.png",
               "Wheel-rail forces and time off the rail against the dipped-joint depth")
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"speed_kmh": study.speed_kmh, "duration_s": st.wheel_rail_duration_s,
                           "cases": len(r.cases), "executor": r.executor})
    first = study.first_loss_depth_m
    i = study.depths_m.index(0.5e-3) if 0.5e-3 in study.depths_m else 0
    findings = (f"The static wheel load is {study.static_wheel_load_n / 1e3:.1f} kN. "
                f"A {1e3 * study.depths_m[i]:g} mm joint raises the largest wheel force to "
                f"{study.load_factor_max[i]:.2f} times that"
                + (f"; from {1e3 * first:g} mm on a wheel lifts off the rail"
                   if first is not None else "; no depth here lifts a wheel off the rail")
                + ". ")
    out.how(f"`rail_mbs.studies.wheel_rail_study`: {len(r.cases)} Exudyn runs "
            f"({st.wheel_rail_duration_s:g} s, level track, one dipped joint each) with "
            "`wheelsets = true`: each wheelset a body of its unsprung mass on its two wheels' "
            "Hertz contacts F = C_H δ^{3/2} (Zhai's coefficient; docs/theory.md §9), at the "
            f"{1e3 * r.cases[0].params.get('dt', WHEELSET_TIME_STEP_S):g} ms step their "
            f"~180 Hz mode needs, through the sweep machinery on "
            f"{r.executor or 'cached results'}. " + findings +
            "In this table the rail is rigid (no pad, sleeper or ballast): past lift-off the "
            "wheelset lands and rings on its contacts with little damping, so the larger depths "
            "give a rigid-track upper bound of the forces, not a prediction of track loading; "
            "the first table puts the track under the wheels.")


def p2_forces(ctx, out):
    """The wheel-rail item on a real track: P2 forces on the lumped p2-reference and
    ballasted tracks beside the P2 formula, the rigid track as the limit."""
    study = p2_study(ctx.model, speeds_kmh=ctx.settings.p2_speeds_kmh, **ctx.sweep_options())
    out.table(study.table_markdown(), "P2 forces of one wheel over a dipped joint of total "
              "angle 2α on a lumped track (a track mass on a spring and damper under each "
              "wheel), low-passed at 150 Hz, beside the P2 formula for the same M_u, M_t, K_t, "
              "C_t, V and 2α; the rigid track kept as the limit")
    out.figure(study.plot(), "p2_forces.png",
               "Low-passed track and contact forces against speed beside the P2 formula")
    out.numbers.update(study.to_json())
    ref = [r for r in study.rows_of("p2-reference") if r["p2_formula_n"]]
    worst = max((abs(r["track_force_max_n"] - r["p2_formula_n"])
                 / (r["p2_formula_n"] - r["static_wheel_load_n"]) for r in ref), default=None)
    out.how("`rail_mbs.studies.p2_study`: per speed one sweep of Exudyn runs (wheelsets, "
            "0.25 ms, level track, linear isolators) over the track structures "
            f"({', '.join(dict.fromkeys(r['track'] for r in study.rows))}) and the dip angles; "
            "each joint's ramps last at least 5 periods of the slowest track's P2 mode, as the "
            "formula assumes (docs/theory.md §11). Track force: the force into the track "
            "beyond the track mass's weight; both forces low-passed by a zero-phase "
            "Butterworth filter (order 4, 150 Hz) and taken at the full step rate. "
            + (f"On p2-reference the track force's dynamic part is within "
               f"{100 * worst:.0f} % of the formula's. " if worst is not None else "")
            + "The contact force's low-frequency part is the track force times "
            "M_u/(M_u+M_t): the track mass's own inertia takes the rest.")


def hslds_tolerance(ctx, out):

    st = ctx.settings
    model = tolerance_model(ctx)
    study = hslds_tolerance_study(model, duration_s=st.hslds_tolerance_duration_s, seed=1,
                                  **ctx.sweep_options())
    out.table(study.table_markdown(), "The mount per tolerance, as built and with the seat "
              "re-set (offset: stack compression at equilibrium minus the design point with "
              "every disc flat; margin: achieved ±20 % working amplitude minus the requested "
              f"{1e3 * study.requested_working_range_m:g} mm; W_z, peak travel and time on a "
              "stop from the Exudyn run)")
    out.figure(study.plot(), "hslds_tolerance.png",
               "HSLDS mount tolerances: equilibrium offset, tangent, W_z and peak travel, as "
               "built and with the seat re-set")
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"model": model, "seed": 1, "duration_s": st.hslds_tolerance_duration_s,
                           "cases": len(r.cases), "executor": r.executor})
    out.how(f"`rail_mbs.studies.hslds_tolerance_study` (the definition of `scripts/sweeps/"
            f"hslds_tolerance.toml`): {len(r.cases)} Exudyn runs (HSLDS isolators, 350 km/h, "
            f"german-high, seed 1, {st.hslds_tolerance_duration_s:g} s) through the sweep "
            f"machinery on {r.executor or 'cached results'}, on `{model}` (the mount as "
            f"hardware), one tolerance at a time: disc force ±5 % (Young's modulus), "
            f"equipment mass ±10 %, rubber stiffness ±15 %; each with the hardware as built and "
            f"with the seat re-set on installation so that the discs sit flat under the actual "
            f"load (docs/theory.md §9). " + tolerance_findings(study))


def tolerance_findings(study) -> str:
    """The study's findings in words, each number taken from the study."""
    names, built, reset = study.tolerances, study.as_built, study.seat_reset
    target = study.target_stiffness_n_per_m
    ok = [i for i, s in enumerate(study.status["as_built"]) if s == "ok"]
    if not ok:
        return "No case ran."
    worst = max(ok, key=lambda i: abs(built["equilibrium_offset_m"][i]))
    text = [f"As built, the largest equilibrium offset is "
            f"{1e3 * built['equilibrium_offset_m'][worst]:+.1f} mm ({names[worst]}) and W_z at "
            f"the centre spans {min(built['sperling_centre'][i] for i in ok):.3f}–"
            f"{max(built['sperling_centre'][i] for i in ok):.3f} (nominal "
            f"{built['sperling_centre'][0]:.3f})."]
    # a mount whose equilibrium lies on a stop: its tangent there is the stop's, far above
    # the design's (the stops are 1000x stiffer)
    on_stop = [i for i in ok if built["tangent_stiffness_n_per_m"][i] > 10.0 * target]
    short = [i for i in ok if i not in on_stop and built["working_range_margin_m"][i] < 0.0]
    if short:
        text.append("Between the stops but short of the requested working range as built: "
                    + ", ".join(f"{names[i]} (offset "
                                f"{1e3 * built['equilibrium_offset_m'][i]:+.1f} mm, tangent "
                                f"{100 * built['tangent_error'][i]:+.1f} %, margin "
                                f"{1e3 * built['working_range_margin_m'][i]:+.1f} mm)"
                                for i in short) + ".")
    for i in on_stop:
        clear = {"bump": built["bump_stop_clearance_m"][i],
                 "rebound": built["rebound_stop_clearance_m"][i]}
        stop = min(clear, key=clear.get)
        text.append(f"{names[i][0].upper() + names[i][1:]} as built puts the mount on its "
                    f"{stop} stop (clearance {1e3 * clear[stop]:.2f} mm, tangent "
                    f"{built['tangent_stiffness_n_per_m'][i] / 1e3:.0f} kN/m = "
                    f"{built['tangent_stiffness_n_per_m'][i] / target:.0f}× the design's, "
                    f"peak travel {1e3 * built['travel_max_m'][i]:.1f} mm, W_z "
                    f"{built['sperling_centre'][i]:.3f})" + (
                        f"; the seat re-set restores the design point (offset "
                        f"{abs(1e3 * reset['equilibrium_offset_m'][i]):.2f} mm, tangent "
                        f"{reset['tangent_stiffness_n_per_m'][i] / 1e3:.2f} kN/m, W_z "
                        f"{reset['sperling_centre'][i]:.3f})."
                        if study.status["seat_reset"][i] == "ok" else
                        "; no seat setting puts its discs flat: the stack alone carries "
                        "more than the load there." if i in study.not_possible("seat_reset")
                        else "."))
    done = [i for i, s in enumerate(study.status["seat_reset"]) if s == "ok"]
    failed = [names[i] for i in study.not_possible("seat_reset")]
    if done:
        err = max(done, key=lambda i: abs(reset["tangent_error"][i]))
        text.append(f"With the seat re-set every offset is within "
                    f"{1e3 * max(abs(reset['equilibrium_offset_m'][i]) for i in done):.2f} mm "
                    f"and W_z within {min(reset['sperling_centre'][i] for i in done):.3f}–"
                    f"{max(reset['sperling_centre'][i] for i in done):.3f}; what it cannot "
                    f"undo is a stiffness error: the tangent stays "
                    f"{100 * reset['tangent_error'][err]:+.1f} % off the target with "
                    f"{names[err]}.")
    if failed:
        share = study.rubber_load_share
        text.append(f"A seat re-set is not possible with {', '.join(failed)}: the disc stack "
                    f"with its discs flat carries more than the load, so the rubber would have "
                    f"to pull. At the design point the rubber carries only {100 * share:.1f} % "
                    f"of the load (high static, low dynamic stiffness), so the seat can set "
                    f"the discs flat only for a load at most {100 * share:.1f} % lighter and "
                    f"discs at most {100 * share / (1 - share):.1f} % stronger than designed.")
    return " ".join(text)
