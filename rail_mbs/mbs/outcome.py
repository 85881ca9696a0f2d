"""What a run did, in words: the track it ran over and the warnings its numbers do not say by
themselves (a struck stop, a wheel off the rail, an implausible event, nothing to excite it),
and why a settling time is null. Functions of a :class:`rail_mbs.mbs.result.SimulationResult`
(passed in, not imported: the result's own properties call them)."""

from __future__ import annotations

from pathlib import Path

from ..track.events import event_warnings

__all__ = ["track_spectrum", "track_label", "run_warnings", "settling_note"]


def track_spectrum(result) -> str | None:
    """The track's spectrum (``"none"``: level track), None on a measured profile."""
    return None if result.scenario.profile is not None else result.scenario.spectrum


def track_label(result) -> str:
    """What the wheels ran over: the measured profile (file and the start of its sha256),
    level track, or the spectrum and seed; then the events."""
    sc = result.scenario
    if sc.profile is not None:
        sha = (result.profile or {}).get("sha256", "")
        text = f"profile {Path(sc.profile).name}" + (f" (sha256 {sha[:12]})" if sha else "")
    elif sc.spectrum == "none":
        text = "level track"
    else:
        text = f"{sc.spectrum}, seed {sc.seed}"
    if sc.events:
        text += ", " + ", ".join(str(event) for event in sc.events)
    return text


def run_warnings(result, discard_s: float | None = None) -> list[str]:
    """The warnings given before the run (a coarse step), level track without events, an
    event beyond plausibility, a stop struck (time share and largest stop force against the
    support's static load), a wheel off the rail."""
    sc = result.scenario
    out = list(result.warnings) + event_warnings(sc.events)
    if sc.profile is None and sc.spectrum == "none" and not sc.events:
        out.append("level track (spectrum 'none') without events: nothing excites the "
                   "vehicle, the record is its static equilibrium (all zero)")
    for support, motion in zip(result.supports, result.isolator_motion(discard_s)):
        share = motion.get("stop_contact_fraction") or 0.0
        if share > 0:
            load = support.get("static_load_n")
            force = motion.get("stop_force_max_n", 0.0)
            out.append(f"{support['name']}: a stop was struck {100 * share:.3g} % of the time, "
                       f"largest stop force {force / 1e3:.3g} kN"
                       + (f" (the support carries {load / 1e3:.3g} kN)" if load else ""))
    wheel_rail = result.wheel_rail(discard_s)
    if wheel_rail is not None and wheel_rail["contact_loss_fraction"] > 0:
        out.append(f"a wheel lifted off the rail {100 * wheel_rail['contact_loss_fraction']:.3g}"
                   f" % of the time ({wheel_rail['contact_loss_time_s']:.3g} s); largest "
                   f"wheel-rail force {wheel_rail['wheel_rail_force_max_n'] / 1e3:.4g} kN")
    return out


def settling_note(settling: dict | None) -> str:
    """Why ``settling_time_s`` is null (``settling``: :meth:`SimulationResult.settling`)."""
    if settling is None:
        return "no events: settling is measured after the last event"
    if settling["threshold_m_s2"] is None:
        return (f"the record ends before the last wheelset leaves the last event "
                f"(t = {settling['after_t_s']:.4g} s)")
    return (f"the car body had not settled (|a| <= {settling['threshold_m_s2']:.3g} m/s^2) "
            "by the end of the record: a longer duration measures it")
