"""The signals of an Exudyn run: names and units of every channel a run records.

Shared by the run (:mod:`rail_mbs.mbs.simulation`), its plots and its loader, so a channel is
named and given its unit in one place.
"""

from __future__ import annotations

__all__ = ["OUTPUT_SIGNALS", "SIGNAL_UNITS", "HISTORY_CHANNEL_UNITS", "RENAMED_CHANNELS",
           "current_channel_name", "signal_unit", "UNIT_CHANNEL_SUFFIXES"]

#: PSD output name -> signal name.
OUTPUT_SIGNALS = {"bounce": "car_body_acc_bounce", "pitch": "car_body_acc_pitch",
                  "centre": "car_body_acc_centre", "leading": "car_body_acc_leading",
                  "trailing": "car_body_acc_trailing"}
#: Signal name -> unit (displacements from the static equilibrium; isolator deflection from the
#: installed state, i.e. the mount's compression u; pitch nose-down positive).
SIGNAL_UNITS = {
    "car_body_acc_centre": "m/s^2", "car_body_acc_leading": "m/s^2",
    "car_body_acc_trailing": "m/s^2", "car_body_acc_bounce": "m/s^2",
    "car_body_acc_pitch": "rad/s^2", "absorber_z": "m", "absorber_theta": "rad",
    "absorber_acc_z": "m/s^2", "absorber_acc_theta": "rad/s^2",
    "isolator_front_deflection": "m", "isolator_front_force": "N",
    "isolator_rear_deflection": "m", "isolator_rear_force": "N",
    "isolator_front_stop_force": "N", "isolator_rear_stop_force": "N",
    # with wheelset bodies: each wheelset's height from its equilibrium, and the vertical
    # force of one of its two wheels on the rail (positive pressing; 0 once contact is lost)
    **{f"wheelset_z_w{i}": "m" for i in range(1, 5)},
    **{f"wheel_rail_force_w{i}": "N" for i in range(1, 5)},
    # on a lumped track: the rail's (track mass's) height from its equilibrium, and the force
    # one wheel puts into the track (spring + damper, beyond the track mass's own weight)
    **{f"rail_z_w{i}": "m" for i in range(1, 5)},
    **{f"track_force_w{i}": "N" for i in range(1, 5)},
    # the two forces low-passed (zero-phase Butterworth, order 4, 150 Hz: P2 without P1)
    **{f"wheel_rail_force_lowpass_w{i}": "N" for i in range(1, 5)},
    **{f"track_force_lowpass_w{i}": "N" for i in range(1, 5)},
}
#: Channels of the force elements, bogies and wheel inputs (written to history.npz beside the
#: sensors above). Forces are the load an element carries, N, positive in the sense of its
#: static load: a primary or secondary spring-damper pushing its ends apart, an absorber mount
#: carrying the equipment (so at rest the primary axle-box forces sum to the vehicle's weight).
#: ``isolator_{front,rear}_force`` above is the whole support (all its mounts);
#: ``isolator_{front,rear}_mount_force`` is one mount. Bogie displacements are from the static
#: equilibrium (pitch nose-down positive); wheel inputs are the track under each wheelset.
HISTORY_CHANNEL_UNITS = {
    "isolator_front_mount_force": "N", "isolator_rear_mount_force": "N",
    # the force the absorber unit puts into the car body: both supports, N (m_e g at rest)
    "absorber_car_body_force": "N",
    "secondary_leading_side_force": "N", "secondary_trailing_side_force": "N",
    **{f"primary_w{i}_axle_box_force": "N" for i in range(1, 5)},
    "bogie_leading_z": "m", "bogie_leading_theta": "rad",
    "bogie_trailing_z": "m", "bogie_trailing_theta": "rad",
    # the rail height each wheel sees (irregularity and events; on a lumped track relative to
    # the track mass)
    **{f"track_input_z_w{i}": "m" for i in range(1, 5)},
    # with wheelset bodies: the vertical force of one of the wheelset's two wheels on the rail
    # (positive pressing; 0 once contact is lost)
    **{f"wheel_rail_force_w{i}": "N" for i in range(1, 5)},
}
SIGNAL_UNITS.update(HISTORY_CHANNEL_UNITS)
#: Channel names of earlier history.npz files -> today's (one scheme for the wheels: what the
#: wheel sees, the wheelset body, the wheel-rail force, the rail under it, per wheel w1 ... w4).
RENAMED_CHANNELS = {
    **{f"wheel_{i}_z": f"track_input_z_w{i}" for i in range(1, 5)},
    **{f"wheelset_{i}_z": f"wheelset_z_w{i}" for i in range(1, 5)},
    **{f"wheel_rail_w{i}_force": f"wheel_rail_force_w{i}" for i in range(1, 5)},
}


def current_channel_name(name: str) -> str:
    """Today's name of a channel read from a file (earlier names: :data:`RENAMED_CHANNELS`)."""
    return RENAMED_CHANNELS.get(name, name)

#: The channels of an equipment unit ``<name>`` and of its supports ``<name>_front``,
#: ``<name>_rear`` (the short form: ``absorber_*`` and ``isolator_<side>_*``, listed above),
#: by the end of their name -> unit (the longest matching end counts).
UNIT_CHANNEL_SUFFIXES = {"_acc_z": "m/s^2", "_acc_theta": "rad/s^2", "_z": "m", "_theta": "rad",
                         "_car_body_force": "N", "_deflection": "m", "_force": "N"}


def signal_unit(name: str) -> str:
    """The unit of channel ``name``: :data:`SIGNAL_UNITS`, else an equipment channel's by the
    end of its name (:data:`UNIT_CHANNEL_SUFFIXES`), else ""."""
    if name in SIGNAL_UNITS:
        return SIGNAL_UNITS[name]
    ends = [end for end in UNIT_CHANNEL_SUFFIXES if name.endswith(end)]
    return UNIT_CHANNEL_SUFFIXES[max(ends, key=len)] if ends else ""
