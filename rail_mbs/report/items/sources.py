"""The report items of the equipment as a vibration source: the isolation of the front
converter's own force by three mounts, and the joint tuning of the two converters' mounts (the
three-unit car, linear model).
"""

from __future__ import annotations

from ...studies.isolation import ISOLATION_MODEL, ISOLATION_UNIT, isolation_study
from ...studies.mount_optimisation import MountLimits, optimise_mounts
from ...track.spectra import load_spectrum
from ...vehicle.definition import Vehicle

__all__ = ["isolation", "mount_joint", "JOINT_UNITS", "isolation_subject", "joint_subject"]

#: The units tuned together by the joint item on the shipped three-unit car.
JOINT_UNITS = ("converter_front", "converter_rear")


def isolation_subject(ctx) -> tuple[str, str]:
    """(model, unit): the report's vehicle and its first unit with its own harmonic force;
    else the shipped three-unit car's front converter."""
    vehicle = Vehicle.load(ctx.model)
    excited = [u.name for u in vehicle.equipment if u.excitation_amplitude > 0.0]
    return (ctx.model, excited[0]) if excited else (ISOLATION_MODEL, ISOLATION_UNIT)


def joint_subject(ctx) -> tuple[str, tuple[str, ...]]:
    """(model, units): the report's vehicle and every unit but its largest when it has an
    equipment list of several units; else the shipped three-unit car's two converters."""
    vehicle = Vehicle.load(ctx.model)
    if len(vehicle.equipment) > 1:
        return ctx.model, tuple(u.name for u in vehicle.equipment if u is not vehicle.absorber)
    return ISOLATION_MODEL, JOINT_UNITS


def isolation(ctx, out):

    model, unit = isolation_subject(ctx)
    study = isolation_study(model, unit, speed_kmh=350.0)
    out.figure(study.plot(), "isolation_transmissibility.png",
               f"force {unit} puts into the car body per newton of its own force: "
               "three mounts at the same static load")
    out.table(study.table_markdown())
    out.numbers.update(study.to_json())
    out.how(f"`rail_mbs.studies.isolation_study` on `{model}`: the unit's total force "
            "transmissibility from `LinearModel.frf` (both supports, the whole vehicle), the "
            "HSLDS mount designed by `design_isolator` for half the spring-damper's frequency at "
            "the same load and taken by its tangent, the three-element mount with the file's k "
            "(the same sag), k2 = 2 k and c2 for the least peak transmissibility on a fixed "
            "base; W_z by the RMS route at 350 km/h with the unit's harmonic line. A stiffer "
            "high-frequency mount (k + k2) transmits more at 25 Hz: the three-element mount "
            "controls the resonance, the soft HSLDS tangent isolates.")


def mount_joint(ctx, out):

    quick = ctx.settings.name == "quick"
    speeds = ctx.settings.speeds((300.0, 350.0) if quick else (250.0, 300.0, 350.0, 400.0))
    limits = MountLimits()
    model, units = joint_subject(ctx)
    result = optimise_mounts(Vehicle.load(model), load_spectrum("german-high"),
                             units, speeds, limits=limits,
                             max_evaluations=250 if quick else 500)
    out.figure(result.plot_convergence(), "mount_joint_convergence.png",
               "worst W_z (with the travel penalty) per evaluation of the joint search")
    out.table(result.table_markdown())
    out.numbers.update(result.to_json())
    out.how(f"`rail_mbs.studies.optimise_mounts` on `{model}`: k and zeta of "
            f"{' and '.join(units)} together (Nelder-Mead with bounds, {result.nfev} "
            f"evaluations, {result.message}) minimising the largest W_z (RMS route, the front "
            f"converter's line included) over the three car-body points at "
            f"{', '.join(f'{v:g}' for v in speeds)} km/h; static sag at most "
            f"{limits.max_sag_m * 1e3:g} mm, 3 sigma support travel within each unit's working "
            f"range, k within {limits.stiffness_factor:g}x of the file either way.")
