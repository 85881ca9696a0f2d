"""The report items of the equipment list: where to hang a unit along the car body (rigid and
flexible), and the layout of a car with several units (passive, tuned, HSLDS); linear engine
through the sweep machinery."""

from __future__ import annotations

from ...studies.layout import (LAYOUT_MODEL, PASSIVE_DAMPING_RATIO, PASSIVE_FREQUENCY_HZ,
                               layout_study)
from ...studies.placement import PLACEMENT_MODEL, PLACEMENT_UNIT, placement_study
from ...vehicle.definition import Vehicle

__all__ = ["placement", "placement_subject", "layout"]


def placement_subject(ctx) -> tuple[str, str]:
    """(model, unit) of the placement item: the report's vehicle and its largest unit when it
    has an equipment list; else the shipped flexible three-unit car's front converter."""
    vehicle = Vehicle.load(ctx.model)
    if vehicle.equipment and not vehicle.is_short_form:
        return ctx.model, vehicle.absorber.name
    return PLACEMENT_MODEL, PLACEMENT_UNIT


def placement(ctx, out):

    model, unit = placement_subject(ctx)
    step = 1.5 if ctx.settings.name == "quick" else 0.5
    study = placement_study(model, unit, step_m=step, **ctx.sweep_options())
    out.figure(study.plot(), "equipment_placement.png",
               f"Sperling index at the three car-body points and the worst against the "
               f"position of {unit}")
    out.table(study.table_markdown(every=1 if step > 1 else 3))
    out.numbers.update(study.to_json())
    r = study.result
    best = {b: study.best(b) for b in study.sperling}
    out.provenance.update({"model": model, "unit": unit, "cases": len(r.cases),
                           "executor": r.executor})
    nodes = (f"; the first bending mode's nodes at ±{abs(study.nodes_m[0]):.2f} m are marked"
             if study.nodes_m else "")
    out.how(f"`rail_mbs.studies.placement_study`: {len(r.cases)} linear cases (PEM, "
            f"{study.speed_kmh:g} km/h, german-high, RMS-route Sperling) through the sweep "
            f"machinery, `equipment.{unit}.position` every {step:g} m over every place where "
            f"both its supports stay on the car body of `{model}` (the unit named: "
            + ("the largest unit of the report's vehicle" if model == ctx.model else
               "the front converter of the shipped three-unit car") + ")"
            + (", flexible and with `car_body.bending_modes = 0`" if len(study.sperling) > 1
               else "") + nodes + ". Lowest worst-point W_z: "
            + "; ".join(f"{b} {w:.3f} at {x:+g} m" for b, (x, w) in best.items())
            + f" (file position {study.file_position_m:+g} m).")


def layout(ctx, out):

    vehicle = Vehicle.load(ctx.model)
    model = ctx.model if vehicle.equipment and not vehicle.is_short_form else LAYOUT_MODEL
    speeds = ctx.settings.speeds((250.0, 350.0) if ctx.settings.name == "quick" else
                                 (200.0, 250.0, 300.0, 350.0, 400.0))
    study = layout_study(model, speeds, **ctx.sweep_options())
    out.figure(study.plot(), "equipment_layout.png",
               "Sperling index at the three car-body points over speed for each layout")
    out.table(study.table_markdown(), "Worst-point W_z over speed and each unit's static sag")
    out.numbers.update(study.to_json())
    r = study.result
    out.provenance.update({"model": model, "cases": len(r.cases), "executor": r.executor})
    out.how(f"`rail_mbs.studies.layout_study` on `{model}`: {len(r.cases)} linear cases (PEM, "
            "german-high, RMS-route Sperling) through the sweep machinery. Layouts: the "
            f"vehicle file; every unit passive on stiff mounts ({PASSIVE_FREQUENCY_HZ:g} Hz, "
            f"ζ = {PASSIVE_DAMPING_RATIO:g}); every unit a tuned absorber (fixed points against "
            "the car-body mode nearest its own frequency, the mass ratio against that mode's "
            "effective mass at its supports: `absorber tune --unit`); the tuned stiffness on "
            "HSLDS mounts designed from each unit's own load, taken by their tangent (the "
            "ride of the tuned layout to the design's tolerance; the sag is the mount's). "
            "The nonlinear HSLDS runs of several units come with the multibody model's "
            "per-unit mounts." + (" Notes: " + "; ".join(study.notes) if study.notes else ""))
