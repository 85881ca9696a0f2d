"""The report items of the equipment list: where to hang a unit along the car body (rigid and
flexible, linear engine through the sweep machinery)."""

from __future__ import annotations

from ...studies.placement import PLACEMENT_MODEL, PLACEMENT_UNIT, placement_study
from ...vehicle.definition import Vehicle

__all__ = ["placement", "placement_subject"]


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
